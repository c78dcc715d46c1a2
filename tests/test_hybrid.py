"""Hybrid ray-traced effects of the raster techniques: --shadows rt matches a brute-force
float64 shadow-ray cast with no penumbra band for a point light, and the visible fraction of
a sun's cone in its penumbra; ray-traced AO on a plane beside a box matches a brute-force
Monte Carlo AO; ray-traced reflections on a mirror plane equal the path tracer's first
bounce; ray-traced GI converges to the path tracer's second bounce."""

from __future__ import annotations

import math

import numpy as np
import pytest

from froxel.render.frame import CameraFrame
from froxel.render.graph import RenderGraph
from froxel.render.passes.gbuffer import GBufferPass
from froxel.render.passes.rt_effects import RtEffectsPass
from froxel.render.renderer import Renderer
from froxel.scene.camera import look_at
from froxel.scene.geometry import box, plane
from froxel.scene.transforms import translation, trs
from froxel.scene.types import Camera, CameraView, Light, LightType, Material, Scene, Specular
from tests.harness import add_light, add_mesh, eroded, light_matrix, run_graph
from tests.reference import rays as ref

pytestmark = pytest.mark.image

GREY = Material(base_color_factor=(0.7, 0.7, 0.7, 1.0), metallic_factor=0.0, roughness_factor=0.8)
CAMERA = CameraView(Camera(yfov=math.radians(50), znear=0.05),
                    look_at(np.array([0.3, 2.6, 3.2]), np.array([0.0, 0.0, 0.0])))  # fmt: skip


def box_scene(light: Light, matrix: np.ndarray) -> Scene:
    scene = Scene()
    add_mesh(scene, plane(4.0, 4.0), GREY, np.eye(4))
    add_mesh(scene, box((0.6, 0.6, 0.6)), GREY, trs(t=(0.0, 0.8, 0.0), r=(0.0, 0.38, 0.0, 0.925)))
    add_light(scene, light, matrix)
    return scene


def test_rt_shadows_of_a_point_light_are_hard_and_where_rays_say(gpu) -> None:
    scene = box_scene(
        Light(LightType.POINT, intensity=8.0, range=20.0), translation((0.4, 2.5, 0.3))
    )
    kw = dict(size=(64, 64), env=None, default_light="off", technique="deferred",
              hdr_format="rgba32float", gpu=gpu)  # fmt: skip
    lit = Renderer(shadows="off", **kw).render(scene, camera=CAMERA, hdr=True, aovs=True)
    shadowed = Renderer(shadows="rt", **kw).render(scene, camera=CAMERA, hdr=True)
    assert lit.hdr is not None and shadowed.hdr is not None
    aov = lit.aovs
    floor = aov["coverage"] & (aov["position"][..., 1] < 1e-3) & (lit.hdr[..., 0] > 1e-3)
    ratio = shadowed.hdr[..., 0][floor] / lit.hdr[..., 0][floor]
    # Hard: every pixel is fully lit or fully shadowed, none in between.
    assert np.all((np.abs(ratio) < 1e-3) | (np.abs(ratio - 1.0) < 1e-3))
    tris, _ = ref.world_triangles(scene)
    P = aov["position"][floor].astype(np.float64)
    to_light = np.array([0.4, 2.5, 0.3]) - P
    dist = np.linalg.norm(to_light, axis=1)
    t, _ = ref.closest_hits(P + 1e-4 * np.array([0, 1, 0]), to_light / dist[:, None], tris)
    expected = t >= dist
    assert (~expected).sum() > 30  # the box casts a shadow on the floor
    agree = (ratio > 0.5) == expected
    # Disagreement only where a pixel straddles the shadow's edge.
    assert agree.mean() > 0.99, (~agree).sum()
    # Forward shading traces the same rays from its fragment shader, the visibility resolve
    # from compute.
    inner = eroded(floor, 1)
    for technique in ("forward", "visibility"):
        kw["technique"] = technique
        other = Renderer(shadows="rt", **kw).render(scene, camera=CAMERA, hdr=True).hdr
        assert other is not None
        np.testing.assert_allclose(other[inner], shadowed.hdr[inner], rtol=2e-3, atol=1e-5)


