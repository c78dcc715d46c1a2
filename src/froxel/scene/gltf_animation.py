"""glTF skins, morph targets and animations, read and checked for froxel.scene.animation.

Every accessor is read through the loader's AccessorReader (bounds, limits, sparse) and checked
for what glTF 2.0 requires of it: component types (sec. 3.7.2.1, 3.7.3, 3.11), counts, keyframe
times finite and strictly increasing, joint indices inside their skin, one channel per node and
path, no animated node given by ``matrix``. Anything else is an AssetError naming the pointer.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from froxel.scene.animation import (
    Animation,
    AnimationSampler,
    Channel,
    Interpolation,
    Path,
    Skin,
    deformed_nodes,
)
from froxel.scene.types import MorphTarget, Primitive, Scene

if TYPE_CHECKING:
    from froxel.scene.gltf import AccessorReader, JsonNode
    from froxel.scene.limits import Limits

UNSIGNED_BYTE, UNSIGNED_SHORT, FLOAT = 5121, 5123, 5126
# Component types glTF allows for morph target displacements (with KHR_mesh_quantization:
# normalized or not, signed or not).
TARGET_TYPES = frozenset({5120, 5121, 5122, 5123, FLOAT})
MAX_INFLUENCE_SETS = 2  # JOINTS_0/1 and WEIGHTS_0/1: 8 influences

VertexAttribute = Callable[[str, Sequence[str]], "np.ndarray | None"]


def read_skin_sets(
    attributes: JsonNode, accessors: AccessorReader, read: VertexAttribute
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """JOINTS_n (uint16) and WEIGHTS_n (float32) sets, n < 2, in pairs."""
    joints: list[np.ndarray] = []
    weights: list[np.ndarray] = []
    for n in range(MAX_INFLUENCE_SETS):
        j_name, w_name = f"JOINTS_{n}", f"WEIGHTS_{n}"
        has_j, has_w = attributes.has(j_name), attributes.has(w_name)
        if not (has_j or has_w):
            break
        if has_j != has_w:
            missing = w_name if has_j else j_name
            raise attributes.error(f"{j_name if has_j else w_name} comes without {missing}")
        index = attributes.index(j_name, len(accessors.accessors), "accessors")
        assert index is not None
        j_info = accessors.info(index, ("VEC4",))
        if j_info.component_type not in (UNSIGNED_BYTE, UNSIGNED_SHORT) or j_info.normalized:
            raise attributes.error(
                f"{j_name} must be unnormalized UNSIGNED_BYTE or UNSIGNED_SHORT", j_name
            )
        w_index = attributes.index(w_name, len(accessors.accessors), "accessors")
        assert w_index is not None
        w_info = accessors.info(w_index, ("VEC4",))
        if not (w_info.component_type == FLOAT or w_info.normalized):
            raise attributes.error(
                f"{w_name} must be FLOAT or normalized UNSIGNED_BYTE/UNSIGNED_SHORT", w_name
            )
        j, w = read(j_name, ("VEC4",)), read(w_name, ("VEC4",))
        assert j is not None and w is not None
        if not np.all(np.isfinite(w)) or np.any(w < 0.0):
            raise attributes.error(f"{w_name} has negative, NaN or infinite weights", w_name)
        joints.append(j.astype(np.uint16))
        weights.append(w.astype(np.float32))
    if attributes.has(f"JOINTS_{MAX_INFLUENCE_SETS}"):
        attributes.warn(
            f"more than {4 * MAX_INFLUENCE_SETS} joint influences; JOINTS_2 and above ignored",
            once="joints2",
        )
    return joints, weights


def read_targets(
    primitive: JsonNode, accessors: AccessorReader, vertex_count: int
) -> list[MorphTarget]:
    """The primitive's morph targets: POSITION, NORMAL, TANGENT displacements (VEC3)."""
    limit = primitive.ctx.limits.max_array_items
    out = []
    for target in primitive.objects("targets", max_items=limit):
        arrays: dict[str, np.ndarray] = {}
        for name in ("POSITION", "NORMAL", "TANGENT"):
            index = target.index(name, len(accessors.accessors), "accessors")
            if index is None:
                continue
            info = accessors.info(index, ("VEC3",))
            if info.component_type not in TARGET_TYPES:
                raise target.error(f"morph target {name} has an unsigned-int type", name)
            if info.count != vertex_count:
                raise target.error(
                    f"morph target {name} has {info.count} elements but POSITION has "
                    f"{vertex_count}",
                    name,
                )
            values = accessors.floats(index, ("VEC3",))
            if not np.all(np.isfinite(values)):
                raise target.error(f"morph target {name} has NaN or infinite values", name)
            arrays[name] = values
        out.append(MorphTarget(arrays.get("POSITION"), arrays.get("NORMAL"), arrays.get("TANGENT")))
    return out


