"""Property tests: random damage to valid glTF documents and .glb files. The only exception
allowed out of load_gltf is AssetError, and whatever loads must be safe to upload and draw."""

from __future__ import annotations

import copy
import json
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from froxel.errors import AssetError
from froxel.scene.gltf import load_gltf
from froxel.scene.types import Scene
from tests.gltf_builder import QUAD_INDICES, QUAD_NORMALS, QUAD_POSITIONS, QUAD_UVS, GltfBuilder

pytestmark = pytest.mark.filterwarnings("ignore::froxel.errors.AssetWarning")

FUZZ = settings(
    max_examples=400,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    derandomize=True,  # the same examples every run: a failure is reproducible
)


def rich_asset() -> GltfBuilder:
    """Most of what the loader reads: textures with a sampler and a transform, a normal map
    (tangent generation), a strip, a sparse accessor, normalized colours, TRS and matrix nodes,
    a camera, lights and two scenes."""
    b = GltfBuilder()
    b.use_extension("KHR_texture_transform")
    b.use_extension("KHR_materials_emissive_strength")
    sampler = {"magFilter": 9728, "minFilter": 9986, "wrapS": 33071, "wrapT": 33648}
    base = b.texture(np.arange(48, dtype=np.uint8).reshape(2, 6, 4), sampler=sampler)
    normal = b.texture(np.full((2, 2, 4), 128, np.uint8))
    mat = b.material(
        pbrMetallicRoughness={
            "baseColorFactor": [1, 0.5, 0.25, 1],
            "baseColorTexture": {
                "index": base,
                "extensions": {"KHR_texture_transform": {"offset": [0.5, 0], "rotation": 0.2}},
            },
            "metallicFactor": 0.5,
        },
        normalTexture={"index": normal, "scale": 0.8},
        emissiveFactor=[0.1, 0.2, 0.3],
        extensions={"KHR_materials_emissive_strength": {"emissiveStrength": 2}},
        alphaMode="MASK",
    )
    quad = b.primitive(
        QUAD_POSITIONS,
        normals=QUAD_NORMALS,
        texcoords=(QUAD_UVS,),
        indices=QUAD_INDICES,
        index_type=5123,
        material=mat,
    )
    quad["attributes"]["COLOR_0"] = b.accessor(
        np.array([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 128], [9, 9, 9, 9]]),
        component_type=5121,
        normalized=True,
    )
    strip = b.primitive(QUAD_POSITIONS[[0, 3, 1, 2]], mode=5)
    strip["attributes"]["NORMAL"] = b.sparse_accessor(
        4, [1, 3], [[0, 0, 1], [0, 0, 1]], base=-QUAD_NORMALS
    )
    strip["attributes"]["COLOR_0"] = b.sparse_accessor(4, [2], [[1, 0.5, 0]])  # over zeros
    mesh = b.mesh(quad, strip, name="mesh")
    cam = b.camera(type="perspective", perspective={"yfov": 0.8, "znear": 0.1, "zfar": 100})
    light = b.light(type="spot", intensity=5, spot={"outerConeAngle": 0.6})
    child = b.node(mesh=mesh, matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1])
    lamp = b.node(extensions={"KHR_lights_punctual": {"light": light}}, translation=[0, 4, 0])
    root = b.node(children=[child, lamp], rotation=[0, 0.38268343, 0, 0.9238795], scale=[2, 2, 2])
    eye = b.node(camera=cam, translation=[0, 0, 6])
    b.scene([root, eye], default=True)
    b.scene([eye])
    return b


RICH = rich_asset()
RICH_DOC = RICH.document("asset.bin")
RICH_BIN = bytes(RICH.bin)
RICH_GLB = RICH.glb_bytes()

# Values that are wrong in most places of a glTF document.
HOSTILE_VALUES: list[Any] = [
    None,
    True,
    False,
    "",
    "x",
    "../../etc/passwd",
    "data:application/octet-stream;base64,AAAA",
    -1,
    0,
    1,
    3,
    255,
    65536,
    2**31,
    2**53,
    2**64,
    -(2**63),
    0.5,
    -0.0,
    1e308,
    -1e308,
    [],
    [0],
    [1, 2, 3],
    [0.0] * 16,
    ["a", None],
    {},
    {"index": 0},
    {"bufferView": 0, "mimeType": "image/png"},
]


