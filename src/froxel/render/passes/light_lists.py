"""What tiled and clustered shading share: the light grid uniform, the I/O rows of cell bounds
and light lists, and sizes derived from the view."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from froxel.gpu.layouts import CLUSTER_BOUNDS, COLUMN_PLANES, CONSTANTS, LIGHT_BOUNDS, LIGHT_GRID
from froxel.render.compute import SCENE_LIBRARY
from froxel.render.graph import Slot, SlotKind, View

STAT_COUNT = CONSTANTS["CULL_STAT_COUNT"]
TILE_SIZE = CONSTANTS["TILE_SIZE"]

GRID_LIBRARY: tuple[str, ...] = (*SCENE_LIBRARY, "culling.wgsl", "light_grid.wgsl")

CellCount = Callable[[View], int]


def light_bounds_bytes(view: View) -> int:
    return LIGHT_BOUNDS.size * view.light_slots


def tile_dims(view: View) -> tuple[int, int]:
    return math.ceil(view.width / TILE_SIZE), math.ceil(view.height / TILE_SIZE)


def tile_count(view: View) -> int:
    x, y = tile_dims(view)
    return x * y


def bounds_outputs(cells: CellCount, columns: CellCount, *, persistent: bool) -> tuple[Slot, ...]:
    """The rows a cell-bounds pass (tiles or clusters) writes."""
    return (
        Slot(
            "grid",
            SlotKind.UNIFORM,
            "the light grid",
            binding=8,
            buffer_size=lambda v: LIGHT_GRID.size,
        ),
        Slot(
            "cell_bounds",
            SlotKind.BUFFER,
            "view-space box of each cell",
            binding=2,
            persistent=persistent,
            buffer_size=lambda v: CLUSTER_BOUNDS.size * cells(v),
        ),
        Slot(
            "column_planes",
            SlotKind.BUFFER,
            "side planes of each tile column",
            binding=3,
            persistent=persistent,
            buffer_size=lambda v: COLUMN_PLANES.size * columns(v),
        ),
    )


def list_outputs(cells: CellCount) -> tuple[Slot, ...]:
    """The rows the light-culling pass writes."""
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
