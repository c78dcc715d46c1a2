"""Tile grid for tiled shading: per 16x16 screen tile, its depth range from the depth buffer
and the view-space box and side planes of its frustum (shaders/tile_bounds.wgsl)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.light_lists import (
    GRID_LIBRARY,
    TILE_SIZE,
    bounds_outputs,
    pack_grid,
    tile_count,
    tile_dims,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


class TileBoundsPass(Pass):
    inputs = (
        Slot(
            "depth",
            SlotKind.SAMPLED,
            "scene depth (pre-pass or G-buffer)",
            format="depth32float",
            var="depth_texture",
        ),
    )
    outputs = bounds_outputs(tile_count, tile_count, persistent=False)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "tile bounds", [*GRID_LIBRARY, "tile_bounds.wgsl"], "cs_tile_bounds"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        tx, ty = tile_dims(ctx.extent)
        grid = pack_grid(
            (tx, ty, 1),
            (TILE_SIZE, TILE_SIZE),
            1.0,
            1.0,
            ctx.sizes.light_list,
            ctx.require_scene().directional_count,
        )
        ctx.device.queue.write_buffer(res.buffer("grid"), 0, grid.tobytes())
        self.kernel.run(ctx, res, tx, ty)
