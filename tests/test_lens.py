"""Bloom, auto-exposure, AgX and colour-grading LUTs (docs/camera.md): bloom keeps the image's
energy, the meter maps a uniform scene to the documented middle grey and adapts at the stated
rate, AgX's looks match their float64 twins, and .cube LUTs parse strictly and grade like
their trilinear twin."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from froxel.errors import AssetError, UnsupportedError
from froxel.gpu.resources import read_buffer, read_texture
from froxel.render.passes.exposure import metered_ev100
from froxel.render.passes.tonemap import AGX_LOOKS, TONEMAPPERS
from froxel.render.renderer import AutoExposure, Renderer, exposure_scale
from froxel.scene.color_lut import ColorLut, parse_cube, read_cube
from froxel.scene.geometry import quad_xy
from froxel.scene.transforms import translation
from froxel.scene.types import Material, Scene
from tests.harness import add_mesh, map_rows, orthographic_view
from tests.reference import tonemap as ref

CAMERA = orthographic_view((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), 2.0, up=(0.0, 1.0, 0.0))


def glow_scene(level: float = 50.0) -> Scene:
    """A small bright emissive square and a dim large one, on black."""
    scene = Scene()
    bright = Material(base_color_factor=(0, 0, 0, 1), emissive_factor=(1.0, 0.8, 0.5),
                      emissive_strength=level)  # fmt: skip
    dim = Material(base_color_factor=(0, 0, 0, 1), emissive_factor=(0.2, 0.3, 0.4))
    add_mesh(scene, quad_xy(0.2, 0.2), bright, translation((0.3, 0.2, 0.1)))
    add_mesh(scene, quad_xy(1.2, 0.8), dim, translation((-0.4, -0.3, 0.0)))
    return scene


def renderer(**kwargs: object) -> Renderer:
    kwargs.setdefault("tonemap", "none")
    return Renderer(
        size=(128, 128),
        env=None,
        default_light="off",
        background="color:0,0,0",
        hdr_format="rgba32float",
        **kwargs,  # type: ignore[arg-type]
    )


# --- bloom -------------------------------------------------------------------------------------


@pytest.mark.parametrize("strength", [0.05, 0.5])
def test_bloom_conserves_energy(strength: float):
    """The sum of the HDR image before bloom equals the sum after it within 1 %: light is
    spread around the bright square, not added (no threshold)."""
    r = renderer(bloom=strength)
    drawn = r.draw(glow_scene(), camera=CAMERA)
    before = read_texture(r.gpu.device, drawn.texture("radiance"))[..., :3].astype(np.float64)
    after = read_texture(r.gpu.device, drawn.texture("bloom"))[..., :3].astype(np.float64)
    np.testing.assert_allclose(after.sum(axis=(0, 1)), before.sum(axis=(0, 1)), rtol=0.01)
    # Spread: pixels that were black now glow, the bright square lost what they gained.
    black = before.sum(axis=-1) == 0
    assert after[black].sum() > 0.2 * strength * before.sum()
    bright = before.sum(axis=-1) > 10
    assert after[bright].sum() < before[bright].sum()
    # The mix is linear in the strength: half the strength, half the change.
    r.bloom = strength / 2
    drawn = r.draw(glow_scene(), camera=CAMERA)
    half = read_texture(r.gpu.device, drawn.texture("bloom"))[..., :3].astype(np.float64)
    np.testing.assert_allclose(half - before, (after - before) / 2, atol=2e-3 * before.max())


def test_bloom_is_off_by_default_and_in_image_tests():
    r = renderer()
    drawn = r.draw(glow_scene(), camera=CAMERA)
    assert "bloom" not in drawn.compiled.outputs
    assert not any(name.startswith("bloom") for name, _ in r.graph().passes.items())


# --- auto-exposure -------------------------------------------------------------------------------


def uniform_renderer(L: float, **kwargs: object) -> Renderer:
    """Nothing but a uniform environment of radiance L: every pixel has luminance L."""
    return Renderer(
        size=(64, 48),
        env=f"uniform:{L},{L},{L}",
        default_light="off",
        tonemap="none",
        hdr_format="rgba32float",
        exposure="auto",
        **kwargs,  # type: ignore[arg-type]
    )


def exposure_state(r: Renderer, drawn) -> np.ndarray:
    """ExposureState: ev100, scale, average luminance, target ev100."""
    return read_buffer(r.gpu.device, drawn.texture("exposure_state"), np.float32)[:4]


@pytest.mark.parametrize("L", [0.01, 1.0, 250.0])
def test_auto_exposure_maps_a_uniform_scene_to_middle_grey(L: float):
    """A reflected-light meter (K = 12.5) reads EV100 = log2(8 L); with the saturation-based
    exposure 1 / (1.2 2^EV100) a uniform scene of any luminance is shown at 1 / 9.6 = 0.104
    (before tone mapping): the documented middle grey. The display value is its sRGB."""
    r = uniform_renderer(L)
    frame = r.render(Scene(), camera=CAMERA)
    drawn = r.draw(Scene(), camera=CAMERA)
    ev, scale, average, target = exposure_state(r, drawn)
    assert average == pytest.approx(L, rel=1e-3)
    assert ev == pytest.approx(metered_ev100(L), abs=1e-3) and target == pytest.approx(ev)
    assert metered_ev100(L) == pytest.approx(math.log2(8 * L))
    exposed = L * drawn.exposure * scale
    assert exposed == pytest.approx(1 / 9.6, rel=1e-3)
    assert exposed == pytest.approx(L * exposure_scale(math.log2(8 * L)), rel=1e-3)
    grey = ref.linear_to_srgb(np.array(1 / 9.6)) * 255
    assert np.all(np.abs(frame.image[..., :3].astype(float) - grey) <= 1)


def test_exposure_compensation_and_limits():
    """+1 EV of compensation doubles the exposed luminance; the EV100 range clamps."""
    r = uniform_renderer(1.0, exposure_compensation=1.0)
    drawn = r.draw(Scene(), camera=CAMERA)
    ev, scale = exposure_state(r, drawn)[:2]
    assert ev == pytest.approx(3.0 - 1.0, abs=1e-3)
    assert drawn.exposure * scale == pytest.approx(2 / 9.6, rel=1e-3)
    r = uniform_renderer(6e4, auto_exposure=AutoExposure(max_ev100=10.0))
    assert exposure_state(r, r.draw(Scene(), camera=CAMERA))[0] == pytest.approx(10.0)


def test_auto_exposure_adapts_exponentially():
    """A scene that gets 16x brighter (4 EV): each frame moves the EV by
    (target - ev)(1 - exp(-speed dt)), with the speed towards brighter scenes."""
    speed = 2.0
    r = uniform_renderer(1.0, auto_exposure=AutoExposure(speed_up=speed, speed_down=0.5))
    ev = exposure_state(r, r.draw(Scene(), camera=CAMERA, time_s=0.0))[0]
    assert ev == pytest.approx(3.0, abs=1e-3)  # the first frame jumps
    r.env = "uniform:16,16,16"
    dt = 0.1
    expected = 3.0
    for k in range(1, 4):
        ev = exposure_state(r, r.draw(Scene(), camera=CAMERA, time_s=k * dt))[0]
        expected += (7.0 - expected) * (1 - math.exp(-speed * dt))
        assert ev == pytest.approx(expected, abs=2e-3)
    # A still (render) or a cut meters afresh.
    r.render(Scene(), camera=CAMERA)
    assert exposure_state(r, r.draw(Scene(), camera=CAMERA, time_s=0.0))[0] == pytest.approx(
        7.0, abs=1e-3
    )


# --- AgX and looks --------------------------------------------------------------------------------


@pytest.mark.parametrize("look", list(AGX_LOOKS))
def test_agx_looks_match_their_twins(shared, look: str):
    """tonemap_agx per look against tests/reference/tonemap.py, over HDR greys and colours."""
    source = (
        "test_agx.wgsl",
        """\
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(tonemap_agx(x.a.xyz), 0.0);
    return r;
}
""",
    )
    rng = np.random.default_rng(7)
    grey = np.repeat(np.geomspace(1e-4, 200.0, 64)[:, None], 3, 1)
    c = np.concatenate([grey, rng.uniform(0, 1, (128, 3)) * np.geomspace(1e-3, 50, 128)[:, None]])
    out = map_rows(
        shared,
        ("common.wgsl", "tonemap.wgsl"),
        source,
        c.astype(np.float32),
        constants={"TONEMAP": TONEMAPPERS["agx"], "AGX_LOOK": AGX_LOOKS[look]},
    )
    np.testing.assert_allclose(out[:, :3], ref.tonemap_agx(c, look), atol=2e-5)
    # AgX is monotonic in grey and maps mid grey near 0.18 to a display value near 0.5 (base).
    g = ref.tonemap_agx(grey, look)[:, 0]
    assert np.all(np.diff(g) >= -1e-6)
    if look == "base":
        assert 0.15 < ref.tonemap_agx(np.array([0.18] * 3), look)[0] < 0.3


def test_agx_renders_through_the_pass():
    """The tonemap pass with AgX and a look writes the twin's 8-bit sRGB."""
    level = np.array([0.4, 0.25, 0.1])
    scene = Scene()
    m = Material(base_color_factor=(0, 0, 0, 1), emissive_factor=tuple(level))
    add_mesh(scene, quad_xy(6.0, 6.0), m, np.eye(4))
    r = renderer(tonemap="agx", look="golden")
    frame = r.render(scene, camera=CAMERA)
    mapped = ref.tonemap_agx(level * exposure_scale(0.0), "golden")
    expected = np.round(ref.linear_to_srgb(mapped) * 255)
    assert np.abs(frame.image[64, 64, :3] - expected).max() <= 1


