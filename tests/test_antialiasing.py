"""Antialiasing (docs/camera.md): supersampling against a box-downsampled render at 4x the
resolution, TAA's convergence for a static camera, the velocity buffer and AOV against the
analytic screen-space motion, and how much FXAA, SMAA and MSAA reduce the edge error against
a supersampled reference."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest

from froxel.app.cli import build_parser, samples_per_pixel
from froxel.errors import UsageError
from froxel.gpu.resources import read_texture
from froxel.render.passes.taa import supersample_offsets, taa_jitter
from froxel.render.renderer import PATH_SPP, Renderer
from froxel.render.techniques import FORWARD_TECHNIQUES
from froxel.scene.camera import look_at
from froxel.scene.geometry import quad_xy
from froxel.scene.transforms import translation
from froxel.scene.types import Camera, CameraView, Material, Scene
from tests.harness import add_mesh, orthographic_view
from tests.reference.tonemap import srgb_to_linear

HALF = 2.0  # the orthographic camera's half height: world units
CAMERA = orthographic_view((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), HALF, up=(0.0, 1.0, 0.0))


def rotation_z(degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


def emissive(level: float = 1.0) -> Material:
    """Black base colour, no lights: radiance = emission, exactly."""
    return Material(base_color_factor=(0.0, 0.0, 0.0, 1.0), emissive_factor=(level,) * 3)


def edges_scene() -> Scene:
    """Slanted quads with long edges at a few angles, on black."""
    scene = Scene()
    add_mesh(scene, quad_xy(1.6, 1.2), emissive(1.0), translation((-0.6, 0.5, 0)) @ rotation_z(7))
    add_mesh(scene, quad_xy(1.2, 1.2), emissive(0.6), translation((0.9, -0.6, 0)) @ rotation_z(31))
    return scene


def thin_scene() -> Scene:
    """The edges plus bars a pixel or less wide at 64 px: what aliasing breaks into dashes."""
    scene = edges_scene()
    for k, (width, angle) in enumerate([(0.06, 3.0), (0.04, 62.0), (0.03, -24.0)]):
        m = translation((-1.2 + 1.2 * k, -1.2, 0.1)) @ rotation_z(angle)
        add_mesh(scene, quad_xy(width, 1.6), emissive(0.8), m)
    return scene


def renderer(size: tuple[int, int], **kwargs: object) -> Renderer:
    kwargs.setdefault("hdr_format", "rgba32float")
    return Renderer(
        size=size,
        env=None,
        default_light="off",
        background="color:0,0,0",
        tonemap="none",
        **kwargs,  # type: ignore[arg-type]
    )


# The raster techniques TAA, supersampling and the velocity buffer are tested with: forward,
# and the visibility technique with hardware ids and with the compute rasteriser.
RASTERS = pytest.mark.parametrize(
    "raster",
    [{}, {"technique": "visibility"}, {"technique": "visibility", "raster": "compute"}],
    ids=["forward", "visibility", "visibility-compute"],
)


def raster_renderer(size: tuple[int, int], raster: dict[str, str], **kwargs: object) -> Renderer:
    """``renderer`` with a RASTERS case (skipped where the adapter lacks 64-bit atomics)."""
    r = renderer(size, **raster, **kwargs)
    if r.raster_mode != raster.get("raster", "hardware"):
        pytest.skip(f"this adapter ({r.gpu.name}) has no 64-bit atomics")
    return r


def edge_on_scene() -> Scene:
    """The slanted quads and a plane seen almost edge-on (tilted 87 degrees from facing the
    camera): a sliver a few pixels thick, lit and textured nowhere, all edge."""
    scene = edges_scene()
    tilt = np.eye(4)
    c, s = math.cos(math.radians(87.0)), math.sin(math.radians(87.0))
    tilt[1:3, 1:3] = [[c, -s], [s, c]]
    m = translation((0.0, -1.3, 0.0)) @ rotation_z(4.0) @ tilt
    add_mesh(scene, quad_xy(3.4, 3.0), emissive(0.9), m)
    return scene


@RASTERS
def test_supersampling_equals_a_box_downsampled_render_at_4x(raster: dict[str, str]):
    """--spp 16 (a 4x4 grid of jittered frames) is the mean of the 16 pixels of a render at
    4x the resolution: the same sample positions, on slanted edges and a plane seen edge-on.
    Pixels differ only where a sample lies on an edge to float precision (1/16 each). The
    jitter reaches the visibility raster and the compute rasteriser too."""
    scene = edge_on_scene()
    fine = raster_renderer((192, 192), raster).render(scene, camera=CAMERA, hdr=True).hdr
    assert fine is not None
    box = fine.reshape(48, 4, 48, 4, 3).mean(axis=(1, 3))
    ssaa = raster_renderer((48, 48), raster, spp=16).render(scene, camera=CAMERA, hdr=True).hdr
    assert ssaa is not None
    diff = np.abs(ssaa - box)
    assert diff.max() <= 1.0 / 16 + 1e-5
    assert (diff > 1e-5).mean() < 0.01
    edge = (box > 0.01) & (box < 0.59)
    assert edge.sum() > 100  # partly covered pixels: the test sees the antialiasing
    np.testing.assert_allclose(ssaa.mean(), box.mean(), rtol=1e-3)


def test_supersample_offsets():
    """Square counts are grids of cell centres (exact box filters); others Halton (2, 3)."""
    grid = supersample_offsets(16)
    assert grid.shape == (16, 2)
    np.testing.assert_allclose(np.unique(grid[:, 0]), [-0.375, -0.125, 0.125, 0.375])
    halton = supersample_offsets(5)
    np.testing.assert_allclose(halton[0], (0.0, 1 / 3 - 0.5))
    assert np.all(np.abs(halton) < 0.5)


def test_taa_converges_for_a_static_camera():
    """After 16 frames a static view's TAA image is the mean of its 16 jittered frames (the
    history is reprojected in place, weighted 1/n, and the neighbourhood clamp lets the mean
    through); and so within the jitter patterns' difference of the 16-sample supersampled
    image."""
    scene = edges_scene()
    size = (48, 48)
    plain = renderer(size)
    frames = []
    for k in range(16):
        drawn = plain.draw(scene, camera=CAMERA, jitter=taa_jitter(k))
        frames.append(read_texture(plain.gpu.device, drawn.texture("radiance"))[..., :3])
    mean = np.mean(frames, axis=0) / drawn.exposure
    taa = renderer(size, aa="taa")
    for _ in range(16):
        drawn = taa.draw(scene, camera=CAMERA)
    resolved = read_texture(taa.gpu.device, drawn.texture("radiance"))[..., :3] / drawn.exposure
    # float16 history: 1e-3 relative, accumulated over 16 blends.
    np.testing.assert_allclose(resolved, mean, atol=4e-3)
    ssaa = renderer(size, spp=16).render(scene, camera=CAMERA, hdr=True).hdr
    assert np.abs(resolved - ssaa).mean() < 4e-3
    assert np.abs(resolved - ssaa).max() < 0.2
    # And it keeps converging: 16 more frames stay at the mean.
    for _ in range(16):
        drawn = taa.draw(scene, camera=CAMERA)
    later = read_texture(taa.gpu.device, drawn.texture("radiance"))[..., :3] / drawn.exposure
    assert np.abs(later - mean).mean() < 2e-3


def test_velocity_aov_of_a_moving_object():
    """An object moved by (dx, dy) world units between frames, seen by a still orthographic
    camera, moves (dx, -dy) * pixels per unit on screen (y down); the background did not
    move. The velocity AOV is at pixel centres whatever the AA mode."""
    scene = Scene()
    node = add_mesh(scene, quad_xy(1.0, 1.0), emissive(), np.eye(4))
    size = (64, 64)
    px_per_unit = size[1] / (2 * HALF)
    for aa in ("none", "taa"):
        r = renderer(size, aa=aa)
        r.render(scene, camera=CAMERA)
        scene.nodes[node].matrix = translation((0.3, -0.2, 0.0))
        r.gpu_scene(scene).update_transforms()
        frame = r.render(scene, camera=CAMERA, aovs=True)
        covered = frame.aovs["coverage"]
        assert covered.sum() > 200
        v = frame.aovs["velocity"]
        np.testing.assert_allclose(
            v[covered],
            np.broadcast_to((0.3 * px_per_unit, 0.2 * px_per_unit), v[covered].shape),
            atol=1e-3,
        )
        assert np.all(v[~covered] == 0.0)
        # A still frame after: nothing moves any more.
        frame = r.render(scene, camera=CAMERA, aovs=True)
        np.testing.assert_allclose(frame.aovs["velocity"], 0.0, atol=1e-4)
        scene.nodes[node].matrix = np.eye(4)


def test_velocity_aov_follows_a_gltf_pose():
    """A node translated by a glTF animation (Scene.set_time) moves on screen by its
    translation between the two poses; measured from a previous camera instead, the motion is
    the camera's alone (objects at rest)."""
    from froxel.scene.animation import Animation, AnimationSampler, Channel, Path
    from froxel.scene.types import TRS

    scene = Scene()
    node = add_mesh(scene, quad_xy(1.0, 1.0), emissive(), np.eye(4))
    scene.nodes[node].trs = TRS()
    keys = np.array([0.0, 1.0])
    moves = np.array([[0.0, 0.0, 0.0], [0.4, 0.2, 0.0]], np.float32)
    scene.animations.append(
        Animation([AnimationSampler(keys, moves)], [Channel(0, node, Path.TRANSLATION)])
    )
    size = (64, 64)
    px_per_unit = size[1] / (2 * HALF)
    r = renderer(size)
    scene.set_time(0.0)
    r.render(scene, camera=CAMERA)
    scene.set_time(0.5)  # halfway: moved by (0.2, 0.1)
    frame = r.render(scene, camera=CAMERA, aovs=True)
    covered = frame.aovs["coverage"]
    assert covered.sum() > 200
    expected = (0.2 * px_per_unit, -0.1 * px_per_unit)  # world +y is up the screen: y < 0
    v = frame.aovs["velocity"][covered]
    np.testing.assert_allclose(v, np.broadcast_to(expected, v.shape), atol=1e-3)
    scene.set_time(1.0)
    at_rest = r.render(scene, camera=CAMERA, aovs=True, previous_camera=CAMERA)
    np.testing.assert_allclose(at_rest.aovs["velocity"], 0.0, atol=1e-4)


