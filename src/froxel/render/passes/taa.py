"""Temporal antialiasing (compute): each frame's jittered image blended into the history,
reprojected along the velocity buffer and clamped to the frame's neighbourhood (see
shaders/taa.wgsl, docs/camera.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from froxel.gpu.layouts import TAA
from froxel.render.compute import SCENE_LIBRARY, ComputeKernel
from froxel.render.graph import Lifetime, Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.options import HDR_FORMATS
from froxel.render.passes.velocity import VELOCITY_FORMAT

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

STATE_FORMAT = "rgba32float"  # samples accumulated, view depth, pixels moved


@dataclass(frozen=True)
class TaaOptions(PassOptions):
    # The history's weight grows as 1 - 1/n up to this many samples: the first frames average
    # exactly (a static view converges to the jitter pattern's supersampled image), then the
    # blend stays at 1 / max_samples.
    max_samples: int = 16
    disocclusion: float = 0.1  # relative change of view depth that drops a pixel's history
    # The history's: the radiance's format (float32 for full-range HDR readback, where the
    # device can filter float32 textures).
    hdr_format: str = "rgba16float"

    def __post_init__(self) -> None:
        if self.hdr_format not in HDR_FORMATS:
            raise ValueError(f"hdr_format must be one of {', '.join(HDR_FORMATS)}")
        if self.max_samples < 1:
            raise ValueError("max_samples must be at least 1")
        if not self.disocclusion > 0.0:
            raise ValueError("disocclusion must be positive")


class TaaPass(Pass):
    uses_scene = False
    Options = TaaOptions
    options: TaaOptions
    internals = (
        Slot("params", SlotKind.UNIFORM, "history validity and limits", wgsl_type="TaaParams",
             buffer_size=lambda s: TAA.size),
    )  # fmt: skip

    def __init__(self, options: TaaOptions | dict | None = None) -> None:
        super().__init__(options)
        fmt = self.options.hdr_format  # the resolved image keeps the radiance's range
        filterable = fmt == "rgba32float"  # sampled bilinearly (float32-filterable)
        self.inputs = (
            Slot("radiance", SlotKind.SAMPLED, "this frame's jittered radiance"),
            Slot("velocity", SlotKind.SAMPLED, "pixels moved since the last frame",
                 format=VELOCITY_FORMAT),
            Slot("depth", SlotKind.SAMPLED, "reversed-Z depth", format="depth32float",
                 var="depth_texture"),
            Slot("history", SlotKind.SAMPLED, "last frame's resolved image (taa.resolved@prev)",
                 format=fmt, filterable=filterable),
            Slot("history_state", SlotKind.SAMPLED, "last frame's state (taa.state@prev)",
                 format=STATE_FORMAT),
            Slot("history_sampler", SlotKind.SAMPLER, "bilinear, clamped"),
        )  # fmt: skip
        self.outputs = (
            Slot("resolved", SlotKind.STORAGE, "the antialiased image", format=fmt,
                 lifetime=Lifetime.HISTORY),
            Slot("state", SlotKind.STORAGE, "samples accumulated per pixel and its view depth",
                 format=STATE_FORMAT, lifetime=Lifetime.HISTORY),
        )  # fmt: skip
        self._written: int | None = None  # id of the history this pass wrote last frame

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "taa",
            [*SCENE_LIBRARY, "taa.wgsl"],
            "cs_taa",
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        # Last frame's copy is valid if this pass wrote it then (a new graph, a resize or a
        # cut starts over).
        previous = res.texture("history")
        valid = not ctx.camera.reset_history and self._written == id(previous)
        self._written = id(res.texture("resolved"))
        p = TAA.zeros()
        p["history_valid"] = int(valid)
        p["max_samples"] = self.options.max_samples
        p["disocclusion"] = self.options.disocclusion
        ctx.device.queue.write_buffer(res.buffer("params"), 0, p.tobytes())
        self.kernel.run_per_pixel(ctx, res)


def halton(index: int, base: int) -> float:
    """The radical inverse of ``index`` in ``base`` (Halton 1964)."""
    f, r = 1.0, 0.0
    while index > 0:
        f /= base
        r += f * (index % base)
        index //= base
    return r


def taa_jitter(frame: int, period: int = 16) -> tuple[float, float]:
    """Sub-pixel offset of a TAA frame: the Halton (2, 3) point ``frame % period + 1`` (index
    0 is the origin), centred on the pixel: in [-0.5, 0.5)^2."""
    k = frame % period + 1
    return halton(k, 2) - 0.5, halton(k, 3) - 0.5


def supersample_offsets(count: int) -> np.ndarray:
    """(count, 2) sub-pixel offsets of supersampling: the centres of an n x n grid when count is
    n^2 (the box filter of an n-times larger image, exactly), else the first Halton (2, 3)
    points."""
    n = round(count**0.5)
    if n * n == count:
        c = (np.arange(n) + 0.5) / n - 0.5
        y, x = np.meshgrid(c, c, indexing="ij")
        return np.stack([x.ravel(), y.ravel()], axis=-1)
    return np.array([taa_jitter(i, count) for i in range(count)])
