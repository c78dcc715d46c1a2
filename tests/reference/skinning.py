"""Float64 references for glTF animation, skinning and morphing, written from the glTF 2.0
specification independently of froxel.scene.animation (a GPU skinning pass is to be tested
against ``posed_primitive``).

- Keyframes (glTF 2.0 sec. 3.11, Appendix C): ``keyframe_value``. Rotations are interpolated
  here as q0 (q0^-1 q1)^u with the quaternion exponential and logarithm (after flipping q1 to
  q0's hemisphere), an algebraically different route to the slerp the specification writes.
- World matrices: ``world_matrices`` walks parent links, not the loader's children lists.
- Skinning (sec. 3.7.3): ``skin_matrix`` = sum_i w_i J_i with J_i = inverse(world(mesh node))
  world(joint_i) inverse_bind_i; positions by it, normals by its inverse transpose.
- Morphing (sec. 3.7.2.2): ``morph`` adds the weighted displacements; normals renormalised.
- Tangents (``posed_tangents``): morphed by their TANGENT displacements, then carried by the
  skin matrix like any surface direction, renormalised; the handedness stays the rest pose's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from froxel.scene.types import Primitive, Scene


# --- quaternions (x, y, z, w) ------------------------------------------------------------
def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def quat_conj(q: np.ndarray) -> np.ndarray:
    return np.array([-q[0], -q[1], -q[2], q[3]])


def quat_pow(q: np.ndarray, u: float) -> np.ndarray:
    """q^u of a unit quaternion, exp(u log q)."""
    v = q[:3]
    s = float(np.linalg.norm(v))
    if s < 1e-15:
        return np.array([0.0, 0.0, 0.0, 1.0])
    angle = math.atan2(s, float(q[3]))  # half the rotation angle
    axis = v / s
    return np.concatenate([axis * math.sin(u * angle), [math.cos(u * angle)]])


def quat_matrix(q: Sequence[float]) -> np.ndarray:
    """Rotation matrix from the rotated basis vectors (q e_i q*), normalising q first."""
    q = np.asarray(q, np.float64)
    q = q / np.linalg.norm(q)
    cols = []
    for e in np.eye(3):
        p = quat_mul(quat_mul(q, np.array([*e, 0.0])), quat_conj(q))
        cols.append(p[:3])
    return np.stack(cols, axis=1)


def trs_matrix(t: Sequence[float], r: Sequence[float], s: Sequence[float]) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = quat_matrix(r) @ np.diag(np.asarray(s, np.float64))
    m[:3, 3] = t
    return m


# --- keyframes ---------------------------------------------------------------------------
def keyframe_value(
    times: np.ndarray, values: np.ndarray, interpolation: str, t: float, rotation: bool
) -> np.ndarray:
    """The animated value at ``t``; ``values`` (K, C), or (3K, C) for CUBICSPLINE."""
    times = np.asarray(times, np.float64)
    values = np.asarray(values, np.float64)
    k_count = len(times)
    if interpolation == "CUBICSPLINE":
        a, v, b = values[0::3], values[1::3], values[2::3]
    else:
        v = values
    if t <= times[0]:
        out = v[0]
    elif t >= times[-1]:
        out = v[k_count - 1]
    else:
        k = max(i for i in range(k_count) if times[i] <= t)
        td = times[k + 1] - times[k]
        u = (t - times[k]) / td
        if interpolation == "STEP":
            out = v[k]
        elif interpolation == "LINEAR" and rotation:
            q0 = v[k] / np.linalg.norm(v[k])
            q1 = v[k + 1] / np.linalg.norm(v[k + 1])
            if np.dot(q0, q1) < 0:
                q1 = -q1
            return quat_mul(q0, quat_pow(quat_mul(quat_conj(q0), q1), u))
        elif interpolation == "LINEAR":
            out = v[k] + u * (v[k + 1] - v[k])
        else:  # Hermite basis, glTF Appendix C
            h00 = 2 * u**3 - 3 * u**2 + 1
            h10 = u**3 - 2 * u**2 + u
            h01 = -2 * u**3 + 3 * u**2
            h11 = u**3 - u**2
            out = h00 * v[k] + h10 * td * b[k] + h01 * v[k + 1] + h11 * td * a[k + 1]
    out = np.array(out, np.float64)
    return out / np.linalg.norm(out) if rotation else out


# --- hierarchy and skinning -------------------------------------------------------------------
def world_matrices(scene: Scene) -> dict[int, np.ndarray]:
    """World matrix of every node, from parent links and local matrices."""
    parent = {c: p for p, n in enumerate(scene.nodes) for c in n.children}
    out: dict[int, np.ndarray] = {}
    for i in range(len(scene.nodes)):
        m, j = np.eye(4), i
        while True:
            m = np.asarray(scene.nodes[j].matrix, np.float64) @ m
            if j not in parent:
                break
            j = parent[j]
        out[i] = m
    return out


def joint_matrices(scene: Scene, node: int) -> np.ndarray:
    worlds = world_matrices(scene)
    skin = scene.skins[scene.nodes[node].skin]  # type: ignore[index]
    inv_node = np.linalg.inv(worlds[node])
    return np.stack(
        [inv_node @ worlds[j] @ skin.inverse_bind_matrices[k] for k, j in enumerate(skin.joints)]
    )


def skin_matrix(prim: Primitive, joints: np.ndarray) -> np.ndarray:
    """(N, 4, 4) per-vertex sum of weighted joint matrices over every JOINTS_n/WEIGHTS_n set."""
    out = np.zeros((prim.vertex_count, 4, 4))
    for j, w in zip(prim.joints, prim.joint_weights, strict=True):
        for c in range(4):
            out += w[:, c, None, None].astype(np.float64) * joints[j[:, c].astype(np.int64)]
    return out


def morph(
    base: np.ndarray | None, deltas: Sequence[np.ndarray | None], weights: np.ndarray
) -> np.ndarray | None:
    if base is None:
        return None
    out = np.asarray(base, np.float64)[:, :3].copy()
    for d, w in zip(deltas, weights, strict=False):
        if d is not None:
            out += float(w) * np.asarray(d, np.float64)
    return out


def posed_primitive(
    scene: Scene, node: int, prim: Primitive, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Positions and unit normals of ``prim`` drawn by ``node``, in the node's space (its world
    matrix applies after): morph targets with ``weights`` first, then the skin if any."""
    p = morph(prim.positions, [t.positions for t in prim.targets], weights)
    n = morph(prim.normals, [t.normals for t in prim.targets], weights)
    assert p is not None and n is not None
    if scene.nodes[node].skin is not None and prim.joints:
        m = skin_matrix(prim, joint_matrices(scene, node))
        p = np.einsum("nij,nj->ni", m[:, :3, :3], p) + m[:, :3, 3]
        n = np.einsum("nji,nj->ni", np.linalg.inv(m[:, :3, :3]), n)
    return p, n / np.linalg.norm(n, axis=1, keepdims=True)


def posed_tangents(scene: Scene, node: int, prim: Primitive, weights: np.ndarray) -> np.ndarray:
    """(N, 4) tangents of ``prim`` drawn by ``node``, in the node's space, as posed_primitive
    poses its positions."""
    assert prim.tangents is not None
    t = morph(prim.tangents, [tg.tangents for tg in prim.targets], weights)
    assert t is not None
    if scene.nodes[node].skin is not None and prim.joints:
        m = skin_matrix(prim, joint_matrices(scene, node))
        t = np.einsum("nij,nj->ni", m[:, :3, :3], t)
    t = t / np.linalg.norm(t, axis=1, keepdims=True)
    return np.concatenate([t, np.asarray(prim.tangents, np.float64)[:, 3:]], axis=1)
