"""froxel.compat.pyrender runs typical pyrender scripts (each test below is one, written as a
pyrender user would), and its depth matches an independent ray cast (trimesh + Embree)."""

from __future__ import annotations

import math

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")

import froxel.compat.pyrender as pyrender  # noqa: E402
from froxel.scene.camera import gl_projection  # noqa: E402

pytestmark = pytest.mark.image


def embree_depth(meshes: list, camera_pose: np.ndarray, fx: float, fy: float, cx: float,
                 cy: float, w: int, h: int) -> np.ndarray:  # fmt: skip
    """Camera-space depth (0 where no hit) of rays through the pixel centres of an OpenGL
    camera (pyrender's intrinsics convention: cx is measured from the image corner), cast
    with Embree against the world-space meshes."""
    from trimesh.ray.ray_pyembree import RayMeshIntersector

    world = trimesh.util.concatenate(meshes)
    cols, rows = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    d_cam = np.stack([(cols - cx) / fx, -(rows - cy) / fy, -np.ones_like(cols)], -1).reshape(-1, 3)
    dirs = d_cam @ camera_pose[:3, :3].T
    origins = np.broadcast_to(camera_pose[:3, 3], dirs.shape)
    hits, ray_index, _ = RayMeshIntersector(world).intersects_location(
        origins, dirs, multiple_hits=False
    )
    depth = np.zeros(w * h)
    # dirs have camera-space z = -1, so the hit's camera depth is the ray parameter t.
    t = np.einsum("ij,ij->i", hits - origins[ray_index], dirs[ray_index]) / np.einsum(
        "ij,ij->i", dirs[ray_index], dirs[ray_index]
    )
    depth[ray_index] = t
    return depth.reshape(h, w)


def interior(depth: np.ndarray) -> np.ndarray:
    """Pixels whose 3x3 neighbourhood is all covered with no depth step (silhouettes and
    creases may legitimately differ by a pixel between a rasteriser and a ray caster)."""
    d = np.pad(depth, 1)
    stack = np.stack([d[1 + dy : d.shape[0] - 1 + dy, 1 + dx : d.shape[1] - 1 + dx]
                      for dy in (-1, 0, 1) for dx in (-1, 0, 1)])  # fmt: skip
    return (stack.min(axis=0) > 0) & (stack.max(axis=0) - stack.min(axis=0) < 0.1 * depth)


def objects() -> list[tuple[object, np.ndarray]]:
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.6)
    box = trimesh.creation.box(extents=(0.8, 0.5, 0.7))
    cylinder = trimesh.creation.cylinder(radius=0.3, height=1.2, sections=48)
    poses = [np.eye(4) for _ in range(3)]
    poses[0][:3, 3] = (-0.9, 0.1, 0.0)
    poses[1][:3, :3] = trimesh.transformations.rotation_matrix(0.7, [1, 1, 0])[:3, :3]
    poses[1][:3, 3] = (0.8, -0.2, 0.3)
    poses[2][:3, 3] = (0.1, 0.4, -1.2)
    return list(zip([sphere, box, cylinder], poses, strict=True))


