"""Transparency and transmission end to end (docs/transparency.md): stacks of alpha-blended
panes against float64 composites of tests/reference/transparency.py in every mode, order
independence, per-triangle sorting, double-sided back faces first, the exact mode's fallbacks,
the same transparent result in every technique, alpha MASK in every pass, and
KHR_materials_transmission / _volume / _ior through slabs of known thickness and roughness.

The panes of the compositing tests emit known radiance and reflect nothing (black base colour,
no lights, no environment), so each is a layer of exactly (alpha x emission, alpha) over a
known background colour, seen by an orthographic camera down -Z (view depth 5 - z). HDR goes
to an rgba32float target; errors are relative per pixel and channel in linear HDR.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re

import numpy as np
import pytest

from froxel.gpu.layouts import CONSTANTS
from froxel.gpu.resources import read_texture
from froxel.render.renderer import Renderer
from froxel.render.techniques import RASTER_TECHNIQUES
from froxel.scene.builtin import load_builtin
from froxel.scene.geometry import box, plane, quad_xy, uv_sphere
from froxel.scene.transforms import translation, trs
from froxel.scene.types import (
    AlphaMode,
    Image,
    Light,
    LightType,
    Material,
    Primitive,
    Sampler,
    Scene,
    Texture,
    TextureRef,
    Transmission,
    Volume,
)
from tests.harness import (
    add_light,
    add_mesh,
    eroded,
    map_rows,
    orthographic_view,
    relative_error,
)
from tests.reference import brdf as ref_brdf
from tests.reference import transparency as ref

pytestmark = pytest.mark.image

SIZE = (64, 48)
HALF_HEIGHT = 1.0  # orthographic half extent in y (x: times the aspect)
EYE_Z = 5.0
BACKGROUND = np.array([0.2, 0.3, 0.45])
MODES = ("sorted", "oit", "exact")
LAYERS = CONSTANTS["TRANSPARENCY_LAYERS"]
assert LAYERS == ref.LAYERS


def front_view():
    return orthographic_view((0.0, 0.0, EYE_Z), (0.0, 0.0, 0.0), HALF_HEIGHT, up=(0.0, 1.0, 0.0))


def renderer(mode: str = "sorted", **kw) -> Renderer:
    settings = {
        "size": SIZE,
        "env": None,
        "background": "color:{},{},{}".format(*BACKGROUND),
        "default_light": "off",
        "hdr_format": "rgba32float",
        "tonemap": "none",
        "transparency": mode,
    }
    return Renderer(**(settings | kw))


def pixel_centres() -> tuple[np.ndarray, np.ndarray]:
    """World x, y of every pixel centre of the front view, (H, W) each."""
    w, h = SIZE
    x = ((np.arange(w) + 0.5) / w * 2 - 1) * HALF_HEIGHT * w / h
    y = (1 - (np.arange(h) + 0.5) / h * 2) * HALF_HEIGHT
    return np.meshgrid(x, y)


@dataclasses.dataclass(frozen=True)
class Pane:
    """An emitting, alpha-blended quad facing the camera."""

    center: tuple[float, float, float]
    size: tuple[float, float]
    emission: tuple[float, float, float]
    alpha: float

    def material(self, **kw) -> Material:
        return Material(
            base_color_factor=(0.0, 0.0, 0.0, self.alpha),
            metallic_factor=0.0,
            roughness_factor=1.0,
            emissive_factor=self.emission,
            alpha_mode=AlphaMode.BLEND,
            **kw,
        )

    @property
    def layer(self) -> tuple[np.ndarray, float]:
        """(premultiplied RGBA, view depth) as a layer of the reference composites."""
        return np.array([*(np.array(self.emission) * self.alpha), self.alpha]), EYE_Z - self.center[
            2
        ]

    def covers(self, x: np.ndarray, y: np.ndarray, margin: float = 0.0) -> np.ndarray:
        cx, cy, _ = self.center
        hx, hy = self.size[0] / 2 + margin, self.size[1] / 2 + margin
        return (np.abs(x - cx) < hx) & (np.abs(y - cy) < hy)


PANES = (
    Pane((-0.3, 0.1, -1.0), (1.6, 1.2), (1.0, 0.2, 0.1), 0.5),
    Pane((0.25, -0.1, 0.0), (1.4, 1.0), (0.1, 0.9, 0.3), 0.35),
    Pane((0.0, 0.3, 1.0), (1.0, 0.9), (0.2, 0.3, 2.0), 0.6),
    Pane((0.5, 0.2, -2.0), (1.2, 1.4), (3.0, 2.5, 0.2), 0.8),
)


def pane_scene(panes, order=None) -> Scene:
    scene = Scene(name="panes")
    for i in order if order is not None else range(len(panes)):
        p = panes[i]
        add_mesh(scene, quad_xy(*p.size), p.material(), translation(p.center))
    return scene


def expected_composite(panes, composite) -> tuple[np.ndarray, np.ndarray]:
    """``composite`` of the panes covering each pixel, and the mask of pixels at least half a
    pixel away from every pane edge."""
    x, y = pixel_centres()
    margin = HALF_HEIGHT / SIZE[1] * 1.5
    out = np.zeros((*x.shape, 3))
    clear = np.ones(x.shape, bool)
    for j, i in itertools.product(range(x.shape[0]), range(x.shape[1])):
        layers = [p.layer for p in panes if p.covers(x[j, i], y[j, i])]
        out[j, i] = composite(layers, np.array([*BACKGROUND, 1.0]))[:3]
    for p in panes:
        clear &= p.covers(x, y, margin) == p.covers(x, y, -margin)
    return out, clear


def assert_p99(actual: np.ndarray, expected: np.ndarray, mask: np.ndarray, limit: float) -> None:
    err = relative_error(actual, expected, floor=1e-3)[mask]
    assert mask.sum() > 100
    p99 = float(np.percentile(err, 99))
    assert p99 < limit, f"p99 relative error {p99:.3g} (max {err.max():.3g}) >= {limit}"


# --- shader twins -------------------------------------------------------------------------------
COMPOSITING = (
    "test_compositing.wgsl",
    """\
