"""Image-based lighting in rendered frames: white furnace, per-pixel agreement with the numpy
split-sum twin for every BRDF model, orientation, background modes, occlusion, the sky's sun and
the default-light rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from froxel.render.ibl import IblSettings
from froxel.render.renderer import Renderer
from froxel.scene.camera import look_at
from froxel.scene.environment import Environment, Sky, equirect_direction
from froxel.scene.geometry import uv_sphere
from froxel.scene.types import (
    Camera,
    CameraView,
    Image,
    Light,
    LightType,
    Material,
    Mesh,
    Node,
    Scene,
    Texture,
    TextureRef,
)
from tests.conftest import ASSETS
from tests.reference import ibl as ref

pytestmark = [pytest.mark.gpu, pytest.mark.image]

SIZE = (48, 48)
IBL = IblSettings(cube_size=32, irradiance_size=8, irradiance_source_size=16, prefilter_samples=64)
# An orthographic camera on +Z looking down -Z at a unit sphere: every view ray is -Z.
ORTHO = CameraView(
    Camera(type="orthographic", xmag=1.05, ymag=1.05, znear=0.1, zfar=10.0),
    look_at(np.array([0.0, 0.0, 4.0]), np.zeros(3)),
)


def sphere_scene(material: Material, lights: list[tuple[Light, np.ndarray]] = ()) -> Scene:
    scene = Scene(name="sphere")
    scene.materials.append(material)
    prim = uv_sphere(1.0, 96, 48)
    prim.material = 0
    scene.meshes.append(Mesh([prim]))
    scene.add_node(Node(mesh=0))
    for light, matrix in lights:
        scene.lights.append(light)
        scene.add_node(Node(matrix=matrix, light=len(scene.lights) - 1))
    return scene


def renderer(env, **kwargs) -> Renderer:
    kwargs.setdefault("hdr_format", "rgba32float")
    kwargs.setdefault("ibl", IBL)
    return Renderer(size=SIZE, env=env, tonemap="none", **kwargs)


def interior(frame) -> np.ndarray:
    """Pixels fully inside the sphere and not grazing (NoV > 0.25): the normal AOV's z is NoV
    for an orthographic camera looking down -Z."""
    covered = frame.aovs["coverage"]
    inner = covered.copy()
    for axis in (0, 1):
        for shift in (1, -1):
            inner &= np.roll(covered, shift, axis=axis)
    return inner & (frame.aovs["normal"][..., 2] > 0.25)


def expected_uniform(model, base, metallic, roughness, nov, L=1.0):
    """ibl_radiance in a constant environment per pixel: the float64 LUT tabulated over NoV.
    Image-based light uses the material's roughness unclamped (only punctual lights clamp)."""
    r = roughness
    grid = np.linspace(0.2, 1.0, 33)
    table = np.array([ref.ibl_radiance_uniform(model, base, metallic, g, r, L) for g in grid])
    return np.stack([np.interp(nov, grid, table[:, c]) for c in range(3)], axis=-1)


ROUGHNESS = (0.0, 0.25, 0.5, 0.75, 1.0)


@pytest.mark.parametrize("roughness", ROUGHNESS)
def test_white_furnace_gltf_ms(shared, roughness):
    """gltf-ms: a white metal sphere in uniform:1,1,1 without lights is indistinguishable from
    the background, and a white dielectric reflects at most what arrives."""
    r = renderer("uniform:1,1,1", brdf="gltf-ms")
    for metallic in (1.0, 0.0):
        scene = sphere_scene(Material(metallic_factor=metallic, roughness_factor=roughness))
        frame = r.render(scene, camera=ORTHO, hdr=True, aovs=True)
        assert r.gpu_scene(scene).light_count == 0  # an environment: no default light
        background = frame.hdr[~frame.aovs["coverage"]]
        np.testing.assert_allclose(background, 1.0, rtol=1e-3)
        sphere = frame.hdr[interior(frame)]
        if metallic == 1.0:
            np.testing.assert_allclose(sphere, 1.0, atol=0.02)
        else:
            assert sphere.max() <= 1.02
            assert sphere.min() > 0.97  # energy conserving *and* preserving


@pytest.mark.parametrize("model", ["seed", "gltf", "gltf-ms"])
@pytest.mark.parametrize("roughness", (0.0, 0.5, 1.0))
@pytest.mark.parametrize("metallic", (0.0, 1.0))
def test_ibl_matches_numpy_split_sum(shared, model, roughness, metallic):
    """Every pixel of a sphere in a constant environment against ibl_radiance's float64 twin
    (which also records the energy the single-scattering models lose)."""
    base = np.array([0.9, 0.6, 0.3])
    r = renderer("uniform:0.8,0.8,0.8", brdf=model)
    scene = sphere_scene(
        Material(
            base_color_factor=(*base, 1.0), metallic_factor=metallic, roughness_factor=roughness
        )
    )
    frame = r.render(scene, camera=ORTHO, hdr=True, aovs=True)
    mask = interior(frame)
    nov = frame.aovs["normal"][mask][:, 2]
    want = expected_uniform(model, base, metallic, roughness, nov, L=0.8)
    np.testing.assert_allclose(frame.hdr[mask], want, rtol=0.015, atol=2e-3)


