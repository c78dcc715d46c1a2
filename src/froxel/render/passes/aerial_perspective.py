"""Aerial perspective (compute): the sky's haze over the surfaces, from the environment's
aerial-perspective LUT (render/passes/sky.py) by each pixel's direction and distance: radiance
becomes L T + S (see shaders/aerial_perspective.wgsl, docs/camera.md)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.render.compute import SHADING_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.background import RADIANCE_MAX
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


class AerialPerspectivePass(Pass):
    Options = ShadingOptions
    options: ShadingOptions

    def __init__(self, options: ShadingOptions | dict | None = None) -> None:
        super().__init__(options)
        fmt = self.options.hdr_format
        self.inputs = (
            Slot("radiance", SlotKind.SAMPLED, "pre-exposed radiance of the surfaces",
                 format=fmt, var="surfaces"),
            Slot("depth", SlotKind.SAMPLED, "reversed-Z depth", format="depth32float",
                 var="depth_texture"),
        )  # fmt: skip
        self.outputs = (
            Slot("radiance", SlotKind.STORAGE, "with the air between them and the camera",
                 format=fmt),
        )  # fmt: skip

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            f"aerial perspective {self.options.hdr_format}",
            [*SHADING_LIBRARY, "cubemap.wgsl", "sky_directions.wgsl", "aerial_perspective.wgsl"],
            "cs_aerial_perspective",
            {"RADIANCE_MAX": RADIANCE_MAX[self.options.hdr_format]},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