def test_rt_ao_matches_brute_force(shared) -> None:
    scene = box_scene(Light(LightType.POINT), translation((0, 5, 0)))
    scene.nodes[1].matrix = trs(t=(0.0, 0.3, 0.0))  # the box stands on the floor
    from tests.test_bvh import build

    gscene = build(shared, scene)
    radius = 0.8
    g = RenderGraph()
    g.add("gbuffer", GBufferPass())
    g.add("rt_effects", RtEffectsPass({"ao": "rt", "ao_rays": 256}),
          depth="gbuffer.depth", gbuffer="gbuffer.gbuffer")  # fmt: skip
    g.output("ao", "rt_effects.ao")
    g.output("depth", "gbuffer.depth")
    from froxel.gpu.resources import read_texture

    compiled = run_graph(shared, g, gscene, CAMERA, (48, 48), CameraFrame(ao_radius=radius))
    ao = read_texture(shared.device, compiled.output("ao"))[..., 0]
    r = Renderer(size=(48, 48), env=None, gpu=shared.gpu)
    aov = r.render(scene, camera=CAMERA, aovs=True).aovs
    floor = eroded(aov["coverage"] & (aov["position"][..., 1] < 1e-3), 1)
    ys, xs = np.nonzero(floor)
    pick = np.random.default_rng(1).choice(len(ys), 120, replace=False)
    P = aov["position"][ys[pick], xs[pick]].astype(np.float64)
    tris, _ = ref.world_triangles(scene)
    rng = np.random.default_rng(2)
    n_rays = 1024
    u = rng.random((n_rays, 2))
    d = np.stack([np.sqrt(u[:, 0]) * np.cos(2 * np.pi * u[:, 1]), np.sqrt(1 - u[:, 0]),
                  np.sqrt(u[:, 0]) * np.sin(2 * np.pi * u[:, 1])], 1)  # fmt: skip
    expected = np.empty(len(P))
    for i, p in enumerate(P):
        t, _ = ref.closest_hits(np.tile(p + np.array([0.0, 1e-4, 0.0]), (n_rays, 1)), d, tris)
        expected[i] = np.mean(t >= radius)
    got = ao[ys[pick], xs[pick]]
    near = expected < 0.95
    assert near.sum() > 10 and (~near).sum() > 10
    for group in (near, ~near):
        assert abs(got[group].mean() - expected[group].mean()) < 0.02
    assert np.abs(got - expected).max() < 0.15  # 256 rays: 4 sigma of the noise


def test_rt_reflections_on_a_mirror_equal_the_path_tracers_first_bounce(gpu) -> None:
    mirror = Material(base_color_factor=(0.9, 0.9, 0.9, 1.0), metallic_factor=1.0,
                      roughness_factor=0.0)  # fmt: skip
    lambert = Material(base_color_factor=(0.8, 0.4, 0.2, 1.0), metallic_factor=0.0,
                       specular=Specular(factor=0.0))  # fmt: skip
    scene = Scene()
    add_mesh(scene, plane(6.0, 6.0), mirror, np.eye(4))
    add_mesh(
        scene, box((1.0, 1.0, 1.0)), lambert, trs(t=(0.0, 0.9, -0.6), r=(0.0, 0.3, 0.0, 0.954))
    )
    add_light(
        scene,
        Light(LightType.DIRECTIONAL, intensity=3.0),
        light_matrix((0, 0, 0), (0.3, -1.0, -0.5)),
    )
    kw = dict(size=(48, 48), env=None, default_light="off", hdr_format="rgba32float", gpu=gpu)
    hybrid = Renderer(technique="deferred", reflections="rt", denoise=False, shadows="rt", **kw)
    frame = hybrid.render(scene, camera=CAMERA, hdr=True, aovs=True)
    pt = Renderer(technique="pathtrace", spp=32, max_bounces=2, **kw).render(
        scene, camera=CAMERA, hdr=True
    )
    assert frame.hdr is not None and pt.hdr is not None
    aov = frame.aovs
    on_mirror = eroded(aov["coverage"] & (aov["metallic"] > 0.5), 2)
    # Where the mirror shows the box (the sun's glint, a delta light's highlight that jittered
    # samples find and pixel centres miss, is left to the median).
    # Pixels straddling the reflected box's edges average differently (the path tracer's
    # samples are jittered over the pixel): erode by one.
    seen = eroded(on_mirror & (frame.hdr[..., 0] > 0.05), 1)
    assert seen.sum() > 30  # pixels where the mirror shows the box
    err = np.abs(frame.hdr[seen] - pt.hdr[seen]) / np.maximum(pt.hdr[seen], 0.05)
    assert np.median(err) < 0.02, np.quantile(err, [0.5, 0.9])
    assert np.quantile(err, 0.8) < 0.03, np.quantile(err, [0.5, 0.8, 0.9])


