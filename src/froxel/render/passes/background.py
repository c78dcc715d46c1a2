"""Background: the environment, a colour or transparency where no surface was drawn (compute):
see shaders/background.wgsl."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.render.compute import SHADING_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


# The brightest value each radiance format holds (float16's largest; float32's, about).
RADIANCE_MAX = {"rgba16float": 65504.0, "rgba32float": 3.0e38}


class BackgroundPass(Pass):
    Options = ShadingOptions
    options: ShadingOptions

    def __init__(self, options: ShadingOptions | dict | None = None) -> None:
        super().__init__(options)
        fmt = self.options.hdr_format
        self.inputs = (
            Slot(
                "depth",
                SlotKind.SAMPLED,
                "reversed-Z depth (0 = nothing drawn)",
                format="depth32float",
            ),
            # Bound through the in-out output row.
            Slot("radiance", SlotKind.STORAGE, "pre-exposed radiance of the surfaces", format=fmt),
        )
        self.outputs = (
            Slot(
                "radiance",
                SlotKind.STORAGE,
                "pre-exposed radiance with the background",
                format=fmt,
                inout=True,
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            f"background {self.options.hdr_format}",
            [*SHADING_LIBRARY, "cubemap.wgsl", "background_radiance.wgsl", "background.wgsl"],
            "cs_background",
            {"RADIANCE_MAX": RADIANCE_MAX[self.options.hdr_format]},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