# --- colour-grading LUTs ------------------------------------------------------------------------


def cube_text(n: int, f=lambda rgb: rgb, header: str = "") -> str:
    """A .cube file of size n tabulating f (red fastest)."""
    lines = ["# a test LUT", 'TITLE "test"', f"LUT_3D_SIZE {n}", header]
    g = np.linspace(0.0, 1.0, n)
    for b in g:
        for gg in g:
            for r in g:
                out = f(np.array([r, gg, b]))
                lines.append(f"{out[0]:.6f} {out[1]:.6f} {out[2]:.6f}")
    return "\n".join(lines) + "\n"


def warm(rgb: np.ndarray) -> np.ndarray:
    return np.clip(np.array([rgb[0] ** 0.8, rgb[1], rgb[2] ** 1.3 * 0.9]), 0.0, 1.0)


def test_cube_parser_reads_the_format(tmp_path: Path):
    path = tmp_path / "warm.cube"
    path.write_text(cube_text(5, warm, "DOMAIN_MIN 0 0 0\nDOMAIN_MAX 1 1 1"))
    lut = read_cube(path)
    assert lut.size == 5 and lut.title == "test" and lut.name == "warm.cube"
    np.testing.assert_allclose(lut.table[4, 0, 2], warm(np.array([0.5, 0.0, 1.0])), atol=1e-6)
    # The trilinear twin is exact at grid points and between them for a linear table.
    identity = parse_cube(cube_text(3))
    x = np.random.default_rng(1).uniform(0, 1, (50, 3))
    np.testing.assert_allclose(identity.apply(x), x, atol=1e-6)
    resolve = parse_cube(
        cube_text(2).replace("LUT_3D_SIZE 2", "LUT_3D_SIZE 2\nLUT_3D_INPUT_RANGE 0 2")
    )
    assert resolve.domain_max == (2.0, 2.0, 2.0)