@pytest.mark.parametrize("intrinsics", [False, True])
def test_depth_matches_embree(intrinsics: bool) -> None:
    w, h = 96, 72
    scene = pyrender.Scene()
    placed = []
    for mesh, pose in objects():
        scene.add(pyrender.Mesh.from_trimesh(mesh), pose=pose)
        placed.append(mesh.copy().apply_transform(pose))
    if intrinsics:
        fx, fy, cx, cy = 80.0, 76.0, 51.3, 33.9
        camera = pyrender.IntrinsicsCamera(fx=fx, fy=fy, cx=cx, cy=cy, znear=0.1, zfar=50.0)
    else:
        camera = pyrender.PerspectiveCamera(yfov=math.radians(50.0), znear=0.1)
        fy = h / (2 * math.tan(math.radians(25.0)))
        fx, cx, cy = fy, w / 2, h / 2
    pose = trimesh.transformations.rotation_matrix(-0.3, [1, 0, 0])
    pose[:3, 3] = (0.2, 0.9, 2.8)
    scene.add(camera, pose=pose)
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=pose)
    color, depth = pyrender.OffscreenRenderer(w, h).render(scene)
    assert color.shape == (h, w, 3) and color.dtype == np.uint8
    assert depth.shape == (h, w) and depth.dtype == np.float32
    reference = embree_depth(placed, pose, fx, fy, cx, cy, w, h)
    assert (reference > 0).mean() > 0.2
    # Coverage agrees except for a few silhouette pixels (pixel centres grazing an edge).
    assert np.mean((depth > 0) != (reference > 0)) < 0.005
    # Away from silhouettes, depths agree to float32 precision (measured: < 1e-6).
    inside = interior(reference) & interior(depth)
    assert inside.sum() > 0.5 * (reference > 0).sum()
    np.testing.assert_allclose(depth[inside], reference[inside], rtol=1e-5)


