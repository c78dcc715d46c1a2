"""shaders/tonemap.wgsl and the exposure chain: tonemappers and sRGB transfer functions against the
twins of tests/reference/tonemap.py through the harness, then whole renders of emissive quads
whose HDR radiance is known, compared as the 8-bit image within 1 LSB."""

from __future__ import annotations

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.render.passes.tonemap import TONEMAPPERS
from froxel.render.renderer import Renderer, exposure_scale
from froxel.scene.geometry import quad_xy
from froxel.scene.transforms import translation
from froxel.scene.types import Material, Scene
from tests.harness import add_mesh, map_rows, orthographic_view
from tests.reference import tonemap as ref

TONEMAP_LIBRARY = ("common.wgsl", "tonemap.wgsl")

FUNCTIONS: tuple[str, str] = (
    "test_tonemap_functions.wgsl",
    """\
// a.xyz: linear colour
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(tonemap_aces_fitted(x.a.xyz), 0.0);
    r.b = vec4f(tonemap_pbr_neutral(x.a.xyz), 0.0);
    r.c = vec4f(linear_to_srgb(x.a.xyz), 0.0);
    r.d = vec4f(tonemap(x.a.xyz), srgb_to_linear(x.a.xyz).x);
    return r;
}
""",
)


def hdr_ramp() -> np.ndarray:
    """Greys from 1e-5 to 1e3 and coloured values across the Neutral tonemapper's branches
    (min channel below / above 0.08, peak below / above 0.76)."""
    grey = np.geomspace(1e-5, 1e3, 200)
    rng = np.random.default_rng(3)
    colours = rng.uniform(0, 1, (300, 3)) * np.geomspace(1e-3, 50, 300)[:, None]
    special = np.array(
        [[0.0, 0.0, 0.0], [0.08, 0.5, 2.0], [0.0799, 0.0801, 0.76], [0.76, 0.8, 0.0031308]]
    )
    return np.concatenate([np.repeat(grey[:, None], 3, 1), colours, special]).astype(np.float32)


@pytest.mark.parametrize("tonemap", list(TONEMAPPERS))
def test_tonemap_functions_match_twins(shared, tonemap: str) -> None:
    """Tolerance 2e-6 absolute on [0, 1] outputs: a few float32 ulps of 1 plus GPU pow error;
    the Neutral mapper's offset subtraction cancels, so relative comparison would be wrong."""
    c = hdr_ramp()
    out = map_rows(
        shared, TONEMAP_LIBRARY, FUNCTIONS, c, constants={"TONEMAP": TONEMAPPERS[tonemap]}
    ).astype(np.float64)
    c64 = c.astype(np.float64)
    np.testing.assert_allclose(out[:, 0:3], ref.tonemap_aces_fitted(c64), atol=2e-6)
    np.testing.assert_allclose(out[:, 4:7], ref.tonemap_pbr_neutral(c64), rtol=1e-5, atol=2e-6)
    in_range = c64 <= 1.0
    np.testing.assert_allclose(
        out[:, 8:11][in_range], ref.linear_to_srgb(c64)[in_range], rtol=1e-5, atol=2e-6
    )
    np.testing.assert_allclose(out[:, 12:15], ref.TONEMAPPERS[tonemap](c64), rtol=1e-5, atol=2e-6)
    np.testing.assert_allclose(
        out[:, 15][in_range[:, 0]],
        ref.srgb_to_linear(c64[:, 0])[in_range[:, 0]],
        rtol=1e-5,
        atol=1e-7,
    )


def test_tonemapper_shapes() -> None:
    """Properties of the twins from their definitions: ACES maps 0 to ~0 and saturates, Neutral
    is the identity (minus the toe offset) below 0.76 and never exceeds 1, sRGB is continuous at
    its knee."""
    grey = np.geomspace(1e-4, 1e4, 400)[:, None].repeat(3, 1)
    aces, neutral = ref.tonemap_aces_fitted(grey), ref.tonemap_pbr_neutral(grey)
    assert np.all(np.diff(aces[:, 0]) >= 0) and np.all(np.diff(neutral[:, 0]) >= 0)
    assert aces[-1, 0] == 1.0 and neutral[-1, 0] < 1.0 and neutral[-1, 0] > 0.999
    mid = (grey[:, 0] > 0.08) & (grey[:, 0] < 0.76)
    np.testing.assert_allclose(neutral[mid, 0], grey[mid, 0] - 0.04, rtol=1e-12)
    knee = 0.0031308
    assert abs(12.92 * knee - (1.055 * knee ** (1 / 2.4) - 0.055)) < 1e-7
    np.testing.assert_allclose(
        ref.srgb_to_linear(ref.linear_to_srgb(grey / 1e4)), grey / 1e4, rtol=1e-9
    )


# --- Exposure -------------------------------------------------------------------------------