def test_rt_soft_shadows_of_a_sun_with_an_angular_radius(gpu) -> None:
    """A directional light of angular radius 0.12 rad: averaged over frames (each aims at
    other points of its cone), the floor's visibility equals the fraction of the cone that a
    float64 brute-force cast finds unoccluded, penumbra included."""
    radius = 0.12
    sun = Light(LightType.DIRECTIONAL, intensity=3.0, source_radius=radius)
    direction = np.array([0.3, -1.0, -0.2]) / np.linalg.norm([0.3, -1.0, -0.2])
    scene = box_scene(sun, light_matrix((0, 0, 0), direction))
    kw = dict(size=(40, 40), env=None, default_light="off", technique="deferred",
              hdr_format="rgba32float", gpu=gpu)  # fmt: skip
    lit = Renderer(shadows="off", **kw).render(scene, camera=CAMERA, hdr=True, aovs=True)
    soft = Renderer(shadows="rt", **kw)
    frames = 96
    mean = sum(soft.render(scene, camera=CAMERA, hdr=True).hdr for _ in range(frames)) / frames
    aov = lit.aovs
    floor = eroded(aov["coverage"] & (aov["position"][..., 1] < 1e-3), 1)
    # Near the box, where its shadow and penumbra fall.
    floor &= np.linalg.norm(aov["position"], axis=-1) < 1.6
    ratio = mean[..., 0][floor] / lit.hdr[..., 0][floor]
    # The cone's directions, uniform in solid angle (as sample_cone draws them).
    rng = np.random.default_rng(5)
    u = rng.random((4096, 2))  # shared by all pixels: enough that its error stays small
    cos_t = 1.0 - u[:, 0] * (1.0 - math.cos(radius))
    sin_t = np.sqrt(1.0 - cos_t**2)
    axis = -direction
    t1 = np.cross(axis, [0.0, 0.0, 1.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(axis, t1)
    phi = 2 * np.pi * u[:, 1]
    dirs = (np.cos(phi) * sin_t)[:, None] * t1 + (np.sin(phi) * sin_t)[:, None] * t2
    dirs += cos_t[:, None] * axis
    tris, _ = ref.world_triangles(scene)
    P = aov["position"][floor].astype(np.float64) + np.array([0.0, 1e-4, 0.0])
    expected = np.array([
        np.mean(~np.isfinite(ref.closest_hits(np.tile(p, (len(dirs), 1)), dirs, tris)[0]))
        for p in P
    ])  # fmt: skip
    penumbra = (expected > 0.05) & (expected < 0.95)
    assert penumbra.sum() > 15  # a soft edge several pixels wide
    err = np.abs(ratio - expected)
    # 96 frames of one ray: a binomial standard error of at most 0.05 per pixel.
    assert err.mean() < 0.02, err.mean()
    assert np.abs(ratio[penumbra].mean() - expected[penumbra].mean()) < 0.03


def test_rt_gi_converges_to_the_path_tracers_second_bounce(gpu) -> None:
    """Lambertian floor and box, a point light, no environment: direct light (rt shadows)
    plus one-bounce GI, averaged over frames, equals the path tracer with two scatterings."""
    white = Material(base_color_factor=(0.8, 0.8, 0.8, 1.0), metallic_factor=0.0,
                     specular=Specular(factor=0.0))  # fmt: skip
    red = Material(base_color_factor=(0.9, 0.2, 0.1, 1.0), metallic_factor=0.0,
                   specular=Specular(factor=0.0))  # fmt: skip
    scene = Scene()
    add_mesh(scene, plane(4.0, 4.0), white, np.eye(4))
    add_mesh(scene, box((0.8, 1.2, 0.8)), red, trs(t=(0.2, 0.6, -0.3)))
    add_light(scene, Light(LightType.POINT, intensity=6.0), translation((-0.8, 1.6, 0.6)))
    kw = dict(size=(32, 32), env=None, default_light="off", hdr_format="rgba32float",
              light_cutoff=1e-9, gpu=gpu)  # fmt: skip
    hybrid = Renderer(technique="deferred", shadows="rt", gi="rt", denoise=False, **kw)
    frames = 64
    mean = sum(hybrid.render(scene, camera=CAMERA, hdr=True).hdr for _ in range(frames)) / frames
    pt = (
        Renderer(technique="pathtrace", spp=96, max_bounces=2, **kw)
        .render(scene, camera=CAMERA, hdr=True)
        .hdr
    )
    from tests.test_path_trace import block_means

    a, b = block_means(mean, 4), block_means(pt, 4)
    np.testing.assert_allclose(a.mean(axis=(0, 1)), b.mean(axis=(0, 1)), rtol=0.03)
    np.testing.assert_allclose(a, b, rtol=0.08, atol=0.02 * float(b.max()))
