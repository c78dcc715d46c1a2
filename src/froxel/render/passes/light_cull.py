"""Light assignment to grid cells (tiles or clusters), light by light: count, prefix-sum,
write (shaders/light_lists.wgsl, scan.wgsl). The cluster lists do not depend on the depth
buffer, so transparent surfaces can use them too."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from froxel.gpu.layouts import CONSTANTS
from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind, View
from froxel.render.passes.light_lists import GRID_LIBRARY, STAT_COUNT, list_outputs, tile_count

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

WORKGROUP = CONSTANTS["CULL_WORKGROUP"]


@dataclass(frozen=True)
class LightCullOptions(PassOptions):
    """``grid`` None: 16x16-pixel tiles; else the cluster grid (tiles across, down, slices)."""

    grid: tuple[int, int, int] | None = None

    def cells(self, view: View) -> int:
        return tile_count(view) if self.grid is None else math.prod(self.grid)


class LightCullPass(Pass):
    inputs = (
        Slot("grid", SlotKind.UNIFORM, "the light grid", binding=8),
        Slot("cell_bounds", SlotKind.BUFFER, "view-space box per cell", binding=2),
        Slot("column_planes", SlotKind.BUFFER, "side planes per tile column", binding=3),
        Slot("light_bounds", SlotKind.BUFFER, "from light_setup", binding=1),
    )
    Options = LightCullOptions
    options: LightCullOptions

    def __init__(self, options: LightCullOptions | dict | None = None) -> None:
        super().__init__(options)
        self.outputs = list_outputs(self.options.cells)

    def setup(self, shared: SharedResources) -> None:
        self.layout = self.io_layout(shared.device)
        lists = [*GRID_LIBRARY, "light_lists.wgsl"]
        self.count = ComputeKernel(
            shared,
            "light cull (count)",
            lists,
            "cs_light_cull",
            self.layout,
            {"WRITE_LISTS": False},
        )
        self.scan = ComputeKernel(
            shared, "light list scan", [*lists, "scan.wgsl"], "cs_scan", self.layout
        )
        self.write = ComputeKernel(
            shared, "light cull (write)", lists, "cs_light_cull", self.layout, {"WRITE_LISTS": True}
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        # Counters are reset from the host before the dispatches, never inside a kernel.
        ctx.encoder.clear_buffer(res.buffer("cell_ranges"))
        ctx.device.queue.write_buffer(
            res.buffer("cull_stats"), 0, np.zeros(STAT_COUNT, np.uint32).tobytes()
        )
        local = ctx.scene.light_count - ctx.scene.directional_count
        groups = (local + WORKGROUP - 1) // WORKGROUP
        io = self.io_bind_group(ctx, res, self.layout)
        scene = ctx.scene.bind_group
        cp = ctx.compute_pass()
        self.count.dispatch(cp, scene, io, groups)
        self.scan.dispatch(cp, scene, io, 1)
        self.write.dispatch(cp, scene, io, groups)
        cp.end()
