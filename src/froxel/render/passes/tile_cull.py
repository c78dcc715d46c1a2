"""Tiled light culling: per 16x16 screen tile, the local lights that may reach the tile's
depth range (shaders/tile_cull.wgsl), as lists counted, prefix-summed, then written."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind, View
from froxel.render.passes.light_lists import (
    LIST_LIBRARY,
    TILE_SIZE,
    ListScan,
    grid_slot,
    list_outputs,
    pack_grid,
    tile_dims,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


def _tiles(view: View) -> int:
    x, y = tile_dims(view)
    return x * y


class TileCullPass(Pass):
    inputs = (
        Slot(
            "depth",
            SlotKind.SAMPLED,
            "scene depth (pre-pass or G-buffer)",
            format="depth32float",
            binding=0,
        ),
        Slot("light_bounds", SlotKind.BUFFER, "from light_setup", binding=1),
    )
    outputs = (grid_slot("16x16-pixel tiles, one depth slice"), *list_outputs(_tiles))

    def setup(self, shared: SharedResources) -> None:
        self.layout = self.io_layout(shared.device)
        sources = [*LIST_LIBRARY, "tile_cull.wgsl"]
        self.count = ComputeKernel(
            shared,
            "tile cull (count)",
            sources,
            "cs_tile_cull",
            self.layout,
            {"WRITE_LISTS": False},
        )
        self.write = ComputeKernel(
            shared, "tile cull (write)", sources, "cs_tile_cull", self.layout, {"WRITE_LISTS": True}
        )
        self.scan = ListScan(shared, self.layout)

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        tx, ty = tile_dims(ctx.view)
        grid = pack_grid(
            (tx, ty, 1),
            (TILE_SIZE, TILE_SIZE),
            1.0,
            1.0,
            ctx.view.light_capacity,
            ctx.scene.directional_count,
        )
        ctx.device.queue.write_buffer(res.buffer("grid"), 0, grid.tobytes())
        ListScan.reset_stats(ctx, res)
        io = self.io_bind_group(ctx, res, self.layout)
        scene = ctx.scene.bind_group
        cp = ctx.compute_pass()
        self.count.dispatch(cp, scene, io, tx, ty)
        self.scan.dispatch(cp, scene, io)
        self.write.dispatch(cp, scene, io, tx, ty)
        cp.end()
