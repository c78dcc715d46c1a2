"""The node hierarchy as arrays: every node :meth:`Scene.walk` visits, in the same order, with
its world matrix computed level by level in batched numpy products instead of one Python
matrix product per node. What the GPU upload, light gathering and scene bounds read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from froxel.scene.types import Scene


@dataclass(frozen=True)
class FlatScene:
    """``nodes[k]`` is the k-th node of :meth:`Scene.walk`, ``worlds[k]`` its world matrix and
    ``parents[k]`` the position of its parent (-1 for a root); ``meshes``, ``lights`` and
    ``cameras`` are the positions k whose node has one."""

    nodes: np.ndarray  # (n,) int64 node indices
    worlds: np.ndarray  # (n, 4, 4) float64
    parents: np.ndarray  # (n,) int64
    meshes: np.ndarray  # (m,) int64 positions into nodes
    lights: np.ndarray
    cameras: np.ndarray


def flatten(scene: Scene) -> FlatScene:
    """The walk of ``scene`` as arrays (one pass over the nodes, then one batched matrix product
    per depth level)."""
    order: list[int] = []
    parent: list[int] = []  # position of the parent in ``order``, -1 for roots
    depth: list[int] = []
    found: dict[str, list[int]] = {"mesh": [], "light": [], "camera": []}
    meshes, lights, cameras = found["mesh"], found["light"], found["camera"]
    stack = [(r, -1, 0) for r in reversed(scene.roots)]
    nodes = scene.nodes
    while stack:
        index, up, level = stack.pop()
        node = nodes[index]
        position = len(order)
        order.append(index)
        parent.append(up)
        depth.append(level)
        if node.mesh is not None:
            meshes.append(position)
        if node.light is not None:
            lights.append(position)
        if node.camera is not None:
            cameras.append(position)
        if node.children:
            stack.extend((c, position, level + 1) for c in reversed(node.children))
    n = len(order)
    local = (
        np.stack([nodes[i].matrix for i in order]).astype(np.float64) if n else np.zeros((0, 4, 4))
    )
    worlds = local.copy()
    parents = np.asarray(parent, np.int64)
    levels = np.asarray(depth, np.int64)
    for level in range(1, int(levels.max()) + 1 if n else 0):
        at = np.flatnonzero(levels == level)
        worlds[at] = worlds[parents[at]] @ local[at]
    return FlatScene(
        np.asarray(order, np.int64),
        worlds,
        parents,
        *(np.asarray(found[k], np.int64) for k in ("mesh", "light", "camera")),
    )


def parent_worlds(flat: FlatScene, positions: np.ndarray) -> np.ndarray:
    """World matrices of the parents of the nodes at ``positions`` (identity for roots)."""
    out = np.broadcast_to(np.eye(4), (len(positions), 4, 4)).copy()
    up = flat.parents[positions]
    has = up >= 0
    out[has] = flat.worlds[up[has]]
    return out