// a: src, b: dst, c: accum, d.x: revealage, d.y: view depth, d.z: alpha
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = over(x.a, x.b);
    r.b = resolve_weighted(x.c, x.d.x, x.b);
    r.c = vec4f(oit_weight(x.d.y, x.d.z), 0.0, 0.0, 0.0);
    r.d = unpack_layer(pack_layer(x.a));
    return r;
}
""",
)


def test_compositing_functions_match_twins(shared) -> None:
    rng = np.random.default_rng(5)
    n = 400
    src = rng.uniform(0, 1, (n, 4))
    src[:, :3] *= src[:, 3:] * rng.uniform(0, 20, (n, 1))  # premultiplied HDR
    dst = rng.uniform(0, 5, (n, 4))
    accum = rng.uniform(0, 100, (n, 4))
    accum[:8] = 0.0  # nothing accumulated
    revealage = rng.uniform(0, 1, n)
    depth = np.concatenate(
        [[0.0, 0.1, 0.29, 1.0, 5.0, 50.0, 158.0, 200.0, 1e3, 1e5], rng.uniform(0, 300, n - 10)]
    )
    alpha = rng.uniform(0, 1, n)
    args = np.column_stack([src, dst, accum, revealage, depth, alpha]).astype(np.float32)
    a64 = args.astype(np.float64)
    out = map_rows(shared, ("common.wgsl", "transparency.wgsl"), COMPOSITING, args).astype(
        np.float64
    )
    np.testing.assert_allclose(out[:, 0:4], ref.over(a64[:, 0:4], a64[:, 4:8]), rtol=1e-5)
    resolved = ref.resolve_weighted(a64[:, 8:12], a64[:, 12], a64[:, 4:8])
    np.testing.assert_allclose(out[:, 4:8], resolved, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(out[:, 8], ref.oit_weight(a64[:, 13], a64[:, 14]), rtol=1e-5)
    np.testing.assert_allclose(out[:, 12:16], a64[:, 0:4], rtol=1e-3)  # float16 nodes


def test_oit_weight_range_is_documented() -> None:
    """docs/transparency.md: eq. 7's weight reaches its cap 3e3 below view depth 0.29 and its
    floor 1e-2 beyond 158, decreasing in between."""
    z = np.linspace(0.0, 400.0, 40001)
    w = ref.oit_weight(z, 1.0)
    assert np.all(np.diff(w) <= 0)
    capped, floored = z[w >= 3e3 - 1e-9], z[w <= 1e-2 + 1e-12]
    assert capped.max() == pytest.approx(0.29, abs=0.01)
    assert floored.min() == pytest.approx(158.0, abs=0.5)


# --- compositing -------------------------------------------------------------------------------
@pytest.mark.parametrize("mode", MODES)
def test_pane_stack_matches_float64_composite(gpu, mode) -> None:
    """sorted and exact give the "over" composite of the panes in depth order, oit the closed
    form of weighted blended OIT with eq. 7's weights: p99 relative error below 1 %."""
    hdr = renderer(mode).render(pane_scene(PANES), camera=front_view(), hdr=True).hdr
    composite = ref.composite_weighted if mode == "oit" else ref.composite_sorted
    expected, clear = expected_composite(PANES, composite)
    assert_p99(hdr, expected, clear, 0.01)
    if mode == "oit":  # weighted blending is not the exact composite where colours differ
        exact, _ = expected_composite(PANES, ref.composite_sorted)
        assert relative_error(expected, exact, 1e-3)[clear].max() > 0.05


