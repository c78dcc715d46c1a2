"""Every struct shared by Python and WGSL, declared once.

From each schema we derive the numpy dtype (explicit offsets, WGSL alignment rules) and the WGSL
declaration written to ``shaders/generated/layouts.wgsl``. Nothing else states a size or offset.
Capacities that shaders need are named constants emitted from here too.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# (size, align, numpy format) of WGSL scalar, vector and matrix types
# (WGSL spec, "Alignment and Size").
_PRIMITIVES: dict[str, tuple[int, int, str | tuple[str, tuple[int, ...]]]] = {
    "f32": (4, 4, "<f4"),
    "u32": (4, 4, "<u4"),
    "i32": (4, 4, "<i4"),
    "vec2f": (8, 8, ("<f4", (2,))),
    "vec3f": (12, 16, ("<f4", (3,))),
    "vec4f": (16, 16, ("<f4", (4,))),
    "vec2u": (8, 8, ("<u4", (2,))),
    "vec4u": (16, 16, ("<u4", (4,))),
    "vec4i": (16, 16, ("<i4", (4,))),
    "mat4x4f": (64, 16, ("<f4", (4, 4))),
}


def _round_up(value: int, align: int) -> int:
    return (value + align - 1) // align * align


@dataclass(frozen=True)
class Field:
    name: str
    type: str | Struct
    count: int = 0  # > 0: fixed-size array of that many elements
    doc: str = ""
    location: int | None = None  # vertex streams: the attribute's shader location


@dataclass(frozen=True)
class Struct:
    name: str
    fields: tuple[Field, ...]
    doc: str = ""
    _offsets: tuple[int, ...] = field(init=False, repr=False, compare=False)
    _size: int = field(init=False, repr=False, compare=False)
    _align: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        offset, align, offsets = 0, 1, []
        for f in self.fields:
            size, a = _size_align(f)
            offset = _round_up(offset, a)
            offsets.append(offset)
            offset += size
            align = max(align, a)
        object.__setattr__(self, "_offsets", tuple(offsets))
        object.__setattr__(self, "_size", _round_up(offset, align))
        object.__setattr__(self, "_align", align)

    @property
    def size(self) -> int:
        return self._size

    @property
    def align(self) -> int:
        return self._align

    def offset(self, name: str) -> int:
        for f, off in zip(self.fields, self._offsets, strict=True):
            if f.name == name:
                return off
        raise KeyError(name)

    @property
    def dtype(self) -> np.dtype:
        names, formats, offsets = [], [], []
        for f, off in zip(self.fields, self._offsets, strict=True):
            base = f.type.dtype if isinstance(f.type, Struct) else _PRIMITIVES[f.type][2]
            fmt = (base, (f.count,)) if f.count else base
            names.append(f.name)
            formats.append(fmt)
            offsets.append(off)
        return np.dtype(
            {"names": names, "formats": formats, "offsets": offsets, "itemsize": self.size}
        )

    def zeros(self, n: int | None = None) -> np.ndarray:
        return np.zeros(() if n is None else (n,), dtype=self.dtype)

    def wgsl(self) -> str:
        lines = [f"// {self.doc}"] if self.doc else []
        lines.append(f"struct {self.name} {{")
        for f, off in zip(self.fields, self._offsets, strict=True):
            t = f.type.name if isinstance(f.type, Struct) else f.type
            t = f"array<{t}, {f.count}>" if f.count else t
            comment = f"  // @{off}" + (f" {f.doc}" if f.doc else "")
            lines.append(f"    {f.name}: {t},{comment}")
        lines.append(f"}}  // {self.size} bytes")
        return "\n".join(lines)


def _size_align(f: Field) -> tuple[int, int]:
    if isinstance(f.type, Struct):
        size, align = f.type.size, f.type.align
    else:
        size, align = _PRIMITIVES[f.type][:2]
    if f.count:
        if size % align:
            # numpy packs a subarray of (3,)-vectors at a 12-byte stride, WGSL at 16.
            raise ValueError(
                f"field {f.name!r}: array<{f.type}> has a padded {_round_up(size, align)}-byte "
                "stride that a numpy dtype cannot express; use vec4 elements"
            )
        return size * f.count, align
    return size, align


def write_matrix(m: np.ndarray) -> np.ndarray:
    """A row-major numpy 4x4 matrix as WGSL's column-major memory order."""
    return np.ascontiguousarray(np.asarray(m, dtype=np.float32).T)