HOSTILE = {
    "no size": ("0 0 0\n", "before LUT_3D_SIZE"),
    "no table": ("LUT_3D_SIZE 2\n", "truncated: 0 table entries"),
    "truncated": (cube_text(3).rsplit("\n", 5)[0] + "\n", "truncated"),
    "too many": (cube_text(2) + "0 0 0\n", "more than LUT_3D_SIZE"),
    "size 1": ("LUT_3D_SIZE 1\n0 0 0\n", "2..256"),
    "size huge": ("LUT_3D_SIZE 100000\n", "2..256"),
    "size float": ("LUT_3D_SIZE 2.5\n", "integer"),
    "nan": (cube_text(2).replace("1.000000 1.000000 1.000000", "nan 1 1"), "finite"),
    "inf": (cube_text(2).replace("0.000000 0.000000 0.000000", "inf 0 0", 1), "finite"),
    "words": (cube_text(2).replace("0.000000 0.000000 0.000000", "a b c", 1), "not numbers"),
    "two numbers": (cube_text(2).replace("0.000000 0.000000 0.000000", "0 0", 1), "3 numbers"),
    "keyword after data": (cube_text(2) + "DOMAIN_MIN 0 0 0\n", "after the table"),
    "twice": ("LUT_3D_SIZE 2\nLUT_3D_SIZE 2\n", "twice"),
    "unknown keyword": ("LUT_4D_SIZE 2\n", "unknown keyword"),
    "empty domain": ("DOMAIN_MIN 1 0 0\n" + cube_text(2), "below DOMAIN_MAX"),
}