@pytest.mark.parametrize("mode", MODES)
def test_draw_order_does_not_change_the_image(gpu, mode) -> None:
    """Permuting the transparent objects' draw order leaves oit and exact unchanged, and sorted
    too: these panes do not intersect."""
    r = renderer(mode)
    images = [
        r.render(pane_scene(PANES, order), camera=front_view(), hdr=True).hdr
        for order in ((0, 1, 2, 3), (3, 1, 0, 2), (2, 3, 1, 0))
    ]
    for other in images[1:]:
        np.testing.assert_allclose(other, images[0], rtol=1e-5, atol=1e-6)


def test_triangles_of_one_mesh_sort_back_to_front(gpu) -> None:
    """Three parallel quads of one primitive, listed nearest first and coloured by an emissive
    texture: sorted mode draws them in index order unless sort_triangles orders them."""
    texels = np.array([[[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255]]], np.uint8)
    scene = Scene(name="stacked quads")
    scene.images.append(Image(texels))
    nearest = Sampler("nearest", "nearest", "nearest", use_mipmaps=False)
    scene.textures.append(Texture(0, nearest))
    quads = []
    for k, z in enumerate((1.0, 0.0, -1.0)):  # nearest first
        q = quad_xy(1.2 - 0.2 * k, 1.0 - 0.2 * k)
        q.positions[:, 2] = z
        q.texcoords[0][:] = (k + 0.5) / 3, 0.5
        quads.append(q)
    prim = Primitive(
        positions=np.concatenate([q.positions for q in quads]).astype(np.float32),
        indices=np.concatenate([q.indices + 4 * k for k, q in enumerate(quads)]).astype(np.uint32),
        normals=np.concatenate([q.normals for q in quads]).astype(np.float32),
        texcoords=[np.concatenate([q.texcoords[0] for q in quads]).astype(np.float32)],
    )
    alpha = 0.5
    material = Material(
        base_color_factor=(0, 0, 0, alpha),
        metallic_factor=0.0,
        emissive_factor=(1.0, 1.0, 1.0),
        emissive_texture=TextureRef(0),
        alpha_mode=AlphaMode.BLEND,
    )
    add_mesh(scene, prim, material, np.eye(4))
    panes = [
        Pane((0, 0, z), (1.2 - 0.2 * k, 1.0 - 0.2 * k), tuple(np.eye(3)[k]), alpha)
        for k, z in enumerate((1.0, 0.0, -1.0))
    ]
    expected, clear = expected_composite(panes, ref.composite_sorted)
    r = renderer("sorted", sort_triangles=True)
    assert_p99(r.render(scene, camera=front_view(), hdr=True).hdr, expected, clear, 0.01)
    r.sort_triangles = False
    unsorted = r.render(scene, camera=front_view(), hdr=True).hdr
    assert relative_error(unsorted, expected, 1e-3)[clear].max() > 0.2