# --- Capacities -----------------------------------------------------------------------------
# Named constants emitted into WGSL. Light counts are runtime data (array length + count).
CONSTANTS: dict[str, int] = {
    "TEXTURE_BASE_COLOR": 0,
    "TEXTURE_METALLIC_ROUGHNESS": 1,
    "TEXTURE_NORMAL": 2,
    "TEXTURE_OCCLUSION": 3,
    "TEXTURE_EMISSIVE": 4,
    "TEXTURE_TRANSMISSION": 5,  # KHR_materials_transmission (R)
    "TEXTURE_THICKNESS": 6,  # KHR_materials_volume (G)
    "TEXTURE_SPECULAR": 7,  # KHR_materials_specular (A)
    "TEXTURE_SPECULAR_COLOR": 8,  # KHR_materials_specular (RGB, sRGB)
    "TEXTURE_CLEARCOAT": 9,  # KHR_materials_clearcoat (R)
    "TEXTURE_CLEARCOAT_ROUGHNESS": 10,  # KHR_materials_clearcoat (G)
    "TEXTURE_CLEARCOAT_NORMAL": 11,  # KHR_materials_clearcoat (RGB)
    "TEXTURE_SHEEN_COLOR": 12,  # KHR_materials_sheen (RGB, sRGB)
    "TEXTURE_SHEEN_ROUGHNESS": 13,  # KHR_materials_sheen (A)
    "TEXTURE_IRIDESCENCE": 14,  # KHR_materials_iridescence (R)
    "TEXTURE_IRIDESCENCE_THICKNESS": 15,  # KHR_materials_iridescence (G)
    "TEXTURE_ANISOTROPY": 16,  # KHR_materials_anisotropy (RG direction, B strength)
    "MATERIAL_TEXTURE_COUNT": 17,
    # MaterialParams.lobes bits: which extension lobes a material has (its parameters are the
    # grouped fields of MaterialParams; a lobe without its bit is never evaluated).
    "MATERIAL_LOBE_TRANSMISSION": 1,
    "MATERIAL_LOBE_VOLUME": 2,
    "MATERIAL_LOBE_SPECULAR": 4,
    "MATERIAL_LOBE_CLEARCOAT": 8,
    "MATERIAL_LOBE_SHEEN": 16,
    "MATERIAL_LOBE_IRIDESCENCE": 32,
    "MATERIAL_LOBE_ANISOTROPY": 64,
    "MATERIAL_LOBE_UNLIT": 128,  # KHR_materials_unlit: the base colour is the radiance
    "MATERIAL_LOBE_DISPERSION": 256,
    # The lobes the G-buffer does not hold: deferred techniques shade such surfaces again in a
    # forward pass (docs/deferred.md, "Material extensions").
    "MATERIAL_LOBES_LAYERED": 4 | 8 | 16 | 32 | 64 | 128,
    # Material textures live in texture arrays ("buckets" of one size, colour space and
    # sampler); TextureTransform.texture = bucket * TEXTURE_LAYER_RANGE + layer.
    "TEXTURE_BUCKETS": 8,
    "TEXTURE_LAYER_RANGE": 65536,
    # Light kinds. The light array is ordered: every directional light, then every point
    # light, then every spot light (culling skips the first FrameUniforms.directional_count;
    # light volumes draw one proxy per kind over a contiguous range).
    "LIGHT_DIRECTIONAL": 0,
    "LIGHT_POINT": 1,
    "LIGHT_SPOT": 2,
    "ALPHA_OPAQUE": 0,
    "ALPHA_MASK": 1,
    "ALPHA_BLEND": 2,
    # Instance.flags bits.
    "INSTANCE_MIRRORED": 1,  # the transform (and a skin's joints) flips handedness (det < 0)
    "INSTANCE_DOUBLE_SIDED": 2,
    "INSTANCE_MASKED": 4,  # alpha mode MASK
    "INSTANCE_BLEND": 8,  # alpha mode BLEND
    "INSTANCE_CASTS_SHADOWS": 16,
    "INSTANCE_RECEIVES_SHADOWS": 32,
    # A deformed node whose pose changed since the last frame: its previous vertices are in
    # previous_vertex_positions (the object-velocity pass reads them).
    "INSTANCE_DEFORMED_MOTION": 64,
    # Slots of the light-culling statistics buffer (array<atomic<u32>, CULL_STAT_COUNT>).
    "CULL_STAT_TOTAL": 0,  # light references in all cells (the list length needed)
    "CULL_STAT_MAX": 1,  # most lights in one cell
    "CULL_STAT_OVERFLOW": 2,  # references dropped because the list was too short
    "CULL_STAT_CELLS": 3,  # cells with at least one light
    "CULL_STAT_COUNT": 4,
    # Slots of the instance-culling statistics (array<atomic<u32>, INSTANCE_STAT_COUNT>).
    "INSTANCE_STAT_FRUSTUM": 0,  # instances outside the view frustum
    "INSTANCE_STAT_RETRY": 1,  # behind last frame's depth: tested again in phase 2
    "INSTANCE_STAT_OCCLUDED": 2,  # behind this frame's phase-1 depth too: not drawn
    "INSTANCE_STAT_FIRST": 3,  # drawn in phase 1
    "INSTANCE_STAT_SECOND": 4,  # drawn in phase 2
    "INSTANCE_STAT_COUNT": 5,
    # Instance culling states between the two phases (per instance).
    "CULL_STATE_CULLED": 0,
    "CULL_STATE_DRAWN": 1,
    "CULL_STATE_RETRY": 2,
    # Workgroup sizes shared by kernels and their dispatch code.
    "TILE_SIZE": 16,
    "CULL_WORKGROUP": 64,
    # Vertex deformation (skins, morph targets): vertices per workgroup, and the group-table
    # entry of workgroups past the last job.
    "DEFORM_WORKGROUP": 64,
    "DEFORM_NO_JOB": 0xFFFFFFFF,
    "BACKGROUND_ENVIRONMENT": 0,
    "BACKGROUND_COLOR": 1,
    "BACKGROUND_TRANSPARENT": 2,
    "CUBE_FACES": 6,
    # Shadows (docs/shadows.md). SHADOW_MODE overrides: the shading library's hook
    # shadow_visibility() returns 1 when off, reads the light's maps, or traces a shadow ray
    # against the scene's BVH (docs/raytracing.md).
    "SHADOW_MODE_OFF": 0,
    "SHADOW_MODE_MAPS": 1,
    "SHADOW_MODE_RT": 2,
    # Light.shadow of a light without maps.
    "SHADOW_NONE": 0xFFFFFFFF,
    # ShadowParams.kind: how a light's views cover it.
    "SHADOW_CASCADES": 0,  # directional: up to SHADOW_MAX_CASCADES orthographic views
    "SHADOW_SPOT": 1,  # one perspective view down the spot's axis
    "SHADOW_CUBE": 2,  # six perspective views, in CUBE_FACE order (+X, -X, +Y, -Y, +Z, -Z)
    "SHADOW_MAX_CASCADES": 4,
    # Which texture a ShadowView's layer is in.
    "SHADOW_IN_CASCADES": 0,
    "SHADOW_IN_ATLAS": 1,
    # Taps of the PCSS blocker search (an odd square grid, so that it holds the receiver's own
    # texel) and of its filter (a Vogel disk); the widest kernel, in texels, either may reach
    # (maps leave that margin around each view).
    "SHADOW_BLOCKER_GRID": 5,
    "SHADOW_PCSS_TAPS": 24,
    "SHADOW_MAX_FILTER_TEXELS": 12,
    # Auto-exposure: bins of the luminance histogram (bin 0 holds black pixels) and the
    # fixed-point scale of each pixel's position within its bin.
    "EXPOSURE_BINS": 256,
    "EXPOSURE_FRACTION_SCALE": 256,
    # Exact transparency (per-pixel linked lists, docs/transparency.md): the nearest
    # TRANSPARENCY_LAYERS fragments of a pixel are composited in depth order, the others
    # order-independently behind them. Slots of its statistics buffer:
    "TRANSPARENCY_LAYERS": 16,
    "TRANSPARENCY_STAT_FRAGMENTS": 0,  # fragments that asked for a node (the pool's counter)
    "TRANSPARENCY_STAT_TAIL_PIXELS": 1,  # pixels with more than TRANSPARENCY_LAYERS fragments
    "TRANSPARENCY_STAT_TAIL_FRAGMENTS": 2,  # fragments composited beyond those layers
    "TRANSPARENCY_STAT_COUNT": 4,
    # Ray tracing (render/scene_gpu/bvh.py, shaders/ray_tracing.wgsl). A BvhNode child
    # reference with BVH_LEAF set names a leaf: a triangle slot of bvh_triangles (bottom
    # level) or an instance (top level); BVH_NONE names nothing (an empty child, a miss).
    "BVH_LEAF": 0x80000000,
    "BVH_NONE": 0xFFFFFFFF,
    "BVH_STACK_SIZE": 64,  # traversal stack entries (LBVH depth <= 32 key bits + ties)
    "BVH_WORKGROUP": 256,  # build kernels, and the keys one radix-sort workgroup ranks
    "RADIX_BITS": 4,  # bits of the key sorted per radix pass
    "RADIX_BUCKETS": 16,
    "ENV_SAMPLING_WIDTH": 64,  # cells of the environment's sampling grid in azimuth
    "ENV_SAMPLING_HEIGHT": 32,  # and in cos(polar angle) (equal solid angle per cell)
}

