"""Per frame, the view-space bounds of every local light for the culling kernels."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.render.compute import SCENE_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.light_lists import light_bounds_bytes

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


class LightSetupPass(Pass):
    outputs = (
        Slot(
            "light_bounds",
            SlotKind.BUFFER,
            "view-space sphere (and cone) of each local light",
            wgsl_type="array<LightBounds>",
            buffer_size=light_bounds_bytes,
        ),
    )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "light setup", [*SCENE_LIBRARY, "light_setup.wgsl"], "cs_light_setup"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        local = ctx.require_scene().local_light_count
        if local:
            self.kernel.run(ctx, res, (local + 63) // 64)
