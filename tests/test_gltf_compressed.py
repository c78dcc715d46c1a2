"""Compressed glTF data: Draco, meshopt, KTX2 (basisu) and WebP decoded through their
libraries, EXT_mesh_gpu_instancing expanded; each file is encoded here by the same libraries'
encoders, and the loaded arrays are compared with what was encoded. A missing library is an
UnsupportedError naming the pip package when the extension is required, a warning and the
fallback when it is optional."""

from __future__ import annotations

import io
import math
import warnings

import numpy as np
import pytest

from froxel.errors import AssetError, AssetWarning, UnsupportedError
from froxel.scene import gltf_compressed
from froxel.scene.gltf import load_gltf
from froxel.scene.limits import Limits
from tests.gltf_builder import (
    QUAD_INDICES,
    QUAD_NORMALS,
    QUAD_POSITIONS,
    QUAD_UVS,
    GltfBuilder,
    png_bytes,
    quad_scene,
)


def _missing(monkeypatch, *extensions: str) -> None:
    real = gltf_compressed.available
    monkeypatch.setattr(
        gltf_compressed, "available", lambda name: name not in extensions and real(name)
    )


def _quiet_load(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AssetWarning)
        return load_gltf(path, **kw)


# --- Draco --------------------------------------------------------------------------------------
def _draco_builder(*, fallback: bool = False, required: bool = True) -> GltfBuilder:
    DracoPy = pytest.importorskip("DracoPy")
    data = DracoPy.encode(
        QUAD_POSITIONS.astype(np.float64),
        QUAD_INDICES.reshape(-1, 3),
        normals=QUAD_NORMALS.astype(np.float64),
        tex_coord=QUAD_UVS.astype(np.float64),
        preserve_order=True,
        quantization_bits=16,
    )
    decoded = DracoPy.decode(data)  # Draco may reorder and split vertices: counts from it
    ids = {a["attribute_type"]: a["unique_id"] for a in decoded.attributes}
    vertices, indices = len(decoded.points), decoded.faces.size
    b = GltfBuilder()
    if fallback:  # the uncompressed copy an optional extension comes with
        prim = b.primitive(
            QUAD_POSITIONS, normals=QUAD_NORMALS, texcoords=(QUAD_UVS,), indices=QUAD_INDICES
        )
    else:  # accessors without bufferViews: only Draco holds the data
        prim = {"attributes": {}, "indices": b.add("accessors", _decl(indices, "SCALAR", 5125))}
        for name, kind in (("POSITION", "VEC3"), ("NORMAL", "VEC3"), ("TEXCOORD_0", "VEC2")):
            prim["attributes"][name] = b.add("accessors", _decl(vertices, kind, 5126))
    # Draco's attribute types: 0 position, 1 normal, 3 texture coordinate.
    mapping = {"POSITION": ids[0], "NORMAL": ids[1], "TEXCOORD_0": ids[3]}
    prim["extensions"] = {
        "KHR_draco_mesh_compression": {"bufferView": b.buffer_view(data), "attributes": mapping}
    }
    b.scene([b.node(mesh=b.mesh(prim))])
    b.use_extension("KHR_draco_mesh_compression", required=required)
    return b


def _decl(count: int, kind: str, component_type: int) -> dict:
    return {"count": count, "type": kind, "componentType": component_type}


def test_draco_primitive_decodes(tmp_path):
    prim = load_gltf(_draco_builder().write_gltf(tmp_path / "d.gltf")).meshes[0].primitives[0]
    # The triangles' corners, in order (Draco keeps the triangle order with preserve_order).
    corners = prim.indices.astype(np.int64)
    # 16-bit quantisation over a range of 2: steps of 3e-5.
    np.testing.assert_allclose(prim.positions[corners], QUAD_POSITIONS[QUAD_INDICES], atol=1e-4)
    np.testing.assert_allclose(prim.normals[corners], QUAD_NORMALS[QUAD_INDICES], atol=1e-3)
    np.testing.assert_allclose(prim.texcoords[0][corners], QUAD_UVS[QUAD_INDICES], atol=1e-3)


