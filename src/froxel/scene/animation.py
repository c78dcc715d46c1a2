"""glTF 2.0 animations and skins as pure data, and their evaluation at a time (no GPU).

An :class:`Animation` holds samplers (keyframe times and values) and channels (which node's
translation, rotation, scale or morph weights a sampler drives). :func:`apply_animation` poses a
scene at a time: it rebuilds the matrices of the animated nodes from their TRS and sets morph
weights; ``Scene.set_time`` calls it. Interpolation follows glTF 2.0 sec. 3.11 and Appendix C:
STEP holds a key's value, LINEAR interpolates linearly (rotations by spherical linear
interpolation along the shorter arc), CUBICSPLINE evaluates the Hermite spline of in-tangent,
value and out-tangent triples; rotations are normalised after interpolation. Before the first
key the first value holds, after the last key the last.

:func:`joint_matrices` gives the matrices a skinning pass needs: for joint j of the skin of a
mesh node, ``inverse(world(mesh node)) @ world(joint j) @ inverse_bind_matrix[j]`` (glTF 3.7.3),
so that skinned vertices stay in the mesh node's space and the node's world matrix applies after.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from froxel.scene.transforms import trs
from froxel.scene.types import TRS, Scene


class Interpolation(StrEnum):
    STEP = "STEP"
    LINEAR = "LINEAR"
    CUBICSPLINE = "CUBICSPLINE"


class Path(StrEnum):
    TRANSLATION = "translation"
    ROTATION = "rotation"
    SCALE = "scale"
    WEIGHTS = "weights"


@dataclass
class AnimationSampler:
    """Keyframes: ``input`` (K,) strictly increasing seconds; ``output`` (K, C) values, or
    (3K, C) in-tangent / value / out-tangent triples for CUBICSPLINE (C = 3 for translation and
    scale, 4 for rotation, the target count for weights)."""

    input: np.ndarray
    output: np.ndarray
    interpolation: Interpolation = Interpolation.LINEAR


@dataclass
class Channel:
    sampler: int
    node: int
    path: Path


@dataclass
class Animation:
    samplers: list[AnimationSampler] = field(default_factory=list)
    channels: list[Channel] = field(default_factory=list)
    name: str = ""

    @property
    def duration(self) -> float:
        """The last keyframe time over all samplers (0 for an empty animation)."""
        return max((float(s.input[-1]) for s in self.samplers), default=0.0)

    def apply(self, scene: Scene, t: float) -> None:
        """Pose ``scene`` at time ``t`` (see apply_animation)."""
        apply_animation(scene, self, t)


@dataclass
class Skin:
    """Joints (node indices) and their inverse bind matrices (J, 4, 4), row-major."""

    joints: list[int]
    inverse_bind_matrices: np.ndarray
    skeleton: int | None = None
    name: str = ""


def _normalized(q: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(q))
    return q / n if n > 1e-30 else np.array([0.0, 0.0, 0.0, 1.0])


def slerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """glTF 2.0 Appendix C: spherical linear interpolation of unit quaternions along the shorter
    arc; nearly equal quaternions fall back to a normalised linear interpolation."""
    d = float(np.dot(a, b))
    sign = -1.0 if d < 0.0 else 1.0
    d = abs(d)
    if d > 1.0 - 1e-9:
        return _normalized((1.0 - t) * a + t * sign * b)
    angle = math.acos(min(d, 1.0))
    s = math.sin(angle)
    return (math.sin(angle * (1.0 - t)) * a + sign * math.sin(angle * t) * b) / s


def sample(sampler: AnimationSampler, t: float, path: Path) -> np.ndarray:
    """The sampler's value at time ``t`` (float64, C components)."""
    times = sampler.input
    cubic = sampler.interpolation == Interpolation.CUBICSPLINE
    values = sampler.output.astype(np.float64)
    if cubic:
        values = values.reshape(len(times), 3, -1)  # in-tangent, value, out-tangent per key

    def value(k: int) -> np.ndarray:
        return values[k, 1] if cubic else values[k]

    if t <= times[0] or len(times) == 1:
        out = value(0)
    elif t >= times[-1]:
        out = value(len(times) - 1)
    else:
        k = int(np.searchsorted(times, t, side="right")) - 1
        t0, t1 = float(times[k]), float(times[k + 1])
        dt = t1 - t0
        u = (t - t0) / dt
        if sampler.interpolation == Interpolation.STEP:
            out = value(k)
        elif sampler.interpolation == Interpolation.LINEAR:
            if path == Path.ROTATION:
                return slerp(_normalized(value(k)), _normalized(value(k + 1)), u)
            out = (1.0 - u) * value(k) + u * value(k + 1)
        else:  # glTF Appendix C, cubic Hermite spline with tangents scaled by the key interval
            u2, u3 = u * u, u * u * u
            out = (
                (2 * u3 - 3 * u2 + 1) * values[k, 1]
                + dt * (u3 - 2 * u2 + u) * values[k, 2]
                + (-2 * u3 + 3 * u2) * values[k + 1, 1]
                + dt * (u3 - u2) * values[k + 1, 0]
            )
    return _normalized(out) if path == Path.ROTATION else np.array(out, dtype=np.float64)