def test_offscreen_example_from_the_pyrender_docs() -> None:
    """pyrender's "Offscreen Rendering" example, with a trimesh primitive for the bottle."""
    fuze_trimesh = trimesh.creation.capsule(height=0.12, radius=0.03)
    mesh = pyrender.Mesh.from_trimesh(fuze_trimesh)
    scene = pyrender.Scene()
    scene.add(mesh)
    camera = pyrender.PerspectiveCamera(yfov=np.pi / 3.0, aspectRatio=1.0)
    s = np.sqrt(2) / 2
    camera_pose = np.array(
        [
            [0.0, -s, s, 0.3],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, s, s, 0.35],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
    scene.add(camera, pose=camera_pose)
    light = pyrender.SpotLight(
        color=np.ones(3), intensity=3.0, innerConeAngle=np.pi / 16.0, outerConeAngle=np.pi / 6.0
    )
    scene.add(light, pose=camera_pose)
    r = pyrender.OffscreenRenderer(80, 80)
    color, depth = r.render(scene)
    r.delete()
    hit = depth > 0
    assert 0.02 < hit.mean() < 0.9
    # The default background is white; pyrender's default grey material, lit by the spot.
    assert np.all(color[~hit] == 255)
    assert 20 < np.median(color[hit]) < 250
    distance = np.linalg.norm(camera_pose[:3, 3])
    assert distance - 0.1 < depth[hit].min() < distance


def test_dataset_loop_with_set_pose_and_intrinsics() -> None:
    """The 6D-pose dataset pattern: one object, an OpenCV K converted to pyrender's convention,
    set_pose per frame, depth read back; the sphere's nearest point is at distance - radius."""
    w = h = 65  # odd: the centre pixel's centre is on the optical axis
    K = np.array([[90.0, 0.0, 32.0], [0.0, 90.0, 32.0], [0.0, 0.0, 1.0]])  # OpenCV convention
    scene = pyrender.Scene(bg_color=[0, 0, 0, 0], ambient_light=[0.3, 0.3, 0.3])
    node = scene.add(pyrender.Mesh.from_trimesh(trimesh.creation.icosphere(4, radius=0.25)))
    # pyrender measures cx, cy from the image corner: add half a pixel to OpenCV's.
    camera = pyrender.IntrinsicsCamera(K[0, 0], K[1, 1], K[0, 2] + 0.5, K[1, 2] + 0.5, zfar=20.0)
    scene.add(camera, pose=np.eye(4))
    renderer = pyrender.OffscreenRenderer(w, h)
    for z in (-1.5, -2.5, -4.0):
        pose = np.eye(4)
        pose[2, 3] = z
        scene.set_pose(node, pose)
        depth = renderer.render(scene, flags=pyrender.RenderFlags.DEPTH_ONLY)
        assert depth[32, 32] == pytest.approx(-z - 0.25, rel=2e-3)  # a tessellated sphere
        # The silhouette radius in pixels: f * r / sqrt(d^2 - r^2).
        radius_px = np.sqrt((depth > 0).sum() / np.pi)
        assert radius_px == pytest.approx(90 * 0.25 / math.sqrt(z * z - 0.0625), rel=0.05)


def test_rgba_background_and_colours() -> None:
    box = trimesh.creation.box(extents=(1, 1, 1))
    box.visual.vertex_colors = np.tile([255, 0, 0, 255], (len(box.vertices), 1))
    scene = pyrender.Scene(bg_color=[0.2, 0.4, 0.6, 0.0], ambient_light=[1.0, 1.0, 1.0])
    scene.add(pyrender.Mesh.from_trimesh(box, smooth=False))
    pose = np.eye(4)
    pose[2, 3] = 3.0
    scene.add(pyrender.PerspectiveCamera(yfov=0.8), pose=pose)
    color, depth = pyrender.OffscreenRenderer(48, 48).render(scene, pyrender.RenderFlags.RGBA)
    assert color.shape == (48, 48, 4)
    hit = depth > 0
    # Background: bg_color as given (8-bit), alpha from its alpha.
    assert np.abs(color[~hit][:, :3].astype(int) - [51, 102, 153]).max() <= 1
    assert np.all(color[~hit][:, 3] == 0) and np.all(color[hit][:, 3] == 255)
    # Red vertex colours under white ambient light.
    r, g, b = np.median(color[hit][:, :3], axis=0)
    assert r > 150 and g < 40 and b < 40


def test_light_units_follow_pyrender() -> None:
    """A matte plane of albedo 0.5 facing a directional light of 2 lux: radiance
    E albedo / pi = 0.318 (less Fresnel, plus a little specular), then gamma-encoded without
    tone mapping, as pyrender does: about 150 of 255."""
    plane = trimesh.creation.box(extents=(4, 4, 0.01))
    material = pyrender.MetallicRoughnessMaterial(
        baseColorFactor=[0.5, 0.5, 0.5, 1.0], metallicFactor=0.0, roughnessFactor=1.0
    )
    scene = pyrender.Scene(bg_color=[0, 0, 0])
    scene.add(pyrender.Mesh.from_trimesh(plane, material=material))
    pose = np.eye(4)
    pose[2, 3] = 2.0
    scene.add(pyrender.PerspectiveCamera(yfov=0.5), pose=pose)
    scene.add(pyrender.DirectionalLight(color=[1.0, 1.0, 1.0], intensity=2.0), pose=pose)
    color, _ = pyrender.OffscreenRenderer(16, 16).render(scene)
    assert 146 <= int(np.median(color[..., 1])) <= 156


def test_shadow_flags_cast_shadows_of_their_light_types() -> None:
    """As in pyrender, no shadows without a SHADOWS_* flag; SHADOWS_DIRECTIONAL gives the
    directional light shadow maps, so a floating box darkens the plane under it, and a flag of
    another light type changes nothing."""
    scene = pyrender.Scene(bg_color=[0, 0, 0])
    scene.add(pyrender.Mesh.from_trimesh(trimesh.creation.box(extents=(4, 4, 0.01))))
    block = np.eye(4)
    block[2, 3] = 0.6
    scene.add(pyrender.Mesh.from_trimesh(trimesh.creation.box(extents=(0.6, 0.6, 0.6))), pose=block)
    eye = np.eye(4)
    eye[2, 3] = 4.0
    scene.add(pyrender.PerspectiveCamera(yfov=0.9), pose=eye)
    sun = trimesh.transformations.rotation_matrix(0.5, [1, 0, 0])
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=sun)
    r = pyrender.OffscreenRenderer(64, 64)
    flags = pyrender.RenderFlags
    plain = r.render(scene)[0].astype(np.int64)
    shadowed = r.render(scene, flags.SHADOWS_DIRECTIONAL)[0].astype(np.int64)
    others = r.render(scene, flags.SHADOWS_POINT | flags.SHADOWS_SPOT)[0].astype(np.int64)
    darker = shadowed.sum(axis=-1) < 0.5 * plain.sum(axis=-1)
    assert darker.sum() > 40  # the box's shadow on the plane
    assert np.all(shadowed <= plain + 1)  # and nothing gets brighter
    np.testing.assert_array_equal(others, plain)


