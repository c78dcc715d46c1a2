"""The fuzzing of tests/test_fuzz_gltf.py over an asset with what the loader reads beyond the
core: material extensions and variants, skins (8 influences), morph targets, animations of
every path and interpolation, instancing. Only AssetError may come out of
load_gltf, and whatever loads must be drawable and safe to pose (set_time, select_variant)."""

from __future__ import annotations

import copy
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given

from froxel.errors import AssetError
from froxel.scene.animation import joint_matrices, morph_weights
from froxel.scene.gltf import load_gltf
from froxel.scene.types import Scene
from tests.gltf_builder import QUAD_INDICES, QUAD_NORMALS, QUAD_POSITIONS, QUAD_UVS, GltfBuilder
from tests.test_fuzz_gltf import FUZZ, apply_mutation, check_drawable, json_paths, mutations

pytestmark = pytest.mark.filterwarnings("ignore::froxel.errors.AssetWarning")

EXTENSIONS = {
    "KHR_materials_specular": {"specularFactor": 0.5, "specularColorTexture": {"index": 0}},
    "KHR_materials_ior": {"ior": 1.7},
    "KHR_materials_clearcoat": {"clearcoatFactor": 1, "clearcoatNormalTexture": {"index": 0}},
    "KHR_materials_sheen": {"sheenColorFactor": [1, 0, 0], "sheenRoughnessTexture": {"index": 0}},
    "KHR_materials_iridescence": {"iridescenceFactor": 1, "iridescenceThicknessMaximum": 500},
    "KHR_materials_anisotropy": {"anisotropyStrength": 0.5, "anisotropyTexture": {"index": 0}},
    "KHR_materials_transmission": {"transmissionFactor": 0.5},
    "KHR_materials_volume": {"thicknessFactor": 1, "attenuationDistance": 2},
    "KHR_materials_dispersion": {"dispersion": 0.1},
}


def extended_asset() -> GltfBuilder:
    b = GltfBuilder()
    b.texture(np.full((2, 2, 4), 100, np.uint8))  # texture 0, used by the extensions
    mat = b.material(extensions=EXTENSIONS)
    alt = b.material(extensions={"KHR_materials_unlit": {}})
    for name in (*EXTENSIONS, "KHR_materials_unlit", "KHR_materials_variants"):
        b.use_extension(name)
    b.doc["extensions"] = {"KHR_materials_variants": {"variants": [{"name": "a"}, {"name": "b"}]}}
    prim = b.primitive(
        QUAD_POSITIONS,
        normals=QUAD_NORMALS,
        texcoords=(QUAD_UVS,),
        indices=QUAD_INDICES,
        material=mat,
    )
    prim["extensions"] = {
        "KHR_materials_variants": {"mappings": [{"material": alt, "variants": [0, 1]}]}
    }
    for n in range(2):
        prim["attributes"][f"JOINTS_{n}"] = b.accessor(
            np.tile([0, 1, 0, 1], (4, 1)), component_type=5121
        )
        prim["attributes"][f"WEIGHTS_{n}"] = b.accessor(
            np.tile([0.25, 0.25, 0, 0], (4, 1)).astype(np.float32)
        )
    prim["targets"] = [{"POSITION": b.accessor(np.ones((4, 3), np.float32))}]
    mesh = b.add("meshes", {"primitives": [prim], "weights": [0.5]})
    j1 = b.node(translation=[1, 0, 0])
    j0 = b.node(children=[j1], rotation=[0, 0, 0, 1])
    b.skin([j0, j1], np.tile(np.eye(4), (2, 1, 1)), skeleton=j0)
    body = b.node(mesh=mesh, skin=0)
    crowd = b.node(
        mesh=mesh,
        extensions={
            "EXT_mesh_gpu_instancing": {
                "attributes": {
                    "TRANSLATION": b.accessor(np.array([[0, 0, 0], [2, 0, 0]], np.float32))
                }
            }
        },
    )
    b.use_extension("EXT_mesh_gpu_instancing")
    b.scene([j0, body, crowd], default=True)
    q = [[0, 0, 0, 1], [0, 0.7071068, 0, 0.7071068]]
    b.animation(
        (j1, "rotation", [0, 1], q, "LINEAR"),
        (j0, "translation", [0, 1], [[0, 0, 0], [0, 1, 0]], "STEP"),
        (j1, "scale", [0, 1], [[0, 0, 0], [1, 1, 1], [0, 0, 0]] * 2, "CUBICSPLINE"),
        (body, "weights", [0, 2], [0.0, 1.0], "LINEAR"),
    )
    return b


EXT = extended_asset()
EXT_DOC = EXT.document("asset.bin")
EXT_BIN = bytes(EXT.bin)


def check_posable(scene: Scene) -> None:
    check_drawable(scene)
    for k in range(len(scene.animations)):
        for t in (-1.0, 0.0, 0.3, 1.0, 5.0):
            scene.set_time(t, animation=k)
            for inst in scene.walk():
                assert np.all(np.isfinite(inst.world))
    for i, node in enumerate(scene.nodes):
        if node.skin is not None:
            assert np.all(np.isfinite(joint_matrices(scene, i)))
        if node.mesh is not None:
            assert np.all(np.isfinite(morph_weights(scene, i)))
    for name in (*scene.variants, None):
        scene.select_variant(name)
        for mesh in scene.meshes:
            for prim in mesh.primitives:
                assert prim.material is None or 0 <= prim.material < len(scene.materials)
    for m in scene.materials:
        assert math.isfinite(m.ior)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("fuzz-ext")
    (path / "asset.bin").write_bytes(EXT_BIN)
    return path


def test_extended_asset_loads_and_poses(workdir):
    path = workdir / "ext.gltf"
    path.write_text(json.dumps(EXT_DOC))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = load_gltf(path)
    assert len(scene.animations) == 1 and len(scene.animations[0].channels) == 4
    assert scene.variants == ["a", "b"] and scene.materials[0].sheen is not None
    assert len(scene.mesh_instances()) == 3  # the skinned body and two instances
    check_posable(scene)


@pytest.mark.timeout(120)
@FUZZ
@given(mutations)
def test_mutated_extended_json_only_raises_asset_error(workdir, edits):
    doc = copy.deepcopy(EXT_DOC)
    for choice, kind, value in edits:
        paths = json_paths(doc)
        if not paths:
            break
        apply_mutation(doc, paths[choice % len(paths)], kind, value)
    path = workdir / "mutated.gltf"
    path.write_text(json.dumps(doc))
    try:
        scene = load_gltf(path)
    except AssetError:
        return
    check_posable(scene)
