"""Exact id outputs (instance, mesh, material, semantic; scene/semantics.py numbering) against
an independent ray cast of the same scene at the pixel centres (Embree through trimesh), the
same in every technique; the camera-relative AOVs (ray distance, camera-space normals); and
pyrender's SEG flag in the drop-in."""

from __future__ import annotations

import math

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")
embree = pytest.importorskip("trimesh.ray.ray_pyembree")

from froxel.render.renderer import Renderer  # noqa: E402
from froxel.render.view import View  # noqa: E402
from froxel.scene.camera import look_at  # noqa: E402
from froxel.scene.semantics import instance_table, label_nodes  # noqa: E402
from froxel.scene.types import Camera, CameraView, Material, Mesh, Node, Primitive, Scene  # noqa: E402

W, H = 96, 72


def _primitive(mesh) -> Primitive:
    return Primitive(
        positions=np.asarray(mesh.vertices, np.float32),
        indices=np.asarray(mesh.faces, np.uint32).ravel(),
        normals=np.asarray(mesh.vertex_normals, np.float32),
    )


def id_scene() -> tuple[Scene, list]:
    """Spheres, boxes and a cylinder (one mesh with two primitives, one mesh drawn twice), some
    partly hidden behind others; returns the scene and, per instance id - 1, the world mesh."""
    scene = Scene(name="ids")
    for c in ((0.8, 0.2, 0.2), (0.2, 0.8, 0.2), (0.2, 0.2, 0.8)):
        scene.materials.append(Material(base_color_factor=(*c, 1.0), metallic_factor=0.0))
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.5)
    box = trimesh.creation.box(extents=(0.7, 0.5, 0.6))
    cylinder = trimesh.creation.cylinder(radius=0.25, height=1.0, sections=40)
    p_sphere, p_box, p_cyl = _primitive(sphere), _primitive(box), _primitive(cylinder)
    p_sphere.material, p_box.material, p_cyl.material = 0, 1, 2
    scene.meshes += [Mesh([p_sphere]), Mesh([p_box, p_cyl]), Mesh([_primitive(sphere)])]
    placements = [
        (0, (-0.9, 0.0, 0.0), "ball"),
        (1, (0.7, -0.1, 0.2), "crate"),
        (0, (0.2, 0.3, -1.4), "ball"),  # the sphere mesh again, behind
        (2, (-0.2, -0.6, 0.9), None),  # default material, no class
    ]
    for mesh, t, _ in placements:
        m = np.eye(4)
        m[:3, 3] = t
        scene.add_node(Node(matrix=m, mesh=mesh))
    label_nodes(scene, {i: c for i, (_, _, c) in enumerate(placements) if c is not None})
    world = []
    for inst in scene.mesh_instances():
        mesh = scene.meshes[scene.nodes[inst.node].mesh]
        for prim in mesh.primitives:
            tm = trimesh.Trimesh(prim.positions, prim.indices.reshape(-1, 3), process=False)
            world.append(tm.apply_transform(inst.world))
    return scene, world


CAMERA = CameraView(Camera(yfov=math.radians(55.0), znear=0.1), look_at([0.3, 0.8, 3.2], [0, 0, 0]))


def ray_cast_ids(world: list, camera: CameraView) -> np.ndarray:
    """Instance id (1-based, 0 = none) of the first surface along each pixel-centre ray."""
    view = View.from_camera(camera, (W, H))
    inv_view_proj = np.linalg.inv(view.proj @ view.view_matrix)
    ys, xs = np.mgrid[0:H, 0:W]
    ndc = np.stack([(xs + 0.5) / W * 2 - 1, 1 - (ys + 0.5) / H * 2], -1).reshape(-1, 2)

    def unproject(z: float) -> np.ndarray:
        p = np.concatenate([ndc, np.full((len(ndc), 1), z), np.ones((len(ndc), 1))], 1)
        q = p @ inv_view_proj.T
        return q[:, :3] / q[:, 3:]

    origins = unproject(1.0)
    dirs = unproject(0.5) - origins
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    combined = trimesh.util.concatenate(world)
    owner = np.concatenate([np.full(len(m.faces), k + 1) for k, m in enumerate(world)])
    tri, ray, _ = embree.RayMeshIntersector(combined).intersects_id(
        origins, dirs, multiple_hits=False, return_locations=True
    )
    ids = np.zeros(W * H, np.uint32)
    ids[ray] = owner[tri]
    return ids.reshape(H, W)


