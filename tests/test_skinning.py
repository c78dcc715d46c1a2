"""GPU skinning and morph targets (render/scene_gpu/deform.py, shaders/deform.wgsl): the
deformed vertex store read back against the float64 references of tests/reference/skinning.py
(4 and 8 influences, morph targets with default, node and animated weights, mirrored and
non-uniformly scaled joints), renders of skinned meshes against the same meshes deformed on the
CPU and uploaded static, instance bounds that contain the deformed vertices, and meshes shared
by several deformed nodes, each posed on its own."""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from froxel.gpu.layouts import CONSTANTS, VERTEX_ATTRIBUTES, VERTEX_POSITION
from froxel.gpu.resources import read_buffer
from froxel.render.renderer import Renderer
from froxel.render.scene_gpu.instances import world_bounds
from froxel.scene.camera import look_at
from froxel.scene.gltf import load_gltf
from froxel.scene.types import Anisotropy, Camera, CameraView, Clearcoat, Mesh, Scene, Sheen
from tests.gltf_builder import GltfBuilder
from tests.reference import skinning as ref
from tests.test_techniques import psnr

pytestmark = pytest.mark.gpu

LENGTH = 4.0  # the ribbon spans x in [-2, 2], y in [-0.5, 0.5] (mesh space = bind-pose world)
JOINTS = 8  # a chain along the ribbon, joint k at x = -2 + k * LENGTH / (JOINTS - 1)
SPACING = LENGTH / (JOINTS - 1)
SIZE = (64, 48)
MIRRORED = CONSTANTS["INSTANCE_MIRRORED"]
# f32 on the GPU against float64: positions span ~8 units.
ATOL = 2e-5


def quat(axis: tuple[float, float, float], degrees: float) -> list[float]:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    h = math.radians(degrees) / 2
    return [*(a * math.sin(h)), math.cos(h)]


def ribbon(nx: int = 29, ny: int = 4) -> dict[str, np.ndarray]:
    """A strip facing +z, counter-clockwise seen from +z, with tangents along +x."""
    x, y = np.meshgrid(np.linspace(-2.0, 2.0, nx), np.linspace(-0.5, 0.5, ny))
    positions = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    cells = [
        (j * nx + i, j * nx + i + 1, (j + 1) * nx + i) for j in range(ny - 1) for i in range(nx - 1)
    ]
    indices = []
    for a, b, c in cells:
        indices += [(a, b, c + 1), (a, c + 1, c)]
    n = len(positions)
    return {
        "positions": positions.astype(np.float32),
        "normals": np.tile(np.float32([0, 0, 1]), (n, 1)),
        "tangents": np.tile(np.float32([1, 0, 0, 1]), (n, 1)),
        "uvs": np.stack([(x.ravel() + 2) / LENGTH * 3, (0.5 - y.ravel()) * 2], 1).astype(
            np.float32
        ),
        "indices": np.asarray(indices, np.uint32),
    }


