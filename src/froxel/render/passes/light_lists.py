"""What tiled and clustered light culling share: the I/O rows of a light grid's lists, the
prefix-sum kernel that turns counts into offsets, and the grid uniform."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.layouts import CONSTANTS, LIGHT_BOUNDS, LIGHT_GRID
from froxel.render.compute import SCENE_LIBRARY, ComputeKernel
from froxel.render.graph import Slot, SlotKind, View

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.graph import Resources
    from froxel.render.shared import SharedResources

STAT_COUNT = CONSTANTS["CULL_STAT_COUNT"]
TILE_SIZE = CONSTANTS["TILE_SIZE"]

LIST_LIBRARY: tuple[str, ...] = (
    *SCENE_LIBRARY,
    "culling.wgsl",
    "light_grid.wgsl",
    "light_lists.wgsl",
)


def light_bounds_bytes(view: View) -> int:
    return LIGHT_BOUNDS.size * view.light_slots


def grid_slot(description: str) -> Slot:
    return Slot(
        "grid", SlotKind.UNIFORM, description, binding=8, buffer_size=lambda v: LIGHT_GRID.size
    )


def list_outputs(cells: Any) -> tuple[Slot, ...]:
    """The rows every culling pass writes; ``cells(view)`` is its number of grid cells."""
    return (
        Slot(
            "cell_ranges",
            SlotKind.BUFFER,
            "per cell: offset into cell_lights, count",
            binding=9,
            buffer_size=lambda v: 8 * cells(v),
        ),
        Slot(
            "cell_lights",
            SlotKind.BUFFER,
            "light indices of all cells",
            binding=10,
            buffer_size=lambda v: 4 * v.light_capacity,
        ),
        Slot(
            "cull_stats",
            SlotKind.BUFFER,
            "total, max, overflow, non-empty cells",
            binding=11,
            buffer_size=lambda v: 4 * STAT_COUNT,
        ),
    )


def list_inputs() -> tuple[Slot, ...]:
    """The rows a shading pass reads (lights_culled.wgsl)."""
    return (
        Slot("grid", SlotKind.UNIFORM, "the light grid", binding=8),
        Slot("cell_ranges", SlotKind.BUFFER, "per cell: offset, count", binding=9),
        Slot("cell_lights", SlotKind.BUFFER, "light indices", binding=10),
    )


def tile_dims(view: View) -> tuple[int, int]:
    return math.ceil(view.width / TILE_SIZE), math.ceil(view.height / TILE_SIZE)


def pack_grid(
    dims: tuple[int, int, int],
    tile_size: tuple[float, float],
    depth_near: float,
    depth_far: float,
    capacity: int,
    first_local: int,
) -> np.ndarray:
    g = LIGHT_GRID.zeros()
    x, y, z = dims
    g["dims"] = (x, y, z, x * y * z)
    g["tile_size"] = tile_size
    if z > 1:
        ratio = math.log(depth_far / depth_near)
        g["slice_scale"] = z / ratio
        g["slice_bias"] = -z * math.log(depth_near) / ratio
    g["depth_near"] = depth_near
    g["depth_far"] = depth_far
    g["capacity"] = capacity
    g["first_local"] = first_local
    return g


class ListScan:
    """Counts -> exclusive offsets over all cells (one workgroup), and the stats reset."""

    def __init__(self, shared: SharedResources, io_layout: Any) -> None:
        self.kernel = ComputeKernel(
            shared, "light list scan", [*LIST_LIBRARY, "scan.wgsl"], "cs_scan", io_layout
        )

    @staticmethod
    def reset_stats(ctx: FrameContext, res: Resources) -> None:
        # Counters are reset from the host before the dispatches, never inside a kernel.
        ctx.device.queue.write_buffer(
            res.buffer("cull_stats"), 0, np.zeros(STAT_COUNT, np.uint32).tobytes()
        )

    def dispatch(self, cp: Any, scene_group: Any, io_group: Any) -> None:
        self.kernel.dispatch(cp, scene_group, io_group, 1)
