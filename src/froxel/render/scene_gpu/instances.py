"""The instance table: one record per drawn primitive (node x primitive) with its transforms,
the previous frame's transform, world bounds, material and place in the geometry stores; and
the draw list raster passes walk."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from froxel.gpu.layouts import CONSTANTS, INSTANCE, write_matrix
from froxel.render.scene_gpu.deform import PrimitivePose
from froxel.render.scene_gpu.geometry import GeometryStore
from froxel.render.scene_gpu.materials import is_transmissive
from froxel.scene.transforms import normal_matrix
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
    casts_shadows: bool = True  # drawn into shadow maps (Node.casts_shadows)

    @property
    def transparent(self) -> bool:
        """Drawn by the transparent pass, after every opaque surface (docs/transparency.md)."""
        return self.blend or self.transmissive


def world_bounds(world: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, ...]:
    """The world AABB of an object-space box (Arvo 1990, "Transforming axis-aligned bounding
    boxes")."""
    center = (lo + hi) / 2.0
    half = (hi - lo) / 2.0
    c = world[:3, :3] @ center + world[:3, 3]
    e = np.abs(world[:3, :3]) @ half
    return c - e, c + e


def build_instances(
    scene: Scene,
    geometry: GeometryStore,
    materials: list[Material],
    default_material: int,
    semantic: np.ndarray,
    poses: Mapping[int, Sequence[PrimitivePose]] | None = None,
) -> tuple[np.ndarray, list[DrawItem]]:
    """The instance records and draw items of the scene's current transforms (``semantic``:
    the semantic id of each instance, in instance order; ``poses``: the deformed nodes'
    primitives, whose bounds and handedness replace the rest pose's); draws are sorted by
    pipeline state, then material."""
    records: list[np.ndarray] = []
    draws: list[DrawItem] = []
    for inst in scene.mesh_instances():
        node = scene.nodes[inst.node]
        mesh_index = node.mesh
        assert mesh_index is not None
        shadow_flags = (CASTS_SHADOWS if node.casts_shadows else 0) | (
            RECEIVES_SHADOWS if node.receives_shadows else 0
        )
        node_mirrored = bool(np.linalg.det(inst.world[:3, :3]) < 0)
        model = write_matrix(inst.world)
        normals = write_matrix(normal_matrix(inst.world))
        deformed = (poses or {}).get(inst.node)
        for p, r in enumerate(geometry.ranges_of(inst.node, mesh_index)):
            lo, hi, mirrored = r.bounds_min, r.bounds_max, node_mirrored
            if deformed is not None:
                pose = deformed[p]
                lo, hi, mirrored = pose.bounds_min, pose.bounds_max, mirrored != pose.mirrors
            material = default_material if r.material is None else r.material
            m = materials[material]
            flags = shadow_flags
            flags |= MIRRORED if mirrored else 0
            flags |= DOUBLE_SIDED if m.double_sided else 0
            flags |= MASKED if m.alpha_mode == AlphaMode.MASK else 0
            flags |= BLEND if m.alpha_mode == AlphaMode.BLEND else 0
            rec = INSTANCE.zeros()
            rec["model"] = model
            rec["normal_matrix"] = normals
            rec["previous_model"] = model
            rec["bounds_min"], rec["bounds_max"] = world_bounds(inst.world, lo, hi)
            rec["material"] = material
            rec["flags"] = flags
            rec["first_index"] = r.first_index
            rec["index_count"] = r.index_count
            rec["base_vertex"] = r.base_vertex
            rec["mesh"] = mesh_index
            rec["node"] = inst.node
            rec["primitive"] = p
            rec["semantic"] = semantic[len(records)]
            records.append(rec)
            state = MaterialState(m.double_sided, mirrored, m.alpha_mode == AlphaMode.MASK)
            draws.append(
                DrawItem(
                    r.first_index,
                    r.index_count,
                    r.base_vertex,
                    len(records) - 1,
                    material,
                    state,
                    m.alpha_mode == AlphaMode.BLEND,
                    is_transmissive(m),
                    node.casts_shadows,
                )
            )
    data = np.stack(records) if records else INSTANCE.zeros(0)
    draws.sort(key=lambda d: (d.state.double_sided, d.state.mirrored, d.state.masked, d.material))
    return data, draws
