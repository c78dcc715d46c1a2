"""Ground-truth ambient occlusion (compute): Jimenez et al. 2016, "Practical Realtime
Strategies for Accurate Indirect Occlusion", from the depth buffer. ``GtaoPass`` integrates the
cosine-weighted visibility between the horizons found in a few screen-space slices per pixel,
and their bent normal; ``GtaoDenoisePass`` averages the rotating slice pattern away (see
shaders/gtao.wgsl, docs/camera.md). Lighting passes multiply it with the material's occlusion
on indirect light only (shaders/indirect_gtao.wgsl)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.gpu.layouts import GTAO
from froxel.render.compute import SCENE_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

AO_FORMAT = "rgba16float"  # xyz: world-space bent normal, w: visibility
_DEPTH = Slot("depth", SlotKind.SAMPLED, "reversed-Z depth", format="depth32float",
              var="depth_texture")  # fmt: skip


@dataclass(frozen=True)
class GtaoOptions(PassOptions):
    slices: int = 2  # screen-space directions per pixel (rotated by a 4x4 pattern)
    steps: int = 8  # depth samples per side of a slice
    max_pixel_radius: float = 128.0  # the search's cap on screen

    def __post_init__(self) -> None:
        if self.slices < 1 or self.steps < 1:
            raise ValueError("slices and steps must be positive")


class GtaoPass(Pass):
    uses_scene = False
    Options = GtaoOptions
    options: GtaoOptions
    inputs = (_DEPTH,)
    outputs = (
        Slot("ao", SlotKind.STORAGE, "world bent normal, visibility (noisy)", format=AO_FORMAT),
    )
    internals = (
        Slot("params", SlotKind.UNIFORM, "radius and its cap", wgsl_type="GtaoParams",
             buffer_size=lambda s: GTAO.size),
    )  # fmt: skip

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        self.kernel = ComputeKernel(
            shared,
            self,
            "gtao",
            [*SCENE_LIBRARY, "gtao.wgsl", "gtao_slices.wgsl"],
            "cs_gtao",
            {"SLICES": o.slices, "STEPS": o.steps},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        p = GTAO.zeros()
        p["radius"] = ctx.camera.ao_radius
        p["max_pixel_radius"] = self.options.max_pixel_radius
        ctx.device.queue.write_buffer(res.buffer("params"), 0, p.tobytes())
        self.kernel.run_per_pixel(ctx, res)


class GtaoDenoisePass(Pass):
    """The 4x4 block of pixels that holds each rotation of the slice pattern once, averaged
    over the pixels that lie on this pixel's plane."""

    uses_scene = False
    inputs = (
        Slot("ao", SlotKind.SAMPLED, "noisy visibility and bent normals", format=AO_FORMAT,
             var="noisy"),
        _DEPTH,
    )  # fmt: skip
    outputs = (Slot("ao", SlotKind.STORAGE, "visibility and bent normals", format=AO_FORMAT),)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "gtao denoise", [*SCENE_LIBRARY, "gtao.wgsl", "gtao_denoise.wgsl"],
            "cs_gtao_denoise",
        )  # fmt: skip

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
