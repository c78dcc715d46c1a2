"""The glTF material extensions rendered (docs/shading.md, "Material extensions"): each lobe's
image against its float64 twin under one punctual light (reference.brdf_ext.shade_layered at
every pixel's AOV position and normal) and in a uniform environment
(reference.brdf_ext.ibl_layered_uniform); the layered white furnace, rasterised and path
traced; every technique equal to forward; every extension texture sampled; unlit and
dispersion; the material table's packing; the Khronos sample models of ../shared/assets that
use extensions, when present.

HDR goes to rgba32float targets; tolerances are stated per test (float32 shading against
float64 twins: 2e-3 relative per pixel; split sums against float64 quadrature: 1.5 %, as
tests/test_ibl_render.py)."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

from froxel.errors import AssetWarning
from froxel.gpu.layouts import CONSTANTS
from froxel.gpu.resources import read_texture
from froxel.render.renderer import Renderer
from froxel.render.scene_gpu.materials import MATERIAL_TEXTURES, material_lobes
from froxel.render.techniques import RASTER_TECHNIQUES
from froxel.scene.builtin import load_builtin, material_spheres
from froxel.scene.camera import look_at
from froxel.scene.geometry import box, quad_xy, uv_sphere
from froxel.scene.gltf import load_gltf
from froxel.scene.transforms import translation, trs
from froxel.scene.types import (
    Anisotropy,
    Camera,
    CameraView,
    Clearcoat,
    Image,
    Iridescence,
    Light,
    LightType,
    Material,
    Sampler,
    Scene,
    Sheen,
    Specular,
    Texture,
    TextureRef,
    Transmission,
    Volume,
)
from tests.conftest import ASSETS
from tests.harness import add_light, add_mesh, assert_images_close, eroded, light_matrix
from tests.reference import brdf as ref_brdf
from tests.reference import brdf_ext as ref
from tests.reference import lights as ref_lights
from tests.test_techniques import psnr

pytestmark = pytest.mark.image

SIZE = (64, 48)
CAMERA = CameraView(
    Camera(yfov=math.radians(32.0), znear=0.1), look_at(np.array([0.0, 0.2, 3.0]), np.zeros(3))
)
ORTHO = CameraView(
    Camera(type="orthographic", xmag=1.05, ymag=1.05, znear=0.1, zfar=10.0),
    look_at(np.array([0.0, 0.0, 4.0]), np.zeros(3)),
)


def renderer(gpu, **kwargs) -> Renderer:
    kwargs.setdefault("size", SIZE)
    return Renderer(hdr_format="rgba32float", tonemap="none", gpu=gpu, **kwargs)


def layered(m: Material) -> ref.LayeredMaterial:
    """The twin's parameters of a material without textures."""
    c = np.asarray(m.base_color_factor[:3], np.float64)
    kw: dict = {"ior": m.ior}
    if m.specular is not None:
        kw |= {"specular": m.specular.factor, "specular_color": m.specular.color_factor}
    if m.sheen is not None:
        kw |= {"sheen_color": m.sheen.color_factor, "sheen_roughness": m.sheen.roughness_factor}
    if m.clearcoat is not None:
        kw |= {
            "clearcoat": m.clearcoat.factor,
            "clearcoat_roughness": m.clearcoat.roughness_factor,
        }
    if m.anisotropy is not None:
        kw["anisotropy"] = m.anisotropy.strength
    if m.iridescence is not None:
        kw |= {
            "iridescence": m.iridescence.factor,
            "iridescence_ior": m.iridescence.ior,
            "iridescence_thickness": m.iridescence.thickness_maximum,
        }
    return ref.LayeredMaterial(c, m.metallic_factor, m.roughness_factor, **kw)


def punctual_material(m: ref.LayeredMaterial) -> ref.LayeredMaterial:
    """What punctual lights see: roughnesses clamped as analytic_roughness clamps them."""
    clamp = ref_brdf.MIN_PERCEPTUAL_ROUGHNESS
    return dataclasses.replace(
        m,
        roughness=max(m.roughness, clamp),
        sheen_roughness=max(m.sheen_roughness, clamp),
        clearcoat_roughness=max(m.clearcoat_roughness, clamp),
    )


