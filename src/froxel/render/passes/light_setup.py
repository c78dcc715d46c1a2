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
            binding=0,
            buffer_size=light_bounds_bytes,
        ),
    )

    def setup(self, shared: SharedResources) -> None:
        self.layout = self.io_layout(shared.device)
        self.kernel = ComputeKernel(
            shared,
            "light setup",
            [*SCENE_LIBRARY, "light_setup.wgsl"],
            "cs_light_setup",
            self.layout,
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        local = ctx.scene.light_count - ctx.scene.directional_count
        if local == 0:
            return
        cp = ctx.compute_pass()
        self.kernel.dispatch(
            cp, ctx.scene.bind_group, self.io_bind_group(ctx, res, self.layout), (local + 63) // 64
        )
        cp.end()
