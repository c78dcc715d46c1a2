"""glTF loading: every array the builder wrote must come back, with glTF's conversions applied
(checked against formulas written out here, not against the loader's own helpers)."""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from froxel.errors import AssetError, AssetWarning, UnsupportedError
from froxel.scene.gltf import SUPPORTED_EXTENSIONS, load_gltf
from froxel.scene.limits import Limits
from froxel.scene.types import AlphaMode, LightType
from tests.gltf_builder import (
    QUAD_INDICES,
    QUAD_NORMALS,
    QUAD_POSITIONS,
    QUAD_UVS,
    GltfBuilder,
    jpeg_bytes,
    png_bytes,
    quad_scene,
)

TRIANGLE = np.array([[0, 0, 0], [2, 0, 0], [0, 1, 0]], np.float32)
UP = np.tile(np.array([0, 0, 1], np.float32), (3, 1))


def _one_primitive(tmp_path, builder: GltfBuilder, name: str = "a.gltf"):
    scene = load_gltf(builder.write_gltf(tmp_path / name))
    assert len(scene.meshes) == 1 and len(scene.meshes[0].primitives) == 1
    return scene.meshes[0].primitives[0]


def _triangle_builder(**attributes) -> GltfBuilder:
    b = GltfBuilder()
    prim = b.primitive(TRIANGLE, normals=UP)
    for name, accessor in attributes.items():
        prim["attributes"][name] = accessor(b)
    b.scene([b.node(mesh=b.mesh(prim))])
    return b


# Reference dequantisation, glTF 2.0 sec. 3.11 table (signed: max(c / (2^(b-1) - 1), -1)).
NORMALIZED = {
    5120: lambda c: np.maximum(c / 127.0, -1.0),
    5121: lambda c: c / 255.0,
    5122: lambda c: np.maximum(c / 32767.0, -1.0),
    5123: lambda c: c / 65535.0,
}
EXTREMES = {
    5120: [[-128, -127], [0, 127], [-1, 64]],
    5121: [[0, 255], [1, 128], [254, 3]],
    5122: [[-32768, -32767], [0, 32767], [-1, 12345]],
    5123: [[0, 65535], [1, 32768], [65534, 7]],
    5125: [[0, 4294967295], [1, 65536], [7, 3]],
    5126: [[-1.5, 0.25], [1e-7, 3e4], [0.0, -0.0]],
}


@pytest.mark.parametrize("normalized", [False, True])
@pytest.mark.parametrize("component_type", sorted(EXTREMES))
def test_component_types_and_normalized_integers(tmp_path, component_type, normalized):
    if normalized and component_type in (5125, 5126):
        pytest.skip("glTF forbids normalized UNSIGNED_INT and FLOAT accessors")
    raw = np.array(EXTREMES[component_type])
    b = _triangle_builder(
        TEXCOORD_0=lambda b: b.accessor(raw, component_type=component_type, normalized=normalized)
    )
    uv = _one_primitive(tmp_path, b).texcoords[0]
    expected = NORMALIZED[component_type](raw.astype(np.float64)) if normalized else raw
    assert uv.dtype == np.float32
    np.testing.assert_allclose(uv, expected, rtol=1e-6)


def test_normalized_colors_vec3_get_alpha_one(tmp_path):
    raw = np.array([[255, 0, 128], [0, 255, 0], [10, 20, 30]])
    b = _triangle_builder(COLOR_0=lambda b: b.accessor(raw, component_type=5121, normalized=True))
    colors = _one_primitive(tmp_path, b).colors
    np.testing.assert_allclose(colors[:, :3], raw / 255.0, rtol=1e-6)
    np.testing.assert_array_equal(colors[:, 3], 1.0)


@pytest.mark.parametrize("index_type", [5121, 5123, 5125])
def test_index_component_types(tmp_path, index_type):
    b = quad_scene(index_type=index_type)
    prim = load_gltf(b.write_gltf(tmp_path / "q.gltf")).meshes[0].primitives[0]
    np.testing.assert_array_equal(prim.indices, QUAD_INDICES)
    assert prim.indices.dtype == np.uint32


