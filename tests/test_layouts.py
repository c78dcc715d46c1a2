"""gpu/layouts.py: schema -> numpy dtype offsets follow WGSL's alignment rules, the checked-in
shaders/generated/layouts.wgsl is the generator's output, and a GPU kernel that copies every
field of every struct shows that WGSL and numpy agree on where each byte lives."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from froxel.gpu.layouts import (
    ATMOSPHERE,
    ENVIRONMENT,
    FRAME,
    GENERATED_WGSL,
    LIGHT_GRID,
    MATERIAL,
    PREFILTER_LEVEL,
    STRUCTS,
    TEXTURE_TRANSFORM,
    VIEW,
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


def test_uniform_structs_have_no_arrays() -> None:
    """ViewUniforms and FrameUniforms are bound as uniform buffers, where WGSL requires 16-byte
    array strides and struct-member alignment the storage rules of the schema do not apply;
    keep them flat."""
    for struct in (VIEW, FRAME):
        assert all(f.count == 0 and not isinstance(f.type, Struct) for f in struct.fields)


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

# Structs bound as uniform buffers in froxel (their copy also goes through var<uniform>, where
# WGSL's uniform layout rules apply).
UNIFORM_STRUCTS = (VIEW, FRAME, ENVIRONMENT, LIGHT_GRID, PREFILTER_LEVEL, ATMOSPHERE)
ROUND_TRIP_STRUCTS = (*(s for s in STRUCTS if s is not TEXTURE_TRANSFORM), TRICKY)


def _copy_lines(struct: Struct, dst: str, src: str) -> list[str]:
    """WGSL statements copying every leaf field of ``struct`` from src to dst, by name."""
    lines = []
    for f in struct.fields:
        if isinstance(f.type, Struct):
            if f.count:
                inner = _copy_lines(f.type, f"{dst}.{f.name}[k]", f"{src}.{f.name}[k]")
                lines.append(f"for (var k = 0u; k < {f.count}u; k++) {{ {' '.join(inner)} }}")
            else:
                lines += _copy_lines(f.type, f"{dst}.{f.name}", f"{src}.{f.name}")
        elif f.count:
            copy = f"{dst}.{f.name}[k] = {src}.{f.name}[k];"
            lines.append(f"for (var k = 0u; k < {f.count}u; k++) {{ {copy} }}")
        else:
            lines.append(f"{dst}.{f.name} = {src}.{f.name};")
    return lines


def round_trip_kernel(struct: Struct) -> tuple[str, str]:
    """Copies every field of ``struct``: storage in -> storage out (bindings 0, 1) and, for a
    uniform struct, record 0 again through a uniform binding (2 -> 3); for ViewUniforms also a
    matrix product (4)."""
    t = struct.name
    decls = [
        f"@group(2) @binding(0) var<storage, read> s_in: array<{t}>;",
        f"@group(2) @binding(1) var<storage, read_write> s_out: array<{t}>;",
    ]
    body = _copy_lines(struct, "s_out[i]", "s_in[i]")
    if struct in UNIFORM_STRUCTS:
        decls += [
            f"@group(2) @binding(2) var<uniform> u_in: {t};",
            f"@group(2) @binding(3) var<storage, read_write> u_out: array<{t}>;",
        ]
        body += ["if (i == 0u) {", *_copy_lines(struct, "u_out[0]", "u_in"), "}"]
    if struct is VIEW:
        decls.append("@group(2) @binding(4) var<storage, read_write> matrix_out: array<vec4f>;")
        body += [
            "if (i == 0u) {",
            "    // WGSL matrix * column vector, to compare with numpy's M @ v.",
            "    matrix_out[0] = u_in.view_proj * vec4f(1.0, 2.0, 3.0, 4.0);",
            "    matrix_out[1] = u_in.inv_view[3];",
            "}",
        ]
    text = "\n".join(decls) + (
        "\n\n@compute @workgroup_size(1)\nfn round_trip(@builtin(global_invocation_id) id: "
        "vec3u) {\n    let i = id.x;\n    " + "\n    ".join(body) + "\n}\n"
    )
    return f"test_layouts_round_trip_{t}.wgsl", text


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


def test_round_trip_covers_every_struct() -> None:
    # TextureTransform is covered through MaterialParams.uv.
    assert set(STRUCTS) - {TEXTURE_TRANSFORM} <= set(ROUND_TRIP_STRUCTS)
    kernel = round_trip_kernel(MATERIAL)[1]
    assert "s_out[i].uv[k].texture = s_in[i].uv[k].texture;" in kernel


@pytest.mark.parametrize("struct", ROUND_TRIP_STRUCTS, ids=lambda s: s.name)
def test_gpu_round_trip_of_every_field(shared, struct: Struct) -> None:
    """Copying every field struct-to-struct on the GPU reproduces the field bytes numpy wrote
    and leaves untouched exactly the bytes numpy considers padding. Both the WGSL declaration and
    the dtype come from the same ordered schema, so equal field coverage means equal offsets
    (computed independently: by naga from the declaration, by layouts.py for numpy)."""
    rng = np.random.default_rng(11)
    n = 3
    records, mask = random_records(struct, n, rng)
    outputs = {1: np.full(records.nbytes, OUTPUT_PREFILL, np.uint8)}
    expected = {1: (records, mask)}
    uniforms = {}
    if struct in UNIFORM_STRUCTS:
        record, umask = random_records(struct, 1, rng)
        if struct is VIEW:
            m = rng.normal(size=(4, 4))  # a real transform for the matrix check
            record["view_proj"] = write_matrix(m)
            outputs[4] = np.zeros((2, 4), np.float32)
        uniforms[2] = record
        outputs[3] = np.full(struct.size, OUTPUT_PREFILL, np.uint8)
        expected[3] = (record, umask)
    out = compute_with_buffers(
        shared,
        [
            "generated/layouts.wgsl",
            ("test_layouts_tricky.wgsl", INNER.wgsl() + "\n\n" + TRICKY.wgsl()),
            round_trip_kernel(struct),
        ],
        entry="round_trip",
        inputs={0: records},
        uniforms=uniforms,
        outputs=outputs,
        workgroups=(n, 1, 1),
    )
    for binding, (source, field_mask) in expected.items():
        src = source.view(np.uint8).ravel()
        got = out[binding]
        np.testing.assert_array_equal(
            got[field_mask], src[field_mask], err_msg=f"field bytes, binding {binding}"
        )
        assert np.all(got[~field_mask] == OUTPUT_PREFILL), (
            f"WGSL wrote bytes numpy calls padding (binding {binding})"
        )
    if struct is VIEW:
        np.testing.assert_allclose(out[4][0], m @ np.array([1.0, 2.0, 3.0, 4.0]), rtol=1e-5)
        inv_view = uniforms[2]["inv_view"].reshape(4, 4)  # column-major: rows are columns
        np.testing.assert_array_equal(out[4][1], inv_view[3])
