"""Keys and plausibility checks of the image-based-lighting entries of froxel's disk cache
(froxel/cache.py): the split-sum and sheen LUTs and precomputed environment maps.

A key holds everything that produced an entry: the shader text, the adapter with its backend
and driver (a broken driver's maps never reach another), the settings and the source. Entries
are checked on load and before they are stored, against properties the maps must have
whatever the environment:

- LUT: values in 0..1, each lobe's A + B (a directional albedo) at most 1, and near 1 for a
  smooth surface seen head-on; the sheen LUT: its albedo in 0..1, larger for a rough sheen
  than for a smooth one seen head-on.
- maps: of the cube format's dtype, finite, within what that format stores; the mean
  irradiance is pi times the mean radiance (for every environment: the mean over normals of
  the cosine-weighted integral); for a map read from a file, the mean radiance matches the
  file's (stored with the entry); a lit sky is not black; a sky has its aerial-perspective
  LUT (radiance in 0..65504, transmittance in 0..1).
"""

from __future__ import annotations

import hashlib
import math
import warnings
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from froxel import cache
from froxel.cache import CacheKey, CacheWarning
from froxel.gpu.shaders import compose
from froxel.render.ibl.maps import CUBE_DTYPES
from froxel.render.passes.equirect_to_cube import CUBE_MAX
from froxel.render.passes.sky import AERIAL_SIZE, AERIAL_SLICES
from froxel.scene.environment import HALF_MAX, Environment

if TYPE_CHECKING:
    from froxel.gpu.context import GpuContext
    from froxel.render.ibl.precompute import IblSettings

# Relative tolerances of the map checks: the irradiance is convolved from a 32^2 source mip
# and both are float16; a file's mean survives the cube resampling to within a few percent.
IRRADIANCE_TOLERANCE = 0.1
SOURCE_TOLERANCE = 0.1


def adapter_key(gpu: GpuContext) -> str:
    info = gpu.info
    return "|".join(
        str(info.get(k, ""))
        for k in ("device", "backend_type", "adapter_type", "description", "vendor_id")
    )


def shader_digest(sources: tuple[str, ...]) -> str:
    return hashlib.sha256(compose(sources).code.encode()).hexdigest()


def _not_cached(gpu: GpuContext, what: str, why: str) -> None:
    warnings.warn(
        CacheWarning(f"{what} computed on {gpu.name} looks wrong ({why}); it is not cached"),
        stacklevel=3,
    )


# --- the split-sum LUT and the sheen LUT ------------------------------------------------------
LutCheck = Callable[[Mapping[str, np.ndarray], int], "str | None"]


def lut_key(
    gpu: GpuContext, sources: tuple[str, ...], size: int, samples: int, *, kind: str = "dfg_lut"
) -> CacheKey:
    return CacheKey.of(
        kind,
        shaders=shader_digest(sources),
        size=size,
        samples=samples,
        format="rgba16float",
        adapter=adapter_key(gpu),
    )


def _lut_array(arrays: Mapping[str, np.ndarray], size: int) -> np.ndarray | str:
    lut = arrays.get("lut")
    if lut is None or lut.shape != (size, size, 4) or lut.dtype != np.float16:
        return "not a LUT of this size"
    return lut


def check_lut(arrays: Mapping[str, np.ndarray], size: int) -> str | None:
    lut = _lut_array(arrays, size)
    if isinstance(lut, str):
        return lut
    bad = cache.finite_within(arrays, 0.0, 1.01)  # float16 rounds 1 up to 1.001
    if bad:
        return bad
    v = lut.astype(np.float32)
    albedo = np.stack([v[..., 0] + v[..., 1], v[..., 2] + v[..., 3]])
    if albedo.max() > 1.01:
        return "a directional albedo above 1"
    if albedo[:, 0, -1].min() < 0.9:  # roughness ~0, NoV ~1: nearly all light reflects
        return "a smooth surface seen head-on reflects too little"
    return None


def check_sheen_lut(arrays: Mapping[str, np.ndarray], size: int) -> str | None:
    """The sheen albedo E(NoV, roughness) in r: in 0..1 (clamped there, sheen_lut.wgsl), gba
    0, and a rough sheen reflects more than a smooth one seen head-on (its lobe lies at grazing
    angles)."""
    lut = _lut_array(arrays, size)
    if isinstance(lut, str):
        return lut
    bad = cache.finite_within(arrays, 0.0, 1.0)
    if bad:
        return bad
    v = lut.astype(np.float32)
    if np.any(v[..., 1:] != 0.0):
        return "values outside the r channel"
    if not v[-1, -1, 0] > v[0, -1, 0]:
        return "a smooth sheen reflects as much as a rough one"
    return None


def load_lut(key: CacheKey, size: int, check: LutCheck = check_lut) -> np.ndarray | None:
    arrays = cache.load(key, lambda a: check(a, size))
    return None if arrays is None else arrays["lut"]


def store_lut(
    gpu: GpuContext,
    key: CacheKey,
    lut: np.ndarray,
    what: str = "the split-sum LUT",
    check: LutCheck = check_lut,
) -> None:
    why = check({"lut": lut}, lut.shape[0])
    if why is not None:
        _not_cached(gpu, what, why)
    else:
        cache.store(key, {"lut": lut})


