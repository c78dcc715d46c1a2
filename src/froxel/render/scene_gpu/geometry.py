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
    only deformed nodes draw has no shared copy: its ``ranges`` are its first node's copy.
    Primitives that share their arrays (the same numpy objects: one Primitive placed by many
    meshes) share one range, so their undeformed instances can be drawn instanced; a deformed
    node's copy is its own range (its own vertices, the shared indices)."""

    def __init__(self, device: Any, scene: Scene, deformed: Sequence[int] = ()) -> None:
        drawn, only_deformed = deformed_plan(scene, deformed)
        positions: list[np.ndarray] = []
        attributes: list[np.ndarray] = []
        indices: list[np.ndarray] = []
        first_of: dict[tuple[int, ...], int] = {}  # array identity -> its first index
        vertices_of: dict[tuple[int, ...], int] = {}  # array identity -> its shared vertices
        vertex_base = index_base = 0
        self.triangle_count = 0  # of the unique primitives stored
        for mesh_data in scene.meshes:
            for prim in mesh_data.primitives:
                key = array_identity(prim)
                if key not in first_of:
                    indices.append(prim.indices.astype(np.uint32))
                    first_of[key] = index_base
                    index_base += prim.indices.size
                    self.triangle_count += prim.triangle_count

        def place(prim: Primitive) -> int:
            nonlocal vertex_base
            p, a = pack_vertices(prim)
            positions.append(p)
            attributes.append(a)
            vertex_base += prim.vertex_count
            return vertex_base - prim.vertex_count

        def ranges(mesh: int, own: bool) -> list[PrimitiveRange]:
            out = []
            for prim in scene.meshes[mesh].primitives:
                key = array_identity(prim)
                if own:
                    base = place(prim)
                elif key not in vertices_of:
                    base = vertices_of[key] = place(prim)
                else:
                    base = vertices_of[key]
                n = prim.vertex_count
                lo = prim.positions.min(axis=0) if n else np.zeros(3)
                hi = prim.positions.max(axis=0) if n else np.zeros(3)
                out.append(
                    PrimitiveRange(first_of[key], prim.indices.size, base, prim.material, lo, hi, n)
                )
            return out

        self.ranges: list[list[PrimitiveRange]] = [
            [] if m in only_deformed else ranges(m, own=False) for m in range(len(scene.meshes))
        ]
        self.deformed: dict[int, list[PrimitiveRange]] = {}
        for node in deformed:
            mesh = drawn[node]
            self.deformed[node] = ranges(mesh, own=True)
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


def deformed_plan(scene: Scene, deformed: Sequence[int]) -> tuple[dict[int, int], set[int]]:
    """The mesh of every drawn node, and the meshes only deformed nodes draw (they get no
    shared copy of their vertices)."""
    drawn: dict[int, int] = {
        i.node: scene.nodes[i.node].mesh  # type: ignore[misc]
        for i in scene.mesh_instances()
    }
    own_copy = set(deformed)
    shared = {m for n, m in drawn.items() if n not in own_copy}
    return drawn, {drawn[n] for n in deformed} - shared


def array_identity(prim: Primitive) -> tuple[int, ...]:
    """What makes two primitives' stored vertices and indices the same: the very same arrays
    (their material is per instance, not stored)."""
    arrays = (prim.positions, prim.indices, prim.normals, prim.tangents, prim.colors)
    return (*(id(a) for a in arrays), *(id(t) for t in prim.texcoords[:2]))


def _concat(parts: list[np.ndarray], dtype: np.dtype) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0, dtype)