def influences(positions: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, count) joints and weights: the ``count`` nearest chain joints, Gaussian falloff,
    weights summing to 1, heaviest first."""
    joint_x = -2.0 + SPACING * np.arange(JOINTS)
    w = np.exp(-(((positions[:, :1] - joint_x[None]) / 0.7) ** 2))
    order = np.argsort(-w, axis=1)[:, :count]
    weights = np.take_along_axis(w, order, axis=1)
    return order, weights / weights.sum(axis=1, keepdims=True)


def normal_map(b: GltfBuilder) -> int:
    """A bumpy tangent-space normal map (so tangents and their handedness show)."""
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 8), np.linspace(0, 2 * np.pi, 8))
    n = np.stack([0.5 * np.sin(u), 0.3 * np.cos(v), np.ones_like(u)], -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    pixels = np.concatenate([(n * 0.5 + 0.5) * 255, np.full((8, 8, 1), 255)], -1)
    return b.texture(pixels.round().astype(np.uint8))


@dataclass
class Rig:
    path: Path
    body: int  # the first skinned mesh node
    nodes: list[int]  # every mesh node


def chain_rig(
    tmp_path: Path,
    *,
    influence_count: int = 8,
    morph: bool = False,
    mirror: bool = False,
    skins: int = 1,
    unskinned_copy: bool = False,
) -> Rig:
    """The ribbon skinned to ``skins`` joint chains (each animated differently over 2 s: bends
    about a tilted axis, a non-uniform scale on the fourth joint, a moving root), each drawn by
    its own node; with ``morph`` two morph targets (POSITION, NORMAL, TANGENT) with default
    weights and weights animated on the first node; with ``mirror`` the roots' scale steps to
    (-1, 1.3, 0.8) at 0.5 s; ``unskinned_copy`` adds a node drawing the mesh without a skin.
    The mesh nodes carry transforms of their own, which skinning ignores."""
    b = GltfBuilder()
    r = ribbon()
    tex = normal_map(b)
    material = b.material(
        pbrMetallicRoughness={
            "baseColorFactor": [0.8, 0.6, 0.4, 1],
            "metallicFactor": 0.3,
            "roughnessFactor": 0.45,
        },
        normalTexture={"index": tex},
    )
    prim = b.primitive(
        r["positions"],
        normals=r["normals"],
        tangents=r["tangents"],
        texcoords=(r["uvs"],),
        indices=r["indices"],
        material=material,
    )
    joints, weights = influences(r["positions"], influence_count)
    for s in range(influence_count // 4):
        j, w = joints[:, 4 * s : 4 * s + 4], weights[:, 4 * s : 4 * s + 4]
        prim["attributes"][f"JOINTS_{s}"] = b.accessor(j, component_type=5123)
        if influence_count == 4:  # quantised weights, summing to exactly 255
            q = np.round(w * 255).astype(np.int64)
            q[:, 0] += 255 - q.sum(axis=1)
            prim["attributes"]["WEIGHTS_0"] = b.accessor(q, component_type=5121, normalized=True)
        else:
            prim["attributes"][f"WEIGHTS_{s}"] = b.accessor(w.astype(np.float32))
    mesh_item: dict = {"primitives": [prim]}
    if morph:
        x = r["positions"][:, 0]
        bulge = np.stack([0 * x, 0 * x, 0.5 * np.cos(np.pi * x / LENGTH)], 1)
        tilt = np.stack([0 * x, 0.3 * (x + 2) / LENGTH, 0.2 * np.sin(2 * x)], 1)
        prim["targets"] = [
            {
                "POSITION": b.accessor(d.astype(np.float32)),
                "NORMAL": b.accessor((0.6 * np.roll(d, 1, axis=1)).astype(np.float32)),
                "TANGENT": b.accessor((0.4 * d[:, ::-1]).astype(np.float32)),
            }
            for d in (bulge, tilt)
        ]
        mesh_item["weights"] = [0.5, 0.0]
    mesh = b.add("meshes", mesh_item)
    roots, nodes, channels = [], [], []
    for k in range(skins):
        chain = [b.node(translation=[SPACING, 0, 0]) for _ in range(JOINTS - 1)]
        for parent, child in itertools.pairwise(chain):
            b.doc["nodes"][parent]["children"] = [child]
        root = b.node(translation=[-2.0, 0.0, 0.0], children=[chain[0]])
        roots.append(root)
        joint_nodes = [root, *chain]
        ibm = np.stack([np.eye(4) for _ in range(JOINTS)])
        ibm[:, 0, 3] = 2.0 - SPACING * np.arange(JOINTS)
        skin = b.skin(joint_nodes, ibm)
        body = b.node(
            mesh=mesh, skin=skin, translation=[3.0, 2.0 * k, -1.0], rotation=quat((0, 1, 0), 30)
        )
        nodes.append(body)
        sign = 1.0 if k == 0 else -1.5
        for i, joint in enumerate(joint_nodes[1:], start=1):
            angles = [0.0, sign * 9.0 * i, -sign * 6.0 * i]
            axis = (0.3, 0.4 * (i % 2), 1.0)
            channels.append(
                (joint, "rotation", [0, 1, 2], [quat(axis, a) for a in angles], "LINEAR")
            )
        channels.append(
            (
                joint_nodes[3],
                "scale",
                [0, 1, 2],
                [[1, 1, 1], [1.4, 0.7, 1.2], [0.8, 1.3, 1.0]],
                "LINEAR",
            )
        )
        channels.append(
            (root, "translation", [0, 2], [[-2, 0, 0], [-2, 0.6 * sign, 0.3]], "LINEAR")
        )
        if mirror:
            channels.append((root, "scale", [0, 0.5], [[1, 1, 1], [-1, 1.3, 0.8]], "STEP"))
        if morph and k == 0:
            channels.append((body, "weights", [0, 2], [0.0, 1.0, 1.0, 0.5], "LINEAR"))
    if unskinned_copy:
        nodes.append(b.node(mesh=mesh, translation=[0.0, -2.0, 0.0]))
    b.scene(roots + nodes)
    b.animation(*channels)
    return Rig(b.write_gltf(tmp_path / "rig.gltf"), nodes[0], nodes)


def camera() -> CameraView:
    return CameraView(
        Camera(yfov=math.radians(50), znear=0.1),
        look_at(np.array([-2.0, 0.5, 7.0]), np.array([-2.0, 0.5, 0.0])),
    )


def renderer() -> Renderer:
    return Renderer(size=SIZE, env=None, default_light="on")


def store(r: Renderer, scene: Scene, node: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, normals and tangents of ``node``'s first primitive in the vertex store."""
    g = r.gpu_scene(scene)
    mesh = scene.nodes[node].mesh
    assert mesh is not None
    rng = g.geometry.ranges_of(node, mesh)[0]
    device = r.gpu.device
    span = slice(rng.base_vertex, rng.base_vertex + rng.vertex_count)
    pos = read_buffer(device, g.geometry.position_buffer, VERTEX_POSITION.dtype)[span]
    att = read_buffer(device, g.geometry.attribute_buffer, VERTEX_ATTRIBUTES.dtype)[span]
    return pos["position"], att["normal"], att["tangent"]


