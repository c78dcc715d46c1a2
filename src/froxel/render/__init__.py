"""Scene -> pixels: the Renderer, the uploaded GPU scene, the render graph and its passes.

The names below are the renderer's public API (the app uses only these); the modules behind
them are the architecture of docs/architecture.md.
"""

from froxel.render.ibl import IblSettings
from froxel.render.ibl.benchmark import benchmark_precompute, benchmark_sky
from froxel.render.passes.cluster_bounds import ClusterOptions
from froxel.render.passes.options import BRDF_MODELS, DIFFUSE_MODELS, EFFECT_MODES, SHADOW_MODES
from froxel.render.passes.path_trace import read_stats as read_path_stats
from froxel.render.passes.tonemap import AGX_LOOKS, TONEMAPPERS
from froxel.render.passes.transparent import TRANSPARENCY_MODES
from froxel.render.present import DEBUG_VIEWS
from froxel.render.renderer import (
    AO_MODES,
    CULLING,
    DRAWING,
    EXPOSURE_RANGE,
    RASTERS,
    AutoExposure,
    DrawnFrame,
    Frame,
    Renderer,
    exposure_scale,
)
from froxel.render.scene_gpu.budget import parse_bytes
from froxel.render.shadows import ShadowSettings
from froxel.render.techniques import AA_MODES, AOV_OUTPUTS, RASTER_TECHNIQUES, TECHNIQUES

__all__ = [
    "AA_MODES",
    "AGX_LOOKS",
    "AOV_OUTPUTS",
    "AO_MODES",
    "BRDF_MODELS",
    "CULLING",
    "DEBUG_VIEWS",
    "DIFFUSE_MODELS",
    "DRAWING",
    "EFFECT_MODES",
    "EXPOSURE_RANGE",
    "RASTERS",
    "RASTER_TECHNIQUES",
    "SHADOW_MODES",
    "TECHNIQUES",
    "TONEMAPPERS",
    "TRANSPARENCY_MODES",
    "AutoExposure",
    "ClusterOptions",
    "DrawnFrame",
    "Frame",
    "IblSettings",
    "Renderer",
    "ShadowSettings",
    "benchmark_precompute",
    "benchmark_sky",
    "exposure_scale",
    "parse_bytes",
    "read_path_stats",
]
