"""Punctual lights (shaders/lights.wgsl): the functions through the harness, against the twins
of tests/reference/lights.py built from the scene's Light (not from the packed GPU record), and
whole renders of planes under directional, point and spot lights compared per pixel."""

from __future__ import annotations

import math

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.render.lighting import light_influence_radius, pack_lights
from froxel.render.renderer import Renderer, exposure_scale
from froxel.scene.geometry import plane, quad_xy
from froxel.scene.transforms import translation
from froxel.scene.types import Light, LightType, Material, Scene
from tests.harness import (
    SHADING_LIBRARY,
    add_light,
    add_mesh,
    as_f32_bits,
    assert_images_close,
    light_matrix,
    map_rows,
    orthographic_view,
)
from tests.reference import lights as ref

SIZE = (64, 64)

SAMPLE_LIGHT: tuple[str, str] = (
    "test_lights_sample.wgsl",
    """\
@group(2) @binding(2) var<storage, read> test_lights: array<Light>;

// a.xyz: surface point, a.w: light index (u32 bits)
fn under_test(x: HarnessArgs) -> HarnessResult {
    let light = test_lights[bitcast<u32>(x.a.w)];
    let s = sample_light(light, x.a.xyz);
    let to_light = light.position - x.a.xyz;
    let d2 = dot(to_light, to_light);
    var r: HarnessResult;
    r.a = vec4f(s.L, distance_attenuation(d2, light.range, light.influence_radius));
    r.b = vec4f(s.illuminance, spot_attenuation(light, s.L));
    return r;
}
""",
)

CUTOFF = 1e-4

LIGHTS: list[tuple[Light, np.ndarray]] = [
    (
        Light(LightType.DIRECTIONAL, color=(1.0, 0.5, 0.25), intensity=3.0),
        light_matrix((0.0, 0.0, 0.0), (0.3, -1.0, 0.2)),
    ),
    (
        Light(LightType.POINT, color=(0.8, 1.0, 0.6), intensity=20.0, range=4.0),
        light_matrix((0.5, 2.0, -0.3), (0.0, 0.0, -1.0)),
    ),
    (Light(LightType.POINT, intensity=5.0), light_matrix((0.0, 1.0, 0.0), (0.0, 0.0, -1.0))),
    (
        Light(
            LightType.SPOT, intensity=50.0, range=6.0, inner_cone_angle=0.2, outer_cone_angle=0.5
        ),
        light_matrix((0.0, 3.0, 0.0), (0.0, -1.0, 0.1)),
    ),
    (
        Light(LightType.SPOT, color=(0.2, 0.4, 1.0), intensity=8.0, outer_cone_angle=0.7),
        light_matrix((1.0, 1.0, 1.0), (-1.0, -1.0, 0.0)),
    ),
    # A hard-edged cone: inner = outer, so spot_scale is KHR's 1 / 0.001 clamp.
    (
        Light(LightType.SPOT, intensity=4.0, range=5.0, inner_cone_angle=0.4, outer_cone_angle=0.4),
        light_matrix((0.0, 2.0, 0.0), (0.0, -1.0, 0.0)),
    ),
]


def light_points(twin: ref.PunctualLight, rng: np.random.Generator) -> np.ndarray:
    """Points around a light: random ones, distances from 1 cm to past the range along random
    directions, and for spots directions across the cone edges."""
    pts = [rng.uniform(-5, 5, (200, 3))]
    if twin.kind != LightType.DIRECTIONAL:
        reach = twin.range if twin.range is not None else 8.0
        dirs = rng.normal(size=(60, 3))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        dist = np.geomspace(0.01, 1.2 * reach, 60)
        pts.append(twin.position + dirs * dist[:, None])
    if twin.kind == LightType.SPOT:
        axis = twin.direction
        side = np.cross(axis, [0.3, 0.5, 0.8])
        side /= np.linalg.norm(side)
        angles = np.linspace(0.0, 1.3 * twin.outer_cone_angle, 80)
        dirs = np.cos(angles)[:, None] * axis + np.sin(angles)[:, None] * side
        pts.append(twin.position + 2.0 * dirs)
    return np.concatenate(pts)


