"""The sky of Hillaire 2020 (render/passes/sky.py): its LUTs against float64 twins of the same
integrals (tests/reference/sky.py), the sky-view radiance, aerial perspective on distant
surfaces, the sun disk's limb darkening, and the fast rebuild when the sun moves."""

from __future__ import annotations

import math

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.render.ibl import EnvironmentCache, IblPrecompute, IblSettings
from froxel.render.passes.sky import (
    AERIAL_MAX_KM,
    AERIAL_SLICES,
    MULTIPLE_SCATTERING_SIZE,
    TRANSMITTANCE_SIZE,
    pack_atmosphere,
)
from froxel.render.renderer import Renderer
from froxel.scene.camera import look_at
from froxel.scene.environment import (
    ATMOSPHERE_TOP_KM,
    EARTH_RADIUS_KM,
    SUN_ANGULAR_RADIUS,
    SUN_LIMB_DARKENING,
    Environment,
    Sky,
)
from froxel.scene.geometry import quad_xy
from froxel.scene.types import Camera, CameraView, Material, Scene
from tests.harness import add_mesh
from tests.reference import sky as ref

SKY = Sky(sun_elevation=20.0, sun_azimuth=120.0)
SMALL = IblSettings(cube_size=16, min_face_size=8, irradiance_size=4)


def params(sky: Sky) -> dict:
    rec = pack_atmosphere(sky)
    return {n: (rec[n].tolist() if rec[n].shape else float(rec[n])) for n in rec.dtype.names}


@pytest.fixture(scope="module")
def luts(shared) -> dict[str, np.ndarray]:
    """The sky's LUTs as float64 arrays (rows, columns, rgba), aerial as (slices, ...)."""
    pre = IblPrecompute(shared)
    job = pre.job(Environment.sky(SKY), SMALL)
    pre.run(job)
    out = {}
    for name, tex in job.sky_luts.items():
        layers = tex.depth_or_array_layers
        arrays = [read_texture(shared.device, tex, layer=k) for k in range(layers)]
        out[name] = np.stack(arrays).astype(np.float64).squeeze(0 if layers == 1 else ())
    return out


@pytest.fixture(scope="module")
def twins() -> tuple[dict, ref.TransmittanceTable, ref.MultipleScatteringTable]:
    p = params(SKY)
    T = ref.TransmittanceTable(p)
    return p, T, ref.MultipleScatteringTable(p, T)


def transmittance_texel(i: int, j: int) -> tuple[float, float]:
    """(altitude, mu) of transmittance texel (column i, row j): Bruneton 2017's mapping."""
    w, h = TRANSMITTANCE_SIZE
    R, top = EARTH_RADIUS_KM, ATMOSPHERE_TOP_KM
    H = math.sqrt(top * top - R * R)
    x_mu = ((i + 0.5) / w - 0.5 / w) / (1 - 1 / w)
    rho = H * ((j + 0.5) / h - 0.5 / h) / (1 - 1 / h)
    r = math.hypot(rho, R)
    d_min, d_max = top - r, rho + H
    d = d_min + x_mu * (d_max - d_min)
    mu = 1.0 if d == 0 else max(-1.0, min(1.0, (H * H - rho * rho - d * d) / (2 * r * d)))
    return r - R, mu


def test_transmittance_lut_matches_the_optical_depth_integral(luts):
    """Texels across altitudes and zenith angles, down to the horizon (x_mu = 1), within 1 %
    of a 2000-step midpoint integral (float16 storage and 512 GPU steps); straight up from
    the ground it is exp(-tau) of the layers' vertical optical depths."""
    p = params(SKY)
    picks = [(0, 0), (128, 0), (230, 0), (10, 32), (200, 63), (50, 10), (255, 40), (90, 5)]
    for i, j in picks:
        h, mu = transmittance_texel(i, j)
        want = ref.transmittance(p, np.array([h]), np.array([mu]))[0]
        got = luts["transmittance"][j, i, :3]
        np.testing.assert_allclose(got, want, rtol=0.01, atol=2e-4, err_msg=f"texel {i},{j}")
    # Zenith from sea level: tau = sigma H for the exponential layers (they end at 100 km,
    # beyond 1e-5 of Rayleigh's), the tent's area for ozone.
    tau = np.asarray(p["rayleigh_scattering"]) * p["rayleigh_scale_height"]
    tau = tau + (p["mie_scattering"][0] + p["mie_absorption"][0]) * p["mie_scale_height"]
    tau = tau + np.asarray(p["ozone_absorption"]) * p["ozone_half_width"]
    np.testing.assert_allclose(luts["transmittance"][0, 0, :3], np.exp(-tau), rtol=0.01)