def lit_bubble(double_sided: bool) -> Scene:
    """A transparent sphere lit from the upper left, in front of an opaque wall: its inner
    (back) faces shade differently from its outer ones."""
    scene = Scene(name="bubble")
    glass = Material(
        base_color_factor=(0.9, 0.6, 0.3, 0.4),
        metallic_factor=0.0,
        roughness_factor=0.3,
        alpha_mode=AlphaMode.BLEND,
        double_sided=double_sided,
    )
    add_mesh(scene, uv_sphere(0.8, 48, 24), glass, np.eye(4))
    wall = Material(base_color_factor=(0.5, 0.5, 0.5, 1), metallic_factor=0.0)
    add_mesh(scene, quad_xy(6, 6), wall, translation((0, 0, -2)))
    add_light(scene, Light(LightType.POINT, intensity=8.0), translation((-1.5, 1.5, 2.0)))
    add_light(scene, Light(LightType.POINT, intensity=3.0), translation((0.3, -0.2, -0.3)))
    return scene


def test_double_sided_draws_back_faces_first(gpu) -> None:
    """sorted mode draws a double-sided surface's back faces before its front faces, which is
    the exact mode's per-pixel order: the two agree (the exact mode is held to the float64
    composite above); without its back faces the image differs."""
    cam = front_view()
    sorted_ = renderer("sorted").render(lit_bubble(True), camera=cam, hdr=True).hdr
    exact = renderer("exact").render(lit_bubble(True), camera=cam, hdr=True).hdr
    x, y = pixel_centres()
    inside = eroded(np.hypot(x, y) < 0.75, 1)
    assert_p99(sorted_, exact, inside, 0.005)
    single = renderer("sorted").render(lit_bubble(False), camera=cam, hdr=True).hdr
    assert relative_error(single, exact, 1e-3)[inside].max() > 0.05


# --- the exact mode's budget and fallback -----------------------------------------------------
def test_layers_past_the_per_pixel_budget_fall_back_to_weighted(gpu) -> None:
    """More panes over a pixel than TRANSPARENCY_LAYERS: the nearest are composited exactly,
    the rest by weighted blending right over the background (reference.composite_exact)."""
    rng = np.random.default_rng(2)
    n = LAYERS + 4
    panes = [
        Pane(
            (0.0, 0.0, 2.0 - 4.0 * k / n),
            (2.6 - 0.05 * k, 1.6 - 0.03 * k),
            tuple(rng.uniform(0.1, 2.0, 3)),
            float(rng.uniform(0.1, 0.3)),
        )
        for k in range(n)
    ]
    r = renderer("exact", transparency_nodes=n)  # a pool that holds them all
    frame = r.render(pane_scene(panes), camera=front_view(), hdr=True)
    expected, clear = expected_composite(panes, ref.composite_exact)
    assert_p99(frame.hdr, expected, clear, 0.01)
    assert frame.transparency_stats["overflow"] == 0
    covered = sum(p.covers(*pixel_centres()) for p in panes)
    assert frame.transparency_stats["tail_pixels"] == np.count_nonzero(covered > LAYERS)
    assert frame.transparency_stats["tail_fragments"] == int(
        np.sum(np.maximum(covered - LAYERS, 0))
    )


def test_node_pool_overflow_falls_back_to_weighted(gpu) -> None:
    """A node pool of one node a pixel under three full-frame panes: two of every three
    fragments find no node and are blended order-independently. Identical panes make that
    composite exact, and the coverage is exact whatever the order."""
    panes = [Pane((0.0, 0.0, z), (4.0, 3.0), (1.5, 0.8, 0.3), 0.4) for z in (-1.0, 0.0, 1.0)]
    frame = renderer("exact", transparency_nodes=1).render(
        pane_scene(panes), camera=front_view(), hdr=True
    )
    w, h = SIZE
    stats = frame.transparency_stats
    assert stats["capacity"] == w * h
    assert stats["fragments"] == 3 * w * h and stats["overflow"] == 2 * w * h
    expected = ref.composite_sorted([p.layer for p in panes], np.array([*BACKGROUND, 1.0]))
    np.testing.assert_allclose(frame.hdr, np.broadcast_to(expected[:3], frame.hdr.shape), rtol=2e-3)


