"""An independent float64 ray cast of a scene's triangles, for shadow tests: is the segment from
a surface point to a light blocked?

It reads the scene's own data (nodes, meshes, materials, flags), not froxel's GPU upload, and
follows the raster's rules for shadow casters: a single-sided triangle blocks light only when
its front face (glTF's counter-clockwise side, mirrored transforms flip it) faces the light, a
double-sided one always, and nodes with ``casts_shadows`` False never.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from froxel.scene.types import LightType, Scene
from tests.reference.lights import PunctualLight


@dataclass(frozen=True)
class Caster:
    """The world-space triangles of one casting primitive, with their bounds."""

    triangles: np.ndarray  # (T, 3, 3)
    fronts: np.ndarray  # (T, 3) outward normals of the front faces (unnormalised)
    double_sided: bool
    lo: np.ndarray
    hi: np.ndarray


def scene_casters(scene: Scene) -> list[Caster]:
    """Every primitive of every node that casts shadows, in world space."""
    casters = []
    for inst in scene.mesh_instances():
        node = scene.nodes[inst.node]
        if not node.casts_shadows:
            continue
        world = np.asarray(inst.world, np.float64)
        mirrored = np.linalg.det(world[:3, :3]) < 0
        for prim in scene.meshes[node.mesh].primitives:  # type: ignore[index]
            p = prim.positions.astype(np.float64) @ world[:3, :3].T + world[:3, 3]
            t = p[prim.indices.reshape(-1, 3)]
            n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
            material = scene.materials[prim.material] if prim.material is not None else None
            double = bool(material and material.double_sided)
            casters.append(Caster(t, -n if mirrored else n, double, p.min(axis=0), p.max(axis=0)))
    return casters


def _ray_box(o: np.ndarray, d: np.ndarray, length: np.ndarray, c: Caster) -> np.ndarray:
    """Slab test: which rays meet the caster's bounds within their length."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d
        t0, t1 = (c.lo - o) * inv, (c.hi - o) * inv
    near = np.nanmax(np.minimum(t0, t1), axis=1)
    far = np.nanmin(np.maximum(t0, t1), axis=1)
    return (near <= far) & (far > 0) & (near < length)


def segments_blocked(
    origins: np.ndarray,
    directions: np.ndarray,
    lengths: np.ndarray,
    casters: list[Caster],
    chunk: int = 2048,
) -> np.ndarray:
    """Whether each ray origin + t direction, 0 < t < length, meets a triangle that blocks it
    (Moller and Trumbore 1997, "Fast, Minimum Storage Ray/Triangle Intersection")."""
    out = np.zeros(len(origins), bool)
    for c in casters:
        rays = np.flatnonzero(~out & _ray_box(origins, directions, lengths, c))
        v0 = c.triangles[:, 0]
        e1 = c.triangles[:, 1] - v0
        e2 = c.triangles[:, 2] - v0
        for start in range(0, len(rays), chunk):
            r = rays[start : start + chunk]
            o, d = origins[r, None, :], directions[r, None, :]
            pvec = np.cross(d, e2)
            det = np.sum(e1 * pvec, axis=-1)
            ok = np.abs(det) > 1e-14
            inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
            tvec = o - v0
            u = np.sum(tvec * pvec, axis=-1) * inv
            qvec = np.cross(tvec, e1)
            v = np.sum(d * qvec, axis=-1) * inv
            t = np.sum(e2 * qvec, axis=-1) * inv
            hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & (t < lengths[r, None])
            if not c.double_sided:
                # The light (along d) must see the triangle's front.
                hit &= np.sum(c.fronts * d, axis=-1) > 0
            out[r] |= hit.any(axis=1)
    return out


def shadowed(
    P: np.ndarray,
    N: np.ndarray,
    light: PunctualLight,
    casters: list[Caster],
    offset: float = 1e-4,
) -> np.ndarray:
    """Whether the light is blocked between surface points P (..., 3) and the light, starting
    ``offset`` along the normals N off the surface."""
    shape = P.shape[:-1]
    P = P.reshape(-1, 3).astype(np.float64)
    N = N.reshape(-1, 3).astype(np.float64)
    origins = P + N * offset
    if light.kind == LightType.DIRECTIONAL:
        directions = np.broadcast_to(-light.direction, origins.shape)
        lengths = np.full(len(origins), np.inf)
    else:
        to_light = light.position - origins
        lengths = np.linalg.norm(to_light, axis=1)
        directions = to_light / np.maximum(lengths, 1e-30)[:, None]
    return segments_blocked(origins, directions, lengths, casters).reshape(shape)
