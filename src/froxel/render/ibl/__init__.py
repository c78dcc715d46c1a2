"""Image-based lighting: an Environment's maps precomputed on the GPU (``precompute``), held
as GPU textures with their per-frame uniforms (``maps``), and cached in memory and on disk
(``cache``, checked by ``checks``). See docs/ibl.md."""

from froxel.cache import cache_dir
from froxel.render.ibl.cache import (
    EnvironmentCache,
    dfg_lut_cache_key,
    load_or_compute_dfg_lut,
    load_or_compute_sheen_lut,
)
from froxel.render.ibl.maps import GpuEnvironment, environment_uniforms, read_cube
from froxel.render.ibl.precompute import IblPrecompute, IblSettings, synthetic_equirect

__all__ = [
    "EnvironmentCache",
    "GpuEnvironment",
    "IblPrecompute",
    "IblSettings",
    "cache_dir",
    "dfg_lut_cache_key",
    "environment_uniforms",
    "load_or_compute_dfg_lut",
    "load_or_compute_sheen_lut",
    "read_cube",
    "synthetic_equirect",
]


def __getattr__(name: str) -> object:
    # froxel.render.ibl.benchmark_precompute was documented before the IBL code became a
    # package; it now lives in froxel.render (importing it here eagerly would be a circle).
    if name == "benchmark_precompute":
        import warnings

        from froxel.render.ibl.benchmark import benchmark_precompute

        warnings.warn(
            "froxel.render.ibl.benchmark_precompute is deprecated; use "
            "froxel.render.benchmark_precompute",
            DeprecationWarning,
            stacklevel=2,
        )
        return benchmark_precompute
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