# --- Schemas --------------------------------------------------------------------------------

VIEW = Struct(
    "ViewUniforms",
    (
        Field("view", "mat4x4f", doc="world -> view (right handed, camera looks down -Z)"),
        Field("proj", "mat4x4f", doc="view -> clip, reversed Z"),
        Field("view_proj", "mat4x4f"),
        Field("inv_view", "mat4x4f"),
        Field("inv_proj", "mat4x4f"),
        Field("inv_view_proj", "mat4x4f"),
        Field("previous_view_proj", "mat4x4f", doc="the same view's view_proj a frame earlier"),
        Field("camera_position", "vec3f", doc="world space"),
        Field("orthographic", "u32"),
        Field("viewport", "vec4f", doc="width, height, 1/width, 1/height in pixels"),
        Field("jitter", "vec2f", doc="sub-pixel offset of the projection, in pixels"),
        Field("near", "f32", doc="view-space distance of the near plane"),
        Field("far", "f32", doc="view-space distance of the far plane; 0 = infinite"),
    ),
    doc="One view (a camera and its viewport): bound at group 1 with a dynamic offset.",
)

FRAME = Struct(
    "FrameUniforms",
    (
        Field("exposure", "f32", doc="pre-exposure: radiance targets hold radiance * exposure"),
        Field("frame_index", "u32"),
        Field("time", "f32", doc="seconds"),
        Field("light_cutoff", "f32", doc="lux below which a light without range is dropped"),
        Field("light_count", "u32", doc="all lights (ordered: see LIGHT_DIRECTIONAL)"),
        Field("directional_count", "u32"),
        Field("point_count", "u32"),
        Field("spot_count", "u32"),
        Field("instance_count", "u32"),
        Field("_pad0", "u32"),
        Field("_pad1", "u32"),
        Field("_pad2", "u32"),
    ),
    doc="Per-frame scene constants, bound at group 0 binding 0 by every scene-aware pass.",
)

VERTEX_POSITION = Struct(
    "VertexPosition",
    (Field("position", "f32", count=3, location=0, doc="object space"),),
    doc="Vertex stream 0 (vertex and storage buffer): positions, 12 bytes a vertex.",
)

VERTEX_ATTRIBUTES = Struct(
    "VertexAttributes",
    (
        Field("normal", "f32", count=3, location=1, doc="object space"),
        Field("tangent", "f32", count=4, location=2, doc="xyz object space, w handedness"),
        Field("uv0", "f32", count=2, location=3),
        Field("uv1", "f32", count=2, location=4),
        Field("color", "f32", count=4, location=5, doc="linear RGBA (COLOR_0, else white)"),
    ),
    doc="Vertex stream 1 (vertex and storage buffer): the other attributes, interleaved.",
)

# The vertex streams, in vertex-buffer slot order.
VERTEX_STREAMS: tuple[Struct, ...] = (VERTEX_POSITION, VERTEX_ATTRIBUTES)

REST_VERTEX = Struct(
    "RestVertex",
    (
        Field("position", "f32", count=3, doc="mesh space, bind pose and base shape"),
        Field("normal", "f32", count=3),
        Field("tangent", "f32", count=4, doc="xyz, w handedness"),
    ),
    doc="The rest pose of a deformed primitive's vertex, kept apart from the vertex store.",
)