@pytest.mark.parametrize("technique", ["forward", "deferred", "visibility"])
def test_velocity_aov_follows_morphed_vertices(technique: str):
    """Vertices a morph target moves, under a node at rest: each pixel moves by the target's
    displacement times the change of weight, which differs across the quad (a shear). Skins
    take the same path (the deformed vertices before the pose, deform.py). A frame without a
    new pose has no motion left."""
    from froxel.scene.types import MorphTarget

    size = (64, 64)
    px_per_unit = size[1] / (2 * HALF)
    scene = Scene()
    quad = quad_xy(1.0, 1.0)
    x = quad.positions[:, 0].astype(np.float64)
    shear = np.stack([0.4 + 0.0 * x, 0.6 * x, 0.0 * x], axis=1)  # dx 0.4, dy 0.6 x
    quad.targets = [MorphTarget(positions=shear.astype(np.float32))]
    node = add_mesh(scene, quad, emissive(), np.eye(4))
    scene.nodes[node].weights = np.array([0.0])
    r = renderer(size, technique=technique)
    r.render(scene, camera=CAMERA)
    scene.nodes[node].weights = np.array([0.5])
    scene.transforms_version += 1
    frame = r.render(scene, camera=CAMERA, aovs=True)
    covered = frame.aovs["coverage"]
    assert covered.sum() > 200
    # A pixel's surface point now (position AOV) came from x (the shear keeps x - 0.2).
    px = frame.aovs["position"][..., 0].astype(np.float64)[covered]
    rest_x = px - 0.5 * 0.4
    expected = np.stack([np.full_like(rest_x, 0.2), -0.3 * rest_x], axis=1) * px_per_unit
    np.testing.assert_allclose(frame.aovs["velocity"][covered], expected, atol=2e-2)
    still = r.render(scene, camera=CAMERA, aovs=True)
    np.testing.assert_allclose(still.aovs["velocity"], 0.0, atol=1e-4)


