"""The GPU precomputation of environment maps against float64 numpy references: equirect ->
cube mapping, box mips, irradiance, GGX prefiltering, the sky, and the caches."""

from __future__ import annotations

import dataclasses
import itertools
import warnings

import numpy as np
import pytest

from froxel.render.ibl import EnvironmentCache, IblPrecompute, IblSettings, read_cube
from froxel.render.passes.sky import pack_atmosphere
from froxel.scene.environment import Environment, Sky, equirect_direction
from tests.reference import ibl as ref

pytestmark = pytest.mark.gpu

SMALL = IblSettings(
    cube_size=32,
    irradiance_size=8,
    irradiance_source_size=16,
    min_face_size=8,
    prefilter_samples=64,
)


def precompute(shared, environment, settings=SMALL):
    """Run the precomputation graph; return the source cube's mips, the irradiance and the
    prefiltered mips as float64 (6, n, n, 3) arrays."""
    pre = IblPrecompute(shared)
    job = pre.job(environment, settings)
    pre.run(job)
    source, irradiance, prefiltered = job.source, job.irradiance, job.prefiltered
    dev = shared.device

    def rgb(a):
        return a[..., :3].astype(np.float64)

    return (
        [rgb(read_cube(dev, source, m)) for m in range(source.mip_level_count)],
        rgb(read_cube(dev, irradiance)),
        [rgb(read_cube(dev, prefiltered, m)) for m in range(prefiltered.mip_level_count)],
    )


def equirect_grid(h):
    v, u = np.mgrid[0:h, 0 : 2 * h]
    return equirect_direction((u + 0.5) / (2 * h), (v + 0.5) / h)


def spot_map(h=64, center=(0.3, 0.5, -0.8), radius_deg=10.0, value=50.0):
    """Dim grey with one bright disk."""
    c = np.asarray(center, float)
    c /= np.linalg.norm(c)
    inside = equirect_grid(h) @ c > np.cos(np.radians(radius_deg))
    return (np.where(inside[..., None], value, 0.05) * np.ones(3)).astype(np.float32)


def test_equirect_to_cube_matches_reference(shared):
    rng = np.random.default_rng(7)
    img = rng.uniform(0.0, 4.0, (32, 64, 3)).astype(np.float32)
    sources, _, _ = precompute(shared, Environment.from_image(img))
    # The precompute takes at least 2 x 2 taps per texel (more for maps finer than the cube).
    want = ref.equirect_to_cube(img, 32, supersample=2)
    # f32 angles shift the taps by ~1e-4 texel: on a map of noise that moves values by <1 %.
    np.testing.assert_allclose(sources[0], want, rtol=0.01, atol=0.02)
    assert np.abs(sources[0] - want).mean() < 2e-3


def test_cube_mips_are_box_filtered(shared):
    rng = np.random.default_rng(8)
    img = rng.uniform(0.0, 4.0, (32, 64, 3)).astype(np.float32)
    sources, _, _ = precompute(shared, Environment.from_image(img))
    assert len(sources) == 6  # 32 .. 1
    for fine, coarse in itertools.pairwise(sources):
        n = coarse.shape[1]
        mean = fine.reshape(6, n, 2, n, 2, 3).mean(axis=(2, 4))
        np.testing.assert_allclose(coarse, mean, rtol=3e-3, atol=1e-4)


def test_constant_environment(shared):
    """Constant radiance L: irradiance pi L everywhere, and every roughness level is L."""
    L = np.array([0.7, 0.5, 0.25])
    _, irradiance, prefiltered = precompute(shared, Environment.uniform(*L))
    np.testing.assert_allclose(irradiance, np.broadcast_to(np.pi * L, irradiance.shape), rtol=2e-3)
    assert len(prefiltered) == SMALL.levels(32) == 3
    for level in prefiltered:
        np.testing.assert_allclose(level, np.broadcast_to(L, level.shape), rtol=2e-3)


def test_prefiltered_mip0_is_the_source(shared):
    sources, _, prefiltered = precompute(shared, Environment.from_image(spot_map()))
    np.testing.assert_array_equal(prefiltered[0], sources[0])


