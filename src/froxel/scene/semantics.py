"""Ids of synthetic-data outputs (pure data): instance, mesh, material and semantic ids.

The numbering, which the GPU id outputs follow (docs/data.md); 0 is the background in all four:

- ``instance_id``: one per node x primitive. Mesh nodes in :meth:`Scene.walk` order (depth first
  from the roots), each node's primitives in mesh order, numbered from 1. This is GpuScene's
  object order, so instance id = object index + 1.
- ``mesh_id`` = 1 + the mesh's index in ``scene.meshes``.
- ``material_id`` = 1 + the material's index in ``scene.materials``; a primitive without a
  material (glTF's default material) gets ``len(scene.materials) + 1``, GpuScene's last slot.
- ``semantic_id``: from the node's ``semantic_class`` (glTF node ``extras`` key ``"class"``, or
  :func:`label_nodes`); a node without one inherits its parent's. An integer class is the id
  itself; a name is looked up in the class table (:func:`class_table`). 0 means "no class".
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from froxel.scene.flat import FlatScene, flatten
from froxel.scene.types import Scene

SEMANTIC_KEY = "class"  # the glTF node extras member
MAX_CLASS_NAME = 256
MAX_ID = 2**32 - 1  # ids are written as uint32

INSTANCE_DTYPE = np.dtype(
    [
        ("instance_id", np.uint32),
        ("node", np.uint32),
        ("primitive", np.uint32),
        ("mesh_id", np.uint32),
        ("material_id", np.uint32),
        ("semantic_id", np.uint32),
    ]
)


def parse_class(value: Any) -> str | int:
    """A semantic class as found in JSON: a non-empty name or an id in [0, 2^32 - 1]."""
    if isinstance(value, bool) or not isinstance(value, str | int | float):
        raise ValueError(f"semantic class must be a name or an integer id, not {value!r}")
    if isinstance(value, str):
        if not 0 < len(value) <= MAX_CLASS_NAME:
            raise ValueError(f"semantic class name must have 1 to {MAX_CLASS_NAME} characters")
        return value
    if not (float(value).is_integer() and 0 <= value <= MAX_ID):
        raise ValueError(f"semantic class id must be an integer in [0, {MAX_ID}], not {value!r}")
    return int(value)


def label_nodes(scene: Scene, labels: Mapping[str | int, str | int]) -> None:
    """Set ``semantic_class`` of nodes by index or by name (every node of that name)."""
    by_name: dict[str, list[int]] = {}
    for i, node in enumerate(scene.nodes):
        by_name.setdefault(node.name, []).append(i)
    for key, label in labels.items():
        value = parse_class(label)
        if isinstance(key, int) and not isinstance(key, bool):
            if not 0 <= key < len(scene.nodes):
                raise ValueError(f"node {key} does not exist (the scene has {len(scene.nodes)})")
            targets = [key]
        elif isinstance(key, str) and key in by_name:
            targets = by_name[key]
        else:
            raise ValueError(f"no node is named {key!r}")
        for i in targets:
            scene.nodes[i].semantic_class = value


def class_table(scene: Scene, class_ids: Mapping[str, int] | None = None) -> dict[str, int]:
    """Semantic id of every class name in the scene: ``class_ids`` first, then the names it
    does not cover in sorted order, numbered on from the largest id in use."""
    table: dict[str, int] = {}
    for name, cid in (class_ids or {}).items():
        value = parse_class(cid)
        if isinstance(value, str):
            raise ValueError(f"class {name!r}: the id must be an integer, not {cid!r}")
        table[name] = value
    names = {n.semantic_class for n in scene.nodes if isinstance(n.semantic_class, str)}
    ints = [n.semantic_class for n in scene.nodes if isinstance(n.semantic_class, int)]
    next_id = max([0, *table.values(), *ints]) + 1
    for name in sorted(names - table.keys()):
        if next_id > MAX_ID:
            raise ValueError("more semantic classes than uint32 ids")
        table[name] = next_id
        next_id += 1
    return table


def node_semantic_ids(
    scene: Scene, table: Mapping[str, int], flat: FlatScene | None = None
) -> np.ndarray:
    """The semantic id of every node (inherited where the node has no class of its own);
    ``flat`` is the scene's walk when the caller has it (scene/flat.py: no matrix products
    per node, for scenes of many objects)."""
    flat = flatten(scene) if flat is None else flat
    ids = [0] * len(scene.nodes)
    walk = flat.nodes.tolist()
    for index, up in zip(walk, flat.parents.tolist(), strict=True):  # parents come first
        label = scene.nodes[index].semantic_class
        if label is None:
            ids[index] = ids[walk[up]] if up >= 0 else 0
        else:
            ids[index] = table[label] if isinstance(label, str) else label
    return np.array(ids, np.uint32)


def instance_table(scene: Scene, class_ids: Mapping[str, int] | None = None) -> np.ndarray:
    """One row (INSTANCE_DTYPE) per node x primitive, in instance-id order (row k has id k+1)."""
    semantic = node_semantic_ids(scene, class_table(scene, class_ids))
    default_material = len(scene.materials)
    rows: list[tuple[int, ...]] = []
    for inst in scene.mesh_instances():
        mesh_index = scene.nodes[inst.node].mesh
        assert mesh_index is not None
        for p, prim in enumerate(scene.meshes[mesh_index].primitives):
            material = default_material if prim.material is None else prim.material
            rows.append(
                (len(rows) + 1, inst.node, p, mesh_index + 1, material + 1, semantic[inst.node])
            )
    return np.array(rows, dtype=INSTANCE_DTYPE)


def id_metadata(scene: Scene, class_ids: Mapping[str, int] | None = None) -> dict[str, Any]:
    """The id tables as JSON-ready data (written once per scene by batch jobs)."""
    table = class_table(scene, class_ids)
    rows = instance_table(scene, class_ids)
    return {
        "background": 0,
        "classes": table,
        "instances": [
            {
                "instance_id": int(r["instance_id"]),
                "node": int(r["node"]),
                "node_name": scene.nodes[int(r["node"])].name,
                "primitive": int(r["primitive"]),
                "mesh_id": int(r["mesh_id"]),
                "material_id": int(r["material_id"]),
                "semantic_id": int(r["semantic_id"]),
            }
            for r in rows
        ],
        "meshes": {str(i + 1): m.name for i, m in enumerate(scene.meshes)},
        "materials": {str(i + 1): m.name for i, m in enumerate(scene.materials)}
        | {str(len(scene.materials) + 1): "default"},
    }