def test_multiple_scattering_lut_matches_its_integral(luts, twins):
    """Psi_ms = L2 / (1 - f_ms) (Hillaire 2020, eq. 9) within 6 % of a twin with 16x16
    directions and 64 steps per ray, for the sun high, low and at the horizon, at several
    altitudes; below the horizon (sun behind the planet) it vanishes."""
    p, T, _ = twins
    w, h = MULTIPLE_SCATTERING_SIZE
    top = p["top_radius"] - p["ground_radius"]
    for i, j in [(28, 2), (20, 15), (16, 0), (24, 31), (18, 6)]:
        mu_s = ((i + 0.5) / w - 0.5 / w) / (1 - 1 / w) * 2 - 1
        alt = ((j + 0.5) / h - 0.5 / h) / (1 - 1 / h) * top
        want = ref.multiple_scattering(p, T, alt, mu_s)
        got = luts["multiple_scattering"][j, i, :3]
        np.testing.assert_allclose(got, want, rtol=0.06, err_msg=f"texel {i},{j}")
    assert np.all(luts["multiple_scattering"][0, :4, :3] < 1e-6)


def test_sky_view_radiance_matches_the_twin(luts, twins):
    """Sky radiance (single + multiple scattering, and the ground) over the sky-view LUT's
    directions, zenith to below the horizon, towards and away from the sun: within 4 % of a
    3000-step twin that uses its own tables."""
    p, T, M = twins
    sun = np.asarray(p["sun_direction"])
    w, h = 192, 108
    picks = [(0, 10), (0, 50), (96, 30), (191, 54), (10, 53), (100, 80), (5, 56), (150, 2)]
    for i, j in picks:
        d = ref.sky_view_direction(np.array((i + 0.5) / w), np.array((j + 0.5) / h), sun)
        want = ref.sky_radiance(p, T, M, d[None])[0]
        got = luts["sky_view"][j, i, :3]
        np.testing.assert_allclose(got, want, rtol=0.04, err_msg=f"texel {i},{j}")
    # Multiple scattering brightens the sky, most where single scattering is weakest.
    single = Sky(sun_elevation=SKY.sun_elevation, sun_azimuth=SKY.sun_azimuth,
                 multiple_scattering=0.0)  # fmt: skip
    ps = params(single)
    anti_sun = ref.sky_view_direction(np.array(191.5 / w), np.array(54.5 / h), sun)
    zero = ref.MultipleScatteringTable.__new__(ref.MultipleScatteringTable)
    zero.__dict__.update(M.__dict__, table=M.table * 0.0)
    ratio = luts["sky_view"][54, 191, :3] / ref.sky_radiance(ps, T, zero, anti_sun[None])[0]
    assert np.all(ratio > 1.5)


def test_aerial_perspective_lut_integrates_the_air(luts, twins):
    """The LUT's slice k holds the in-scattering and mean transmittance of the air up to
    AERIAL_MAX_KM ((k + 1) / n)^2 along its direction: within 4 % of the twin's integral (the
    sky radiance's integrand, cut at that distance)."""
    p, T, M = twins
    sun = np.asarray(p["sun_direction"])
    w, h = 32, 32
    for i, j, k in [(0, 14, 31), (16, 10, 15), (31, 15, 7), (8, 20, 31)]:
        d = ref.sky_view_direction(np.array((i + 0.5) / w), np.array((j + 0.5) / h), sun)
        distance = AERIAL_MAX_KM * ((k + 1) / AERIAL_SLICES) ** 2
        radiance, transmittance = ref.air_between(p, T, M, d, distance)
        got = luts["aerial"][k, j, i]
        np.testing.assert_allclose(got[:3], radiance, rtol=0.04, err_msg=f"{i},{j},{k}")
        assert got[3] == pytest.approx(transmittance.mean(), abs=2e-3)


def test_aerial_perspective_on_a_distant_surface(shared):
    """A surface km away is seen through the LUT's air: L T + S, where the same surface near
    the camera is L; the haze is zero at the camera (metres away)."""
    sky = Sky(sun_elevation=30.0, sun_azimuth=180.0)
    env = Environment.sky(sky)
    ibl = IblSettings(cube_size=16, irradiance_size=4)
    distance = 8000.0  # metres
    scene = Scene()
    material = Material(base_color_factor=(0.5, 0.5, 0.5, 1.0), roughness_factor=1.0)
    add_mesh(scene, quad_xy(4000.0, 4000.0), material, np.eye(4))
    # Looking north-east, level: the quad faces the camera (its normal is +Z).
    cam = CameraView(
        Camera(yfov=math.radians(10.0), znear=1.0, zfar=None),
        look_at(np.array([0.0, 0.0, distance]), np.zeros(3)),
    )
    r = Renderer(size=(16, 16), env=env, ibl=ibl, hdr_format="rgba32float", tonemap="none")
    hazy = r.render(scene, camera=cam, hdr=True).hdr
    r.aerial_perspective = False
    clear = r.render(scene, camera=cam, hdr=True).hdr
    maps = r.environment_maps()
    lut = np.stack(
        [read_texture(shared.device, maps.aerial, layer=k) for k in range(AERIAL_SLICES)]
    ).astype(np.float64)
    # The centre pixel looks straight north (-Z), level: the LUT's direction there.
    sun = sky.sun_direction
    u, v = sky_view_uv(np.array([0.0, 0.0, -1.0]), sun)
    x = math.sqrt(distance * 1e-3 / AERIAL_MAX_KM) * AERIAL_SLICES - 1.0
    k = int(x)
    air = bilinear(lut[k], u, v) * (1 - (x - k)) + bilinear(lut[k + 1], u, v) * (x - k)
    centre = np.s_[7:9, 7:9]
    expected = clear[centre].mean(axis=(0, 1)) * air[3] + air[:3]
    np.testing.assert_allclose(hazy[centre].mean(axis=(0, 1)), expected, rtol=0.01)
    assert np.all(air[:3] > 0.05 * clear[centre].mean()) and air[3] < 0.9