def test_byte_stride_interleaved_attributes(tmp_path):
    rng = np.random.default_rng(1)
    positions = rng.normal(size=(6, 3)).astype(np.float32)
    normals = rng.normal(size=(6, 3)).astype(np.float32)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    uvs = rng.random((6, 2)).astype(np.float32)
    b = GltfBuilder()
    pos, nrm, uv = b.interleaved([positions, normals, uvs], stride=36)  # 32 bytes + 4 padding
    mesh = b.mesh({"attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv}})
    b.scene([b.node(mesh=mesh)])
    prim = _one_primitive(tmp_path, b)
    np.testing.assert_array_equal(prim.positions, positions)
    np.testing.assert_allclose(prim.normals, normals, rtol=1e-6)
    np.testing.assert_array_equal(prim.texcoords[0], uvs)


def test_strided_accessor_of_one_component_type(tmp_path):
    raw = np.array([[1, 2], [3, 4], [5, 6]])
    b = _triangle_builder(
        TEXCOORD_0=lambda b: b.accessor(raw, component_type=5123, stride=8, normalized=True)
    )
    np.testing.assert_allclose(_one_primitive(tmp_path, b).texcoords[0], raw / 65535.0, rtol=1e-6)


def test_sparse_accessor_over_buffer_view_and_over_zeros(tmp_path):
    base = np.arange(12, dtype=np.float32).reshape(4, 3)
    b = GltfBuilder()
    over_view = b.sparse_accessor(4, [1, 3], [[10, 11, 12], [13, 14, 15]], base=base)
    over_zeros = b.sparse_accessor(4, [2], [[0, 0, 1]], index_type=5121)
    normals = b.sparse_accessor(4, [0, 1, 2, 3], QUAD_NORMALS, index_type=5125)
    prim = {
        "attributes": {"POSITION": over_view, "NORMAL": normals, "COLOR_0": over_zeros},
        "indices": b.accessor(QUAD_INDICES, component_type=5125),
    }
    b.scene([b.node(mesh=b.mesh(prim))])
    got = _one_primitive(tmp_path, b)
    expected = base.copy()
    expected[1], expected[3] = (10, 11, 12), (13, 14, 15)
    np.testing.assert_array_equal(got.positions, expected)
    colors = np.zeros((4, 4), np.float32)
    colors[:, 3] = 1.0
    colors[2, 2] = 1.0
    np.testing.assert_array_equal(got.colors, colors)


def _rotation_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


def test_hierarchy_trs_then_column_major_matrix(tmp_path):
    b = quad_scene()
    child_local = np.array(
        [[2.0, 0, 0, 1], [0, 3.0, 0, 2], [0, 0, 4.0, 3], [0, 0, 0, 1]]
    )  # scale then translate (row-major here)
    child = b.node(mesh=0, matrix=child_local.T.ravel().tolist())  # column-major in the file
    half = math.sqrt(0.5)
    parent = b.node(
        translation=[5, 0, 0], rotation=[0, 0, half, half], scale=[1, 1, 2], children=[child]
    )
    b.doc["scenes"] = [{"nodes": [parent]}]
    scene = load_gltf(b.write_gltf(tmp_path / "h.gltf"))
    assert scene.roots == [parent]
    np.testing.assert_allclose(scene.nodes[child].matrix, child_local)
    parent_expected = np.eye(4)
    parent_expected[:3, 3] = (5, 0, 0)
    parent_expected = parent_expected @ _rotation_z(math.pi / 2) @ np.diag([1, 1, 2, 1])
    worlds = {inst.node: inst.world for inst in scene.walk()}
    np.testing.assert_allclose(worlds[parent], parent_expected, atol=1e-12)
    np.testing.assert_allclose(worlds[child], parent_expected @ child_local, atol=1e-12)
    # The quad's corner (-1, 1, 0): child -> (-1, 5, 3); parent scale -> (-1, 5, 6), quarter
    # turn about z -> (-5, -1, 6), translation -> (0, -1, 6).
    corner = worlds[child] @ np.array([-1.0, 1.0, 0.0, 1.0])
    np.testing.assert_allclose(corner[:3], [0, -1, 6], atol=1e-12)


@pytest.mark.parametrize("container", ["external", "data-uri", "glb"])
def test_containers_give_identical_scenes(tmp_path, container):
    pixels = np.random.default_rng(2).integers(0, 256, (4, 8, 4), dtype=np.uint8)
    embed = {"external": "file", "data-uri": "data", "glb": "view"}[container]

    def build() -> GltfBuilder:
        b = GltfBuilder()
        tex = b.texture(pixels, embed=embed)
        mat = b.material(pbrMetallicRoughness={"baseColorTexture": {"index": tex}})
        prim = b.primitive(
            QUAD_POSITIONS,
            normals=QUAD_NORMALS,
            texcoords=(QUAD_UVS,),
            indices=QUAD_INDICES,
            material=mat,
        )
        b.scene([b.node(mesh=b.mesh(prim))])
        return b

    b = build()
    if container == "glb":
        path = b.write_glb(tmp_path / "s.glb")
    else:
        path = b.write_gltf(tmp_path / "s.gltf", embed=container == "data-uri")
    scene = load_gltf(path)
    prim = scene.meshes[0].primitives[0]
    np.testing.assert_array_equal(prim.positions, QUAD_POSITIONS)
    np.testing.assert_array_equal(prim.indices, QUAD_INDICES)
    np.testing.assert_array_equal(scene.images[0].pixels, pixels)
    assert scene.materials[0].base_color_texture is not None
    if container == "data-uri":
        assert sorted(p.name for p in tmp_path.iterdir()) == ["s.gltf"]


def test_percent_encoded_uri(tmp_path):
    b = quad_scene()
    path = b.write_gltf(tmp_path / "my model.gltf")
    doc = path.read_text().replace('"my model.bin"', '"my%20model.bin"')
    path.write_text(doc)
    assert load_gltf(path).meshes[0].primitives[0].vertex_count == 4


def test_backslash_uri_and_uppercase_data_scheme(tmp_path):
    b = quad_scene()
    b.image(png_bytes(np.full((1, 1, 4), 9, np.uint8)), embed="file")
    b.add("textures", {"source": 0})
    b.material(emissiveTexture={"index": 0})
    path = b.write_gltf(tmp_path / "q.gltf", embed=True)
    (tmp_path / "tex").mkdir()
    (tmp_path / "image0.png").rename(tmp_path / "tex" / "image0.png")
    doc = path.read_text().replace('"image0.png"', '"tex\\\\image0.png"')
    doc = doc.replace('"data:', '"DATA:')
    path.write_text(doc)
    assert "tex\\\\image0.png" in doc and '"DATA:' in doc
    np.testing.assert_array_equal(load_gltf(path).images[0].pixels, 9)


def test_accessor_min_max_are_not_trusted(tmp_path):
    b = quad_scene()
    b.doc["accessors"][0]["min"] = [0, 0, 0]  # wrong: the quad reaches -1
    b.doc["accessors"][0]["max"] = [1e30, 5, 5]
    scene = load_gltf(b.write_gltf(tmp_path / "q.gltf"))
    np.testing.assert_array_equal(scene.meshes[0].primitives[0].positions, QUAD_POSITIONS)
    lo, hi = scene.bounds()
    np.testing.assert_array_equal(lo, [-1, -1, 0])
    np.testing.assert_array_equal(hi, [1, 1, 0])


def test_missing_normals_become_flat_normals(tmp_path):
    # Two triangles of a bent quad: +Z facing and a face tilted about the x axis.
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 1]], np.float32)
    b = GltfBuilder()
    b.scene([b.node(mesh=b.mesh(b.primitive(positions, indices=[0, 1, 2, 2, 1, 3])))])
    prim = _one_primitive(tmp_path, b)
    assert prim.vertex_count == 6  # flat shading splits the shared vertices
    np.testing.assert_array_equal(prim.positions, positions[[0, 1, 2, 2, 1, 3]])
    n2 = np.cross(positions[1] - positions[2], positions[3] - positions[2])
    n2 = n2 / np.linalg.norm(n2)
    expected = np.array([[0, 0, 1]] * 3 + [n2] * 3)
    np.testing.assert_allclose(prim.normals, expected, atol=1e-6)


