"""glTF animations, skins and morph targets on generated files: what the loader reads, what
Scene.set_time poses, against the float64 references of tests/reference/skinning.py and values
worked out by hand; and the hostile cases, each a one-line AssetError naming the place."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from froxel.errors import AssetError
from froxel.scene.animation import Interpolation, deformed_nodes, joint_matrices, morph_weights
from froxel.scene.gltf import load_gltf
from tests.gltf_builder import GltfBuilder
from tests.reference import skinning as ref

TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
UP = np.tile(np.array([0, 0, 1], np.float32), (3, 1))


def quat(axis: tuple[float, float, float], degrees: float) -> list[float]:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    h = math.radians(degrees) / 2
    return [*(a * math.sin(h)), math.cos(h)]


def _animated(tmp_path: Path, path: str, times, values, interpolation: str, **node):
    b = GltfBuilder()
    mesh = b.mesh(b.primitive(TRIANGLE, normals=UP))
    n = b.node(mesh=mesh, **node)
    b.scene([n])
    b.animation((n, path, times, values, interpolation))
    return load_gltf(b.write_gltf(tmp_path / "anim.gltf"))


TIMES = [0.5, 1.0, 2.5]
SAMPLE_TIMES = [0.0, 0.5, 0.7, 1.0, 1.2, 2.0, 2.5, 3.0]


@pytest.mark.parametrize("interpolation", ["STEP", "LINEAR"])
def test_translation_and_scale_step_linear(tmp_path, interpolation):
    values = np.array([[0, 0, 0], [1, 2, 3], [-1, 0.5, 4]], float)
    for path in ("translation", "scale"):
        scene = _animated(tmp_path, path, TIMES, values, interpolation)
        for t in SAMPLE_TIMES:
            scene.set_time(t)
            expected = ref.keyframe_value(np.array(TIMES), values, interpolation, t, False)
            got = scene.nodes[0].matrix
            actual = got[:3, 3] if path == "translation" else np.diag(got)[:3]
            np.testing.assert_allclose(actual, expected, atol=1e-6, err_msg=f"{path} t={t}")


def test_linear_translation_by_hand(tmp_path):
    scene = _animated(tmp_path, "translation", [0, 2], [[0, 0, 0], [4, 0, -2]], "LINEAR")
    scene.set_time(0.5)
    np.testing.assert_allclose(scene.nodes[0].matrix[:3, 3], [1, 0, -0.5], atol=1e-6)
    scene.set_time(-1.0)  # before the first key: its value
    np.testing.assert_allclose(scene.nodes[0].matrix[:3, 3], [0, 0, 0], atol=1e-6)
    scene.set_time(9.0)  # after the last
    np.testing.assert_allclose(scene.nodes[0].matrix[:3, 3], [4, 0, -2], atol=1e-6)


def test_rotation_slerp_takes_the_short_arc(tmp_path):
    """Keys 170 degrees apart about Y, the second written as -q: slerp goes the short way,
    so halfway is 85 degrees about Y (a linear blend of q0 and the written -q1 would not be)."""
    q0 = quat((0, 1, 0), 0)
    q1 = [-c for c in quat((0, 1, 0), 170)]
    scene = _animated(tmp_path, "rotation", [0, 1], [q0, q1], "LINEAR")
    for t in (0.25, 0.5, 0.9):
        scene.set_time(t)
        expected = ref.quat_matrix(quat((0, 1, 0), 170 * t))
        np.testing.assert_allclose(scene.nodes[0].matrix[:3, :3], expected, atol=1e-6)
        twin = ref.keyframe_value(np.array([0, 1.0]), np.array([q0, q1]), "LINEAR", t, True)
        np.testing.assert_allclose(scene.nodes[0].matrix[:3, :3], ref.quat_matrix(twin), atol=1e-6)


def test_cubic_spline_translation_and_normalized_rotation(tmp_path):
    rng = np.random.default_rng(3)
    values = rng.normal(size=(9, 3))
    scene = _animated(tmp_path, "translation", TIMES, values, "CUBICSPLINE")
    for t in SAMPLE_TIMES:
        scene.set_time(t)
        expected = ref.keyframe_value(np.array(TIMES), values, "CUBICSPLINE", t, False)
        np.testing.assert_allclose(scene.nodes[0].matrix[:3, 3], expected, atol=1e-5)
    # Rotation splines leave the unit sphere between keys: the result is normalised.
    rot = np.array([[0.3, 0, 0, 0], quat((1, 0, 0), 0), [0, 0.2, 0, 0]] * 2, float)
    rot[4] = quat((1, 0, 0), 120)
    scene = _animated(tmp_path, "rotation", [0, 1], rot, "CUBICSPLINE")
    scene.set_time(0.4)
    m = scene.nodes[0].matrix[:3, :3]
    np.testing.assert_allclose(m @ m.T, np.eye(3), atol=1e-6)
    twin = ref.keyframe_value(np.array([0, 1.0]), rot, "CUBICSPLINE", 0.4, True)
    np.testing.assert_allclose(m, ref.quat_matrix(twin), atol=1e-5)


def test_cubic_spline_hermite_endpoints_and_tangent(tmp_path):
    """By hand: value 0 -> 1 over 2 s with out-tangent 0 and in-tangent 0 is smoothstep:
    p(u) = 3u^2 - 2u^3; at t = 0.5 (u = 0.25) that is 0.15625."""
    values = [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [1, 0, 0], [0, 0, 0]]
    scene = _animated(tmp_path, "translation", [0, 2], values, "CUBICSPLINE")
    scene.set_time(0.5)
    assert scene.nodes[0].matrix[0, 3] == pytest.approx(0.15625, abs=1e-6)


def test_animated_node_keeps_its_other_trs_parts(tmp_path):
    scene = _animated(
        tmp_path,
        "rotation",
        [0, 1],
        [quat((0, 0, 1), 0), quat((0, 0, 1), 90)],
        "LINEAR",
        translation=[1, 2, 3],
        scale=[2, 2, 2],
    )
    scene.set_time(1.0)
    m = scene.nodes[0].matrix
    np.testing.assert_allclose(m[:3, 3], [1, 2, 3], atol=1e-6)
    np.testing.assert_allclose(m[:3, :3] @ [1, 0, 0], [0, 2, 0], atol=1e-6)
    version = scene.transforms_version
    scene.set_time(0.0)
    assert scene.transforms_version == version + 1


def test_set_time_checks_the_animation_index(tmp_path):
    scene = _animated(tmp_path, "translation", [0, 1], [[0, 0, 0], [1, 0, 0]], "STEP")
    assert scene.animations[0].duration == 1.0
    assert scene.animations[0].samplers[0].interpolation == Interpolation.STEP
    with pytest.raises(ValueError, match="1 animation"):
        scene.set_time(0.0, animation=1)


# --- morph targets ----------------------------------------------------------------------------
def _morph_builder(weights_anim: bool = True) -> GltfBuilder:
    b = GltfBuilder()
    prim = b.primitive(TRIANGLE, normals=UP)
    d_pos = [np.array([[0, 0, 1]] * 3, np.float32), np.array([[1, 0, 0], [0, 0, 0], [0, 1, 0]])]
    d_nrm = [np.array([[0, 0.5, 0]] * 3, np.float32), np.zeros((3, 3))]
    prim["targets"] = [
        {
            "POSITION": b.accessor(np.asarray(p, np.float32)),
            "NORMAL": b.accessor(np.asarray(n, np.float32)),
        }
        for p, n in zip(d_pos, d_nrm, strict=True)
    ]
    mesh = b.add("meshes", {"primitives": [prim], "weights": [0.25, 0.0]})
    n = b.node(mesh=mesh)
    b.scene([n])
    if weights_anim:
        b.animation((n, "weights", [0, 1], [0.0, 0.0, 1.0, 0.5], "LINEAR"))
    return b


def test_morph_targets_default_and_animated_weights(tmp_path):
    scene = load_gltf(_morph_builder().write_gltf(tmp_path / "m.gltf"))
    prim = scene.meshes[0].primitives[0]
    assert len(prim.targets) == 2
    np.testing.assert_array_equal(morph_weights(scene, 0), [0.25, 0.0])
    assert deformed_nodes(scene) == [0]
    scene.set_time(0.5)
    w = morph_weights(scene, 0)
    np.testing.assert_allclose(w, [0.5, 0.25], atol=1e-7)
    p, n = ref.posed_primitive(scene, 0, prim, w)
    # By hand: vertex 0 moves 0.5 z (target 0) + 0.25 x (target 1), vertex 1 only 0.5 z;
    # normals tilt to (0, 0.25, 1).
    np.testing.assert_allclose(p[0], [0.25, 0, 0.5], atol=1e-6)
    np.testing.assert_allclose(p[1], [1, 0, 0.5], atol=1e-6)
    np.testing.assert_allclose(n[0], np.array([0, 0.25, 1]) / math.hypot(0.25, 1), atol=1e-6)


def test_node_weights_override_mesh_weights(tmp_path):
    b = _morph_builder(weights_anim=False)
    b.doc["nodes"][0]["weights"] = [0.0, 1.0]
    scene = load_gltf(b.write_gltf(tmp_path / "m.gltf"))
    np.testing.assert_array_equal(morph_weights(scene, 0), [0.0, 1.0])


def test_flat_normals_keep_skin_and_targets(tmp_path):
    b = _morph_builder(weights_anim=False)
    del b.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"]
    for t in b.doc["meshes"][0]["primitives"][0]["targets"]:
        del t["NORMAL"]
    b.doc["meshes"][0]["primitives"][0]["indices"] = b.accessor(
        np.array([0, 1, 2], np.uint32), component_type=5125
    )
    prim = load_gltf(b.write_gltf(tmp_path / "m.gltf")).meshes[0].primitives[0]
    assert prim.targets[1].positions is not None
    np.testing.assert_allclose(prim.targets[1].positions[2], [0, 1, 0])


# --- skins ------------------------------------------------------------------------------------
def _skinned(tmp_path: Path, eight: bool = False):
    """A strip of 4 vertices along +x bound to joints 0 (root, at the origin) and 1 (at x=1),
    joint 1 rotated 90 degrees about z over one second."""
    b = GltfBuilder()
    positions = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0]], np.float32)
    prim = b.primitive(positions, normals=np.tile([0, 0, 1], (4, 1)), indices=[0, 1, 3, 1, 2, 3])
    joints = np.array([[0, 1, 0, 0], [0, 1, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0]])
    weights = np.array([[1, 0, 0, 0], [0.6, 0.4, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0]], float)
    if eight:  # the same influences spread over two sets: the last half of each in set 1
        w0, w1 = weights / 2, weights / 2
        prim["attributes"]["JOINTS_1"] = b.accessor(joints, component_type=5121)
        prim["attributes"]["WEIGHTS_1"] = b.accessor(w1.astype(np.float32))
        weights = w0
    prim["attributes"]["JOINTS_0"] = b.accessor(joints, component_type=5123)
    prim["attributes"]["WEIGHTS_0"] = (
        b.accessor((weights * 255).round().astype(np.uint8), component_type=5121, normalized=True)
        if not eight
        else b.accessor(weights.astype(np.float32))
    )
    mesh = b.mesh(prim)
    j1 = b.node(translation=[1, 0, 0])
    j0 = b.node(children=[j1])
    ibm = np.stack(
        [
            np.eye(4),
            np.linalg.inv(
                np.array([[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)
            ),
        ]
    )
    skin = b.skin([j0, j1], ibm)
    body = b.node(mesh=mesh, skin=skin, translation=[0, 0, 5])
    b.scene([j0, body])
    b.animation((j1, "rotation", [0, 1], [quat((0, 0, 1), 0), quat((0, 0, 1), 90)], "LINEAR"))
    return load_gltf(b.write_gltf(tmp_path / "skin.gltf")), body


@pytest.mark.parametrize("eight", [False, True])
def test_skinning_by_hand_and_against_the_reference(tmp_path, eight):
    scene, body = _skinned(tmp_path, eight)
    prim = scene.meshes[0].primitives[0]
    assert len(prim.joints) == (2 if eight else 1)
    assert prim.joints[0].dtype == np.uint16
    assert deformed_nodes(scene) == [body]
    # Bind pose: world(node) @ joint matrix = world(joint) @ inverse bind = identity.
    world = scene.nodes[body].matrix
    np.testing.assert_allclose(
        world @ joint_matrices(scene, body), np.tile(np.eye(4), (2, 1, 1)), atol=1e-6
    )
    scene.set_time(1.0)
    np.testing.assert_allclose(
        joint_matrices(scene, body), ref.joint_matrices(scene, body), atol=1e-6
    )
    p, n = ref.posed_primitive(scene, body, prim, np.zeros(0))
    # By hand, joint 1 turned 90 degrees about z at x = 1: (2, 0) -> (1, 1), (2, 1) -> (0, 1);
    # the mesh node sits 5 along z, which the joints' matrices relative to it undo.
    np.testing.assert_allclose(p[2], [1, 1, -5], atol=1e-6)
    np.testing.assert_allclose(p[3], [0, 1, -5], atol=1e-6)
    np.testing.assert_allclose(p[0], [0, 0, -5], atol=1e-6)
    # Vertex 1 sits on the joint: both influences leave it at (1, 0).
    np.testing.assert_allclose(p[1], [1, 0, -5], atol=1e-6)
    np.testing.assert_allclose(n, np.tile([0, 0, 1], (4, 1)), atol=1e-6)


def test_skin_without_inverse_bind_matrices_uses_identity(tmp_path):
    b = GltfBuilder()
    j = b.node()
    b.skin([j])
    b.scene([j])
    scene = load_gltf(b.write_gltf(tmp_path / "s.gltf"))
    np.testing.assert_array_equal(scene.skins[0].inverse_bind_matrices, np.eye(4)[None])


# --- hostile ----------------------------------------------------------------------------------
def _expect(tmp_path: Path, b: GltfBuilder, pattern: str) -> None:
    with pytest.raises(AssetError, match=pattern) as info:
        load_gltf(b.write_gltf(tmp_path / "bad.gltf"))
    assert "\n" not in str(info.value)
    assert "bad.gltf at /" in str(info.value)


def _anim_builder() -> GltfBuilder:
    b = GltfBuilder()
    n = b.node()
    b.scene([n])
    b.animation((n, "translation", [0, 1], [[0, 0, 0], [1, 0, 0]], "LINEAR"))
    return b


def test_hostile_keyframes(tmp_path):
    b = _anim_builder()
    b.doc["animations"][0]["samplers"][0]["input"] = b.accessor(np.array([1, 0], np.float32))
    _expect(tmp_path, b, "strictly increasing")
    b = _anim_builder()
    b.doc["animations"][0]["samplers"][0]["input"] = b.accessor(np.array([0, np.nan], np.float32))
    _expect(tmp_path, b, "finite")
    b = _anim_builder()
    b.doc["animations"][0]["samplers"][0]["output"] = b.accessor(np.zeros((3, 3), np.float32))
    _expect(tmp_path, b, "2 keyframes need 2")
    b = _anim_builder()
    b.doc["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE"
    _expect(tmp_path, b, "need 6")
    b = _anim_builder()
    b.doc["animations"][0]["samplers"][0]["interpolation"] = "SMOOTH"
    _expect(tmp_path, b, "not one of")
    b = _anim_builder()
    b.doc["animations"][0]["channels"].append(dict(b.doc["animations"][0]["channels"][0]))
    _expect(tmp_path, b, "animated twice")
    b = _anim_builder()
    b.doc["nodes"][0]["matrix"] = np.eye(4).ravel().tolist()
    _expect(tmp_path, b, "given by a matrix")
    b = _anim_builder()
    b.doc["animations"][0]["channels"][0]["target"]["node"] = 7
    _expect(tmp_path, b, "out of range")
    b = _anim_builder()
    b.doc["animations"][0]["channels"][0]["target"]["path"] = "weights"
    _expect(tmp_path, b, "no mesh")


def test_hostile_skins(tmp_path):
    for edit, pattern in (
        (lambda d: d["skins"][0].update(joints=[]), "at least one joint"),
        (lambda d: d["skins"][0].update(joints=[0, 0]), "twice"),
        (lambda d: d["skins"][0].update(joints=[0, 9]), "out of range"),
        (lambda d: d["nodes"][2].update(skin=4), "out of range"),
        (lambda d: d["skins"][0].update(joints=[0]), "has 1 joints"),
        (lambda d: d["meshes"][0]["primitives"][0]["attributes"].pop("WEIGHTS_0"), "without"),
    ):
        b = GltfBuilder()
        positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
        prim = b.primitive(positions)
        prim["attributes"]["JOINTS_0"] = b.accessor(
            np.array([[1, 0, 0, 0]] * 3), component_type=5121
        )
        prim["attributes"]["WEIGHTS_0"] = b.accessor(np.array([[1, 0, 0, 0]] * 3, np.float32))
        j0, j1 = b.node(), b.node()
        b.skin([j0, j1], np.tile(np.eye(4), (2, 1, 1)))
        body = b.node(mesh=b.mesh(prim), skin=0)
        b.scene([j0, j1, body])
        edit(b.doc)
        _expect(tmp_path, b, pattern)


def test_hostile_joint_and_weight_types(tmp_path):
    b = GltfBuilder()
    prim = b.primitive(TRIANGLE)
    prim["attributes"]["JOINTS_0"] = b.accessor(np.zeros((3, 4), np.float32))
    prim["attributes"]["WEIGHTS_0"] = b.accessor(np.array([[1, 0, 0, 0]] * 3, np.float32))
    b.scene([b.node(mesh=b.mesh(prim))])
    _expect(tmp_path, b, "JOINTS_0 must be")
    b = GltfBuilder()
    prim = b.primitive(TRIANGLE)
    prim["attributes"]["JOINTS_0"] = b.accessor(np.zeros((3, 4)), component_type=5121)
    prim["attributes"]["WEIGHTS_0"] = b.accessor(np.array([[-1, 0, 0, 0]] * 3, np.float32))
    b.scene([b.node(mesh=b.mesh(prim))])
    _expect(tmp_path, b, "negative")


def test_hostile_morph_targets(tmp_path):
    b = _morph_builder()
    b.doc["meshes"][0]["weights"] = [1.0]
    _expect(tmp_path, b, "expected 2 numbers")
    b = _morph_builder()
    b.doc["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = b.accessor(
        np.zeros((2, 3), np.float32)
    )
    _expect(tmp_path, b, "has 2 elements")
    b = _morph_builder()
    b.doc["meshes"][0]["primitives"][0]["targets"][0]["NORMAL"] = b.accessor(
        np.full((3, 3), np.inf, np.float32)
    )
    _expect(tmp_path, b, "NaN or infinite")
    b = _morph_builder()
    b.doc["meshes"][0]["primitives"].append(b.primitive(TRIANGLE))
    _expect(tmp_path, b, "same number of morph targets")
    b = _morph_builder()
    b.doc["animations"][0]["samplers"][0]["output"] = b.accessor(np.zeros(3, np.float32))
    _expect(tmp_path, b, "need 4")