# --- environment maps ---------------------------------------------------------------------
def maps_key(
    gpu: GpuContext, source: str, sources: tuple[str, ...], max_texture: int, cube_format: str
) -> CacheKey:
    """``source``: the environment's content key and the settings; ``max_texture`` decides
    how far a large map is reduced before it becomes a cube."""
    return CacheKey.of(
        "ibl",
        source=source,
        shaders=shader_digest(sources),
        adapter=adapter_key(gpu),
        max_texture=max_texture,
        format=cube_format,
    )


def cube_mean(cube: np.ndarray) -> np.ndarray:
    """Solid-angle weighted mean RGB of a (6, n, n, 4) cube map."""
    n = cube.shape[1]
    c = (np.arange(n) + 0.5) / n * 2.0 - 1.0
    s, t = np.meshgrid(c, c)
    w = (1.0 + s * s + t * t) ** -1.5  # texel solid angle, up to a constant factor
    rgb = cube[..., :3].astype(np.float64)
    return np.einsum("fyxc,yx->c", rgb, w) / (6.0 * w.sum())


def equirect_mean(pixels: np.ndarray) -> np.ndarray:
    """Solid-angle weighted mean RGB of an equirectangular map (H, W, 3)."""
    h = pixels.shape[0]
    w = np.sin((np.arange(h) + 0.5) / h * math.pi)
    rows = pixels.astype(np.float64).mean(axis=1)
    return (rows * w[:, None]).sum(axis=0) / w.sum()


def _is_lit(environment: Environment) -> bool:
    sky = environment.sky_model
    return sky is not None and sky.sun_illuminance > 0.0 and sky.sun_elevation > 0.0


def check_maps(
    arrays: Mapping[str, np.ndarray],
    settings: IblSettings,
    environment: Environment,
    cube_format: str,
) -> str | None:
    levels = sum(k.startswith("prefiltered_") for k in arrays)
    names = ["irradiance", *(f"prefiltered_{m}" for m in range(levels))]
    if not levels or any(k not in arrays for k in names):
        return "maps are missing"
    size, n = arrays["prefiltered_0"].shape[1], settings.irradiance_size
    shapes_ok = arrays["irradiance"].shape == (6, n, n, 4) and all(
        arrays[f"prefiltered_{m}"].shape == (6, max(1, size >> m), max(1, size >> m), 4)
        for m in range(levels)
    )
    if not shapes_ok or levels != settings.levels(size):
        return "maps of other sizes"
    if any(arrays[k].dtype != CUBE_DTYPES[cube_format] for k in names):
        return f"maps not stored as {cube_format}"
    bad = cache.finite_within({k: arrays[k] for k in names}, 0.0, CUBE_MAX[cube_format])
    if bad:
        return bad
    radiance = cube_mean(arrays["prefiltered_0"])
    irradiance = cube_mean(arrays["irradiance"])
    scale = max(float(radiance.max()), 1e-30)
    if np.abs(irradiance - math.pi * radiance).max() > IRRADIANCE_TOLERANCE * math.pi * scale:
        return "irradiance does not match the radiance"
    source = arrays.get("source_mean")
    if source is not None:
        expected = np.asarray(source, np.float64).reshape(-1)[:3]
        if np.abs(radiance - expected).max() > SOURCE_TOLERANCE * max(expected.max(), 1e-30):
            return "radiance does not match the source map"
    if _is_lit(environment) and scale <= 1e-30:
        return "the sky is lit but the maps are black"
    return _check_aerial(arrays, environment)


def _check_aerial(arrays: Mapping[str, np.ndarray], environment: Environment) -> str | None:
    """A sky's aerial-perspective LUT (rgb: in-scattered radiance, a: transmittance)."""
    lut = arrays.get("aerial")
    if lut is None:
        return "the sky's aerial-perspective LUT is missing" if environment.kind == "sky" else None
    if lut.shape != (AERIAL_SLICES, AERIAL_SIZE[1], AERIAL_SIZE[0], 4):
        return "an aerial-perspective LUT of another size"
    # float16 rounds a transmittance of 1 up to 1.001.
    return cache.finite_within({"aerial radiance": lut[..., :3]}, 0.0, HALF_MAX) or (
        cache.finite_within({"aerial transmittance": lut[..., 3]}, 0.0, 1.01)
    )


def load_maps(
    key: CacheKey, settings: IblSettings, environment: Environment, cube_format: str
) -> dict[str, np.ndarray] | None:
    return cache.load(key, lambda a: check_maps(a, settings, environment, cube_format))


def store_maps(
    gpu: GpuContext,
    key: CacheKey,
    arrays: dict[str, np.ndarray],
    settings: IblSettings,
    environment: Environment,
    source_mean: np.ndarray | None,
    cube_format: str,
) -> None:
    """Store maps that pass :func:`check_maps` (with the source's mean, when known): cubes in
    ``cube_format``'s dtype, the aerial-perspective LUT as float16 (its texture's format)."""
    entry = {
        k: v.astype(np.float16 if k == "aerial" else CUBE_DTYPES[cube_format])
        for k, v in arrays.items()
    }
    if source_mean is not None:
        entry["source_mean"] = np.asarray(source_mean, np.float32)
    why = check_maps(entry, settings, environment, cube_format)
    if why is not None:
        _not_cached(gpu, f"the maps of environment {environment.name}", why)
    else:
        cache.store(key, entry)