def test_panes_behind_opaque_surfaces_take_no_nodes(gpu) -> None:
    """exact mode tests depth in the shader before a fragment takes a node."""
    scene = pane_scene([Pane((0.0, 0.0, -1.0), (4.0, 3.0), (1, 1, 1), 0.5)])
    add_mesh(scene, quad_xy(4.0, 3.0), Material(emissive_factor=(0.3, 0.2, 0.1)), np.eye(4))
    frame = renderer("exact").render(scene, camera=front_view(), hdr=True)
    assert frame.transparency_stats["fragments"] == 0


# --- every technique ---------------------------------------------------------------------------
def glass_corner() -> Scene:
    """Opaque objects under the sky and point lights, with overlapping tinted panes, a
    transmissive slab and a frosted one in front."""
    scene = Scene(name="glass corner")
    floor = Material(
        base_color_factor=(0.6, 0.55, 0.5, 1), metallic_factor=0.0, roughness_factor=0.7
    )
    add_mesh(scene, plane(8, 8), floor, translation((0, -1, 0)))
    red = Material(base_color_factor=(0.8, 0.1, 0.1, 1), metallic_factor=0.0, roughness_factor=0.4)
    add_mesh(scene, box((0.8, 0.8, 0.8)), red, trs(t=(0.5, -0.6, -1.5), r=(0, 0.3, 0, 0.95)))
    gold = Material(base_color_factor=(1.0, 0.8, 0.3, 1), metallic_factor=1.0, roughness_factor=0.3)
    add_mesh(scene, uv_sphere(0.5, 32, 16), gold, translation((-0.8, -0.5, -1.2)))
    for k, rgb in enumerate(((0.2, 0.5, 1.0), (1.0, 0.4, 0.2))):
        pane = Material(
            base_color_factor=(*rgb, 0.45),
            metallic_factor=0.0,
            roughness_factor=0.2,
            alpha_mode=AlphaMode.BLEND,
            double_sided=True,
        )
        add_mesh(
            scene, quad_xy(1.2, 1.0), pane, translation((-0.5 + 0.6 * k, 0.1 * k, 0.2 + 0.4 * k))
        )
    clear = Material(
        base_color_factor=(0.9, 1.0, 0.95, 1),
        metallic_factor=0.0,
        roughness_factor=0.0,
        transmission=Transmission(0.9),
        volume=Volume(0.2, attenuation_distance=0.5, attenuation_color=(0.6, 0.9, 0.7)),
    )
    add_mesh(scene, quad_xy(0.8, 0.8), clear, translation((0.9, -0.2, 0.8)))
    frosted = dataclasses.replace(clear, roughness_factor=0.6, volume=None, double_sided=True)
    add_mesh(scene, quad_xy(0.7, 0.9), frosted, translation((-1.0, -0.3, 1.2)))
    for k in range(6):
        a = 2 * math.pi * k / 6
        light = Light(LightType.POINT, color=(1, 0.8, 0.6), intensity=2.0, range=3.0)
        add_light(scene, light, translation((1.5 * math.cos(a), 0.2, 1.5 * math.sin(a) - 0.5)))
    return scene


def perspective_view():
    from froxel.scene.camera import look_at
    from froxel.scene.types import Camera, CameraView

    return CameraView(
        Camera(yfov=math.radians(50), znear=0.1),
        look_at(np.array([0, 0.3, 3.5]), np.array([0, -0.3, 0])),
    )


@pytest.fixture(scope="module")
def corner_reference(gpu) -> dict[str, np.ndarray]:
    out = {}
    for mode in MODES:
        r = renderer(mode, env="sky", technique="forward")
        out[mode] = r.render(glass_corner(), camera=perspective_view(), hdr=True).hdr
    return out


# Every raster technique, and the visibility technique with the compute rasteriser (whose
# depth the transparent pass tests against through a copy: render/passes/depth_copy.py).
TECHNIQUE_RASTERS = [(t, "hardware") for t in RASTER_TECHNIQUES if t != "forward"] + [
    ("visibility", "compute")
]