def expected(scene: Scene, node: int, weights: np.ndarray) -> tuple[np.ndarray, ...]:
    prim = scene.meshes[scene.nodes[node].mesh].primitives[0]  # type: ignore[index]
    p, n = ref.posed_primitive(scene, node, prim, weights)
    return p, n, ref.posed_tangents(scene, node, prim, weights)


def animated_weights(t: float) -> np.ndarray:
    """The first node's weights channel (0, 1) -> (1, 0.5) over 2 s, by the keyframe twin."""
    return ref.keyframe_value(
        np.array([0, 2.0]), np.array([[0, 1.0], [1, 0.5]]), "LINEAR", t, False
    )


def assert_store_matches(r: Renderer, scene: Scene, node: int, weights: np.ndarray) -> None:
    got = store(r, scene, node)
    for name, actual, want in zip(
        ("position", "normal", "tangent"), got, expected(scene, node, weights), strict=True
    ):
        np.testing.assert_allclose(actual, want, atol=ATOL, err_msg=f"node {node} {name}")


# --- the vertex store --------------------------------------------------------------------------
@pytest.mark.parametrize(("influence_count", "morph"), [(4, False), (8, True)])
def test_vertex_store_matches_the_reference(tmp_path, gpu, influence_count, morph):
    """Every pose change rewrites the node's copy: morph first, then the skin, for each time."""
    rig = chain_rig(tmp_path, influence_count=influence_count, morph=morph)
    scene = load_gltf(rig.path)
    prim = scene.meshes[0].primitives[0]
    assert len(prim.joints) == influence_count // 4
    r = renderer()
    for t in (0.0, 0.7, 1.6):
        scene.set_time(t)
        r.draw(scene, camera=camera())
        weights = animated_weights(t) if morph else np.zeros(0)
        assert_store_matches(r, scene, rig.body, weights)
    posed = store(r, scene, rig.body)[0]
    assert np.abs(posed - prim.positions).max() > 0.5  # the pose moved it far from its rest
    # Frames without a pose change deform nothing; a new pose deforms once.
    g = r.gpu_scene(scene)
    encoder = gpu.device.create_command_encoder()
    assert not g.deform(encoder)
    scene.set_time(0.3)
    g.update_transforms()
    assert g.deform(encoder) and not g.deform(encoder)


