"""Caches of precomputed IBL data: the split-sum LUT and environments' maps, in memory per
renderer (the last few) and on disk in :func:`cache_dir` (files and skies), keyed by the
source's content, the settings and the text of the shaders that made them."""

from __future__ import annotations

import hashlib
import os
import warnings
from collections import OrderedDict
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.resources import TextureUsage, create_texture, read_texture
from froxel.gpu.shaders import compose
from froxel.io import atomic_write, write_npy
from froxel.render.ibl.maps import GpuEnvironment, write_cube
from froxel.render.ibl.precompute import PRECOMPUTE_SHADERS, IblPrecompute, IblSettings
from froxel.render.passes import dfg_lut
from froxel.render.passes.equirect_to_cube import CUBE_FORMAT
from froxel.render.passes.sky import AERIAL_SIZE, AERIAL_SLICES, LUT_FORMAT
from froxel.scene.environment import Environment

if TYPE_CHECKING:
    from froxel.render.shared import SharedResources


def cache_dir() -> Path:
    """Where froxel keeps computed data: $FROXEL_CACHE_DIR, else $XDG_CACHE_HOME/froxel, else
    ~/.cache/froxel."""
    if os.environ.get("FROXEL_CACHE_DIR"):
        return Path(os.environ["FROXEL_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "froxel"


# --- the split-sum LUT ----------------------------------------------------------------------
def dfg_lut_cache_path(size: int, sample_count: int) -> Path:
    text = compose(dfg_lut.SOURCES).code
    fmt = dfg_lut.LUT_FORMAT
    digest = hashlib.sha256(f"{text}\n{size}:{sample_count}:{fmt}".encode()).hexdigest()
    return cache_dir() / f"dfg_lut-{digest[:24]}.npy"


def load_or_compute_dfg_lut(shared: SharedResources, size: int, sample_count: int = 1024) -> Any:
    """The split-sum LUT from the disk cache, or computed on the GPU (and then cached)."""
    device = shared.device
    path = dfg_lut_cache_path(size, sample_count)
    try:
        data = np.load(path, allow_pickle=False)
        if data.shape != (size, size, 4) or data.dtype != np.float16:
            raise ValueError(f"cached LUT has shape {data.shape} {data.dtype}")
    except (OSError, ValueError):
        lut = dfg_lut.compute_dfg_lut(shared, size, sample_count)
        _try_cache(lambda: write_npy(path, read_texture(device, lut)))
        return lut
    usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST | TextureUsage.COPY_SRC
    lut = create_texture(device, "dfg lut (cached)", (size, size), dfg_lut.LUT_FORMAT, usage)
    device.queue.write_texture(
        {"texture": lut, "mip_level": 0, "origin": (0, 0, 0)},
        np.ascontiguousarray(data),
        {"offset": 0, "bytes_per_row": size * 8, "rows_per_image": size},
        (size, size, 1),
    )
    return lut


def _try_cache(write: Callable[[], Any]) -> None:
    """Write a cache file; a cache that cannot be written only costs time, so warn."""
    try:
        write()
    except OSError as exc:
        warnings.warn(f"froxel: cannot write to the cache in {cache_dir()}: {exc}", stacklevel=3)


# --- environments ---------------------------------------------------------------------------
def _shader_digest() -> str:
    return hashlib.sha256(compose(PRECOMPUTE_SHADERS).code.encode()).hexdigest()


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
        # The file name also hashes the shaders, so editing one invalidates old maps.
        digest = hashlib.sha256(f"{key}|{_shader_digest()}".encode()).hexdigest()
        path = cache_dir() / f"ibl-{digest[:24]}.npz"
        gpu_env = _load_cached(self.shared.device, path, key, settings) if on_disk else None
        if gpu_env is None:
            gpu_env = self.precompute.build(environment, settings, key, progress=persist)
            self.builds += 1
            if on_disk:
                _try_cache(lambda: _save_cached(self.shared.device, path, gpu_env))
        self._maps[key] = gpu_env
        while len(self._maps) > self.capacity:
            self._maps.popitem(last=False)
        return gpu_env


def _save_cached(device: Any, path: Path, env: GpuEnvironment) -> None:
    arrays: dict[str, Any] = {k: v.astype(np.float16) for k, v in env.read(device).items()}
    atomic_write(path, lambda p: np.savez(p, **arrays))


def _load_cached(device: Any, path: Path, key: str, settings: IblSettings) -> GpuEnvironment | None:
    """The maps from a cache file, or None when it is missing or unreadable, or its maps do not
    have the sizes ``settings`` asks for."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError):
        return None
    levels = [f"prefiltered_{m}" for m in range(sum(k.startswith("prefiltered_") for k in arrays))]
    if "irradiance" not in arrays or not levels or not all(k in arrays for k in levels):
        return None
    size = arrays["prefiltered_0"].shape[1]
    n = settings.irradiance_size
    shapes_ok = arrays["irradiance"].shape == (6, n, n, 4) and all(
        arrays[f"prefiltered_{m}"].shape == (6, max(1, size >> m), max(1, size >> m), 4)
        for m in range(len(levels))
    )
    if not shapes_ok or len(levels) != settings.levels(size):
        return None
    usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST | TextureUsage.COPY_SRC
    irr = arrays["irradiance"]
    irradiance = create_texture(
        device, "irradiance (cached)", irr.shape[1:3][::-1], CUBE_FORMAT, usage, layers=6
    )
    write_cube(device, irradiance, 0, irr)
    prefiltered = create_texture(
        device,
        "prefiltered (cached)",
        (size, size),
        CUBE_FORMAT,
        usage,
        mip_levels=len(levels),
        layers=6,
    )
    for level in range(len(levels)):
        write_cube(device, prefiltered, level, arrays[f"prefiltered_{level}"])
    aerial = None
    if "aerial" in arrays:
        lut = arrays["aerial"]
        if lut.shape != (AERIAL_SLICES, AERIAL_SIZE[1], AERIAL_SIZE[0], 4):
            return None
        aerial = create_texture(
            device, "aerial perspective (cached)", lut.shape[1:3][::-1], LUT_FORMAT, usage,
            layers=lut.shape[0],
        )  # fmt: skip
        write_cube(device, aerial, 0, lut)
    return GpuEnvironment(irradiance, prefiltered, key, aerial=aerial)