def test_velocity_aov_follows_skinned_vertices():
    """A quad skinned to one joint, its own node at rest: moving the joint by (dx, dy) moves
    every pixel by (dx, -dy) * pixels per unit; the next frame without a new pose is still."""
    from froxel.scene.animation import Skin
    from froxel.scene.types import Node

    size = (64, 64)
    px_per_unit = size[1] / (2 * HALF)
    scene = Scene()
    quad = quad_xy(1.0, 1.0)
    n = len(quad.positions)
    quad.joints = [np.tile(np.uint16([0, 0, 0, 0]), (n, 1))]
    quad.joint_weights = [np.tile(np.float32([1, 0, 0, 0]), (n, 1))]
    joint = scene.add_node(Node(matrix=np.eye(4)))
    node = add_mesh(scene, quad, emissive(), np.eye(4))
    scene.skins.append(Skin([joint], np.eye(4)[None]))
    scene.nodes[node].skin = 0
    r = renderer(size)
    r.render(scene, camera=CAMERA)
    scene.nodes[joint].matrix = translation((0.4, 0.2, 0.0))
    scene.transforms_version += 1
    frame = r.render(scene, camera=CAMERA, aovs=True)
    covered = frame.aovs["coverage"]
    assert covered.sum() > 200
    v = frame.aovs["velocity"][covered]
    np.testing.assert_allclose(
        v, np.broadcast_to((0.4 * px_per_unit, -0.2 * px_per_unit), v.shape), atol=1e-3
    )
    still = r.render(scene, camera=CAMERA, aovs=True)
    np.testing.assert_allclose(still.aovs["velocity"], 0.0, atol=1e-4)