def test_morph_targets_default_node_and_animated_weights(tmp_path, gpu):
    """One morphed mesh (no skin) on three nodes: weights animated on the first, given by the
    second node, the mesh's defaults on the third; each copy follows its own."""
    b = GltfBuilder()
    r = ribbon(9, 2)
    prim = b.primitive(
        r["positions"], normals=r["normals"], tangents=r["tangents"], indices=r["indices"]
    )
    rng = np.random.default_rng(5)
    deltas = [
        rng.normal(scale=0.3, size=(len(r["positions"]), 3)).astype(np.float32) for _ in range(9)
    ]
    prim["targets"] = [
        {
            "POSITION": b.accessor(deltas[3 * k]),
            "NORMAL": b.accessor(deltas[3 * k + 1]),
            "TANGENT": b.accessor(deltas[3 * k + 2]),
        }
        for k in range(3)
    ]
    mesh = b.add("meshes", {"primitives": [prim], "weights": [0.2, 0.0, 0.7]})
    animated = b.node(mesh=mesh)
    given = b.node(mesh=mesh, weights=[1.0, -0.5, 0.25], translation=[0, 2, 0])
    default = b.node(mesh=mesh, translation=[0, -2, 0])
    b.scene([animated, given, default])
    values = np.array([[0, 0, 0], [1, 0.5, -1]], float)
    b.animation((animated, "weights", [0, 1], values.ravel(), "LINEAR"))
    scene = load_gltf(b.write_gltf(tmp_path / "morph.gltf"))
    scene.set_time(0.25)
    rend = renderer()
    rend.draw(scene)
    w_animated = ref.keyframe_value(np.array([0, 1.0]), values, "LINEAR", 0.25, False)
    for node, w in ((animated, w_animated), (given, [1.0, -0.5, 0.25]), (default, [0.2, 0.0, 0.7])):
        assert_store_matches(rend, scene, node, np.asarray(w))
    copies = [store(rend, scene, n)[0] for n in (animated, given, default)]
    assert min(np.abs(copies[i] - copies[j]).max() for i, j in ((0, 1), (0, 2), (1, 2))) > 0.1


def test_mirrored_and_non_uniformly_scaled_joints(tmp_path, gpu):
    """Normals follow the inverse transpose of the blended matrix (the matrix itself would tilt
    them visibly here), and a skin that mirrors flips the instance's handedness flag."""
    rig = chain_rig(tmp_path, mirror=True)
    scene = load_gltf(rig.path)
    r = renderer()
    scene.set_time(0.25)  # before the mirror's step
    r.draw(scene, camera=camera())
    g = r.gpu_scene(scene)
    assert not g.instances["flags"][0] & MIRRORED
    scene.set_time(1.3)
    r.draw(scene, camera=camera())
    assert_store_matches(r, scene, rig.body, np.zeros(0))
    assert g.instances["flags"][0] & MIRRORED
    assert any(d.state.mirrored for d in g.draws)
    # The mutant: normals carried by the matrix itself, not its inverse transpose.
    prim = scene.meshes[0].primitives[0]
    m = ref.skin_matrix(prim, ref.joint_matrices(scene, rig.body))
    naive = np.einsum("nij,nj->ni", m[:, :3, :3], prim.normals)
    naive /= np.linalg.norm(naive, axis=1, keepdims=True)
    assert np.abs(naive - store(r, scene, rig.body)[1]).max() > 0.05


# --- renders -------------------------------------------------------------------------------------
def cpu_deformed(scene: Scene, rig: Rig, weights: np.ndarray) -> Scene:
    """The posed scene with each skinned node's mesh replaced by the float64 reference's
    vertices as a static mesh (no skin, no targets). A mirroring skin reverses the triangles'
    winding and the tangents' handedness, which a static mesh must carry in its data."""
    static = copy.deepcopy(scene)
    static.animations = []
    for node in rig.nodes:
        if scene.nodes[node].skin is None:
            continue
        p, n, t = expected(scene, node, weights)
        prim = copy.deepcopy(scene.meshes[0].primitives[0])
        m = ref.skin_matrix(prim, ref.joint_matrices(scene, node))
        mirrored = np.linalg.det(m[0, :3, :3]) < 0
        tri = prim.indices.reshape(-1, 3)
        prim.indices = (tri[:, ::-1] if mirrored else tri).ravel().copy()
        t[:, 3] *= -1.0 if mirrored else 1.0
        prim.positions, prim.normals, prim.tangents = (a.astype(np.float32) for a in (p, n, t))
        prim.joints, prim.joint_weights, prim.targets = [], [], []
        static.meshes.append(Mesh([prim]))
        static.nodes[node].mesh = len(static.meshes) - 1
        static.nodes[node].skin = None
        static.nodes[node].weights = None
    static.version += 1
    return static