def _normal_mapped_quad(tmp_path, uvs, *, texcoord: int = 0, extra_uvs=None):
    texcoords = (uvs,) if extra_uvs is None else (extra_uvs, uvs)
    b = GltfBuilder()
    tex = b.texture(np.full((2, 2, 4), 128, np.uint8))
    mat = b.material(normalTexture={"index": tex, "texCoord": texcoord})
    prim = b.primitive(
        QUAD_POSITIONS,
        normals=QUAD_NORMALS,
        texcoords=texcoords,
        indices=QUAD_INDICES,
        material=mat,
    )
    b.scene([b.node(mesh=b.mesh(prim))])
    return _one_primitive(tmp_path, b)


def _check_tangent_frame(prim, du_dir, dv_dir):
    t = prim.tangents.astype(np.float64)
    n = prim.normals.astype(np.float64)
    np.testing.assert_allclose(np.linalg.norm(t[:, :3], axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(np.einsum("ij,ij->i", t[:, :3], n), 0.0, atol=1e-6)
    assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}
    # Tangent along increasing u; bitangent = cross(N, T) * w along decreasing v (image up).
    np.testing.assert_allclose(t[:, :3], np.tile(du_dir, (len(t), 1)), atol=1e-6)
    bitangent = np.cross(n, t[:, :3]) * t[:, 3:4]
    np.testing.assert_allclose(bitangent, np.tile(-np.asarray(dv_dir), (len(t), 1)), atol=1e-6)


def test_missing_tangents_generated_for_normal_map(tmp_path):
    prim = _normal_mapped_quad(tmp_path, QUAD_UVS)
    # u grows along +x, v grows downwards (-y): bitangent +y, w = +1.
    _check_tangent_frame(prim, [1, 0, 0], [0, -1, 0])
    np.testing.assert_array_equal(prim.tangents[:, 3], 1.0)


def test_mirrored_uvs_flip_tangent_handedness(tmp_path):
    mirrored = QUAD_UVS * [-1, 1] + [1, 0]  # u grows along -x
    prim = _normal_mapped_quad(tmp_path, mirrored)
    _check_tangent_frame(prim, [-1, 0, 0], [0, -1, 0])
    np.testing.assert_array_equal(prim.tangents[:, 3], -1.0)


def test_tangents_follow_the_normal_textures_uv_set(tmp_path):
    rotated = QUAD_UVS[:, ::-1].copy()  # set 0: u along -y, irrelevant to the normal map
    prim = _normal_mapped_quad(tmp_path, QUAD_UVS, texcoord=1, extra_uvs=rotated)
    _check_tangent_frame(prim, [1, 0, 0], [0, -1, 0])


def test_no_tangents_without_normal_texture(tmp_path):
    assert _one_primitive(tmp_path, quad_scene()).tangents is None


def test_given_tangents_are_kept(tmp_path):
    tangents = np.tile(np.array([0, 1, 0, -1], np.float32), (4, 1))
    prim = _one_primitive(tmp_path, quad_scene(tangents=tangents))
    np.testing.assert_array_equal(prim.tangents, tangents)


def test_triangle_strip_and_fan_become_lists(tmp_path):
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 2, 0]], np.float32)
    normals = np.tile([0, 0, 1], (5, 1)).astype(np.float32)
    b = GltfBuilder()
    strip = b.primitive(positions, normals=normals, mode=5)
    fan = b.primitive(positions, normals=normals, indices=[4, 0, 1, 2, 3], mode=6)
    b.scene([b.node(mesh=b.mesh(strip, fan))])
    prims = load_gltf(b.write_gltf(tmp_path / "s.gltf")).meshes[0].primitives
    # glTF 3.7.2.1: strip (v_i, v_{i+1+i%2}, v_{i+2-i%2}); fan (v_{i+1}, v_{i+2}, v_0).
    np.testing.assert_array_equal(prims[0].indices, [0, 1, 2, 1, 3, 2, 2, 3, 4])
    np.testing.assert_array_equal(prims[1].indices, [0, 1, 4, 1, 2, 4, 2, 3, 4])