SKIN_INFLUENCES = Struct(
    "SkinInfluences",
    (
        Field("joints", "vec4u", doc="8 joint indices, two u16 a word: JOINTS_0 then JOINTS_1"),
        Field("weights0", "vec4f", doc="WEIGHTS_0"),
        Field("weights1", "vec4f", doc="WEIGHTS_1 (0 with 4 influences)"),
    ),
    doc="Up to 8 joint influences of one vertex.",
)

MORPH_DELTA = Struct(
    "MorphDelta",
    (
        Field("position", "f32", count=3),
        Field("normal", "f32", count=3),
        Field("tangent", "f32", count=3, doc="xyz: glTF morphs no handedness"),
    ),
    doc="One morph target's displacement of one vertex (0 where the target has none).",
)

DEFORM_JOB = Struct(
    "DeformJob",
    (
        Field("first_group", "u32", doc="its first workgroup in the deformation dispatch"),
        Field("vertex_count", "u32"),
        Field("rest_base", "u32", doc="first RestVertex of the primitive"),
        Field("out_base", "u32", doc="first vertex of the node's copy in the vertex store"),
        Field("influence_base", "u32", doc="first SkinInfluences of the primitive"),
        Field("skinned", "u32", doc="1 when the node's skin applies"),
        Field("joint_base", "u32", doc="first skinning matrix of the node"),
        Field("target_base", "u32", doc="first MorphDelta: target k, vertex v at + k * count + v"),
        Field("target_count", "u32"),
        Field("weight_base", "u32", doc="first morph weight of the node"),
        Field("_pad0", "u32"),
        Field("_pad1", "u32"),
    ),
    doc="One deformed primitive of one node: morph targets, then the skin (render/scene_gpu/"
    "deform.py).",
)

LIGHT = Struct(
    "Light",
    (
        Field("position", "vec3f", doc="world space (point, spot)"),
        Field("range", "f32", doc="glTF range; 0 = none given"),
        Field(
            "direction", "vec3f", doc="world space direction the light travels (spot, directional)"
        ),
        Field("kind", "u32", doc="LIGHT_DIRECTIONAL, LIGHT_POINT or LIGHT_SPOT"),
        Field("color", "vec3f", doc="linear RGB"),
        Field("intensity", "f32", doc="candela (point, spot) or lux (directional)"),
        Field("spot_scale", "f32", doc="1 / max(cos(inner) - cos(outer), 0.001)"),
        Field("spot_offset", "f32", doc="-cos(outer) * spot_scale"),
        Field("influence_radius", "f32", doc="distance beyond which the light adds nothing"),
        Field("shadow", "u32", doc="index into the ShadowParams array, or SHADOW_NONE"),
        Field(
            "source_radius",
            "f32",
            doc="ray-traced soft shadows: sphere radius (m), or angular radius (rad) of a "
            "directional light; 0 = a point",
        ),
    ),
    doc="A punctual light in KHR_lights_punctual units.",
)

SHADOW = Struct(
    "ShadowParams",
    (
        Field("kind", "u32", doc="SHADOW_CASCADES, SHADOW_SPOT or SHADOW_CUBE"),
        Field("first_view", "u32", doc="its first record in the ShadowView array"),
        Field("view_count", "u32", doc="cascades, 1 (spot) or 6 (cube faces)"),
        Field("kernel", "u32", doc="PCF grid width in taps (odd)"),
        Field(
            "splits",
            "vec4f",
            doc="cascades: camera view depth where cascade i ends (the last: 3e38 unless "
            "max_distance ends shadows before the scene, where they fade out)",
        ),
        Field("normal_bias", "f32", doc="receiver offset along its normal, in texels"),
        Field("depth_bias", "f32", doc="receiver offset towards the light, in texels"),
        Field(
            "source_radius",
            "f32",
            doc="PCSS: metres (point, spot) or tan(angular radius) (directional); 0 = hard",
        ),
        Field("blend", "f32", doc="cascades: fraction of each cascade blended into the next"),
    ),
    doc="How one light's shadow maps are read (docs/shadows.md); indexed by Light.shadow.",
)

SHADOW_VIEW = Struct(
    "ShadowView",
    (
        Field("view_proj", "mat4x4f", doc="world -> the light view's reversed-Z clip space"),
        Field("inv_view_proj", "mat4x4f", doc="its inverse (maps world planes to clip planes)"),
        Field("rect", "vec4f", doc="texture uv of the view's tile: offset xy, scale zw"),
        Field("layer", "u32", doc="array layer of the tile"),
        Field("texture", "u32", doc="SHADOW_IN_CASCADES or SHADOW_IN_ATLAS"),
        Field("resolution", "f32", doc="texels across the tile"),
        Field(
            "texel",
            "f32",
            doc="world size of a texel: orthographic absolute, perspective at distance 1",
        ),
        Field("near", "f32", doc="distance of the near plane from the light"),
        Field("far", "f32", doc="orthographic: distance of the far plane (perspective: inf)"),
        Field("orthographic", "u32"),
        Field("_pad0", "u32"),
    ),
    doc="One rendered shadow view (a cascade, a spot map or a cube face) as shading reads it.",
)

SHADOW_AOV = Struct(
    "ShadowAovParams",
    (
        Field(
            "light",
            "u32",
            doc="the light whose visibility the AOV shows; SHADOW_NONE: "
            "at each pixel, the light that adds the most illuminance there",
        ),
        Field("_pad0", "u32"),
        Field("_pad1", "u32"),
        Field("_pad2", "u32"),
    ),
)