def test_instances_lists_and_scene_api() -> None:
    spheres = [trimesh.creation.icosphere(2, radius=0.2) for _ in range(2)]
    poses = np.tile(np.eye(4), (3, 1, 1))
    poses[:, 0, 3] = (-1.0, 0.0, 1.0)
    mesh = pyrender.Mesh.from_trimesh(spheres[0], poses=poses)
    scene = pyrender.Scene()
    parent = scene.add(pyrender.Mesh.from_trimesh(spheres), name="pair")
    child = scene.add(mesh, pose=np.eye(4), parent_node=parent)
    offset = np.eye(4)
    offset[1, 3] = 0.5
    scene.set_pose(parent, offset)
    np.testing.assert_allclose(scene.get_pose(child)[:3, 3], [0, 0.5, 0])
    cam_pose = np.eye(4)
    cam_pose[:3, 3] = (0, 0.5, 4)
    cam = scene.add(pyrender.PerspectiveCamera(yfov=0.7), pose=cam_pose)
    assert scene.main_camera_node is cam and scene.get_nodes(name="pair") == {parent}
    assert scene.bounds[0][0] == pytest.approx(-1.2, abs=0.01)
    depth = pyrender.OffscreenRenderer(64, 32).render(scene, pyrender.RenderFlags.DEPTH_ONLY)
    # Three instances side by side (the middle one overlaps the parent's spheres).
    columns = (depth > 0).any(axis=0)
    runs = np.flatnonzero(np.diff(columns.astype(int)) == 1)
    assert len(runs) == 3
    scene.remove_node(child)
    depth = pyrender.OffscreenRenderer(64, 32).render(scene, pyrender.RenderFlags.DEPTH_ONLY)
    assert len(np.flatnonzero(np.diff((depth > 0).any(axis=0).astype(int)) == 1)) == 1
    # A trimesh.Scene converts with its node poses.
    ts = trimesh.Scene()
    ts.add_geometry(spheres[0], transform=offset)
    converted = pyrender.Scene.from_trimesh_scene(ts)
    (node,) = converted.mesh_nodes
    np.testing.assert_allclose(converted.get_pose(node), offset)


def test_projection_matrices_agree_with_froxel() -> None:
    """Each camera's pyrender projection matrix equals the OpenGL projection of the froxel
    camera it becomes (so the depth test above checks pyrender's own convention)."""
    w, h = 64, 48
    cameras = [
        pyrender.PerspectiveCamera(yfov=0.9, znear=0.1),
        pyrender.PerspectiveCamera(yfov=0.9, znear=0.1, zfar=30.0, aspectRatio=2.0),
        pyrender.IntrinsicsCamera(50.0, 55.0, 30.0, 20.0, znear=0.2, zfar=40.0),
    ]
    for camera in cameras:
        np.testing.assert_allclose(
            camera.get_projection_matrix(w, h), gl_projection(camera._froxel(w, h), (w, h)),
            atol=1e-12,
        )  # fmt: skip


def test_not_covered_says_so() -> None:
    scene = pyrender.Scene()
    scene.add(pyrender.Mesh.from_trimesh(trimesh.creation.box()))
    scene.add(pyrender.PerspectiveCamera(yfov=0.8), pose=np.eye(4))
    r = pyrender.OffscreenRenderer(8, 8)
    with pytest.raises(NotImplementedError, match="wireframes"):
        r.render(scene, pyrender.RenderFlags.ALL_WIREFRAME)
    with pytest.raises(NotImplementedError, match="triangles"):
        pyrender.Primitive(positions=np.zeros((3, 3)), mode=pyrender.GLTF.POINTS)
    with pytest.raises(ValueError, match="without a camera"):
        r.render(pyrender.Scene())
