"""An independent float64 ray cast of a scene's triangles, for shadow tests: is the segment from
a surface point to a light blocked?

It reads the scene's own data (nodes, meshes, materials, flags), not froxel's GPU upload, and
follows the raster's rules for shadow casters: a single-sided triangle blocks light only when
its front face (glTF's counter-clockwise side, mirrored transforms flip it) faces the light, a
double-sided one always, and nodes with ``casts_shadows`` False never.
"""

from __future__ import annotations

import numpy as np

from froxel.scene.types import LightType, Scene
from tests.reference.lights import PunctualLight


def scene_triangles(scene: Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T, 3, 3) world-space triangles of every casting node, the (T, 3) outward normals of
    their front faces (unnormalised) and (T,) double-sided flags."""
    tris, fronts, double = [], [], []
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
            tris.append(t)
            fronts.append(-n if mirrored else n)
            double.append(np.full(len(t), bool(material and material.double_sided)))
    if not tris:
        return np.zeros((0, 3, 3)), np.zeros((0, 3)), np.zeros(0, bool)
    return np.concatenate(tris), np.concatenate(fronts), np.concatenate(double)


def segments_blocked(
    origins: np.ndarray,
    directions: np.ndarray,
    lengths: np.ndarray,
    triangles: tuple[np.ndarray, np.ndarray, np.ndarray],
    chunk: int = 4096,
) -> np.ndarray:
    """Whether each ray origin + t direction, 0 < t < length, meets a triangle that blocks it
    (Moller and Trumbore 1997, "Fast, Minimum Storage Ray/Triangle Intersection")."""
    tri, front, double = triangles
    out = np.zeros(len(origins), bool)
    if not len(tri):
        return out
    v0, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    for start in range(0, len(origins), chunk):
        o = origins[start : start + chunk, None, :]
        d = directions[start : start + chunk, None, :]
        pvec = np.cross(d, e2)
        det = np.sum(e1 * pvec, axis=-1)
        ok = np.abs(det) > 1e-14
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        tvec = o - v0
        u = np.sum(tvec * pvec, axis=-1) * inv
        qvec = np.cross(tvec, e1)
        v = np.sum(d * qvec, axis=-1) * inv
        t = np.sum(e2 * qvec, axis=-1) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        hit &= t < lengths[start : start + chunk, None]
        # The light (along d) must see the triangle's front, unless it is double-sided.
        faces_light = np.sum(front * d, axis=-1) > 0
        hit &= faces_light | double
        out[start : start + chunk] = hit.any(axis=1)
    return out


def shadowed(
    P: np.ndarray,
    N: np.ndarray,
    light: PunctualLight,
    triangles: tuple[np.ndarray, np.ndarray, np.ndarray],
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
        directions = to_light / lengths[:, None]
    return segments_blocked(origins, directions, lengths, triangles).reshape(shape)