def test_draco_missing_library(tmp_path, monkeypatch):
    _missing(monkeypatch, "KHR_draco_mesh_compression")
    with pytest.raises(UnsupportedError, match="pip install DracoPy") as info:
        load_gltf(_draco_builder().write_gltf(tmp_path / "d.gltf"))
    assert info.value.pointer == "/extensionsRequired"
    path = _draco_builder(fallback=True, required=False).write_gltf(tmp_path / "f.gltf")
    with pytest.warns(AssetWarning, match="fallback"):
        prim = load_gltf(path).meshes[0].primitives[0]
    np.testing.assert_array_equal(prim.positions, QUAD_POSITIONS)


@pytest.mark.parametrize(
    ("edit", "pattern"),
    [
        (lambda b: b.doc["bufferViews"].__setitem__(0, _view(b, b"\x01" * 32)), "does not decode"),
        (lambda b: b.doc["accessors"][1].update(count=5), "the accessor declares 5x3"),
        (lambda b: b.doc["accessors"][0].update(count=9), "declares 9"),
        (lambda b: _ext(b)["attributes"].update(POSITION=77), "unique id 77"),
        (lambda b: b.doc["meshes"][0]["primitives"][0].pop("indices"), "needs an indices"),
        (lambda b: _ext(b).pop("bufferView"), "bufferView"),
    ],
)
def test_hostile_draco(tmp_path, edit, pattern):
    b = _draco_builder()
    edit(b)
    with pytest.raises(AssetError, match=pattern) as info:
        load_gltf(b.write_gltf(tmp_path / "d.gltf"))
    assert "\n" not in str(info.value)


def _ext(b: GltfBuilder) -> dict:
    return b.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]


def _view(b: GltfBuilder, data: bytes) -> dict:
    b.bin += data
    return {"buffer": 0, "byteOffset": len(b.bin) - len(data), "byteLength": len(data)}


# --- meshopt ------------------------------------------------------------------------------------
def _meshopt_builder(required: bool = True) -> GltfBuilder:
    meshopt = pytest.importorskip("meshopt")
    b = GltfBuilder()
    b.extra_buffers.append(
        {"byteLength": 1024, "extensions": {"EXT_meshopt_compression": {"fallback": True}}}
    )
    attributes = {}
    for name, values, mode in (
        ("POSITION", QUAD_POSITIONS, "ATTRIBUTES"),
        ("TEXCOORD_0", QUAD_UVS, "ATTRIBUTES"),
        ("indices", QUAD_INDICES, "TRIANGLES"),
    ):
        stride = values.reshape(len(values), -1).shape[1] * 4
        encoded = meshopt.encode_gltf_buffer(values.reshape(len(values), -1), mode)
        compressed = b.buffer_view(encoded)
        source = b.doc["bufferViews"][compressed]
        ext = {
            "buffer": 0,
            "byteOffset": source["byteOffset"],
            "byteLength": source["byteLength"],
            "byteStride": stride,
            "count": len(values),
            "mode": mode,
        }
        view = b.add(
            "bufferViews",
            {
                "buffer": 1,
                "byteLength": stride * len(values),
                "extensions": {"EXT_meshopt_compression": ext},
            },
        )
        accessor = {
            "bufferView": view,
            "count": len(values),
            "componentType": 5125 if name == "indices" else 5126,
            "type": {3: "VEC3", 2: "VEC2"}.get(values.reshape(len(values), -1).shape[1], "SCALAR"),
        }
        if mode == "ATTRIBUTES":
            b.doc["bufferViews"][view]["byteStride"] = stride
        attributes[name] = b.add("accessors", accessor)
    indices = attributes.pop("indices")
    b.scene([b.node(mesh=b.mesh({"attributes": attributes, "indices": indices}))])
    b.use_extension("EXT_meshopt_compression", required=required)
    return b


def test_meshopt_buffer_views_decode(tmp_path):
    prim = load_gltf(_meshopt_builder().write_gltf(tmp_path / "m.gltf")).meshes[0].primitives[0]
    # Lossless; without NORMAL the loader un-indexes the triangles for flat normals.
    np.testing.assert_array_equal(prim.positions, QUAD_POSITIONS[QUAD_INDICES])
    np.testing.assert_array_equal(prim.texcoords[0], QUAD_UVS[QUAD_INDICES])


