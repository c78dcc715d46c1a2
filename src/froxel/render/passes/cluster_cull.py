"""Clustered light assignment: per froxel cluster, the local lights whose sphere (and spot
cone) may touch its AABB (shaders/cluster_cull.wgsl), counted, prefix-summed, then written.
The lists do not depend on the depth buffer, so transparent surfaces can use them too."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from froxel.gpu.layouts import CONSTANTS
from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.cluster_bounds import ClusterOptions
from froxel.render.passes.light_lists import LIST_LIBRARY, ListScan, list_outputs

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

WORKGROUP = CONSTANTS["CLUSTER_WORKGROUP"]


class ClusterCullPass(Pass):
    inputs = (
        Slot("grid", SlotKind.UNIFORM, "from cluster_bounds", binding=8),
        Slot("cluster_bounds", SlotKind.BUFFER, "from cluster_bounds", binding=0),
        Slot("light_bounds", SlotKind.BUFFER, "from light_setup", binding=1),
    )
    Options = ClusterOptions
    options: ClusterOptions

    def __init__(self, options: ClusterOptions | dict | None = None) -> None:
        super().__init__(options)
        self.outputs = list_outputs(self.options.cells)

    def setup(self, shared: SharedResources) -> None:
        self.layout = self.io_layout(shared.device)
        sources = [*LIST_LIBRARY, "cluster_cull.wgsl"]
        self.count = ComputeKernel(
            shared,
            "cluster cull (count)",
            sources,
            "cs_cluster_cull",
            self.layout,
            {"WRITE_LISTS": False},
        )
        self.write = ComputeKernel(
            shared,
            "cluster cull (write)",
            sources,
            "cs_cluster_cull",
            self.layout,
            {"WRITE_LISTS": True},
        )
        self.scan = ListScan(shared, self.layout)

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        ListScan.reset_stats(ctx, res)
        groups = (math.prod(self.options.grid) + WORKGROUP - 1) // WORKGROUP
        io = self.io_bind_group(ctx, res, self.layout)
        scene = ctx.scene.bind_group
        cp = ctx.compute_pass()
        self.count.dispatch(cp, scene, io, groups)
        self.scan.dispatch(cp, scene, io)
        self.write.dispatch(cp, scene, io, groups)
        cp.end()