def sky_view_uv(d: np.ndarray, sun: np.ndarray) -> tuple[float, float]:
    """The twin of sky_directions.wgsl sky_view_uv."""
    towards = np.array([sun[0], 0.0, sun[2]])
    towards /= np.linalg.norm(towards)
    side = np.cross([0.0, 1.0, 0.0], towards)
    azimuth = math.atan2(abs(d @ side), d @ towards)
    e = math.asin(d[1]) / (0.5 * math.pi)
    v = 0.5 + 0.5 * math.copysign(math.sqrt(abs(e)), e)
    return azimuth / math.pi, 1.0 - v


def bilinear(img: np.ndarray, u: float, v: float) -> np.ndarray:
    """A clamped bilinear sample of (h, w, c) at normalised (u, v), as the GPU samples."""
    h, w = img.shape[:2]
    x = min(max(u * w - 0.5, 0.0), w - 1.0)
    y = min(max(v * h - 0.5, 0.0), h - 1.0)
    i, j = min(int(x), w - 2), min(int(y), h - 2)
    fx, fy = x - i, y - j
    top = img[j, i] * (1 - fx) + img[j, i + 1] * fx
    bottom = img[j + 1, i] * (1 - fx) + img[j + 1, i + 1] * fx
    return top * (1 - fy) + bottom * fy


def test_sun_disk_limb_darkening_keeps_the_suns_illuminance(shared):
    """The background's disk: brightest at the centre, darker towards the limb by mu^alpha
    (bluest light darkens most), and its integral over the disk is the sun's illuminance
    times its transmittance, as the directional light that stands for it."""
    # A dim sun: the disk's radiance stays below the float16 clamp of radiance targets.
    sky = Sky(sun_elevation=60.0, sun_azimuth=180.0, sun_illuminance=2.0)
    ibl = IblSettings(cube_size=16, irradiance_size=4)
    n = 65
    fov = 4.0 * SUN_ANGULAR_RADIUS  # the disk spans half the image
    eye = np.zeros(3)
    cam = CameraView(
        Camera(yfov=fov, znear=0.01), look_at(eye, eye + sky.sun_direction, (0.0, 0.0, -1.0))
    )
    r = Renderer(size=(n, n), env=Environment.sky(sky), ibl=ibl, hdr_format="rgba32float")
    hdr = r.render(Scene(), camera=cam, hdr=True).hdr.astype(np.float64)
    sky_only = np.median(hdr[:4], axis=(0, 1))
    disk = hdr - sky_only
    c = n // 2
    np.testing.assert_allclose(disk[c, c], sky.sun_disk_radiance(), rtol=0.01)
    # Half-way to the limb (rho = 0.5): mu = sqrt(0.75).
    quarter = n // 8  # pixels per quarter of the field = half the disk's radius
    np.testing.assert_allclose(
        disk[c, c + quarter] / disk[c, c], np.sqrt(0.75) ** np.array(SUN_LIMB_DARKENING), rtol=0.02
    )
    pixel = fov / n  # radians per pixel (small field: the tangent is the angle)
    illuminance = disk.sum(axis=(0, 1)) * pixel * pixel
    np.testing.assert_allclose(
        illuminance, sky.sun_transmittance() * sky.sun_illuminance, rtol=0.03
    )


def test_moving_sun_rebuilds_fast_and_in_memory_only(shared, tmp_path, monkeypatch):
    """A sky whose sun a slider moves is built in one submission and not written to disk; a
    still sky's maps and aerial-perspective LUT are, and load back unchanged."""
    monkeypatch.setenv("FROXEL_CACHE_DIR", str(tmp_path))
    cache = EnvironmentCache(shared)
    for hour in (9.0, 9.5, 10.0):
        maps = cache.get(Environment.sky(Sky.at_time(hour)), SMALL, persist=False)
        assert maps.aerial is not None
    assert cache.builds == 3 and not list(tmp_path.glob("ibl-*"))
    built = cache.get(Environment.sky(Sky.at_time(11.0)), SMALL)
    assert len(list(tmp_path.glob("ibl-*.fxc"))) == 1
    # The persisted entry holds the aerial-perspective LUT too.
    again = EnvironmentCache(shared)
    loaded = again.get(Environment.sky(Sky.at_time(11.0)), SMALL)
    assert again.builds == 0 and loaded.aerial is not None
    device = shared.device
    np.testing.assert_array_equal(loaded.read(device)["aerial"], built.read(device)["aerial"])
