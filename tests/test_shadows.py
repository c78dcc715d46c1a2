"""Shadows (docs/shadows.md): shadow maps against an independent ray cast of the same triangles
for every light type, cascades across their boundaries and under sub-texel camera moves, the six
cube faces, the budget, alpha cut-outs, double-sided and per-node casters, soft shadows, caching,
the same shadowed image from every raster technique, and ray-traced shadows (--shadows rt)
agreeing with the maps and the ray cast on hard shadows; layered materials (the material
extensions) cast and receive both kinds in every technique."""

from __future__ import annotations

import dataclasses
import itertools
import math
import warnings

import numpy as np
import pytest

from froxel.gpu.layouts import CONSTANTS
from froxel.gpu.resources import read_texture
from froxel.render.renderer import Renderer
from froxel.render.shadows import ShadowSettings
from froxel.render.techniques import RASTER_TECHNIQUES, RAY_TRACED_TECHNIQUES
from froxel.scene.camera import look_at
from froxel.scene.geometry import box, plane, uv_sphere
from froxel.scene.transforms import translation, trs
from froxel.scene.types import (
    AlphaMode,
    Anisotropy,
    Camera,
    CameraView,
    Clearcoat,
    Iridescence,
    Light,
    LightType,
    Material,
    Scene,
    Sheen,
    Specular,
)
from tests.harness import add_light, add_mesh, eroded, light_matrix, orthographic_view
from tests.reference import lights as ref
from tests.reference import raycast
from tests.test_forward_render import twin_radiance
from tests.test_techniques import psnr

pytestmark = pytest.mark.image

SIZE = (128, 96)
NONE = CONSTANTS["SHADOW_NONE"]
GREY = Material(base_color_factor=(0.7, 0.7, 0.7, 1.0), metallic_factor=0.0, roughness_factor=0.7)
GROUND = Material(base_color_factor=(0.8, 0.8, 0.8, 1.0), metallic_factor=0.0, roughness_factor=0.9)
CAMERA = CameraView(
    Camera(yfov=math.radians(50.0), znear=0.1),
    look_at(np.array([0.4, 2.4, 3.3]), np.array([0.0, 0.2, -0.2])),
)
LIGHTS: dict[str, tuple[Light, np.ndarray]] = {
    "directional": (
        Light(LightType.DIRECTIONAL, intensity=3.0),
        light_matrix((0, 0, 0), (0.45, -1.0, 0.6)),
    ),
    "point": (Light(LightType.POINT, intensity=9.0, range=14.0), translation((-0.5, 2.3, -1.9))),
    "spot": (
        Light(
            LightType.SPOT, intensity=30.0, range=14.0, inner_cone_angle=0.5, outer_cone_angle=0.8
        ),
        light_matrix((1.5, 2.8, -1.8), (-0.45, -1.0, 0.55)),
    ),
}
# Pixels within this many pixels of a change of the ray-cast classification (or of a
# silhouette) are the penumbra band: filtering and biases move the edge by about two shadow
# texels, under two pixels at these sizes.
BAND = 3
# The occluders' materials: plain, or layered (lobes the G-buffer does not hold, so deferred
# techniques shade them in their layered forward pass): a coated, sheened ground, a plain box,
# an anisotropic iridescent sphere with a specular colour and a double-sided coated wall.
PLAIN = (GROUND, GREY, GREY, GREY)
LAYERED = (
    dataclasses.replace(
        GROUND,
        clearcoat=Clearcoat(factor=0.8, roughness_factor=0.3),
        sheen=Sheen(color_factor=(0.3, 0.2, 0.1), roughness_factor=0.5),
    ),
    GREY,
    dataclasses.replace(
        GREY,
        roughness_factor=0.4,
        anisotropy=Anisotropy(strength=0.6, rotation=0.5),
        iridescence=Iridescence(factor=1.0, thickness_maximum=500.0),
        specular=Specular(factor=0.8, color_factor=(1.0, 0.7, 0.5)),
    ),
    dataclasses.replace(GREY, double_sided=True, clearcoat=Clearcoat(factor=1.0)),
)


def occluders(scene: Scene, materials: tuple[Material, ...] = PLAIN) -> None:
    """A ground, a box standing on it, a floating sphere and a thin wall: contact shadows,
    detached ones and a thin caster."""
    ground, block, ball, wall = materials
    add_mesh(scene, plane(8.0, 8.0), ground, np.eye(4))
    add_mesh(scene, box((0.8, 0.8, 0.8)), block, trs(t=(-0.9, 0.4, 0.0), r=(0, 0.199, 0, 0.980)))
    add_mesh(scene, uv_sphere(0.45, 32, 16), ball, translation((0.9, 0.95, 0.3)))
    add_mesh(scene, box((0.08, 1.2, 1.0)), wall, translation((0.15, 0.6, -1.3)))


def lit_scene(*lights: tuple[Light, np.ndarray], materials: tuple[Material, ...] = PLAIN) -> Scene:
    scene = Scene(name="shadow test")
    occluders(scene, materials)
    for light in lights:
        add_light(scene, *light)
    return scene


def make_renderer(**kwargs) -> Renderer:
    settings = {
        "env": None,
        "size": SIZE,
        "hdr_format": "rgba32float",
        "tonemap": "none",
        "default_light": "off",
        "brdf": "gltf",
    }
    return Renderer(**{**settings, **kwargs})


@pytest.fixture(scope="module")
def lut(shared) -> np.ndarray:
    return read_texture(shared.device, shared.dfg_lut).astype(np.float64)


def band(classes: np.ndarray, covered: np.ndarray, pixels: int = BAND) -> np.ndarray:
    """Pixels within ``pixels`` of a pixel of the other class or of an uncovered pixel."""
    return ~(eroded(classes & covered, pixels) | eroded(~classes & covered, pixels))


