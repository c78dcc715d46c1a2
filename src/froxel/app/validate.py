"""Command-line values: every number gets a range, every error names the option.

The functions here build argparse ``type=`` converters; argparse prefixes their messages with
the option (``argument --exposure: ...``). Ranges shared with the Python API (exposure, light
counts) come from the modules that enforce them there.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

# Lights a scene may get from --lights (and bench --lights): 65,536 is the largest the
# benchmark measures; a million would need gigabytes of light nodes.
MAX_LIGHTS = 1 << 16
# --size: each side, and the pixel count (8192 x 8192: targets of a few GB at 1080p x 32).
MAX_SIDE = 16384
MAX_PIXELS = 1 << 26
# --memory-budget, bytes: any positive size (a scene that does not fit is a GPU error, exit
# 4); 1 PiB is beyond any adapter.
MEMORY_BUDGET = (1, 1 << 50)


def _fail(message: str) -> argparse.ArgumentTypeError:
    return argparse.ArgumentTypeError(message)


def _span(lo: float, hi: float) -> str:
    return f"{lo:g}..{hi:g}"


def real(lo: float, hi: float, *, what: str = "a number") -> Callable[[str], float]:
    """A finite float in lo..hi (NaN, inf, and values beyond are refused)."""

    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise _fail(f"{what} in {_span(lo, hi)} expected, not {text!r}") from None
        if not (math.isfinite(value) and lo <= value <= hi):
            raise _fail(f"must be {what} in {_span(lo, hi)}, not {text}")
        return value

    convert.__name__ = "number"
    return convert


def real_or(
    word: str, lo: float, hi: float, *, what: str = "a number"
) -> Callable[[str], float | str]:
    """``word`` itself, or a finite float in lo..hi (``--exposure auto``)."""
    number = real(lo, hi, what=what)

    def convert(text: str) -> float | str:
        if text == word:
            return word
        try:
            return number(text)
        except argparse.ArgumentTypeError as exc:
            raise _fail(f"{exc} (or {word})") from None

    convert.__name__ = "number"
    return convert


def integer(lo: int, hi: int, *, what: str = "a whole number") -> Callable[[str], int]:
    """An int in lo..hi."""

    def convert(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:
            raise _fail(f"{what} in {lo}..{hi} expected, not {text!r}") from None
        if not lo <= value <= hi:
            raise _fail(f"must be {what} in {lo}..{hi}, not {value}")
        return value

    convert.__name__ = "integer"
    return convert


def odd(lo: int, hi: int) -> Callable[[str], int]:
    """An odd int in lo..hi (a filter kernel's width in taps)."""
    whole = integer(lo, hi, what="an odd number")

    def convert(text: str) -> int:
        value = whole(text)
        if value % 2 == 0:
            raise _fail(f"must be an odd number in {lo}..{hi}, not {value}")
        return value

    convert.__name__ = "integer"
    return convert


def power_of_two(lo: int, hi: int) -> Callable[[str], int]:
    """A power of two in lo..hi (a texture's side)."""
    whole = integer(lo, hi, what="a power of two")

    def convert(text: str) -> int:
        value = whole(text)
        if value & (value - 1):
            raise _fail(f"must be a power of two in {lo}..{hi}, not {value}")
        return value

    convert.__name__ = "integer"
    return convert


def integers(lo: int, hi: int, *, max_items: int = 64) -> Callable[[str], list[int]]:
    """A comma-separated list of ints in lo..hi, like ``1,64,1024``."""
    one = integer(lo, hi)

    def convert(text: str) -> list[int]:
        items = [v for v in text.split(",") if v.strip()]
        if not items:
            raise _fail(f"numbers like 1,64,1024 expected, not {text!r}")
        if len(items) > max_items:
            raise _fail(f"at most {max_items} numbers, not {len(items)}")
        try:
            return [one(v) for v in items]
        except argparse.ArgumentTypeError as exc:
            raise _fail(f"{exc} (in {text!r})") from None

    convert.__name__ = "list"
    return convert


def size(text: str) -> tuple[int, int]:
    """``WxH``: each side 1..16384, at most 2^26 pixels."""
    parts = text.lower().split("x")
    try:
        w, h = (int(v) for v in parts)
    except ValueError:
        raise _fail(f"size must look like 640x480, not {text!r}") from None
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise _fail(f"each side must be 1..{MAX_SIDE} pixels, not {w}x{h}")
    if w * h > MAX_PIXELS:
        raise _fail(f"{w}x{h} is {w * h} pixels; at most {MAX_PIXELS} (8192x8192)")
    return w, h


def clusters(text: str) -> tuple[int, int]:
    """``TILE,SLICES``: tile size 4..4096 pixels, 1..256 depth slices."""
    try:
        tile, slices = (int(v) for v in text.split(","))
    except ValueError:
        raise _fail(f"expected TILE,SLICES like 32,32, not {text!r}") from None
    if not (4 <= tile <= 4096 and 1 <= slices <= 256):
        raise _fail(f"tile must be 4..4096 pixels and slices 1..256, not {tile},{slices}")
    return tile, slices


def names(choices: list[str], what: str) -> Callable[[str], list[str]]:
    """A comma-separated list of names from ``choices``."""

    def convert(text: str) -> list[str]:
        items = [t.strip() for t in text.split(",") if t.strip()]
        unknown = [t for t in items if t not in choices]
        if unknown or not items:
            bad = ", ".join(unknown) or repr(text)
            raise _fail(f"unknown {what} {bad}; choose from {', '.join(choices)}")
        return items

    convert.__name__ = "list"
    return convert


def byte_size(lo: int, hi: int) -> Callable[[str], int]:
    """A memory size like ``512MiB`` or ``4GB`` (the Renderer's memory_budget), in lo..hi
    bytes."""
    from froxel.render import parse_bytes

    def convert(text: str) -> int:
        try:
            value = parse_bytes(text)
        except ValueError as exc:
            raise _fail(str(exc)) from None
        if not lo <= value <= hi:
            raise _fail(f"must be {byte_span(lo, hi)}, not {text}")
        return value

    convert.__name__ = "size"
    return convert


def byte_span(lo: int, hi: int) -> str:
    """``1MiB..1PiB``: each end in the largest binary unit that divides it."""

    def one(n: int) -> str:
        for unit, scale in (("PiB", 2**50), ("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
            if n % scale == 0:
                return f"{n // scale}{unit}"
        return f"{n}B"

    return f"{one(lo)}..{one(hi)}"
