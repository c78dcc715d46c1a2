"""The vertex and index stores: every primitive of a scene in one buffer per vertex stream and
one index buffer, usable as vertex/index buffers by raster passes and as storage buffers by
compute passes (the layout of each stream is declared once, in gpu/layouts.py)."""

from __future__ import annotations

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
    bounds_min: np.ndarray
    bounds_max: np.ndarray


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
    """Vertex streams and indices of every mesh; ``ranges[mesh][primitive]``. Primitives that
    share their arrays (the same numpy objects: one Primitive placed by many meshes) share one
    range, so their instances can be drawn instanced."""

    def __init__(self, device: Any, scene: Scene) -> None:
        positions, attributes, indices = [], [], []
        self.ranges: list[list[PrimitiveRange]] = []
        placed: dict[tuple[int, ...], tuple[int, int, np.ndarray, np.ndarray]] = {}
        vertex_base = index_base = 0
        self.triangle_count = 0  # of the unique primitives stored
        for mesh in scene.meshes:
            ranges = []
            for prim in mesh.primitives:
                key = array_identity(prim)
                if key not in placed:
                    p, a = pack_vertices(prim)
                    positions.append(p)
                    attributes.append(a)
                    indices.append(prim.indices.astype(np.uint32))
                    lo = prim.positions.min(axis=0) if prim.vertex_count else np.zeros(3)
                    hi = prim.positions.max(axis=0) if prim.vertex_count else np.zeros(3)
                    placed[key] = (index_base, vertex_base, lo, hi)
                    vertex_base += prim.vertex_count
                    index_base += prim.indices.size
                    self.triangle_count += prim.triangle_count
                first, base, lo, hi = placed[key]
                ranges.append(PrimitiveRange(first, prim.indices.size, base, prim.material, lo, hi))
            self.ranges.append(ranges)
        self.vertex_count, self.index_count = vertex_base, index_base
        vertex = BufferUsage.VERTEX | BufferUsage.STORAGE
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

    @property
    def vertex_buffers(self) -> tuple[Any, Any]:
        """In vertex-buffer slot order (gpu/layouts.py VERTEX_STREAMS)."""
        return self.position_buffer, self.attribute_buffer


def array_identity(prim: Primitive) -> tuple[int, ...]:
    """What makes two primitives' stored vertices and indices the same: the very same arrays
    (their material is per instance, not stored)."""
    arrays = (prim.positions, prim.indices, prim.normals, prim.tangents, prim.colors)
    return (*(id(a) for a in arrays), *(id(t) for t in prim.texcoords[:2]))


def _concat(parts: list[np.ndarray], dtype: np.dtype) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0, dtype)