@pytest.mark.parametrize(("technique", "raster"), TECHNIQUE_RASTERS)
def test_every_technique_gives_the_same_transparent_result(
    corner_reference, technique, raster
) -> None:
    """The same transparent surfaces over the same opaque frame: every technique matches
    forward within test_techniques' equivalence bounds (G-buffer quantisation of the opaque
    surfaces behind the glass is what separates them)."""
    for mode, reference in corner_reference.items():
        hdr = (
            renderer(mode, env="sky", technique=technique, raster=raster)
            .render(glass_corner(), camera=perspective_view(), hdr=True)
            .hdr
        )
        peak = float(reference.max())
        diff = np.abs(hdr - reference)
        mse = float(np.mean(diff**2))
        assert mse == 0.0 or 10 * math.log10(peak**2 / mse) >= 65.0, mode
        assert diff.max() <= 0.0075 * peak, mode
        assert (diff / (reference + 0.01 * peak)).max() <= 0.02, mode


def mask_quad(transmissive: bool) -> Scene:
    """A MASK quad whose alpha ramps 0..1 left to right (a nearest-sampled texture), opaque or
    transmissive, in front of an emitting backdrop."""
    texels = 8
    pixels = np.full((1, texels, 4), 255, np.uint8)
    pixels[0, :, 3] = np.round(np.linspace(0, 255, texels))
    scene = Scene(name="mask")
    scene.images.append(Image(pixels))
    nearest = Sampler("nearest", "nearest", "nearest", False, "clamp-to-edge", "clamp-to-edge")
    scene.textures.append(Texture(0, nearest))
    material = Material(
        base_color_texture=TextureRef(0),
        alpha_mode=AlphaMode.MASK,
        alpha_cutoff=0.5,
        metallic_factor=0.0,
        emissive_factor=(0.0, 0.0, 0.0) if transmissive else (0.9, 0.9, 0.9),
        transmission=Transmission(0.5) if transmissive else None,
        roughness_factor=0.0,
        ior=1.0,
    )
    add_mesh(scene, quad_xy(2.0, 2.0), material, translation((0, 0, 1)))
    backdrop = Material(base_color_factor=(0, 0, 0, 1), emissive_factor=(0.1, 0.6, 0.3))
    add_mesh(scene, quad_xy(8.0, 6.0), backdrop, translation((0, 0, -1)))
    return scene


@pytest.mark.parametrize("technique", RASTER_TECHNIQUES)
def test_mask_cutoff_in_every_pass(gpu, technique) -> None:
    """alpha MASK below the cutoff leaves no depth and no colour: the opaque passes of every
    technique and the transparent pass (a transmissive MASK quad) show the backdrop there."""
    x, _ = pixel_centres()
    u = (x + 1.0) / 2.0
    texel = np.floor(u * 8).astype(int)
    clear = (u > 0) & (u < 1) & (np.abs(u * 8 - np.round(u * 8)) > 0.1)
    keep = (np.round(np.linspace(0, 255, 8)) / 255.0 >= 0.5)[np.clip(texel, 0, 7)] & clear
    drop = ~keep & clear
    backdrop = np.array([0.1, 0.6, 0.3])
    r = renderer("sorted", technique=technique)
    opaque = r.render(mask_quad(False), camera=front_view(), hdr=True, aovs=True)
    depth = opaque.aovs["depth"]
    assert np.allclose(depth[drop], EYE_Z + 1.0) and np.allclose(depth[keep], EYE_Z - 1.0)
    # rtol: deferred techniques store emission as RGB9E5 (docs/deferred.md).
    np.testing.assert_allclose(
        opaque.hdr[drop], np.broadcast_to(backdrop, opaque.hdr[drop].shape), rtol=1e-2
    )
    assert np.all(opaque.hdr[keep][:, 0] > 0.5)
    glass = r.render(mask_quad(True), camera=front_view(), hdr=True).hdr
    np.testing.assert_allclose(glass[drop], np.broadcast_to(backdrop, glass[drop].shape), rtol=1e-2)
    np.testing.assert_allclose(
        glass[keep], np.broadcast_to(0.5 * backdrop, glass[keep].shape), rtol=1e-2
    )


