"""Image-based lighting: an Environment's maps precomputed on the GPU (``precompute``), held
as GPU textures with their per-frame uniforms (``maps``), and cached in memory and on disk
(``cache``). See docs/ibl.md."""

from froxel.render.ibl.cache import (
    EnvironmentCache,
    cache_dir,
    dfg_lut_cache_path,
    load_or_compute_dfg_lut,
)
from froxel.render.ibl.maps import GpuEnvironment, environment_uniforms, read_cube
from froxel.render.ibl.precompute import (
    IblPrecompute,
    IblSettings,
    benchmark_precompute,
    synthetic_equirect,
)

__all__ = [
    "EnvironmentCache",
    "GpuEnvironment",
    "IblPrecompute",
    "IblSettings",
    "benchmark_precompute",
    "cache_dir",
    "dfg_lut_cache_path",
    "environment_uniforms",
    "load_or_compute_dfg_lut",
    "read_cube",
    "synthetic_equirect",
]