RED = (0.8, 0.15, 0.1, 1.0)
LOBES = {
    "clearcoat": Material(
        base_color_factor=RED,
        metallic_factor=0.0,
        roughness_factor=0.6,
        clearcoat=Clearcoat(factor=0.9, roughness_factor=0.15),
    ),
    "sheen": Material(
        base_color_factor=(0.1, 0.15, 0.5, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.7,
        sheen=Sheen(color_factor=(0.9, 0.5, 0.7), roughness_factor=0.4),
    ),
    "iridescence": Material(
        base_color_factor=(0.6, 0.6, 0.65, 1.0),
        metallic_factor=0.7,
        roughness_factor=0.3,
        iridescence=Iridescence(factor=0.9, ior=1.6, thickness_maximum=420.0),
    ),
    "specular": Material(
        base_color_factor=(0.2, 0.3, 0.1, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.35,
        ior=1.7,
        specular=Specular(factor=0.6, color_factor=(2.5, 1.0, 0.4)),
    ),
    "layered": Material(
        base_color_factor=(0.7, 0.5, 0.2, 1.0),
        metallic_factor=0.4,
        roughness_factor=0.45,
        specular=Specular(factor=0.8, color_factor=(1.2, 1.0, 0.8)),
        sheen=Sheen(color_factor=(0.3, 0.6, 0.4), roughness_factor=0.5),
        clearcoat=Clearcoat(factor=0.6, roughness_factor=0.25),
        iridescence=Iridescence(factor=0.5, ior=1.4, thickness_maximum=300.0),
    ),
}


def sphere_scene(material: Material, lights: list[tuple[Light, np.ndarray]]) -> Scene:
    scene = Scene()
    add_mesh(scene, uv_sphere(0.8, 64, 32), material, np.eye(4))
    for light, world in lights:
        add_light(scene, light, world)
    return scene


SUN = (Light(LightType.DIRECTIONAL, intensity=2.0), light_matrix((0, 0, 0), (0.5, -0.4, -0.8)))
LAMP = (Light(LightType.POINT, color=(1.0, 0.9, 0.8), intensity=3.0), translation((-1.2, 1.0, 1.5)))


def layered_twin(
    m: ref.LayeredMaterial,
    scene: Scene,
    aov: dict[str, np.ndarray],
    camera: CameraView,
    lut: np.ndarray,
    sheen_lut: np.ndarray,
    T: np.ndarray | None = None,
) -> np.ndarray:
    """shade_layered summed over the scene's lights at every pixel's AOV surface."""
    P = aov["position"].astype(np.float64)
    N = np.where(aov["coverage"][..., None], aov["normal"], [0.0, 0.0, 1.0]).astype(np.float64)
    V = camera.position - P
    V /= np.linalg.norm(V, axis=-1, keepdims=True)
    m = punctual_material(m)
    NoV = np.clip(np.sum(N * V, axis=-1), 1e-4, 1.0)
    E_ss = ref_brdf.E_ss_from_lut(lut, NoV, np.full(NoV.shape, m.roughness))
    E_V = ref.sheen_albedo_from_lut(sheen_lut, NoV, np.full(NoV.shape, m.sheen_roughness))
    out = np.zeros(P.shape)
    for light, world in scene.light_instances():
        L, E = ref_lights.sample_light(ref_lights.PunctualLight.from_scene(light, world), P)
        NoL = np.clip(np.sum(N * L, axis=-1), 0.0, 1.0)
        E_L = ref.sheen_albedo_from_lut(sheen_lut, NoL, np.full(NoL.shape, m.sheen_roughness))
        f = ref.shade_layered(m, N, V, L, T, None, E_ss, E_V, E_L)
        out += f * E
    return out


def grazing_pixels(scene: Scene, aov: dict[str, np.ndarray], margin: float = 2e-3) -> np.ndarray:
    """Pixels where a light grazes the surface (float32 and float64 may see it on either
    side)."""
    near = np.zeros(aov["coverage"].shape, bool)
    for lt, w in scene.light_instances():
        L, _ = ref_lights.sample_light(ref_lights.PunctualLight.from_scene(lt, w), aov["position"])
        near |= np.abs(np.sum(L * aov["normal"], axis=-1)) < margin
    return near


@pytest.fixture(scope="module")
def luts(shared) -> tuple[np.ndarray, np.ndarray]:
    dfg = read_texture(shared.device, shared.dfg_lut).astype(np.float64)
    sheen = read_texture(shared.device, shared.sheen_lut).astype(np.float64)
    return dfg, sheen


@pytest.mark.parametrize("lobe", list(LOBES))
def test_lobe_under_punctual_lights_matches_twin(gpu, luts, artifacts, lobe) -> None:
    """A sphere of each extension under a directional and a point light (no environment):
    every pixel's radiance against shade_layered's float64 twin (rtol 2e-3)."""
    material = LOBES[lobe]
    scene = sphere_scene(material, [SUN, LAMP])
    r = renderer(gpu, env=None, default_light="off")
    frame = r.render(scene, camera=CAMERA, hdr=True, aovs=True)
    aov = frame.aovs
    twin = layered_twin(layered(material), scene, aov, CAMERA, *luts)
    mask = eroded(aov["coverage"], 1) & ~grazing_pixels(scene, aov)
    assert mask.sum() > 0.3 * mask.size
    assert_images_close(
        frame.hdr,
        twin,
        mask,
        rtol=2e-3,
        floor=1e-4 * float(twin[mask].max()),
        artifacts=artifacts,
        name=lobe,
    )
    # The lobe changes the image: the same sphere without the extension differs.
    plain = dataclasses.replace(
        material, specular=None, sheen=None, clearcoat=None, iridescence=None, ior=1.5
    )
    base = r.render(sphere_scene(plain, [SUN, LAMP]), camera=CAMERA, hdr=True).hdr
    assert np.abs(base[mask] - frame.hdr[mask]).max() > 0.05 * float(twin[mask].max())


def test_anisotropy_under_a_point_light_matches_twin(gpu, luts, artifacts) -> None:
    """Brushed metal on a plane whose tangent is +X, its direction rotated by 0.6 rad: the
    highlight of a point light against shade_layered with T = cos(0.6) T + sin(0.6) B."""
    rotation = 0.6
    material = Material(
        base_color_factor=(0.9, 0.8, 0.6, 1.0),
        metallic_factor=1.0,
        roughness_factor=0.35,
        anisotropy=Anisotropy(strength=0.85, rotation=rotation),
    )
    scene = Scene()
    quad = quad_xy(3.0, 3.0)
    assert quad.tangents is not None
    add_mesh(scene, quad, material, np.eye(4))
    add_light(scene, Light(LightType.POINT, intensity=2.0), translation((0.3, 0.4, 0.8)))
    camera = CameraView(
        Camera(yfov=math.radians(50.0), znear=0.1), look_at(np.array([0.0, -1.2, 2.0]), np.zeros(3))
    )
    frame = renderer(gpu, env=None, default_light="off").render(
        scene, camera=camera, hdr=True, aovs=True
    )
    aov = frame.aovs
    tangent = quad.tangents[0]
    B = np.cross([0.0, 0.0, 1.0], tangent[:3]) * tangent[3]
    T = math.cos(rotation) * tangent[:3] + math.sin(rotation) * B
    twin = layered_twin(layered(material), scene, aov, camera, *luts, T=np.broadcast_to(T, (3,)))
    mask = eroded(aov["coverage"], 1)
    assert_images_close(
        frame.hdr,
        twin,
        mask,
        rtol=2e-3,
        floor=1e-4 * float(twin.max()),
        artifacts=artifacts,
        name="anisotropy",
    )
    # Against the isotropic lobe: the stretched highlight is another image.
    iso = layered_twin(
        dataclasses.replace(layered(material), anisotropy=0.0), scene, aov, camera, *luts
    )
    assert np.abs(iso[mask] - twin[mask]).max() > 0.2 * float(twin.max())


def interior(frame) -> np.ndarray:
    """Orthographic sphere pixels not at the rim (NoV > 0.25): the normal's z is NoV."""
    return eroded(frame.aovs["coverage"], 1) & (frame.aovs["normal"][..., 2] > 0.25)


def expected_uniform(m: ref.LayeredMaterial, nov: np.ndarray, L: float, model: str) -> np.ndarray:
    grid = np.linspace(0.2, 1.0, 33)
    table = np.array([ref.ibl_layered_uniform(m, g, L, model=model) for g in grid])
    return np.stack([np.interp(nov, grid, table[:, c]) for c in range(3)], axis=-1)


IBL_LOBES = {
    **LOBES,
    "anisotropy": dataclasses.replace(
        LOBES["iridescence"], iridescence=None, anisotropy=Anisotropy(0.9, 0.3)
    ),
}


@pytest.mark.parametrize("model", ["gltf-ms", "gltf"])
@pytest.mark.parametrize("lobe", list(IBL_LOBES))
def test_lobe_in_a_uniform_environment_matches_twin(gpu, lobe, model) -> None:
    """Image-based light only (uniform:0.8, no lights): every interior pixel of an
    orthographic sphere against the layered split sum of float64 quadratures (1.5 %; the
    renderer's LUTs are float16 and 128^2 / 32^2 texels). In a uniform environment the
    bent reflection of anisotropy changes nothing: its sphere equals the isotropic lobe's."""
    from tests.test_ibl_render import IBL

    material = IBL_LOBES[lobe]
    r = renderer(gpu, env="uniform:0.8,0.8,0.8", brdf=model, ibl=IBL, size=(48, 48))
    frame = r.render(sphere_scene(material, []), camera=ORTHO, hdr=True, aovs=True)
    mask = interior(frame)
    nov = frame.aovs["normal"][mask][:, 2]
    m = layered(material)
    want = expected_uniform(dataclasses.replace(m, anisotropy=0.0), nov, 0.8, model)
    np.testing.assert_allclose(frame.hdr[mask], want, rtol=0.015, atol=2e-3)


FURNACE = {
    # Energy preserving: a white metal (gltf-ms), a white sheen over it and a smooth coat.
    "preserving": Material(
        metallic_factor=1.0,
        roughness_factor=0.4,
        sheen=Sheen(color_factor=(1.0, 1.0, 1.0), roughness_factor=0.5),
        clearcoat=Clearcoat(factor=1.0, roughness_factor=0.0),
    ),
    "rough coat": Material(
        metallic_factor=0.0, roughness_factor=0.5, clearcoat=Clearcoat(1.0, None, 0.7)
    ),
    "sheen": Material(
        metallic_factor=0.0,
        roughness_factor=0.3,
        sheen=Sheen(color_factor=(1.0, 1.0, 1.0), roughness_factor=0.2),
    ),
    "iridescent metal": Material(
        metallic_factor=1.0,
        roughness_factor=0.3,
        iridescence=Iridescence(1.0, None, 1.3, 100.0, 500.0),
    ),
    "specular colour": Material(
        base_color_factor=(0.0, 0.0, 0.0, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.4,
        specular=Specular(1.0, None, (2.5, 2.5, 2.5)),
    ),
}


@pytest.mark.parametrize("name", list(FURNACE))
def test_layered_white_furnace(gpu, name) -> None:
    """uniform:1,1,1, no lights, gltf-ms: a layered sphere never reflects more than arrives
    (the LUTs' error allows 2 %), and the energy-preserving stack (white metal, white sheen,
    smooth clearcoat) reflects all of it (within 3 %)."""
    r = renderer(gpu, env="uniform:1,1,1", size=(48, 48))
    frame = r.render(sphere_scene(FURNACE[name], []), camera=ORTHO, hdr=True, aovs=True)
    sphere = frame.hdr[interior(frame)]
    assert sphere.max() <= 1.02, sphere.max()
    if name == "preserving":
        assert sphere.min() >= 0.97, sphere.min()
    else:
        assert sphere.min() > 0.0


def test_path_traced_layered_furnace_agrees_with_the_raster_split_sum(gpu) -> None:
    """The path tracer shades with the same layered BRDF (shading.wgsl brdf_cosine): a white
    metal under a white sheen and a clearcoat in uniform:1 converges to at most 1 and, over the
    sphere, to the raster split sum's mean within 4 % (the sheen's albedo scaling differs:
    punctual light by light, image-based by NoV)."""
    material = Material(
        metallic_factor=1.0,
        roughness_factor=0.35,
        sheen=Sheen(color_factor=(1.0, 1.0, 1.0), roughness_factor=0.6),
        clearcoat=Clearcoat(factor=1.0, roughness_factor=0.3),
    )
    scene = sphere_scene(material, [])
    kw = dict(env="uniform:1,1,1", size=(32, 32))
    raster = renderer(gpu, **kw).render(scene, camera=ORTHO, hdr=True, aovs=True)
    traced = renderer(gpu, technique="pathtrace", spp=48, max_bounces=2, **kw)
    hdr = traced.render(scene, camera=ORTHO, hdr=True).hdr
    mask = interior(raster)
    assert float(hdr[mask].mean()) <= 1.01
    np.testing.assert_allclose(hdr[mask].mean(), raster.hdr[mask].mean(), rtol=0.04)


# --- every technique ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def materials_scene() -> Scene:
    return load_builtin("materials", lights=6)


@pytest.fixture(scope="module")
def forward_reference(gpu, materials_scene) -> np.ndarray:
    frame = renderer(gpu, size=(96, 64), env="sky").render(materials_scene, hdr=True)
    return frame.hdr


@pytest.mark.parametrize("technique", [t for t in RASTER_TECHNIQUES if t != "forward"])
def test_every_technique_matches_forward(gpu, materials_scene, forward_reference, technique):
    """builtin:materials (every extension, lit by the sky, its sun and six local lights): the
    deferred techniques shade its layered spheres in their forward pass, over G-buffer
    lighting of the rest; every technique's image equals forward's (PSNR >= 60 dB)."""
    r = renderer(gpu, size=(96, 64), env="sky", technique=technique)
    hdr = r.render(materials_scene, hdr=True).hdr
    assert psnr(hdr, forward_reference) >= 60.0
    peak = float(forward_reference.max())
    assert (np.abs(hdr - forward_reference) / (forward_reference + 0.01 * peak)).max() <= 0.02
    if technique in ("deferred", "tiled", "clustered", "deferred-volumes"):
        assert "layered" in r.graph(layered=True).passes


@pytest.mark.parametrize(("drawing", "culling"), [("direct", "off"), ("indirect", "occlusion")])
def test_layered_pass_draws_the_frames_draw_list(
    gpu, materials_scene, forward_reference, drawing, culling
):
    """The layered pass draws the layered groups of the frame's draw list: direct instanced
    draws, or the indirect records occlusion culling wrote (the default above is frustum
    culling's), and deferred still equals forward."""
    r = renderer(
        gpu, size=(96, 64), env="sky", technique="deferred", drawing=drawing, culling=culling
    )
    hdr = r.render(materials_scene, hdr=True).hdr
    assert r.culling_mode == culling
    assert psnr(hdr, forward_reference) >= 60.0


@pytest.mark.parametrize("ao", ["rt", "gtao"])
def test_layered_pass_keeps_the_techniques_ambient_occlusion(gpu, materials_scene, ao) -> None:
    """Deferred with ray-traced AO (undenoised, the same rays in both) or GTAO equals forward
    with it: the layered pass reads the effects and the screen-space AO as the deferred
    lighting does."""
    kw = dict(size=(48, 32), env="sky", ao=ao, denoise=False)
    a = renderer(gpu, technique="forward", **kw).render(materials_scene, hdr=True).hdr
    b = renderer(gpu, technique="deferred", **kw).render(materials_scene, hdr=True).hdr
    assert psnr(b, a) >= 60.0
    # Per pixel as tests/test_techniques.py bounds it (a dim pixel without its AO fails).
    assert (np.abs(b - a) / (a + 0.01 * float(a.max()))).max() <= 0.02


# --- textures ---------------------------------------------------------------------------------
# Each extension texture on a quad whose left half holds one value and right half another
# (nearest filtering): each half must equal the quad rendered without the texture and the
# factor scaled by that half's texel, and the halves must differ (so ignoring the texture
# fails). (slot, channels written, left texel, right texel, material, the factor-scaled
# material of a texel value t).
HALF = 127.0 / 255.0


def _cc(t: float) -> Material:
    return Material(
        base_color_factor=RED,
        metallic_factor=0.0,
        roughness_factor=0.7,
        clearcoat=Clearcoat(t, None, 0.1),
    )


def _cc_rough(t: float) -> Material:
    return dataclasses.replace(_cc(1.0), clearcoat=Clearcoat(1.0, None, 0.9 * t))


def _spec(t: float) -> Material:
    return Material(
        base_color_factor=(0.3, 0.3, 0.3, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.3,
        specular=Specular(0.9 * t),
    )


def _spec_color(t: tuple[float, float, float]) -> Material:
    return dataclasses.replace(
        _spec(1.0), specular=Specular(0.9, None, (2.0 * t[0], 2.0 * t[1], 2.0 * t[2]))
    )


def _sheen_color(t: tuple[float, float, float]) -> Material:
    return Material(
        base_color_factor=(0.1, 0.1, 0.3, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.8,
        sheen=Sheen(t, None, 0.5),
    )


def _sheen_rough(t: float) -> Material:
    return dataclasses.replace(
        _sheen_color((1.0, 0.6, 0.8)), sheen=Sheen((1.0, 0.6, 0.8), None, max(t, 0.05))
    )


def _irid(t: float) -> Material:
    return Material(
        base_color_factor=(0.7, 0.7, 0.7, 1.0),
        metallic_factor=1.0,
        roughness_factor=0.3,
        iridescence=Iridescence(t, None, 1.5, 100.0, 400.0),
    )


def _irid_thickness(t: float) -> Material:
    return dataclasses.replace(
        _irid(1.0), iridescence=Iridescence(1.0, None, 1.5, 100.0, 100.0 + 300.0 * t)
    )


# The neutral direction texel (1, 0.5) stores as (255, 128): 0.2 degrees off the tangent.
NEUTRAL_ROTATION = math.atan2(2.0 * 128.0 / 255.0 - 1.0, 1.0)


def _aniso(t: float) -> Material:
    return Material(
        base_color_factor=(0.9, 0.9, 0.9, 1.0),
        metallic_factor=1.0,
        roughness_factor=0.4,
        anisotropy=Anisotropy(0.9 * t, NEUTRAL_ROTATION),
    )


def _aniso_direction(rg: tuple[float, float]) -> Material:
    rotation = math.atan2(2.0 * rg[1] - 1.0, 2.0 * rg[0] - 1.0)
    return dataclasses.replace(_aniso(1.0), anisotropy=Anisotropy(0.9, rotation))


TEXTURE_CASES = {
    # slot: (channels, left, right, textured material, expected material of a texel)
    "clearcoat": (
        "r",
        0.0,
        1.0,
        lambda ref_: dataclasses.replace(_cc(1.0), clearcoat=Clearcoat(1.0, ref_, 0.1)),
        _cc,
    ),
    "clearcoat_roughness": (
        "g",
        HALF,
        1.0,
        lambda ref_: dataclasses.replace(_cc(1.0), clearcoat=Clearcoat(1.0, None, 0.9, ref_)),
        _cc_rough,
    ),
    "specular": (
        "a",
        HALF,
        1.0,
        lambda ref_: dataclasses.replace(_spec(1.0), specular=Specular(0.9, ref_)),
        _spec,
    ),
    "specular_color": (
        "rgb",
        (1.0, 0.5, 0.0),
        (0.0, 1.0, 1.0),
        lambda ref_: dataclasses.replace(
            _spec(1.0), specular=Specular(0.9, None, (2.0, 2.0, 2.0), ref_)
        ),
        _spec_color,
    ),
    "sheen_color": (
        "rgb",
        (1.0, 0.0, 1.0),
        (0.0, 1.0, 0.0),
        lambda ref_: dataclasses.replace(
            _sheen_color((1.0, 1.0, 1.0)), sheen=Sheen((1.0, 1.0, 1.0), ref_, 0.5)
        ),
        _sheen_color,
    ),
    "sheen_roughness": (
        "a",
        HALF,
        1.0,
        lambda ref_: dataclasses.replace(
            _sheen_rough(1.0), sheen=Sheen((1.0, 0.6, 0.8), None, 1.0, ref_)
        ),
        _sheen_rough,
    ),
    "iridescence": (
        "r",
        HALF,
        1.0,
        lambda ref_: dataclasses.replace(
            _irid(1.0), iridescence=Iridescence(1.0, ref_, 1.5, 100.0, 400.0)
        ),
        _irid,
    ),
    "iridescence_thickness": (
        "g",
        0.0,
        1.0,
        lambda ref_: dataclasses.replace(
            _irid(1.0), iridescence=Iridescence(1.0, None, 1.5, 100.0, 400.0, ref_)
        ),
        _irid_thickness,
    ),
    "anisotropy": (
        "b",
        HALF,
        1.0,
        lambda ref_: dataclasses.replace(_aniso(1.0), anisotropy=Anisotropy(0.9, 0.0, ref_)),
        _aniso,
    ),
    "anisotropy direction": (
        "rg",
        (1.0, 0.5),
        (0.5, 1.0),
        lambda ref_: dataclasses.replace(_aniso(1.0), anisotropy=Anisotropy(0.9, 0.0, ref_)),
        _aniso_direction,
    ),
}


def half_texture(channels: str, left, right) -> np.ndarray:
    """An 8x8 RGBA8 image: ``channels`` of the left 4 columns hold ``left``, of the right 4
    ``right``; the other channels the neutral texel (rg 1, 0.5 for anisotropy's direction)."""
    img = np.full((8, 8, 4), 255, np.uint8)
    if channels == "b":
        img[..., 1] = 128
    for half, value in ((slice(0, 4), left), (slice(4, 8), right)):
        values = np.broadcast_to(np.asarray(value, float), (len(channels),))
        for ch, v in zip(channels, values, strict=True):
            img[:, half, "rgba".index(ch)] = round(float(v) * 255.0)
    return img


def texel(channels: str, value):
    """The value a shader reads back from ``half_texture`` (sRGB decoding for colours)."""
    v = np.round(np.asarray(value, float) * 255.0) / 255.0
    if channels == "rgb":
        from tests.reference.tonemap import srgb_to_linear

        return tuple(float(x) for x in srgb_to_linear(v))
    return float(v) if v.ndim == 0 else tuple(float(x) for x in v)


def textured_quad(material: Material, image: np.ndarray | None) -> Scene:
    scene = Scene()
    if image is not None:
        scene.images.append(Image(image))
        scene.textures.append(Texture(0, Sampler("nearest", "nearest", "nearest", False)))
    add_mesh(scene, quad_xy(2.0, 2.0), material, np.eye(4))
    add_light(scene, Light(LightType.POINT, intensity=1.5), translation((0.4, 0.5, 0.9)))
    return scene


@pytest.mark.parametrize("slot", list(TEXTURE_CASES))
def test_extension_textures_are_sampled(gpu, slot) -> None:
    channels, left, right, textured, scaled = TEXTURE_CASES[slot]
    camera = CameraView(
        Camera(yfov=math.radians(40.0), znear=0.1), look_at(np.array([0.0, -0.8, 2.6]), np.zeros(3))
    )
    r = renderer(gpu, env="uniform:0.3,0.35,0.4", size=(48, 32))
    material = textured(TextureRef(0))
    frame = r.render(
        textured_quad(material, half_texture(channels, left, right)),
        camera=camera,
        hdr=True,
        aovs=True,
    )
    u = frame.aovs["uv"][..., 0]
    covered = frame.aovs["coverage"]
    halves = (covered & (u > 0.05) & (u < 0.45), covered & (u > 0.55) & (u < 0.95))
    assert all(h.sum() > 50 for h in halves)
    images = []
    for half, value in zip(halves, (left, right), strict=True):
        want = r.render(
            textured_quad(scaled(texel(channels, value)), None), camera=camera, hdr=True
        ).hdr
        np.testing.assert_allclose(frame.hdr[half], want[half], rtol=2e-3, atol=1e-5)
        images.append(want)
    assert np.abs(images[0] - images[1])[covered].max() > 0.01


def test_clearcoat_normal_texture_tilts_the_coat_only(gpu) -> None:
    """A clearcoat normal texture (left half flat, right half tilted) moves the coat's
    reflection: the flat half equals the untextured coat, the tilted one differs, and the base
    (a rough red dielectric) keeps its normal (the coat at factor 0 hides the texture)."""
    camera = CameraView(
        Camera(yfov=math.radians(40.0), znear=0.1), look_at(np.array([0.0, -0.8, 2.6]), np.zeros(3))
    )
    image = np.full((8, 8, 4), 255, np.uint8)
    image[..., :3] = (128, 128, 255)  # the flat tangent-space normal
    image[:, 4:, :3] = (220, 128, 200)  # tilted towards +T
    r = renderer(gpu, env="uniform:0.3,0.35,0.4", size=(48, 32))

    def coat(factor: float, normal: TextureRef | None) -> Material:
        return dataclasses.replace(_cc(1.0), clearcoat=Clearcoat(factor, None, 0.1, None, normal))

    textured = r.render(
        textured_quad(coat(1.0, TextureRef(0)), image), camera=camera, hdr=True, aovs=True
    )
    flat = r.render(textured_quad(coat(1.0, None), None), camera=camera, hdr=True).hdr
    u, covered = textured.aovs["uv"][..., 0], textured.aovs["coverage"]
    left = covered & (u > 0.05) & (u < 0.45)
    right = covered & (u > 0.55) & (u < 0.95)
    np.testing.assert_allclose(textured.hdr[left], flat[left], rtol=2e-3, atol=1e-5)
    assert np.abs(textured.hdr[right] - flat[right]).max() > 0.01
    # Without a coat the texture changes nothing: the base normal is not the coat's.
    bare = r.render(textured_quad(coat(0.0, TextureRef(0)), image), camera=camera, hdr=True).hdr
    plain = r.render(textured_quad(coat(0.0, None), None), camera=camera, hdr=True).hdr
    np.testing.assert_allclose(bare[covered], plain[covered], rtol=1e-5, atol=1e-6)


# --- unlit and dispersion -----------------------------------------------------------------------


@pytest.mark.parametrize("technique", ["forward", "deferred", "pathtrace"])
def test_unlit_is_its_base_colour(gpu, technique) -> None:
    """KHR_materials_unlit: the sphere's radiance is its base colour whatever the lights and
    the environment, in a forward, a deferred and the path-traced technique."""
    material = Material(
        base_color_factor=(0.2, 0.7, 0.4, 1.0),
        roughness_factor=0.2,
        metallic_factor=1.0,
        unlit=True,
    )
    scene = sphere_scene(material, [SUN, LAMP])
    # No aerial perspective: the sky's haze would tint the sphere on its way to the camera.
    r = renderer(
        gpu, env="sky", technique=technique, spp=4, size=(32, 24), aerial_perspective=False
    )
    frame = r.render(scene, camera=CAMERA, hdr=True, aovs=True)
    inside = eroded(frame.aovs["coverage"], 1)
    np.testing.assert_allclose(
        frame.hdr[inside], np.broadcast_to((0.2, 0.7, 0.4), (int(inside.sum()), 3)), rtol=1e-5
    )


def test_dispersion_refracts_each_channel_with_its_own_ior(gpu) -> None:
    """KHR_materials_dispersion through a tilted glass slab in front of black and white
    stripes: each channel's stripe edges sit where a glass of that channel's IOR (the spread
    of dispersion_ior_spread) puts all three without dispersion (within a pixel), and red's
    lie pixels away from blue's."""
    ior, dispersion = 1.5, 4.0
    spread = float(ref.dispersion_ior_spread(ior, dispersion))

    def scene_with(glass_ior: float, d: float) -> Scene:
        scene = Scene()
        for k in range(12):
            white = k % 2 == 1
            stripe = Material(base_color_factor=(float(white),) * 3 + (1.0,), unlit=True)
            at = translation((-1.5 + 0.25 * k + 0.125, 0.0, -1.0))
            add_mesh(scene, box((0.25, 2.0, 0.05)), stripe, at)
        glass = Material(
            base_color_factor=(1.0, 1.0, 1.0, 1.0),
            metallic_factor=0.0,
            roughness_factor=0.0,
            ior=glass_ior,
            dispersion=d,
            transmission=Transmission(1.0),
            volume=Volume(1.5),
            double_sided=True,
        )
        turn = (0.0, math.sin(0.45), 0.0, math.cos(0.45))  # 52 degrees about +Y
        add_mesh(scene, quad_xy(2.4, 1.6), glass, trs(t=(0.0, 0.0, 0.2), r=turn))
        return scene

    r = renderer(gpu, env=None, default_light="off", size=(256, 32))
    camera = CameraView(
        Camera(yfov=math.radians(8.0), znear=0.1), look_at(np.array([0.0, 0.0, 3.0]), np.zeros(3))
    )

    def edges(hdr: np.ndarray, channel: int) -> np.ndarray:
        row = hdr[16, :, channel]
        return np.nonzero(np.diff((row > 0.5 * row.max()).astype(int)))[0]

    dispersed = r.render(scene_with(ior, dispersion), camera=camera, hdr=True).hdr
    found = []
    for channel, glass_ior in ((0, ior - spread), (1, ior), (2, ior + spread)):
        plain = r.render(scene_with(glass_ior, 0.0), camera=camera, hdr=True).hdr
        found.append(edges(dispersed, channel))
        assert len(found[-1]) == len(edges(plain, 1)) >= 10
        np.testing.assert_allclose(found[-1], edges(plain, 1), atol=1)
    assert np.abs(found[0] - found[2]).max() >= 2


# --- the material table -----------------------------------------------------------------------


def test_texture_slots_match_the_constants() -> None:
    """render/scene_gpu/materials.py's slot order is gpu/layouts.py's TEXTURE_* numbering."""
    for index, name in enumerate(MATERIAL_TEXTURES):
        assert CONSTANTS[f"TEXTURE_{name.upper()}"] == index
    assert len(MATERIAL_TEXTURES) == CONSTANTS["MATERIAL_TEXTURE_COUNT"]


def test_neutral_extensions_set_no_lobe() -> None:
    """An extension at its neutral values shades as the core material (no bit, so deferred
    techniques keep it in the G-buffer); any other value sets its bit."""
    neutral = Material(
        specular=Specular(),
        clearcoat=Clearcoat(),
        sheen=Sheen(),
        iridescence=Iridescence(),
        anisotropy=Anisotropy(),
        dispersion=0.3,  # dispersion without a volume: nothing
    )
    assert material_lobes(neutral) == 0
    for name, m in material_spheres():
        lobes = material_lobes(m)
        if name == "core":
            assert lobes == 0
        elif name == "dispersion":
            assert lobes & CONSTANTS["MATERIAL_LOBE_DISPERSION"]
        else:
            assert lobes & CONSTANTS[f"MATERIAL_LOBE_{name.upper()}"], name
            assert lobes & CONSTANTS["MATERIAL_LOBES_LAYERED"]


# --- Khronos sample models --------------------------------------------------------------------
SAMPLE_MODELS = (
    "ClearCoatTest",
    "ClearCoatCarPaint",
    "SheenChair",
    "SheenCloth",
    "SpecularTest",
    "IridescenceMetallicSpheres",
    "IridescenceDielectricSpheres",
    "AnisotropyBarnLamp",
    "AnisotropyStrengthTest",
    "UnlitTest",
    "DispersionTest",
)


@pytest.mark.parametrize("name", SAMPLE_MODELS)
def test_sample_model(gpu, name) -> None:
    """A Khronos sample model that uses material extensions (when ../shared/assets has it):
    loads without a warning about them, renders finite, deferred equals forward, and its
    extensions change the image (against the same model with them stripped)."""
    path = next(iter(sorted((ASSETS / "models" / name).glob("glTF-Binary/*.glb"))), None)
    if path is None:
        pytest.skip(f"{name} is not in {ASSETS / 'models'}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", AssetWarning)
        scene = load_gltf(path)
    assert not [w for w in caught if "not yet rendered" in str(w.message)]
    kw = dict(size=(96, 64), env="sky")
    forward = renderer(gpu, **kw).render(scene, hdr=True, aovs=True)
    assert np.isfinite(forward.hdr).all()
    deferred = renderer(gpu, technique="deferred", **kw).render(scene, hdr=True).hdr
    assert psnr(deferred, forward.hdr) >= 60.0
    for m in scene.materials:
        m.specular = m.clearcoat = m.sheen = m.iridescence = m.anisotropy = None
        m.unlit, m.dispersion = False, 0.0
    scene.version += 1  # the materials changed: upload again
    stripped = renderer(gpu, **kw).render(scene, hdr=True).hdr
    covered = forward.aovs["coverage"]
    assert np.abs(stripped - forward.hdr)[covered].max() > 0.02