# --- transmission --------------------------------------------------------------------------------
def checker_backdrop(scene: Scene) -> None:
    """An emitting checkerboard (4 px squares at the front view's scale), opaque, at z = -1."""
    n = 16
    cells = (np.add.outer(np.arange(n), np.arange(n)) % 2).astype(bool)
    pixels = np.zeros((n, n, 4), np.uint8)
    pixels[cells] = (255, 200, 40, 255)
    pixels[~cells] = (20, 60, 255, 255)
    scene.images.append(Image(pixels))
    nearest = Sampler("nearest", "nearest", "nearest", False)
    scene.textures.append(Texture(len(scene.images) - 1, nearest))
    backdrop = Material(
        base_color_factor=(0, 0, 0, 1),
        emissive_factor=(1.0, 1.0, 1.0),
        emissive_texture=TextureRef(len(scene.textures) - 1),
    )
    add_mesh(scene, quad_xy(4.0 * SIZE[0] / SIZE[1], 4.0), backdrop, translation((0, 0, -1)))


def slab(scene: Scene, factor: float, **kw) -> None:
    """A transmissive quad over the middle of the view (its node scale in ``scale``)."""
    scale = kw.pop("scale", 1.0)
    m = Material(
        base_color_factor=(1, 1, 1, 1), metallic_factor=0.0, transmission=Transmission(factor), **kw
    )
    add_mesh(scene, quad_xy(1.2, 1.0), m, trs(t=(0, 0, 1), s=(scale, scale, scale)))


def slab_pixels() -> np.ndarray:
    x, y = pixel_centres()
    return eroded((np.abs(x) < 0.6) & (np.abs(y) < 0.5), 1)


def backdrop_only() -> np.ndarray:
    scene = Scene(name="backdrop")
    checker_backdrop(scene)
    hdr = renderer().render(scene, camera=front_view(), hdr=True).hdr
    assert hdr is not None
    return hdr


@pytest.mark.parametrize("mode", MODES)
def test_thin_slab_of_ior_1_transmits_the_background_times_the_factor(gpu, mode) -> None:
    """KHR_materials_transmission: a smooth slab of IOR 1 (no refraction, no Fresnel) in
    front of a checkerboard shows it unchanged, times the transmission factor."""
    scene = Scene(name="slab")
    checker_backdrop(scene)
    slab(scene, 0.7, roughness_factor=0.0, ior=1.0)
    hdr = renderer(mode).render(scene, camera=front_view(), hdr=True).hdr
    inside = slab_pixels()
    assert_p99(hdr, 0.7 * backdrop_only(), inside, 0.01)


def test_volume_attenuation_is_beer_lambert(gpu) -> None:
    """KHR_materials_volume: through thickness 0.25 at node scale 2 (0.5 world units) with
    attenuation colour c at distance 0.4, the backdrop is tinted by c^(0.5 / 0.4)."""
    c = np.array([0.8, 0.5, 0.2])
    scene = Scene(name="volume")
    checker_backdrop(scene)
    volume = Volume(0.25, attenuation_distance=0.4, attenuation_color=tuple(c))
    slab(scene, 0.9, roughness_factor=0.0, ior=1.0, volume=volume, scale=2.0)
    hdr = renderer().render(scene, camera=front_view(), hdr=True).hdr
    x, y = pixel_centres()
    inside = eroded((np.abs(x) < 1.2) & (np.abs(y) < 1.0), 1)
    assert_p99(hdr, 0.9 * c ** (0.5 / 0.4) * backdrop_only(), inside, 0.01)


def test_rough_glass_blurs(gpu, shared) -> None:
    """At roughness 1 and IOR 1.5 a 64-pixel-wide frame is sampled at mip log2(64) = 6, its
    1x1 mean: rough glass shows the mean of the opaque frame, tinted by the base layer's
    weight 1 - (F0 A + B) (the split-sum LUT at NoV 1, roughness 1; brdf gltf); smooth glass
    keeps the checkerboard's contrast."""
    size = (64, 64)
    backdrop = Scene(name="backdrop")
    checker_backdrop(backdrop)
    r = renderer(size=size, brdf="gltf")
    frame = r.render(backdrop, camera=front_view(), hdr=True).hdr
    lut = read_texture(shared.device, shared.dfg_lut).astype(np.float64)
    A, B = (ref_brdf.sample_bilinear(lut, np.array(1.0), np.array(1.0))[k] for k in (0, 1))
    x, y = np.meshgrid(*(((np.arange(n) + 0.5) / n * 2 - 1) for n in size))
    inside = eroded((np.abs(x) < 0.6) & (np.abs(y) < 0.5), 1)
    for roughness in (1.0, 0.0):
        scene = Scene(name="glass")
        checker_backdrop(scene)
        slab(scene, 0.8, roughness_factor=roughness, ior=1.5)
        hdr = r.render(scene, camera=front_view(), hdr=True).hdr
        if roughness == 1.0:
            expected = 0.8 * (1.0 - (0.04 * A + B)) * frame.reshape(-1, 3).mean(axis=0)
            assert_p99(hdr, np.broadcast_to(expected, hdr.shape), inside, 0.01)
        else:
            assert hdr[inside].std(axis=0).min() > 0.3 * frame.std(axis=(0, 1)).min()