def check_mesh_targets(mesh: JsonNode, primitives: list[Primitive]) -> np.ndarray | None:
    """glTF 3.7.2.2: every primitive of a mesh has the same number of targets, and ``weights``
    (the default weights) has one entry per target."""
    counts = {len(p.targets) for p in primitives}
    if len(counts) > 1:
        raise mesh.error("the primitives of a mesh must have the same number of morph targets")
    targets = counts.pop() if counts else 0
    if not mesh.has("weights"):
        return None
    weights = np.array(mesh.numbers("weights", targets, ()), dtype=np.float64)
    return weights


def read_node_weights(node: JsonNode, targets: int) -> np.ndarray | None:
    if not node.has("weights"):
        return None
    return np.array(node.numbers("weights", targets, ()), dtype=np.float64)


def read_skins(root: JsonNode, accessors: AccessorReader, node_count: int) -> list[Skin]:
    limits = root.ctx.limits
    skins = []
    for skin in root.objects("skins", max_items=limits.max_array_items):
        joints = skin.indices("joints", node_count, "nodes")
        if not joints:
            raise skin.error("a skin needs at least one joint", "joints")
        if len(set(joints)) != len(joints):
            raise skin.error("a joint is listed twice", "joints")
        matrices = np.tile(np.eye(4), (len(joints), 1, 1))
        index = skin.index("inverseBindMatrices", len(accessors.accessors), "accessors")
        if index is not None:
            info = accessors.info(index, ("MAT4",))
            if info.component_type != FLOAT:
                raise skin.error("inverseBindMatrices must be FLOAT", "inverseBindMatrices")
            if info.count < len(joints):
                raise skin.error(
                    f"inverseBindMatrices has {info.count} matrices for {len(joints)} joints",
                    "inverseBindMatrices",
                )
            raw = accessors.floats(index, ("MAT4",))[: len(joints)].astype(np.float64)
            if not np.all(np.isfinite(raw)):
                raise skin.error("inverseBindMatrices has NaN or infinite values")
            matrices = raw.reshape(-1, 4, 4).transpose(0, 2, 1)  # column-major in the file
        skins.append(
            Skin(
                joints=joints,
                inverse_bind_matrices=matrices,
                skeleton=skin.index("skeleton", node_count, "nodes"),
                name=skin.string("name", ""),
            )
        )
    return skins


def check_skinned_nodes(nodes: list[JsonNode], scene: Scene) -> None:
    """Joint indices of every skinned mesh lie inside the node's skin."""
    # Nodes past the file's are instances (EXT_mesh_gpu_instancing) of a node checked here.
    for node_json, node in zip(nodes, scene.nodes[: len(nodes)], strict=True):
        if node.skin is None or node.mesh is None:
            continue
        joints = len(scene.skins[node.skin].joints)
        for prim in scene.meshes[node.mesh].primitives:
            for j, w in zip(prim.joints, prim.joint_weights, strict=True):
                used = j[w > 0.0]
                if used.size and int(used.max()) >= joints:
                    raise node_json.error(
                        f"its mesh uses joint {int(used.max())} but skin {node.skin} has "
                        f"{joints} joints",
                        "skin",
                    )


def check_deformed_copies(nodes: list[JsonNode], scene: Scene, limits: Limits) -> None:
    """Each skinned or morphed node draws its own copy of its mesh's vertices (the GPU deforms
    them: render/scene_gpu/geometry.py), so the copies count towards max_total_vertices: one
    mesh on many such nodes cannot multiply what the file makes froxel allocate."""
    limit = limits.max_total_vertices
    total = sum(p.vertex_count for m in scene.meshes for p in m.primitives)
    # Nodes past the file's are instances (EXT_mesh_gpu_instancing) of a file node.
    owner = {c: i for i in range(len(nodes)) for c in scene.nodes[i].children}
    for n in deformed_nodes(scene):
        mesh = scene.nodes[n].mesh
        assert mesh is not None
        total += sum(p.vertex_count for p in scene.meshes[mesh].primitives)
        if total > limit:
            source = nodes[n] if n < len(nodes) else nodes[owner[n]]
            raise source.error(
                f"its skinned or morphed copy of mesh {mesh} takes the scene's vertices past "
                f"Limits.max_total_vertices = {limit}",
                "mesh",
            )


def read_animations(
    root: JsonNode, accessors: AccessorReader, nodes: list[JsonNode], scene: Scene
) -> list[Animation]:
    limit = root.ctx.limits.max_array_items
    return [
        _animation(a, accessors, nodes, scene) for a in root.objects("animations", max_items=limit)
    ]


