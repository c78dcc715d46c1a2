"""Caches of precomputed IBL data: the split-sum and sheen LUTs and environments' maps, in
memory per renderer (the last few) and on disk (files and skies) through froxel's validated
cache (froxel/cache.py), keyed and checked by ``checks``."""

from __future__ import annotations

from collections import OrderedDict
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.cache import CacheKey
from froxel.gpu.resources import TextureUsage, create_texture, read_texture
from froxel.render.ibl import checks
from froxel.render.ibl.maps import GpuEnvironment, write_layers
from froxel.render.ibl.precompute import PRECOMPUTE_SHADERS, IblPrecompute, IblSettings
from froxel.render.passes import dfg_lut, sheen_lut
from froxel.render.passes.sky import LUT_FORMAT
from froxel.scene.environment import Environment

if TYPE_CHECKING:
    from froxel.render.shared import SharedResources


# --- look-up tables: the split-sum LUT and the sheen LUT --------------------------------------
def dfg_lut_cache_key(shared: SharedResources, size: int, sample_count: int) -> CacheKey:
    return checks.lut_key(shared.gpu, dfg_lut.SOURCES, size, sample_count)


def load_or_compute_dfg_lut(shared: SharedResources, size: int, sample_count: int = 1024) -> Any:
    """The split-sum LUT from the disk cache, or computed on the GPU (and then cached)."""
    device = shared.device
    key = dfg_lut_cache_key(shared, size, sample_count)
    data = checks.load_lut(key, size)
    if data is None:
        lut = dfg_lut.compute_dfg_lut(shared, size, sample_count)
        checks.store_lut(shared.gpu, key, read_texture(device, lut))
        return lut
    return _cached_table(shared, "dfg lut (cached)", data)


def sheen_lut_cache_key(shared: SharedResources, size: int, sample_grid: int) -> CacheKey:
    return checks.lut_key(shared.gpu, sheen_lut.SOURCES, size, sample_grid, kind="sheen_lut")


def load_or_compute_sheen_lut(shared: SharedResources, size: int, sample_grid: int = 64) -> Any:
    """The sheen albedo LUT of KHR_materials_sheen from the disk cache, or computed on the GPU
    (and then cached)."""
    key = sheen_lut_cache_key(shared, size, sample_grid)
    data = checks.load_lut(key, size, checks.check_sheen_lut)
    if data is None:
        lut = sheen_lut.compute_sheen_lut(shared, size, sample_grid)
        table = read_texture(shared.device, lut)
        checks.store_lut(shared.gpu, key, table, "the sheen LUT", checks.check_sheen_lut)
        return lut
    return _cached_table(shared, "sheen lut (cached)", data)


def _cached_table(shared: SharedResources, label: str, data: np.ndarray) -> Any:
    """A LUT texture filled from its cache entry."""
    size = data.shape[0]
    usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST | TextureUsage.COPY_SRC
    lut = create_texture(shared.device, label, (size, size), dfg_lut.LUT_FORMAT, usage)
    shared.device.queue.write_texture(
        {"texture": lut, "mip_level": 0, "origin": (0, 0, 0)},
        np.ascontiguousarray(data),
        {"offset": 0, "bytes_per_row": size * 8, "rows_per_image": size},
        (size, size, 1),
    )
    return lut


# --- environments ---------------------------------------------------------------------------
class EnvironmentCache:
    """Precomputed environments of one renderer: in memory (the last few, so animating the sun
    does not pile up GPU memory) and, for files and skies, on disk."""

    def __init__(self, shared: SharedResources, capacity: int = 4) -> None:
        self.shared = shared
        self.capacity = capacity
        self.precompute = IblPrecompute(shared)
        self._maps: OrderedDict[str, GpuEnvironment] = OrderedDict()
        self._source_keys: dict[Environment, tuple[tuple[int, int], str]] = {}
        self.builds = 0  # precomputations run on the GPU (for tests and statistics)

    def source_key(self, environment: Environment) -> str:
        """The environment's content key; a file is hashed again only when it changes."""
        stamp = (0, 0)
        if environment.kind == "file":
            assert environment.path is not None
            st = environment.path.stat()
            stamp = (st.st_mtime_ns, st.st_size)
        cached = self._source_keys.get(environment)
        if cached is None or cached[0] != stamp:
            cached = (stamp, environment.source_key())
            self._source_keys[environment] = cached
        return cached[1]

    def get(
        self, environment: Environment, settings: IblSettings, *, persist: bool = True
    ) -> GpuEnvironment:
        """The maps of ``environment``; ``persist`` False (a sky whose sun a slider moves)
        builds them in one submission and keeps them in memory only."""
        if environment.kind == "none":
            return self.shared.black_environment
        key = f"{self.source_key(environment)}|{settings!r}"
        if key in self._maps:
            self._maps.move_to_end(key)
            return self._maps[key]
        on_disk = persist and environment.kind in ("file", "sky")
        gpu = self.shared.gpu
        # The device's texture limit decides how far a large map is reduced: part of the key.
        limit = int(gpu.limits.get("max-texture-dimension-2d", 8192))
        fmt = self.precompute.cube_format(settings)
        disk = checks.maps_key(gpu, key, PRECOMPUTE_SHADERS, limit, fmt)
        arrays = checks.load_maps(disk, settings, environment, fmt) if on_disk else None
        if arrays is not None:
            gpu_env = _upload_maps(self.shared.device, arrays, key, fmt)
        else:
            gpu_env = self.precompute.build(environment, settings, key, progress=persist)
            self.builds += 1
            if on_disk:
                maps = gpu_env.read(self.shared.device)
                checks.store_maps(gpu, disk, maps, settings, environment, gpu_env.source_mean, fmt)
        self._maps[key] = gpu_env
        while len(self._maps) > self.capacity:
            self._maps.popitem(last=False)
        return gpu_env


def _upload_maps(device: Any, arrays: dict[str, np.ndarray], key: str, fmt: str) -> GpuEnvironment:
    """Cube textures of maps loaded from the cache (already checked by checks.check_maps)."""
    usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST | TextureUsage.COPY_SRC
    irr = arrays["irradiance"]
    irradiance = create_texture(
        device, "irradiance (cached)", irr.shape[1:3][::-1], fmt, usage, layers=6
    )
    write_layers(device, irradiance, 0, irr)
    levels = sum(k.startswith("prefiltered_") for k in arrays)
    size = arrays["prefiltered_0"].shape[1]
    prefiltered = create_texture(
        device,
        "prefiltered (cached)",
        (size, size),
        fmt,
        usage,
        mip_levels=levels,
        layers=6,
    )
    for level in range(levels):
        write_layers(device, prefiltered, level, arrays[f"prefiltered_{level}"])
    aerial = None
    if "aerial" in arrays:
        lut = arrays["aerial"]
        aerial = create_texture(
            device, "aerial perspective (cached)", lut.shape[1:3][::-1], LUT_FORMAT, usage,
            layers=lut.shape[0],
        )  # fmt: skip
        write_layers(device, aerial, 0, lut)
    return GpuEnvironment(irradiance, prefiltered, key, arrays.get("source_mean"), aerial=aerial)
