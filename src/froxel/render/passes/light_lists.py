"""What tiled and clustered shading share: the light grid uniform, the I/O rows of cell bounds
and light lists, and sizes derived from the view."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from froxel.gpu.layouts import CLUSTER_BOUNDS, COLUMN_PLANES, CONSTANTS, LIGHT_BOUNDS, LIGHT_GRID
from froxel.gpu.shaders import Source
from froxel.render.compute import SCENE_LIBRARY
from froxel.render.graph import Extent, Lifetime, Sizes, Slot, SlotKind

STAT_COUNT = CONSTANTS["CULL_STAT_COUNT"]
TILE_SIZE = CONSTANTS["TILE_SIZE"]

GRID_LIBRARY: tuple[Source, ...] = (*SCENE_LIBRARY, "culling.wgsl", "light_grid.wgsl")

CellCount = Callable[[Extent], int]

GRID_INPUT = Slot("grid", SlotKind.UNIFORM, "the light grid", wgsl_type="LightGrid")


def light_bounds_bytes(sizes: Sizes) -> int:
    return LIGHT_BOUNDS.size * sizes.local_lights


def tile_dims(extent: Extent) -> tuple[int, int]:
    return math.ceil(extent.width / TILE_SIZE), math.ceil(extent.height / TILE_SIZE)


def tile_count(extent: Extent) -> int:
    x, y = tile_dims(extent)
    return x * y


def bounds_outputs(cells: CellCount, columns: CellCount, *, persistent: bool) -> tuple[Slot, ...]:
    """The rows a cell-bounds pass (tiles or clusters) writes."""
    lifetime = Lifetime.PERSISTENT if persistent else Lifetime.TRANSIENT
    return (
        dataclasses.replace(GRID_INPUT, buffer_size=lambda s: LIGHT_GRID.size),
        Slot(
            "cell_bounds",
            SlotKind.BUFFER,
            "view-space box of each cell",
            wgsl_type="array<ClusterBounds>",
            lifetime=lifetime,
            buffer_size=lambda s: CLUSTER_BOUNDS.size * cells(s),
        ),
        Slot(
            "column_planes",
            SlotKind.BUFFER,
            "side planes of each tile column",
            wgsl_type="array<ColumnPlanes>",
            lifetime=lifetime,
            buffer_size=lambda s: COLUMN_PLANES.size * columns(s),
        ),
    )


def list_outputs(cells: CellCount) -> tuple[Slot, ...]:
    """The rows the light-culling pass writes."""
    return (
        Slot(
            "cell_ranges",
            SlotKind.BUFFER,
            "per cell: offset into cell_lights, count",
            wgsl_type="array<CellRange>",
            buffer_size=lambda s: 8 * cells(s),
        ),
        Slot(
            "cell_lights",
            SlotKind.BUFFER,
            "light indices of all cells",
            wgsl_type="array<u32>",
            buffer_size=lambda s: 4 * s.light_list,
        ),
        Slot(
            "cull_stats",
            SlotKind.BUFFER,
            "total, max, overflow, non-empty cells",
            wgsl_type="array<atomic<u32>, CULL_STAT_COUNT>",
            buffer_size=lambda s: 4 * STAT_COUNT,
        ),
    )


# What a shading pass reads of the light lists (lights_culled.wgsl).
CELL_RANGES_INPUT = Slot(
    "cell_ranges", SlotKind.BUFFER, "per cell: offset, count", wgsl_type="array<vec2u>"
)


def list_inputs() -> tuple[Slot, ...]:
    """The rows a shading pass reads (lights_culled.wgsl)."""
    return (
        GRID_INPUT,
        CELL_RANGES_INPUT,
        Slot("cell_lights", SlotKind.BUFFER, "light indices", wgsl_type="array<u32>"),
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