def test_meshopt_missing_library(tmp_path, monkeypatch):
    _missing(monkeypatch, "EXT_meshopt_compression")
    with pytest.raises(UnsupportedError, match="pip install meshopt"):
        load_gltf(_meshopt_builder().write_gltf(tmp_path / "m.gltf"))
    # Optional without the library: the fallback buffer is read, and it holds nothing.
    with pytest.raises(AssetError, match="fallback buffer holds no data"):
        _quiet_load(_meshopt_builder(required=False).write_gltf(tmp_path / "o.gltf"))


def _meshopt_ext(b: GltfBuilder, view: int = 1) -> dict:
    return b.doc["bufferViews"][view]["extensions"]["EXT_meshopt_compression"]


@pytest.mark.parametrize(
    ("edit", "pattern"),
    [
        (lambda b: _meshopt_ext(b).update(byteLength=3), "does not decode"),
        (lambda b: _meshopt_ext(b).update(count=5), "5 x 12 bytes"),
        (lambda b: _meshopt_ext(b).update(byteOffset=10**6), "outside buffer 0"),
        (lambda b: _meshopt_ext(b).update(mode="STRIPS"), "not one of"),
        (lambda b: _meshopt_ext(b).update(byteStride=6), "multiple of 4"),
        (lambda b: _meshopt_ext(b, 5).update(byteStride=3), "2 or 4"),
        (lambda b: _meshopt_ext(b, 5).update(filter="OCTAHEDRAL"), "ATTRIBUTES only"),
        (lambda b: _meshopt_ext(b).update(buffer=9), "buffers index 9"),
    ],
)
def test_hostile_meshopt(tmp_path, edit, pattern):
    b = _meshopt_builder()
    edit(b)
    with pytest.raises(AssetError, match=pattern) as info:
        load_gltf(b.write_gltf(tmp_path / "m.gltf"))
    assert "\n" not in str(info.value)


# --- KTX2 and WebP textures -----------------------------------------------------------------------
def gradient(h: int = 16, w: int = 16) -> np.ndarray:
    y, x = np.mgrid[0:h, 0:w]
    return np.stack([x * 16, y * 16, (x + y) * 8, np.full_like(x, 255)], -1).astype(np.uint8)


def _textured(data: bytes, mime: str, extension: str, *, fallback: bool, required: bool):
    b = quad_scene({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}})
    source = b.image(data, mime=mime)
    texture: dict = {"extensions": {extension: {"source": source}}}
    if fallback:
        texture["source"] = b.image(png_bytes(np.full((2, 2, 4), 7, np.uint8)))
    b.add("textures", texture)
    b.use_extension(extension, required=required)
    return b


def test_ktx2_basisu_texture(tmp_path):
    alktx2 = pytest.importorskip("alktx2")
    pixels = gradient()
    data = alktx2.encode_raw_rgba_to_ktx2(
        pixels.tobytes(), 16, 16, True, codec="uastc", quality=100, effort=5
    )
    b = _textured(data, "image/ktx2", "KHR_texture_basisu", fallback=True, required=False)
    scene = _quiet_load(b.write_gltf(tmp_path / "k.gltf"))
    assert len(scene.images) == 1  # the fallback PNG is never decoded
    decoded = scene.images[0].pixels.astype(int)
    # UASTC is lossy: this gradient comes back within 15 levels (2.3 on average).
    assert decoded.shape == (16, 16, 4) and np.abs(decoded - pixels).max() <= 16
    assert np.abs(decoded - pixels).mean() < 4
    with pytest.raises(AssetError, match=r"Limits\.max_image_pixels"):
        load_gltf(b.write_gltf(tmp_path / "k2.gltf"), limits=Limits(max_image_pixels=100))
    b.doc["bufferViews"][-2]["byteLength"] = 40  # the KTX2 file cut short
    with pytest.raises(AssetError, match="KTX2"):
        _quiet_load(b.write_gltf(tmp_path / "k3.gltf"))


