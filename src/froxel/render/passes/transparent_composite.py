"""The transparent layers of the ``oit`` and ``exact`` modes over the opaque frame, per pixel in
compute (shaders/transparent_composite.wgsl): weighted blended OIT resolved, or each pixel's
linked list sorted and composited, with its order-independent fallback for what the lists do not
hold (docs/transparency.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.transparent import REVEALAGE_FORMAT

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

# mode -> (shader file, entry point)
COMPOSITES = {
    "oit": ("transparent_composite.wgsl", "cs_weighted"),
    "exact": ("transparent_composite_lists.wgsl", "cs_exact"),
}


@dataclass(frozen=True)
class CompositeOptions(ShadingOptions):
    mode: Literal["oit", "exact"] = "oit"
    accum_format: Literal["rgba32float", "rgba16float"] = "rgba32float"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.mode not in COMPOSITES:
            raise ValueError(f"the composite resolves oit or exact, not {self.mode!r}")


class TransparentCompositePass(Pass):
    uses_scene = False
    uses_view = False
    Options = CompositeOptions
    options: CompositeOptions

    def __init__(self, options: CompositeOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        inputs = [
            Slot(
                "radiance",
                SlotKind.SAMPLED,
                "the opaque frame",
                format=o.hdr_format,
                var="opaque",
            ),
            Slot("accum", SlotKind.SAMPLED, "weighted sums", format=o.accum_format),
            Slot("revealage", SlotKind.SAMPLED, "coverage left", format=REVEALAGE_FORMAT),
        ]
        if o.mode == "exact":
            inputs += [
                Slot("heads", SlotKind.BUFFER, "list heads", wgsl_type="array<u32>"),
                Slot("nodes", SlotKind.BUFFER, "fragment pool", wgsl_type="array<FragmentNode>"),
                # Read-write: the composite counts the fragments past TRANSPARENCY_LAYERS.
                Slot(
                    "stats",
                    SlotKind.BUFFER,
                    "statistics",
                    wgsl_type="array<atomic<u32>, TRANSPARENCY_STAT_COUNT>",
                    access="read_write",
                ),
            ]
        self.inputs = tuple(inputs)
        self.outputs = (
            Slot(
                "radiance",
                SlotKind.STORAGE,
                "the frame with its transparent surfaces",
                format=o.hdr_format,
                var="radiance_out",
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        mode = self.options.mode
        source, entry = COMPOSITES[mode]
        self.kernel = ComputeKernel(
            shared,
            self,
            f"transparent composite ({mode})",
            ["generated/layouts.wgsl", "common.wgsl", "transparency.wgsl", source],
            entry,
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