def with_layered_lobes(scene: Scene) -> None:
    """The rig's material with a clearcoat and anisotropy (both follow the deformed tangent
    frame) and a sheen: deferred techniques shade it in their layered forward pass."""
    m = scene.materials[0]
    m.clearcoat = Clearcoat(factor=0.8, roughness_factor=0.1)
    m.anisotropy = Anisotropy(strength=0.7, rotation=0.4)
    m.sheen = Sheen(color_factor=(0.3, 0.5, 0.9), roughness_factor=0.5)


@pytest.mark.parametrize(
    ("technique", "mirror", "t", "layered"),
    [
        ("forward", False, 1.4, False),
        ("deferred", False, 0.6, False),
        ("forward", True, 1.0, False),
        ("deferred", False, 0.6, True),
    ],
)
def test_render_equals_the_cpu_deformed_static_mesh(
    tmp_path, gpu, artifacts, technique, mirror, t, layered
):
    """PSNR >= 60 dB in linear HDR against the reference's vertices drawn as a static mesh;
    ``layered``: with material extensions, which must change the image."""
    rig = chain_rig(tmp_path, morph=not mirror, mirror=mirror)
    scene = load_gltf(rig.path)
    scene.set_time(t)
    if layered:
        base = Renderer(size=SIZE, env=None, default_light="on", technique=technique)
        plain = base.render(scene, camera=camera(), hdr=True).hdr
        with_layered_lobes(scene)
    r = Renderer(size=SIZE, env=None, default_light="on", technique=technique)
    skinned = r.render(scene, camera=camera(), hdr=True).hdr
    weights = np.zeros(0) if mirror else animated_weights(t)
    reference = r.render(cpu_deformed(scene, rig, weights), camera=camera(), hdr=True).hdr
    assert skinned is not None and reference is not None
    assert (reference.max(axis=-1) > 0).mean() > 0.05  # the ribbon is in view
    if layered:
        assert "layered" in r.graph(layered=True).passes
        assert plain is not None and psnr(plain, reference) < 40.0
    value = psnr(skinned, reference)
    if value < 60.0:
        from froxel.io import write_png

        peak = float(reference.max())
        for name, img in (("skinned", skinned), ("reference", reference)):
            write_png(artifacts / f"{name}.png", np.clip(img / peak * 255, 0, 255))
    assert value >= 60.0


@pytest.mark.parametrize("raster", ["hardware", "compute"])
def test_visibility_draws_each_deformed_copy_in_its_pose(tmp_path, gpu, raster):
    """Two skins posed differently on one mesh, and a node drawing that mesh unskinned: each
    skinned node is a draw group of its own (never one instanced draw of the shared mesh), so
    the visibility technique, its ids from hardware raster or the compute rasteriser behind
    occlusion culling of the posed bounds, equals the reference's vertices drawn as static
    meshes (PSNR >= 60 dB in linear HDR)."""
    rig = chain_rig(tmp_path, skins=2, unskinned_copy=True)
    scene = load_gltf(rig.path)
    scene.set_time(1.2)
    r = Renderer(
        size=SIZE,
        env=None,
        default_light="on",
        technique="visibility",
        raster=raster,
        culling="occlusion",
    )
    if r.raster_mode != raster:
        pytest.skip(f"this adapter ({r.gpu.name}) has no 64-bit atomics")
    skinned = r.render(scene, camera=camera(), hdr=True).hdr
    g = r.gpu_scene(scene)
    nodes = list(g.instances["node"])
    groups = {int(g.groups.group_of[nodes.index(n)]) for n in rig.nodes}
    assert len(groups) == len(rig.nodes)
    reference = r.render(cpu_deformed(scene, rig, np.zeros(0)), camera=camera(), hdr=True).hdr
    assert skinned is not None and reference is not None
    assert (reference.max(axis=-1) > 0).mean() > 0.05
    assert psnr(skinned, reference) >= 60.0


