"""The forward pass end to end: every BRDF / diffuse mode's HDR output against the float64 twin of
the full direct-lighting sum, evaluated per pixel at the AOV position and normal; and the glTF
material rules the pass implements (double-sided back faces, mirrored nodes, alpha MASK, normal
maps). HDR goes to an rgba32float target so the comparison is not limited by float16."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.render.passes.options import BRDF_MODELS, DIFFUSE_MODELS
from froxel.render.renderer import Renderer
from froxel.scene.camera import look_at
from froxel.scene.geometry import quad_xy, uv_sphere
from froxel.scene.transforms import quaternion_matrix, translation, trs
from froxel.scene.types import (
    AlphaMode,
    Camera,
    CameraView,
    Image,
    Light,
    LightType,
    Material,
    Sampler,
    Scene,
    Texture,
    TextureRef,
)
from tests.harness import (
    add_light,
    add_mesh,
    assert_images_close,
    eroded,
    light_matrix,
    orthographic_view,
)
from tests.reference import lights as ref

pytestmark = pytest.mark.image

SIZE = (80, 64)
# 1e-3 relative per pixel; pixels darker than FLOOR of the image's peak compare absolutely.
RTOL = 1e-3
FLOOR = 1e-4


@pytest.fixture(scope="module")
def renderer(gpu) -> Renderer:
    return Renderer(
        env=None,
        background="transparent",
        size=SIZE,
        hdr_format="rgba32float",
        tonemap="none",
        default_light="off",
        # The twin sums unoccluded light: the spheres' shadows on each other are
        # tests/test_shadows.py's.
        shadows="off",
        gpu=gpu,
    )


@pytest.fixture(scope="module")
def lut(shared) -> np.ndarray:
    return read_texture(shared.device, shared.dfg_lut).astype(np.float64)


DIELECTRIC = Material(
    base_color_factor=(0.8, 0.3, 0.2, 1.0),
    metallic_factor=0.0,
    roughness_factor=0.35,
    emissive_factor=(0.05, 0.02, 0.01),
    emissive_strength=2.0,
)
METAL = Material(
    base_color_factor=(0.95, 0.7, 0.3, 1.0),
    metallic_factor=1.0,
    roughness_factor=0.6,
    emissive_factor=(0.0, 0.01, 0.03),
)
HALF_METAL = Material(
    base_color_factor=(0.3, 0.6, 0.9, 1.0), metallic_factor=0.5, roughness_factor=0.45
)


def lit_scene() -> Scene:
    """Three spheres under a directional light, a point light with range and a spot light
    without range (so froxel's cut-off applies)."""
    scene = Scene()
    for x, material in ((-0.75, DIELECTRIC), (0.0, HALF_METAL), (0.75, METAL)):
        add_mesh(scene, uv_sphere(0.35, 48, 24), material, translation((x, 0.0, 0.0)))
    add_light(
        scene,
        Light(LightType.DIRECTIONAL, color=(1.0, 0.95, 0.9), intensity=2.0),
        light_matrix((0, 0, 0), (0.4, -0.6, -0.7)),
    )
    add_light(
        scene,
        Light(LightType.POINT, color=(1.0, 0.6, 0.3), intensity=3.0, range=4.0),
        translation((1.2, 0.8, 1.2)),
    )
    add_light(
        scene,
        Light(
            LightType.SPOT,
            color=(0.3, 0.6, 1.0),
            intensity=12.0,
            inner_cone_angle=0.15,
            outer_cone_angle=0.4,
        ),
        light_matrix((-1.5, 1.2, 1.5), (1.5, -1.2, -1.5)),
    )
    return scene


CAMERA = CameraView(
    Camera(yfov=math.radians(35.0), znear=0.1), look_at(np.array([0.0, 0.3, 3.0]), np.zeros(3))
)


def twin_radiance(
    scene: Scene,
    aov: dict[str, np.ndarray],
    camera: CameraView,
    renderer: Renderer,
    lut: np.ndarray,
) -> np.ndarray:
    """The twin's shade() at every pixel, from the AOV surface (position, normal, base colour,
    metallic, roughness) and the material's emission."""
    if camera.camera.type == "orthographic":
        V = np.broadcast_to(camera.world[:3, 2], aov["position"].shape)
    else:
        V = camera.position - aov["position"]
    emissive = np.zeros(aov["position"].shape)
    # Each test scene's emission is per material; find each pixel's by its base colour.
    for m in scene.materials:
        hit = np.all(np.abs(aov["base_color"] - m.base_color_factor[:3]) < 1e-6, axis=-1)
        emissive[hit] = np.asarray(m.emissive_factor) * m.emissive_strength
    # Pixels without a surface have a zero normal: give them any unit one (they are masked).
    N = np.where(aov["coverage"][..., None], aov["normal"], [0.0, 0.0, 1.0])
    surface = ref.SurfacePoints(
        P=aov["position"],
        N=N,
        V=V,
        base_color=aov["base_color"],
        metallic=aov["metallic"],
        perceptual_roughness=aov["roughness"],
        emissive=emissive,
    )
    lights = [
        ref.PunctualLight.from_scene(lt, w, renderer.light_cutoff)
        for lt, w in scene.light_instances()
    ]
    return ref.shade(surface, lights, model=renderer.brdf, diffuse_model=renderer.diffuse, lut=lut)


def terminator_pixels(scene: Scene, aov: dict[str, np.ndarray], margin: float = 2e-3) -> np.ndarray:
    """Pixels where some light grazes the surface (|NoL| < margin): there float32 and float64
    may disagree on which side of the horizon the light is."""
    near = np.zeros(aov["coverage"].shape, bool)
    for lt, w in scene.light_instances():
        L, _ = ref.sample_light(ref.PunctualLight.from_scene(lt, w), aov["position"])
        near |= aov["coverage"] & (np.abs(np.sum(L * aov["normal"], axis=-1)) < margin)
    return near


@pytest.mark.parametrize(
    ("model", "diffuse_model"), list(itertools.product(BRDF_MODELS, DIFFUSE_MODELS))
)
def test_direct_lighting_sum(renderer, lut, artifacts, model: str, diffuse_model: str) -> None:
    renderer.brdf, renderer.diffuse = model, diffuse_model
    scene = lit_scene()
    frame = renderer.render(scene, camera=CAMERA, hdr=True, aovs=True)
    assert frame.hdr is not None
    aov = frame.aovs
    twin = twin_radiance(scene, aov, CAMERA, renderer, lut)
    mask = eroded(aov["coverage"], 1) & ~terminator_pixels(scene, aov)
    assert mask.sum() > 0.15 * mask.size
    # Each material appears, so every lobe is exercised.
    for m in (DIELECTRIC, HALF_METAL, METAL):
        assert (np.abs(aov["metallic"][mask] - m.metallic_factor) < 1e-6).sum() > 100
    assert_images_close(
        frame.hdr,
        twin,
        mask,
        rtol=RTOL,
        floor=FLOOR * float(twin[mask].max()),
        artifacts=artifacts,
        name=f"{model}-{diffuse_model}",
    )
    # Nothing is drawn outside the spheres.
    assert np.all(frame.hdr[~aov["coverage"]] == 0.0)


def quad_scene(
    material: Material, matrix: np.ndarray, lights: list[tuple[Light, np.ndarray]]
) -> Scene:
    scene = Scene()
    add_mesh(scene, quad_xy(4.0, 4.0), material, matrix)
    for light, world in lights:
        add_light(scene, light, world)
    return scene


FRONT_LIGHT = (
    Light(LightType.DIRECTIONAL, intensity=2.0),
    light_matrix((0, 0, 0), (0.3, -0.2, -1.0)),
)
BACK_LIGHT = (
    Light(LightType.DIRECTIONAL, intensity=2.0),
    light_matrix((0, 0, 0), (0.3, -0.2, 1.0)),
)


def test_double_sided_back_faces_shade_with_reversed_normals(renderer, lut, artifacts) -> None:
    """glTF 3.9.6: a double-sided material's back face is lit as if its normal were reversed;
    a single-sided one's back face is culled."""
    renderer.brdf, renderer.diffuse = "gltf-ms", "lambert"
    behind = orthographic_view((0.0, 0.0, -4.0), (0.0, 0.0, 0.0), 1.0, up=(0.0, 1.0, 0.0))
    material = Material(
        base_color_factor=(0.7, 0.7, 0.5, 1), metallic_factor=0.0, roughness_factor=0.5
    )
    double = dataclasses.replace(material, double_sided=True)
    scene = quad_scene(double, np.eye(4), [BACK_LIGHT])
    frame = renderer.render(scene, camera=behind, hdr=True, aovs=True)
    aov = frame.aovs
    assert frame.hdr is not None and aov["coverage"].all()
    np.testing.assert_allclose(
        aov["normal"], np.broadcast_to([0.0, 0.0, -1.0], aov["normal"].shape), atol=1e-6
    )
    twin = twin_radiance(scene, aov, behind, renderer, lut)
    assert twin.min() > 0.1, "the back face must be lit by the light on its side"
    assert_images_close(
        frame.hdr, twin, aov["coverage"], rtol=RTOL, floor=1e-6, artifacts=artifacts, name="back"
    )
    # The same quad single-sided: nothing is drawn from behind.
    single = renderer.render(
        quad_scene(material, np.eye(4), [BACK_LIGHT]), camera=behind, aovs=True
    )
    assert not single.aovs["coverage"].any()


def test_mirrored_node_renders_front_faces(renderer, lut, artifacts) -> None:
    """A node with negative scale flips triangle winding; froxel flips the front-face rule so
    the mirrored mesh is neither culled nor lit from inside."""
    renderer.brdf, renderer.diffuse = "gltf", "burley"
    front = orthographic_view((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), 1.0, up=(0.0, 1.0, 0.0))
    material = Material(
        base_color_factor=(0.4, 0.7, 0.5, 1), metallic_factor=0.2, roughness_factor=0.5
    )
    mirror = trs(s=(-1.0, 1.0, 1.0))
    scene = quad_scene(material, mirror, [FRONT_LIGHT])
    frame = renderer.render(scene, camera=front, hdr=True, aovs=True)
    aov = frame.aovs
    assert frame.hdr is not None and aov["coverage"].all()
    np.testing.assert_allclose(
        aov["normal"], np.broadcast_to([0.0, 0.0, 1.0], aov["normal"].shape), atol=1e-6
    )
    twin = twin_radiance(scene, aov, front, renderer, lut)
    assert_images_close(
        frame.hdr,
        twin,
        aov["coverage"],
        rtol=RTOL,
        floor=1e-6,
        artifacts=artifacts,
        name="mirror-quad",
    )
    # A mirrored sphere keeps outward normals: N = (P - centre) / r up to tessellation.
    scene = Scene()
    centre = np.array([0.1, -0.1, 0.0])
    add_mesh(scene, uv_sphere(0.8, 48, 24), material, translation(centre) @ trs(s=(-1.0, 1.0, 1.0)))
    add_light(scene, *FRONT_LIGHT)
    frame = renderer.render(scene, camera=front, hdr=True, aovs=True)
    aov = frame.aovs
    inner = eroded(aov["coverage"], 1)
    assert inner.sum() > 500
    outward = aov["position"] - centre
    outward /= np.linalg.norm(outward, axis=-1, keepdims=True)
    assert np.all(np.sum(outward[inner] * aov["normal"][inner], axis=-1) > 0.995)
    twin = twin_radiance(scene, aov, front, renderer, lut)
    mask = inner & ~terminator_pixels(scene, aov)
    assert_images_close(
        frame.hdr,
        twin,
        mask,
        rtol=RTOL,
        floor=FLOOR * float(twin[mask].max()),
        artifacts=artifacts,
        name="mirror-sphere",
    )


def test_alpha_mask_discards_below_cutoff(renderer) -> None:
    """alphaMode MASK: fragments whose alpha (factor x texture x vertex colour) is below the
    cutoff are discarded, the rest drawn opaque; OPAQUE ignores alpha."""
    renderer.brdf, renderer.diffuse = "gltf-ms", "lambert"
    texels = 8
    alpha = np.round(np.linspace(0, 255, texels)).astype(np.uint8)  # left to right in u
    pixels = np.full((1, texels, 4), 255, np.uint8)
    pixels[0, :, 3] = alpha
    nearest = Sampler(
        mag_filter="nearest",
        min_filter="nearest",
        mipmap_filter="nearest",
        use_mipmaps=False,
        wrap_s="clamp-to-edge",
        wrap_t="clamp-to-edge",
    )
    front = orthographic_view((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), 1.0, up=(0.0, 1.0, 0.0))
    for mode, cutoff in ((AlphaMode.MASK, 0.5), (AlphaMode.MASK, 0.2), (AlphaMode.OPAQUE, 0.5)):
        scene = Scene()
        scene.images.append(Image(pixels))
        scene.textures.append(Texture(0, nearest))
        material = Material(
            base_color_texture=TextureRef(0),
            alpha_mode=mode,
            alpha_cutoff=cutoff,
            metallic_factor=0.0,
        )
        add_mesh(scene, quad_xy(2.0, 2.0), material, np.eye(4))
        add_light(scene, *FRONT_LIGHT)
        frame = renderer.render(scene, camera=front, aovs=True)
        cov = frame.aovs["coverage"]
        # Which texel each pixel centre samples: quad_xy's u runs from x = -1 to x = 1; the view
        # is 80 x 64 px over half extents 1.25 x 1, so columns outside |x| < 1 show no quad.
        w, h = SIZE
        x_world = ((np.arange(w) + 0.5) / w * 2 - 1) * (w / h)
        u = (x_world + 1.0) / 2.0
        on_quad = (u > 0) & (u < 1)
        texel = np.clip(np.floor(u * texels).astype(int), 0, texels - 1)
        clear = on_quad & (np.abs(u * texels - np.round(u * texels)) > 0.05)
        keep = alpha[texel] / 255.0 >= cutoff if mode == AlphaMode.MASK else np.ones(w, bool)
        expected = np.broadcast_to(keep & on_quad, (h, w))
        assert np.array_equal(cov[:, clear], expected[:, clear]), (mode, cutoff)
        assert np.array_equal(frame.image[..., 3][:, clear] == 255, expected[:, clear])
    # The alpha of the factor alone: 0.3 < 0.5 drops the whole quad.
    scene = quad_scene(
        Material(base_color_factor=(1, 1, 1, 0.3), alpha_mode=AlphaMode.MASK),
        np.eye(4),
        [FRONT_LIGHT],
    )
    assert not renderer.render(scene, camera=front, aovs=True).aovs["coverage"].any()


@pytest.mark.parametrize(
    ("tangent_normal", "scale", "mirrored"),
    [
        ((0.5, 0.0, 0.866), 1.0, False),
        ((0.0, 0.6, 0.8), 1.0, False),
        ((-0.3, -0.4, 0.866), 0.5, False),
        ((0.5, 0.6, 0.624), 1.0, True),
    ],
)
def test_normal_map_tilts_the_shading_normal(renderer, tangent_normal, scale, mirrored) -> None:
    """glTF 3.7.2.1 / 3.9.3: a tangent-space normal (+X along +u, +Y up in the image, i.e.
    towards -v) tilts the shading normal by the mesh's tangent frame. quad_xy's frame is
    T = +X, B = +Y, N = +Z; the node rotates it by 30 degrees about Z. Mirrored (x scaled by
    -1 first) the texture is mirrored with the mesh: T becomes -X while B stays +Y, which the
    vertex stage gets by flipping the tangent's handedness."""
    renderer.brdf, renderer.diffuse = "gltf-ms", "lambert"
    n = np.asarray(tangent_normal, float)
    texel = np.round((n / np.linalg.norm(n) * 0.5 + 0.5) * 255).astype(np.uint8)
    scene = Scene()
    scene.images.append(Image(np.concatenate([texel, [255]]).reshape(1, 1, 4).astype(np.uint8)))
    scene.textures.append(Texture(0))
    material = Material(normal_texture=TextureRef(0, scale=scale), metallic_factor=0.0)
    q = (0.0, 0.0, math.sin(math.radians(15)), math.cos(math.radians(15)))
    mirror = np.diag([-1.0, 1.0, 1.0]) if mirrored else np.eye(3)
    add_mesh(scene, quad_xy(4.0, 4.0), material, trs(r=q, s=np.diag(mirror)))
    add_light(scene, *FRONT_LIGHT)
    front = orthographic_view((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), 1.0, up=(0.0, 1.0, 0.0))
    aov = renderer.render(scene, camera=front, aovs=True).aovs
    assert aov["coverage"].all()
    decoded = (texel / 255.0 * 2.0 - 1.0) * np.array([scale, scale, 1.0])
    expected = quaternion_matrix(q) @ mirror @ (decoded / np.linalg.norm(decoded))
    np.testing.assert_allclose(
        aov["normal"], np.broadcast_to(expected, aov["normal"].shape), atol=2e-6
    )


def test_non_uniform_scale_transforms_normals_by_inverse_transpose(renderer) -> None:
    """A unit sphere scaled to an ellipsoid (1.2, 0.6, 1): its normals are the inverse transpose
    of the scale applied to the sphere's, i.e. proportional to (x / 1.44, y / 0.36, z) at a
    surface point (x, y, z), not the scaled normals (which would be proportional to (x, y, z))."""
    renderer.brdf, renderer.diffuse = "gltf-ms", "lambert"
    scene = Scene()
    add_mesh(scene, uv_sphere(1.0, 96, 48), Material(), trs(s=(1.2, 0.6, 1.0)))
    add_light(scene, *FRONT_LIGHT)
    front = orthographic_view((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), 1.0, up=(0.0, 1.0, 0.0))
    aov = renderer.render(scene, camera=front, aovs=True).aovs
    inner = eroded(aov["coverage"], 2)
    assert inner.sum() > 1500
    P = aov["position"][inner]
    analytic = P / np.array([1.44, 0.36, 1.0])
    analytic /= np.linalg.norm(analytic, axis=-1, keepdims=True)
    cos = np.sum(analytic * aov["normal"][inner], axis=-1)
    # Interpolated vertex normals of a 96 x 48 tessellation stay within ~3 degrees here.
    assert cos.min() > math.cos(math.radians(3.0)), math.degrees(math.acos(cos.min()))