@RASTERS
def test_velocity_buffer_of_a_moving_camera_removes_the_jitter(raster: dict[str, str]):
    """A perspective camera that moves: every pixel's velocity is where its surface point
    projected last frame, computed in numpy from the position AOV and both cameras; TAA's
    velocity buffer (jittered frames) holds the same motion, the jitter removed, from the
    depth of whichever raster drew the frame."""
    scene = edges_scene()
    add_mesh(scene, quad_xy(8.0, 8.0), emissive(0.2), translation((0, 0, -1.0)))
    size = (48, 40)
    cam0 = CameraView(
        Camera(yfov=math.radians(50.0), znear=0.1), look_at((0.3, 0.2, 5.0), (0, 0, 0))
    )
    cam1 = CameraView(cam0.camera, look_at((0.1, 0.35, 4.8), (0.05, 0, 0)))
    r = raster_renderer(size, raster, aa="taa")
    r.draw(scene, camera=cam0)
    drawn = r.draw(scene, camera=cam1, aovs=True)
    from froxel.render.renderer import read_aovs
    from froxel.render.view import View

    aovs = read_aovs(r.gpu.device, drawn.compiled)
    covered = aovs["coverage"]
    P = aovs["position"][covered].astype(np.float64)

    def pixels(cam: CameraView) -> np.ndarray:
        v = View.from_camera(cam, size)
        clip = np.c_[P, np.ones(len(P))] @ v.view_proj.T
        ndc = clip[:, :2] / clip[:, 3:]
        return np.c_[(ndc[:, 0] + 1) * 0.5 * size[0], (1 - ndc[:, 1]) * 0.5 * size[1]]

    expected = pixels(cam1) - pixels(cam0)
    assert np.abs(expected).max() > 1.0  # the camera moved by pixels
    np.testing.assert_allclose(aovs["velocity"][covered], expected, atol=2e-3)
    buffer = read_texture(r.gpu.device, drawn.texture("velocity_buffer"))[..., :2]
    # The buffer's samples are jittered: compare where a pixel's neighbourhood is one surface.
    inner = covered & np.roll(covered, 1, 0) & np.roll(covered, -1, 0)
    inner &= np.roll(covered, 1, 1) & np.roll(covered, -1, 1)
    full = np.zeros((*size[::-1], 2))
    full[covered] = expected
    err = np.abs(buffer[inner] - full[inner])
    assert np.median(err) < 0.02 and np.percentile(err, 95) < 0.1


