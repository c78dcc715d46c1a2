"""Float64 references for ray tracing: brute-force closest hits over every triangle (Moller &
Trumbore 1997), and the SAH cost of a BVH with a binned-SAH CPU build to compare against."""

from __future__ import annotations

import numpy as np

from froxel.scene.types import Scene


def world_triangles(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3, 3) world-space corners of every drawn triangle, and (T, 2) (instance, triangle)
    ids in the GPU instance table's order (node x primitive)."""
    corners, ids = [], []
    instance = 0
    for inst in scene.mesh_instances():
        mesh = scene.meshes[scene.nodes[inst.node].mesh]  # type: ignore[index]
        for prim in mesh.primitives:
            p = prim.positions.astype(np.float64) @ inst.world[:3, :3].T + inst.world[:3, 3]
            tri = prim.indices.reshape(-1, 3)
            corners.append(p[tri])
            ids.append(np.stack([np.full(len(tri), instance), np.arange(len(tri))], 1))
            instance += 1
    return np.concatenate(corners), np.concatenate(ids)


def closest_hits(
    origins: np.ndarray, directions: np.ndarray, triangles: np.ndarray, chunk: int = 256
) -> tuple[np.ndarray, np.ndarray]:
    """Distance (inf: miss) and index of the closest triangle along every ray, both sides."""
    n = len(origins)
    best_t = np.full(n, np.inf)
    best_i = np.full(n, -1)
    p0, e1, e2 = (
        triangles[:, 0],
        triangles[:, 1] - triangles[:, 0],
        triangles[:, 2] - triangles[:, 0],
    )
    for start in range(0, n, chunk):
        o = origins[start : start + chunk, None, :]
        d = directions[start : start + chunk, None, :]
        p = np.cross(d, e2[None])
        det = np.sum(e1[None] * p, -1)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = o - p0[None]
            u = np.sum(s * p, -1) * inv
            q = np.cross(s, e1[None])
            v = np.sum(d * q, -1) * inv
            t = np.sum(e2[None] * q, -1) * inv
        ok = (np.abs(det) > 1e-14) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9)
        t = np.where(ok, t, np.inf)
        i = np.argmin(t, axis=1)
        best_t[start : start + chunk] = t[np.arange(len(i)), i]
        best_i[start : start + chunk] = np.where(np.isfinite(best_t[start : start + chunk]), i, -1)
    return best_t, best_i


# --- BVH quality -------------------------------------------------------------------------------

C_NODE, C_TRIANGLE = 1.0, 1.0  # traversal step and triangle test costs of the SAH


def surface_area(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    e = np.maximum(hi - lo, 0.0)
    return 2.0 * (e[..., 0] * e[..., 1] + e[..., 1] * e[..., 2] + e[..., 2] * e[..., 0])


def sah_cost_of_nodes(nodes: np.ndarray, root: int, leaf_flag: int) -> float:
    """MacDonald & Booth 1990 SAH cost of a binary BVH of one-triangle leaves stored as the
    GPU's BvhNode records (both children's boxes in the parent), relative to the root box."""
    total = 0.0
    stack = [root]
    root_lo = np.minimum(nodes[root]["lo_a"], nodes[root]["lo_b"])
    root_hi = np.maximum(nodes[root]["hi_a"], nodes[root]["hi_b"])
    root_area = float(surface_area(root_lo.astype(np.float64), root_hi.astype(np.float64)))
    total += C_NODE  # the root's box test
    while stack:
        n = nodes[stack.pop()]
        for child, lo, hi in (
            (n["child_a"], n["lo_a"], n["hi_a"]),
            (n["child_b"], n["lo_b"], n["hi_b"]),
        ):
            if child == 0xFFFFFFFF:
                continue
            area = float(surface_area(lo.astype(np.float64), hi.astype(np.float64))) / root_area
            if child & leaf_flag:
                total += C_TRIANGLE * area
            else:
                total += C_NODE * area
                stack.append(int(child))
    return total


def sah_build_cost(lo: np.ndarray, hi: np.ndarray, bins: int = 16) -> float:
    """SAH cost (same normalisation) of a top-down binned-SAH build (Wald 2007, "On fast
    Construction of SAH-based Bounding Volume Hierarchies") over boxes lo, hi (N, 3), with
    one primitive per leaf like the LBVH."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    root_area = float(surface_area(lo.min(0), hi.max(0)))
    total = C_NODE
    stack = [np.arange(len(lo))]
    while stack:
        idx = stack.pop()
        if len(idx) == 1:
            continue
        c = (lo[idx] + hi[idx]) * 0.5
        cmin, cmax = c.min(0), c.max(0)
        best = (np.inf, None)
        for axis in range(3):
            extent = cmax[axis] - cmin[axis]
            if extent <= 0:
                continue
            b = np.minimum(((c[:, axis] - cmin[axis]) / extent * bins).astype(int), bins - 1)
            for split in range(1, bins):
                left = b < split
                nl = int(left.sum())
                if nl == 0 or nl == len(idx):
                    continue
                al = surface_area(lo[idx][left].min(0), hi[idx][left].max(0))
                ar = surface_area(lo[idx][~left].min(0), hi[idx][~left].max(0))
                cost = al * nl + ar * (len(idx) - nl)
                if cost < best[0]:
                    best = (cost, left)
        left = best[1]
        if left is None:  # coincident centroids: halve the list
            left = np.arange(len(idx)) < len(idx) // 2
        for part in (idx[left], idx[~left]):
            area = float(surface_area(lo[part].min(0), hi[part].max(0))) / root_area
            total += (C_TRIANGLE if len(part) == 1 else C_NODE) * area
            stack.append(part)
    return total
