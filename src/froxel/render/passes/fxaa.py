"""FXAA (compute): Lottes 2011, "FXAA 3.11" (quality preset 12), a single-frame post filter on
the display image (see shaders/fxaa.wgsl, docs/camera.md)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

LDR = "rgba8unorm"


class FxaaPass(Pass):
    uses_scene = False
    uses_view = False
    inputs = (
        Slot("ldr", SlotKind.SAMPLED, "sRGB-encoded display image", format=LDR, var="image"),
        Slot("image_sampler", SlotKind.SAMPLER, "bilinear, clamped"),
    )
    outputs = (Slot("ldr", SlotKind.STORAGE, "the antialiased display image", format=LDR),)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(shared, self, "fxaa", ["common.wgsl", "fxaa.wgsl"], "cs_fxaa")

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