def test_points_and_lines_skipped_with_one_warning(tmp_path):
    b = GltfBuilder()
    points = b.primitive(TRIANGLE, normals=UP, mode=0)
    lines = b.primitive(TRIANGLE, normals=UP, mode=1)
    tri = b.primitive(TRIANGLE, normals=UP)
    b.scene([b.node(mesh=b.mesh(points, lines, tri))])
    with pytest.warns(AssetWarning) as record:
        scene = load_gltf(b.write_gltf(tmp_path / "p.gltf"))
    assert len(scene.meshes[0].primitives) == 1
    assert sum("points and lines" in str(w.message) for w in record) == 1


def _transform_ref(tmp_path, transform: dict):
    b = quad_scene()
    b.use_extension("KHR_texture_transform")
    tex = b.texture(np.zeros((1, 1, 4), np.uint8))
    b.doc["meshes"][0]["primitives"][0]["material"] = b.material(
        emissiveTexture={"index": tex, "extensions": {"KHR_texture_transform": transform}}
    )
    return load_gltf(b.write_gltf(tmp_path / "t.gltf")).materials[0].emissive_texture


def test_texture_transform_matrix(tmp_path):
    ref = _transform_ref(tmp_path, {"offset": [0.25, 0.5], "rotation": 0.3, "scale": [2, 3]})
    c, s = math.cos(0.3), math.sin(0.3)
    # uv' = offset + R (scale * uv), R turning the UVs counter-clockwise in the image (v down).
    for u, v in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.3, 0.7)]:
        su, sv = 2 * u, 3 * v
        expected = (0.25 + c * su + s * sv, 0.5 - s * su + c * sv)
        np.testing.assert_allclose(ref.transform @ [u, v, 1], [*expected, 1.0], atol=1e-12)
    assert ref.texcoord == 0


def test_texture_transform_rotation_direction_and_texcoord_override(tmp_path):
    ref = _transform_ref(tmp_path, {"rotation": math.pi / 2, "texCoord": 1})
    # A quarter turn counter-clockwise as seen in the image: +u (right) becomes -v (up).
    np.testing.assert_allclose(ref.transform @ [1, 0, 1], [0, -1, 1], atol=1e-12)
    assert ref.texcoord == 1