def check_against_ray_cast(
    renderer: Renderer,
    scene: Scene,
    camera: CameraView,
    lut: np.ndarray,
    *,
    min_blocked: int = 100,
    footprint: bool = False,
    unshadowed: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Render ``scene`` (one light) and compare every pixel outside the penumbra band with the
    ray cast: blocked pixels are dark (<= 2 % of the unshadowed twin), unblocked ones match the
    twin within 1 %; each holds for >= 99 % of its class. ``footprint``: the image averages
    jittered samples across each pixel, so an unblocked pixel may also differ from the twin at
    its centre by the twin's range over its 3x3 neighbourhood (edges, fast falloffs), which
    stays tiny where acne would show. ``unshadowed``: the same frame rendered without shadows,
    the twin for materials the core BRDF's twin does not model (the layered lobes). Returns
    the radiance and the judged pixels."""
    frame = renderer.render(scene, camera=camera, hdr=True, aovs=True)
    assert frame.hdr is not None
    aov = frame.aovs
    covered = aov["coverage"]
    twin = twin_radiance(scene, aov, camera, renderer, lut) if unshadowed is None else unshadowed
    (light,) = [ref.PunctualLight.from_scene(lt, w) for lt, w in scene.light_instances()]
    L, E = ref.sample_light(light, aov["position"])
    NoL = np.sum(L * aov["normal"], axis=-1)
    blocked = raycast.shadowed(aov["position"], aov["normal"], light, raycast.scene_casters(scene))
    # Lit by the light at all (in the cone, in range, not grazing: below NoL 0.1 the smooth
    # normals of the sphere disagree with its facets about which side faces the light).
    lit = covered & (NoL > 0.1) & (E.max(axis=-1) > 1e-3 * E.max())
    judged = lit & ~band(blocked, covered)
    dark = np.all(frame.hdr <= 0.02 * twin + 1e-7, axis=-1)
    slack = 0.0
    if footprint:
        windows = np.lib.stride_tricks.sliding_window_view(
            np.pad(twin, ((1, 1), (1, 1), (0, 0)), mode="edge"), (3, 3), axis=(0, 1)
        )
        slack = windows.max(axis=(-2, -1)) - windows.min(axis=(-2, -1))
    close = np.all(np.abs(frame.hdr - twin) <= 0.01 * twin + slack + 1e-7, axis=-1)
    in_shadow, in_light = judged & blocked, judged & ~blocked
    assert in_shadow.sum() >= min_blocked and in_light.sum() >= 500
    fractions = {
        "dark": float(dark[in_shadow].mean()),
        "lit": float(close[in_light].mean()),
    }
    assert fractions["dark"] >= 0.99, fractions
    assert fractions["lit"] >= 0.99, fractions
    return frame.hdr, judged


@pytest.mark.parametrize("kind", list(LIGHTS))
def test_shadows_match_an_independent_ray_cast(kind, lut) -> None:
    check_against_ray_cast(make_renderer(), lit_scene(LIGHTS[kind]), CAMERA, lut)


def test_soft_shadows_keep_umbra_and_light_outside_the_penumbra(lut) -> None:
    """A point light of 4 cm radius (PCSS; penumbrae here up to about 4 cm wide, a pixel):
    outside the same penumbra band the ray cast's classes still hold, the thin wall's shadow
    included (the blocker search finds it)."""
    light, world = LIGHTS["point"]
    soft = Light(light.type, intensity=light.intensity, range=light.range, source_radius=0.04)
    check_against_ray_cast(make_renderer(), lit_scene((soft, world)), CAMERA, lut)


def shadow_classes(
    renderer: Renderer, scene: Scene, camera: CameraView, where: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """(ray-cast blocked, judged pixels, AOVs) of a one-light scene: judged pixels are lit by
    the light (NoL > 0.1), outside the penumbra band, and in ``where`` if given."""
    frame = renderer.render(scene, camera=camera, aovs=True)
    aov = frame.aovs
    covered = aov["coverage"]
    (light,) = [ref.PunctualLight.from_scene(lt, w) for lt, w in scene.light_instances()]
    L, E = ref.sample_light(light, aov["position"])
    NoL = np.sum(L * aov["normal"], axis=-1)
    blocked = raycast.shadowed(aov["position"], aov["normal"], light, raycast.scene_casters(scene))
    judged = covered & (NoL > 0.1) & (E.max(axis=-1) > 0) & ~band(blocked, covered)
    if where is not None:
        judged &= where
    return blocked, judged, aov


def agreement(blocked: np.ndarray, judged: np.ndarray, shadow: np.ndarray) -> float:
    """Fraction of judged pixels whose shadow AOV (< 0.5: in shadow) agrees with the ray cast."""
    return float(((shadow < 0.5) == blocked)[judged].mean())


# --- cube faces ---------------------------------------------------------------------------------

AXES = [np.eye(3)[i] * s for i in range(3) for s in (1.0, -1.0)]


def cube_room() -> Scene:
    """A point light in the middle of a closed 6 m room (double-sided walls), with a small box
    1.2 m from it along each of the six axes: each casts its shadow onto one wall, through one
    cube face."""
    scene = Scene(name="cube room")
    room = Material(
        base_color_factor=(0.8, 0.8, 0.8, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.9,
        double_sided=True,
    )
    add_mesh(scene, box((6.0, 6.0, 6.0)), room, np.eye(4))
    for axis in AXES:
        add_mesh(scene, box((0.4, 0.4, 0.4)), GREY, translation(1.2 * axis))
    add_light(scene, Light(LightType.POINT, intensity=20.0, range=30.0), np.eye(4))
    return scene


@pytest.mark.parametrize("face", range(6), ids=["+x", "-x", "+y", "-y", "+z", "-z"])
def test_point_light_shadows_in_all_six_cube_directions(face) -> None:
    axis = AXES[face]
    side = AXES[(face + 2) % 6]
    eye = -1.0 * axis + 1.6 * side + 0.4 * np.cross(axis, side)
    up = AXES[(face + 4) % 6]
    camera = CameraView(Camera(yfov=math.radians(70.0), znear=0.05), look_at(eye, 3.0 * axis, up))
    on_wall = None
    renderer = make_renderer(size=(96, 96))
    blocked, judged, aov = shadow_classes(renderer, cube_room(), camera)
    # The wall this face looks at: its shadow, and the lit wall around it.
    on_wall = np.abs(aov["position"] @ axis - 3.0) < 1e-3
    judged &= on_wall
    assert (blocked & judged).sum() >= 50 and (~blocked & judged).sum() >= 500
    assert agreement(blocked, judged, aov["shadow"]) >= 0.99
    plan = renderer.shadow_plan
    assert plan is not None and plan.params["kind"][0] == CONSTANTS["SHADOW_CUBE"]


# --- cascades -----------------------------------------------------------------------------------


def cascade_scene() -> Scene:
    """A 200 m ground with one 4 m block, under a sun: the block's shadow is seen from near
    and far."""
    scene = Scene(name="cascades")
    add_mesh(scene, plane(200.0, 200.0), GROUND, np.eye(4))
    add_mesh(scene, box((2.0, 4.0, 2.0)), GREY, translation((0.0, 2.0, 0.0)))
    add_light(
        scene,
        Light(LightType.DIRECTIONAL, intensity=3.0),
        light_matrix((0, 0, 0), (-0.6, -1.0, 0.2)),
    )
    return scene


def test_cascades_shadow_a_point_consistently_at_every_distance() -> None:
    """A ground point in the block's shadow, and a lit one next to it, seen by a camera backing
    away from 2 m to 90 m: their view depth crosses every cascade boundary (and its blend
    band), and the one stays in shadow and the other lit."""
    scene = cascade_scene()
    shadowed_point = np.array([-2.4, 0.0, 0.8])
    lit_point = np.array([-2.4, 0.0, 3.4])
    renderer = make_renderer(size=(64, 64), shadow_settings=ShadowSettings(cascade_resolution=1024))
    seen: set[int] = set()
    blended = 0
    for distance in np.geomspace(2.0, 90.0, 24):
        direction = np.array([0.3, 0.5, 1.0]) / np.linalg.norm([0.3, 0.5, 1.0])
        target = (shadowed_point + lit_point) / 2.0
        camera = CameraView(
            Camera(yfov=2.0 * math.atan(2.2 / distance), znear=0.1),
            look_at(target + direction * distance, target),
        )
        renderer.shadow_aov_light = 0
        frame = renderer.render(scene, camera=camera, aovs=True)
        view = np.linalg.inv(camera.world)
        plan = renderer.shadow_plan
        assert plan is not None
        splits = plan.params["splits"][0]
        for point, expect_shadow in ((shadowed_point, True), (lit_point, False)):
            clip = np.c_[point[None], 1.0] @ (renderer._views.views[0].view_proj).T
            ndc = clip[0, :2] / clip[0, 3]
            x = int((ndc[0] * 0.5 + 0.5) * 64)
            y = int((0.5 - ndc[1] * 0.5) * 64)
            # The pixel sees the point, or a ground point as far inside its region (1 m).
            assert np.linalg.norm(frame.aovs["position"][y, x] - point) < 0.5
            visibility = frame.aovs["shadow"][y, x]
            assert (visibility < 0.05) if expect_shadow else (visibility > 0.95), (
                distance,
                visibility,
            )
            depth = -(view @ np.r_[point, 1.0])[2]
            cascade = int(np.searchsorted(splits, depth))
            seen.add(cascade)
            begin = 0.0 if cascade == 0 else splits[cascade - 1]
            if cascade < 3 and (splits[cascade] - depth) < 0.1 * (splits[cascade] - begin):
                blended += 1
    assert seen == {0, 1, 2, 3}
    assert blended >= 1


def test_sub_texel_camera_moves_do_not_shimmer() -> None:
    """An orthographic camera moved sideways by one pixel, a third of a cascade texel: the
    same world point keeps its visibility (cascades are snapped to whole texels and keep their
    size). Without the snapping the same move changes visibility along every shadow edge."""
    scene = lit_scene(LIGHTS["directional"])
    differences = {}
    for stabilize in (True, False):
        settings = ShadowSettings(cascade_resolution=64, cascades=2, stabilize=stabilize)
        renderer = make_renderer(size=(96, 96), shadow_settings=settings)
        half = 2.5
        step = 2.0 * half / 96  # one pixel in world units
        shadows = []
        for shift in (0.0, step):
            camera = orthographic_view((shift, 5.0, 0.0), (shift, 0.0, 0.0), half, up=(0, 0, -1))
            frame = renderer.render(scene, camera=camera, aovs=True)
            shadows.append(frame.aovs["shadow"])
            texel = float(renderer.shadow_plan.records["texel"][0])  # type: ignore[union-attr]
            assert step < 0.5 * texel
        # Pixel x + 1 before the move sees what pixel x sees after it.
        differences[stabilize] = np.abs(shadows[1][:, :-1] - shadows[0][:, 1:])
    assert differences[True].max() < 1e-3
    assert differences[False].max() > 0.1


# --- budget, flags, materials -------------------------------------------------------------------


def three_lamps(budget: int) -> tuple[Renderer, Scene]:
    """Three point lights over three posts, equally far from the camera and of different
    intensity: importance follows intensity."""
    scene = Scene(name="lamps")
    add_mesh(scene, plane(12.0, 6.0), GROUND, np.eye(4))
    for i, intensity in enumerate((4.0, 1.0, 2.0)):
        x = -3.5 + 3.5 * i
        add_mesh(scene, box((0.3, 1.0, 0.3)), GREY, translation((x, 0.5, 0.0)))
        add_light(
            scene,
            Light(LightType.POINT, intensity=intensity, range=2.5, name=f"lamp {i}"),
            translation((x, 1.6, 0.6)),
        )
    renderer = make_renderer(shadow_settings=ShadowSettings(budget=budget))
    return renderer, scene


LAMPS_CAMERA = CameraView(
    Camera(yfov=math.radians(60.0), znear=0.1), look_at(np.array([0.0, 4.0, 6.0]), np.zeros(3))
)


def test_budget_leaves_the_least_important_light_unshadowed_with_one_warning() -> None:
    renderer, scene = three_lamps(budget=2)
    with pytest.warns(UserWarning, match="1 shadow-casting light.*beyond the shadow budget"):
        renderer.render(scene, camera=LAMPS_CAMERA)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        renderer.render(scene, camera=LAMPS_CAMERA)  # told once
    gscene = renderer.gpu_scene(scene)
    names = [lt.name for lt in gscene.packed_lights]
    shadow = dict(zip(names, gscene.lights_array["shadow"], strict=True))
    assert shadow["lamp 1"] == NONE and shadow["lamp 0"] != NONE and shadow["lamp 2"] != NONE
    # The shadow AOV of each lamp: posts shadow the floor only under the shadowed lamps.
    for index, name in enumerate(lt.name for lt in scene.lights):
        renderer.shadow_aov_light = index
        seen = renderer.render(scene, camera=LAMPS_CAMERA, aovs=True).aovs["shadow"]
        assert (seen.min() < 0.05) == (name != "lamp 1")
    everything, _ = three_lamps(budget=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        everything.render(scene, camera=LAMPS_CAMERA)
    assert np.all(everything.gpu_scene(scene).lights_array["shadow"] != NONE)


def test_node_and_light_flags(lut) -> None:
    """A node that casts no shadow is absent from the ray cast and from the maps; a ground that
    receives none is lit everywhere (forward, through the G-buffer and in the visibility
    resolve); a light that casts none gets no maps."""
    scene = lit_scene(LIGHTS["point"])
    sphere = next(i for i, n in enumerate(scene.nodes) if n.mesh == 2)
    scene.nodes[sphere].casts_shadows = False
    check_against_ray_cast(make_renderer(), scene, CAMERA, lut)

    scene = lit_scene(LIGHTS["point"])
    scene.nodes[0].receives_shadows = False
    for technique in ("forward", "deferred", "visibility"):
        frame = make_renderer(technique=technique).render(scene, camera=CAMERA, hdr=True, aovs=True)
        twin = twin_radiance(scene, frame.aovs, CAMERA, make_renderer(), lut)
        ground = frame.aovs["coverage"] & (np.abs(frame.aovs["position"][..., 1]) < 1e-4)
        assert ground.sum() > 3000
        np.testing.assert_allclose(frame.hdr[ground], twin[ground], rtol=0.01, atol=1e-6)

    light, world = LIGHTS["point"]
    scene = lit_scene((Light(light.type, intensity=9.0, range=14.0, casts_shadows=False), world))
    renderer = make_renderer()
    frame = renderer.render(scene, camera=CAMERA, aovs=True)
    assert renderer.shadow_plan is not None and not renderer.shadow_plan.shadowed
    assert np.all(frame.aovs["shadow"] == 1.0)


# From the side and above, so that it sees the ground under a card.
SIDE_CAMERA = CameraView(
    Camera(yfov=math.radians(45.0), znear=0.1),
    look_at(np.array([0.0, 1.2, 3.4]), np.array([0.0, 0.0, 0.0])),
)


def test_double_sided_casters_cast_from_both_sides() -> None:
    """A quad over the ground facing away from the light casts nothing when single-sided (the
    light sees its back, as the camera would) and a shadow when double-sided, as the ray
    cast's rules say."""
    for double_sided in (False, True):
        scene = Scene()
        add_mesh(scene, plane(6.0, 6.0), GROUND, np.eye(4))
        card = Material(
            base_color_factor=(0.5, 0.5, 0.5, 1.0),
            metallic_factor=0.0,
            roughness_factor=0.8,
            double_sided=double_sided,
        )
        add_mesh(scene, plane(1.2, 1.2), card, trs(t=(0.0, 0.8, 0.0), r=(1.0, 0.0, 0.0, 0.0)))
        add_light(
            scene,
            Light(LightType.DIRECTIONAL, intensity=3.0),
            light_matrix((0, 0, 0), (0.3, -1.0, 0.2)),
        )
        blocked, judged, aov = shadow_classes(make_renderer(size=(128, 96)), scene, SIDE_CAMERA)
        assert (blocked & judged).sum() > (200 if double_sided else -1)
        assert (blocked & judged).any() == double_sided
        assert agreement(blocked, judged, aov["shadow"]) >= 0.99


PANE = Material(
    base_color_factor=(0.3, 0.5, 0.9, 0.5),
    metallic_factor=0.0,
    roughness_factor=0.5,
    alpha_mode=AlphaMode.BLEND,
    double_sided=True,
)
SUN_DOWN = (Light(LightType.DIRECTIONAL, intensity=3.0), light_matrix((0, 0, 0), (0.1, -1, 0.05)))


def test_transparent_surfaces_cast_no_shadow_maps() -> None:
    """An alpha-blended pane over the ground leaves the ground lit (shadow AOV 1 on every
    ground pixel), where the same pane made opaque shadows it (docs/transparency.md)."""
    shadowed = {}
    for mode in (AlphaMode.BLEND, AlphaMode.OPAQUE):
        scene = Scene(name="pane")
        add_mesh(scene, plane(6.0, 6.0), GROUND, np.eye(4))
        pane = dataclasses.replace(PANE, alpha_mode=mode)
        add_mesh(scene, plane(1.2, 1.2), pane, translation((0.0, 0.8, 0.0)))
        add_light(scene, *SUN_DOWN)
        aov = make_renderer().render(scene, camera=CAMERA, aovs=True).aovs
        ground = aov["coverage"] & (aov["position"][..., 1] < 1e-3)
        shadowed[mode] = int((aov["shadow"][ground] < 0.5).sum())
    assert shadowed[AlphaMode.OPAQUE] > 200
    assert shadowed[AlphaMode.BLEND] == 0


@pytest.mark.parametrize("shadows", ["maps", "rt"])
def test_transparent_surfaces_receive_shadows(shadows) -> None:
    """An alpha-blended pane under an opaque box receives its shadow, through the same hook as
    opaque surfaces: with only the pane receiving, shadows darken a patch of the image, and
    with the pane's flag off too, nothing changes."""

    def render(pane_receives: bool, mode: str) -> np.ndarray:
        scene = Scene(name="shadow on a pane")
        ground = add_mesh(scene, plane(6.0, 6.0), GROUND, np.eye(4))
        pane = add_mesh(scene, plane(2.0, 2.0), PANE, translation((0.0, 0.5, 0.0)))
        block = add_mesh(scene, box((0.6, 0.2, 0.6)), GREY, translation((0.0, 1.4, 0.0)))
        add_light(scene, *SUN_DOWN)
        scene.nodes[ground].receives_shadows = scene.nodes[block].receives_shadows = False
        scene.nodes[pane].receives_shadows = pane_receives
        hdr = make_renderer(shadows=mode).render(scene, camera=CAMERA, hdr=True).hdr
        assert hdr is not None
        return hdr

    plain = render(True, "off")
    darker = np.all(render(True, shadows) < 0.8 * plain, axis=-1)
    assert darker.sum() > 100
    np.testing.assert_allclose(render(False, shadows), plain, rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("layered", [False, True], ids=["plain", "clearcoat"])
def test_alpha_mask_cuts_shadows_at_the_cutoff(layered) -> None:
    """A MASK card with a 4x4 checker of alpha 0.2 and 0.8 (cutoff 0.5) over the ground, under
    a light from straight above: the ground is dark under the opaque cells and lit under the
    cut-out ones, whether the double-sided card is plain or layered (clearcoat)."""
    from froxel.scene.types import AlphaMode, Image, Sampler, Texture, TextureRef

    cells = (np.indices((4, 4)).sum(axis=0) % 2).astype(bool)
    pixels = np.full((64, 64, 4), 255, np.uint8)
    pixels[..., 3] = np.where(np.kron(cells, np.ones((16, 16), bool)), 204, 51)
    scene = Scene()
    scene.images.append(Image(pixels))
    nearest = Sampler("nearest", "nearest", "nearest", False, "clamp-to-edge", "clamp-to-edge")
    scene.textures.append(Texture(0, nearest))
    card = Material(
        base_color_texture=TextureRef(0),
        metallic_factor=0.0,
        alpha_mode=AlphaMode.MASK,
        alpha_cutoff=0.5,
        double_sided=True,
        clearcoat=Clearcoat(factor=1.0) if layered else None,
    )
    add_mesh(scene, plane(6.0, 6.0), GROUND, np.eye(4))
    add_mesh(scene, plane(2.0, 2.0), card, translation((0.0, 0.5, 0.0)))
    add_light(
        scene, Light(LightType.DIRECTIONAL, intensity=3.0), light_matrix((0, 0, 0), (0, -1, 0))
    )
    frame = make_renderer(size=(128, 96)).render(scene, camera=SIDE_CAMERA, aovs=True)
    P = frame.aovs["position"]
    ground = frame.aovs["coverage"] & (np.abs(P[..., 1]) < 1e-4)
    # The card's texel over each ground point (u along +x, v along +z from the -x, -z corner).
    u, v = (P[..., 0] + 1.0) / 2.0, (P[..., 2] + 1.0) / 2.0
    inside = (u > 0) & (u < 1) & (v > 0) & (v < 1)
    cu, cv = np.clip((u * 4).astype(int), 0, 3), np.clip((v * 4).astype(int), 0, 3)
    opaque = inside & cells[cv, cu]
    # Away from cell edges (a sixth of a cell) and from the card's outline.
    fu, fv = (u * 4) % 1.0, (v * 4) % 1.0
    interior = (np.minimum(fu, 1 - fu) > 0.17) & (np.minimum(fv, 1 - fv) > 0.17)
    shadow = frame.aovs["shadow"]
    under_opaque, under_cut = ground & interior & opaque, ground & interior & inside & ~opaque
    assert under_opaque.sum() > 100 and under_cut.sum() > 100
    assert np.all(shadow[under_opaque] < 0.05)
    assert np.all(shadow[under_cut] > 0.95)


# --- soft shadows ---------------------------------------------------------------------------


def penumbra_width(profile: np.ndarray, step: float) -> float:
    """World width over which a visibility profile rises from 0.1 to 0.9 (linear between
    samples)."""
    xs = np.arange(len(profile)) * step

    def crossing(level: float) -> float:
        i = int(np.argmax(profile >= level))
        t = (level - profile[i - 1]) / max(profile[i] - profile[i - 1], 1e-9)
        return float(xs[i - 1] + t * step)

    assert profile[0] < 0.1 and profile[-1] > 0.9
    return crossing(0.9) - crossing(0.1)


def test_pcss_penumbra_grows_with_the_light_size_and_the_occluder_distance() -> None:
    """Two boards' straight edges, 0.25 m and 1 m over the ground, under a directional light at
    45 degrees of angular radius alpha: the penumbra of a disk light on the ground is
    h (tan(45 + alpha) - tan(45 - alpha)) wide (umbra to full light), so the higher board's is
    four times the lower one's. PCSS estimates it from the mean blocker depth: the measured
    10-90 % widths are within a factor of two of 0.8 times that, in about the same ratio; a
    point light (radius 0) gives both the same narrow PCF edge. (Filter kernels stop at
    SHADOW_MAX_FILTER_TEXELS: the cascade here is coarse enough for the higher board's.)"""
    alpha = math.radians(5.0)
    boards = ((-1.0, 0.25), (0.5, 1.0))  # (x of the edge, height)
    width_px, half_x = 320, 2.5
    step = 2 * half_x / width_px
    widths = {}
    for radius in (0.0, alpha):
        scene = Scene()
        add_mesh(scene, plane(8.0, 8.0), GROUND, np.eye(4))
        for x, height in boards:
            add_mesh(scene, box((1.0, 0.02, 3.0)), GREY, translation((x - 0.5, height, 0.0)))
        add_light(
            scene,
            Light(LightType.DIRECTIONAL, intensity=3.0, source_radius=radius),
            light_matrix((0, 0, 0), (1.0, -1.0, 0.0)),
        )
        renderer = make_renderer(
            size=(width_px, 64), shadow_settings=ShadowSettings(cascade_resolution=512, cascades=1)
        )
        camera = orthographic_view((0.0, 5.0, 0.0), (0.0, 0.0, 0.0), 0.5, up=(0, 0, -1))
        camera.camera.xmag = half_x
        row = renderer.render(scene, camera=camera, aovs=True).aovs["shadow"][32]
        measured = []
        for x, height in boards:
            # From the umbra (past the board, and past the penumbra of its far edge, which
            # ends h / 4 from it) across the shadow's edge at x + h.
            lo = int((x + 0.05 + height / 4 + half_x) / step)
            hi = int((x + height + 0.45 + half_x) / step)
            measured.append(penumbra_width(row[lo:hi], step))
        widths[radius] = measured
    hard, soft = widths[0.0], widths[alpha]
    assert abs(hard[0] - hard[1]) < 0.3 * max(hard)
    for w, (_, h) in zip(soft, boards, strict=True):
        expected = 0.8 * h * (math.tan(math.pi / 4 + alpha) - math.tan(math.pi / 4 - alpha))
        assert expected / 2 < w < expected * 2, (w, expected)
    assert 2.5 < soft[1] / soft[0] < 6.0
    assert soft[0] >= hard[0] and soft[1] > 3.0 * hard[1]


def test_the_sky_sun_has_the_suns_angular_size() -> None:
    from froxel.render.lighting import sun_light
    from froxel.scene.environment import SUN_ANGULAR_RADIUS, Environment

    sun = sun_light(Environment.coerce("sky"), 0.0, 1.0)
    assert sun is not None and sun[0].source_radius == SUN_ANGULAR_RADIUS
    renderer = make_renderer(env="sky")
    renderer.render(lit_scene(), camera=CAMERA)
    plan = renderer.shadow_plan
    assert plan is not None and len(plan.params) == 1
    assert plan.params["source_radius"][0] == pytest.approx(math.tan(SUN_ANGULAR_RADIUS))


# --- caching --------------------------------------------------------------------------------


def two_lamp_scene() -> Scene:
    scene = Scene(name="two lamps")
    add_mesh(scene, plane(10.0, 5.0), GROUND, np.eye(4))
    for x in (-2.5, 2.5):
        add_mesh(scene, box((0.4, 0.8, 0.4)), GREY, translation((x, 0.4, 0.0)))
        add_light(
            scene, Light(LightType.POINT, intensity=4.0, range=2.4), translation((x, 1.8, 0.7))
        )
    return scene


def drawn_views(renderer: Renderer) -> list[int]:
    gscene = renderer._gpu_scene
    assert gscene is not None
    return sorted(t.view for layer in gscene.shadow_layers for t in layer.tiles)


def test_maps_are_cached_until_their_casters_move() -> None:
    scene = two_lamp_scene()
    renderer = make_renderer()
    first = renderer.render(scene, camera=LAMPS_CAMERA, hdr=True).hdr
    plan = renderer.shadow_plan
    assert plan is not None and drawn_views(renderer) == list(range(12))  # two cubes
    again = renderer.render(scene, camera=LAMPS_CAMERA, hdr=True).hdr
    assert drawn_views(renderer) == []
    assert renderer.shadow_plan is plan  # nothing changed: not even planned again
    np.testing.assert_array_equal(again, first)
    scene.lights[1].casts_shadows = False
    renderer.render(scene, camera=LAMPS_CAMERA)
    assert renderer.shadow_plan is not plan and len(renderer.shadow_plan.shadowed) == 1  # type: ignore[union-attr]
    scene.lights[1].casts_shadows = True
    renderer.render(scene, camera=LAMPS_CAMERA)  # its faces were kept: nothing to draw
    assert drawn_views(renderer) == []
    # Move the left post (under its lamp): only that lamp's downward face (-Y) is drawn again.
    scene.nodes[1].matrix = translation((-2.2, 0.4, 0.0))
    renderer.gpu_scene(scene).update_transforms()
    moved = renderer.render(scene, camera=LAMPS_CAMERA, hdr=True).hdr
    left = int(np.argmin(renderer.gpu_scene(scene).lights_array["position"][:, 0]))
    first_view = int(renderer.shadow_plan.params["first_view"][left])  # type: ignore[union-attr]
    assert drawn_views(renderer) == [first_view + 3]
    fresh = make_renderer(shadow_settings=ShadowSettings(cache=False))
    for _ in range(2):
        reference = fresh.render(scene, camera=LAMPS_CAMERA, hdr=True).hdr
        assert drawn_views(fresh) == list(range(12))
    np.testing.assert_array_equal(moved, reference)
    assert not np.array_equal(moved, first)
    # Its vertices moved in place (GpuScene.update_positions, no new transform): the same face.
    mesh = scene.nodes[1].mesh
    assert mesh is not None
    positions = scene.meshes[mesh].primitives[0].positions + np.array([0.1, 0.0, 0.0])
    renderer.gpu_scene(scene).update_positions(mesh, 0, positions)
    renderer.render(scene, camera=LAMPS_CAMERA)
    assert drawn_views(renderer) == [first_view + 3]


def outside_clip(lo: np.ndarray, hi: np.ndarray, view_proj: np.ndarray) -> np.ndarray:
    """float64 twin of shaders/cull_box.wgsl outside_clip for boxes (N, 3): all 8 corners
    beyond one plane of the reversed-Z clip volume."""
    corners = np.stack(
        [np.where([(c >> k) & 1 for k in range(3)], hi, lo) for c in range(8)], axis=1
    )  # (N, 8, 3)
    p = np.c_[corners.reshape(-1, 3), np.ones(len(corners) * 8)] @ view_proj.T
    p = p.reshape(len(lo), 8, 4)
    x, y, z, w = (p[..., k] for k in range(4))
    margin = 1e-4 * np.abs(w) + 1e-7
    planes = (x < -(w + margin), x > w + margin, y < -(w + margin), y > w + margin,
              z > w + margin, z < -margin)  # fmt: skip
    return np.any([np.all(t, axis=1) for t in planes], axis=0)


def test_shadow_views_are_culled_on_the_gpu() -> None:
    """Each drawn shadow view's draw records (shaders/shadow_cull.wgsl) hold exactly the casting
    opaque instances whose box meets that view (a float64 twin of the test), so cube faces that
    look away from the scene draw less; and the maps equal those of drawing every caster in
    every view (drawing="direct", no GPU lists)."""
    from froxel.gpu.resources import read_buffer

    scene = two_lamp_scene()
    scene.nodes[1].casts_shadows = False  # the first lamp's box casts nothing
    scene.version += 1
    renderer = make_renderer()
    drawn = renderer.draw(scene, camera=CAMERA)
    renderer.collect(drawn)
    gscene = renderer.gpu_scene(scene)
    plan = renderer.shadow_plan
    assert plan is not None
    slots = [t.view for layer in gscene.shadow_layers for t in layer.tiles]
    assert len(slots) == 12  # two cube maps, nothing cached yet
    device = renderer.gpu.device
    records = read_buffer(device, drawn.compiled.resource("shadow_maps.draw_args"), np.uint32)
    lists = read_buffer(device, drawn.compiled.resource("shadow_maps.draw_instances"), np.uint32)
    groups, n = gscene.groups, len(gscene.instances)
    g = len(groups)
    records = records[: len(slots) * g * 5].reshape(len(slots), g, 5)
    casters = gscene.table.casters()
    assert casters.sum() == 2  # the ground and the second box
    lo = gscene.instances["bounds_min"].astype(np.float64)
    hi = gscene.instances["bounds_max"].astype(np.float64)
    counts = []
    for slot, view in enumerate(slots):
        expected = casters & ~outside_clip(lo, hi, plan.views[view].view_proj)
        got = set()
        for k in range(g):
            count, first = int(records[slot, k, 1]), int(records[slot, k, 4])
            assert first == n * (1 + slot) + int(groups.first[k])
            got |= set(lists[first : first + count].tolist())
        assert got == set(np.flatnonzero(expected).tolist()), slot
        counts.append(len(got))
    assert min(counts) < casters.sum()  # some faces see less than every caster
    culled = renderer.render(scene, camera=CAMERA, hdr=True).hdr
    everything = make_renderer(drawing="direct").render(scene, camera=CAMERA, hdr=True).hdr
    np.testing.assert_array_equal(culled, everything)


# --- techniques -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def all_lights_scene() -> Scene:
    point, world = LIGHTS["point"]
    soft = (Light(point.type, intensity=9.0, range=14.0, source_radius=0.08), world)
    return lit_scene(LIGHTS["directional"], soft, LIGHTS["spot"], materials=LAYERED)


@pytest.fixture(scope="module")
def forward_shadowed(all_lights_scene) -> np.ndarray:
    hdr = make_renderer().render(all_lights_scene, camera=CAMERA, hdr=True).hdr
    assert hdr is not None
    return hdr


@pytest.mark.parametrize("technique", [t for t in RASTER_TECHNIQUES if t != "forward"])
def test_every_technique_gives_the_same_shadowed_image(
    technique, all_lights_scene, forward_shadowed
) -> None:
    """Every light type's maps through every technique's light loop, the layered forward pass
    of the deferred ones included (the scene's occluders are LAYERED): forward's image."""
    renderer = make_renderer(technique=technique)
    hdr = renderer.render(all_lights_scene, camera=CAMERA, hdr=True).hdr
    assert hdr is not None
    assert psnr(hdr, forward_shadowed) >= 60.0
    # And the shadows are there: without them the image differs.
    unshadowed = make_renderer(technique=technique, shadows="off")
    plain = unshadowed.render(all_lights_scene, camera=CAMERA, hdr=True).hdr
    assert psnr(plain, forward_shadowed) < 40.0


@pytest.mark.parametrize("kind", list(LIGHTS))
def test_ray_traced_and_mapped_hard_shadows_agree(kind, lut) -> None:
    """--shadows rt (a shadow ray per pixel against the GPU BVH) and --shadows maps on the same
    hard-shadow scene: each matches the independent ray cast outside the penumbra band, and
    there the two images agree pixel by pixel within 1 %."""
    scene = lit_scene(LIGHTS[kind])
    traced, judged = check_against_ray_cast(make_renderer(shadows="rt"), scene, CAMERA, lut)
    mapped, judged_maps = check_against_ray_cast(make_renderer(), scene, CAMERA, lut)
    judged &= judged_maps
    scale = np.maximum(traced, mapped)
    close = np.all(np.abs(traced - mapped) <= 0.01 * scale + 1e-7, axis=-1)
    assert close[judged].mean() >= 0.99


@pytest.mark.parametrize(("kind", "shadows"), [("spot", "maps"), ("point", "rt")])
def test_layered_receivers_and_casters_match_the_ray_cast(kind, shadows, lut) -> None:
    """Layered materials under maps and rays: where the ray cast says a point is blocked, the
    layered receiver is dark; elsewhere it is the unshadowed frame's (the layered lobes' own
    twins are tests/test_material_extensions_render.py's). Deferred's layered pass with maps,
    forward with rays."""
    scene = lit_scene(LIGHTS[kind], materials=LAYERED)
    technique = "deferred" if shadows == "maps" else "forward"
    plain = make_renderer(technique=technique, shadows="off").render(scene, camera=CAMERA, hdr=True)
    renderer = make_renderer(technique=technique, shadows=shadows)
    check_against_ray_cast(renderer, scene, CAMERA, lut, unshadowed=plain.hdr)


@pytest.fixture(scope="module")
def hard_lights_scene() -> Scene:
    return lit_scene(*LIGHTS.values(), materials=LAYERED)


@pytest.fixture(scope="module")
def forward_traced(hard_lights_scene) -> np.ndarray:
    hdr = make_renderer(shadows="rt").render(hard_lights_scene, camera=CAMERA, hdr=True).hdr
    plain = make_renderer(shadows="off").render(hard_lights_scene, camera=CAMERA, hdr=True).hdr
    assert hdr is not None and plain is not None
    # The rays shadow: a good part of the frame is darker than without shadows.
    assert np.mean(np.all(hdr < 0.9 * plain, axis=-1)) > 0.1
    return hdr


@pytest.mark.parametrize("technique", [t for t in RASTER_TECHNIQUES if t != "forward"])
def test_ray_traced_shadows_in_every_raster_technique(
    technique, hard_lights_scene, forward_traced
) -> None:
    """--shadows rt through every technique's light loop (the layered pass's too: LAYERED
    occluders): forward's image, pixel by pixel within 1 % (a ray that grazes an edge may go
    the other way from a G-buffer position)."""
    hdr = (
        make_renderer(technique=technique, shadows="rt")
        .render(hard_lights_scene, camera=CAMERA, hdr=True)
        .hdr
    )
    assert hdr is not None
    scale = np.maximum(hdr, forward_traced)
    close = np.all(np.abs(hdr - forward_traced) <= 0.01 * scale + 1e-6, axis=-1)
    assert close.mean() >= 0.995, (~close).sum()


@pytest.mark.parametrize(
    ("kind", "aa", "technique"),
    [
        ("directional", "taa", "forward"),
        ("spot", "taa", "deferred"),
        ("point", "msaa", "forward"),
        ("directional", "msaa", "clustered-forward"),
    ],
)
def test_shadows_through_the_camera_pipeline(kind, aa, technique, lut) -> None:
    """TAA's jittered receivers (16 frames resolved) and MSAA's multisampled targets still
    match the ray cast outside the penumbra band: no acne where the light reaches, dark where
    it is blocked; the maps are planned from the unjittered view, so all the frames share
    them."""
    spp = 16 if aa == "taa" else 1
    fmt = "rgba16float" if aa == "msaa" else "rgba32float"  # float32 cannot be multisampled
    renderer = make_renderer(aa=aa, spp=spp, technique=technique, hdr_format=fmt)
    scene = lit_scene(LIGHTS[kind])
    check_against_ray_cast(renderer, scene, CAMERA, lut, footprint=aa == "taa")
    assert renderer.shadow_plan is not None and renderer.shadow_plan.views


def test_unknown_shadow_methods_are_refused() -> None:
    with pytest.raises(ValueError, match="shadows must be one of"):
        make_renderer(shadows="soft")


# --- the planner and the reference, without the GPU ---------------------------------------


def test_ray_cast_reference_on_an_analytic_case() -> None:
    """A 1 m square 1 m over the ground blocks a light straight above exactly over its
    footprint; single-sided it blocks only when its front faces the light."""
    directional, point = LightType.DIRECTIONAL, LightType.POINT
    for facing_up, double_sided, blocks in (
        (True, False, True),
        (False, False, False),
        (False, True, True),
    ):
        scene = Scene()
        card = Material(double_sided=double_sided)
        rotation = (0.0, 0.0, 0.0, 1.0) if facing_up else (1.0, 0.0, 0.0, 0.0)
        add_mesh(scene, plane(1.0, 1.0), card, trs(t=(0.0, 1.0, 0.0), r=rotation))
        P = np.array([[0.0, 0.0, 0.0], [0.45, 0.0, -0.45], [0.55, 0.0, 0.0], [0.0, 0.0, 0.8]])
        N = np.tile([0.0, 1.0, 0.0], (4, 1))
        for light in (
            ref.PunctualLight(
                directional,
                np.zeros(3),
                np.array([0.0, -1.0, 0.0]),
                np.ones(3),
                1.0,
                None,
                0.0,
                0.0,
                0.0,
            ),
            ref.PunctualLight(
                point,
                np.array([0.0, 3.0, 0.0]),
                np.array([0.0, -1.0, 0.0]),
                np.ones(3),
                1.0,
                None,
                0.0,
                0.0,
                0.0,
            ),
        ):
            got = raycast.shadowed(P, N, light, raycast.scene_casters(scene))
            inside = np.array([True, True, False, False])
            if light.kind == point:  # rays converge on the light: 0.55 * 2/3 < 0.5 < 0.8 * 2/3
                inside = np.array([True, True, True, False])
            np.testing.assert_array_equal(got, inside & blocks)


def test_practical_splits_and_slice_spheres() -> None:
    from froxel.render.shadows import practical_splits, slice_sphere
    from froxel.render.view import View

    np.testing.assert_allclose(practical_splits(1.0, 16.0, 4, 0.0), [4.75, 8.5, 12.25, 16.0])
    np.testing.assert_allclose(practical_splits(1.0, 16.0, 4, 1.0), [2.0, 4.0, 8.0, 16.0])
    for cam in (
        Camera(yfov=math.radians(60.0), znear=0.1),
        Camera(type="orthographic", xmag=2.0, ymag=1.0, znear=0.1, zfar=50.0),
    ):
        view = View.from_camera(CameraView(cam, np.eye(4)), (160, 90))
        inv = np.linalg.inv(view.proj)
        for z1, z2 in ((0.1, 1.0), (1.0, 3.0), (3.0, 40.0)):
            c, r = slice_sphere(view, z1, z2)
            corners = []
            for z in (z1, z2):
                # The frustum's corners at view depth z (reversed-Z NDC of that depth).
                clip = view.proj @ np.array([0.0, 0.0, -z, 1.0])
                for x in (-1.0, 1.0):
                    for y in (-1.0, 1.0):
                        p = inv @ np.array([x, y, clip[2] / clip[3], 1.0])
                        corners.append(p[:3] / p[3])
            distances = np.linalg.norm(np.array(corners) - [0.0, 0.0, -c], axis=1)
            assert distances.max() <= r * (1 + 1e-9)
            # The smallest such sphere centred on the axis: no larger than the one around the
            # slice's middle, and touching a corner.
            middle = np.linalg.norm(np.array(corners) - [0.0, 0.0, -(z1 + z2) / 2], axis=1)
            assert r <= middle.max() * (1 + 1e-9)
            assert distances.max() == pytest.approx(r)


def test_atlas_tiles_never_overlap_and_fit_the_memory_budget() -> None:
    from froxel.render.shadows import atlas_tile_sizes, pack_tiles

    rng = np.random.default_rng(4)
    wants = list(rng.uniform(10, 3000, 70))
    views = [6 if i % 3 else 1 for i in range(70)]
    capacity = 8 << 20
    sizes = atlas_tile_sizes(wants, views, 32, 512, capacity)
    assert all(s in (32, 64, 128, 256, 512) for s in sizes)
    assert sum(s * s * n for s, n in zip(sizes, views, strict=True)) <= capacity
    assert sizes == atlas_tile_sizes(wants, views, 32, 512, capacity)
    tiles = [s for s, n in zip(sizes, views, strict=True) for _ in range(n)]
    placed = pack_tiles(tiles, 2048, 32)
    covered: dict[int, np.ndarray] = {}
    for (layer, x, y), s in zip(placed, tiles, strict=True):
        assert x % s == 0 and y % s == 0 and x + s <= 2048 and y + s <= 2048
        grid = covered.setdefault(layer, np.zeros((64, 64), int))
        grid[y // 32 : (y + s) // 32, x // 32 : (x + s) // 32] += 1
    assert all(g.max() == 1 for g in covered.values())


# --- graph, command line, benchmark ---------------------------------------------------------


def test_every_technique_draws_the_shadow_maps_first() -> None:
    """Before any pass that shades: only the camera's instance culling may come earlier."""
    from froxel.render.passes.instance_cull import InstanceCullPass
    from froxel.render.passes.options import ShadingOptions
    from froxel.render.passes.shadow_maps import ShadowMapPass
    from froxel.render.techniques import GraphSettings, build_graph

    for technique, culling in itertools.product(RASTER_TECHNIQUES, ("off", "frustum")):
        graph = build_graph(technique, GraphSettings(ShadingOptions(), culling=culling))
        passes = list(graph.passes.values())
        maps = [i for i, p in enumerate(passes) if isinstance(p, ShadowMapPass)]
        assert len(maps) == 1 and passes[maps[0]].side_effect
        assert all(isinstance(p, InstanceCullPass) for p in passes[: maps[0]]), technique
    # The path tracer traces its own shadow rays.
    for technique in RAY_TRACED_TECHNIQUES:
        graph = build_graph(technique, GraphSettings(ShadingOptions()))
        assert not any(isinstance(p, ShadowMapPass) for p in graph.passes.values())


def test_command_line_shadow_options(tmp_path, capsys) -> None:
    from PIL import Image

    from froxel.app.cli import main

    out = tmp_path / "cornell.png"
    args = ["render", "builtin:cornell", "-o", str(out), "--size", "48x32", "--env", "none"]
    aovs, debug = tmp_path / "aovs", tmp_path / "debug"
    extra = ["--aov-dir", str(aovs), "--debug-views", str(debug), "--shadow-pcf", "5"]
    assert main([*args, *extra, "--light-radius", "0.05", "--shadow-budget", "2"]) == 0
    shadow = np.load(aovs / "shadow.npy")
    assert shadow.shape == (32, 48) and shadow.min() < 0.05 and shadow.max() == 1.0
    assert Image.open(debug / "shadow_cascades.png").size == (48, 32)
    assert main([*args, "--shadows", "rt"]) == 0
    capsys.readouterr()
    for bad in (["--shadow-pcf", "4"], ["--shadow-resolution", "100"], ["--light-radius", "-1"]):
        with pytest.raises(SystemExit) as exit_info:
            main([*args, *bad])
        assert exit_info.value.code == 2
        assert f"argument {bad[0]}:" in capsys.readouterr().err
    shadowed = np.asarray(Image.open(out), np.float64)
    assert main([*args, "--shadows", "off"]) == 0
    assert np.asarray(Image.open(out), np.float64).mean() > shadowed.mean()


def test_shadow_bench_draws_every_map_without_the_cache_and_none_with_it() -> None:
    from froxel.app.bench import ShadowCase, _hall, format_shadow_table, run_shadow_bench

    cases = [
        ShadowCase(
            f"8 points, cache {cache}",
            lambda: _hall(8, 0.0, False),
            8,
            settings=ShadowSettings(budget=8, cache=cache),
        )
        for cache in (False, True)
    ]
    results, meta = run_shadow_bench((64, 36), frames=2, warmup=1, progress=False, cases=cases)
    off, on = results
    assert off.shadowed_lights == on.shadowed_lights == 8
    assert off.tiles_drawn == 48 and on.tiles_drawn == 0
    assert "shadow_maps" in off.result.passes_ms or meta["timing"].startswith("CPU")
    assert "8 points, cache True" in format_shadow_table(results, meta)


def test_a_drawn_tile_invalidates_the_cached_tiles_it_overwrites() -> None:
    """Light A's 64-texel tile, then light B's 128-texel tile over the same corner, then A
    back in its old place: A's tile must be drawn again, though its signature is unchanged."""
    from types import SimpleNamespace

    from froxel.render.shadows import ShadowPlan, ShadowTile, layers_to_draw

    def plan(*tiles: ShadowTile) -> ShadowPlan:
        p = ShadowPlan.empty(0)
        p.tiles = list(tiles)
        return p

    maps = SimpleNamespace(signatures={}, cascade_size=1, page_size=512)
    a = ShadowTile("atlas", 0, 64, 0, 64, 0, b"light A")
    b = ShadowTile("atlas", 0, 0, 0, 128, 0, b"light B")
    elsewhere = ShadowTile("atlas", 1, 64, 0, 64, 1, b"light C")

    def drawn(p: ShadowPlan) -> list[bytes]:
        return [t.signature for layer in layers_to_draw(p, maps, True) for t in layer.tiles]

    assert drawn(plan(a, elsewhere)) == [b"light A", b"light C"]
    assert drawn(plan(a, elsewhere)) == []
    assert drawn(plan(b, elsewhere)) == [b"light B"]
    assert drawn(plan(a, elsewhere)) == [b"light A"]
    assert drawn(plan(a, elsewhere)) == []