# --- bounds and sharing --------------------------------------------------------------------------
def test_instance_bounds_contain_the_deformed_vertices(tmp_path, gpu):
    """At several times: the posed vertices in world space lie inside the instance's bounds
    (which the rest pose's bounds would not cover), and those are at most 1.5 times the world
    box of the posed vertices' exact node-space box (bounds from each joint's influence box
    alone are 1.9 times it at 0.4 s on this densely weighted rig)."""
    rig = chain_rig(tmp_path, morph=True, mirror=True)
    scene = load_gltf(rig.path)
    r = renderer()
    for t in (0.0, 0.4, 1.1, 2.0):
        scene.set_time(t)
        r.draw(scene, camera=camera())
        g = r.gpu_scene(scene)
        rec = g.instances[list(g.instances["node"]).index(rig.body)]
        world = ref.world_matrices(scene)[rig.body]
        local = expected(scene, rig.body, animated_weights(t))[0]
        p = local @ world[:3, :3].T + world[:3, 3]
        lo, hi = rec["bounds_min"].astype(np.float64), rec["bounds_max"].astype(np.float64)
        eps = 1e-5 * (1 + np.abs(p).max())
        assert np.all(p >= lo - eps) and np.all(p <= hi + eps), t
        # Against the world box of the exact node-space box (what an instance's bounds can be
        # at best): conservative, yet not loose.
        tight_lo, tight_hi = world_bounds(world, local.min(axis=0), local.max(axis=0))
        assert np.all(hi - lo <= 1.5 * (tight_hi - tight_lo) + 0.2), (
            t,
            hi - lo,
            tight_hi - tight_lo,
        )
        assert g.bounds is not None and np.all(g.bounds[0] <= lo) and np.all(g.bounds[1] >= hi)
    rest = scene.meshes[0].primitives[0].positions
    rest_world = rest @ world[:3, :3].T + world[:3, 3]
    assert np.any(p > rest_world.max(axis=0) + 0.1) or np.any(p < rest_world.min(axis=0) - 0.1)


def test_a_mesh_shared_by_deformed_nodes_poses_each_independently(tmp_path, gpu):
    """Two skins animated differently on one mesh, and the same mesh on a node without a skin:
    each skinned node has its own copy in its own pose; the unskinned node keeps the shared
    rest pose."""
    rig = chain_rig(tmp_path, influence_count=4, skins=2, unskinned_copy=True)
    scene = load_gltf(rig.path)
    scene.set_time(1.2)
    r = renderer()
    r.draw(scene, camera=camera())
    first, second, unskinned = rig.nodes
    for node in (first, second):
        assert_store_matches(r, scene, node, np.zeros(0))
    assert np.abs(store(r, scene, first)[0] - store(r, scene, second)[0]).max() > 0.5
    g = r.gpu_scene(scene)
    bases = {g.geometry.ranges_of(n, 0)[0].base_vertex for n in rig.nodes}
    assert len(bases) == 3
    np.testing.assert_array_equal(
        store(r, scene, unskinned)[0], scene.meshes[0].primitives[0].positions
    )


def test_joints_outside_the_drawn_hierarchy(tmp_path, gpu):
    """A skin's joint that no scene root reaches still poses the mesh (by its parents' chain)."""
    b = GltfBuilder()
    r = ribbon(3, 2)
    prim = b.primitive(
        r["positions"], normals=r["normals"], tangents=r["tangents"], indices=r["indices"]
    )
    n = len(r["positions"])
    prim["attributes"]["JOINTS_0"] = b.accessor(np.zeros((n, 4)), component_type=5121)
    prim["attributes"]["WEIGHTS_0"] = b.accessor(np.tile(np.float32([1, 0, 0, 0]), (n, 1)))
    joint = b.node(translation=[0, 0.5, 0])
    b.node(translation=[1, 0, 0], children=[joint])  # the joint's parent, in no scene either
    body = b.node(mesh=b.mesh(prim), skin=b.skin([joint]))
    b.scene([body])
    scene = load_gltf(b.write_gltf(tmp_path / "outside.gltf"))
    rend = renderer()
    rend.draw(scene, camera=camera())
    np.testing.assert_allclose(store(rend, scene, body)[0], r["positions"] + [1, 0.5, 0], atol=1e-6)