# --- edge error of the single-frame filters ---------------------------------------------------

SIZE = (64, 64)


@pytest.fixture(scope="module")
def reference() -> np.ndarray:
    """The 64-sample (8x8 grid) supersampled display image in linear light."""
    frame = renderer(SIZE, spp=64).render(thin_scene(), camera=CAMERA)
    return srgb_to_linear(frame.image[..., :3] / 255.0)


def edge_error(image: np.ndarray, reference: np.ndarray) -> float:
    """Mean absolute error in linear light over the pixels the reference has partly covered."""
    linear = srgb_to_linear(image[..., :3] / 255.0)
    lum = reference.mean(axis=-1)
    edges = np.abs(lum[..., None] - np.array([0.0, 0.6, 0.8, 1.0])).min(axis=-1) > 0.02
    return float(np.abs(linear - reference)[edges].mean())


def flat(image: np.ndarray) -> np.ndarray:
    """Pixels whose 5x5 neighbourhood has a single colour (no edge within 2 pixels)."""
    lum = image[..., :3].astype(int).sum(axis=-1)
    padded = np.pad(lum, 2, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, (5, 5))
    return windows.max(axis=(-1, -2)) == windows.min(axis=(-1, -2))


@pytest.mark.parametrize(("aa", "factor"), [("fxaa", 1.5), ("smaa", 1.7), ("msaa", 2.5)])
def test_post_filters_and_msaa_reduce_the_edge_error(reference, aa: str, factor: float):
    """Against the 64-sample image, on thin bars and slanted edges, in linear light: FXAA
    at least 1.5 times less error than one sample per pixel, SMAA 1.7 times, MSAA 4x 2.5
    times (measured: 1.8, 2.1 and 3.1)."""
    scene = thin_scene()
    aliased = renderer(SIZE).render(scene, camera=CAMERA).image
    fmt = "rgba16float" if aa == "msaa" else "rgba32float"
    filtered = renderer(SIZE, aa=aa, hdr_format=fmt).render(scene, camera=CAMERA).image
    e0, e1 = edge_error(aliased, reference), edge_error(filtered, reference)
    assert e1 * factor <= e0, f"{aa}: edge error {e1:.4f} vs {e0:.4f} without"
    # Away from edges the filters change nothing.
    inner = flat(aliased)
    assert inner.sum() > 1000
    assert np.abs(filtered[..., :3].astype(int) - aliased[..., :3])[inner].max() <= 1


@pytest.mark.parametrize(("samples", "factor"), [(2, 1.5), (4, 2.5), (8, 4.0)])
def test_msaa_sample_counts(reference, samples: int, factor: float):
    """More samples, less error (every forward technique alike); deferred and visibility
    techniques refuse MSAA, and so does an adapter for a count it cannot multisample at
    (WebGPU guarantees 4; lavapipe has only 4)."""
    scene = thin_scene()
    e0 = edge_error(renderer(SIZE).render(scene, camera=CAMERA).image, reference)
    r = renderer(SIZE, hdr_format="rgba16float")
    r.aa, r.msaa_samples = "msaa", samples
    if not r.shared.msaa_supported(samples):
        with pytest.raises(ValueError, match=f"cannot multisample at {samples}"):
            r.render(scene, camera=CAMERA)
        return
    e = edge_error(r.render(scene, camera=CAMERA).image, reference)
    assert e * factor <= e0
    for technique in FORWARD_TECHNIQUES[1:]:
        r.technique = technique
        image = r.render(scene, camera=CAMERA).image
        assert edge_error(image, reference) == pytest.approx(e, rel=0.05)
    for technique in ("deferred", "visibility", "visibility-clustered"):
        r.technique = technique
        with pytest.raises(ValueError, match="forward technique"):
            r.render(scene, camera=CAMERA)