def json_paths(value: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key/index path inside a JSON value (the root excluded)."""
    out = []
    if isinstance(value, dict):
        items: Any = value.items()
    elif isinstance(value, list):
        items = enumerate(value)
    else:
        return out
    for key, child in items:
        out.append((*prefix, key))
        out += json_paths(child, (*prefix, key))
    return out


def apply_mutation(doc: dict, path: tuple, kind: str, value: Any) -> None:
    parent: Any = doc
    for key in path[:-1]:
        parent = parent[key]
    key = path[-1]
    if kind == "replace":
        parent[key] = copy.deepcopy(value)
    elif kind == "delete":
        del parent[key]
    elif kind == "duplicate" and isinstance(parent, list):
        parent.insert(key, copy.deepcopy(parent[key]))
    elif kind == "nudge" and isinstance(parent[key], int) and not isinstance(parent[key], bool):
        parent[key] += value if isinstance(value, int) and not isinstance(value, bool) else 1
    else:  # the mutation does not apply here: replace instead
        parent[key] = copy.deepcopy(value)


mutations = st.lists(
    st.tuples(
        st.integers(min_value=0, max_value=10**6),
        st.sampled_from(["replace", "delete", "duplicate", "nudge"]),
        st.sampled_from(HOSTILE_VALUES),
    ),
    min_size=1,
    max_size=3,
)


def check_drawable(scene: Scene) -> None:
    """What GpuScene and the shaders rely on for a scene that loaded."""
    for mesh in scene.meshes:
        for prim in mesh.primitives:
            n = prim.vertex_count
            assert prim.positions.shape == (n, 3) and np.all(np.isfinite(prim.positions))
            assert prim.indices.dtype == np.uint32 and prim.indices.size % 3 == 0
            assert prim.indices.size == 0 or int(prim.indices.max()) < n
            assert prim.normals is not None and prim.normals.shape == (n, 3)
            assert np.all(np.isfinite(prim.normals))
            assert np.all(np.linalg.norm(prim.normals, axis=1) > 0.5)
            if prim.tangents is not None:
                assert prim.tangents.shape == (n, 4) and np.all(np.isfinite(prim.tangents))
            for uv in prim.texcoords:
                assert uv.shape == (n, 2) and np.all(np.isfinite(uv))
            if prim.colors is not None:
                assert prim.colors.shape == (n, 4) and np.all(np.isfinite(prim.colors))
            assert prim.material is None or 0 <= prim.material < len(scene.materials)
    for m in scene.materials:
        for ref in (
            m.base_color_texture,
            m.metallic_roughness_texture,
            m.normal_texture,
            m.occlusion_texture,
            m.emissive_texture,
        ):
            if ref is not None:
                assert 0 <= ref.texture < len(scene.textures) and ref.texcoord in (0, 1)
                assert np.all(np.isfinite(ref.transform))
        assert all(math.isfinite(v) for v in (*m.base_color_factor, *m.emissive_factor))
    for tex in scene.textures:
        assert 0 <= tex.image < len(scene.images)
    for image in scene.images:
        assert image.pixels.dtype == np.uint8 and image.pixels.ndim == 3
        assert image.pixels.shape[2] == 4
    for count, inst in enumerate(scene.walk(), start=1):  # ends: the hierarchy is a forest
        assert np.all(np.isfinite(inst.world))
        assert count <= len(scene.nodes)


def load_or_asset_error(path: Path) -> None:
    try:
        scene = load_gltf(path)
    except AssetError:
        return
    check_drawable(scene)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("fuzz")
    (path / "asset.bin").write_bytes(RICH_BIN)
    return path


def test_rich_asset_loads_and_is_drawable(workdir):
    path = workdir / "rich.gltf"
    path.write_text(json.dumps(RICH_DOC))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the undamaged asset needs no repair
        scene = load_gltf(path)
        glb_scene = load_gltf(_write(workdir, "rich.glb", RICH_GLB))
    for s in (scene, glb_scene):
        check_drawable(s)
        prims = s.meshes[0].primitives
        assert len(prims) == 2 and prims[0].tangents is not None
        assert len(s.images) == 2 and len(s.lights) == 1 and len(s.cameras) == 1


def _write(workdir: Path, name: str, data: bytes) -> Path:
    path = workdir / name
    path.write_bytes(data)
    return path


@pytest.mark.timeout(120)
@FUZZ
@given(mutations)
def test_mutated_json_only_raises_asset_error(workdir, edits):
    doc = copy.deepcopy(RICH_DOC)
    for choice, kind, value in edits:
        paths = json_paths(doc)
        if not paths:
            break
        apply_mutation(doc, paths[choice % len(paths)], kind, value)
    path = workdir / "mutated.gltf"
    path.write_text(json.dumps(doc))
    load_or_asset_error(path)


byte_edits = st.lists(
    st.tuples(
        st.sampled_from(["flip", "truncate", "insert", "zero"]),
        st.integers(min_value=0, max_value=len(RICH_GLB) - 1),
        st.integers(min_value=1, max_value=255),
    ),
    min_size=1,
    max_size=4,
)


@pytest.mark.timeout(120)
@FUZZ
@given(byte_edits)
def test_damaged_glb_only_raises_asset_error(workdir, edits):
    data = bytearray(RICH_GLB)
    for kind, position, byte in edits:
        position %= max(len(data), 1)
        if kind == "flip" and data:
            data[position] ^= byte
        elif kind == "truncate":
            del data[position:]
        elif kind == "insert":
            data[position:position] = bytes([byte]) * (byte % 8 + 1)
        elif data:
            data[position : position + 4] = b"\0" * len(data[position : position + 4])
    load_or_asset_error(_write(workdir, "damaged.glb", bytes(data)))


@pytest.mark.timeout(120)
@FUZZ
@given(byte_edits)
def test_damaged_glb_with_fixed_lengths_only_raises_asset_error(workdir, edits):
    """Like above, but the GLB header's total length is rewritten so that damage reaches the
    chunk and JSON parsers instead of stopping at the length check."""
    data = bytearray(RICH_GLB)
    json_end = 20 + int.from_bytes(RICH_GLB[12:16], "little")
    for kind, position, byte in edits:
        position = 20 + position % max(len(data) - 20, 1)  # leave the headers alone
        if kind == "flip" and position < len(data):
            data[position] ^= byte
        elif kind == "truncate":
            del data[max(position, json_end) :]
        elif kind == "insert":
            continue  # would shift chunks out of alignment: covered by the test above
        else:
            data[position : position + 4] = b"\0" * len(data[position : position + 4])
    data[8:12] = len(data).to_bytes(4, "little")
    load_or_asset_error(_write(workdir, "damaged_fixed.glb", bytes(data)))