def apply_animation(scene: Scene, animation: Animation, t: float) -> None:
    """Set the animated nodes' TRS (and matrices) and morph weights to their values at ``t``."""
    for channel in animation.channels:
        node = scene.nodes[channel.node]
        v = sample(animation.samplers[channel.sampler], t, channel.path)
        if channel.path == Path.WEIGHTS:
            node.weights = v
            continue
        base = node.trs or TRS()
        if channel.path == Path.TRANSLATION:
            base = TRS((v[0], v[1], v[2]), base.rotation, base.scale)
        elif channel.path == Path.ROTATION:
            base = TRS(base.translation, (v[0], v[1], v[2], v[3]), base.scale)
        else:
            base = TRS(base.translation, base.rotation, (v[0], v[1], v[2]))
        node.trs = base
        node.matrix = trs(base.translation, base.rotation, base.scale)


def world_matrices(scene: Scene) -> dict[int, np.ndarray]:
    """World matrix of every node: those reached from the scene's roots, and the others (a
    skin's joints may lie outside the drawn hierarchy) from their parents' chain."""
    worlds = {inst.node: inst.world for inst in scene.walk()}
    if len(worlds) < len(scene.nodes):
        parent = {c: p for p, node in enumerate(scene.nodes) for c in node.children}
        for start in range(len(scene.nodes)):
            chain = []
            i: int | None = start
            while i is not None and i not in worlds:
                chain.append(i)
                i = parent.get(i)
            world = np.eye(4) if i is None else worlds[i]
            for j in reversed(chain):
                world = world @ scene.nodes[j].matrix
                worlds[j] = world
    return worlds


def joint_matrices(
    scene: Scene, node: int, worlds: dict[int, np.ndarray] | None = None
) -> np.ndarray:
    """(J, 4, 4) skinning matrices of the skin of ``node`` (glTF 3.7.3), relative to the node:
    ``inverse(world(node)) @ world(joint) @ inverse_bind_matrix``."""
    skin_index = scene.nodes[node].skin
    if skin_index is None:
        raise ValueError(f"node {node} has no skin")
    skin = scene.skins[skin_index]
    worlds = world_matrices(scene) if worlds is None else worlds
    to_node = np.linalg.inv(worlds[node])
    joints = np.stack([worlds[j] for j in skin.joints])
    return np.asarray(to_node @ joints @ skin.inverse_bind_matrices)


def morph_weights(scene: Scene, node: int) -> np.ndarray:
    """The morph weights in force for ``node``'s mesh: the node's, else the mesh's, else 0."""
    mesh_index = scene.nodes[node].mesh
    if mesh_index is None:
        return np.zeros(0)
    mesh = scene.meshes[mesh_index]
    targets = max((len(p.targets) for p in mesh.primitives), default=0)
    for weights in (scene.nodes[node].weights, mesh.weights):
        if weights is not None:
            return np.asarray(weights, np.float64)
    return np.zeros(targets)


def deformed_nodes(scene: Scene) -> list[int]:
    """Mesh nodes whose vertices are deformed (on the GPU: render/scene_gpu/deform.py): skinned
    ones, and those whose mesh has morph targets."""
    out = []
    for inst in scene.mesh_instances():
        node = scene.nodes[inst.node]
        mesh = scene.meshes[node.mesh]  # type: ignore[index]
        has_targets = any(p.targets for p in mesh.primitives)
        if (node.skin is not None and any(p.joints for p in mesh.primitives)) or has_targets:
            out.append(inst.node)
    return out