def test_msaa_composites_the_background_by_coverage():
    """An edge pixel half covered by a black surface over a white background is grey (the
    resolved coverage lets the background through), not black."""
    scene = Scene()
    add_mesh(scene, quad_xy(2.0, 8.0), emissive(0.0), translation((-1.0, 0, 0)) @ rotation_z(5))
    r = renderer((32, 32), aa="msaa", hdr_format="rgba16float")
    r.background = "color:1,1,1"
    hdr = r.render(scene, camera=CAMERA, hdr=True).hdr
    assert hdr is not None
    partial = (hdr[..., 0] > 0.05) & (hdr[..., 0] < 0.95)
    assert partial.sum() >= 20
    np.testing.assert_allclose(hdr[partial].std(axis=-1), 0.0, atol=1e-6)  # grey


def test_cli_spp_defaults_and_conflicts():
    """froxel render supersamples 4 frames unless told; --aa none is one sample; --spp with
    --aa none is an error; taa renders 16 frames by default; the path tracer's --spp is its
    samples per pixel (64 by default: Renderer's PATH_SPP), whatever --aa."""
    parser = build_parser()

    def args(*argv: str) -> argparse.Namespace:
        return parser.parse_args(["render", "builtin:spheres", "-o", "x.png", *argv])

    def spp(*argv: str) -> int | None:
        return samples_per_pixel(args(*argv))

    assert spp() == 4
    assert spp("--spp", "9") == 9
    assert spp("--aa", "none") == 1
    assert spp("--aa", "fxaa") == 1
    assert spp("--aa", "taa") == 16
    assert spp("--aa", "msaa", "--spp", "4") == 4
    with pytest.raises(UsageError, match="aa none"):
        spp("--aa", "none", "--spp", "4")
    with pytest.raises(SystemExit):  # argparse: the range is 1..2^20
        spp("--spp", "0")
    assert spp("--technique", "pathtrace") is None
    assert spp("--technique", "pathtrace", "--aa", "none", "--spp", "8") == 8
    assert Renderer(size=(8, 8), technique="pathtrace").samples_per_pixel == PATH_SPP
    assert Renderer(size=(8, 8)).samples_per_pixel == 1


@RASTERS
def test_taa_reprojects_a_moving_object_without_ghosts(raster: dict[str, str]):
    """A bright square moving 6 pixels a frame over a wall: TAA reprojects its history along
    the velocity buffer (the square stays solid) and drops it where the wall reappears
    (disocclusion, neighbourhood clipping): no trail behind the square."""
    scene = Scene()
    add_mesh(scene, quad_xy(8.0, 8.0), emissive(0.2), translation((0, 0, -0.5)))
    square = add_mesh(scene, quad_xy(1.0, 1.0), emissive(1.0), np.eye(4))
    size = (64, 64)
    px_per_unit = size[1] / (2 * HALF)
    step = 6.0 / px_per_unit
    r = raster_renderer(size, raster, aa="taa")
    plain = renderer(size)
    for k in range(8):
        scene.nodes[square].matrix = translation((-1.5 + step * k, 0.0, 0.0))
        r.gpu_scene(scene).update_transforms()
        drawn = r.draw(scene, camera=CAMERA)
    resolved = read_texture(r.gpu.device, drawn.texture("radiance"))[..., :3] / drawn.exposure
    truth = plain.render(scene, camera=CAMERA, hdr=True).hdr
    assert truth is not None
    # Inside the square (a pixel in from its edges) and on the wall it left (more than a
    # pixel away from where it is now), TAA shows what one frame does.
    square_now = truth[..., 0] > 0.9
    inner = square_now & np.roll(square_now, 2, 1) & np.roll(square_now, -2, 1)
    assert inner.sum() > 60
    np.testing.assert_allclose(resolved[inner], truth[inner], atol=0.05)
    left_behind = np.zeros(square_now.shape, bool)
    ys, xs = np.nonzero(square_now)
    left_behind[ys.min() + 2 : ys.max() - 1, max(xs.min() - 24, 0) : xs.min() - 2] = True
    assert left_behind.sum() > 200
    assert np.abs(resolved[left_behind] - truth[left_behind]).max() < 0.05


