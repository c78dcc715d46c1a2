"""The scene's ray-tracing acceleration structure, built on the GPU (shaders/bvh_build.wgsl):
a bottom-level linear BVH per primitive over its triangles in object space, and a top-level
BVH over the instances in world space, rebuilt every frame that traces rays.

LBVH (Karras 2012): leaves sorted by the Morton code of their centroid with an LSD radix
sort, interior nodes from the sorted codes, boxes bottom-up. Moving vertices keep the
topology and only refit the boxes (:meth:`SceneBvh.refit`). Traversal is
shaders/ray_tracing.wgsl; docs/raytracing.md compares the trees' SAH cost with a CPU SAH
build. The buffers are bound in bind group 0 (render/scene_gpu/bindings.py)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.bindings import Binding, create_layout, wgsl_declarations
from froxel.gpu.layouts import (
    BVH_BUILD,
    BVH_NODE,
    BVH_SEGMENT,
    BVH_TRIANGLE,
    CONSTANTS,
)
from froxel.gpu.pipelines import create_compute_pipeline
from froxel.gpu.resources import BufferUsage, create_buffer

if TYPE_CHECKING:
    from froxel.gpu.timers import GpuTimer
    from froxel.render.scene_gpu.scene import GpuScene

WORKGROUP = CONSTANTS["BVH_WORKGROUP"]
RADIX_BITS = CONSTANTS["RADIX_BITS"]
RADIX_BUCKETS = CONSTANTS["RADIX_BUCKETS"]
BVH_NONE = CONSTANTS["BVH_NONE"]
MORTON_BITS = 30
PARAM_STRIDE = 256  # dynamic uniform offsets are multiples of 256 bytes

_STORAGE = BufferUsage.STORAGE | BufferUsage.COPY_DST | BufferUsage.COPY_SRC


def _rw(var: str, wgsl_type: str) -> Binding:
    return Binding(var, "storage", wgsl_type, access="read_write")


# The builder's own bind group (its pipelines bind neither the scene nor a view).
BUILD_TABLE: tuple[Binding, ...] = (
    Binding("params", "storage", "BvhBuildParams", dynamic_offset=True),
    Binding("segments", "storage", "array<BvhSegment>"),
    Binding("leaf_segment", "storage", "array<u32>"),
    Binding("instances", "storage", "array<Instance>"),
    Binding("vertex_positions", "storage", "array<VertexPosition>"),
    Binding("vertex_indices", "storage", "array<u32>"),
    Binding("blas_nodes", "storage", "array<BvhNode>"),
    Binding("instance_blas", "storage", "array<u32>"),
    _rw("keys_in", "array<u32>"),
    _rw("values_in", "array<u32>"),
    _rw("keys_out", "array<u32>"),
    _rw("values_out", "array<u32>"),
    _rw("histogram", "array<u32>"),
    _rw("leaf_boxes", "array<vec4f>"),
    _rw("parents", "array<u32>"),
    _rw("counters", "array<atomic<u32>>"),
    _rw("nodes", "array<atomic<u32>>"),
    _rw("triangles", "array<BvhTriangle>"),
)
_SOURCES = (
    "generated/layouts.wgsl",
    "common.wgsl",
    ("<bvh builder bindings>", wgsl_declarations(0, BUILD_TABLE, "the BVH builder")),
    "bvh_build.wgsl",
)
_KERNELS = (
    "cs_leaf_keys",
    "cs_sort_histogram",
    "cs_sort_scan",
    "cs_sort_scatter",
    "cs_gather",
    "cs_reset",
    "cs_topology",
    "cs_bounds",
)


class BvhKernels:
    """The builder's pipelines (bottom and top level), made once per device."""

    def __init__(self, shared: Any) -> None:
        device = shared.device
        self.layout = create_layout(device, "bvh builder", BUILD_TABLE)
        pipeline_layout = device.create_pipeline_layout(bind_group_layouts=[self.layout])
        module = shared.shaders.module(list(_SOURCES), "bvh builder")
        self.pipelines: dict[tuple[str, bool], Any] = {}
        for top in (False, True):
            for entry in _KERNELS:
                self.pipelines[(entry, top)] = create_compute_pipeline(
                    device,
                    f"bvh {entry}{' (top level)' if top else ''}",
                    layout=pipeline_layout,
                    compute={
                        "module": module,
                        "entry_point": entry,
                        "constants": {"TOP_LEVEL": top},
                    },
                )


def bvh_kernels(shared: Any) -> BvhKernels:
    kernels = getattr(shared, "_bvh_kernels", None)
    if kernels is None:
        kernels = BvhKernels(shared)
        shared._bvh_kernels = kernels
    return kernels