def test_texture_transform_defaults_to_identity(tmp_path):
    np.testing.assert_array_equal(_transform_ref(tmp_path, {}).transform, np.eye(3))


@pytest.mark.parametrize(
    ("gl", "expected"),
    [
        ({}, ("linear", "linear", "linear", True, "repeat", "repeat")),
        (
            {"magFilter": 9728, "minFilter": 9728},
            ("nearest", "nearest", "nearest", False, "repeat", "repeat"),
        ),
        ({"minFilter": 9729}, ("linear", "linear", "nearest", False, "repeat", "repeat")),
        ({"minFilter": 9984}, ("linear", "nearest", "nearest", True, "repeat", "repeat")),
        ({"minFilter": 9985}, ("linear", "linear", "nearest", True, "repeat", "repeat")),
        ({"minFilter": 9986}, ("linear", "nearest", "linear", True, "repeat", "repeat")),
        (
            {"minFilter": 9987, "wrapS": 33071, "wrapT": 33648},
            ("linear", "linear", "linear", True, "clamp-to-edge", "mirror-repeat"),
        ),
    ],
)
def test_sampler_enums(tmp_path, gl, expected):
    b = quad_scene()
    tex = b.texture(np.zeros((1, 1, 4), np.uint8), sampler=gl)
    b.doc["meshes"][0]["primitives"][0]["material"] = b.material(
        pbrMetallicRoughness={"baseColorTexture": {"index": tex}}
    )
    s = load_gltf(b.write_gltf(tmp_path / "s.gltf")).textures[0].sampler
    got = (s.mag_filter, s.min_filter, s.mipmap_filter, s.use_mipmaps, s.wrap_s, s.wrap_t)
    assert got == expected