def silhouette(ids: np.ndarray) -> np.ndarray:
    """Pixels next to a change of id (where a pixel-centre ray and raster coverage may
    disagree by the edge rules)."""
    p = np.pad(ids, 1, mode="edge")
    near = [p[1 + dy : H + 1 + dy, 1 + dx : W + 1 + dx] for dy in (-1, 0, 1) for dx in (-1, 0, 1)]
    return np.any([n != ids for n in near], axis=0)


@pytest.fixture(scope="module")
def scene_and_reference():
    scene, world = id_scene()
    return scene, ray_cast_ids(world, CAMERA)


# The visibility technique draws its AOVs from culled, instanced draw lists (the sphere mesh
# placed twice is one instanced draw).
@pytest.mark.parametrize("technique", ["forward", "deferred", "clustered", "visibility"])
def test_instance_ids_match_an_independent_ray_cast(gpu, scene_and_reference, technique) -> None:
    scene, reference = scene_and_reference
    frame = Renderer(size=(W, H), technique=technique, env=None, gpu=gpu).render(
        scene, camera=CAMERA, aovs=True
    )
    ids = frame.aovs["instance_id"]
    assert ids.dtype == np.uint32 and ids.shape == (H, W)
    assert set(np.unique(reference)) == {0, 1, 2, 3, 4, 5}  # every instance is seen
    away = ~silhouette(reference)
    np.testing.assert_array_equal(ids[away], reference[away])
    assert np.mean(ids != reference) < 0.02  # only edge pixels may differ
    # The other ids follow from the instance (scene/semantics.py), background 0 everywhere.
    rows = instance_table(scene)
    for name in ("mesh_id", "material_id", "semantic_id"):
        lookup = np.concatenate([[0], rows[name]]).astype(np.uint32)
        np.testing.assert_array_equal(frame.aovs[name], lookup[ids])
    assert set(np.unique(frame.aovs["semantic_id"])) == {0, 1, 2}  # ball, crate, none
    assert np.all(frame.aovs["material_id"][ids == 5] == len(scene.materials) + 1)  # default


AA_MODES = [("none", 4), ("taa", 1), ("msaa", 1), ("fxaa", 1), ("smaa", 1)]


@pytest.mark.parametrize(("aa", "spp"), AA_MODES)
def test_ids_do_not_depend_on_antialiasing(gpu, scene_and_reference, aa, spp) -> None:
    """AOVs are drawn through the unjittered view at pixel centres: supersampling, TAA, MSAA
    and the post-process filters leave the id outputs equal to the single-sample ones."""
    scene, reference = scene_and_reference
    kw = {"size": (W, H), "env": None, "gpu": gpu}
    plain = Renderer(aa="none", spp=1, **kw).render(scene, camera=CAMERA, aovs=True).aovs
    frame = Renderer(aa=aa, spp=spp, **kw).render(scene, camera=CAMERA, aovs=True).aovs
    assert np.mean(plain["instance_id"] != reference) < 0.02
    for name in ("instance_id", "mesh_id", "material_id", "semantic_id"):
        np.testing.assert_array_equal(frame[name], plain[name], err_msg=f"{aa}: {name}")


