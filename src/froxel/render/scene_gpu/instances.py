"""The instance table: one record per drawn primitive (node x primitive, in :meth:`Scene.walk`
order) with its transforms, the previous frame's transform, world bounds, material, flags,
place in the geometry stores and first visibility-buffer id; and the draw groups raster passes
draw: the instances of one primitive with one material and pipeline state, drawn by one
instanced draw. Built with numpy over all instances at once (no Python per instance)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from froxel.gpu.layouts import CONSTANTS, DRAW_GROUP, INSTANCE
from froxel.render.scene_gpu.deform import PrimitivePose
from froxel.render.scene_gpu.geometry import GeometryStore
from froxel.render.scene_gpu.materials import is_layered, is_transmissive
from froxel.scene.flat import FlatScene
from froxel.scene.types import AlphaMode, Material, Scene

MIRRORED = CONSTANTS["INSTANCE_MIRRORED"]
DOUBLE_SIDED = CONSTANTS["INSTANCE_DOUBLE_SIDED"]
MASKED = CONSTANTS["INSTANCE_MASKED"]
BLEND = CONSTANTS["INSTANCE_BLEND"]
CASTS_SHADOWS = CONSTANTS["INSTANCE_CASTS_SHADOWS"]
RECEIVES_SHADOWS = CONSTANTS["INSTANCE_RECEIVES_SHADOWS"]


@dataclass(frozen=True)
class MaterialState:
    """The material properties that select a raster pipeline (everything else is data)."""

    double_sided: bool
    mirrored: bool  # the object's transform flips winding
    masked: bool  # alpha mode MASK

    @property
    def cull_mode(self) -> str:
        return "none" if self.double_sided else "back"

    @property
    def front_face(self) -> str:
        return "cw" if self.mirrored else "ccw"


@dataclass(frozen=True)
class DrawItem:
    first_index: int
    index_count: int
    base_vertex: int
    instance: int  # index in the instance table (the draw's first_instance)
    material: int
    state: MaterialState
    blend: bool  # alpha mode BLEND
    transmissive: bool  # KHR_materials_transmission: refracts the opaque frame behind it
    casts_shadows: bool  # drawn into shadow maps (Node.casts_shadows)
    # Lobes the G-buffer does not hold (MATERIAL_LOBES_LAYERED): deferred techniques shade the
    # item again in their layered forward pass.
    layered: bool = False

    @property
    def transparent(self) -> bool:
        """Drawn by the transparent pass, after every opaque surface (docs/transparency.md)."""
        return self.blend or self.transmissive


# The per-instance columns a DrawItem is made of; every one but ``instance`` is part of the
# draw-group key, so a filter over items gives the same answer for all members of a group.
ITEM_COLUMNS = ("first_index", "index_count", "base_vertex", "material", "double_sided",
                "mirrored", "masked", "blend", "transmissive", "casts_shadows",
                "layered")  # fmt: skip


@dataclass(frozen=True)
class Bucket:
    """Consecutive draw groups of one pipeline state, all opaque or all transparent: the
    opaque raster (draw_meshes, culling's depth and visibility raster) draws only opaque
    buckets, so glass never hides what is behind it."""

    state: MaterialState
    first_group: int
    group_count: int
    transparent: bool = False


@dataclass
class DrawGroups:
    """Instances sorted into draw groups (same primitive range, material and pipeline state);
    groups are sorted opaque before transparent, then by state, material and range, so each
    (transparency, state) is one bucket.

    ``order`` lists instance indices group after group: an instanced draw of group g draws
    ``order[first[g] : first[g] + count[g]]``.
    """

    order: np.ndarray  # (N,) uint32
    first: np.ndarray  # (G,) uint32 start of each group in order
    count: np.ndarray  # (G,) uint32
    first_index: np.ndarray  # (G,) uint32
    index_count: np.ndarray  # (G,) uint32
    base_vertex: np.ndarray  # (G,) uint32
    items: list[DrawItem]  # one per group: its first member (instance = order[first[g]])
    buckets: list[Bucket] = field(default_factory=list)
    group_of: np.ndarray = field(default_factory=lambda: np.zeros(0, np.uint32))  # (N,)

    def __len__(self) -> int:
        return len(self.items)

    def same_as(self, other: DrawGroups) -> bool:
        """The same groups of the same instances in the same order."""
        arrays = ("order", "first", "count", "first_index", "index_count", "base_vertex")
        return self.items == other.items and all(
            np.array_equal(getattr(self, a), getattr(other, a)) for a in arrays
        )

    def records(self) -> np.ndarray:
        """The groups as DrawGroup records (at least one, for a non-empty buffer)."""
        out = DRAW_GROUP.zeros(max(1, len(self)))
        if len(self):
            bucket = np.repeat(np.arange(len(self.buckets)), [b.group_count for b in self.buckets])
            starts = np.array([b.first_group for b in self.buckets])
            out["index_count"] = self.index_count
            out["first_index"] = self.first_index
            out["base_vertex"] = self.base_vertex
            out["first"] = self.first
            out["count"] = self.count
            out["bucket"] = bucket
            out["bucket_first"] = starts[bucket]
            out["transparent"] = [item.transparent for item in self.items]
        return out

    @property
    def opaque_buckets(self) -> list[Bucket]:
        """The buckets the opaque raster draws (they come before the transparent ones)."""
        return [b for b in self.buckets if not b.transparent]


@dataclass
class InstanceTable:
    """The instance records and the per-instance columns draw items are made of."""

    records: np.ndarray  # INSTANCE records
    columns: dict[str, np.ndarray]  # ITEM_COLUMNS, each (N,)
    groups: DrawGroups

    def __len__(self) -> int:
        return len(self.records)

    def items(self) -> list[DrawItem]:
        """One DrawItem per instance, in the group order (sorted by state, then material)."""
        return [_item(self.columns, int(i)) for i in self.groups.order]

    def casters(self) -> np.ndarray:
        """Per instance: drawn into shadow maps (its node casts shadows and it is opaque:
        transparent surfaces cast no maps, docs/shadows.md)."""
        c = self.columns
        return c["casts_shadows"] & ~(c["blend"] | c["transmissive"])

    def transparent_items(self) -> list[DrawItem]:
        """The items of the transparent pass (alpha BLEND or transmission), in group order."""
        c = self.columns
        order = self.groups.order
        chosen = order[(c["blend"] | c["transmissive"])[order]] if len(order) else order
        return [_item(c, int(i)) for i in chosen]


def _item(c: dict[str, np.ndarray], i: int) -> DrawItem:
    state = MaterialState(bool(c["double_sided"][i]), bool(c["mirrored"][i]), bool(c["masked"][i]))
    return DrawItem(
        int(c["first_index"][i]),
        int(c["index_count"][i]),
        int(c["base_vertex"][i]),
        i,
        int(c["material"][i]),
        state,
        bool(c["blend"][i]),
        bool(c["transmissive"][i]),
        bool(c["casts_shadows"][i]),
        bool(c["layered"][i]),
    )


def world_bounds(world: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, ...]:
    """World AABBs of object-space boxes (Arvo 1990, "Transforming axis-aligned bounding
    boxes"); ``world`` (..., 4, 4), ``lo`` and ``hi`` (..., 3)."""
    center = (lo + hi) / 2.0
    half = (hi - lo) / 2.0
    c = np.einsum("...ij,...j->...i", world[..., :3, :3], center) + world[..., :3, 3]
    e = np.einsum("...ij,...j->...i", np.abs(world[..., :3, :3]), half)
    return c - e, c + e


def normal_matrices(world: np.ndarray) -> np.ndarray:
    """Inverse transposes of the upper 3x3 blocks as 4x4 matrices; singular ones give zeros
    (such an object has no area to shade)."""
    upper = world[:, :3, :3]
    out = np.zeros((len(world), 4, 4))
    det = np.linalg.det(upper) if len(world) else np.zeros(0)
    ok = np.abs(det) > 1e-30
    if ok.any():
        out[ok, :3, :3] = np.linalg.inv(upper[ok]).transpose(0, 2, 1)
    out[:, 3, 3] = 1.0
    return out


def build_instances(
    scene: Scene,
    flat: FlatScene,
    geometry: GeometryStore,
    materials: list[Material],
    default_material: int,
    node_semantic: np.ndarray,
    poses: Mapping[int, Sequence[PrimitivePose]] | None = None,
) -> InstanceTable:
    """The instance records and draw groups of the scene's current transforms
    (``node_semantic``: the semantic id of every node, scene/semantics.py; ``poses``: the
    deformed nodes' primitives, whose bounds and handedness replace the rest pose's)."""
    # Every (mesh, primitive) as rows of flat arrays.
    prim_ranges = [r for ranges in geometry.ranges for r in ranges]
    per_mesh = np.array([len(r) for r in geometry.ranges], np.int64)
    mesh_start = np.concatenate([[0], np.cumsum(per_mesh)]).astype(np.int64)
    p_first = np.array([r.first_index for r in prim_ranges], np.int64)
    p_count = np.array([r.index_count for r in prim_ranges], np.int64)
    p_base = np.array([r.base_vertex for r in prim_ranges], np.int64)
    p_material = np.array(
        [default_material if r.material is None else r.material for r in prim_ranges], np.int64
    )
    p_lo = np.array([r.bounds_min for r in prim_ranges], np.float64).reshape(-1, 3)
    p_hi = np.array([r.bounds_max for r in prim_ranges], np.float64).reshape(-1, 3)
    m_double = np.array([m.double_sided for m in materials], bool)
    m_masked = np.array([m.alpha_mode == AlphaMode.MASK for m in materials], bool)
    m_blend = np.array([m.alpha_mode == AlphaMode.BLEND for m in materials], bool)
    m_transmissive = np.array([is_transmissive(m) for m in materials], bool)
    m_layered = np.array([is_layered(m) for m in materials], bool)

    # Instances: each mesh node expanded to its primitives, in walk order.
    positions = flat.meshes
    node_mesh = np.array([scene.nodes[int(flat.nodes[k])].mesh for k in positions], np.int64)
    prims = per_mesh[node_mesh] if len(node_mesh) else np.zeros(0, np.int64)
    owner = np.repeat(np.arange(len(positions)), prims)  # instance -> mesh-node row
    within = np.arange(len(owner)) - np.repeat(np.cumsum(prims) - prims, prims)
    prim = mesh_start[node_mesh[owner]] + within if len(owner) else np.zeros(0, np.int64)
    world = flat.worlds[positions[owner]] if len(owner) else np.zeros((0, 4, 4))
    n = len(owner)

    material = p_material[prim]
    first, base, lo, hi = p_first[prim], p_base[prim], p_lo[prim], p_hi[prim]
    mirrored = np.linalg.det(world[:, :3, :3]) < 0 if n else np.zeros(0, bool)
    nodes = flat.nodes[positions[owner]] if n else np.zeros(0, np.int64)
    # A deformed node draws its own copy of its mesh's vertices (geometry.py), so it is a
    # draw group of its own, bounded and mirrored as its current pose is.
    if geometry.deformed and n:
        rows_start = np.cumsum(prims) - prims
        mesh_nodes = flat.nodes[positions]
        for k in np.flatnonzero(np.isin(mesh_nodes, list(geometry.deformed))):
            node = int(mesh_nodes[k])
            copies = geometry.deformed[node]
            rows = slice(int(rows_start[k]), int(rows_start[k]) + len(copies))
            first[rows] = [r.first_index for r in copies]
            base[rows] = [r.base_vertex for r in copies]
            pose = (poses or {}).get(node)
            if pose is not None:
                lo[rows] = [q.bounds_min for q in pose]
                hi[rows] = [q.bounds_max for q in pose]
                mirrored[rows] ^= np.array([q.mirrors for q in pose], bool)
    double, masked, blend = m_double[material], m_masked[material], m_blend[material]
    # Node.casts_shadows and receives_shadows (docs/shadows.md) of each instance's node.
    casts = np.array([nd.casts_shadows for nd in scene.nodes], bool)[nodes]
    receives = np.array([nd.receives_shadows for nd in scene.nodes], bool)[nodes]
    flags = np.where(casts, CASTS_SHADOWS, 0).astype(np.uint32)
    flags |= np.where(receives, RECEIVES_SHADOWS, 0).astype(np.uint32)
    flags |= np.where(mirrored, MIRRORED, 0).astype(np.uint32)
    flags |= np.where(double, DOUBLE_SIDED, 0).astype(np.uint32)
    flags |= np.where(masked, MASKED, 0).astype(np.uint32)
    flags |= np.where(blend, BLEND, 0).astype(np.uint32)

    records = INSTANCE.zeros(n)
    model = world.transpose(0, 2, 1).astype(np.float32)  # column-major (write_matrix)
    records["model"] = model
    records["normal_matrix"] = normal_matrices(world).transpose(0, 2, 1)
    records["previous_model"] = model
    records["bounds_min"], records["bounds_max"] = world_bounds(world, lo, hi)
    records["material"] = material
    records["flags"] = flags
    records["first_index"] = first
    records["index_count"] = p_count[prim]
    records["base_vertex"] = base
    records["mesh"] = node_mesh[owner] if n else 0
    records["node"] = nodes
    records["primitive"] = within
    records["semantic"] = node_semantic[nodes]
    triangles = p_count[prim] // 3
    records["first_id"] = np.cumsum(triangles) - triangles

    columns = {
        "first_index": first,
        "index_count": p_count[prim],
        "base_vertex": base,
        "material": material,
        "double_sided": double,
        "mirrored": mirrored,
        "masked": masked,
        "blend": blend,
        "transmissive": m_transmissive[material],
        "casts_shadows": casts,
        "layered": m_layered[material],
    }
    groups = draw_groups(columns)
    records["group"] = groups.group_of
    return InstanceTable(records, columns, groups)


def draw_groups(columns: dict[str, np.ndarray]) -> DrawGroups:
    """Instances with equal ITEM_COLUMNS, as groups sorted by state, material and range."""
    n = len(columns["material"])
    keys = [columns[k].astype(np.int64) for k in ITEM_COLUMNS]
    # Most significant first: opaque before transparent, the state (as the CPU draw list always
    # sorted), the material, then the rest; np.lexsort takes its primary key last.
    priority = ("double_sided", "mirrored", "masked", "material", "blend", "transmissive",
                "first_index", "index_count", "base_vertex", "casts_shadows")  # fmt: skip
    transparent = columns["blend"] | columns["transmissive"]
    keys_last_first = [columns[k] for k in reversed(priority)]
    order = np.lexsort([*keys_last_first, transparent]) if n else np.zeros(0, np.int64)
    stacked = np.stack(keys, axis=1)[order] if n else np.zeros((0, len(keys)), np.int64)
    new = np.ones(n, bool)
    new[1:] = np.any(stacked[1:] != stacked[:-1], axis=1)
    first = np.flatnonzero(new)
    count = np.diff(np.append(first, n))
    group_of = np.zeros(n, np.uint32)
    group_of[order] = np.cumsum(new) - 1
    items = [_item(columns, int(order[f])) for f in first]
    buckets: list[Bucket] = []
    for g, item in enumerate(items):
        last = buckets[-1] if buckets else None
        if last is not None and (last.state, last.transparent) == (item.state, item.transparent):
            buckets[-1] = Bucket(
                last.state, last.first_group, last.group_count + 1, last.transparent
            )
        else:
            buckets.append(Bucket(item.state, g, 1, item.transparent))
    return DrawGroups(
        order=order.astype(np.uint32),
        first=first.astype(np.uint32),
        count=count.astype(np.uint32),
        first_index=columns["first_index"][order[first]].astype(np.uint32),
        index_count=columns["index_count"][order[first]].astype(np.uint32),
        base_vertex=columns["base_vertex"][order[first]].astype(np.uint32),
        items=items,
        buckets=buckets,
        group_of=group_of,
    )