def test_materials_factors_and_textures(tmp_path):
    b = quad_scene()
    b.use_extension("KHR_materials_emissive_strength")
    t0 = b.texture(np.zeros((1, 1, 4), np.uint8))
    t1 = b.texture(np.ones((1, 1, 4), np.uint8))
    b.material(
        name="m",
        pbrMetallicRoughness={
            "baseColorFactor": [0.5, 0.25, 1, 0.75],
            "metallicFactor": 0.3,
            "roughnessFactor": 0.6,
            "baseColorTexture": {"index": t0},
            "metallicRoughnessTexture": {"index": t1, "texCoord": 1},
        },
        normalTexture={"index": t1, "scale": 0.5},
        occlusionTexture={"index": t0, "strength": 0.25},
        emissiveFactor=[1, 0.5, 0],
        emissiveTexture={"index": t0},
        alphaMode="MASK",
        alphaCutoff=0.3,
        doubleSided=True,
        extensions={"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}},
    )
    m = load_gltf(b.write_gltf(tmp_path / "m.gltf")).materials[0]
    assert m.name == "m"
    assert m.base_color_factor == (0.5, 0.25, 1.0, 0.75)
    assert (m.metallic_factor, m.roughness_factor) == (0.3, 0.6)
    assert m.metallic_roughness_texture.texcoord == 1
    assert m.normal_texture.scale == 0.5 and m.occlusion_texture.scale == 0.25
    assert m.emissive_factor == (1.0, 0.5, 0.0) and m.emissive_strength == 4.0
    assert m.alpha_mode == AlphaMode.MASK and m.alpha_cutoff == 0.3 and m.double_sided
    # Textures enter the scene in first-use order and are shared between slots.
    assert m.base_color_texture.texture == m.occlusion_texture.texture
    assert m.normal_texture.texture == m.metallic_roughness_texture.texture
    assert len({m.base_color_texture.texture, m.normal_texture.texture}) == 2


def test_material_defaults(tmp_path):
    b = quad_scene()
    b.material()
    m = load_gltf(b.write_gltf(tmp_path / "m.gltf")).materials[0]
    assert (
        m.base_color_factor == (1, 1, 1, 1) and m.metallic_factor == 1 and m.roughness_factor == 1
    )
    assert m.emissive_factor == (0, 0, 0) and m.alpha_mode == AlphaMode.OPAQUE
    assert m.alpha_cutoff == 0.5 and not m.double_sided and m.base_color_texture is None


def test_blend_is_rendered_and_factors_are_clamped(tmp_path):
    b = quad_scene()
    b.material(alphaMode="BLEND")
    b.material(
        alphaMode="BLEND",
        pbrMetallicRoughness={"metallicFactor": 1.5, "baseColorFactor": [2, -1, 0.5, 1]},
        emissiveFactor=[-1, 3, 0],
    )
    with pytest.warns(AssetWarning) as record:
        scene = load_gltf(b.write_gltf(tmp_path / "m.gltf"))
    messages = [str(w.message) for w in record]
    assert not any("BLEND" in m for m in messages)  # transparency is rendered
    assert any("/materials/1/pbrMetallicRoughness/metallicFactor" in m for m in messages)
    assert scene.materials[0].alpha_mode == AlphaMode.BLEND
    m = scene.materials[1]
    assert m.metallic_factor == 1.0 and m.base_color_factor == (1.0, 0.0, 0.5, 1.0)
    assert m.emissive_factor == (0.0, 3.0, 0.0)  # emissive is only clamped below


def test_images_png_jpeg_and_16_bit(tmp_path):
    rng = np.random.default_rng(3)
    rgba = rng.integers(0, 256, (3, 5, 4), dtype=np.uint8)
    grey16 = (rng.integers(0, 65536, (4, 2))).astype(np.uint16)
    smooth = np.full((8, 8, 3), (200, 100, 50), np.uint8)
    b = quad_scene()
    refs = []
    for data, mime in (
        (png_bytes(rgba), "image/png"),
        (png_bytes(grey16), "image/png"),
        (jpeg_bytes(smooth), "image/jpeg"),
    ):
        image = b.image(data, mime=mime)
        refs.append({"index": b.add("textures", {"source": image})})
    b.material(
        pbrMetallicRoughness={"baseColorTexture": refs[0]},
        normalTexture=refs[1],
        emissiveTexture=refs[2],
    )
    images = load_gltf(b.write_gltf(tmp_path / "i.gltf")).images
    np.testing.assert_array_equal(images[0].pixels, rgba)
    grey8 = (grey16 >> 8).astype(np.uint8)
    np.testing.assert_array_equal(images[1].pixels[..., 0], grey8)
    np.testing.assert_array_equal(images[1].pixels[..., 3], 255)
    assert images[2].pixels.shape == (8, 8, 4)
    np.testing.assert_allclose(
        images[2].pixels[..., :3], np.broadcast_to(smooth, (8, 8, 3)), atol=3
    )


def test_cameras(tmp_path):
    b = quad_scene()
    b.camera(type="perspective", perspective={"yfov": 0.7, "znear": 0.1}, name="inf")
    b.camera(
        type="perspective", perspective={"yfov": 1.0, "aspectRatio": 1.5, "znear": 0.5, "zfar": 80}
    )
    b.camera(type="orthographic", orthographic={"xmag": 2, "ymag": 3, "znear": 0, "zfar": 10})
    cams = load_gltf(b.write_gltf(tmp_path / "c.gltf")).cameras
    assert (cams[0].type, cams[0].yfov, cams[0].znear, cams[0].zfar, cams[0].aspect_ratio) == (
        "perspective",
        0.7,
        0.1,
        None,
        None,
    )
    assert cams[0].name == "inf"
    assert (cams[1].aspect_ratio, cams[1].znear, cams[1].zfar) == (1.5, 0.5, 80.0)
    assert (cams[2].type, cams[2].xmag, cams[2].ymag, cams[2].znear, cams[2].zfar) == (
        "orthographic",
        2.0,
        3.0,
        0.0,
        10.0,
    )


def test_camera_node_gives_a_camera_view(tmp_path):
    b = quad_scene()
    cam = b.camera(type="perspective", perspective={"yfov": 0.7, "znear": 0.1})
    b.doc["scenes"][0]["nodes"].append(b.node(camera=cam, translation=[0, 0, 5]))
    views = load_gltf(b.write_gltf(tmp_path / "c.gltf")).camera_views()
    assert len(views) == 1
    np.testing.assert_allclose(views[0].position, [0, 0, 5])


def test_lights_punctual(tmp_path):
    b = quad_scene()
    b.light(type="point", color=[1, 0.5, 0.25], intensity=20, range=7, name="p")
    b.light(type="spot", spot={})
    b.light(type="spot", spot={"innerConeAngle": 0.2, "outerConeAngle": 0.5})
    b.light(type="directional", intensity=3)
    nodes = b.doc["scenes"][0]["nodes"]
    for i in range(4):
        nodes.append(b.node(extensions={"KHR_lights_punctual": {"light": i}}))
    scene = load_gltf(b.write_gltf(tmp_path / "l.gltf"))
    p, s0, s1, d = scene.lights
    assert (p.type, p.color, p.intensity, p.range, p.name) == (
        LightType.POINT,
        (1.0, 0.5, 0.25),
        20.0,
        7.0,
        "p",
    )
    assert (s0.type, s0.intensity, s0.range, s0.inner_cone_angle, s0.outer_cone_angle) == (
        LightType.SPOT,
        1.0,
        None,
        0.0,
        math.pi / 4,
    )
    assert (s1.inner_cone_angle, s1.outer_cone_angle) == (0.2, 0.5)
    assert (d.type, d.intensity) == (LightType.DIRECTIONAL, 3.0)
    assert len(scene.light_instances()) == 4


def test_default_scene_selection(tmp_path):
    b = GltfBuilder()
    mesh = b.mesh(b.primitive(TRIANGLE, normals=UP))
    nodes = [b.node(mesh=mesh, name=f"n{i}") for i in range(3)]
    b.scene([nodes[0]], name="first")
    b.scene([nodes[1], nodes[2]], name="second", default=True)
    scene = load_gltf(b.write_gltf(tmp_path / "a.gltf"))
    assert (scene.name, scene.roots) == ("second", [1, 2])
    del b.doc["scene"]
    scene = load_gltf(b.write_gltf(tmp_path / "b.gltf"))
    assert (scene.name, scene.roots) == ("first", [0])
    del b.doc["scenes"]
    b.doc["nodes"][0]["children"] = [2]
    scene = load_gltf(b.write_gltf(tmp_path / "c.gltf"))
    assert scene.roots == [0, 1]  # every node without a parent
    assert [i.node for i in scene.walk()] == [0, 2, 1]


def test_required_extension_unsupported(tmp_path):
    b = quad_scene()
    b.use_extension("KHR_animation_pointer", required=True)
    b.use_extension("EXT_lights_image_based", required=True)
    b.use_extension("KHR_texture_transform", required=True)
    with pytest.raises(UnsupportedError) as err:
        load_gltf(b.write_gltf(tmp_path / "r.gltf"))
    text = str(err.value)
    assert "KHR_animation_pointer" in text and "EXT_lights_image_based" in text
    assert "KHR_texture_transform" not in text and err.value.pointer == "/extensionsRequired"
    assert err.value.path == str(tmp_path / "r.gltf")


def test_supported_required_extensions_load(tmp_path):
    b = quad_scene()
    for name in ("KHR_lights_punctual", "KHR_texture_transform", "KHR_materials_emissive_strength"):
        b.use_extension(name, required=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_gltf(b.write_gltf(tmp_path / "r.gltf"))


def test_unknown_optional_extensions_warn_once_each(tmp_path):
    b = quad_scene()
    for name in ("KHR_materials_clearcoat", "EXT_foo", "KHR_texture_transform"):
        b.use_extension(name)
    b.doc["extensionsUsed"].append("EXT_foo")
    with pytest.warns(AssetWarning) as record:
        load_gltf(b.write_gltf(tmp_path / "o.gltf"))
    messages = [str(w.message) for w in record]
    assert sum("EXT_foo" in m for m in messages) == 1
    # Supported and rendered (KHR_materials_clearcoat since the materials work): no warning.
    assert not any("KHR_materials_clearcoat" in m for m in messages)
    assert not any("KHR_texture_transform" in m for m in messages)


def test_quantized_positions(tmp_path):
    b = GltfBuilder()
    b.use_extension("KHR_mesh_quantization", required=True)
    raw = np.array([[0, 0, 0], [300, 0, 0], [0, 200, 0]], np.uint16)
    pos = b.accessor(raw, component_type=5123)
    normals = b.accessor(np.array([[0, 0, 127]] * 3), component_type=5120, normalized=True)
    b.scene([b.node(mesh=b.mesh({"attributes": {"POSITION": pos, "NORMAL": normals}}))])
    prim = _one_primitive(tmp_path, b)
    np.testing.assert_array_equal(prim.positions, raw.astype(np.float32))
    np.testing.assert_allclose(prim.normals, UP, rtol=1e-6)


def test_nan_attributes_are_repaired_with_warnings(tmp_path):
    normals = UP.copy()
    normals[1] = np.nan
    uv = np.array([[0, 0], [np.inf, 1], [1, 1]], np.float32)
    colors = np.array([[0.5, 0.5, 0.5, 1], [np.nan, 0, 0, 1], [0, 0, 0, 1]], np.float32)
    b = GltfBuilder()
    prim = b.primitive(TRIANGLE, normals=normals, texcoords=(uv,), colors=colors)
    b.scene([b.node(mesh=b.mesh(prim))])
    with pytest.warns(AssetWarning) as record:
        got = _one_primitive(tmp_path, b)
    text = " ".join(str(w.message) for w in record)
    for attribute in ("NORMAL", "TEXCOORD_0", "COLOR_0"):
        assert f"/meshes/0/primitives/0/attributes/{attribute}" in text
    np.testing.assert_allclose(got.normals, UP)  # flat normals of the +Z triangle
    np.testing.assert_array_equal(got.texcoords[0], [[0, 0], [0, 1], [1, 1]])
    np.testing.assert_array_equal(got.colors[1], [1, 0, 0, 1])


def test_degenerate_tangents_are_regenerated(tmp_path):
    parallel = np.tile(np.array([0, 0, 1, 1], np.float32), (4, 1))  # along the normal
    b = quad_scene(tangents=parallel)
    tex = b.texture(np.full((1, 1, 4), 128, np.uint8))
    b.doc["meshes"][0]["primitives"][0]["material"] = b.material(normalTexture={"index": tex})
    with pytest.warns(AssetWarning, match="TANGENT"):
        prim = _one_primitive(tmp_path, b)
    _check_tangent_frame(prim, [1, 0, 0], [0, -1, 0])


def test_degenerate_triangles_never_give_nan(tmp_path):
    # Zero-area triangles, repeated UVs, no normals: flat normals and tangents stay finite.
    positions = np.array(
        [[0, 0, 0], [0, 0, 0], [0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], np.float32
    )
    uvs = np.zeros((6, 2), np.float32)
    b = GltfBuilder()
    tex = b.texture(np.full((1, 1, 4), 128, np.uint8))
    mat = b.material(normalTexture={"index": tex})
    b.scene([b.node(mesh=b.mesh(b.primitive(positions, texcoords=(uvs,), material=mat)))])
    prim = _one_primitive(tmp_path, b)
    assert np.all(np.isfinite(prim.normals)) and np.all(np.isfinite(prim.tangents))
    np.testing.assert_allclose(np.linalg.norm(prim.normals, axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(prim.tangents[:, :3], axis=1), 1.0, atol=1e-6)


def test_allow_paths_opens_an_outside_folder(tmp_path):
    shared = tmp_path / "shared"
    shared.mkdir()
    (shared / "tex.png").write_bytes(png_bytes(np.full((2, 2, 4), 7, np.uint8)))
    b = quad_scene()
    b.add("images", {"uri": (shared / "tex.png").as_uri()})
    b.add("images", {"uri": "../shared/tex.png"})
    b.add("textures", {"source": 0})
    b.add("textures", {"source": 1})
    b.material(
        pbrMetallicRoughness={"baseColorTexture": {"index": 0}}, emissiveTexture={"index": 1}
    )
    path = b.write_gltf(tmp_path / "model" / "m.gltf")
    with pytest.raises(AssetError, match="allowed path"):
        load_gltf(path)
    scene = load_gltf(path, allow_paths=[shared])
    assert len(scene.images) == 2
    np.testing.assert_array_equal(scene.images[0].pixels, 7)


def test_limits_are_enforced_and_overridable(tmp_path):
    path = quad_scene().write_gltf(tmp_path / "q.gltf")
    with pytest.raises(AssetError, match="max_total_vertices"):
        load_gltf(path, limits=Limits(max_total_vertices=3))
    assert load_gltf(path, limits=Limits(max_total_vertices=4)).meshes
    with pytest.raises(ValueError, match="positive"):
        Limits(max_nodes=0)


def test_names_are_read(tmp_path):
    b = GltfBuilder()
    b.scene([b.node(mesh=b.mesh(b.primitive(TRIANGLE, normals=UP), name="tri"), name="root")])
    scene = load_gltf(b.write_gltf(tmp_path / "n.gltf"))
    assert scene.meshes[0].name == "tri" and scene.nodes[0].name == "root"
    assert scene.source == tmp_path / "n.gltf"


DOCS = Path(__file__).resolve().parents[1] / "docs" / "gltf.md"


def _documented_size(text: str) -> int:
    text = text.split("(")[0].strip().replace(",", "")
    units = {"GiB": 2**30, "MiB": 2**20}
    number, _, unit = text.partition(" ")
    if "^" in number:
        base, exponent = number.split("^")
        return int(base) ** int(exponent)
    return int(number) * units.get(unit, 1)


def test_docs_list_every_limit_with_its_default():
    rows = re.findall(r"^\| `(max_\w+)` \| ([^|]+) \|", DOCS.read_text(), flags=re.M)
    documented = {name: _documented_size(default) for name, default in rows}
    defaults = {f.name: f.default for f in dataclasses.fields(Limits)}
    assert documented == defaults


def test_docs_name_every_supported_extension():
    text = DOCS.read_text()
    assert all(f"`{name}`" in text for name in SUPPORTED_EXTENSIONS)
