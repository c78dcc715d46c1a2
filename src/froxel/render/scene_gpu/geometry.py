"""The vertex and index stores: every primitive of a scene in one buffer per vertex stream and
one index buffer, usable as vertex/index buffers by raster passes and as storage buffers by
compute passes (the layout of each stream is declared once, in gpu/layouts.py).

A node whose mesh is deformed (a skin, morph targets: ``scene.animation.deformed_nodes``) draws
its own copy of the mesh's vertices, which the deformation pass (deform.py) rewrites whenever
the pose changes; the copies share the mesh's indices. Meshes drawn undeformed stay shared."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from froxel.gpu.layouts import VERTEX_ATTRIBUTES, VERTEX_POSITION
from froxel.gpu.resources import BufferUsage, create_buffer
from froxel.scene.types import Primitive, Scene


@dataclass(frozen=True)
class PrimitiveRange:
    """Where one primitive lives in the stores, and its object-space bounds."""

    first_index: int
    index_count: int
    base_vertex: int
    material: int | None
    bounds_min: np.ndarray  # of the rest pose
    bounds_max: np.ndarray
    vertex_count: int = 0


def pack_vertices(prim: Primitive) -> tuple[np.ndarray, np.ndarray]:
    """A primitive's vertex streams as records of the schema (positions, attributes)."""
    n = prim.vertex_count
    positions = VERTEX_POSITION.zeros(n)
    positions["position"] = prim.positions
    attributes = VERTEX_ATTRIBUTES.zeros(n)
    if prim.normals is not None:
        attributes["normal"] = prim.normals
    if prim.tangents is not None:
        attributes["tangent"] = prim.tangents
    for name, uv in zip(("uv0", "uv1"), prim.texcoords[:2], strict=False):
        attributes[name] = uv
    attributes["color"] = prim.colors if prim.colors is not None else 1.0
    return positions, attributes


class GeometryStore:
    """Vertex streams and indices of every mesh: ``ranges[mesh][primitive]`` where undeformed
    nodes draw it, ``deformed[node][primitive]`` the copy a deformed node draws. A mesh that
    only deformed nodes draw has no shared copy: its ``ranges`` are its first node's copy."""

    def __init__(self, device: Any, scene: Scene, deformed: Sequence[int] = ()) -> None:
        drawn: dict[int, int] = {
            i.node: scene.nodes[i.node].mesh  # type: ignore[misc]
            for i in scene.mesh_instances()
        }
        own_copy = set(deformed)
        shared = {m for n, m in drawn.items() if n not in own_copy}
        only_deformed = {drawn[n] for n in deformed} - shared
        positions: list[np.ndarray] = []
        attributes: list[np.ndarray] = []
        vertex_base = 0

        def copy(mesh: int, first_indices: list[int]) -> list[PrimitiveRange]:
            nonlocal vertex_base
            ranges = []
            for prim, first in zip(scene.meshes[mesh].primitives, first_indices, strict=True):
                p, a = pack_vertices(prim)
                positions.append(p)
                attributes.append(a)
                n = prim.vertex_count
                lo = prim.positions.min(axis=0) if n else np.zeros(3)
                hi = prim.positions.max(axis=0) if n else np.zeros(3)
                ranges.append(
                    PrimitiveRange(first, prim.indices.size, vertex_base, prim.material, lo, hi, n)
                )
                vertex_base += n
            return ranges

        indices, first_indices = [], []
        index_base = 0
        for mesh_data in scene.meshes:
            firsts = []
            for prim in mesh_data.primitives:
                indices.append(prim.indices.astype(np.uint32))
                firsts.append(index_base)
                index_base += prim.indices.size
            first_indices.append(firsts)
        self.ranges: list[list[PrimitiveRange]] = [
            [] if m in only_deformed else copy(m, first_indices[m])
            for m in range(len(scene.meshes))
        ]
        self.deformed: dict[int, list[PrimitiveRange]] = {}
        for node in deformed:
            mesh = drawn[node]
            self.deformed[node] = copy(mesh, first_indices[mesh])
            if not self.ranges[mesh] and len(scene.meshes[mesh].primitives):
                self.ranges[mesh] = self.deformed[node]
        self.vertex_count, self.index_count = vertex_base, index_base
        # COPY_SRC: the deformed vertices can be read back (tests, exports).
        vertex = BufferUsage.VERTEX | BufferUsage.STORAGE | BufferUsage.COPY_SRC
        self.position_buffer = create_buffer(
            device, "vertex positions", vertex, data=_concat(positions, VERTEX_POSITION.dtype)
        )
        self.attribute_buffer = create_buffer(
            device, "vertex attributes", vertex, data=_concat(attributes, VERTEX_ATTRIBUTES.dtype)
        )
        self.index_buffer = create_buffer(
            device,
            "indices",
            BufferUsage.INDEX | BufferUsage.STORAGE,
            data=_concat(indices, np.dtype(np.uint32)).ravel(),
        )
        self.bytes = int(
            self.position_buffer.size + self.attribute_buffer.size + self.index_buffer.size
        )

    def ranges_of(self, node: int, mesh: int) -> list[PrimitiveRange]:
        """Where node ``node`` drawing mesh ``mesh`` finds its primitives' vertices."""
        return self.deformed.get(node, self.ranges[mesh])

    @property
    def vertex_buffers(self) -> tuple[Any, Any]:
        """In vertex-buffer slot order (gpu/layouts.py VERTEX_STREAMS)."""
        return self.position_buffer, self.attribute_buffer


def _concat(parts: list[np.ndarray], dtype: np.dtype) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0, dtype)
