"""Bind group 0, the GPU scene, as one table: the layout and the WGSL declarations are both
generated from it (gpu/bindings.py), and GpuScene binds resources in the same order."""

from __future__ import annotations

from froxel.gpu.bindings import Binding, wgsl_declarations
from froxel.gpu.layouts import CONSTANTS

BUCKETS = CONSTANTS["TEXTURE_BUCKETS"]

SCENE_TABLE: tuple[Binding, ...] = (
    # Constant blocks are read-only storage, never uniform buffers (render/graph.py
    # SlotKind.UNIFORM: lavapipe leaks shaders that branch on uniform values).
    Binding("frame", "storage", "FrameUniforms"),
    Binding("lights", "storage", "array<Light>"),
    Binding("instances", "storage", "array<Instance>"),
    Binding("draw_groups", "storage", "array<DrawGroup>"),
    Binding("materials", "storage", "array<MaterialParams>"),
    Binding("vertex_positions", "storage", "array<VertexPosition>"),
    Binding("vertex_attributes", "storage", "array<VertexAttributes>"),
    Binding("vertex_indices", "storage", "array<u32>"),
    # The deformed vertices as they were before the last pose (deform.py; the object-velocity
    # pass's motion of skins and morph targets), indexed like vertex_positions.
    Binding("previous_vertex_positions", "storage", "array<VertexPosition>"),
    Binding("dfg_lut", "texture", format="rgba16float"),
    Binding("sheen_lut", "texture", format="rgba16float"),
    Binding("clamp_sampler", "sampler"),
    Binding("environment", "storage", "EnvironmentUniforms"),
    # Environment cubes: rgba32float where the device filters it, else rgba16float
    # (passes/equirect_to_cube.py cube_format); either binds as a filterable float texture.
    Binding("irradiance_map", "texture", format="rgba32float", dimension="cube", filterable=True),
    Binding("prefiltered_map", "texture", format="rgba32float", dimension="cube", filterable=True),
    # The sky's aerial perspective by direction and distance (render/passes/sky.py).
    Binding("aerial_perspective_lut", "texture", format="rgba16float", dimension="2d-array"),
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
    # Ray tracing (render/scene_gpu/bvh.py; placeholders until a technique traces rays).
    Binding("bvh_nodes", "storage", "array<BvhNode>"),
    Binding("bvh_triangles", "storage", "array<BvhTriangle>"),
    Binding("bvh_instances", "storage", "array<u32>"),
    Binding("tlas_nodes", "storage", "array<BvhNode>"),
    Binding("emissive_triangles", "storage", "array<EmissiveTriangle>"),
)

SCENE_BINDINGS_SOURCE = ("<scene bindings>", wgsl_declarations(0, SCENE_TABLE, "the GPU scene"))
