"""The opaque frame that transmissive surfaces refract (KHR_materials_transmission), as a mip
chain sampled by roughness like the Khronos Sample Renderer's transmission framebuffer
(docs/transparency.md, "Transmission"): ``TransmissionCopyPass`` copies the opaque radiance
into mip 0, ``TransmissionMipsPass`` fills every further level with a 2x2 box filter, one
dispatch per level (the chain's length follows the frame's size). See
shaders/transmission_source.wgsl."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

SOURCE_FORMAT = "rgba16float"  # filterable on every adapter, whatever the HDR target's format
SOURCE_FILE = "transmission_source.wgsl"


class TransmissionCopyPass(Pass):
    """Mip 0 of the transmission source: the opaque frame (with its background)."""

    uses_scene = False
    uses_view = False
    Options = ShadingOptions
    options: ShadingOptions

    def __init__(self, options: ShadingOptions | dict | None = None) -> None:
        super().__init__(options)
        self.inputs = (
            Slot(
                "radiance",
                SlotKind.SAMPLED,
                "pre-exposed radiance of the opaque frame",
                format=self.options.hdr_format,
                var="source_level",  # the name the mips pass reads its level by
            ),
        )
        self.outputs = (
            Slot(
                "source",
                SlotKind.STORAGE,
                "the opaque frame in mip 0 of a full chain",
                format=SOURCE_FORMAT,
                var="destination",
                mips=0,
                mip=0,
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "transmission copy", ["common.wgsl", SOURCE_FILE], "cs_copy"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)


class TransmissionMipsPass(Pass):
    """Mips 1.. of the transmission source, each the 2x2 mean of the level above."""

    uses_scene = False
    uses_view = False
    inputs = (
        Slot(
            "source",
            SlotKind.SAMPLED,
            "the chain with mip 0 written",
            format=SOURCE_FORMAT,
            var="source_level",
            mip=0,
        ),
    )
    outputs = (
        Slot(
            "source",
            SlotKind.STORAGE,
            "the whole chain",
            format=SOURCE_FORMAT,
            var="destination",
            inout=True,
            mip=1,
        ),
    )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "transmission mips", ["common.wgsl", SOURCE_FILE], "cs_downsample"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        texture = res.texture("source")
        cp = ctx.compute_pass()
        for level in range(1, texture.mip_level_count):
            w = max(1, texture.width >> level)
            h = max(1, texture.height >> level)
            rebound = res.at_mips({"source_level": level - 1, "destination": level})
            self.kernel.dispatch(cp, ctx, rebound, (w + 7) // 8, (h + 7) // 8)
        cp.end()