def _animation(
    anim: JsonNode, accessors: AccessorReader, nodes: list[JsonNode], scene: Scene
) -> Animation:
    limit = anim.ctx.limits.max_array_items
    sampler_nodes = anim.objects("samplers", max_items=limit, required=True)
    channel_nodes = anim.objects("channels", max_items=limit, required=True)
    out = Animation(name=anim.string("name", ""))
    raw: list[tuple[np.ndarray, int, JsonNode, Interpolation]] = []
    for s in sampler_nodes:
        interpolation = Interpolation(
            s.choice("interpolation", [i.value for i in Interpolation], "LINEAR")
        )
        times = _times(s, accessors, interpolation)
        raw.append((times, _output_index(s, accessors), s, interpolation))
    seen: set[tuple[int, str]] = set()
    used_samplers: dict[int, Path] = {}
    for c in channel_nodes:
        sampler = c.index("sampler", len(sampler_nodes), "samplers", required=True)
        assert sampler is not None
        target = c.child("target", required=True)
        assert target is not None
        path = Path(target.choice("path", [p.value for p in Path]))
        node = target.index("node", len(scene.nodes), "nodes")
        if node is None:  # animates something else (e.g. KHR_animation_pointer)
            target.warn("channel without a target node ignored", once="channel-no-node")
            continue
        if (node, path) in seen:
            raise target.error(f"node {node} {path.value} is animated twice in one animation")
        seen.add((node, path))
        if nodes[node].has("matrix"):
            raise target.error(f"node {node} is animated but given by a matrix (glTF 3.11)")
        if path == Path.WEIGHTS and scene.nodes[node].mesh is None:
            raise target.error(f"node {node} has no mesh whose morph weights to animate")
        used_samplers[sampler] = path
        out.channels.append(Channel(sampler, node, path))
    for k, (times, output, s, interpolation) in enumerate(raw):
        used = used_samplers.get(k)
        if used is None:  # no channel uses it: nothing to check its values against
            values = np.zeros((times.size, 0))
        else:
            components = _components(used, scene, out.channels, k)
            values = _output(s, accessors, output, times, interpolation, used, components)
        out.samplers.append(AnimationSampler(times, values, interpolation))
    return out


def _times(s: JsonNode, accessors: AccessorReader, interpolation: Interpolation) -> np.ndarray:
    index = s.index("input", len(accessors.accessors), "accessors", required=True)
    assert index is not None
    info = accessors.info(index, ("SCALAR",))
    if info.component_type != FLOAT:
        raise s.error("sampler input (keyframe times) must be FLOAT", "input")
    times = accessors.floats(index, ("SCALAR",)).reshape(-1).astype(np.float64)
    if not np.all(np.isfinite(times)) or times[0] < 0.0:
        raise s.error("keyframe times must be finite and non-negative", "input")
    if times.size > 1 and not np.all(np.diff(times) > 0.0):
        raise s.error("keyframe times must be strictly increasing", "input")
    if interpolation == Interpolation.CUBICSPLINE and times.size < 2:
        raise s.error("CUBICSPLINE needs at least two keyframes", "input")
    return times


def _output_index(s: JsonNode, accessors: AccessorReader) -> int:
    index = s.index("output", len(accessors.accessors), "accessors", required=True)
    assert index is not None
    return index


def _components(path: Path, scene: Scene, channels: list[Channel], sampler: int) -> int:
    if path == Path.WEIGHTS:
        node = next(c.node for c in channels if c.sampler == sampler)
        mesh = scene.meshes[scene.nodes[node].mesh]  # type: ignore[index]
        return max((len(p.targets) for p in mesh.primitives), default=0)
    return 4 if path == Path.ROTATION else 3


def _output(
    s: JsonNode,
    accessors: AccessorReader,
    index: int,
    times: np.ndarray,
    interpolation: Interpolation,
    path: Path,
    components: int,
) -> np.ndarray:
    kind = {Path.TRANSLATION: "VEC3", Path.SCALE: "VEC3", Path.ROTATION: "VEC4"}.get(path, "SCALAR")
    info = accessors.info(index, (kind,))
    if path in (Path.TRANSLATION, Path.SCALE) and info.component_type != FLOAT:
        raise s.error(f"{path.value} output must be FLOAT", "output")
    exact = info.component_type == FLOAT or info.normalized
    if path in (Path.ROTATION, Path.WEIGHTS) and not exact:
        raise s.error(f"{path.value} output must be FLOAT or normalized integers", "output")
    per_key = (3 if interpolation == Interpolation.CUBICSPLINE else 1) * (
        components if path == Path.WEIGHTS else 1
    )
    if path == Path.WEIGHTS and components == 0:
        raise s.error("animates morph weights of a mesh without targets", "output")
    if info.count != times.size * per_key:
        raise s.error(
            f"output has {info.count} elements; {times.size} keyframes need {times.size * per_key}",
            "output",
        )
    values = accessors.floats(index, (kind,)).astype(np.float64)
    if not np.all(np.isfinite(values)):
        raise s.error("output has NaN or infinite values", "output")
    width = components if path == Path.WEIGHTS else values.shape[1]
    return values.reshape(-1, width)