@pytest.mark.parametrize("level", [1, 3])
def test_bright_spot_prefilter_matches_ggx_convolution(shared, level):
    """A small bright light, GGX-convolved: the importance-sampled, mip-filtered GPU estimate
    against the integral over the source cube (float64). Level 3 of 3 is roughness 1."""
    settings = IblSettings(cube_size=64, irradiance_size=8, min_face_size=8, prefilter_samples=128)
    sources, _, prefiltered = precompute(shared, Environment.from_image(spot_map()), settings)
    levels = len(prefiltered)
    assert levels == 4
    got = prefiltered[level]
    # The reference at a random subset of texels keeps the float64 integral small.
    n = got.shape[1]
    rng = np.random.default_rng(level)
    pick = rng.choice(6 * n * n, size=min(6 * n * n, 400), replace=False)
    got = got.reshape(-1, 3)[pick]
    dirs = ref.cube_directions(n).reshape(-1, 3)[pick]
    want = ref.prefilter_integral(sources[0], dirs, level / (levels - 1))
    peak = want.max()
    assert peak > 0.5  # the spot shows
    assert np.abs(got - want).max() < 0.05 * peak
    assert np.abs(got - want).mean() < 0.06 * want.mean()


def test_irradiance_of_a_bright_spot(shared):
    sources, irradiance, _ = precompute(shared, Environment.from_image(spot_map()))
    want = ref.irradiance_integral(sources[0], ref.cube_directions(8))
    assert np.abs(irradiance - want).max() < 0.01 * want.max()


def test_orientation_of_cube_faces(shared):
    """A map coloured by the axis each direction is closest to lands on that cube face."""
    colors = np.eye(3).repeat(2, axis=0) * np.array([1, 0.5] * 3)[:, None]  # +X, -X, +Y, ...
    d = equirect_grid(64)
    axis = np.argmax(np.abs(d), axis=-1)
    face = 2 * axis + (np.take_along_axis(d, axis[..., None], -1)[..., 0] < 0)
    sources, _, _ = precompute(shared, Environment.from_image(colors[face].astype(np.float32)))
    c = 16  # the face centres: far from any edge, one colour each
    for f in range(6):
        np.testing.assert_allclose(
            sources[0][f, c - 4 : c + 4, c - 4 : c + 4],
            np.broadcast_to(colors[f], (8, 8, 3)),
            atol=1e-3,
        )


def test_sky_matches_brute_force_single_scattering(shared):
    """Without its multiple scattering, the sky (LUTs, then the cube from the sky-view LUT) is
    the single-scattering integral marched in plain 3D geometry (tests/test_sky.py checks the
    full model against its own twins)."""
    sky = Sky(sun_elevation=25.0, sun_azimuth=120.0, turbidity=2.5, multiple_scattering=0.0)
    sources, _, _ = precompute(
        shared, Environment.sky(sky), IblSettings(cube_size=16, min_face_size=8, irradiance_size=4)
    )
    cube = sources[0]
    dirs = ref.cube_directions(16)
    rng = np.random.default_rng(5)
    picks = [(f, *rng.integers(0, 16, 2)) for f in range(6) for _ in range(3)]
    picks += [(4, 8, 8), (4, 7, 8)]  # straddling the horizon (+Z face centre rows)
    params = {name: pack_atmosphere(sky)[name] for name in pack_atmosphere(sky).dtype.names}
    want = ref.sky_radiance(np.array([dirs[f, y, x] for f, y, x in picks]), params)
    got = np.array([cube[f, y, x] for f, y, x in picks])
    np.testing.assert_allclose(got, want, rtol=0.04, atol=1e-3 * want.max())


def test_sky_sun_moves_the_light(shared):
    """Changing the sun changes the sky (a new map): the brightest texel follows the sun."""
    for azimuth in (30.0, 250.0):
        sky = Sky(sun_elevation=20.0, sun_azimuth=azimuth)
        _, irradiance, _ = precompute(
            shared,
            Environment.sky(sky),
            IblSettings(cube_size=16, min_face_size=8, irradiance_size=4),
        )
        dirs = ref.cube_directions(4).reshape(-1, 3)
        brightest = dirs[np.argmax(irradiance.reshape(-1, 3).sum(axis=1))]
        assert brightest @ sky.sun_direction > 0.7


def test_environment_cache_memory_and_disk(shared, tmp_path, monkeypatch):
    """The second request hits memory; a new cache (next start) loads the file from disk; the
    maps from disk equal those computed."""
    from froxel.io import write_exr

    monkeypatch.setenv("FROXEL_CACHE_DIR", str(tmp_path))
    path = write_exr(tmp_path / "spot.exr", spot_map(32))
    environment = Environment.from_file(path)
    cache = EnvironmentCache(shared)
    first = cache.get(environment, SMALL)
    assert cache.get(environment, SMALL) is first and cache.builds == 1
    assert len(list(tmp_path.glob("ibl-*.fxc"))) == 1
    fresh = EnvironmentCache(shared)
    loaded = fresh.get(environment, SMALL)
    assert fresh.builds == 0
    a, b = first.read(shared.device), loaded.read(shared.device)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    # Other settings are other maps; so is a changed file.
    assert fresh.get(environment, IblSettings(cube_size=16, irradiance_size=4)).levels == 2
    write_exr(path, spot_map(32) * 2)
    fresh.get(Environment.from_file(path), SMALL)
    assert fresh.builds == 2


