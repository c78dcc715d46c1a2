"""GTAO (render/passes/gtao.py): a floor meeting a wall at 90 degrees against the analytic
ambient occlusion of occluders within the radius, an open plane unoccluded, bent normals
leaning away from the wall, and AO applied to indirect light only."""

from __future__ import annotations

import math

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.render.passes.gtao import GtaoPass
from froxel.render.renderer import Renderer, read_aovs
from froxel.scene.camera import look_at
from froxel.scene.geometry import quad_xy
from froxel.scene.transforms import translation
from froxel.scene.types import Camera, CameraView, Light, LightType, Material, Scene
from tests.harness import add_light, add_mesh, light_matrix

RADIUS = 0.5
SIZE = (128, 128)
BORDER = 20  # pixels: occluders beyond the image's edge are unseen by a screen-space method


def rotation(axis: str, degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    i, j = {"x": (1, 2), "y": (2, 0)}[axis]
    m = np.eye(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def corner(wall: bool = True) -> Scene:
    """A floor (y = 0, x > 0) and, optionally, a wall (x = 0) facing +x."""
    scene = Scene()
    m = Material(base_color_factor=(0.8, 0.8, 0.8, 1.0), roughness_factor=1.0)
    add_mesh(scene, quad_xy(6.0, 6.0), m, translation((3.0, 0.0, 0.0)) @ rotation("x", -90))
    if wall:
        add_mesh(scene, quad_xy(6.0, 6.0), m, translation((0.0, 3.0, 0.0)) @ rotation("y", 90))
    return scene


def camera() -> CameraView:
    """Orthographic, from above and in front of the wall: the floor near the corner and the
    wall above it in view (in ortho every occluder within the radius is within the screen
    radius too)."""
    target = np.array([0.5, 0.3, 0.0])
    direction = np.array([1.0, 1.2, 0.8]) / np.linalg.norm([1.0, 1.2, 0.8])
    cam = Camera(type="orthographic", xmag=1.0, ymag=1.0, znear=0.1, zfar=30.0)
    return CameraView(cam, look_at(target + 10 * direction, target))


def analytic_visibility(d: np.ndarray, radius: float = RADIUS) -> np.ndarray:
    """Cosine-weighted visibility of a floor point at distance d from an infinite wall, for
    occluders within ``radius``: the wall hides the directions w with -w_x >= c = d / radius,
    whose cosine-weighted solid angle is pi/2 - c sqrt(1 - c^2) - asin(c)."""
    c = np.clip(np.asarray(d) / radius, 0.0, 1.0)
    return 1.0 - (np.pi / 2 - c * np.sqrt(1 - c * c) - np.arcsin(c)) / np.pi


def render_ao(scene: Scene, slices: int | None = None, steps: int | None = None):
    r = Renderer(size=SIZE, env="uniform:1,1,1", ao="gtao", ao_radius=RADIUS, default_light="off")
    if slices is not None:
        r.graph(aovs=True).replace("gtao", GtaoPass({"slices": slices, "steps": steps}))
    drawn = r.draw(scene, camera=camera(), aovs=True)
    ao = read_texture(r.gpu.device, drawn.texture("ao")).astype(np.float64)
    aovs = read_aovs(r.gpu.device, drawn.compiled)
    floor = aovs["coverage"] & (aovs["normal"][..., 1] > 0.99)
    inner = np.zeros(floor.shape, bool)
    inner[BORDER:-BORDER, BORDER:-BORDER] = True
    return ao, floor & inner, aovs["position"][..., 0].astype(np.float64)


def test_analytic_reference():
    """The formula's limits: half the hemisphere at the wall, nothing beyond the radius."""
    assert analytic_visibility(0.0) == pytest.approx(0.5)
    assert analytic_visibility(RADIUS) == pytest.approx(1.0)
    # Against a Monte Carlo integral of the definition.
    rng = np.random.default_rng(0)
    u = rng.uniform(size=(400000, 2))
    r, phi = np.sqrt(u[:, 0]), 2 * np.pi * u[:, 1]  # cosine-weighted hemisphere around +y
    w = np.stack([r * np.cos(phi), np.sqrt(1 - u[:, 0]), r * np.sin(phi)], axis=-1)
    for d in (0.1, 0.25):
        hit = (w[:, 0] < 0) & (d / np.maximum(-w[:, 0], 1e-12) <= RADIUS)
        assert 1 - hit.mean() == pytest.approx(analytic_visibility(d), abs=3e-3)


def test_gtao_floor_against_a_wall_matches_the_analytic_value():
    """Converged (8 slices x 32 steps): within 0.04 on every floor pixel from 0.05 to 0.5
    (the radius) away from the wall; with the defaults (2 slices x 8 steps, the 4x4 pattern
    averaged) each distance band's mean within 0.05."""
    ao, floor, x = render_ao(corner(), slices=8, steps=32)
    near = floor & (x > 0.05) & (x < RADIUS)
    assert near.sum() > 1000
    np.testing.assert_allclose(ao[..., 3][near], analytic_visibility(x[near]), atol=0.04)
    ao, floor, x = render_ao(corner())
    for lo in np.arange(0.05, RADIUS, 0.1):
        band = floor & (x > lo) & (x < lo + 0.1)
        assert ao[..., 3][band].mean() == pytest.approx(
            analytic_visibility(x[band]).mean(), abs=0.05
        ), f"band {lo:.2f}"
    # The bent normal leans away from the wall (+x), still mostly up.
    bent = ao[..., :3][floor & (x > 0.05) & (x < 0.25)].mean(axis=0)
    assert bent[0] > 0.15 and bent[1] > 0.8


def test_no_ao_on_an_open_plane():
    ao, floor, _ = render_ao(corner(wall=False))
    assert floor.sum() > 5000
    assert ao[..., 3][floor].min() > 0.97 and ao[..., 3][floor].mean() > 0.98
    np.testing.assert_allclose(ao[..., :3][floor].mean(axis=0), (0.0, 1.0, 0.0), atol=0.03)


def test_ao_scales_indirect_light_only():
    """In a uniform environment (irradiance the same for every normal) AO scales the floor's
    radiance by the visibility; a directional light's direct light it leaves alone."""
    scene = corner()
    cam = camera()
    ibl = Renderer(size=SIZE, env="uniform:1,1,1", default_light="off", hdr_format="rgba32float")
    plain = ibl.render(scene, camera=cam, hdr=True).hdr
    ibl.ao = "gtao"
    occluded = ibl.render(scene, camera=cam, hdr=True).hdr
    ao, floor, _ = render_ao(scene)
    np.testing.assert_allclose(occluded[floor], plain[floor] * ao[..., 3][floor, None], rtol=3e-3)
    direct = corner()
    add_light(
        direct, Light(LightType.DIRECTIONAL, intensity=3.0), light_matrix((0, 5, 0), (1, -2, -0.5))
    )
    r = Renderer(size=SIZE, env=None, hdr_format="rgba32float")
    without = r.render(direct, camera=cam, hdr=True).hdr
    r.ao = "gtao"
    with_ao = r.render(direct, camera=cam, hdr=True).hdr
    np.testing.assert_allclose(with_ao, without, rtol=1e-5, atol=1e-6)


def test_one_ao_option_picks_screen_space_or_ray_traced():
    """--ao gtao adds the GTAO passes, --ao rt main's ray-traced AO effect (never both); GTAO
    with ray-traced reflections or GI (whose indirect light has its own occlusion) is refused."""
    for technique in ("forward", "deferred"):
        gtao = Renderer(size=(8, 8), technique=technique, ao="gtao").graph()
        rt = Renderer(size=(8, 8), technique=technique, ao="rt").graph()
        assert "gtao" in gtao.passes and "rt_effects" not in gtao.passes
        assert "rt_effects" in rt.passes and "gtao" not in rt.passes
    with pytest.raises(ValueError, match="does not combine"):
        Renderer(size=(8, 8), ao="gtao", gi="rt")


def test_gtao_and_ray_traced_ao_agree() -> None:
    """--ao gtao and --ao rt darken the floor by the same visibility: in a uniform environment
    each renders plain radiance times its AO, so per distance band from the wall the two
    ratios agree with each other and with the analytic value (0.05; rt AO is one ray per
    pixel and frame, the bands average ~1,000 pixels)."""
    scene, cam = corner(), camera()
    ratios = {}
    for ao in ("off", "gtao", "rt"):
        r = Renderer(size=SIZE, env="uniform:1,1,1", default_light="off", ao=ao,
                     ao_radius=RADIUS, hdr_format="rgba32float")  # fmt: skip
        ratios[ao] = r.render(scene, camera=cam, hdr=True).hdr[..., 1].astype(np.float64)
    _, floor, x = render_ao(scene)
    for lo in np.arange(0.05, RADIUS + 0.1, 0.1):
        band = floor & (x > lo) & (x < lo + 0.1)
        assert band.sum() > 200, f"band {lo:.2f}"
        gtao = (ratios["gtao"][band] / ratios["off"][band]).mean()
        rt = (ratios["rt"][band] / ratios["off"][band]).mean()
        want = analytic_visibility(x[band]).mean()
        assert rt == pytest.approx(gtao, abs=0.05), f"band {lo:.2f}"
        assert rt == pytest.approx(want, abs=0.05), f"band {lo:.2f}"


@pytest.mark.parametrize("raster", ["hardware", "compute"])
def test_visibility_techniques_apply_gtao(raster: str):
    """The visibility technique (ids from hardware raster or the compute rasteriser, whose
    depth is copied into a depth texture for GTAO) scales its indirect light by the GTAO of
    the same depth as forward's, before the resolve shades."""
    scene, cam = corner(), camera()
    r = Renderer(
        size=SIZE,
        env="uniform:1,1,1",
        default_light="off",
        hdr_format="rgba32float",
        technique="visibility",
        raster=raster,
    )
    if r.raster_mode != raster:
        pytest.skip(f"this adapter ({r.gpu.name}) has no 64-bit atomics")
    plain = r.render(scene, camera=cam, hdr=True).hdr
    r.ao = "gtao"
    assert "gtao" in r.graph().passes
    occluded = r.render(scene, camera=cam, hdr=True).hdr
    ao, floor, _ = render_ao(scene)
    assert ao[..., 3][floor].min() < 0.7  # the corner's occlusion is in the test
    np.testing.assert_allclose(occluded[floor], plain[floor] * ao[..., 3][floor, None], rtol=5e-3)