@dataclass
class _Level:
    """One batch of segments (all bottom levels, or the top level) and its buffers."""

    leaf_count: int
    segments: np.ndarray  # BvhSegment records
    buffers: dict[str, Any]
    params: Any
    passes: int  # radix passes
    top: bool
    # Ping-pong bind groups (keys/values A -> B and B -> A), for an instance-table generation.
    groups: tuple[Any, Any] | None = None
    groups_for: int = -1


def _blocks(n: int) -> int:
    return max(1, -(-n // WORKGROUP))


class SceneBvh:
    """The two-level BVH of a GpuScene: bottom levels built once per geometry upload (refit
    when vertices move), the top level rebuilt by every :meth:`update`."""

    def __init__(self, gscene: GpuScene) -> None:
        self.gscene = gscene
        self.shared = gscene.shared
        self.device = gscene.shared.device
        self.generation = 0  # changes when the buffers bound in group 0 change
        self._blas: _Level | None = None
        self._tlas: _Level | None = None
        self._tlas_instances = -1
        self._needs_refit = False
        self._rebuild = False
        self.instance_roots = np.zeros(0, np.uint32)
        self._dummy = gscene.empty_storage
        self.blas_nodes: Any = self._dummy
        self.triangles: Any = self._dummy
        self.tlas_nodes: Any = self._dummy
        self.instance_blas: Any = self._dummy

    # --- what passes bind -------------------------------------------------------------------
    @property
    def built(self) -> bool:
        return self._blas is not None

    @property
    def triangle_count(self) -> int:
        return self._blas.leaf_count if self._blas is not None else 0

    def invalidate(self) -> None:
        """Build the bottom levels anew on the next update (benchmarks time the build)."""
        self._rebuild = True

    def mark_moved_vertices(self) -> None:
        """The vertex store changed in place (same topology): refit on the next update."""
        self._needs_refit = True

    # --- encoding -------------------------------------------------------------------------
    @property
    def kernels(self) -> BvhKernels:
        return bvh_kernels(self.shared)

    def update(self, encoder: Any, timer: GpuTimer | None = None) -> None:
        """Encode what the frame needs: the bottom levels (first time), their refit (after
        :meth:`mark_moved_vertices`), and the top level."""
        if self._rebuild:
            self.release()
            self._rebuild = False
        if self._blas is None:
            self._build_blas()
            self._encode_build(encoder, self._blas, "bvh_build", timer)  # type: ignore[arg-type]
            self._needs_refit = False
        elif self._needs_refit:
            self.refit(encoder, timer)
        self.build_tlas(encoder, timer)

    def refit(self, encoder: Any, timer: GpuTimer | None = None) -> None:
        """Recompute every bottom-level box from the current vertices (topology kept)."""
        level = self._blas
        if level is None:
            return
        cp = _begin(encoder, "bvh_refit", timer)
        group = self._groups(level)[level.passes % 2]
        self._dispatch(cp, level, "cs_gather", group, 0, level.leaf_count)
        self._dispatch(cp, level, "cs_reset", group, 0, level.leaf_count)
        self._dispatch(cp, level, "cs_bounds", group, 0, level.leaf_count)
        cp.end()
        self._needs_refit = False

    def build_tlas(self, encoder: Any, timer: GpuTimer | None = None) -> None:
        records = self.gscene.instances
        n = len(records)
        if n == 0:
            return
        if self._tlas is None or self._tlas_instances != n:
            self._tlas = self._make_level(
                "tlas", n, np.zeros(n, np.uint32), self._tlas_segment(records), top=True
            )
            self._tlas_instances = n
            self.tlas_nodes = self._tlas.buffers["nodes"]
            self.generation += 1
        else:
            segment = self._tlas_segment(records)
            self.device.queue.write_buffer(self._tlas.buffers["segments"], 0, segment.tobytes())
        self._encode_build(encoder, self._tlas, "tlas_build", timer)

    # --- construction ---------------------------------------------------------------------
    def _tlas_segment(self, records: np.ndarray) -> np.ndarray:
        seg = BVH_SEGMENT.zeros(1)
        centers = (records["bounds_min"] + records["bounds_max"]) * 0.5
        seg["bounds_min"] = centers.min(axis=0)
        seg["bounds_max"] = centers.max(axis=0)
        seg["leaf_offset"] = 0
        seg["leaf_count"] = len(records)
        return seg

    def _build_blas(self) -> None:
        """Segments: one per distinct primitive range among the instances."""
        g = self.gscene
        records = g.instances
        ranges: dict[tuple[int, int, int], int] = {}
        segs: list[tuple[int, int, int]] = []
        for rec in records:
            key = (int(rec["first_index"]), int(rec["index_count"]), int(rec["base_vertex"]))
            if key[1] >= 3 and key not in ranges:
                ranges[key] = len(segs)
                segs.append(key)
        # Each segment's Morton frame: the rest pose's box, a deformed node's copy the box of
        # its current pose (refits keep the frame, and Morton codes clamp to it).
        bounds = {
            (r.first_index, r.index_count, r.base_vertex): (r.bounds_min, r.bounds_max)
            for mesh in g.geometry.ranges
            for r in mesh
        }
        for node, copies in g.geometry.deformed.items():
            for r, pose in zip(copies, g.poses[node], strict=True):
                key = (r.first_index, r.index_count, r.base_vertex)
                bounds[key] = (pose.bounds_min, pose.bounds_max)
        segments = BVH_SEGMENT.zeros(max(1, len(segs)))
        counts = [count // 3 for _, count, _ in segs]
        offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        leaf_segment = (
            np.repeat(np.arange(len(segs), dtype=np.uint32), counts)
            if segs
            else np.zeros(1, np.uint32)
        )
        for i, key in enumerate(segs):
            lo, hi = bounds[key]
            segments[i]["bounds_min"] = lo
            segments[i]["bounds_max"] = hi
            segments[i]["leaf_offset"] = offsets[i]
            segments[i]["leaf_count"] = counts[i]
            segments[i]["first_index"] = key[0]
            segments[i]["base_vertex"] = key[2]
        total = int(offsets[-1])
        roots = np.full(max(1, len(records)), BVH_NONE, np.uint32)
        for i, rec in enumerate(records):
            key = (int(rec["first_index"]), int(rec["index_count"]), int(rec["base_vertex"]))
            if key in ranges:
                roots[i] = offsets[ranges[key]]
        self.instance_roots = roots
        self.instance_blas = create_buffer(self.device, "bvh instance roots", _STORAGE, data=roots)
        segment_bits = max(1, len(segs) - 1).bit_length() if len(segs) > 1 else 0
        extra = -(-segment_bits // RADIX_BITS)
        self._blas = self._make_level(
            "blas", total, leaf_segment, segments, top=False, segment_passes=extra
        )
        self.blas_nodes = self._blas.buffers["nodes"]
        self.triangles = self._blas.buffers["triangles"]
        self.generation += 1

    def _make_level(
        self,
        label: str,
        n: int,
        leaf_segment: np.ndarray,
        segments: np.ndarray,
        *,
        top: bool,
        segment_passes: int = 0,
    ) -> _Level:
        device = self.device
        leaves = max(1, n)
        morton_passes = -(-MORTON_BITS // RADIX_BITS)
        passes = morton_passes + segment_passes

        def buf(name: str, nbytes: int) -> Any:
            return create_buffer(device, f"{label} {name}", _STORAGE, size=nbytes)

        b: dict[str, Any] = {
            "segments": create_buffer(device, f"{label} segments", _STORAGE, data=segments),
            "leaf_segment": create_buffer(
                device, f"{label} leaf segments", _STORAGE, data=leaf_segment
            ),
            "keys_a": buf("keys a", 4 * leaves),
            "values_a": buf("values a", 4 * leaves),
            "keys_b": buf("keys b", 4 * leaves),
            "values_b": buf("values b", 4 * leaves),
            "histogram": buf("histogram", 4 * RADIX_BUCKETS * _blocks(leaves)),
            "leaf_boxes": buf("leaf boxes", 32 * leaves),
            "parents": buf("parents", 8 * leaves),
            "counters": buf("counters", 4 * leaves),
            "nodes": buf("nodes", BVH_NODE.size * leaves),
            "triangles": buf("triangles", BVH_TRIANGLE.size * leaves) if not top else self._dummy,
        }
        # Records: 0..passes-1 the radix passes, `passes` everything else.
        data = bytearray(PARAM_STRIDE * (passes + 1))
        for p in range(passes + 1):
            rec = BVH_BUILD.zeros()
            rec["leaf_count"] = n
            rec["block_count"] = _blocks(leaves)
            if p < passes:
                segment_pass = p >= morton_passes
                rec["digit_source"] = int(segment_pass)
                rec["shift"] = RADIX_BITS * (p - morton_passes if segment_pass else p)
            data[p * PARAM_STRIDE : p * PARAM_STRIDE + BVH_BUILD.size] = rec.tobytes()
        params = create_buffer(
            device, f"{label} params", BufferUsage.STORAGE | BufferUsage.COPY_DST, data=bytes(data)
        )
        return _Level(n, segments, b, params, passes, top)

    def _groups(self, level: _Level) -> tuple[Any, Any]:
        """The level's bind groups, remade when the instance table was reallocated."""
        g = self.gscene
        if level.groups is not None and level.groups_for == g.instance_buffer.generation:
            return level.groups
        b, params, label = level.buffers, level.params, "tlas" if level.top else "blas"
        blas_nodes = self.blas_nodes if level.top else self._dummy
        device = self.device

        def group(src: str, dst: str) -> Any:
            resources = [
                {"buffer": params, "offset": 0, "size": BVH_BUILD.size},
                b["segments"],
                b["leaf_segment"],
                g.instance_buffer.buffer,
                g.geometry.position_buffer,
                g.geometry.index_buffer,
                blas_nodes,
                self.instance_blas,
                b[f"keys_{src}"],
                b[f"values_{src}"],
                b[f"keys_{dst}"],
                b[f"values_{dst}"],
                b["histogram"],
                b["leaf_boxes"],
                b["parents"],
                b["counters"],
                b["nodes"],
                b["triangles"],
            ]
            entries = [
                {"binding": i, "resource": r if isinstance(r, dict) else {"buffer": r}}
                for i, r in enumerate(resources)
            ]
            return device.create_bind_group(
                label=f"{label} build", layout=self.kernels.layout, entries=entries
            )

        level.groups = (group("a", "b"), group("b", "a"))
        level.groups_for = g.instance_buffer.generation
        return level.groups

    def _dispatch(
        self, cp: Any, level: _Level, entry: str, group: Any, record: int, threads: int
    ) -> None:
        cp.set_pipeline(self.kernels.pipelines[(entry, level.top)])
        cp.set_bind_group(0, group, [record * PARAM_STRIDE])
        cp.dispatch_workgroups(_blocks(threads))

    def _encode_build(self, encoder: Any, level: _Level, name: str, timer: Any) -> None:
        if level.leaf_count == 0:
            return
        groups = self._groups(level)
        n, last = level.leaf_count, level.passes
        cp = _begin(encoder, name, timer)
        self._dispatch(cp, level, "cs_leaf_keys", groups[0], last, n)
        blocks = _blocks(n)
        for p in range(level.passes):
            group = groups[p % 2]
            cp.set_bind_group(0, group, [p * PARAM_STRIDE])
            cp.set_pipeline(self.kernels.pipelines[("cs_sort_histogram", level.top)])
            cp.dispatch_workgroups(blocks)
            cp.set_pipeline(self.kernels.pipelines[("cs_sort_scan", level.top)])
            cp.dispatch_workgroups(1)
            cp.set_pipeline(self.kernels.pipelines[("cs_sort_scatter", level.top)])
            cp.dispatch_workgroups(blocks)
        # The sorted keys and values are in A after an even number of passes, else in B.
        group = groups[level.passes % 2]
        for entry in ("cs_gather", "cs_reset", "cs_topology", "cs_bounds"):
            self._dispatch(cp, level, entry, group, last, n)
        cp.end()

    # --- inspection (tests, bench) --------------------------------------------------------
    def read_level(self, top: bool = False) -> dict[str, np.ndarray]:
        """The built nodes (and bottom-level triangles) as numpy records."""
        level = self._tlas if top else self._blas
        if level is None:
            raise RuntimeError("the BVH is not built yet")
        q = self.device.queue
        n = max(1, level.leaf_count)
        nodes = np.frombuffer(q.read_buffer(level.buffers["nodes"]), np.uint8)
        out = {"nodes": nodes[: n * BVH_NODE.size].view(BVH_NODE.dtype).copy()}
        out["segments"] = level.segments.copy()
        if not top:
            tris = np.frombuffer(q.read_buffer(level.buffers["triangles"]), np.uint8)
            out["triangles"] = tris[: n * BVH_TRIANGLE.size].view(BVH_TRIANGLE.dtype).copy()
        return out

    def release(self) -> None:
        for level in (self._blas, self._tlas):
            if level is not None:
                for buf in level.buffers.values():
                    if buf is not self._dummy:
                        buf.destroy()
        self._blas = self._tlas = None
        self._tlas_instances = -1


def _begin(encoder: Any, name: str, timer: Any) -> Any:
    descriptor: dict[str, Any] = {"label": name}
    if timer is not None:
        writes = timer.writes(name)
        if writes is not None:
            descriptor["timestamp_writes"] = writes
    return encoder.begin_compute_pass(**descriptor)
