"""Bind group 0, the GPU scene, as one table: the layout and the WGSL declarations are both
generated from it (gpu/bindings.py), and GpuScene binds resources in the same order."""

from __future__ import annotations

from froxel.gpu.bindings import Binding, wgsl_declarations
from froxel.gpu.layouts import CONSTANTS

BUCKETS = CONSTANTS["TEXTURE_BUCKETS"]

SCENE_TABLE: tuple[Binding, ...] = (
    Binding("frame", "uniform", "FrameUniforms"),
    Binding("lights", "storage", "array<Light>"),
    Binding("instances", "storage", "array<Instance>"),
    Binding("materials", "storage", "array<MaterialParams>"),
    Binding("vertex_positions", "storage", "array<VertexPosition>"),
    Binding("vertex_attributes", "storage", "array<VertexAttributes>"),
    Binding("vertex_indices", "storage", "array<u32>"),
    Binding("dfg_lut", "texture", format="rgba16float"),
    Binding("clamp_sampler", "sampler"),
    Binding("environment", "uniform", "EnvironmentUniforms"),
    Binding("irradiance_map", "texture", format="rgba16float", dimension="cube"),
    Binding("prefiltered_map", "texture", format="rgba16float", dimension="cube"),
    *(
        Binding(f"material_textures_{b}", "texture", format="rgba8unorm", dimension="2d-array")
        for b in range(BUCKETS)
    ),
    *(Binding(f"material_samplers_{b}", "sampler") for b in range(BUCKETS)),
    # Shadows (render/shadows.py, shaders/shadows.wgsl): per-light records, their views, the
    # directional cascades and the local lights' atlas (depth texture arrays), and a
    # comparison sampler (greater-equal: reversed Z, lit where the receiver is nearer).
    Binding("shadows", "storage", "array<ShadowParams>"),
    Binding("shadow_views", "storage", "array<ShadowView>"),
    Binding("shadow_cascades", "texture", format="depth32float", dimension="2d-array"),
    Binding("shadow_atlas", "texture", format="depth32float", dimension="2d-array"),
    Binding("shadow_sampler", "sampler", sampler="comparison"),
)

SCENE_BINDINGS_SOURCE = ("<scene bindings>", wgsl_declarations(0, SCENE_TABLE, "the GPU scene"))
