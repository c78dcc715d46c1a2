"""Skins and morph targets on the GPU: a step of the GPU scene that the renderer runs before
the frame's graph, whenever the pose changed (shaders/deform.wgsl).

Each deformed node (``scene.animation.deformed_nodes``) draws its own copy of its mesh's
vertices in the vertex store (geometry.py). The rest pose of those meshes (bind pose, base
shape), their joint influences and morph displacements live in storage buffers of their own.
On a pose change (:meth:`Deformer.pose`, from ``GpuScene.update_transforms``) the CPU computes
the joint matrices of each skinned node (``joint_matrices``: relative to the node, whose world
matrix the instance table still applies) and each node's morph weights, and conservative
bounds of the deformed primitives; :meth:`Deformer.encode` then rewrites every copy with one
compute dispatch. Every pass, raster or compute, reads the deformed vertices without knowing.
Before it, the copies' positions are copied to ``previous_positions`` (indexed like the vertex
store), so the object-velocity pass can measure each vertex's motion since the last pose.

Bounds (conservative): a morphed vertex lies in the rest box grown by the weighted boxes of
the targets' displacements. Skinned vertices are grouped by their heaviest joint d; a vertex p
of such a group B with weights w_i summing to s goes to ``sum_i w_i J_i p = s J_d p +
sum_{i != d} w_i (J_i - J_d) p``, so it lies in ``[s_min, s_max] J_d(B) + sum_i [0, w_max_i]
(J_i - J_d)(B)``, with w_max_i the group's largest weight of joint i: a box that stays close
to the pose where the other joints' weights are small or they move together.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.errors import GpuError
from froxel.gpu.bindings import Binding, create_layout, wgsl_declarations
from froxel.gpu.layouts import (
    CONSTANTS,
    DEFORM_JOB,
    MORPH_DELTA,
    REST_VERTEX,
    SKIN_INFLUENCES,
    VERTEX_POSITION,
    Struct,
)
from froxel.gpu.pipelines import create_compute_pipeline
from froxel.gpu.resources import BufferUsage, create_buffer
from froxel.render.scene_gpu.geometry import GeometryStore
from froxel.scene.animation import joint_matrices, morph_weights, world_matrices
from froxel.scene.types import Primitive, Scene

if TYPE_CHECKING:
    from froxel.gpu.timers import GpuTimer
    from froxel.render.shared import SharedResources

WORKGROUP = CONSTANTS["DEFORM_WORKGROUP"]
NO_JOB = CONSTANTS["DEFORM_NO_JOB"]

# The deformation kernel's own bind group: it binds neither the scene (group 0 holds the
# vertex store read-only) nor a view.
DEFORM_TABLE: tuple[Binding, ...] = (
    Binding("jobs", "storage", "array<DeformJob>"),
    Binding("group_jobs", "storage", "array<u32>"),
    Binding("rest_vertices", "storage", "array<RestVertex>"),
    Binding("influences", "storage", "array<SkinInfluences>"),
    Binding("morph_deltas", "storage", "array<MorphDelta>"),
    Binding("joint_matrices", "storage", "array<mat4x4f>"),
    Binding("morph_weights", "storage", "array<f32>"),
    Binding("vertex_positions", "storage", "array<VertexPosition>", access="read_write"),
    Binding("vertex_attributes", "storage", "array<VertexAttributes>", access="read_write"),
)
_SOURCES = (
    "generated/layouts.wgsl",
    "common.wgsl",
    ("<deform bindings>", wgsl_declarations(0, DEFORM_TABLE, "vertex deformation")),
    "deform.wgsl",
)


class DeformKernel:
    """The deformation pipeline, made once per device."""

    def __init__(self, shared: SharedResources) -> None:
        self.layout = create_layout(shared.device, "deform", DEFORM_TABLE)
        self.pipeline = create_compute_pipeline(
            shared.device,
            "deform",
            layout=shared.device.create_pipeline_layout(bind_group_layouts=[self.layout]),
            compute={
                "module": shared.shaders.module(list(_SOURCES), "deform"),
                "entry_point": "cs_deform",
            },
        )


_kernels: weakref.WeakKeyDictionary[SharedResources, DeformKernel] = weakref.WeakKeyDictionary()


def deform_kernel(shared: SharedResources) -> DeformKernel:
    if shared not in _kernels:
        _kernels[shared] = DeformKernel(shared)
    return _kernels[shared]


@dataclass(frozen=True)
class PrimitivePose:
    """A deformed primitive of a node in its current pose: node-space bounds, and whether the
    skin mirrors it (most of its joints' matrices have a negative determinant)."""

    bounds_min: np.ndarray
    bounds_max: np.ndarray
    mirrors: bool


@dataclass
class _Rest:
    """What a mesh primitive's deformation needs on the CPU, and where its rest data lives."""

    prim: Primitive
    rest_base: int
    influence_base: int  # -1: no joint influences
    target_base: int
    lo: np.ndarray  # rest-pose box
    hi: np.ndarray
    delta_lo: np.ndarray  # (T, 3) box of each target's position displacements
    delta_hi: np.ndarray
    joints: np.ndarray  # (U,) skin joints with a positive weight somewhere
    # Vertex groups by heaviest joint: that joint (index into ``joints``), the group's rest
    # box, each joint's largest weight in the group (C, U) and its weight sums' range (C, 2).
    dominant: np.ndarray
    group_lo: np.ndarray
    group_hi: np.ndarray
    group_weights: np.ndarray
    group_sums: np.ndarray


@dataclass
class _Job:
    node: int
    primitive: int
    rest: _Rest
    skinned: bool
    joint_base: int
    weight_base: int
    target_count: int


class Deformer:
    """The deformed nodes of a GpuScene: their rest data, jobs and per-pose buffers."""

    def __init__(self, shared: SharedResources, scene: Scene, geometry: GeometryStore) -> None:
        self.shared, self.scene = shared, scene
        rests: dict[tuple[int, int], _Rest] = {}
        records: dict[str, list[np.ndarray]] = {"rest": [], "influence": [], "delta": []}
        counts = {"rest": 0, "influence": 0, "delta": 0, "joint": 0, "weight": 0}
        self.jobs: list[_Job] = []
        self._skins: dict[int, int] = {}  # skinned node -> its first joint matrix
        self._weights: dict[int, tuple[int, int]] = {}  # node -> (first morph weight, count)
        for node in geometry.deformed:
            mesh_index = scene.nodes[node].mesh
            assert mesh_index is not None
            mesh = scene.meshes[mesh_index]
            skin = scene.nodes[node].skin
            joint_count = len(scene.skins[skin].joints) if skin is not None else 0
            if skin is not None and any(p.joints for p in mesh.primitives):
                self._skins[node] = counts["joint"]
                counts["joint"] += joint_count
            targets = max((len(p.targets) for p in mesh.primitives), default=0)
            self._weights[node] = (counts["weight"], targets)
            counts["weight"] += targets
            for p, prim in enumerate(mesh.primitives):
                if (mesh_index, p) not in rests:
                    rests[mesh_index, p] = _rest(prim, counts)
                    records["rest"].append(_rest_vertices(prim))
                    records["influence"] += [_influences(prim)] if prim.joints else []
                    records["delta"] += _deltas(prim)
                rest = rests[mesh_index, p]
                skinned = node in self._skins and bool(prim.joints)
                if skinned and rest.joints.size and int(rest.joints.max()) >= joint_count:
                    raise ValueError(
                        f"node {node}: its mesh uses joint {int(rest.joints.max())} but its skin "
                        f"has {joint_count} joints"
                    )
                base = self._weights[node][0]
                joint_base = self._skins.get(node, 0)
                self.jobs.append(_Job(node, p, rest, skinned, joint_base, base, len(prim.targets)))
        self._joint_count, self._weight_count = counts["joint"], counts["weight"]
        jobs, groups, self.groups = self._job_table(geometry)
        device = shared.device
        storage = BufferUsage.STORAGE | BufferUsage.COPY_DST
        limit = int(shared.gpu.limits.get("max-storage-buffer-binding-size", 1 << 27))

        def buffer(label: str, data: np.ndarray) -> Any:
            if data.nbytes > limit:
                raise GpuError(
                    f"the {label} of the scene's skins and morph targets take "
                    f"{data.nbytes / 2**20:.0f} MiB, more than the device binds "
                    f"({limit / 2**20:.0f} MiB)"
                )
            return create_buffer(device, label, storage, data=data)

        self.joint_buffer = buffer(
            "joint matrices", np.zeros((max(1, counts["joint"]), 16), np.float32)
        )
        self.weight_buffer = buffer("morph weights", np.zeros(max(1, counts["weight"]), np.float32))
        buffers = [
            buffer("deform jobs", jobs),
            buffer("deform groups", groups),
            buffer("rest vertices", _records(records["rest"], REST_VERTEX)),
            buffer("skin influences", _records(records["influence"], SKIN_INFLUENCES)),
            buffer("morph deltas", _records(records["delta"], MORPH_DELTA)),
            self.joint_buffer,
            self.weight_buffer,
            geometry.position_buffer,
            geometry.attribute_buffer,
        ]
        # The deformed copies are the vertex store's last vertices (geometry.py): before each
        # new pose they are copied to the same offsets of a buffer as large as the store.
        self.positions = geometry.position_buffer
        first = min(r.base_vertex for ranges in geometry.deformed.values() for r in ranges)
        self._previous_range = (
            first * VERTEX_POSITION.size,
            (geometry.vertex_count - first) * VERTEX_POSITION.size,
        )
        self.previous_positions = create_buffer(
            device,
            "previous deformed positions",
            BufferUsage.STORAGE | BufferUsage.COPY_DST,
            size=max(16, geometry.vertex_count * VERTEX_POSITION.size),
        )
        self.deformed_once = False  # the vertex store holds a pose this deformer wrote
        self.nodes = np.fromiter(geometry.deformed, np.int64)  # the deformed nodes
        self._owned = [*buffers[:-2], self.previous_positions]  # the store is the geometry's
        self.kernel = deform_kernel(shared)
        self.bind_group = device.create_bind_group(
            label="deform",
            layout=self.kernel.layout,
            entries=[{"binding": i, "resource": {"buffer": b}} for i, b in enumerate(buffers)],
        )
        self.dirty = True

    def _job_table(self, geometry: GeometryStore) -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
        """The DeformJob records, the workgroup -> job table of the dispatch, and its x and y
        workgroup counts (y > 1 only past the device's workgroups per dimension)."""
        records = DEFORM_JOB.zeros(max(1, len(self.jobs)))
        first_group = 0
        owners = []
        for i, job in enumerate(self.jobs):
            n = job.rest.prim.vertex_count
            rec = records[i]
            rec["first_group"] = first_group
            rec["vertex_count"] = n
            rec["rest_base"] = job.rest.rest_base
            rec["out_base"] = geometry.deformed[job.node][job.primitive].base_vertex
            rec["influence_base"] = max(job.rest.influence_base, 0)
            rec["skinned"] = job.skinned
            rec["joint_base"] = job.joint_base
            rec["target_base"] = job.rest.target_base
            rec["target_count"] = job.target_count
            rec["weight_base"] = job.weight_base
            groups = -(-n // WORKGROUP)
            owners.append(np.full(groups, i, np.uint32))
            first_group += groups
        limit = int(self.shared.gpu.limits.get("max-compute-workgroups-per-dimension", 65535))
        x = max(1, min(first_group, limit))
        y = max(1, -(-first_group // x))
        table = np.full(x * y, NO_JOB, np.uint32)
        if owners:
            table[:first_group] = np.concatenate(owners)
        return records, table, (x, y)

    def pose(self) -> dict[int, list[PrimitivePose]]:
        """Upload the scene's current joint matrices and morph weights (the next
        :meth:`encode` applies them); returns each deformed node's primitive poses."""
        scene = self.scene
        worlds = world_matrices(scene)
        joints = np.zeros((max(1, self._joint_count), 4, 4), np.float32)
        node_joints: dict[int, np.ndarray] = {}
        for node, base in self._skins.items():
            m = _skinning_matrices(scene, node, worlds)
            node_joints[node] = m
            joints[base : base + len(m)] = m.transpose(0, 2, 1)  # WGSL matrices are column-major
        weights = np.zeros(max(1, self._weight_count), np.float32)
        node_weights: dict[int, np.ndarray] = {}
        for node, (base, count) in self._weights.items():
            w = np.zeros(count)
            given = morph_weights(scene, node)[:count]
            w[: len(given)] = given
            node_weights[node] = w
            weights[base : base + count] = w
        queue = self.shared.device.queue
        queue.write_buffer(self.joint_buffer, 0, joints.tobytes())
        queue.write_buffer(self.weight_buffer, 0, weights.tobytes())
        self.dirty = True
        # Bounds in one batch per rest primitive and kind (a mesh drawn by many nodes).
        batches: dict[tuple[int, bool], list[_Job]] = {}
        for job in self.jobs:
            batches.setdefault((id(job.rest), job.skinned), []).append(job)
        found: dict[tuple[int, int], PrimitivePose] = {}
        for (_, skinned), jobs in batches.items():
            rest = jobs[0].rest
            w = np.stack([node_weights[j.node][: j.target_count] for j in jobs])
            skin = np.stack([node_joints[j.node][rest.joints] for j in jobs]) if skinned else None
            lo, hi, mirrors = _pose_bounds(rest, w, skin)
            for k, j in enumerate(jobs):
                found[j.node, j.primitive] = PrimitivePose(lo[k], hi[k], bool(mirrors[k]))
        poses: dict[int, list[PrimitivePose]] = {}
        for job in self.jobs:
            poses.setdefault(job.node, []).append(found[job.node, job.primitive])
        return poses

    def release(self) -> None:
        """Free its buffers now (GpuScene.release)."""
        for buffer in self._owned:
            buffer.destroy()

    def encode(self, encoder: Any, timer: GpuTimer | None = None, again: bool = False) -> bool:
        """Encode the deformation if the pose changed since the last one (or ``again``);
        returns whether it did. Timed as the render-graph node ``deform``."""
        if not (self.dirty or again) or not self.jobs:
            return False
        descriptor: dict[str, Any] = {"label": "deform"}
        writes = timer.writes("deform") if timer is not None else None
        if writes is not None:
            descriptor["timestamp_writes"] = writes
        offset, size = self._previous_range
        if self.dirty and size:
            # A new pose: keep the one being replaced (an `again` rewrites the same pose).
            encoder.copy_buffer_to_buffer(
                self.positions, offset, self.previous_positions, offset, size
            )
        cp = encoder.begin_compute_pass(**descriptor)
        cp.set_pipeline(self.kernel.pipeline)
        cp.set_bind_group(0, self.bind_group)
        cp.dispatch_workgroups(*self.groups)
        cp.end()
        self.dirty = False
        self.deformed_once = True
        return True


def _skinning_matrices(scene: Scene, node: int, worlds: dict[int, np.ndarray]) -> np.ndarray:
    """``joint_matrices``, or zeros where the node's world matrix has no inverse (an animation
    that scales it to nothing): its instance then collapses the mesh, as it does any mesh."""
    skin = scene.nodes[node].skin
    assert skin is not None
    try:
        m = joint_matrices(scene, node, worlds)
    except np.linalg.LinAlgError:
        return np.zeros((len(scene.skins[skin].joints), 4, 4))
    return m if np.all(np.abs(m) < 1e30) else np.zeros_like(m)  # also False for NaN


# --- rest data --------------------------------------------------------------------------------
def _rest(prim: Primitive, counts: dict[str, int]) -> _Rest:
    """The CPU side of a primitive's rest data; advances the buffers' running counts."""
    n = prim.vertex_count
    p = prim.positions.astype(np.float64)
    lo = p.min(axis=0) if n else np.zeros(3)
    hi = p.max(axis=0) if n else np.zeros(3)
    deltas = [t.positions for t in prim.targets]
    delta_lo = np.array([d.min(axis=0) if d is not None and n else np.zeros(3) for d in deltas])
    delta_hi = np.array([d.max(axis=0) if d is not None and n else np.zeros(3) for d in deltas])
    joints = np.zeros(0, np.int64)
    dominant = np.zeros(0, np.int64)
    group_lo = group_hi = np.zeros((0, 3))
    group_weights, group_sums = np.zeros((0, 0)), np.zeros((0, 2))
    if prim.joints and n:
        j = np.concatenate(prim.joints, axis=1).astype(np.int64)  # (N, 4 * sets)
        w = np.concatenate(prim.joint_weights, axis=1).astype(np.float64)
        used = w > 0.0
        joints = np.unique(j[used])
        # (vertex, joint, weight) with a joint named twice in one vertex summed: sparse, as
        # meshes may have hundreds of joints.
        vertex = np.nonzero(used)[0]
        keys = vertex * len(joints) + np.searchsorted(joints, j[used])
        pair, slot = np.unique(keys, return_inverse=True)
        weight = np.zeros(len(pair))
        np.add.at(weight, slot, w[used])
        vertex, slot = pair // max(len(joints), 1), pair % max(len(joints), 1)
        best = np.zeros(n)
        np.maximum.at(best, vertex, weight)
        heaviest = np.zeros(n, np.int64)
        top = weight >= best[vertex]
        heaviest[vertex[top]] = slot[top]
        dominant, group = np.unique(heaviest, return_inverse=True)
        count = len(dominant)
        group_lo, group_hi = np.full((count, 3), np.inf), np.full((count, 3), -np.inf)
        np.minimum.at(group_lo, group, p)
        np.maximum.at(group_hi, group, p)
        group_weights = np.zeros((count, len(joints)))
        np.maximum.at(group_weights, (group[vertex], slot), weight)
        sums = w.sum(axis=1)
        group_sums = np.stack([np.full(count, np.inf), np.full(count, -np.inf)], axis=1)
        np.minimum.at(group_sums[:, 0], group, sums)
        np.maximum.at(group_sums[:, 1], group, sums)
    rest = _Rest(
        prim,
        counts["rest"],
        counts["influence"] if prim.joints else -1,
        counts["delta"],
        lo,
        hi,
        delta_lo.reshape(-1, 3),
        delta_hi.reshape(-1, 3),
        joints,
        dominant,
        group_lo,
        group_hi,
        group_weights,
        group_sums,
    )
    counts["rest"] += n
    counts["influence"] += n if prim.joints else 0
    counts["delta"] += n * len(prim.targets)
    return rest


def _rest_vertices(prim: Primitive) -> np.ndarray:
    out = REST_VERTEX.zeros(prim.vertex_count)
    out["position"] = prim.positions
    if prim.normals is not None:
        out["normal"] = prim.normals
    if prim.tangents is not None:
        out["tangent"] = prim.tangents
    return out


def _influences(prim: Primitive) -> np.ndarray:
    """JOINTS_0/1 and WEIGHTS_0/1 as SkinInfluences (joints of weight 0 read joint 0, so no
    influence reaches past the node's joints)."""
    n = prim.vertex_count
    joints = np.zeros((n, 8), np.uint32)
    weights = np.zeros((n, 8), np.float32)
    for s, (j, w) in enumerate(zip(prim.joints[:2], prim.joint_weights[:2], strict=True)):
        weights[:, 4 * s : 4 * s + 4] = w
        joints[:, 4 * s : 4 * s + 4] = np.where(w > 0.0, j, 0)
    out = SKIN_INFLUENCES.zeros(n)
    out["joints"] = joints[:, 0::2] | (joints[:, 1::2] << 16)
    out["weights0"], out["weights1"] = weights[:, :4], weights[:, 4:]
    return out


def _deltas(prim: Primitive) -> list[np.ndarray]:
    out = []
    for target in prim.targets:
        d = MORPH_DELTA.zeros(prim.vertex_count)
        for name in ("position", "normal", "tangent"):
            values = getattr(target, f"{name}s")
            if values is not None:
                d[name] = np.asarray(values)[:, :3]
        out.append(d)
    return out


def _records(parts: list[np.ndarray], struct: Struct) -> np.ndarray:
    """Concatenated records, at least one (a binding holds one element or more)."""
    return np.concatenate(parts) if parts and sum(len(p) for p in parts) else struct.zeros(1)


# --- bounds -----------------------------------------------------------------------------------
def _pose_bounds(
    rest: _Rest, weights: np.ndarray, joints: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Conservative node-space bounds (lo, hi: (K, 3)) of a primitive in K poses: morphed with
    ``weights`` (K, T) and skinned by ``joints`` (K, U, 4, 4, the matrices of ``rest.joints``)
    or not skinned (None); and whether each skin mirrors it (K,). See the module's notes."""
    count = len(weights)
    w_delta = weights[:, :, None]
    e_lo = np.minimum(w_delta * rest.delta_lo, w_delta * rest.delta_hi).sum(axis=1)[:, None]
    e_hi = np.maximum(w_delta * rest.delta_lo, w_delta * rest.delta_hi).sum(axis=1)[:, None]
    no = np.zeros(count, bool)
    if joints is None:
        return rest.lo + e_lo[:, 0], rest.hi + e_hi[:, 0], no
    if not rest.joints.size:  # no weight anywhere: every vertex goes to the origin
        return np.zeros((count, 3)), np.zeros((count, 3)), no
    center = (rest.group_lo + rest.group_hi + e_lo + e_hi) / 2.0  # (K, C, 3)
    half = (rest.group_hi - rest.group_lo + e_hi - e_lo) / 2.0
    dominant = joints[:, rest.dominant]  # (K, C, 4, 4)
    main_lo, main_hi = _box_image(dominant, center, half)
    s_lo, s_hi = rest.group_sums[:, :1], rest.group_sums[:, 1:]
    lo = np.minimum(s_lo * main_lo, s_hi * main_lo)
    hi = np.maximum(s_lo * main_hi, s_hi * main_hi)
    # The other joints' pull, (J_i - J_d)(B) scaled by [0, w_max_i], summed over i.
    diff = joints[:, None, :, :, :] - dominant[:, :, None, :, :]  # (K, C, U, 4, 4)
    dev_lo, dev_hi = _box_image(diff, center[:, :, None, :], half[:, :, None, :])
    w = rest.group_weights[:, :, None]
    lo = lo + np.minimum(0.0, w * dev_lo).sum(axis=2)
    hi = hi + np.maximum(0.0, w * dev_hi).sum(axis=2)
    mirrors = 2 * np.sum(np.linalg.det(joints[..., :3, :3]) < 0.0, axis=1) > joints.shape[1]
    return lo.min(axis=1), hi.max(axis=1), mirrors


def _box_image(m: np.ndarray, center: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, ...]:
    """The AABB of affine maps ``m`` (..., 4, 4) of boxes (center, half extents) (Arvo 1990)."""
    c = np.einsum("...ij,...j->...i", m[..., :3, :3], center) + m[..., :3, 3]
    e = np.einsum("...ij,...j->...i", np.abs(m[..., :3, :3]), half)
    return c - e, c + e
