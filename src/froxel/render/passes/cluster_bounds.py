"""The froxel grid: screen tiles x exponential depth slices, and each cluster's view-space
AABB. The AABB kernel reruns only when the projection, size or depth range changes."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, View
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

    def dims(self, view: View) -> tuple[int, int, int]:
        return (
            math.ceil(view.width / self.tile_size),
            math.ceil(view.height / self.tile_size),
            self.slices,
        )

    def cells(self, view: View) -> int:
        return math.prod(self.dims(view))

    def columns(self, view: View) -> int:
        x, y, _ = self.dims(view)
        return x * y


def depth_range(ctx: FrameContext) -> tuple[float, float]:
    """The slices' depth range: from the camera's near plane to the scene's farthest point,
    both rounded out to powers of two so that moving the camera rarely changes them."""
    assert ctx.camera is not None
    near = max(ctx.camera.camera.znear, 1e-4)
    far = near * 1024.0
    bounds = ctx.scene.bounds
    if bounds is not None:
        lo, hi = bounds
        corners = np.array(
            [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        view = np.linalg.inv(ctx.camera.world)
        depth = -(corners @ view.T)[:, 2]
        far = max(float(depth.max()), near * 2.0)
    if ctx.camera.camera.zfar is not None:
        far = min(far, ctx.camera.camera.zfar)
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
        self.layout = self.io_layout(shared.device)
        self.kernel = ComputeKernel(
            shared,
            "cluster bounds",
            [*GRID_LIBRARY, "cluster_bounds.wgsl"],
            "cs_cluster_bounds",
            self.layout,
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        assert ctx.frame is not None
        dims = self.options.dims(ctx.view)
        near, far = depth_range(ctx)
        size = float(self.options.tile_size)
        grid = pack_grid(
            dims, (size, size), near, far, ctx.view.light_capacity, ctx.scene.directional_count
        )
        ctx.device.queue.write_buffer(res.buffer("grid"), 0, grid.tobytes())
        key = (ctx.frame["proj"].tobytes(), ctx.view, near, far, id(res.buffer("cell_bounds")))
        if key == self._key:
            return
        self._key = key
        cp = ctx.compute_pass()
        self.kernel.dispatch(
            cp,
            ctx.scene.bind_group,
            self.io_bind_group(ctx, res, self.layout),
            (math.prod(dims) + 63) // 64,
        )
        cp.end()