@pytest.mark.parametrize("model", ["seed", "gltf"])
def test_single_scattering_energy_loss_is_recorded(shared, model):
    """The known loss, not hidden: a white metal of roughness 1 seen head-on (NoV = 1) in
    uniform:1,1,1 reflects A + B = 1 - ln 2 = 0.307 in both single-scattering models (D = 1/pi;
    seed: G1(NoL) = 2 NoL / (1 + NoL); glTF: V = 1 / (2 (1 + NoL)); both integrate to
    int_0^1 mu / (1 + mu) dmu), where gltf-ms reflects 1."""
    loss = 1.0 - math.log(2.0)
    assert ref.dfg_integrate(1.0, 1.0)[
        [0, 1] if model == "gltf" else [2, 3]
    ].sum() == pytest.approx(loss, abs=1e-3)
    scene = sphere_scene(Material(metallic_factor=1.0, roughness_factor=1.0))
    for brdf, expected in ((model, loss), ("gltf-ms", 1.0)):
        frame = renderer("uniform:1,1,1", brdf=brdf).render(scene, camera=ORTHO, hdr=True)
        centre = frame.hdr[23:25, 23:25]
        # The LUT's last texel centre is roughness 0.996, where A + B is 1.8 % higher.
        np.testing.assert_allclose(centre, expected, rtol=0.025)


def six_colour_map(h: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """An equirect map whose colour says which axis (+X, -X, +Y, -Y, +Z, -Z) is nearest."""
    colors = np.array(
        [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1], [0, 1, 1]], dtype=np.float32
    )
    v, u = np.mgrid[0:h, 0 : 2 * h]
    d = equirect_direction((u + 0.5) / (2 * h), (v + 0.5) / h)
    axis = np.argmax(np.abs(d), axis=-1)
    face = 2 * axis + (np.take_along_axis(d, axis[..., None], -1)[..., 0] < 0)
    return colors[face], colors


def nearest(colors: np.ndarray, rgb: np.ndarray) -> int:
    return int(np.argmin(np.linalg.norm(colors - rgb / max(rgb.max(), 1e-6), axis=1)))


@pytest.mark.parametrize("rotation", [0.0, 90.0])
def test_mirror_sphere_orientation(shared, rotation):
    """glTF is +Y up, right handed. A mirror sphere seen from +Z reflects +Z at its centre, +X on
    its right, +Y at its top, -Z at its rim; the background behind it is -Z. Turning the map by
    90 degrees about +Y brings what was at +X to -Z (right-hand rule)."""
    img, colors = six_colour_map()
    r = renderer(Environment.from_image(img, "six colours"), env_rotation=rotation)
    r.size = (96, 96)
    scene = sphere_scene(Material(metallic_factor=1.0, roughness_factor=0.0))
    frame = r.render(scene, camera=ORTHO, hdr=True)
    hdr = frame.hdr
    c, radius = 47.5, 47.5 / 1.05

    def at(x: float, y: float) -> int:  # sphere coordinates (+x right, +y up) -> colour index
        return nearest(colors, hdr[round(c - y * radius), round(c + x * radius)])

    X, NX, Y, NY, Z, NZ = range(6)
    # The map axis seen along each world axis: turned by 90 degrees, world +X sees the map's
    # +Z, world -Z its +X, and so on round the +Y axis.
    seen = {X: Z, NZ: X, Z: NX, NX: NZ} if rotation == 90.0 else {}

    def world(axis: int) -> int:
        return seen.get(axis, axis)

    assert at(0.0, 0.0) == world(Z)
    assert at(0.65, 0.0) == world(X)
    assert at(-0.65, 0.0) == world(NX)
    assert at(0.0, 0.65) == world(Y)
    assert at(0.0, -0.65) == world(NY)
    assert at(0.97, 0.0) == world(NZ)
    assert nearest(colors, hdr[1, 1]) == world(NZ)  # background along -Z


