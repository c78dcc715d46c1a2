"""Float64 reference for light culling: which local lights reach each pixel, and which grid
cell a pixel belongs to (KHR_lights_punctual falloff and cone; Olsson et al. 2012 slices)."""

from __future__ import annotations

import numpy as np

# A light "reaches" a point when each factor of its contribution clears this: contributions
# below it are at float32 rounding level of the GPU's own evaluation near the boundary.
REACH_EPSILON = 1e-4


def lights_reaching(
    lights: np.ndarray,
    position: np.ndarray,
    normal: np.ndarray,
    first_local: int,
    *,
    facing: bool = True,
) -> np.ndarray:
    """Boolean (pixels, local lights): light j (packed index first_local + j) adds non-zero
    radiance at pixel i. ``lights`` is the packed GPU Light array (froxel.gpu.layouts.LIGHT).
    ``facing`` False drops the surface-orientation term: the lights whose range and cone
    contain the point, all that culling by position can know."""
    local = lights[first_local:]
    p = position.reshape(-1, 3).astype(np.float64)
    n = normal.reshape(-1, 3).astype(np.float64)
    to_light = local["position"].astype(np.float64)[None, :, :] - p[:, None, :]
    d2 = np.einsum("ijk,ijk->ij", to_light, to_light)
    d = np.sqrt(d2)
    L = to_light / np.maximum(d, 1e-30)[..., None]
    rng = local["range"].astype(np.float64)[None, :]
    radius = local["influence_radius"].astype(np.float64)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        window = np.where(
            rng > 0, 1.0 - (d / np.where(rng > 0, rng, 1.0)) ** 4, 1.0 - d2 / radius**2
        )
    cd = np.einsum("jk,ijk->ij", local["direction"].astype(np.float64), -L)
    cone = cd * local["spot_scale"][None, :] + local["spot_offset"][None, :]
    is_spot = (local["kind"] == 2)[None, :]
    cone_ok = ~is_spot | (cone > REACH_EPSILON)
    NoL = np.einsum("ik,ijk->ij", n, L)
    facing_ok = NoL > REACH_EPSILON if facing else True
    return (window > REACH_EPSILON) & cone_ok & facing_ok


def pixel_cells(grid: np.ndarray, view_depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cell index of each pixel (pixel centres), and of its neighbouring depth slice where the
    pixel lies within float rounding of a slice boundary (else the same cell)."""
    h, w = view_depth.shape
    dims = grid["dims"].astype(np.int64)
    tile = grid["tile_size"].astype(np.float64)
    ys, xs = np.mgrid[0:h, 0:w]
    tx = np.minimum(((xs + 0.5) / tile[0]).astype(np.int64), dims[0] - 1)
    ty = np.minimum(((ys + 0.5) / tile[1]).astype(np.int64), dims[1] - 1)
    if dims[2] <= 1:
        cell = ty * dims[0] + tx
        return cell.ravel(), cell.ravel()
    s = np.log(np.maximum(view_depth.astype(np.float64), 1e-30)) * float(
        grid["slice_scale"]
    ) + float(grid["slice_bias"])
    z = np.clip(np.floor(s), 0, dims[2] - 1).astype(np.int64)
    frac = s - np.floor(s)
    neighbour = np.where(frac < 1e-3, z - 1, np.where(frac > 1 - 1e-3, z + 1, z))
    neighbour = np.clip(neighbour, 0, dims[2] - 1)
    cell = (z * dims[1] + ty) * dims[0] + tx
    other = (neighbour * dims[1] + ty) * dims[0] + tx
    return cell.ravel(), other.ravel()


def missing_lights(
    reaching: np.ndarray,
    cells: np.ndarray,
    other_cells: np.ndarray,
    cell_ranges: np.ndarray,
    cell_lights: np.ndarray,
    first_local: int,
) -> list[tuple[int, int]]:
    """(pixel, local light) pairs that reach the pixel but are in neither candidate cell's list."""
    lists: dict[int, set[int]] = {}

    def listed(c: int) -> set[int]:
        if c not in lists:
            offset, count = (int(v) for v in cell_ranges[c])
            lists[c] = {int(v) - first_local for v in cell_lights[offset : offset + count]}
        return lists[c]

    missing = []
    for pixel, light in zip(*np.nonzero(reaching), strict=True):
        if light not in listed(int(cells[pixel])) and light not in listed(int(other_cells[pixel])):
            missing.append((int(pixel), int(light)))
    return missing