@pytest.mark.parametrize("raster", ["hardware", "compute"])
def test_visibility_buffer_names_the_ray_cast_instances(gpu, scene_and_reference, raster) -> None:
    """The visibility technique's own ids (Instance.first_id + triangle, from instanced
    draws or the compute rasteriser) name the instance the independent ray cast hits."""
    from froxel.render.passes.instance_cull import COMPUTE_RASTER_FEATURES
    from tests.test_compute_raster import visibility_buffers

    if raster == "compute" and not set(COMPUTE_RASTER_FEATURES) <= set(gpu.features):
        pytest.skip("the adapter has no 64-bit atomics (hardware raster only)")
    scene, reference = scene_and_reference
    vid, _ = visibility_buffers(scene, CAMERA, raster, (W, H))
    first_id = Renderer(size=(W, H), env=None, gpu=gpu).gpu_scene(scene).instances["first_id"]
    ids = np.where(vid >= 0, np.searchsorted(first_id, vid, side="right"), 0)
    away = ~silhouette(reference)
    np.testing.assert_array_equal(ids[away], reference[away])
    assert np.mean(ids != reference) < 0.02


def test_camera_relative_aovs(gpu, scene_and_reference) -> None:
    scene, _ = scene_and_reference
    frame = Renderer(size=(W, H), env=None, gpu=gpu).render(scene, camera=CAMERA, aovs=True)
    a = frame.aovs
    covered = a["coverage"]
    # distance along the ray = |P - eye|; depth = its component along the view axis.
    eye = CAMERA.world[:3, 3]
    np.testing.assert_allclose(
        a["distance"][covered], np.linalg.norm(a["position"][covered] - eye, axis=-1), rtol=1e-5
    )
    forward = -CAMERA.world[:3, 2]
    np.testing.assert_allclose(
        a["depth"][covered], (a["position"][covered] - eye) @ forward, rtol=1e-4, atol=1e-5
    )
    assert np.all(np.isinf(a["distance"][~covered]))
    # Camera-space normals: the world normals in the camera's axes (x right, y up, z back).
    n = a["normal_camera"][covered]
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-4)
    np.testing.assert_allclose(n, a["normal"][covered] @ CAMERA.world[:3, :3], atol=1e-5)
    # Seen from the front: towards the eye in camera space (the eye is at the origin there;
    # smoothed vertex normals of the box and the silhouettes of spheres may lean away).
    p_camera = (a["position"][covered] - eye) @ CAMERA.world[:3, :3]
    assert np.mean(np.einsum("ij,ij->i", n, -p_camera) > 0) > 0.95
    np.testing.assert_allclose(a["alpha"][covered], 1.0, rtol=1e-6)  # opaque materials
    assert np.all(a["alpha"][~covered] == 0.0)


def test_pyrender_seg_flag_colours_the_mapped_nodes_only() -> None:
    """RenderFlags.SEG: nodes in seg_node_map in their colour, others not drawn at all (an
    unmapped box in front does not hide the mapped sphere), black background."""
    import froxel.compat.pyrender as pyrender

    scene = pyrender.Scene()
    pose = np.eye(4)
    pose[:3, 3] = (0.0, 0.0, -1.0)
    ball = scene.add(pyrender.Mesh.from_trimesh(trimesh.creation.icosphere(radius=0.6)), pose=pose)
    front = np.eye(4)
    front[:3, 3] = (0.0, 0.0, 0.5)
    scene.add(pyrender.Mesh.from_trimesh(trimesh.creation.box(extents=(0.5, 0.5, 0.1))), pose=front)
    cam = np.eye(4)
    cam[:3, 3] = (0.0, 0.0, 3.0)
    scene.add(pyrender.PerspectiveCamera(yfov=0.8), pose=cam)
    r = pyrender.OffscreenRenderer(48, 48)
    _, depth = r.render(scene)
    assert depth[24, 24] == pytest.approx(3.0 - 0.55, abs=0.01)  # the box is in front
    seg, seg_depth = r.render(scene, pyrender.RenderFlags.SEG, seg_node_map={ball: (255, 0, 0)})
    assert seg.shape == (48, 48, 3) and seg.dtype == np.uint8
    assert tuple(seg[24, 24]) == (255, 0, 0)  # the unmapped box is not drawn
    assert seg_depth[24, 24] == pytest.approx(4.0 - 0.6, abs=0.02)
    assert tuple(seg[0, 0]) == (0, 0, 0)
    assert set(map(tuple, seg.reshape(-1, 3))) == {(0, 0, 0), (255, 0, 0)}