# --- graphs and the built-in scene ----------------------------------------------------------------
def test_opaque_scenes_have_no_transparent_passes(gpu) -> None:
    r = Renderer(size=(32, 24), transparency="exact")
    frame = r.render(load_builtin("spheres"))
    assert not any(n.startswith(("transparent", "transmission")) for n in frame.gpu_times_ms)
    assert not frame.transparency_stats


def test_builtin_glass_scene(gpu) -> None:
    """builtin:glass: overlapping coloured panes, a glass sphere of IOR 1.5, a frosted pane,
    in front of opaque objects and many lights; it renders in every mode."""
    scene = load_builtin("glass")
    blend = [m for m in scene.materials if m.alpha_mode == AlphaMode.BLEND]
    glass = [m for m in scene.materials if m.transmission is not None]
    assert len(blend) >= 2 and len({m.base_color_factor for m in blend}) >= 2
    assert any(m.ior == 1.5 and m.roughness_factor < 0.1 and m.volume is not None for m in glass)
    assert any(m.roughness_factor >= 0.4 for m in glass)
    assert any(m.alpha_mode == AlphaMode.OPAQUE and m.transmission is None for m in scene.materials)
    assert len(scene.lights) >= 16
    for mode in MODES:
        frame = Renderer(size=(64, 48), transparency=mode).render(scene, hdr=True)
        assert frame.hdr is not None and np.all(np.isfinite(frame.hdr)) and frame.hdr.max() > 0


def test_doc_names_only_existing_functions() -> None:
    """docs/transparency.md names shader functions (``name()``), never pastes them: each must
    exist, so the page cannot drift from the code."""
    from pathlib import Path

    from froxel.gpu.shaders import SHADER_DIR

    doc = (Path(__file__).resolve().parents[1] / "docs" / "transparency.md").read_text()
    named = set(re.findall(r"`([A-Za-z_][A-Za-z0-9_]*)\(\)`", doc))
    wgsl = "\n".join(p.read_text() for p in SHADER_DIR.glob("*.wgsl"))
    defined = set(re.findall(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)\s*\(", wgsl))
    assert len(named) >= 15
    assert not sorted(named - defined)


def test_cli_and_bench_take_transparency_modes(gpu, tmp_path) -> None:
    """--transparency/--sort-triangles/--transparency-nodes reach the renderer, and the bench
    times each mode with the transparency passes' share of the frame."""
    from froxel.app.bench import format_table, run_bench
    from froxel.app.cli import main

    out = tmp_path / "glass.png"
    argv = ["render", "builtin:glass", "-o", str(out), "--size", "48x32"]
    assert main([*argv, "--transparency", "exact", "--transparency-nodes", "2"]) == 0
    assert main([*argv, "--sort-triangles"]) == 0 and out.is_file()
    with pytest.raises(SystemExit):  # argparse rejects unknown modes
        main([*argv, "--transparency", "nope"])
    results, meta = run_bench(
        "builtin:glass",
        ["forward"],
        [4],
        (48, 32),
        frames=2,
        warmup=1,
        progress=False,
        transparency=["sorted", "exact"],
    )
    assert [r.transparency for r in results] == ["sorted", "exact"]
    assert results[1].transparency_stats["fragments"] > 0
    if meta["timing"] == "gpu timestamps":
        assert all(r.transparency_ms.median > 0 for r in results)
        assert "against the opaque frame" in format_table(results, meta)
    with pytest.raises(ValueError, match="transparency modes"):
        run_bench("builtin:glass", ["forward"], [4], (8, 8), transparency=["fast"])