def test_sample_light_matches_twin(shared) -> None:
    packed = pack_lights(LIGHTS, CUTOFF)
    assert [int(k) for k in packed["kind"]] == [0, 1, 1, 2, 2, 2], "directional lights first"
    rng = np.random.default_rng(7)
    for index, (light, world) in enumerate(LIGHTS):
        twin = ref.PunctualLight.from_scene(light, world, CUTOFF)
        P = light_points(twin, rng).astype(np.float32).astype(np.float64)
        args = np.column_stack([P, as_f32_bits(np.full(len(P), index))])
        out = map_rows(shared, SHADING_LIBRARY, SAMPLE_LIGHT, args, inputs={2: packed})
        out = out.astype(np.float64)
        L, E = ref.sample_light(twin, P)
        np.testing.assert_allclose(out[:, 0:3], L, atol=2e-6, err_msg=f"L of light {index}")
        if twin.kind == LightType.DIRECTIONAL:
            np.testing.assert_allclose(out[:, 4:7], E, rtol=1e-6)
            continue
        d2 = np.sum((twin.position - P) ** 2, axis=1)
        att = ref.distance_attenuation(d2, twin.range, twin.influence_radius)
        # The window 1 - (d / range)^4 (and 1/d^2 - 1/R^2) cancels in f32 near the range:
        # allow 1e-6 of the unwindowed 1/d^2 on top of the relative error.
        att_err = np.abs(out[:, 3] - att)
        assert np.all(att_err <= 2e-5 * att + 1e-6 / d2), f"distance_attenuation of light {index}"
        cos_gap = math.cos(twin.inner_cone_angle) - math.cos(twin.outer_cone_angle)
        spot_scale = 1.0 / max(cos_gap, 0.001)
        # t = cd * scale + offset: f32 cancellation of ~1e-7 * scale in t.
        inverse_square = light.intensity * max(light.color) / d2
        atol = inverse_square * 2e-6 * (1.0 + (spot_scale if twin.kind == LightType.SPOT else 0))
        assert np.all(np.abs(out[:, 4:7] - E) <= 1e-5 * np.abs(E) + atol[:, None]), index
        if twin.kind == LightType.SPOT:
            spot = ref.spot_attenuation(twin, L)
            np.testing.assert_allclose(out[:, 7], spot, atol=4e-7 * spot_scale)


def test_distance_attenuation_edges(shared) -> None:
    """At d = range the window is 0, beyond it stays 0; without a range the falloff reaches 0
    exactly at the influence radius and stays there."""
    light = Light(LightType.POINT, intensity=2.0)
    lights = [
        (Light(LightType.POINT, intensity=2.0, range=3.0), light_matrix((0, 0, 0), (0, 0, -1))),
        (light, light_matrix((0, 0, 0), (0, 0, -1))),
    ]
    cutoff = 0.02
    packed = pack_lights(lights, cutoff)
    radius = light_influence_radius(light, cutoff)
    assert radius == pytest.approx(
        ref.PunctualLight.from_scene(light, np.eye(4), cutoff).influence_radius
    )
    assert radius == pytest.approx(10.0)
    x = np.array([1.0, 2.9, 3.0, 3.5, 9.0, 9.99, 10.0, 10.5, 100.0])
    rows = [(xi, 0.0, 0.0, i) for i in range(2) for xi in x]
    P = np.array([r[:3] for r in rows])
    args = np.column_stack([P, as_f32_bits(np.array([r[3] for r in rows]))])
    att = map_rows(shared, SHADING_LIBRARY, SAMPLE_LIGHT, args, inputs={2: packed})[:, 3]
    ranged, unranged = att[: x.size], att[x.size :]
    assert np.all(ranged[x >= 3.0] == 0.0) and np.all(ranged[x < 3.0] > 0.0)
    assert np.all(unranged[x >= 10.0] == 0.0) and np.all(unranged[x < 10.0] > 0.0)
    near = x < 10
    # 1/d^2 - 1/R^2 cancels in f32 close to R: compare against 1e-6 of the 1/d^2 term.
    err = np.abs(unranged[near] - (1 / x[near] ** 2 - 1 / 100.0))
    assert np.all(err <= 1e-6 / x[near] ** 2)