def test_exposure_scale_halves_per_ev() -> None:
    for ev in (-3.0, -1.0, 0.0, 0.5, 2.0, 7.0):
        assert exposure_scale(ev + 1) == pytest.approx(0.5 * exposure_scale(ev), rel=1e-15)
        assert exposure_scale(ev) == pytest.approx(ref.exposure_scale(ev), rel=1e-15)
    # EV 0 maps luminance 1.2 (the saturation-based maximum) to 1.
    assert exposure_scale(0.0) * 1.2 == pytest.approx(1.0)


# --- Renders --------------------------------------------------------------------------------

SIZE = (64, 64)
CELLS = 4  # 4 x 4 emissive quads, 16 px per cell, each 0.75 of its cell
LEVELS = np.concatenate(
    [
        np.repeat(np.geomspace(1e-3, 30.0, 12)[:, None], 3, axis=1),
        [[2.0, 0.5, 0.1], [0.05, 0.3, 1.5], [8.0, 8.0, 0.2], [0.6, 0.02, 0.02]],
    ]
)


@pytest.fixture(scope="module")
def renderer(gpu) -> Renderer:
    return Renderer(
        size=SIZE,
        hdr_format="rgba32float",
        default_light="off",
        env=None,
        background="transparent",
        gpu=gpu,
    )


@pytest.fixture(scope="module")
def ramp_scene() -> Scene:
    """No lights, black base colour: each quad's radiance is its emission."""
    scene = Scene()
    for k, level in enumerate(LEVELS):
        row, col = divmod(k, CELLS)
        material = Material(
            base_color_factor=(0.0, 0.0, 0.0, 1.0),
            emissive_factor=tuple(level / 4.0),
            emissive_strength=4.0,
        )
        add_mesh(scene, quad_xy(0.75, 0.75), material, translation((col - 1.5, 1.5 - row, 0.0)))
    return scene


CAMERA = orthographic_view((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), 2.0, up=(0.0, 1.0, 0.0))


def cell_interiors() -> tuple[np.ndarray, np.ndarray]:
    """(level index per pixel or -1, mask of pixels well inside a quad)."""
    cell = SIZE[0] // CELLS
    y, x = np.mgrid[0 : SIZE[1], 0 : SIZE[0]]
    local_x, local_y = x % cell + 0.5 - cell / 2, y % cell + 0.5 - cell / 2
    inside = (np.abs(local_x) < 0.75 * cell / 2 - 1) & (np.abs(local_y) < 0.75 * cell / 2 - 1)
    outside = (np.abs(local_x) > 0.75 * cell / 2 + 1) | (np.abs(local_y) > 0.75 * cell / 2 + 1)
    index = (y // cell) * CELLS + x // cell
    return np.where(inside, index, -1), outside


@pytest.mark.image
@pytest.mark.parametrize(
    ("tonemap", "ev"), [("none", 0.0), ("aces", 0.0), ("aces", 1.0), ("neutral", -1.5)]
)
def test_tonemap_pass_image_within_one_lsb(renderer, ramp_scene, tonemap: str, ev: float) -> None:
    renderer.tonemap, renderer.exposure = tonemap, ev
    try:
        frame = renderer.render(ramp_scene, camera=CAMERA, hdr=True)
    finally:
        renderer.tonemap, renderer.exposure = "aces", 0.0
    assert frame.hdr is not None
    index, outside = cell_interiors()
    inside = index >= 0
    assert inside.sum() > 16 * 60
    # HDR is scene-referred: the emission, whatever the exposure.
    np.testing.assert_allclose(frame.hdr[inside], LEVELS[index[inside]], rtol=1e-6)
    expected = ref.display_rgb8(LEVELS[index[inside]], tonemap, exposure_scale(ev))
    diff = np.abs(frame.image[..., :3][inside].astype(int) - expected)
    assert diff.max() <= 1, f"{tonemap} EV {ev}: image off by {diff.max()} LSB"
    # A 1-LSB difference is a float32 value that fell on the other side of a rounding boundary:
    # rare. Many of them mean a systematic error smaller than 1 LSB (e.g. 1 % in exposure).
    assert (diff > 0).mean() < 0.05, f"{(diff > 0).mean():.1%} of the channels are off by 1 LSB"
    assert np.all(frame.image[..., 3][inside] == 255)
    # Between the quads nothing was drawn: black, alpha 0 (coverage).
    assert np.all(frame.image[outside] == 0)
    # The ramp spans the tonemapper's range, so the test sees dark, mid and clipped values.
    assert expected.min() <= 8 and expected.max() >= 250


@pytest.mark.image
def test_radiance_target_holds_pre_exposed_radiance(renderer, ramp_scene) -> None:
    """The HDR target stores radiance x exposure_scale(EV); frame.hdr divides it back."""
    renderer.exposure = 2.0
    try:
        drawn = renderer.draw(ramp_scene, camera=CAMERA)
        raw = read_texture(renderer.gpu.device, drawn.texture("radiance"))[..., :3]
    finally:
        renderer.exposure = 0.0
    index, _ = cell_interiors()
    inside = index >= 0
    assert drawn.exposure == pytest.approx(exposure_scale(2.0))
    np.testing.assert_allclose(raw[inside], LEVELS[index[inside]] * exposure_scale(2.0), rtol=1e-6)
