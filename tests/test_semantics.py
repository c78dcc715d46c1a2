"""The id data model: semantic classes from glTF node extras and the API, inheritance, the class
table, and the instance numbering that must follow GpuScene's object order."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from froxel.errors import AssetWarning
from froxel.render.scene_gpu import GpuScene
from froxel.scene.builtin import load_builtin
from froxel.scene.gltf import load_gltf
from froxel.scene.semantics import (
    class_table,
    id_metadata,
    instance_table,
    label_nodes,
    node_semantic_ids,
)
from froxel.scene.types import Scene
from tests.gltf_builder import QUAD_INDICES, QUAD_NORMALS, QUAD_POSITIONS, GltfBuilder


def labelled_gltf(tmp_path: Path) -> Path:
    """table (class "table") > [top (inherits), leg (class "leg") > [foot (inherits)]],
    lamp (class 7, two primitives, the second without a material), odd (bad class), bare."""
    b = GltfBuilder()
    mat = b.material(name="wood")
    quad = b.primitive(QUAD_POSITIONS, normals=QUAD_NORMALS, indices=QUAD_INDICES, material=mat)
    plain = b.primitive(QUAD_POSITIONS, normals=QUAD_NORMALS, indices=QUAD_INDICES)
    one = b.mesh(quad, name="quad")
    two = b.mesh(quad, plain, name="pair")
    foot = b.node(name="foot", mesh=one)
    leg = b.node(name="leg", mesh=one, children=[foot], extras={"class": "leg"})
    top = b.node(name="top", mesh=one)
    table = b.node(name="table", children=[top, leg], extras={"class": "table", "other": 1})
    lamp = b.node(name="lamp", mesh=two, extras={"class": 7})
    odd = b.node(name="odd", mesh=one, extras={"class": ["not", "a", "class"]})
    bare = b.node(name="bare", mesh=one, extras="extras may be anything")
    b.scene([table, lamp, odd, bare], default=True)
    return b.write_gltf(tmp_path / "labelled.gltf")


def test_classes_from_extras_inherit_and_number(tmp_path: Path) -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = load_gltf(labelled_gltf(tmp_path))
    messages = [str(w.message) for w in caught if issubclass(w.category, AssetWarning)]
    assert any("semantic class" in m and "/nodes/" in m for m in messages), messages
    by_name = {n.name: n for n in scene.nodes}
    assert by_name["table"].semantic_class == "table"
    assert by_name["lamp"].semantic_class == 7
    assert by_name["odd"].semantic_class is None and by_name["top"].semantic_class is None

    # Names are numbered after the largest id in use (7), in sorted order.
    assert class_table(scene) == {"leg": 8, "table": 9}
    assert class_table(scene, {"table": 1}) == {"table": 1, "leg": 8}
    ids = node_semantic_ids(scene, {"table": 1, "leg": 2})
    semantic = {n.name: int(ids[i]) for i, n in enumerate(scene.nodes)}
    assert semantic == {
        "table": 1, "top": 1, "leg": 2, "foot": 2, "lamp": 7, "odd": 0, "bare": 0,
    }  # fmt: skip

    rows = instance_table(scene, {"table": 1, "leg": 2})
    names = [scene.nodes[int(r["node"])].name for r in rows]
    # Walk order (depth first), one row per primitive: the lamp's mesh has two.
    assert names == ["top", "leg", "foot", "lamp", "lamp", "odd", "bare"]
    np.testing.assert_array_equal(rows["instance_id"], np.arange(1, 8))
    np.testing.assert_array_equal(rows["primitive"], [0, 0, 0, 0, 1, 0, 0])
    np.testing.assert_array_equal(rows["semantic_id"], [1, 2, 2, 7, 7, 0, 0])
    np.testing.assert_array_equal(rows["mesh_id"], [1, 1, 1, 2, 2, 1, 1])
    # One material in the file: the primitive without one gets the default slot, id 2.
    np.testing.assert_array_equal(rows["material_id"], [1, 1, 1, 1, 2, 1, 1])
    meta = id_metadata(scene, {"table": 1, "leg": 2})
    assert meta["materials"] == {"1": "wood", "2": "default"}
    assert meta["instances"][3]["node_name"] == "lamp"


def test_label_nodes_api() -> None:
    scene = load_builtin("spheres")
    meshes = [i for i, n in enumerate(scene.nodes) if n.mesh is not None]
    first, last = scene.nodes[meshes[0]].name, meshes[-1]
    assert first and scene.nodes[last].name != first
    label_nodes(scene, {first: "ball", last: 3})
    assert class_table(scene) == {"ball": 4}
    ids = node_semantic_ids(scene, class_table(scene))
    assert ids[meshes[0]] == 4 and ids[last] == 3 and ids[meshes[1]] == 0
    with pytest.raises(ValueError, match="no node is named"):
        label_nodes(scene, {"no such node": "x"})
    with pytest.raises(ValueError, match="does not exist"):
        label_nodes(scene, {len(scene.nodes): "x"})
    with pytest.raises(ValueError, match="integer"):
        label_nodes(scene, {0: 2.5})
    with pytest.raises(ValueError, match="integer in"):
        label_nodes(scene, {0: 2**32})
    with pytest.raises(ValueError, match="must be an integer"):
        class_table(scene, {"ball": "one"})  # type: ignore[dict-item]


def test_instance_ids_follow_gpu_object_order(shared) -> None:
    """Instance id k+1 is GpuScene's object k: the GPU id pass can write object index + 1."""
    scene: Scene = load_builtin("cornell")
    gscene = GpuScene(shared, scene)
    rows = instance_table(scene)
    assert len(rows) == sum(len(m.primitives) for m in scene.meshes) > 5
    # Each draw names its object and its index range: object k draws row k's primitive.
    by_object = {d.instance: d for d in gscene.draws}
    assert sorted(by_object) == list(range(len(rows)))
    for k, row in enumerate(rows):
        mesh, prim = int(row["mesh_id"]) - 1, int(row["primitive"])
        r = gscene.geometry.ranges[mesh][prim]
        draw = by_object[k]
        assert (draw.first_index, draw.index_count) == (r.first_index, r.index_count)
        assert draw.material == r.material == int(row["material_id"]) - 1
        # The GPU instance table agrees (what an id pass reads).
        inst = gscene.instances[k]
        assert (int(inst["mesh"]), int(inst["primitive"])) == (mesh, prim)