INSTANCE = Struct(
    "Instance",
    (
        Field("model", "mat4x4f", doc="object -> world"),
        Field("normal_matrix", "mat4x4f", doc="inverse transpose of model (upper 3x3 used)"),
        Field("previous_model", "mat4x4f", doc="model a frame earlier (motion vectors)"),
        Field("bounds_min", "vec3f", doc="world-space AABB of the primitive (as deformed)"),
        Field("material", "u32", doc="index into the material table"),
        Field("bounds_max", "vec3f"),
        Field("flags", "u32", doc="INSTANCE_* bits"),
        Field("first_index", "u32", doc="the primitive's range in the index store"),
        Field("index_count", "u32"),
        Field("base_vertex", "u32", doc="added to its indices: position in the vertex store"),
        Field("mesh", "u32", doc="glTF mesh index"),
        Field("node", "u32", doc="glTF node index"),
        Field("primitive", "u32", doc="primitive index within the mesh"),
        Field(
            "first_id",
            "u32",
            doc="visibility-buffer id of its triangle 0: the triangles of the instances before it",
        ),
        Field("group", "u32", doc="its draw group (DrawGroup)"),
        Field("semantic", "u32", doc="semantic id (scene/semantics.py); 0 = none"),
        Field("_pad0", "u32"),
        Field("_pad1", "u32"),
        Field("_pad2", "u32"),
    ),
    doc="One drawn primitive (node x primitive), in Scene.walk order; draws reach it through "
    "their draw list's instance list, and its instance id (AOV) is its index + 1.",
)

DRAW_GROUP = Struct(
    "DrawGroup",
    (
        Field("index_count", "u32", doc="the primitive's range in the index store"),
        Field("first_index", "u32"),
        Field("base_vertex", "u32"),
        Field("first", "u32", doc="its region in the instance list, after the identity part"),
        Field("count", "u32", doc="instances in the group"),
        Field("bucket", "u32", doc="its pipeline state's bucket"),
        Field("bucket_first", "u32", doc="the bucket's first group"),
        Field(
            "transparent",
            "u32",
            doc="1: drawn by the transparent pass, never into culling's depth or visibility",
        ),
    ),
    doc="Instances of one primitive, material and pipeline state: one instanced draw.",
)

CULL_PARAMS = Struct(
    "CullParams",
    (
        Field("group_count", "u32"),
        Field("bucket_count", "u32"),
        Field("hiz_levels", "u32", doc="levels of the depth pyramid (0: no occlusion test)"),
        Field("_pad0", "u32"),
    ),
    doc="Per-frame constants of instance culling (render/passes/instance_cull.py).",
)

TEXTURE_TRANSFORM = Struct(
    "TextureTransform",
    (
        Field("row0", "vec3f", doc="KHR_texture_transform matrix, first row"),
        Field("texcoord", "u32", doc="TEXCOORD_n set the texture reads"),
        Field("row1", "vec3f"),
        Field("texture", "u32", doc="bucket * TEXTURE_LAYER_RANGE + array layer"),
    ),
)

MATERIAL = Struct(
    "MaterialParams",
    (
        Field("base_color_factor", "vec4f", doc="linear RGBA"),
        Field("emissive", "vec3f", doc="emissiveFactor * KHR_materials_emissive_strength"),
        Field("metallic", "f32"),
        Field("roughness", "f32", doc="perceptual roughness"),
        Field("normal_scale", "f32"),
        Field("occlusion_strength", "f32"),
        Field("alpha_cutoff", "f32"),
        Field("alpha_mode", "u32"),
        Field("texture_mask", "u32", doc="bit TEXTURE_* set when that texture is present"),
        Field("lobes", "u32", doc="MATERIAL_LOBE_* bits of the extension lobes below"),
        Field("ior", "f32", doc="KHR_materials_ior (1.5 without it)"),
        # --- extension lobes, one group each (their textures are TEXTURE_* slots) ----------
        # KHR_materials_transmission and KHR_materials_volume.
        Field("attenuation_color", "vec3f", doc="volume: linear colour at attenuation_distance"),
        Field("transmission", "f32", doc="transmissionFactor"),
        Field("thickness", "f32", doc="volume: thicknessFactor, object-space units"),
        Field("attenuation_distance", "f32", doc="volume: distance; 0 = infinite (no tint)"),
        # KHR_materials_specular and _anisotropy (its strength here, its rotation below).
        Field("specular", "f32", doc="specularFactor (1 without it)"),
        Field("anisotropy", "f32", doc="anisotropyStrength"),
        Field("specular_color", "vec3f", doc="specularColorFactor (may exceed 1)"),
        # KHR_materials_clearcoat.
        Field("clearcoat", "f32", doc="clearcoatFactor"),
        Field("clearcoat_roughness", "f32", doc="clearcoatRoughnessFactor (perceptual)"),
        Field("clearcoat_normal_scale", "f32", doc="clearcoatNormalTexture.scale"),
        Field("anisotropy_rotation", "f32", doc="anisotropyRotation, radians"),
        Field("dispersion", "f32", doc="KHR_materials_dispersion (20 / Abbe number)"),
        # KHR_materials_sheen.
        Field("sheen_color", "vec3f", doc="sheenColorFactor (linear)"),
        Field("sheen_roughness", "f32", doc="sheenRoughnessFactor"),
        # KHR_materials_iridescence.
        Field("iridescence", "f32", doc="iridescenceFactor"),
        Field("iridescence_ior", "f32", doc="iridescenceIor of the film"),
        Field("iridescence_thickness_min", "f32", doc="nm, at thickness texel 0"),
        Field("iridescence_thickness_max", "f32", doc="nm, at texel 1 and without a texture"),
        Field("uv", TEXTURE_TRANSFORM, count=CONSTANTS["MATERIAL_TEXTURE_COUNT"]),
    ),
    doc="glTF metallic-roughness material and its extension lobes; indexed by Instance.material.",
)