@pytest.mark.parametrize("case", list(HOSTILE))
def test_cube_parser_refuses_hostile_files(tmp_path: Path, case: str):
    """Every malformed file fails with one AssetError naming the file (and line)."""
    text, message = HOSTILE[case]
    path = tmp_path / "bad.cube"
    path.write_text(text)
    with pytest.raises(AssetError, match=message) as info:
        read_cube(path)
    assert "bad.cube" in str(info.value)


def test_cube_parser_refuses_binary_1d_and_non_files(tmp_path: Path):
    binary = tmp_path / "binary.cube"
    binary.write_bytes(b"LUT_3D_SIZE 2\n\xff\xfe\x00")
    with pytest.raises(AssetError, match="not a text"):
        read_cube(binary)
    one_d = tmp_path / "curve.cube"
    one_d.write_text("LUT_1D_SIZE 2\n0 0 0\n1 1 1\n")
    with pytest.raises(UnsupportedError, match="1D LUTs"):
        read_cube(one_d)
    with pytest.raises(AssetError, match="not a regular file"):
        read_cube(tmp_path)
    with pytest.raises(AssetError, match="no such"):
        read_cube(tmp_path / "missing.cube")


def test_lut_grades_the_display_image_like_its_twin(tmp_path: Path):
    """A warming LUT on the GPU (3D texture, trilinear) equals ColorLut.apply on the
    display-encoded colours, within an 8-bit step and the float16 table's precision."""
    levels = np.array([[0.05, 0.2, 0.6], [0.5, 0.5, 0.5], [0.9, 0.3, 0.1], [0.02, 0.8, 0.3]])
    scene = Scene()
    for k, level in enumerate(levels):
        m = Material(base_color_factor=(0, 0, 0, 1), emissive_factor=tuple(level))
        add_mesh(scene, quad_xy(0.9, 0.9), m, translation((-1.5 + k, 0.0, 0.0)))
    path = tmp_path / "warm.cube"
    path.write_text(cube_text(9, warm))
    plain = renderer(tonemap="neutral")
    graded = renderer(tonemap="neutral", color_lut=str(path))
    a = plain.render(scene, camera=CAMERA).image[64, [16, 48, 80, 112], :3]
    b = graded.render(scene, camera=CAMERA).image[64, [16, 48, 80, 112], :3]
    lut = read_cube(path)
    expected = lut.apply(a / 255.0) * 255.0
    assert np.abs(b - expected).max() <= 1.5
    assert np.abs(b.astype(int) - a).max() > 10  # the grade shows
    assert isinstance(graded.color_lut, ColorLut)
    graded.color_lut = None
    np.testing.assert_array_equal(
        graded.render(scene, camera=CAMERA).image[64, [16, 48, 80, 112], :3], a
    )


def test_cli_camera_options(tmp_path: Path, capsys):
    """Every camera option through froxel render; a bad LUT exits 3 naming the file and line;
    GTAO with ray-traced reflections exits 2 saying why (tests/test_hostile_cli.py: the
    values' ranges)."""
    from froxel.app.cli import main

    out = tmp_path / "camera.png"
    argv = ["render", "builtin:spheres", "--size", "32x24", "-o", str(out), "--aa", "fxaa"]
    argv += ["--bloom", "--exposure", "auto", "--exposure-compensation", "0.5", "--tonemap"]
    argv += ["agx", "--look", "punchy", "--ao", "gtao", "--ao-radius", "0.3"]
    assert main(argv) == 0 and out.is_file()
    bad = tmp_path / "bad.cube"
    bad.write_text("LUT_3D_SIZE 2\n")
    assert (
        main(["render", "builtin:spheres", "--size", "8x8", "-o", str(out), "--lut", str(bad)]) == 3
    )
    err = capsys.readouterr().err
    assert "bad.cube" in err and "truncated" in err
    small = ["render", "builtin:spheres", "--size", "8x8", "-o", str(out)]
    assert main([*small, "--ao", "gtao", "--reflections", "rt"]) == 2
    assert "does not combine" in capsys.readouterr().err
