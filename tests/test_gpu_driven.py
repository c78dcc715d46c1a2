"""GPU-driven drawing (docs/scale.md): indirect draws give the direct draws' image, instanced
draws the image of unique copies, and GPU culling (frustum, two-phase occlusion) never drops
a visible instance over camera paths that sweep objects in and out of the frustum and behind
an occluder, while its counts are plausible (an occluded instance is culled); the depth
pyramid equals a numpy reference."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from froxel.gpu.layouts import CONSTANTS
from froxel.gpu.resources import read_buffer, read_texture
from froxel.render.frame import FrameContext
from froxel.render.graph import RenderGraph, Sizes
from froxel.render.mesh_draw import depth_attachment, prepare_draws
from froxel.render.passes.forward import ForwardPass
from froxel.render.passes.instance_cull import (
    InstanceCullPass,
    decode_instance_stats,
    pyramid_levels,
)
from froxel.render.renderer import Renderer
from froxel.render.scene_gpu import GpuScene
from froxel.render.view import View, ViewSet
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import look_at
from froxel.scene.geometry import box, plane, uv_sphere
from froxel.scene.transforms import translation, trs
from froxel.scene.types import (
    AlphaMode,
    Camera,
    CameraView,
    Light,
    LightType,
    Material,
    Mesh,
    Node,
    Scene,
)
from tests.harness import add_light, default_views, light_matrix
from tests.test_techniques import psnr

pytestmark = pytest.mark.image

SIZE = (96, 64)


def occluder_scene(copies: bool = False) -> Scene:
    """A wall in the middle of a floor with ten small boxes hidden right behind it, and rows of
    spheres to both sides; every box shares one primitive and material (one instanced draw),
    or with ``copies`` each has its own copy of the arrays (ten draws)."""
    scene = Scene(name="occluder")
    grey = Material(base_color_factor=(0.5, 0.5, 0.5, 1.0), metallic_factor=0.0)
    red = Material(base_color_factor=(0.8, 0.1, 0.1, 1.0), metallic_factor=0.0,
                   roughness_factor=0.4)  # fmt: skip
    scene.materials = [grey, red]
    cube = dataclasses.replace(box((0.6, 0.6, 0.6)), material=1)
    ball = dataclasses.replace(uv_sphere(0.5, 16, 8), material=1)
    floor = dataclasses.replace(plane(40.0, 40.0), material=0)
    wall = dataclasses.replace(box((6.0, 3.0, 0.4)), material=0)
    scene.meshes = [Mesh([floor]), Mesh([wall]), Mesh([cube]), Mesh([ball])]

    def mesh_of(prim_mesh: int) -> int:
        if not copies:
            return prim_mesh
        prim = scene.meshes[prim_mesh].primitives[0]
        fresh = dataclasses.replace(
            prim,
            positions=prim.positions.copy(),
            indices=prim.indices.copy(),
            normals=None if prim.normals is None else prim.normals.copy(),
            texcoords=[t.copy() for t in prim.texcoords],
        )
        scene.meshes.append(Mesh([fresh]))
        return len(scene.meshes) - 1

    scene.add_node(Node(name="floor", mesh=0))
    scene.add_node(Node(name="wall", mesh=1, matrix=translation((0.0, 1.5, 0.0))))
    for i in range(10):
        x, z = -2.5 + (i % 5) * 1.25, -0.8 - (i // 5) * 0.9
        scene.add_node(Node(name=f"hidden {i}", mesh=mesh_of(2), matrix=translation((x, 0.4, z))))
    for i in range(12):
        x = -9.0 + i * 1.6 + (6.0 if i >= 6 else 0.0)
        scene.add_node(Node(name=f"ball {i}", mesh=mesh_of(3), matrix=translation((x, 0.5, 3.0))))
    add_light(
        scene,
        Light(LightType.DIRECTIONAL, intensity=3.0),
        light_matrix((0, 0, 0), (-0.3, -1, -0.5)),
    )
    for i in range(4):
        light = Light(LightType.POINT, color=(1.0, 0.8, 0.6), intensity=4.0, range=6.0)
        add_light(scene, light, translation((-6.0 + 4.0 * i, 1.0, 4.0)))
    return scene


def camera_path(frames: int = 10) -> list[CameraView]:
    """From straight in front of the wall (the boxes hidden) swinging round to its side and
    back (boxes visible), panning across the spheres (in and out of the frustum)."""
    out = []
    for k in range(frames):
        a = math.radians(70.0) * math.sin(math.pi * k / (frames - 1))
        eye = np.array([7.0 * math.sin(a), 1.6, 7.0 * math.cos(a)])
        target = np.array([3.0 * math.sin(1.7 * a), 0.8, 0.0])
        out.append(CameraView(Camera(yfov=math.radians(50), znear=0.1), look_at(eye, target)))
    return out


def render_path(
    scene: Scene, cameras: list[CameraView], technique: str = "clustered", **options
) -> tuple[list, list]:
    r = Renderer(size=SIZE, env=None, hdr_format="rgba32float", technique=technique, **options)
    images, stats = [], []
    for cam in cameras:
        frame = r.render(scene, camera=cam, hdr=True)
        assert frame.hdr is not None
        images.append(frame.hdr)
        stats.append(frame.instance_stats)
    return images, stats


@pytest.fixture(scope="module")
def path_images(gpu) -> dict[str, tuple[list, list]]:
    scene, cameras = occluder_scene(), camera_path()
    return {c: render_path(scene, cameras, culling=c) for c in ("off", "frustum", "occlusion")}


@pytest.mark.parametrize("culling", ["frustum", "occlusion"])
def test_culling_never_drops_a_visible_instance(path_images, culling) -> None:
    reference, _ = path_images["off"]
    images, _ = path_images[culling]
    assert_same_path(images, reference)


@pytest.mark.parametrize("raster", ["hardware", "compute"])
def test_visibility_culling_never_drops_a_visible_instance(gpu, raster) -> None:
    """The visibility technique's raster is the culling pass's own: two-phase occlusion
    culling there, with hardware raster or the compute rasteriser, against no culling."""
    scene, cameras = occluder_scene(), camera_path(6)
    kind = "visibility-clustered"
    reference, _ = render_path(scene, cameras, kind, culling="off", raster=raster)
    images, stats = render_path(scene, cameras, kind, culling="occlusion", raster=raster)
    assert_same_path(images, reference)
    assert sum(s["occlusion_culled"] for s in stats) > 0


def assert_same_path(images: list, reference: list) -> None:
    for k, (got, want) in enumerate(zip(images, reference, strict=True)):
        assert want.max() > 0
        # Bit-exact: the same triangles are drawn (only their order may differ, which changes
        # nothing here: no two surfaces of the scene share a depth).
        np.testing.assert_array_equal(got, want, err_msg=f"frame {k}")


def test_culled_counts_are_plausible(path_images) -> None:
    _, frustum = path_images["frustum"]
    _, occlusion = path_images["occlusion"]
    n = frustum[0]["instances"]
    assert n == 2 + 10 + 12
    # Panning moves spheres out of and into the frustum; nothing is occlusion-tested.
    assert all(
        s["occlusion_culled"] == 0 and s["drawn"] == n - s["frustum_culled"] for s in frustum
    )
    assert min(s["frustum_culled"] for s in frustum) < max(s["frustum_culled"] for s in frustum)
    # The first frame has no pyramid of an earlier one: phase 1 draws all it sees.
    assert occlusion[0]["occlusion_culled"] == 0
    # Then, with the camera near the front of the wall, most of the boxes behind it are culled
    # (not all: a box's rectangle is tested at a level whose texels may reach past the wall's
    # silhouette); from the side they show, and fewer are.
    for k in (1, -1):
        assert occlusion[k]["occlusion_culled"] >= 5, occlusion[k]
    side = len(occlusion) // 2
    assert occlusion[side]["occlusion_culled"] < occlusion[-1]["occlusion_culled"]
    for s, f in zip(occlusion, frustum, strict=True):
        assert s["frustum_culled"] == f["frustum_culled"]
        assert s["drawn"] + s["culled"] == n


def test_an_occluded_instance_is_culled(gpu) -> None:
    """Straight in front of the wall, from the second frame on, the boxes in the middle behind
    it are drawn in neither phase."""
    scene = occluder_scene()
    r = Renderer(size=SIZE, env=None, culling="occlusion")
    cam = camera_path()[0]
    for _ in range(2):
        drawn = r.draw(scene, camera=cam)
    state = read_buffer(gpu.device, drawn.compiled.resource("instance_cull.cull_state"), np.uint32)
    names = [scene.nodes[int(n)].name for n in r.gpu_scene(scene).instances["node"]]
    middle = [names.index(f"hidden {i}") for i in (2, 7)]
    assert all(state[i] == CONSTANTS["CULL_STATE_RETRY"] for i in middle)
    assert state[names.index("wall")] == CONSTANTS["CULL_STATE_DRAWN"]
    # Phase 1 found them behind last frame's pyramid, phase 2 behind this frame's.
    assert drawn.instance_stats["drawn_second"] == 0


def test_depth_pyramid_matches_numpy(shared) -> None:
    w, h = 83, 47
    scene = GpuScene(shared, occluder_scene())
    g = RenderGraph()
    g.add("cull", InstanceCullPass({"occlusion": True}), hiz_prev="cull.hiz@prev")
    g.output("depth", "cull.depth")
    g.output("hiz", "cull.hiz")
    sizes = Sizes(w, h, instances=len(scene.instances), draw_groups=len(scene.groups))
    views = default_views(shared, View.from_camera(camera_path()[3], (w, h)))
    scene.write_frame(exposure=1.0)
    compiled = g.compile(shared.device, sizes, shared)
    encoder = shared.device.create_command_encoder()
    g.execute(FrameContext(shared.device, encoder, shared, sizes, scene, views), compiled)
    shared.device.queue.submit([encoder.finish()])
    depth = read_texture(shared.device, compiled.output("depth"))[..., 0]
    raw = read_buffer(shared.device, compiled.output("hiz"), np.float32)
    level, offset = depth.astype(np.float32), 0
    assert (depth > 0).any() and (depth == 0).any()
    for k in range(pyramid_levels(w, h)):
        lh, lw = level.shape
        assert (lw, lh) == (-(-w >> k), -(-h >> k))
        np.testing.assert_array_equal(raw[offset : offset + lw * lh].reshape(lh, lw), level)
        offset += lw * lh
        # The next level: the minimum of each 2x2 block, blocks cut by the edge included.
        padded = np.full((lh + lh % 2, lw + lw % 2), np.inf, np.float32)
        padded[:lh, :lw] = level
        level = padded.reshape(padded.shape[0] // 2, 2, -1, 2).min(axis=(1, 3))
    assert level.shape == (1, 1)


@pytest.mark.parametrize("scene_name", ["cornell", "spheres"])
def test_indirect_draws_equal_direct_draws(gpu, scene_name) -> None:
    scene = load_builtin(scene_name)
    images = {}
    for drawing in ("direct", "indirect"):
        r = Renderer(size=SIZE, drawing=drawing, culling="off", hdr_format="rgba32float")
        images[drawing] = r.render(scene, hdr=True).hdr
    np.testing.assert_array_equal(images["direct"], images["indirect"])


def test_instanced_draws_equal_unique_copies(gpu) -> None:
    cam = camera_path()[4]
    images, groups, calls = {}, {}, {}
    for copies in (False, True):
        scene = occluder_scene(copies=copies)
        # Shadows off: the count is the forward pass's (shadow maps draw per view).
        r = Renderer(size=SIZE, env=None, drawing="direct", culling="off",
                     hdr_format="rgba32float", shadows="off")  # fmt: skip
        drawn = r.draw(scene, camera=cam)
        images[copies] = read_texture(gpu.device, drawn.texture("radiance"))
        groups[copies] = len(r.gpu_scene(scene).groups)
        calls[copies] = drawn.draw_calls
    # Floor and wall share one material but not a primitive; boxes and balls are one instanced
    # draw each, or 10 and 12 draws when every copy has arrays of its own.
    assert groups[False] == 4 and groups[True] == 2 + 10 + 12
    assert calls[False] == 4 and calls[True] == 24
    np.testing.assert_array_equal(images[False], images[True])


def test_indirect_drawing_is_one_call_per_pipeline_state(gpu) -> None:
    scene = occluder_scene(copies=True)
    scene.materials[1].double_sided = True  # boxes and balls: a second pipeline state
    scene.version += 1
    r = Renderer(size=SIZE, env=None, drawing="indirect", culling="frustum", shadows="off")
    drawn = r.draw(scene, camera=camera_path()[0])
    assert len(r.gpu_scene(scene).groups.buckets) == 2
    # The forward pass draws two multi-draws, whatever the number of objects.
    assert drawn.draw_calls == 2


def test_transforms_are_reread_when_they_change(gpu) -> None:
    """A pose change (transforms_version) moves instances without a re-upload, and culling
    follows them."""
    scene = occluder_scene()
    r = Renderer(size=SIZE, env=None, culling="occlusion")
    cam = camera_path()[0]
    r.render(scene, camera=cam)
    before = r.render(scene, camera=cam)
    static = r.gpu_scene(scene).static_draws
    hidden = [i for i, n in enumerate(scene.nodes) if n.name.startswith("hidden")]
    for i in hidden:  # lift the boxes above the wall
        scene.nodes[i].matrix = trs(t=(scene.nodes[i].matrix[0, 3], 3.6, 0.5))
    scene.transforms_version += 1
    gscene = r.gpu_scene(scene)
    after = r.render(scene, camera=cam)
    assert r.gpu_scene(scene) is gscene
    assert gscene.static_draws is static  # the same groups: the static lists are kept
    assert before.instance_stats["occlusion_culled"] >= 5
    assert after.instance_stats["occlusion_culled"] == 0
    assert not np.array_equal(before.image, after.image)


def test_culling_needs_indirect_drawing(gpu) -> None:
    with pytest.raises(ValueError, match="indirect"):
        Renderer(size=SIZE, drawing="direct", culling="frustum")
    with pytest.raises(ValueError, match="culling must be"):
        Renderer(size=SIZE, culling="sometimes")


def test_city_culling_keeps_the_image(gpu) -> None:
    """builtin:city along its avenue: occlusion culling hides most of the city (the blocks
    behind the first buildings) and the image stays the same, with the compute rasteriser
    too; repeated buildings, trees and lamps are instanced."""
    scene = load_builtin("city", objects=150, lights=16)
    r = Renderer(size=SIZE, env=None, culling="off")
    gscene = r.gpu_scene(scene)
    assert len(gscene.instances) >= 150
    # Buildings of 4 meshes, trees, lamps and tiles: a few groups; one per unique sculpture.
    sculptures = sum(1 for n in scene.nodes if n.name.startswith("sculpture"))
    assert len(gscene.groups) <= 12 + sculptures
    reference = r.render(scene, hdr=True).hdr
    for technique, raster in (("clustered", "hardware"), ("visibility-clustered", "compute")):
        culled = Renderer(size=SIZE, env=None, technique=technique, culling="occlusion",
                          raster=raster, hdr_format="rgba16float")  # fmt: skip
        for _ in range(2):
            frame = culled.render(scene, hdr=True)
        stats = frame.instance_stats
        assert stats["culled"] > 0.6 * stats["instances"], stats
        assert stats["occlusion_culled"] > 0.3 * stats["instances"], stats
        assert frame.hdr is not None and reference is not None
        assert psnr(frame.hdr, reference) >= 60.0


def test_each_view_culls_for_itself(shared) -> None:
    """One culling pass per view of a view set (the camera, and a view looking away from the
    spheres, as a shadow cascade or cube face would): each culls against its own frustum and
    hands its own draw list to the passes that draw that view."""
    scene = GpuScene(shared, occluder_scene())
    w, h = SIZE
    away = CameraView(Camera(yfov=0.5, znear=0.1), look_at([0, 1.6, 7.0], [0, 1.6, 20.0]))
    views = ViewSet(shared.device, shared.view_layout, capacity=2)
    views.write([View.from_camera(camera_path()[0], SIZE), View.from_camera(away, SIZE)])
    g = RenderGraph()
    for k in (0, 1):
        g.add(f"cull{k}", InstanceCullPass({"view": k}), hiz_prev=f"cull{k}.hiz@prev")
        g.output(f"stats{k}", f"cull{k}.instance_stats")
    sizes = Sizes(w, h, instances=len(scene.instances), draw_groups=len(scene.groups))
    scene.write_frame(exposure=1.0)
    compiled = g.compile(shared.device, sizes, shared)
    encoder = shared.device.create_command_encoder()
    ctx = FrameContext(shared.device, encoder, shared, sizes, scene, views)
    g.execute(ctx, compiled)
    shared.device.queue.submit([encoder.finish()])
    assert set(ctx.draw_lists) == {0, 1} and ctx.draw_lists[0] is not ctx.draw_lists[1]
    n = len(scene.instances)
    stats = [decode_instance_stats(read_buffer(shared.device, compiled.output(f"stats{k}"),
                                               np.uint32), n) for k in (0, 1)]  # fmt: skip
    assert stats[1]["drawn"] == 1  # looking away: only the floor is in view
    assert stats[0]["drawn"] > 10


class ItemByItemForward(ForwardPass):
    """Forward shading that draws the scene's items one by one, as code before draw lists did
    (and as passes drawing single items still may): first_instance = item.instance."""

    def execute(self, ctx: FrameContext, res) -> None:
        rp = ctx.render_pass(
            color_attachments=[
                {"view": res.view("radiance"), "load_op": "clear", "store_op": "store",
                 "clear_value": (0, 0, 0, 0)}
            ],
            depth_stencil_attachment=depth_attachment(res.view("depth")),
        )  # fmt: skip
        self.bind(rp, ctx, res)
        prepare_draws(rp, ctx, ctx.draws(0))
        for item in ctx.require_scene().draws:
            rp.set_pipeline(self.pipelines.get(item.state))
            rp.draw_indexed(item.index_count, 1, item.first_index, item.base_vertex, item.instance)
        rp.end()


@pytest.mark.parametrize("culling", ["off", "frustum"])
def test_single_item_draws_see_the_identity_instance_list(gpu, culling) -> None:
    scene, cam = occluder_scene(), camera_path()[2]
    images = []
    for replace in (False, True):
        r = Renderer(size=SIZE, env=None, hdr_format="rgba32float", culling=culling)
        if replace:
            graph = r.graph()
            graph.replace("forward", ItemByItemForward(graph.passes["forward"].options))
        images.append(r.render(scene, camera=cam, hdr=True).hdr)
    np.testing.assert_array_equal(images[0], images[1])


def glass_wall_scene() -> Scene:
    """occluder_scene with its wall of alpha-blended glass: the boxes behind it show through."""
    scene = occluder_scene()
    glass = Material(base_color_factor=(0.6, 0.8, 1.0, 0.35), metallic_factor=0.0,
                     alpha_mode=AlphaMode.BLEND)  # fmt: skip
    scene.materials.append(glass)
    wall = scene.meshes[1].primitives[0]
    scene.meshes[1] = Mesh([dataclasses.replace(wall, material=len(scene.materials) - 1)])
    return scene


@pytest.mark.parametrize(
    ("technique", "raster"),
    [("clustered", "hardware"), ("visibility-clustered", "hardware"),
     ("visibility-clustered", "compute")],
)  # fmt: skip
def test_glass_hides_nothing_from_occlusion_culling(gpu, technique, raster) -> None:
    """Transparent buckets stay out of culling's depth and visibility raster (the transparent
    pass draws them after the opaque frame): straight in front of a glass wall, frame after
    frame, the boxes behind it are never occlusion-culled and every frame equals an unculled
    one; the wall is a bucket of its own, after the opaque ones."""
    scene, cameras = glass_wall_scene(), [camera_path()[0]] * 3
    reference, _ = render_path(scene, cameras, technique, culling="off", raster=raster)
    images, stats = render_path(scene, cameras, technique, culling="occlusion", raster=raster)
    assert_same_path(images, reference)
    assert all(s["occlusion_culled"] == 0 for s in stats), stats
    groups = Renderer(size=SIZE).gpu_scene(scene).groups
    assert [b.transparent for b in groups.buckets] == [False, True]
    assert groups.opaque_buckets == groups.buckets[:1]
    # Without glass the same view culls the boxes (test_an_occluded_instance_is_culled).
    _, opaque = render_path(occluder_scene(), cameras, technique, culling="occlusion",
                            raster=raster)  # fmt: skip
    assert opaque[-1]["occlusion_culled"] >= 5


def test_instances_of_one_primitive_share_one_bottom_level_bvh(gpu) -> None:
    """The BVH follows the shared arrays: instances of one primitive have one bottom level
    (one segment per stored primitive), and ray-traced shadows of the instanced scene equal
    those of unique copies, bit for bit."""
    images, segments = [], []
    for copies in (False, True):
        scene = occluder_scene(copies)
        r = Renderer(size=SIZE, env=None, hdr_format="rgba32float", shadows="rt")
        frame = r.render(scene, camera=camera_path()[3], hdr=True)
        images.append(frame.hdr)
        bvh = r.gpu_scene(scene).bvh
        segments.append(len(bvh.read_level()["segments"]))
        roots = bvh.instance_roots[: len(r.gpu_scene(scene).instances)]
        assert len(np.unique(roots)) == segments[-1]
    assert segments == [4, 2 + 10 + 12]  # floor, wall, box, ball; or a copy per instance
    np.testing.assert_array_equal(images[0], images[1])


@pytest.mark.parametrize("culling", ["frustum", "occlusion"])
def test_rays_see_the_instances_culling_removed(gpu, culling) -> None:
    """Culling shapes only what rasterises: a ball above the view frustum, culled there, still
    casts its ray-traced shadow into view (the top level holds every instance)."""
    scene = Scene(name="shadow from outside")
    scene.materials = [Material(base_color_factor=(0.6, 0.6, 0.6, 1.0), metallic_factor=0.0)]
    scene.meshes = [Mesh([dataclasses.replace(plane(20.0, 20.0), material=0)]),
                    Mesh([dataclasses.replace(uv_sphere(1.0, 24, 12), material=0)])]  # fmt: skip
    scene.add_node(Node(name="floor", mesh=0))
    scene.add_node(Node(name="ball", mesh=1, matrix=translation((0.0, 6.0, 0.0))))
    add_light(
        scene,
        Light(LightType.DIRECTIONAL, intensity=3.0),
        light_matrix((0, 0, 0), (0.05, -1, 0.05)),
    )
    camera = CameraView(Camera(yfov=math.radians(40), znear=0.1), look_at([0, 3, 4], [0, 0, 0]))
    frames = {}
    for c in ("off", culling):
        images, stats = render_path(scene, [camera] * 2, "forward", culling=c, shadows="rt")
        frames[c] = (images[-1], stats[-1])
    (culled, stats), (reference, _) = frames[culling], frames["off"]
    assert stats["frustum_culled"] == 1  # the ball
    np.testing.assert_array_equal(culled, reference)
    h, w = culled.shape[:2]
    assert culled[h // 2, w // 2, 0] < 0.05 * culled[h // 2, 2, 0]  # the shadow is there
