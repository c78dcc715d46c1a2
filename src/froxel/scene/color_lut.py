"""Colour-grading 3D LUTs from ``.cube`` files (pure data, no GPU).

Written here rather than taken from a library: colour-science reads .cube files but brings a
large dependency tree for one small text format, and the other packages that do are
unmaintained. Being ours, it is strict about untrusted input and names the file and line where
one goes wrong.

The format (Adobe, "Cube LUT Specification" 1.0, 2013): UTF-8 text; ``#`` starts a comment
line; keywords ``TITLE "..."``, ``LUT_3D_SIZE N`` (2..256), ``DOMAIN_MIN r g b`` and
``DOMAIN_MAX r g b`` (default 0 and 1) come before the data; then N^3 lines of three numbers,
red varying fastest, then green, then blue. DaVinci Resolve's ``LUT_3D_INPUT_RANGE lo hi``
is read as a domain. 1D LUTs (``LUT_1D_SIZE``) are refused with a clear error.
"""

from __future__ import annotations

import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from froxel.errors import AssetError, UnsupportedError
from froxel.scene.environment import read_asset_file

MAX_LUT_SIZE = 256  # the specification's largest 3D size
_KEYWORD = re.compile(r"^[A-Z][A-Z0-9_]*$")


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


MAX_FILE_BYTES = 1 << 30  # a 256^3 LUT is ~600 MB of text at most


@dataclass(frozen=True, eq=False)
class ColorLut:
    """A 3D LUT: ``table[b, g, r]`` is the output colour at input grid point (r, g, b), the
    grid spanning ``domain_min..domain_max`` per channel."""

    table: np.ndarray = field(repr=False)  # (N, N, N, 3) float32, indexed [b, g, r]
    domain_min: tuple[float, float, float] = (0.0, 0.0, 0.0)
    domain_max: tuple[float, float, float] = (1.0, 1.0, 1.0)
    title: str = ""
    name: str = ""

    @property
    def size(self) -> int:
        return int(self.table.shape[0])

    def apply(self, rgb: np.ndarray) -> np.ndarray:
        """Trilinear interpolation of the table at ``rgb`` (..., 3), clamped to the domain: the
        CPU reference of what the tone-mapping pass does on the GPU."""
        lo, hi = np.asarray(self.domain_min), np.asarray(self.domain_max)
        n = self.size
        x = np.clip((np.asarray(rgb, np.float64) - lo) / (hi - lo), 0.0, 1.0) * (n - 1)
        i0 = np.minimum(np.floor(x).astype(int), n - 2)
        f = x - i0
        out = np.zeros((*x.shape[:-1], 3))
        for corner in range(8):
            offs = [(corner >> axis) & 1 for axis in range(3)]  # r, g, b
            w = np.ones(x.shape[:-1])
            for axis, o in enumerate(offs):
                w = w * (f[..., axis] if o else 1.0 - f[..., axis])
            r, g, b = (i0[..., axis] + offs[axis] for axis in range(3))
            out += w[..., None] * self.table[b, g, r]
        return out


def read_cube(path: str | Path) -> ColorLut:
    """Parse a ``.cube`` 3D LUT; a malformed, truncated or hostile file raises AssetError
    naming it and the line."""
    p = Path(path)
    if not p.exists():
        raise AssetError("no such colour-grading LUT file", path=p)
    data = read_asset_file(p, MAX_FILE_BYTES)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise AssetError(f"not a text .cube file: {exc}", path=p, offset=exc.start) from None
    return parse_cube(text, p)


def parse_cube(text: str, path: str | Path = "<cube>") -> ColorLut:
    size: int | None = None
    domain_min, domain_max = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)
    title = ""
    seen: set[str] = set()
    # Filled as entries arrive (12 bytes each, not a Python tuple's ~130).
    table = np.zeros((0, 3), np.float32)
    rows = 0

    def fail(message: str, line: int) -> AssetError:
        return AssetError(f"line {line}: {message}", path=path)

    def numbers(words: list[str], count: int, line: int, what: str) -> tuple[float, ...]:
        if len(words) != count:
            raise fail(f"{what} needs {count} numbers, has {len(words)}", line)
        try:
            values = tuple(float(w) for w in words)
        except ValueError:
            raise fail(f"{what}: {' '.join(words)!r} are not numbers", line) from None
        if not all(math.isfinite(v) for v in values):
            raise fail(f"{what}: values must be finite, not {' '.join(words)}", line)
        return values

    # Line by line, without a list of every line (a large LUT has millions).
    for number, raw in enumerate(io.StringIO(text, newline=None), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        words = line.split()
        key = words[0]
        if _KEYWORD.match(key) and not _is_number(key):
            if rows:
                raise fail(f"keyword {words[0]} after the table's first entry", number)
            if key in seen:
                raise fail(f"{words[0]} given twice", number)
            seen.add(key)
            if key == "TITLE":
                title = line[len(words[0]) :].strip().strip('"')
            elif key == "LUT_1D_SIZE":
                raise UnsupportedError(
                    f"line {number}: 1D LUTs are not supported (only LUT_3D_SIZE)", path=path
                )
            elif key == "LUT_3D_SIZE":
                (value,) = numbers(words[1:], 1, number, "LUT_3D_SIZE")
                if value != int(value) or not 2 <= value <= MAX_LUT_SIZE:
                    raise fail(f"LUT_3D_SIZE must be an integer in 2..{MAX_LUT_SIZE}", number)
                size = int(value)
                table = np.empty((size**3, 3), np.float32)
            elif key == "DOMAIN_MIN":
                domain_min = numbers(words[1:], 3, number, "DOMAIN_MIN")  # type: ignore[assignment]
            elif key == "DOMAIN_MAX":
                domain_max = numbers(words[1:], 3, number, "DOMAIN_MAX")  # type: ignore[assignment]
            elif key == "LUT_3D_INPUT_RANGE":
                lo, hi = numbers(words[1:], 2, number, "LUT_3D_INPUT_RANGE")
                domain_min, domain_max = (lo, lo, lo), (hi, hi, hi)
            else:
                raise fail(f"unknown keyword {words[0]!r}", number)
            continue
        if size is None:
            raise fail("table entries before LUT_3D_SIZE", number)
        if rows >= size**3:
            raise fail(f"more than LUT_3D_SIZE^3 = {size**3} table entries", number)
        table[rows] = numbers(words, 3, number, "a table entry")
        rows += 1
    if size is None:
        raise AssetError("no LUT_3D_SIZE: not a 3D .cube LUT", path=path)
    if rows != size**3:
        raise AssetError(
            f"truncated: {rows} table entries, LUT_3D_SIZE {size} needs {size**3}",
            path=path,
        )
    if any(hi <= lo for lo, hi in zip(domain_min, domain_max, strict=True)):
        raise AssetError(f"DOMAIN_MIN {domain_min} must be below DOMAIN_MAX {domain_max}", path)
    return ColorLut(
        table.reshape(size, size, size, 3), domain_min, domain_max, title, Path(path).name
    )