def test_background_modes(shared):
    scene = sphere_scene(Material(metallic_factor=0.0, roughness_factor=0.5))
    r = renderer("uniform:0.5,0.25,0.125", env_intensity=2.0)
    frame = r.render(scene, camera=ORTHO, hdr=True, aovs=True)
    bg = ~frame.aovs["coverage"]
    np.testing.assert_allclose(
        frame.hdr[bg], np.broadcast_to([1.0, 0.5, 0.25], frame.hdr[bg].shape), rtol=1e-3
    )
    assert np.all(frame.image[..., 3] == 255)
    r.background = "color:0.2,0.3,0.4"
    frame = r.render(scene, camera=ORTHO, hdr=True)
    np.testing.assert_allclose(
        frame.hdr[bg], np.broadcast_to([0.2, 0.3, 0.4], frame.hdr[bg].shape), rtol=1e-3
    )
    r.background = "transparent"
    frame = r.render(scene, camera=ORTHO, hdr=True)
    assert np.all(frame.image[bg][:, 3] == 0) and np.all(frame.hdr[bg] == 0.0)
    inner = interior(r.render(scene, camera=ORTHO, aovs=True))
    assert np.all(frame.image[inner][:, 3] == 255)


def test_occlusion_scales_indirect_light_only(shared):
    """Occlusion halves image-based lighting and leaves direct light and emission alone."""
    from froxel.scene.builtin import directional_light_matrix

    def scene_with(occlusion: bool, lights=()) -> Scene:
        m = Material(metallic_factor=0.0, roughness_factor=0.6, emissive_factor=(0.1, 0.0, 0.0))
        s = sphere_scene(m, lights)
        if occlusion:
            s.images.append(Image(np.full((1, 1, 4), (128, 255, 255, 255), np.uint8)))
            s.textures.append(Texture(0))
            m.occlusion_texture = TextureRef(0, scale=1.0)
        return s

    ao = 128 / 255
    r = renderer("uniform:1,1,1")
    plain = r.render(scene_with(False), camera=ORTHO, hdr=True, aovs=True)
    occluded = r.render(scene_with(True), camera=ORTHO, hdr=True)
    mask = interior(plain)
    emission = np.array([0.1, 0.0, 0.0])
    np.testing.assert_allclose(
        occluded.hdr[mask] - emission, (plain.hdr[mask] - emission) * ao, rtol=5e-3, atol=1e-4
    )
    sun = [
        (
            Light(LightType.DIRECTIONAL, intensity=2.0),
            directional_light_matrix(np.array([0.3, 0.4, 1.0])),
        )
    ]
    r.env = None
    lit = r.render(scene_with(False, sun), camera=ORTHO, hdr=True)
    lit_occluded = r.render(scene_with(True, sun), camera=ORTHO, hdr=True)
    np.testing.assert_allclose(lit_occluded.hdr[mask], lit.hdr[mask], rtol=1e-5)


def test_default_light_rule_and_sky_sun(shared):
    scene = sphere_scene(Material(metallic_factor=0.0))
    r = renderer(None)
    r.render(scene, camera=ORTHO)
    assert r.gpu_scene(scene).light_count == 1  # no environment: the default light
    r.env = "uniform:1,1,1"
    r.render(scene, camera=ORTHO)
    assert r.gpu_scene(scene).light_count == 0
    sky = Sky(sun_elevation=30.0, sun_azimuth=100.0)
    r.env = Environment.sky(sky)
    r.env_rotation = 40.0
    r.env_intensity = 0.5
    r.ibl = IblSettings(
        cube_size=16, irradiance_size=4, sky_view_steps=16, sky_transmittance_steps=32
    )
    r.render(scene, camera=ORTHO)
    gscene = r.gpu_scene(scene)
    assert gscene.light_count == 1  # only the sky's sun
    light = gscene.lights_array[0]
    towards = -light["direction"]
    from froxel.scene.environment import rotation_y

    np.testing.assert_allclose(towards, rotation_y(40.0) @ sky.sun_direction, atol=1e-6)
    np.testing.assert_allclose(light["color"], sky.sun_transmittance(), rtol=1e-5)
    assert light["intensity"] == pytest.approx(sky.sun_illuminance * 0.5)
    r.env = Environment.sky(sky, sun=False)
    r.render(scene, camera=ORTHO)
    assert r.gpu_scene(scene).light_count == 0
    r.env = Environment.sky(Sky(sun_elevation=-10.0))
    r.render(scene, camera=ORTHO)
    assert r.gpu_scene(scene).light_count == 0  # night: no sun


def test_changing_the_sun_updates_the_lighting(shared):
    """A white sphere under the sky is brightest on the side of the sun, wherever it moves."""
    scene = sphere_scene(Material(metallic_factor=0.0, roughness_factor=1.0))
    ibl = IblSettings(
        cube_size=16, irradiance_size=4, sky_view_steps=16, sky_transmittance_steps=32
    )
    for azimuth in (60.0, 300.0):  # sun towards east (+X), then west (-X), behind the camera
        sky = Sky(sun_elevation=20.0, sun_azimuth=azimuth, sun=False)  # sky light only
        r = renderer(Environment.sky(sky), ibl=ibl)
        frame = r.render(scene, camera=ORTHO, hdr=True, aovs=True)
        mask = interior(frame)
        n = frame.aovs["normal"][mask]
        lum = frame.hdr[mask].sum(axis=1)
        brightest = n[np.argmax(lum)]
        assert brightest @ sky.sun_direction > 0.6