FRAGMENT_NODE = Struct(
    "FragmentNode",
    (
        Field("color", "vec2u", doc="premultiplied pre-exposed RGBA, pack2x16float x 2"),
        Field("view_depth", "f32", doc="view-space distance along the view axis"),
        Field("next", "u32", doc="index + 1 of the pixel's next fragment; 0 ends the list"),
    ),
    doc="One transparent fragment of a per-pixel linked list (exact transparency).",
)

LIGHT_BOUNDS = Struct(
    "LightBounds",
    (
        Field("center_vs", "vec3f", doc="view-space position"),
        Field("radius", "f32", doc="influence radius; 0 = culled everywhere"),
        Field("axis_vs", "vec3f", doc="view-space spot direction"),
        Field("is_spot", "u32"),
        Field("cos_outer", "f32"),
        Field("sin_outer", "f32"),
        Field("_pad0", "f32"),
        Field("_pad1", "f32"),
    ),
    doc="A local light as the culling kernels see it, made per frame by light_setup.",
)

CLUSTER_BOUNDS = Struct(
    "ClusterBounds",
    (
        Field("min_vs", "vec3f", doc="view-space AABB of the cluster"),
        Field("_pad0", "f32"),
        Field("max_vs", "vec3f"),
        Field("_pad1", "f32"),
    ),
)

COLUMN_PLANES = Struct(
    "ColumnPlanes",
    (Field("planes", "vec4f", count=4, doc="view-space side planes (n.xyz, d), normals inward"),),
    doc="The four side planes of one screen tile's frustum (shared by its depth slices).",
)

LIGHT_GRID = Struct(
    "LightGrid",
    (
        Field("dims", "vec4u", doc="cells in x, y, z (depth slices), and x * y * z"),
        Field("tile_size", "vec2f", doc="pixels per cell in x and y"),
        Field("slice_scale", "f32", doc="slice = log(view depth) * scale + bias"),
        Field("slice_bias", "f32"),
        Field("depth_near", "f32", doc="view depth where slice 0 starts"),
        Field("depth_far", "f32", doc="view depth where the last slice starts to extend to inf"),
        Field("capacity", "u32", doc="length of the light index list"),
        Field("first_local", "u32", doc="index of the first point/spot light"),
    ),
    doc="A screen-space grid of light lists: tiles (one slice) or froxel clusters.",
)

ENVIRONMENT = Struct(
    "EnvironmentUniforms",
    (
        Field("rotation", "mat4x4f", doc="world -> environment-map directions (about +Y)"),
        Field("intensity", "f32", doc="scale of the map's radiance"),
        Field("max_lod", "f32", doc="prefiltered mip of perceptual roughness 1 (levels - 1)"),
        Field("enabled", "u32", doc="1 when an environment lights the scene"),
        Field("background", "u32", doc="BACKGROUND_ENVIRONMENT, _COLOR or _TRANSPARENT"),
        Field("background_color", "vec3f", doc="linear radiance of a colour background"),
        Field("sun_cos_radius", "f32", doc="cosine of the sun disk's angular radius; > 1: none"),
        Field("sun_direction", "vec3f", doc="world-space unit vector towards the sun"),
        Field("sun_sin_radius", "f32", doc="sine of the sun disk's angular radius"),
        Field("sun_radiance", "vec3f", doc="radiance at the sun disk's centre (limb darkened)"),
        Field("aerial_perspective", "u32", doc="1: the sky's aerial perspective applies"),
        Field("km_per_unit", "f32", doc="kilometres per scene unit (aerial perspective)"),
        Field("aerial_max_km", "f32", doc="distance of the aerial-perspective LUT's last slice"),
        Field("_pad0", "f32"),
        Field("_pad1", "f32"),
    ),
    doc="Image-based lighting and background, bound at group 0 binding 6 (docs/ibl.md).",
)

PREFILTER_LEVEL = Struct(
    "PrefilterLevel",
    (
        Field("perceptual_roughness", "f32", doc="of this mip level: level / (levels - 1)"),
        Field("source_size", "f32", doc="face size of the source cube's mip 0"),
        Field("sample_count", "u32", doc="GGX samples per texel"),
        Field("_pad0", "f32"),
    ),
    doc="One mip level of the GGX-prefiltered radiance cube.",
)

ATMOSPHERE = Struct(
    "AtmosphereParams",
    (
        Field("sun_direction", "vec3f", doc="environment-space unit vector towards the sun"),
        Field("sun_illuminance", "f32", doc="lux at the top of the atmosphere"),
        Field("rayleigh_scattering", "vec3f", doc="per km at sea level"),
        Field("rayleigh_scale_height", "f32", doc="km"),
        Field("mie_scattering", "vec3f", doc="per km at sea level, aerosol density applied"),
        Field("mie_scale_height", "f32", doc="km"),
        Field("mie_absorption", "vec3f", doc="per km at sea level, aerosol density applied"),
        Field("mie_g", "f32", doc="Cornette-Shanks asymmetry"),
        Field("ozone_absorption", "vec3f", doc="per km at the layer's peak"),
        Field("ozone_center", "f32", doc="km above ground"),
        Field("ground_albedo", "vec3f"),
        Field("ozone_half_width", "f32", doc="km"),
        Field("ground_radius", "f32", doc="km"),
        Field("top_radius", "f32", doc="km"),
        Field("observer_altitude", "f32", doc="km above ground"),
        Field("multiple_scattering", "f32", doc="scale of the multiple-scattering term (1)"),
        Field("aerial_max_km", "f32", doc="distance of the aerial-perspective LUT's last slice"),
        Field("_pad0", "f32"),
        Field("_pad1", "f32"),
        Field("_pad2", "f32"),
    ),
    doc="The sky's atmosphere (Hillaire 2020, parameters of Bruneton 2017).",
)

