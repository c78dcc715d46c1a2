"""WGSL modules composed from whole library files, with errors mapped back to file:line.

A shader is a list of files concatenated in a declared order (``["generated/layouts.wgsl",
"common.wgsl", "brdf.wgsl", "forward.wgsl"]``); nothing is spliced into source text. Choices
that change code are WGSL ``override`` constants, set at pipeline creation.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import wgpu

from froxel.errors import ShaderError
from froxel.gpu.layouts import GENERATED_WGSL, generate_wgsl

SHADER_DIR = Path(__file__).resolve().parent.parent / "shaders"

# A source is a library file name, or (name, text) for WGSL handed in from Python (user passes).
Source = str | tuple[str, str]


@dataclass(frozen=True)
class ComposedSource:
    code: str
    origins: tuple[tuple[str, int], ...]  # per composed line (0-based): (file, line in file)

    def locate(self, line: int) -> tuple[str, int]:
        """File and 1-based line of a 1-based composed line."""
        if 1 <= line <= len(self.origins):
            name, local = self.origins[line - 1]
            return name, local + 1
        return "<composed>", line

    def listing(self, around: int, context: int = 3) -> str:
        lines = self.code.split("\n")
        lo, hi = max(1, around - context), min(len(self.origins), around + context)
        rows = []
        for n in range(lo, hi + 1):
            name, local = self.locate(n)
            mark = ">" if n == around else " "
            rows.append(f"{mark} {name}:{local:<4} | {lines[n - 1]}")
        return "\n".join(rows)


@cache
def _library_text(name: str) -> str:
    if name == "generated/layouts.wgsl":
        # Generated from the schema in memory, so a stale checked-in copy can never be used.
        return generate_wgsl()
    path = SHADER_DIR / name
    if not path.is_file():
        raise ShaderError(f"no WGSL library file {name!r} in {SHADER_DIR}")
    return path.read_text()


def compose(sources: Sequence[Source]) -> ComposedSource:
    parts: list[str] = []
    origins: list[tuple[str, int]] = []
    for src in sources:
        name, text = (src, _library_text(src)) if isinstance(src, str) else src
        lines = text.rstrip("\n").split("\n")
        parts.extend(lines)
        origins.extend((name, i) for i in range(len(lines)))
    return ComposedSource("\n".join(parts) + "\n", tuple(origins))


_LOCATION = re.compile(r"wgsl:(\d+):(\d+)")
# The gutter of naga's code frames (" 47 │ fn D_GGX(..."), in composed line numbers; secondary
# labels (e.g. the second definition of a redefined name) are only located there.
_GUTTER = re.compile(r"^(\s*)(\d+)( +│)", re.M)


def _remap(message: str, composed: ComposedSource) -> str:
    lines_seen: list[int] = []

    def sub(m: re.Match[str]) -> str:
        line = int(m.group(1))
        lines_seen.append(line)
        name, local = composed.locate(line)
        return f"{name}:{local}:{m.group(2)}"

    def gutter(m: re.Match[str]) -> str:
        line = int(m.group(2))
        lines_seen.append(line)
        name, local = composed.locate(line)
        return f"{m.group(1)}{name}:{local}{m.group(3)}"

    text = _GUTTER.sub(gutter, _LOCATION.sub(sub, message))
    for line in dict.fromkeys(lines_seen):
        text += "\n" + composed.listing(line)
    return text


def create_shader_module(device: Any, sources: Sequence[Source], label: str) -> Any:
    composed = compose(sources)
    try:
        return device.create_shader_module(label=label, code=composed.code)
    except wgpu.GPUError as exc:
        raise ShaderError(f"WGSL error in {label}:\n{_remap(str(exc), composed)}") from exc


class ShaderCache:
    """Shader modules of one device, built once per source list."""

    def __init__(self, device: Any) -> None:
        self.device = device
        self._modules: dict[tuple[Source, ...], Any] = {}

    def module(self, sources: Sequence[Source], label: str = "") -> Any:
        key = tuple(sources)
        if key not in self._modules:
            self._modules[key] = create_shader_module(self.device, key, label or _label(key))
        return self._modules[key]


def _label(sources: tuple[Source, ...]) -> str:
    last = sources[-1]
    return last if isinstance(last, str) else last[0]


def check_generated_layouts() -> bool:
    """Whether the checked-in generated/layouts.wgsl matches the schema."""
    return GENERATED_WGSL.is_file() and GENERATED_WGSL.read_text() == generate_wgsl()