# --- with main's transparency and ray tracing -----------------------------------------------


def _mean_radiance(r: Renderer, scene: Scene) -> np.ndarray:
    hdr = r.render(scene, hdr=True).hdr
    assert hdr is not None and np.isfinite(hdr).all()
    return hdr.reshape(-1, 3).mean(axis=0)


@pytest.mark.parametrize("transparency", ["sorted", "oit", "exact"])
def test_every_aa_mode_composites_transparent_surfaces(transparency: str):
    """builtin:glass (alpha-blended panes, transmission) in every AA mode and transparency
    mode: finite, and the image's mean radiance within 3 % of the single-sample image's
    (antialiasing moves light between pixels, it does not make any)."""
    from froxel.scene.builtin import glass

    scene = glass(n_lights=4)
    size = (48, 32)
    kw: dict[str, object] = {"transparency": transparency, "env": "uniform:0.5,0.5,0.5"}
    base = _mean_radiance(Renderer(size=size, aa="none", **kw), scene)  # type: ignore[arg-type]
    for aa, spp in [("none", 4), ("fxaa", 1), ("smaa", 1), ("taa", 4), ("msaa", 1)]:
        r = Renderer(size=size, aa=aa, spp=spp, **kw)  # type: ignore[arg-type]
        np.testing.assert_allclose(_mean_radiance(r, scene), base, rtol=0.03, err_msg=aa)


def test_aa_with_ray_traced_effects_and_the_path_tracer():
    """The hybrid technique (rt shadows and AO) in every AA mode keeps the single-sample
    image's mean radiance; the path tracer accumulates by itself: with aa="taa" it renders
    exactly the image of aa="none" (no jitter, no TAA resolve), and FXAA only filters its
    display image."""
    from froxel.scene.builtin import load_builtin

    scene = load_builtin("cornell")
    size = (32, 32)
    kw: dict[str, object] = {"shadows": "rt", "ao": "rt", "denoise": False}
    base = _mean_radiance(Renderer(size=size, aa="none", **kw), scene)  # type: ignore[arg-type]
    # MSAA shades an edge pixel's fragments at its centre, extrapolated past the triangle:
    # there a shadow ray may start behind the neighbouring wall (docs/camera.md), which at
    # 32 px darkens the box by about 4 %.
    for aa, spp, rtol in [("none", 4, 0.03), ("fxaa", 1, 0.03), ("taa", 4, 0.03),
                          ("msaa", 1, 0.06)]:  # fmt: skip
        r = Renderer(size=size, aa=aa, spp=spp, **kw)  # type: ignore[arg-type]
        np.testing.assert_allclose(_mean_radiance(r, scene), base, rtol=rtol, err_msg=aa)
    r = Renderer(size=size, aa="msaa", ao="rt", denoise=False)
    ao_only = Renderer(size=size, ao="rt", denoise=False)
    np.testing.assert_allclose(_mean_radiance(r, scene), _mean_radiance(ao_only, scene), rtol=0.02)
    traced = {"technique": "pathtrace", "spp": 4, "max_bounces": 2}
    plain = Renderer(size=size, aa="none", **traced).render(scene, hdr=True)  # type: ignore[arg-type]
    taa = Renderer(size=size, aa="taa", **traced)  # type: ignore[arg-type]
    assert "taa" not in taa.graph().passes and "accumulate" not in taa.graph().passes
    np.testing.assert_array_equal(taa.render(scene, hdr=True).hdr, plain.hdr)
    fxaa = Renderer(size=size, aa="fxaa", **traced).render(scene, hdr=True)  # type: ignore[arg-type]
    np.testing.assert_array_equal(fxaa.hdr, plain.hdr)
    assert not np.array_equal(fxaa.image, plain.image)
