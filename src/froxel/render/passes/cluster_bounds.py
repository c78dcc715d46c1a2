"""The froxel grid: screen tiles x exponential depth slices, and each cluster's view-space
AABB. The AABB kernel reruns only when the projection, size or depth range changes."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Extent, Pass, PassOptions, Resources
from froxel.render.passes.light_lists import GRID_LIBRARY, bounds_outputs, pack_grid

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


@dataclass(frozen=True)
class ClusterOptions(PassOptions):
    """The froxel grid: square screen tiles of ``tile_size`` pixels, ``slices`` depth slices."""

    tile_size: int = 32
    slices: int = 32

    def __post_init__(self) -> None:
        if not (4 <= self.tile_size <= 4096 and 1 <= self.slices <= 256):
            raise ValueError(
                f"cluster tile_size must be 4..4096 px and slices 1..256, not "
                f"{self.tile_size}, {self.slices}"
            )

    def dims(self, extent: Extent) -> tuple[int, int, int]:
        return (
            math.ceil(extent.width / self.tile_size),
            math.ceil(extent.height / self.tile_size),
            self.slices,
        )

    def cells(self, extent: Extent) -> int:
        return math.prod(self.dims(extent))

    def columns(self, extent: Extent) -> int:
        x, y, _ = self.dims(extent)
        return x * y


def depth_range(ctx: FrameContext) -> tuple[float, float]:
    """The slices' depth range: from the camera's near plane to the scene's farthest point,
    both rounded out to powers of two so that moving the camera rarely changes them."""
    view = ctx.view
    near = max(view.near, 1e-4)
    far = near * 1024.0
    bounds = ctx.require_scene().bounds
    if bounds is not None:
        lo, hi = bounds
        corners = np.array(
            [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        depth = -(corners @ view.view_matrix.T)[:, 2]
        far = max(float(depth.max()), near * 2.0)
    if view.far is not None:
        far = min(far, view.far)
    far = 2.0 ** math.ceil(math.log2(max(far, near * 2.0)))
    near = max(2.0 ** math.floor(math.log2(near)), far / 65536.0)
    return near, far


class ClusterBoundsPass(Pass):
    Options = ClusterOptions
    options: ClusterOptions

    def __init__(self, options: ClusterOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        self.outputs = bounds_outputs(o.cells, o.columns, persistent=True)
        self._key: tuple[Any, ...] | None = None

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "cluster bounds", [*GRID_LIBRARY, "cluster_bounds.wgsl"],
            "cs_cluster_bounds",
        )  # fmt: skip

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        dims = self.options.dims(ctx.extent)
        near, far = depth_range(ctx)
        size = float(self.options.tile_size)
        scene = ctx.require_scene()
        grid = pack_grid(
            dims, (size, size), near, far, ctx.sizes.light_list, scene.directional_count
        )
        ctx.device.queue.write_buffer(res.buffer("grid"), 0, grid.tobytes())
        view = ctx.view
        key = (
            view.jittered_proj.tobytes(),
            (view.width, view.height),
            near,
            far,
            id(res.buffer("cell_bounds")),
        )
        if key == self._key:
            return
        self._key = key
        self.kernel.run(ctx, res, (math.prod(dims) + 63) // 64)
