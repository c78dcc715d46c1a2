"""SMAA 1x (compute): Jimenez et al. 2012, "SMAA: Enhanced Subpixel Morphological
Antialiasing", as a single-frame post filter on the display image in three passes: luma edges
(``SmaaEdgesPass``), blending weights of the orthogonal patterns (``SmaaWeightsPass``) and
neighbourhood blending (``SmaaBlendPass``). See shaders/smaa_*.wgsl and docs/camera.md for how
it differs from the reference (no diagonal or corner patterns; the area texture is replaced by
the function it tabulates)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

LDR = "rgba8unorm"
EDGES = "rgba8unorm"  # r: edge on the left, g: edge on top (rg8unorm is no storage format)
WEIGHTS = "rgba8unorm"  # rg: the top edge's areas, ba: the left edge's


class _SmaaPass(Pass):
    uses_scene = False
    uses_view = False
    entry = ""
    source = ""

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, f"smaa {self.entry}", ["common.wgsl", self.source], self.entry
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)


class SmaaEdgesPass(_SmaaPass):
    entry, source = "cs_smaa_edges", "smaa_edges.wgsl"
    inputs = (Slot("ldr", SlotKind.SAMPLED, "sRGB-encoded display image", format=LDR,
                   var="image"),)  # fmt: skip
    outputs = (Slot("edges", SlotKind.STORAGE, "luma edges left / top", format=EDGES),)


class SmaaWeightsPass(_SmaaPass):
    entry, source = "cs_smaa_weights", "smaa_weights.wgsl"
    inputs = (Slot("edges", SlotKind.SAMPLED, "luma edges", format=EDGES),)
    outputs = (Slot("weights", SlotKind.STORAGE, "blending weights", format=WEIGHTS),)


class SmaaBlendPass(_SmaaPass):
    entry, source = "cs_smaa_blend", "smaa_blend.wgsl"
    inputs = (
        Slot("ldr", SlotKind.SAMPLED, "sRGB-encoded display image", format=LDR, var="image"),
        Slot("weights", SlotKind.SAMPLED, "blending weights", format=WEIGHTS),
    )
    outputs = (Slot("ldr", SlotKind.STORAGE, "the antialiased display image", format=LDR),)