def test_sun_disk_in_the_background(shared):
    """Looking at the sun shows its disk, the sun's illuminance spread over its solid angle."""
    sky = Sky(sun_elevation=10.0, sun_azimuth=180.0)
    ibl = IblSettings(
        cube_size=16, irradiance_size=4, sky_view_steps=16, sky_transmittance_steps=32
    )
    eye = np.zeros(3)
    towards = sky.sun_direction
    cam = CameraView(Camera(yfov=math.radians(2.0), znear=0.01), look_at(eye, eye + towards))
    r = Renderer(size=(33, 33), env=Environment.sky(sky), ibl=ibl, hdr_format="rgba32float")
    frame = r.render(Scene(), camera=cam, hdr=True)
    np.testing.assert_allclose(
        frame.hdr[16, 16], sky.sun_disk_radiance() + frame.hdr[0, 16], rtol=0.02
    )
    assert frame.hdr[0, 0].max() < 1e-3 * frame.hdr[16, 16].max()


def test_cli_transparent_background_writes_rgba(tmp_path):
    from PIL import Image as PILImage

    from froxel.app.cli import main

    out = tmp_path / "spheres.png"
    code = main(
        [
            "render",
            "builtin:spheres",
            "--size",
            "48x36",
            "--env",
            "uniform:0.5,0.5,0.5",
            "--background",
            "transparent",
            "-o",
            str(out),
        ]
    )
    assert code == 0
    img = np.asarray(PILImage.open(out))
    assert img.shape == (36, 48, 4)
    assert img[0, 0, 3] == 0 and img[-1, 24, 3] == 255  # sky transparent, ground opaque
    code = main(
        [
            "render",
            "builtin:spheres",
            "--size",
            "48x36",
            "--env",
            "uniform:0.5,0.5,0.5",
            "-o",
            str(out),
        ]
    )
    assert code == 0 and np.asarray(PILImage.open(out)).shape == (36, 48, 3)


def test_cli_broken_environment_file_names_it(tmp_path, capsys):
    from froxel.app.cli import main

    bad = tmp_path / "broken.hdr"
    bad.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n\x02\x02")
    code = main(
        [
            "render",
            "builtin:spheres",
            "--size",
            "16x16",
            "--env",
            str(bad),
            "-o",
            str(tmp_path / "o.png"),
        ]
    )
    assert code == 3
    assert str(bad) in capsys.readouterr().err


@pytest.mark.skipif(not ASSETS.is_dir(), reason="shared assets (../shared/assets) not present")
def test_spheres_rough_metals_blur_smooth_metals_mirror(shared):
    """builtin:spheres in an HDRI: the smooth metal sphere shows the map's detail, the rough one
    a blur of it (high-frequency energy of log luminance inside each sphere)."""
    from froxel.scene import load_builtin

    r = Renderer(
        size=(160, 160),
        env=str(ASSETS / "environments" / "venice_sunset_1k.hdr"),
        ibl=IblSettings(cube_size=128, prefilter_samples=64),
        default_light="off",
        hdr_format="rgba32float",
    )
    scene = load_builtin("spheres")
    for node in scene.nodes:  # the environment alone
        node.light = None
    frame = r.render(scene, hdr=True, aovs=True)
    log_lum = np.log(frame.hdr @ np.array([0.2126, 0.7152, 0.0722]) + 1e-4)
    detail = np.abs(
        4 * log_lum
        - np.roll(log_lum, 1, 0)
        - np.roll(log_lum, -1, 0)
        - np.roll(log_lum, 1, 1)
        - np.roll(log_lum, -1, 1)
    )

    def sphere(roughness: float) -> np.ndarray:
        a = frame.aovs
        mask = (a["metallic"] > 0.99) & (np.abs(a["roughness"] - roughness) < 0.01)
        inner = mask.copy()
        for axis in (0, 1):
            for shift in (2, -2):
                inner &= np.roll(mask, shift, axis=axis)
        assert inner.sum() > 30
        return detail[inner]

    # The smoothest sphere keeps roughness 0 (the environment's sharpest mip): only punctual
    # lights clamp roughness, so nothing of a blurrier mip leaks into a mirror.
    smooth, rough = sphere(0.0), sphere(1.0)
    assert np.median(smooth) > 4 * np.median(rough)
