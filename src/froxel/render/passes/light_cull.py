"""Light assignment to grid cells (tiles or clusters), light by light: count, prefix-sum,
write (shaders/light_lists.wgsl, scan.wgsl). The cluster lists do not depend on the depth
buffer, so transparent surfaces can use them too."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from froxel.gpu.shaders import Source
from froxel.render.compute import ComputeKernel
from froxel.render.graph import Extent, Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.cluster_bounds import ClusterOptions
from froxel.render.passes.light_lists import (
    GRID_INPUT,
    GRID_LIBRARY,
    STAT_COUNT,
    list_outputs,
    tile_count,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

MAX_GROUPS = 65535
SPREAD = 4096  # workgroups worth having in flight for light assignment
SCAN_BLOCK = 1024  # cells per prefix-sum block (scan.wgsl: SCAN_LANES * SCAN_PER_LANE)


@dataclass(frozen=True)
class LightCullOptions(PassOptions):
    """``clusters`` None: 16x16-pixel tiles; else the cluster grid's options."""

    clusters: ClusterOptions | None = None

    def cells(self, extent: Extent) -> int:
        return tile_count(extent) if self.clusters is None else self.clusters.cells(extent)


class LightCullPass(Pass):
    inputs = (
        GRID_INPUT,
        Slot(
            "cell_bounds",
            SlotKind.BUFFER,
            "view-space box per cell",
            wgsl_type="array<ClusterBounds>",
        ),
        Slot(
            "column_planes",
            SlotKind.BUFFER,
            "side planes per tile column",
            wgsl_type="array<ColumnPlanes>",
        ),
        Slot("light_bounds", SlotKind.BUFFER, "from light_setup", wgsl_type="array<LightBounds>"),
    )
    Options = LightCullOptions
    options: LightCullOptions
    # The light-list kernels (a variant under study may swap in its own source).
    LIST_SOURCE: Source = "light_lists.wgsl"

    def __init__(self, options: LightCullOptions | dict | None = None) -> None:
        super().__init__(options)
        cells = self.options.cells
        self.outputs = list_outputs(cells)
        self.internals = (
            Slot(
                "scan_blocks",
                SlotKind.BUFFER,
                "prefix-sum block totals",
                var="block_sums",
                wgsl_type="array<u32>",
                buffer_size=lambda s: 4 * max(1, -(-cells(s) // SCAN_BLOCK)),
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        lists = [*GRID_LIBRARY, self.LIST_SOURCE]
        self.count = ComputeKernel(
            shared, self, "light cull (count)", lists, "cs_light_cull", {"WRITE_LISTS": False}
        )
        scan = [*lists, "scan.wgsl"]
        self.scan_blocks = ComputeKernel(shared, self, "scan blocks", scan, "cs_scan_blocks")
        self.scan_sums = ComputeKernel(shared, self, "scan block sums", scan, "cs_scan_sums")
        self.scan_apply = ComputeKernel(shared, self, "scan apply", scan, "cs_scan_apply")
        self.write = ComputeKernel(
            shared, self, "light cull (write)", lists, "cs_light_cull", {"WRITE_LISTS": True}
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        cells = self.options.cells(ctx.extent)
        if cells > SCAN_BLOCK * SCAN_BLOCK:
            raise ValueError(
                f"a light grid of {cells} cells is more than the prefix sum's "
                f"{SCAN_BLOCK * SCAN_BLOCK}: use larger cluster tiles"
            )
        # Counters are reset from the host before the dispatches, never inside a kernel.
        ctx.encoder.clear_buffer(res.buffer("cell_ranges"))
        ctx.device.queue.write_buffer(
            res.buffer("cull_stats"), 0, np.zeros(STAT_COUNT, np.uint32).tobytes()
        )
        # Workgroups per local light, in rows of at most 65535 (the dispatch limit): with few
        # lights, several share each light's cells, so that about SPREAD workgroups run.
        local = ctx.require_scene().local_light_count
        gx = min(local, MAX_GROUPS)
        gy = (local + MAX_GROUPS - 1) // MAX_GROUPS
        gz = max(1, min(64, SPREAD // max(local, 1)))
        cp = ctx.compute_pass()
        self.count.dispatch(cp, ctx, res, gx, gy, gz)
        blocks = (cells + SCAN_BLOCK - 1) // SCAN_BLOCK
        self.scan_blocks.dispatch(cp, ctx, res, blocks)
        self.scan_sums.dispatch(cp, ctx, res, 1)
        self.scan_apply.dispatch(cp, ctx, res, (cells + 255) // 256)
        self.write.dispatch(cp, ctx, res, gx, gy, gz)
        cp.end()
