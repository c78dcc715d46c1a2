"""Environment specs, HDR map loading (.hdr RGBE and .exr) and the sky's CPU side (no GPU)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from froxel.errors import AssetError, UnsupportedError
from froxel.scene import environment as env
from froxel.scene.environment import Background, Environment, Sky
from tests.conftest import ASSETS


# --- a small RGBE writer, so the reader is tested on files whose content we know ------------
def rgbe_encode(rgb: np.ndarray) -> np.ndarray:
    """Ward's float -> RGBE: mantissas of the largest channel's exponent (Radiance color.c)."""
    m = rgb.max(axis=-1)
    mant, exp = np.frexp(m)
    scale = np.where(m > 1e-32, mant * 256.0 / np.maximum(m, 1e-32), 0.0)
    out = np.zeros((*rgb.shape[:-1], 4), np.uint8)
    out[..., :3] = np.clip(rgb * scale[..., None], 0, 255).astype(np.uint8)
    out[..., 3] = np.where(m > 1e-32, exp + 128, 0)
    return out


def rle_channel(values: np.ndarray) -> bytes:
    """New-style run-length coding of one channel of one scanline."""
    out, i, n = bytearray(), 0, len(values)
    while i < n:
        run = 1
        while i + run < n and run < 127 and values[i + run] == values[i]:
            run += 1
        if run >= 4:
            out += bytes([128 + run, values[i]])
            i += run
            continue
        j = i + 1  # a literal run: up to 128 values, ending before the next run of 4
        while j < n and j - i < 128 and not (j + 3 < n and values[j] == values[j + 3]):
            j += 1
        out += bytes([j - i]) + bytes(values[i:j])
        i = j
    return bytes(out)


def write_rgbe(path: Path, rgb: np.ndarray, *, rle: bool, resolution: str | None = None) -> bytes:
    h, w = rgb.shape[:2]
    px = rgbe_encode(rgb)
    header = (
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n"
        + (resolution or f"-Y {h} +X {w}").encode()
        + b"\n"
    )
    body = bytearray()
    for y in range(h):
        if rle:
            body += bytes([2, 2, w >> 8, w & 255])
            for c in range(4):
                body += rle_channel(px[y, :, c])
        else:
            body += px[y].tobytes()
    data = header + bytes(body)
    path.write_bytes(data)
    return data


def rgbe_decoded(rgb: np.ndarray) -> np.ndarray:
    """What an RGBE file of ``rgb`` decodes to (Radiance's (m + 0.5) 2^(e - 136))."""
    px = rgbe_encode(rgb).astype(np.int32)
    scale = np.where(px[..., 3] > 0, np.ldexp(1.0, px[..., 3] - 136), 0.0)
    return (px[..., :3] + 0.5) * scale[..., None]


def make_map(h: int = 16) -> np.ndarray:
    rng = np.random.default_rng(3)
    img = rng.uniform(0, 2, (h, 2 * h, 3)) ** 4  # a high dynamic range
    img[2:6, 3:20] = (5.0, 0.25, 1.0)  # long runs for the run-length coder
    img[-1] = 0.0
    return img


@pytest.mark.parametrize("rle", [False, True])
def test_rgbe_reader_decodes_what_was_written(tmp_path, rle):
    img = make_map()
    write_rgbe(tmp_path / "map.hdr", img, rle=rle)
    out = env.load_equirect(tmp_path / "map.hdr")
    np.testing.assert_allclose(out, rgbe_decoded(img), rtol=1e-6)
    # RGBE shares one exponent: each channel is exact to 1/256 of the pixel's largest one.
    tolerance = img.max(axis=-1, keepdims=True) * (1.0 / 128)
    assert np.all(np.abs(out - img) <= tolerance)


def test_rgbe_orientation_flags(tmp_path):
    img = make_map()
    h, w = img.shape[:2]
    # Bottom-to-top rows and right-to-left columns: the same image, stored flipped.
    write_rgbe(tmp_path / "flip.hdr", img[::-1, ::-1], rle=True, resolution=f"+Y {h} -X {w}")
    np.testing.assert_allclose(
        env.load_equirect(tmp_path / "flip.hdr"), rgbe_decoded(img), rtol=1e-6
    )


@pytest.mark.parametrize("cut", [5, 40, 300, -7])
def test_truncated_hdr_names_the_file(tmp_path, cut):
    data = write_rgbe(tmp_path / "whole.hdr", make_map(), rle=True)
    path = tmp_path / "truncated.hdr"
    path.write_bytes(data[:cut])
    with pytest.raises(AssetError) as info:
        env.load_equirect(path)
    assert str(path) in str(info.value)
    assert info.value.path == str(path)


def test_broken_hdr_reports_where(tmp_path):
    path = tmp_path / "broken.hdr"
    data = bytearray(write_rgbe(path, make_map(), rle=True))
    start = data.index(b"+X 32\n") + 6
    data[start + 4] = 0  # a zero-length literal run in the first scanline
    path.write_bytes(bytes(data))
    with pytest.raises(AssetError, match="scanline 0") as info:
        env.load_equirect(path)
    assert info.value.offset == start + 4
    path.write_bytes(b"P6 not an hdr")
    with pytest.raises(AssetError, match="signature"):
        env.load_equirect(path)
    path.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 2\n")
    with pytest.raises(UnsupportedError, match="xyze"):
        env.load_equirect(path)


def test_exr_round_trip_and_truncation(tmp_path):
    from froxel.io import write_exr

    img = make_map().astype(np.float32)
    path = write_exr(tmp_path / "map.exr", img)
    np.testing.assert_allclose(env.load_equirect(path), img, rtol=1e-6)
    data = path.read_bytes()
    for cut in (20, len(data) // 2, len(data) - 9):
        broken = tmp_path / f"cut{cut}.exr"
        broken.write_bytes(data[:cut])
        with pytest.raises(AssetError) as info:
            env.load_equirect(broken)
        assert str(broken) in str(info.value)


def test_non_panorama_and_missing_files(tmp_path):
    write_rgbe(tmp_path / "square.hdr", np.ones((8, 8, 3)), rle=False)
    with pytest.raises(UnsupportedError, match="2:1"):
        env.load_equirect(tmp_path / "square.hdr")
    with pytest.raises(AssetError, match="no such"):
        Environment.parse(str(tmp_path / "missing.hdr"))
    with pytest.raises(UnsupportedError):
        env.load_equirect(Path(__file__))


@pytest.mark.skipif(not ASSETS.is_dir(), reason="shared assets (../shared/assets) not present")
@pytest.mark.parametrize("name", ["venice_sunset_1k.hdr", "royal_esplanade_1k.hdr", "studio.exr"])
def test_shared_hdris_load(name):
    img = env.load_equirect(ASSETS / "environments" / name)
    assert img.shape == (512, 1024, 3) and img.dtype == np.float32
    assert np.isfinite(img).all() and img.min() >= 0.0
    assert img.max() > 4.0  # high dynamic range: brighter than any LDR white


# --- mappings -------------------------------------------------------------------------------
def test_equirect_convention():
    d = env.equirect_direction(
        np.array([0.5, 0.75, 0.25, 0.0, 0.3]), np.array([0.5, 0.5, 0.5, 0.5, 0.0])
    )
    np.testing.assert_allclose(d[0], (0, 0, -1), atol=1e-12)  # centre: -Z
    np.testing.assert_allclose(d[1], (1, 0, 0), atol=1e-12)  # right of centre: +X
    np.testing.assert_allclose(d[2], (-1, 0, 0), atol=1e-12)
    np.testing.assert_allclose(d[3], (0, 0, 1), atol=1e-12)  # the seam: +Z
    np.testing.assert_allclose(d[4], (0, 1, 0), atol=1e-12)  # top row: +Y
    rng = np.random.default_rng(1)
    v = rng.normal(size=(100, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    np.testing.assert_allclose(env.equirect_direction(*env.direction_equirect(v)), v, atol=1e-12)


def test_rotation_and_compass():
    np.testing.assert_allclose(env.rotation_y(90) @ (1, 0, 0), (0, 0, -1), atol=1e-12)
    np.testing.assert_allclose(env.compass_direction(0, 0), (0, 0, -1), atol=1e-12)  # north
    np.testing.assert_allclose(env.compass_direction(0, 90), (1, 0, 0), atol=1e-12)  # east
    np.testing.assert_allclose(env.compass_direction(90, 33), (0, 1, 0), atol=1e-12)


# --- specs ----------------------------------------------------------------------------------
def test_environment_specs(tmp_path):
    assert Environment.parse("none").kind == "none"
    assert not Environment.parse("none").lights_scene
    u = Environment.parse("uniform:1,0.5,2")
    assert u.kind == "uniform" and u.radiance == (1.0, 0.5, 2.0)
    s = Environment.parse("sky")
    assert s.kind == "sky" and s.sky_model == Sky()
    s = Environment.parse("sky:elevation=10,azimuth=90,turbidity=3,sun=off")
    assert s.sky_model == Sky(sun_elevation=10, sun_azimuth=90, turbidity=3, sun=False)
    t = Environment.parse("sky:time=12,latitude=45,day=80").sky_model
    assert t is not None and t.sun_elevation == pytest.approx(45.0, abs=1.0)
    write_rgbe(tmp_path / "a.hdr", make_map(), rle=False)
    f = Environment.parse(str(tmp_path / "a.hdr"))
    assert f.kind == "file" and f.source_key().startswith("file:")
    for bad in (
        "uniform:1,2",
        "sky:colour=3",
        "sky:elevation=x",
        "sky:time=9,elevation=3",
        "x.png",
        "moon",
    ):
        with pytest.raises(ValueError):
            Environment.parse(bad)


def test_source_keys_follow_content(tmp_path):
    a = tmp_path / "a.hdr"
    write_rgbe(a, make_map(), rle=False)
    key = Environment.from_file(a).source_key()
    write_rgbe(a, make_map() * 2, rle=False)
    assert Environment.from_file(a).source_key() != key
    img = make_map()
    assert (
        Environment.from_image(img).source_key() == Environment.from_image(img.copy()).source_key()
    )
    assert Environment.from_image(img).source_key() != Environment.from_image(img * 2).source_key()
    # The sun light is not part of the sky map, so both share maps.
    assert Environment.sky(sun=False).source_key() == Environment.sky().source_key()


def test_background_specs():
    assert Background.parse("env") == Background("env")
    assert Background.parse("transparent").mode == "transparent"
    assert Background.parse("color:0.1,0.2,0.3") == Background("color", (0.1, 0.2, 0.3))
    with pytest.raises(ValueError):
        Background.parse("colour:1,1,1")


# --- the sky on the CPU ---------------------------------------------------------------------
def test_solar_position():
    # Equinox (declination ~0): the sun rises due east at 6:00 and culminates due south at
    # noon at elevation 90 - latitude.
    el, az = env.solar_position(12.0, 45.0, 80)
    assert el == pytest.approx(45.0, abs=0.6) and az == pytest.approx(180.0, abs=1e-6)
    el, az = env.solar_position(6.0, 0.0, 80)
    assert el == pytest.approx(0.0, abs=0.6) and az == pytest.approx(90.0, abs=0.6)
    el, _ = env.solar_position(12.0, 45.0, 172)  # June solstice
    assert el == pytest.approx(90 - 45 + 23.44, abs=0.1)


def test_zenith_transmittance_is_analytic():
    """Towards the zenith the optical depth of exponential layers and the ozone tent is known."""
    sky = Sky(sun_elevation=90.0, turbidity=3.0)
    h0 = sky.observer_altitude_km
    top = env.ATMOSPHERE_TOP_KM - env.EARTH_RADIUS_KM

    def layer(scale_height: float) -> float:
        return scale_height * (math.exp(-h0 / scale_height) - math.exp(-top / scale_height))

    tau = (
        np.array(env.RAYLEIGH_SCATTERING) * layer(env.RAYLEIGH_SCALE_HEIGHT_KM)
        + sky.aerosol_density
        * (env.MIE_SCATTERING + env.MIE_ABSORPTION)
        * layer(env.MIE_SCALE_HEIGHT_KM)
        + np.array(env.OZONE_ABSORPTION) * env.OZONE_HALF_WIDTH_KM
    )
    np.testing.assert_allclose(sky.sun_transmittance(4096), np.exp(-tau), rtol=1e-4)


def test_turbidity_is_linke():
    """Linke turbidity: total / Rayleigh vertical optical depth at 550 nm (the green channel)."""
    for t in (1.0, 2.0, 4.5):
        sky = Sky(turbidity=t)
        tau_r = env.RAYLEIGH_SCATTERING[1] * env.RAYLEIGH_SCALE_HEIGHT_KM
        tau_a = (
            sky.aerosol_density
            * (env.MIE_SCATTERING + env.MIE_ABSORPTION)
            * env.MIE_SCALE_HEIGHT_KM
        )
        assert (tau_r + tau_a) / tau_r == pytest.approx(t)


def test_sun_below_horizon_gives_no_light():
    sky = Sky(sun_elevation=-5.0)
    assert np.all(sky.sun_transmittance() == 0.0)
    low = Sky(sun_elevation=2.0).sun_transmittance()
    assert 0.0 < low[2] < low[1] < low[0] < 1.0  # a red sun near the horizon


def test_sky_rejects_bad_parameters():
    for bad in (
        {"turbidity": 0.5},
        {"sun_elevation": 100},
        {"ground_albedo": 2},
        {"sun_illuminance": -1},
    ):
        with pytest.raises(ValueError):
            Sky(**bad)


def test_functions_named_in_the_docs_exist():
    """docs/ibl.md names shader and Python functions; each must exist under that name."""
    import re

    root = Path(__file__).resolve().parents[1]
    doc = (root / "docs" / "ibl.md").read_text()
    sources = "\n".join(
        p.read_text() for p in (root / "src" / "froxel").rglob("*") if p.suffix in (".py", ".wgsl")
    )
    defined = set(re.findall(r"(?:fn|def|class) (\w+)", sources))
    named = set(re.findall(r"`(\w+)`", doc)) | set(re.findall(r"`(\w+)\(", doc))
    # snake_case names are functions, settings or fields; each must be one of them.
    candidates = {n for n in named if "_" in n and n.islower()}
    missing = sorted(
        n for n in candidates if n not in defined and not _is_field_or_setting(n, sources)
    )
    assert not missing, f"docs/ibl.md names functions that do not exist: {missing}"


def _is_field_or_setting(name: str, sources: str) -> bool:
    import re

    """Settings, fields and options the doc names are not functions."""
    return re.search(rf"\b{name}\b\s*[:=]", sources) is not None or f'"{name}"' in sources
