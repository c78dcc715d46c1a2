"""gpu/layouts.py: schema -> numpy dtype offsets follow WGSL's alignment rules, the checked-in
shaders/generated/layouts.wgsl is the generator's output, and a GPU kernel that copies every
field of every struct shows that WGSL and numpy agree on where each byte lives."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from froxel.gpu.layouts import (
    ATMOSPHERE,
    CLUSTER_BOUNDS,
    COLUMN_PLANES,
    ENVIRONMENT,
    FRAME,
    GENERATED_WGSL,
    LIGHT,
    LIGHT_BOUNDS,
    LIGHT_GRID,
    MATERIAL,
    OBJECT,
    PREFILTER_LEVEL,
    STRUCTS,
    TEXTURE_TRANSFORM,
    Field,
    Struct,
    generate_wgsl,
    write_matrix,
)
from froxel.gpu.shaders import check_generated_layouts
from tests.harness import compute_with_buffers

# WGSL spec, "Alignment and Size": (AlignOf, SizeOf) of the types froxel uses.
WGSL_ALIGN_SIZE = {
    "f32": (4, 4),
    "u32": (4, 4),
    "i32": (4, 4),
    "vec2f": (8, 8),
    "vec2u": (8, 8),
    "vec3f": (16, 12),
    "vec4f": (16, 16),
    "vec4u": (16, 16),
    "vec4i": (16, 16),
    "mat4x4f": (16, 64),
}

INNER = Struct("LayoutInner", (Field("v", "vec3f"), Field("s", "u32"), Field("w", "vec2f")))
TRICKY = Struct(
    "LayoutTricky",
    (
        Field("a", "f32"),
        Field("b", "vec3f"),  # aligned up to 16
        Field("c", "f32"),  # fills vec3f's last 4 bytes
        Field("d", "vec2f"),  # 8-aligned, right after c
        Field("e", "u32"),
        Field("f", "vec3f"),
        Field("g", "mat4x4f"),
        Field("h", "vec2f", count=3),  # array stride 8
        Field("inner", INNER, count=2),  # struct array stride = roundUp(16, 32)
        Field("z", "f32"),  # struct size rounds up to 16
    ),
)


@pytest.mark.parametrize(
    ("struct", "expected_offsets", "size"),
    [
        (
            TRICKY,
            {
                "a": 0,
                "b": 16,
                "c": 28,
                "d": 32,
                "e": 40,
                "f": 48,
                "g": 64,
                "h": 128,
                "inner": 160,
                "z": 224,
            },
            240,
        ),
        (INNER, {"v": 0, "s": 12, "w": 16}, 32),
        (Struct("S1", (Field("x", "vec3f"), Field("y", "vec3f"))), {"x": 0, "y": 16}, 32),
        (Struct("S2", (Field("x", "f32"), Field("m", "mat4x4f"))), {"x": 0, "m": 16}, 80),
        (Struct("S3", (Field("x", "vec2f"), Field("y", "f32"))), {"x": 0, "y": 8}, 16),
        (Struct("S4", (Field("x", "u32"), Field("y", "vec4u"))), {"x": 0, "y": 16}, 32),
    ],
)
def test_offsets_follow_wgsl_rules(
    struct: Struct, expected_offsets: dict[str, int], size: int
) -> None:
    """Offsets worked out by hand from the WGSL spec's table (vec3 aligns to 16 but is 12 bytes,
    so a scalar fits after it; arrays and structs round their element to its alignment)."""
    for name, offset in expected_offsets.items():
        assert struct.offset(name) == offset, name
        assert struct.dtype.fields[name][1] == offset, name
    assert struct.size == size and struct.dtype.itemsize == size


def test_arrays_of_vec3_are_rejected() -> None:
    """WGSL strides array<vec3f> at 16 bytes; numpy would pack the subarray at 12, so the dtype
    and the shader would disagree on every element after the first."""
    with pytest.raises(ValueError, match="vec4"):
        Struct("Bad", (Field("p", "vec3f", count=2),))


@pytest.mark.parametrize("struct", STRUCTS, ids=lambda s: s.name)
def test_every_schema_obeys_alignment(struct: Struct) -> None:
    """Each field starts at a multiple of its WGSL alignment, after the previous one ends, and
    the struct's size is a multiple of its largest alignment."""
    end, largest = 0, 1
    for f in struct.fields:
        if isinstance(f.type, Struct):
            align, size = f.type.align, f.type.size
        else:
            align, size = WGSL_ALIGN_SIZE[f.type]
        stride = -(-size // align) * align
        offset = struct.offset(f.name)
        assert offset % align == 0 and offset >= end, f.name
        end = offset + (stride * f.count if f.count else size)
        largest = max(largest, align)
    assert struct.size % largest == 0 and struct.size >= end
    assert struct.align == largest


def test_uniform_struct_has_no_arrays() -> None:
    """FrameUniforms is bound as a uniform buffer, where WGSL requires 16-byte array strides and
    struct-member alignment the storage rules of the schema do not apply; keep it flat."""
    assert all(f.count == 0 and not isinstance(f.type, Struct) for f in FRAME.fields)


def test_checked_in_layouts_match_generator() -> None:
    assert GENERATED_WGSL.read_text() == generate_wgsl()
    assert check_generated_layouts()


def test_write_matrix_is_column_major() -> None:
    m = np.arange(16.0).reshape(4, 4)
    flat = write_matrix(m).ravel()
    # WGSL mat4x4f memory: column 0 (m[0][0..3]) first.
    np.testing.assert_array_equal(flat[:4], m[:, 0])
    np.testing.assert_array_equal(flat[12:], m[:, 3])


# --- GPU round trip ---------------------------------------------------------------------------

ROUND_TRIP: tuple[str, str] = (
    "test_layouts_round_trip.wgsl",
    """\
@group(1) @binding(0) var<storage, read> light_in: array<Light>;
@group(1) @binding(1) var<storage, read_write> light_out: array<Light>;
@group(1) @binding(2) var<storage, read> object_in: array<ObjectData>;
@group(1) @binding(3) var<storage, read_write> object_out: array<ObjectData>;
@group(1) @binding(4) var<storage, read> material_in: array<MaterialParams>;
@group(1) @binding(5) var<storage, read_write> material_out: array<MaterialParams>;
@group(1) @binding(6) var<storage, read> tricky_in: array<LayoutTricky>;
@group(1) @binding(7) var<storage, read_write> tricky_out: array<LayoutTricky>;
@group(1) @binding(8) var<uniform> frame_in: FrameUniforms;
@group(1) @binding(9) var<storage, read_write> frame_out: array<FrameUniforms>;
@group(1) @binding(10) var<storage, read_write> matrix_out: array<vec4f>;
@group(1) @binding(11) var<storage, read> bounds_in: array<LightBounds>;
@group(1) @binding(12) var<storage, read_write> bounds_out: array<LightBounds>;
@group(1) @binding(13) var<storage, read> cluster_in: array<ClusterBounds>;
@group(1) @binding(14) var<storage, read_write> cluster_out: array<ClusterBounds>;
@group(1) @binding(15) var<storage, read> planes_in: array<ColumnPlanes>;
@group(1) @binding(16) var<storage, read_write> planes_out: array<ColumnPlanes>;
@group(1) @binding(17) var<storage, read> grid_in: array<LightGrid>;
@group(1) @binding(18) var<storage, read_write> grid_out: array<LightGrid>;
@group(1) @binding(19) var<storage, read> env_in: array<EnvironmentUniforms>;
@group(1) @binding(20) var<storage, read_write> env_out: array<EnvironmentUniforms>;
@group(1) @binding(21) var<storage, read> level_in: array<PrefilterLevel>;
@group(1) @binding(22) var<storage, read_write> level_out: array<PrefilterLevel>;
@group(1) @binding(23) var<storage, read> atmosphere_in: array<AtmosphereParams>;
@group(1) @binding(24) var<storage, read_write> atmosphere_out: array<AtmosphereParams>;

@compute @workgroup_size(1)
fn round_trip(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    light_out[i].position = light_in[i].position;
    light_out[i].range = light_in[i].range;
    light_out[i].direction = light_in[i].direction;
    light_out[i].kind = light_in[i].kind;
    light_out[i].color = light_in[i].color;
    light_out[i].intensity = light_in[i].intensity;
    light_out[i].spot_scale = light_in[i].spot_scale;
    light_out[i].spot_offset = light_in[i].spot_offset;
    light_out[i].influence_radius = light_in[i].influence_radius;
    light_out[i]._pad0 = light_in[i]._pad0;

    object_out[i].model = object_in[i].model;
    object_out[i].normal_matrix = object_in[i].normal_matrix;
    object_out[i].material = object_in[i].material;
    object_out[i].mirrored = object_in[i].mirrored;
    object_out[i]._pad1 = object_in[i]._pad1;
    object_out[i]._pad2 = object_in[i]._pad2;

    material_out[i].base_color_factor = material_in[i].base_color_factor;
    material_out[i].emissive = material_in[i].emissive;
    material_out[i].metallic = material_in[i].metallic;
    material_out[i].roughness = material_in[i].roughness;
    material_out[i].normal_scale = material_in[i].normal_scale;
    material_out[i].occlusion_strength = material_in[i].occlusion_strength;
    material_out[i].alpha_cutoff = material_in[i].alpha_cutoff;
    material_out[i].alpha_mode = material_in[i].alpha_mode;
    material_out[i].texture_mask = material_in[i].texture_mask;
    material_out[i]._pad0 = material_in[i]._pad0;
    material_out[i]._pad1 = material_in[i]._pad1;
    for (var t = 0u; t < MATERIAL_TEXTURE_COUNT; t++) {
        material_out[i].uv[t].row0 = material_in[i].uv[t].row0;
        material_out[i].uv[t].texcoord = material_in[i].uv[t].texcoord;
        material_out[i].uv[t].row1 = material_in[i].uv[t].row1;
        material_out[i].uv[t]._pad0 = material_in[i].uv[t]._pad0;
    }

    tricky_out[i].a = tricky_in[i].a;
    tricky_out[i].b = tricky_in[i].b;
    tricky_out[i].c = tricky_in[i].c;
    tricky_out[i].d = tricky_in[i].d;
    tricky_out[i].e = tricky_in[i].e;
    tricky_out[i].f = tricky_in[i].f;
    tricky_out[i].g = tricky_in[i].g;
    for (var k = 0u; k < 3u; k++) {
        tricky_out[i].h[k] = tricky_in[i].h[k];
    }
    for (var k = 0u; k < 2u; k++) {
        tricky_out[i].inner[k].v = tricky_in[i].inner[k].v;
        tricky_out[i].inner[k].s = tricky_in[i].inner[k].s;
        tricky_out[i].inner[k].w = tricky_in[i].inner[k].w;
    }
    tricky_out[i].z = tricky_in[i].z;

    bounds_out[i].center_vs = bounds_in[i].center_vs;
    bounds_out[i].radius = bounds_in[i].radius;
    bounds_out[i].axis_vs = bounds_in[i].axis_vs;
    bounds_out[i].is_spot = bounds_in[i].is_spot;
    bounds_out[i].cos_outer = bounds_in[i].cos_outer;
    bounds_out[i].sin_outer = bounds_in[i].sin_outer;
    bounds_out[i]._pad0 = bounds_in[i]._pad0;
    bounds_out[i]._pad1 = bounds_in[i]._pad1;

    cluster_out[i].min_vs = cluster_in[i].min_vs;
    cluster_out[i]._pad0 = cluster_in[i]._pad0;
    cluster_out[i].max_vs = cluster_in[i].max_vs;
    cluster_out[i]._pad1 = cluster_in[i]._pad1;

    for (var k = 0u; k < 4u; k++) {
        planes_out[i].planes[k] = planes_in[i].planes[k];
    }

    grid_out[i].dims = grid_in[i].dims;
    grid_out[i].tile_size = grid_in[i].tile_size;
    grid_out[i].slice_scale = grid_in[i].slice_scale;
    grid_out[i].slice_bias = grid_in[i].slice_bias;
    grid_out[i].depth_near = grid_in[i].depth_near;
    grid_out[i].depth_far = grid_in[i].depth_far;
    grid_out[i].capacity = grid_in[i].capacity;
    grid_out[i].first_local = grid_in[i].first_local;

    env_out[i].rotation = env_in[i].rotation;
    env_out[i].intensity = env_in[i].intensity;
    env_out[i].max_lod = env_in[i].max_lod;
    env_out[i].enabled = env_in[i].enabled;
    env_out[i].background = env_in[i].background;
    env_out[i].background_color = env_in[i].background_color;
    env_out[i].sun_cos_radius = env_in[i].sun_cos_radius;
    env_out[i].sun_direction = env_in[i].sun_direction;
    env_out[i]._pad0 = env_in[i]._pad0;
    env_out[i].sun_radiance = env_in[i].sun_radiance;
    env_out[i]._pad1 = env_in[i]._pad1;

    level_out[i].perceptual_roughness = level_in[i].perceptual_roughness;
    level_out[i].source_size = level_in[i].source_size;
    level_out[i].sample_count = level_in[i].sample_count;
    level_out[i]._pad0 = level_in[i]._pad0;

    atmosphere_out[i].sun_direction = atmosphere_in[i].sun_direction;
    atmosphere_out[i].sun_illuminance = atmosphere_in[i].sun_illuminance;
    atmosphere_out[i].rayleigh_scattering = atmosphere_in[i].rayleigh_scattering;
    atmosphere_out[i].rayleigh_scale_height = atmosphere_in[i].rayleigh_scale_height;
    atmosphere_out[i].mie_scattering = atmosphere_in[i].mie_scattering;
    atmosphere_out[i].mie_scale_height = atmosphere_in[i].mie_scale_height;
    atmosphere_out[i].mie_absorption = atmosphere_in[i].mie_absorption;
    atmosphere_out[i].mie_g = atmosphere_in[i].mie_g;
    atmosphere_out[i].ozone_absorption = atmosphere_in[i].ozone_absorption;
    atmosphere_out[i].ozone_center = atmosphere_in[i].ozone_center;
    atmosphere_out[i].ground_albedo = atmosphere_in[i].ground_albedo;
    atmosphere_out[i].ozone_half_width = atmosphere_in[i].ozone_half_width;
    atmosphere_out[i].ground_radius = atmosphere_in[i].ground_radius;
    atmosphere_out[i].top_radius = atmosphere_in[i].top_radius;
    atmosphere_out[i].observer_altitude = atmosphere_in[i].observer_altitude;
    atmosphere_out[i]._pad0 = atmosphere_in[i]._pad0;

    if (i == 0u) {
        frame_out[0].view = frame_in.view;
        frame_out[0].proj = frame_in.proj;
        frame_out[0].view_proj = frame_in.view_proj;
        frame_out[0].inv_view = frame_in.inv_view;
        frame_out[0].inv_proj = frame_in.inv_proj;
        frame_out[0].inv_view_proj = frame_in.inv_view_proj;
        frame_out[0].camera_position = frame_in.camera_position;
        frame_out[0].exposure = frame_in.exposure;
        frame_out[0].viewport = frame_in.viewport;
        frame_out[0].near = frame_in.near;
        frame_out[0].far = frame_in.far;
        frame_out[0].orthographic = frame_in.orthographic;
        frame_out[0].frame_index = frame_in.frame_index;
        frame_out[0].light_count = frame_in.light_count;
        frame_out[0].directional_count = frame_in.directional_count;
        frame_out[0].time = frame_in.time;
        frame_out[0].light_cutoff = frame_in.light_cutoff;
        // WGSL matrix * column vector, to compare with numpy's M @ v.
        matrix_out[0] = frame_in.view_proj * vec4f(1.0, 2.0, 3.0, 4.0);
        matrix_out[1] = frame_in.inv_view[3];
    }
}
""",
)

INPUT_PADDING = 0xA5  # bytes of the input outside every numpy field
OUTPUT_PREFILL = 0x5A  # what the output holds before the kernel runs


def leaf_fields(dtype: np.dtype, base: int = 0) -> Iterator[tuple[int, np.dtype]]:
    """(byte offset, scalar dtype) of every scalar element of a structured dtype."""
    for name in dtype.names or ():
        sub, offset = dtype.fields[name][:2]
        yield from _leaves(sub, base + offset)


def _leaves(dt: np.dtype, base: int) -> Iterator[tuple[int, np.dtype]]:
    if dt.subdtype is not None:
        elem, shape = dt.subdtype
        for k in range(int(np.prod(shape))):
            yield from _leaves(elem, base + k * elem.itemsize)
    elif dt.names:
        yield from leaf_fields(dt, base)
    else:
        yield base, dt


def random_records(
    struct: Struct, n: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """n records with every scalar field random (normal floats, so no flush-to-zero or NaN
    canonicalisation on the way through the GPU) and every padding byte INPUT_PADDING.
    Returns (records, byte mask of field bytes)."""
    raw = np.full(n * struct.size, INPUT_PADDING, np.uint8)
    covered = np.zeros(struct.size, bool)
    for offset, dt in leaf_fields(struct.dtype):
        covered[offset : offset + dt.itemsize] = True
    for r in range(n):
        for offset, dt in leaf_fields(struct.dtype):
            at = r * struct.size + offset
            if dt.kind == "f":
                value = np.array(rng.uniform(0.5, 1000.0) * rng.choice([-1, 1]), dt)
            else:
                value = np.array(rng.integers(0, 2**32, dtype=np.uint64), np.uint64).astype(dt)
            raw[at : at + dt.itemsize] = np.frombuffer(value.tobytes(), np.uint8)
    return raw.view(struct.dtype), np.tile(covered, n)


def test_gpu_round_trip_of_every_field(shared) -> None:
    """Copying every field struct-to-struct on the GPU reproduces the field bytes numpy wrote
    and leaves untouched exactly the bytes numpy considers padding. Both the WGSL declaration and
    the dtype come from the same ordered schema, so equal field coverage means equal offsets."""
    assert {s.name for s in STRUCTS} == {
        "FrameUniforms",
        "Light",
        "ObjectData",
        "TextureTransform",
        "MaterialParams",
        "LightBounds",
        "ClusterBounds",
        "ColumnPlanes",
        "LightGrid",
        "EnvironmentUniforms",
        "PrefilterLevel",
        "AtmosphereParams",
    }
    # Every field of every struct appears in the kernel (TextureTransform through uv[t]).
    kernel = ROUND_TRIP[1]
    for struct, prefix in (
        (LIGHT, "light"),
        (OBJECT, "object"),
        (MATERIAL, "material"),
        (TRICKY, "tricky"),
        (LIGHT_BOUNDS, "bounds"),
        (CLUSTER_BOUNDS, "cluster"),
        (COLUMN_PLANES, "planes"),
        (LIGHT_GRID, "grid"),
        (ENVIRONMENT, "env"),
        (PREFILTER_LEVEL, "level"),
        (ATMOSPHERE, "atmosphere"),
    ):
        for f in struct.fields:
            assert f"{prefix}_out[i].{f.name}" in kernel, (struct.name, f.name)
    for f in FRAME.fields:
        assert f"frame_out[0].{f.name} = frame_in.{f.name}" in kernel, f.name
    for f in TEXTURE_TRANSFORM.fields:
        assert f"uv[t].{f.name} = material_in[i].uv[t].{f.name}" in kernel, f.name

    rng = np.random.default_rng(11)
    n = 3
    inputs, masks = {}, {}
    for binding, struct in (
        (0, LIGHT),
        (2, OBJECT),
        (4, MATERIAL),
        (6, TRICKY),
        (11, LIGHT_BOUNDS),
        (13, CLUSTER_BOUNDS),
        (15, COLUMN_PLANES),
        (17, LIGHT_GRID),
        (19, ENVIRONMENT),
        (21, PREFILTER_LEVEL),
        (23, ATMOSPHERE),
    ):
        inputs[binding], masks[binding + 1] = random_records(struct, n, rng)
    frame, frame_mask = random_records(FRAME, 1, rng)
    masks[9] = frame_mask
    # The matrices of the frame are real transforms for the matrix check below.
    m = rng.normal(size=(4, 4))
    frame["view_proj"] = write_matrix(m)
    outputs = {b + 1: np.full(a.nbytes, OUTPUT_PREFILL, np.uint8) for b, a in inputs.items()}
    outputs[9] = np.full(FRAME.size, OUTPUT_PREFILL, np.uint8)
    outputs[10] = np.zeros((2, 4), np.float32)
    out = compute_with_buffers(
        shared,
        [
            "generated/layouts.wgsl",
            ("test_layouts_tricky.wgsl", INNER.wgsl() + "\n\n" + TRICKY.wgsl()),
            ROUND_TRIP,
        ],
        entry="round_trip",
        inputs=inputs,
        uniforms={8: frame},
        outputs=outputs,
        workgroups=(n, 1, 1),
    )
    sources = {**{b + 1: a for b, a in inputs.items()}, 9: frame}
    for binding, source in sources.items():
        src = source.view(np.uint8).ravel()
        got, mask = out[binding], masks[binding]
        np.testing.assert_array_equal(
            got[mask], src[mask], err_msg=f"field bytes, binding {binding}"
        )
        assert np.all(got[~mask] == OUTPUT_PREFILL), (
            f"WGSL wrote bytes numpy calls padding (binding {binding})"
        )
    np.testing.assert_allclose(out[10][0], m @ np.array([1.0, 2.0, 3.0, 4.0]), rtol=1e-5)
    inv_view = frame["inv_view"].reshape(4, 4)  # as stored: column-major rows are columns
    np.testing.assert_array_equal(out[10][1], inv_view[3])