ACCUMULATE = Struct(
    "AccumulateParams",
    (
        Field("sample_index", "u32", doc="0 for the first sample: it replaces the mean"),
        Field("_pad0", "u32"),
        Field("_pad1", "u32"),
        Field("_pad2", "u32"),
    ),
    doc="Supersampling: the running mean of jittered frames (render/passes/accumulate.py).",
)

TAA = Struct(
    "TaaParams",
    (
        Field("history_valid", "u32", doc="0: the history is discarded (first frame, resize)"),
        Field("max_samples", "f32", doc="cap of the per-pixel sample count (1 / minimum blend)"),
        Field("disocclusion", "f32", doc="relative view-depth change that drops the history"),
        Field("_pad0", "f32"),
    ),
    doc="Temporal antialiasing (render/passes/taa.py).",
)

BLOOM = Struct(
    "BloomParams",
    (
        Field("strength", "f32", doc="share of the image replaced by its blur"),
        Field("levels", "u32", doc="mip levels of the chain"),
        Field("_pad0", "f32"),
        Field("_pad1", "f32"),
    ),
    doc="Energy-conserving bloom (render/passes/bloom.py).",
)

EXPOSURE = Struct(
    "ExposureParams",
    (
        Field("min_log2_luminance", "f32", doc="histogram range: first bin's log2 luminance"),
        Field("log2_luminance_range", "f32", doc="histogram range in stops"),
        Field("pre_exposure", "f32", doc="the radiance targets' exposure (undone by the meter)"),
        Field("compensation", "f32", doc="EV added to the metered exposure (brighter when > 0)"),
        Field("min_ev100", "f32"),
        Field("max_ev100", "f32"),
        Field("low_percent", "f32", doc="fraction of darkest pixels the average ignores"),
        Field("high_percent", "f32", doc="fraction of pixels below the brightest ignored ones"),
        Field("speed_up", "f32", doc="adaptation rate (1/s) towards a brighter scene"),
        Field("speed_down", "f32", doc="adaptation rate (1/s) towards a darker scene"),
        Field("delta_time", "f32", doc="seconds since the last frame"),
        Field("reset", "u32", doc="1: jump to the target (first frame, still renders)"),
        Field("pixel_count", "u32"),
        Field("_pad0", "u32"),
        Field("_pad1", "u32"),
        Field("_pad2", "u32"),
    ),
    doc="Auto-exposure from a luminance histogram (render/passes/exposure.py).",
)

EXPOSURE_STATE = Struct(
    "ExposureState",
    (
        Field("ev100", "f32", doc="the adapted exposure value"),
        Field("scale", "f32", doc="what the tone mapper multiplies pre-exposed radiance by"),
        Field("average_luminance", "f32", doc="the metered scene luminance (cd/m^2)"),
        Field("target_ev100", "f32", doc="the EV this frame's histogram asks for"),
    ),
    doc="Auto-exposure's state, kept across frames.",
)

TONEMAP = Struct(
    "TonemapParams",
    (
        Field("lut_domain_min", "vec3f", doc="colour-grading LUT input range (.cube DOMAIN_MIN)"),
        Field("lut_size", "f32", doc="texels along each LUT axis; 0 = no LUT"),
        Field("lut_domain_max", "vec3f"),
        Field("_pad0", "f32"),
    ),
    doc="Tone mapping and colour grading (render/passes/tonemap.py).",
)

GTAO = Struct(
    "GtaoParams",
    (
        Field("radius", "f32", doc="world-space radius of the horizon search"),
        Field("max_pixel_radius", "f32", doc="cap of the projected radius in pixels"),
        Field("_pad0", "f32"),
        Field("_pad1", "f32"),
    ),
    doc="Ground-truth ambient occlusion (render/passes/gtao.py).",
)

BVH_NODE = Struct(
    "BvhNode",
    (
        Field("lo_a", "vec3f", doc="bounds of child a"),
        Field("child_a", "u32", doc="node index, or BVH_LEAF | leaf, or BVH_NONE"),
        Field("hi_a", "vec3f"),
        Field("child_b", "u32"),
        Field("lo_b", "vec3f", doc="bounds of child b"),
        Field("_pad0", "u32"),
        Field("hi_b", "vec3f"),
        Field("_pad1", "u32"),
    ),
    doc="An interior node of a binary BVH holding both children's boxes (one fetch tests both).",
)

BVH_TRIANGLE = Struct(
    "BvhTriangle",
    (
        Field("p0", "vec3f", doc="object-space corners"),
        Field("triangle", "u32", doc="the triangle's index in its primitive"),
        Field("p1", "vec3f"),
        Field("_pad0", "u32"),
        Field("p2", "vec3f"),
        Field("_pad1", "u32"),
    ),
    doc="A bottom-level leaf: one triangle, in leaf order (a contiguous load per test).",
)

BVH_SEGMENT = Struct(
    "BvhSegment",
    (
        Field("bounds_min", "vec3f", doc="box of the leaves' centroids (Morton-code frame)"),
        Field("leaf_offset", "u32", doc="first leaf; also the segment's root node"),
        Field("bounds_max", "vec3f"),
        Field("leaf_count", "u32"),
        Field("first_index", "u32", doc="bottom level: the primitive's range in the stores"),
        Field("base_vertex", "u32"),
        Field("_pad0", "u32"),
        Field("_pad1", "u32"),
    ),
    doc="One BVH built in a batch: a bottom-level BVH per primitive, or the top level.",
)