@pytest.mark.parametrize("cube_format", ["rgba32float", "rgba16float"])
def test_a_sun_keeps_its_energy(shared, cube_format):
    """A sun far brighter than float16 holds (65504; issue 13: float16 maps cut 8-16 % of a
    sunny HDR): in float32 cubes the solid-angle mean of the source cube, of every prefiltered
    mip and of irradiance / pi equals the equirect map's. The float16 fallback (adapters that
    cannot filter float32) warns that it clips and loses nearly all of the sun."""
    from froxel.render.ibl.checks import cube_mean, equirect_mean

    pixels = spot_map(128, radius_deg=5.0, value=2.0e6)
    expected = equirect_mean(pixels)
    settings = dataclasses.replace(SMALL, cube_size=64, cube_format=cube_format)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        source, irradiance, prefiltered = precompute(
            shared, Environment.from_image(pixels), settings
        )
    clip_warnings = [w for w in caught if "clipped" in str(w.message)]

    def mean(cube):
        return cube_mean(np.concatenate([cube, np.ones_like(cube[..., :1])], axis=-1))

    if cube_format == "rgba16float":
        assert len(clip_warnings) == 1
        assert mean(source[0]).max() < 0.1 * expected.max()
        return
    assert not clip_warnings
    np.testing.assert_allclose(mean(source[0]), expected, rtol=0.02)
    for level, mip in enumerate(prefiltered):
        np.testing.assert_allclose(mean(mip), expected, rtol=0.05, err_msg=f"mip {level}")
    np.testing.assert_allclose(mean(irradiance) / np.pi, expected, rtol=0.05)


def _map_energy(shared, environment, settings):
    """The solid-angle means of (source cube, irradiance / pi) against the equirect map's."""
    from froxel.render.ibl.checks import cube_mean, equirect_mean

    source, irradiance, _ = precompute(shared, environment, settings)

    def mean(cube):
        return cube_mean(np.concatenate([cube, np.ones_like(cube[..., :1])], axis=-1))

    expected = equirect_mean(environment.equirect())
    return mean(source[0]) / expected, mean(irradiance) / np.pi / expected


def test_a_small_sun_near_the_zenith_keeps_its_energy(shared):
    """royal_esplanade's sun stands 83 degrees high, where a row of the map spans 1/8 of the
    angle it spans at the equator: taps spaced for the equator lost 15 % of its energy
    (equalize_rows fixes it). Here a 0.6-degree sun at 83.5 degrees holds most of the map's."""
    from froxel.scene.environment import compass_direction

    d = equirect_grid(512)
    sun = d @ compass_direction(83.5, 40.0) > np.cos(np.radians(0.6))
    pixels = np.where(sun[..., None], 4.0e4, 0.5).astype(np.float32) * np.ones(3, np.float32)
    environment = Environment.from_image(pixels)
    settings = dataclasses.replace(SMALL, cube_size=128)
    radiance, irradiance = _map_energy(shared, environment, settings)
    np.testing.assert_allclose(radiance, 1.0, atol=0.01)
    np.testing.assert_allclose(irradiance, 1.0, atol=0.03)


@pytest.mark.parametrize(
    "name", ["courtyard.exr", "royal_esplanade_1k.hdr", "studio.exr", "venice_sunset_1k.hdr"]
)
def test_sample_environments_keep_their_energy(shared, name):
    """The shared sample HDRs (skipped without ../shared/assets): the cube's mean radiance
    within 1 % of the file's, the irradiance's within 3 %."""
    from tests.conftest import ASSETS

    path = ASSETS / "environments" / name
    if not path.is_file():
        pytest.skip(f"{path} is not here (the shared sample assets)")
    settings = dataclasses.replace(SMALL, cube_size=128)
    radiance, irradiance = _map_energy(shared, Environment.from_file(path), settings)
    np.testing.assert_allclose(radiance, 1.0, atol=0.01)
    np.testing.assert_allclose(irradiance, 1.0, atol=0.03)