def test_ktx2_missing_library(tmp_path, monkeypatch):
    _missing(monkeypatch, "KHR_texture_basisu")
    data = b"\xabKTX 20\xbb\r\n\x1a\n" + bytes(80)
    b = _textured(data, "image/ktx2", "KHR_texture_basisu", fallback=True, required=True)
    with pytest.raises(UnsupportedError, match="pip install alktx2"):
        load_gltf(b.write_gltf(tmp_path / "k.gltf"))
    b = _textured(data, "image/ktx2", "KHR_texture_basisu", fallback=True, required=False)
    with pytest.warns(AssetWarning, match="KHR_texture_basisu"):
        scene = load_gltf(b.write_gltf(tmp_path / "k.gltf"))
    np.testing.assert_array_equal(scene.images[0].pixels, 7)  # the PNG fallback


def test_webp_texture(tmp_path):
    from PIL import Image

    pixels = gradient()
    out = io.BytesIO()
    Image.fromarray(pixels).save(out, format="WEBP", lossless=True)
    b = _textured(out.getvalue(), "image/webp", "EXT_texture_webp", fallback=False, required=True)
    scene = load_gltf(b.write_gltf(tmp_path / "w.gltf"))
    np.testing.assert_array_equal(scene.images[0].pixels, pixels)


# --- EXT_mesh_gpu_instancing --------------------------------------------------------------------
def test_instancing_becomes_child_nodes(tmp_path):
    b = quad_scene()
    t = np.array([[0, 0, 0], [3, 0, 0], [0, 2, 0]], np.float32)
    h = math.sqrt(0.5)
    r = np.array([[0, 0, 0, 1], [0, 0, h, h], [0, 0, 0, 1]], np.float32)
    s = np.array([[1, 1, 1], [1, 1, 1], [2, 2, 2]], np.float32)
    b.doc["nodes"][0]["translation"] = [0, 0, -1]
    b.doc["nodes"][0]["extensions"] = {
        "EXT_mesh_gpu_instancing": {
            "attributes": {
                "TRANSLATION": b.accessor(t),
                "ROTATION": b.accessor(r),
                "SCALE": b.accessor(s),
            }
        }
    }
    b.use_extension("EXT_mesh_gpu_instancing", required=True)
    scene = load_gltf(b.write_gltf(tmp_path / "i.gltf"))
    instances = scene.mesh_instances()
    assert [i.node for i in instances] == [1, 2, 3] and scene.nodes[0].mesh is None
    # Instance transforms apply inside the node's: world = node @ T R S.
    corner = np.array([1, 1, 0, 1.0])
    worlds = [i.world @ corner for i in instances]
    np.testing.assert_allclose(worlds[0][:3], [1, 1, -1], atol=1e-6)
    np.testing.assert_allclose(worlds[1][:3], [3 - 1, 1, -1], atol=1e-6)  # turned 90 deg about z
    np.testing.assert_allclose(worlds[2][:3], [2, 4, -1], atol=1e-6)


@pytest.mark.parametrize(
    ("attributes", "pattern", "limits"),
    [
        ({"TRANSLATION": 3, "SCALE": 2}, "all of one count", None),
        ({}, "all of one count", None),
        ({"TRANSLATION": 3}, "max_nodes", Limits(max_nodes=3)),
        ({"TRANSLATION": "nan"}, "NaN", None),
    ],
)
def test_hostile_instancing(tmp_path, attributes, pattern, limits):
    b = quad_scene()
    accessors = {}
    for name, n in attributes.items():
        values = np.full((3, 3), np.nan, np.float32) if n == "nan" else np.zeros((n, 3), np.float32)
        accessors[name] = b.accessor(values)
    b.doc["nodes"][0]["extensions"] = {"EXT_mesh_gpu_instancing": {"attributes": accessors}}
    b.use_extension("EXT_mesh_gpu_instancing")
    with pytest.raises(AssetError, match=pattern):
        load_gltf(b.write_gltf(tmp_path / "i.gltf"), limits=limits)