BVH_BUILD = Struct(
    "BvhBuildParams",
    (
        Field("leaf_count", "u32", doc="leaves of every segment of the batch"),
        Field("block_count", "u32", doc="radix-sort workgroups"),
        Field("shift", "u32", doc="radix pass: first key bit"),
        Field("digit_source", "u32", doc="radix pass: 0 Morton code, 1 segment index"),
        Field("_pad0", "u32"),
        Field("_pad1", "u32"),
        Field("_pad2", "u32"),
        Field("_pad3", "u32"),
    ),
    doc="Constants of one dispatch of the BVH builder (a record every 256 bytes).",
)

EMISSIVE_TRIANGLE = Struct(
    "EmissiveTriangle",
    (
        Field("instance", "u32"),
        Field("triangle", "u32"),
        Field("cdf", "f32", doc="probability of choosing this or an earlier triangle"),
        Field("pdf", "f32", doc="probability of choosing this triangle"),
    ),
    doc="A triangle of an emissive material, chosen by emitted power for light sampling.",
)

PATH_TRACE = Struct(
    "PathTraceParams",
    (
        Field("sample_offset", "u32", doc="samples accumulated before this frame"),
        Field("samples", "u32", doc="samples per pixel this frame"),
        Field("max_bounces", "u32", doc="surface scatterings (1 = direct light only)"),
        Field("emissive_count", "u32", doc="entries of emissive_triangles"),
        Field("seed", "u32"),
        Field("emissive_total", "f32", doc="sum of the emissive triangles' weights (pdf scale)"),
        Field("reset", "u32", doc="1: start the accumulation over"),
        Field("_pad0", "u32"),
    ),
    doc="One frame of the progressive path tracer.",
)

HYBRID = Struct(
    "HybridParams",
    (
        Field("ao_rays", "u32"),
        Field("ao_radius", "f32", doc="metres: occluders further away do not count"),
        Field("reflection_roughness", "f32", doc="perceptual roughness above which IBL takes over"),
        Field("step", "u32", doc="a-trous: pixel step of this iteration (1, 2, 4, ...)"),
        Field("temporal_alpha", "f32", doc="smallest weight of the new frame"),
        Field("reset", "u32", doc="1: drop the history"),
        Field("_pad0", "u32"),
        Field("_pad1", "u32"),
    ),
    doc="Constants of the hybrid ray-traced effects and their denoiser.",
)

STRUCTS: tuple[Struct, ...] = (
    VIEW,
    FRAME,
    VERTEX_POSITION,
    VERTEX_ATTRIBUTES,
    REST_VERTEX,
    SKIN_INFLUENCES,
    MORPH_DELTA,
    DEFORM_JOB,
    LIGHT,
    SHADOW,
    SHADOW_VIEW,
    SHADOW_AOV,
    INSTANCE,
    DRAW_GROUP,
    CULL_PARAMS,
    TEXTURE_TRANSFORM,
    MATERIAL,
    FRAGMENT_NODE,
    LIGHT_BOUNDS,
    CLUSTER_BOUNDS,
    COLUMN_PLANES,
    LIGHT_GRID,
    ENVIRONMENT,
    PREFILTER_LEVEL,
    ATMOSPHERE,
    ACCUMULATE,
    TAA,
    BLOOM,
    EXPOSURE,
    EXPOSURE_STATE,
    TONEMAP,
    GTAO,
    BVH_NODE,
    BVH_TRIANGLE,
    BVH_SEGMENT,
    BVH_BUILD,
    EMISSIVE_TRIANGLE,
    PATH_TRACE,
    HYBRID,
)

GENERATED_WGSL = Path(__file__).resolve().parent.parent / "shaders" / "generated" / "layouts.wgsl"


def generate_wgsl() -> str:
    """The text of shaders/generated/layouts.wgsl."""
    out = [
        "// Generated from froxel/gpu/layouts.py by `python -m froxel.gpu.layouts`. Do not edit.",
        "",
    ]
    out += [f"const {name}: u32 = {value}u;" for name, value in CONSTANTS.items()]
    for s in STRUCTS:
        out += ["", s.wgsl()]
    out += ["", vertex_input_wgsl()]
    return "\n".join(out) + "\n"


_VERTEX_FORMATS = {1: "float32", 2: "float32x2", 3: "float32x3", 4: "float32x4"}
_VECTOR_TYPES = {1: "f32", 2: "vec2f", 3: "vec3f", 4: "vec4f"}


def vertex_buffer_layouts() -> list[dict[str, object]]:
    """The wgpu vertex-buffer layouts of the vertex streams (one buffer per stream)."""
    layouts: list[dict[str, object]] = []
    for stream in VERTEX_STREAMS:
        attributes = [
            {
                "format": _VERTEX_FORMATS[f.count],
                "offset": stream.offset(f.name),
                "shader_location": f.location,
            }
            for f in stream.fields
        ]
        layouts.append(
            {"array_stride": stream.size, "step_mode": "vertex", "attributes": attributes}
        )
    return layouts


def vertex_input_wgsl() -> str:
    """The vertex stage's input struct, one @location per stream field."""
    lines = ["// The vertex streams as vertex-stage inputs.", "struct VertexIn {"]
    for stream in VERTEX_STREAMS:
        for f in stream.fields:
            lines.append(f"    @location({f.location}) {f.name}: {_VECTOR_TYPES[f.count]},")
    lines += [
        "    @builtin(instance_index) instance: u32,",
        "    @builtin(vertex_index) vertex: u32,  // includes the draw's base vertex",
        "}",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    GENERATED_WGSL.write_text(generate_wgsl())
    print(f"wrote {GENERATED_WGSL}")