def test_builtin_skinned(gpu):
    """builtin:skinned (the --animate benchmark's scene) deforms as the reference says: two
    tentacles of one shared mesh and the morphing blob; and it has the size its docstring
    claims."""
    from froxel.scene.builtin import load_builtin

    scene = load_builtin("skinned")
    scene.set_time(1.3)
    rend = Renderer(size=(32, 24), env=None)
    rend.draw(scene)
    g = rend.gpu_scene(scene)
    assert g.deformer is not None
    skinned = [j for j in g.deformer.jobs if j.skinned]
    assert sum(j.rest.prim.vertex_count for j in skinned) == 137_280
    assert sum(len(s.joints) for s in scene.skins) == 1024
    tentacles = [i for i, node in enumerate(scene.nodes) if node.skin is not None]
    for node in (tentacles[0], tentacles[37]):
        assert_store_matches(rend, scene, node, np.zeros(0))
    blob = next(i for i, node in enumerate(scene.nodes) if node.name == "blob")
    sampler = scene.animations[0].samplers[-1]
    weights = ref.keyframe_value(sampler.input, sampler.output, "LINEAR", 1.3, False)
    assert_store_matches(rend, scene, blob, weights)


def test_bench_animate_deforms_every_frame(gpu):
    """``froxel bench --animate`` on builtin:skinned times the deformation pass, which counts
    as geometry (not lighting)."""
    from froxel.app.bench import _lighting_culling, run_bench

    results, meta = run_bench(
        "builtin:skinned",
        ("forward",),
        (1,),
        size=(32, 24),
        frames=3,
        warmup=1,
        animate=True,
        progress=False,
    )
    (result,) = results
    assert result.frames == 3
    if meta["timing"] == "gpu timestamps":
        assert result.passes_ms["deform"].median > 0.0
    assert _lighting_culling({"deform": 1.0, "forward": 2.0}) == 2.0


def test_a_joint_beyond_the_skin_is_refused(gpu):
    """Scenes made in Python skip the loader's checks: a weighted joint index past the node's
    skin is a clear error, not a read past its joint matrices."""
    from froxel.scene.animation import Skin
    from froxel.scene.types import Node, Primitive

    r = ribbon(3, 2)
    n = len(r["positions"])
    prim = Primitive(r["positions"], r["indices"].ravel(), normals=r["normals"])
    prim.joints = [np.tile(np.uint16([2, 0, 0, 0]), (n, 1))]
    prim.joint_weights = [np.tile(np.float32([1, 0, 0, 0]), (n, 1))]
    scene = Scene(meshes=[Mesh([prim])], skins=[Skin([0, 1], np.stack([np.eye(4)] * 2))])
    scene.add_node(Node())
    scene.add_node(Node())
    scene.add_node(Node(mesh=0, skin=0))
    with pytest.raises(ValueError, match="node 2: its mesh uses joint 2 but its skin has 2"):
        renderer().draw(scene)


def test_a_skinned_node_scaled_to_nothing(tmp_path, gpu):
    """An animation that scales the skinned node to zero (a common way to hide a part) has no
    inverse to undo: the mesh collapses, as any mesh under a zero scale, and nothing fails."""
    b = GltfBuilder()
    r = ribbon(3, 2)
    prim = b.primitive(r["positions"], normals=r["normals"], indices=r["indices"])
    n = len(r["positions"])
    prim["attributes"]["JOINTS_0"] = b.accessor(np.zeros((n, 4)), component_type=5121)
    prim["attributes"]["WEIGHTS_0"] = b.accessor(np.tile(np.float32([1, 0, 0, 0]), (n, 1)))
    joint = b.node()
    body = b.node(mesh=b.mesh(prim), skin=b.skin([joint]))
    b.scene([joint, body])
    b.animation((body, "scale", [0, 1], [[1, 1, 1], [0, 0, 0]], "LINEAR"))
    scene = load_gltf(b.write_gltf(tmp_path / "vanish.gltf"))
    rend = renderer()
    scene.set_time(1.0)
    frame = rend.render(scene, camera=camera(), aovs=True)
    assert not frame.aovs["coverage"].any()
    np.testing.assert_array_equal(store(rend, scene, body)[0], 0.0)
    scene.set_time(0.5)  # and back: half the scale, which the node-relative matrices undo
    rend.draw(scene, camera=camera())
    np.testing.assert_allclose(store(rend, scene, body)[0], 2 * r["positions"], atol=1e-6)