# --- Renders ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def renderer(gpu) -> Renderer:
    return Renderer(
        env=None,
        size=SIZE,
        hdr_format="rgba32float",
        brdf="gltf",
        tonemap="none",
        default_light="off",
        gpu=gpu,
    )


@pytest.fixture(scope="module")
def lut(shared) -> np.ndarray:
    return read_texture(shared.device, shared.dfg_lut).astype(np.float64)


def render_lit_plane(
    renderer: Renderer,
    material: Material,
    lights: list[tuple[Light, np.ndarray]],
    lut: np.ndarray,
    *,
    plane_size: float,
    half_view: float,
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """A horizontal plane (+Y up) seen from above by an orthographic camera, lit by ``lights``:
    returns (HDR, twin radiance at every pixel's AOV position and normal, the AOVs)."""
    scene = Scene()
    add_mesh(scene, plane(plane_size, plane_size), material, np.eye(4))
    for light, world in lights:
        add_light(scene, light, world)
    cam = orthographic_view((0.0, 5.0, 0.0), (0.0, 0.0, 0.0), half_view, up=(0.0, 0.0, -1.0))
    frame = renderer.render(scene, camera=cam, hdr=True, aovs=True)
    assert frame.hdr is not None
    aov = frame.aovs
    V = np.broadcast_to(cam.world[:3, 2], aov["position"].shape)
    twin = ref.shade(
        ref.SurfacePoints(
            P=aov["position"],
            N=aov["normal"],
            V=V,
            base_color=np.asarray(material.base_color_factor[:3]),
            metallic=np.asarray(material.metallic_factor),
            perceptual_roughness=np.asarray(material.roughness_factor),
            emissive=np.zeros(3),
        ),
        [ref.PunctualLight.from_scene(lt, w, renderer.light_cutoff) for lt, w in lights],
        model=renderer.brdf,
        diffuse_model=renderer.diffuse,
        lut=lut,
    )
    assert aov["coverage"].all(), "the plane must fill the view"
    return frame.hdr, twin, aov


WHITE_ROUGH = Material(base_color_factor=(1, 1, 1, 1), metallic_factor=0.0, roughness_factor=1.0)


@pytest.mark.image
def test_directional_light_on_white_plane(renderer, lut) -> None:
    """E lux straight onto a white dielectric, seen along the normal (orthographic, so every
    pixel has the same V): radiance is the twin's f E everywhere. The surface is almost
    Lambertian: glTF's dielectric keeps 1 - F(1) = 96 % of E / pi in the diffuse lobe and adds
    D V F = 0.04 / (4 pi) of specular at roughness 1, i.e. 0.97 E / pi."""
    E = 2.0
    scene = Scene()
    add_mesh(scene, quad_xy(4.0, 4.0), WHITE_ROUGH, np.eye(4))
    add_light(scene, Light(LightType.DIRECTIONAL, intensity=E), light_matrix((0, 0, 0), (0, 0, -1)))
    cam = orthographic_view((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), 1.0, up=(0.0, 1.0, 0.0))
    frame = renderer.render(scene, camera=cam, hdr=True, aovs=True)
    assert frame.hdr is not None and frame.aovs["coverage"].all()
    twin = ref.shade(
        ref.SurfacePoints(
            frame.aovs["position"],
            frame.aovs["normal"],
            np.broadcast_to(cam.world[:3, 2], frame.hdr.shape),
            np.ones(3),
            np.asarray(0.0),
            np.asarray(1.0),
            np.zeros(3),
        ),
        [ref.PunctualLight.from_scene(scene.lights[0], scene.light_instances()[0][1])],
        model="gltf",
        diffuse_model="lambert",
        lut=lut,
    )
    np.testing.assert_allclose(twin, 0.97 * E / math.pi, rtol=1e-12)
    np.testing.assert_allclose(frame.hdr, twin, rtol=1e-5)
    # Against the Lambertian E / pi: the stated 3 % of the dielectric Fresnel, no more.
    assert np.all(np.abs(frame.hdr / (E / math.pi) - 1.0) < 0.031)
    # The target held radiance x exposure_scale(0) = 1 / 1.2; frame.hdr matching the twin shows
    # it was divided back (scene-referred radiance).
    assert renderer.exposure == 0.0 and exposure_scale(0.0) == pytest.approx(1 / 1.2)


@pytest.mark.image
def test_oblique_directional_light(renderer, lut, artifacts) -> None:
    """Light 60 degrees off the normal (the cosine halves the irradiance) on a rough dielectric
    and on a coloured metal of roughness 0.4: per pixel equal to the twin."""
    light = (
        Light(LightType.DIRECTIONAL, color=(1.0, 0.9, 0.7), intensity=3.0),
        light_matrix((0, 0, 0), (math.sin(math.pi / 3), -math.cos(math.pi / 3), 0.0)),
    )
    for name, material in (
        ("dielectric", Material(base_color_factor=(0.6, 0.3, 0.2, 1), metallic_factor=0.0)),
        (
            "metal",
            Material(
                base_color_factor=(0.9, 0.6, 0.3, 1), metallic_factor=1.0, roughness_factor=0.4
            ),
        ),
    ):
        hdr, twin, aov = render_lit_plane(
            renderer, material, [light], lut, plane_size=10.0, half_view=2.0
        )
        assert_images_close(
            hdr,
            twin,
            aov["coverage"],
            rtol=1e-4,
            floor=1e-6,
            artifacts=artifacts,
            name=f"oblique-{name}",
        )


PLANE_MATERIAL = Material(
    base_color_factor=(0.8, 0.75, 0.7, 1), metallic_factor=0.0, roughness_factor=0.6
)


@pytest.mark.image
def test_point_light_inverse_square_and_range(renderer, lut, artifacts) -> None:
    """A 10 cd point light with range 3 at 1.5 m over a plane: every pixel's radiance is the
    twin's f E cos at that pixel's AOV position (1/d^2 times KHR's window), and the window
    ends the light exactly at the range."""
    light = (
        Light(LightType.POINT, color=(1.0, 0.8, 0.6), intensity=10.0, range=3.0),
        translation((0.3, 1.5, -0.2)),
    )
    hdr, twin, aov = render_lit_plane(
        renderer, PLANE_MATERIAL, [light], lut, plane_size=10.0, half_view=4.0
    )
    assert_images_close(
        hdr,
        twin,
        aov["coverage"],
        rtol=1e-3,
        floor=1e-4 * twin.max(),
        artifacts=artifacts,
        name="point",
    )
    # Beyond the range (horizontal distance sqrt(3^2 - 1.5^2) = 2.6 m) nothing arrives.
    d = np.linalg.norm(aov["position"] - light[1][:3, 3], axis=-1)
    assert (d > 3.001).sum() > 100, "the test plane must extend past the light's range"
    assert np.all(hdr[d > 3.0 + 1e-4] == 0.0) and np.all(hdr[d < 3.0 - 1e-4].max(-1) > 0.0)
    # The twin's illuminance is the inverse square times KHR's window and nothing else, so the
    # match above is a match to I / d^2 (1 - (d / range)^4) at every lit pixel.
    NoL = (light[1][1, 3] - aov["position"][..., 1]) / d
    E_twin = ref.sample_light(ref.PunctualLight.from_scene(*light), aov["position"])[1]
    lit = d < 2.9
    np.testing.assert_allclose(
        E_twin[lit][:, 0] * d[lit] ** 2, 10.0 * (1 - (d[lit] / 3.0) ** 4), rtol=1e-12
    )
    assert NoL[lit].min() > 0


@pytest.mark.image
def test_spot_light_cone(renderer, lut, artifacts) -> None:
    """A spot pointing down: full intensity inside the inner cone, KHR's smooth squared falloff
    to the outer cone, nothing outside it; per pixel against the twin."""
    inner, outer, height = 0.25, 0.5, 2.0
    light = (
        Light(
            LightType.SPOT,
            color=(0.9, 1.0, 0.8),
            intensity=30.0,
            range=10.0,
            inner_cone_angle=inner,
            outer_cone_angle=outer,
        ),
        light_matrix((0.2, height, 0.1), (0.0, -1.0, 0.0)),
    )
    hdr, twin, aov = render_lit_plane(
        renderer, PLANE_MATERIAL, [light], lut, plane_size=10.0, half_view=2.0
    )
    assert_images_close(
        hdr,
        twin,
        aov["coverage"],
        rtol=1e-3,
        floor=1e-4 * twin.max(),
        artifacts=artifacts,
        name="spot",
    )
    to_point = aov["position"] - light[1][:3, 3]
    angle = np.arccos(-to_point[..., 1] / np.linalg.norm(to_point, axis=-1))
    outside, inside = angle > outer + 1e-4, angle < inner - 1e-4
    assert outside.sum() > 100 and inside.sum() > 100, "both cone edges must be in view"
    assert np.all(hdr[outside] == 0.0)
    # Inside the inner cone the spot is a point light: no angular attenuation.
    as_point = ref.shade(
        ref.SurfacePoints(
            aov["position"],
            aov["normal"],
            np.broadcast_to([0.0, 1.0, 0.0], hdr.shape),
            np.asarray(PLANE_MATERIAL.base_color_factor[:3]),
            np.asarray(0.0),
            np.asarray(0.6),
            np.zeros(3),
        ),
        [
            ref.PunctualLight.from_scene(
                Light(LightType.POINT, color=(0.9, 1.0, 0.8), intensity=30.0, range=10.0), light[1]
            )
        ],
        model="gltf",
        diffuse_model="lambert",
        lut=lut,
    )
    np.testing.assert_allclose(hdr[inside], as_point[inside], rtol=1e-3)


@pytest.mark.image
def test_light_without_range_is_inverse_square_within_cutoff(renderer, lut, artifacts) -> None:
    """A point light without range: froxel subtracts the cut-off so the light ends at
    influence_radius = sqrt(I max(color) / cutoff) (10 m here, with a cut-off raised to 0.02 lux
    to make it visible). Per pixel: the twin of that falloff within 1e-3, and pure inverse square
    within the cut-off, i.e. 0 <= L_inverse_square - L <= f cutoff NoL."""
    intensity, cutoff = 2.0, 0.02
    light = (Light(LightType.POINT, intensity=intensity), translation((0.5, 1.0, 0.0)))
    saved = renderer.light_cutoff
    renderer.light_cutoff = cutoff
    try:
        hdr, twin, aov = render_lit_plane(
            renderer, PLANE_MATERIAL, [light], lut, plane_size=40.0, half_view=12.0
        )
    finally:
        renderer.light_cutoff = saved
    assert_images_close(
        hdr,
        twin,
        aov["coverage"],
        rtol=1e-3,
        floor=1e-4 * twin.max(),
        artifacts=artifacts,
        name="no-range",
    )
    infinite = ref.PunctualLight.from_scene(*light, cutoff_lux=0.0)
    assert infinite.influence_radius == math.inf
    surface = ref.SurfacePoints(
        aov["position"],
        aov["normal"],
        np.broadcast_to([0.0, 1.0, 0.0], hdr.shape),
        np.asarray(PLANE_MATERIAL.base_color_factor[:3]),
        np.asarray(0.0),
        np.asarray(0.6),
        np.zeros(3),
    )
    inverse_square = ref.shade(surface, [infinite], model="gltf", diffuse_model="lambert", lut=lut)
    d = np.linalg.norm(aov["position"] - light[1][:3, 3], axis=-1)
    NoL = (1.0 - aov["position"][..., 1]) / d
    E_inverse_square = intensity / d**2
    f = inverse_square / (E_inverse_square * NoL)[..., None]
    slack = 1e-5 * inverse_square
    assert np.all(hdr <= inverse_square + slack)
    assert np.all(inverse_square - hdr <= f * cutoff * NoL[..., None] + slack)
    beyond = d > 10.0 + 1e-3
    assert beyond.sum() > 100 and np.all(hdr[beyond] == 0.0)
