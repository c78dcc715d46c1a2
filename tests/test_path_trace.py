"""The path tracer (--technique pathtrace): a white furnace converges to the environment's
radiance; direct light of a scene without occluders equals the float64 twin of the raster
shading; a Lambertian Cornell-style box with a point light agrees with Mitsuba 3 (scalar_rgb,
an independent renderer) over blocks of pixels. Small images and few samples: the tolerances
are several standard errors of the measured noise."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from froxel.render.renderer import Renderer
from froxel.scene.builtin import cornell
from froxel.scene.camera import look_at
from froxel.scene.geometry import box, plane, uv_sphere
from froxel.scene.transforms import translation, trs
from froxel.scene.types import Camera, CameraView, Material, Scene, Specular
from tests.harness import add_mesh
from tests.test_forward_render import CAMERA, lit_scene, twin_radiance

pytestmark = pytest.mark.image

LAMBERT_WHITE = Material(
    base_color_factor=(1.0, 1.0, 1.0, 1.0), metallic_factor=0.0, specular=Specular(factor=0.0)
)


def block_means(image: np.ndarray, block: int) -> np.ndarray:
    h, w = image.shape[:2]
    return (
        image[: h // block * block, : w // block * block]
        .reshape(h // block, block, w // block, block, -1)
        .mean(axis=(1, 3))
    )


def test_white_furnace(gpu) -> None:
    """Albedo-1 Lambertian blocks on a floor (interreflections between them) in a uniform
    environment of radiance 0.5: every pixel converges to 0.5, whatever the geometry."""
    scene = Scene()
    add_mesh(scene, plane(6.0, 6.0), LAMBERT_WHITE, np.eye(4))
    add_mesh(scene, box((1.0, 1.6, 1.0)), LAMBERT_WHITE, trs(t=(-0.6, 0.8, 0.0)))
    add_mesh(scene, box((0.8, 0.8, 0.8)), LAMBERT_WHITE,
             trs(t=(0.7, 0.4, 0.3), r=(0.0, 0.38, 0.0, 0.925)))  # fmt: skip
    add_mesh(scene, uv_sphere(0.35, 24, 12), LAMBERT_WHITE, translation((0.1, 0.35, 1.0)))
    camera = CameraView(Camera(yfov=math.radians(50), znear=0.05),
                        look_at(np.array([0.5, 2.2, 3.5]), np.array([0.0, 0.5, 0.0])))  # fmt: skip
    r = Renderer(size=(16, 16), technique="pathtrace", env="uniform:0.5,0.5,0.5",
                 default_light="off", spp=128, max_bounces=32, hdr_format="rgba32float",
                 gpu=gpu)  # fmt: skip
    hdr = r.render(scene, camera=camera, hdr=True).hdr
    assert hdr is not None
    assert abs(hdr.mean() - 0.5) < 0.005
    np.testing.assert_allclose(block_means(hdr, 4), 0.5, rtol=0.03)


def test_direct_light_equals_the_raster_twin(gpu, shared) -> None:
    """One scattering (max_bounces 1), no environment, lights stratified over the samples:
    the path tracer's pixel means equal the float64 twin of the raster shading averaged over
    each pixel (4 x 4 supersampled AOV surface), except where another sphere shadows a light
    (the raster has no shadows)."""
    from froxel.gpu.resources import read_texture

    scene = lit_scene()
    for m in scene.materials:  # emission would light the other spheres
        m.emissive_factor = (0.0, 0.0, 0.0)
    size, ss = (80, 64), 4
    kw = dict(env=None, background="transparent", hdr_format="rgba32float", tonemap="none",
              default_light="off", gpu=gpu)  # fmt: skip
    raster = Renderer(size=(size[0] * ss, size[1] * ss), **kw)
    aov = raster.render(scene, camera=CAMERA, aovs=True).aovs
    lut = read_texture(shared.device, shared.dfg_lut).astype(np.float64)
    twin = block_means(twin_radiance(scene, aov, CAMERA, raster, lut), ss)
    covered = block_means(aov["coverage"][..., None].astype(float), ss)[..., 0] == 1.0
    unshadowed = block_means(shadowed(scene, aov)[..., None].astype(float), ss)[..., 0] == 0.0
    pt = Renderer(size=size, technique="pathtrace", spp=192, max_bounces=1, **kw)
    hdr = pt.render(scene, camera=CAMERA, hdr=True).hdr
    assert hdr is not None
    mask = covered & unshadowed
    assert mask.sum() > 0.1 * mask.size
    err = np.abs(hdr - twin)[mask] / np.maximum(twin[mask], 0.02 * twin[mask].max())
    # What is left is the noise of 64 jittered positions per light and pixel (halving it
    # takes 4x the samples: no bias).
    assert np.median(err) < 0.006, np.quantile(err, [0.5, 0.9, 0.99])
    assert np.quantile(err, 0.99) < 0.04, np.quantile(err, [0.5, 0.9, 0.99])


def shadowed(scene: Scene, aov: dict[str, np.ndarray]) -> np.ndarray:
    """Pixels lit by a light whose shadow ray passes within a margin of another sphere (the
    scene's spheres, radius 0.35 at their node positions), in float64."""
    from tests.reference import lights as ref

    centers = [
        scene.nodes[i].matrix[:3, 3] for i, n in enumerate(scene.nodes) if n.mesh is not None
    ]
    P = aov["position"][aov["coverage"]]
    N = aov["normal"][aov["coverage"]]
    out = np.zeros(len(P), bool)
    for lt, w in scene.light_instances():
        L, _ = ref.sample_light(ref.PunctualLight.from_scene(lt, w), P)
        lit = np.sum(L * N, axis=-1) > 0.0
        far = np.inf if lt.type.value == "directional" else np.linalg.norm(w[:3, 3] - P, axis=1)
        for c in centers:
            own = np.linalg.norm(P - c, axis=1) < 0.36
            t = np.sum((c - P) * L, axis=-1)  # closest approach along the ray
            miss = np.linalg.norm(P + t[:, None] * L - c, axis=1)
            out |= lit & ~own & (t > 0) & (t < far) & (miss < 0.35 + 0.03)
    mask = np.zeros(aov["coverage"].shape, bool)
    mask[aov["coverage"]] = out
    return mask


def lambertian_cornell() -> Scene:
    """builtin:cornell with F0 = F90 = 0 (metallic 0, KHR_materials_specular factor 0), no
    emissive panel, and a point light without range (inverse square, as Mitsuba's)."""
    scene = cornell()
    for m in scene.materials:
        m.metallic_factor = 0.0
        m.specular = Specular(factor=0.0)
        m.emissive_factor = (0.0, 0.0, 0.0)
    scene.lights[0] = dataclasses.replace(scene.lights[0], range=None)
    return scene


def mitsuba_render(scene: Scene, camera: CameraView, size: int, spp: int, max_depth: int,
                   tmp_path) -> np.ndarray:  # fmt: skip
    mi = pytest.importorskip("mitsuba")
    trimesh = pytest.importorskip("trimesh")
    mi.set_variant("scalar_rgb")
    d: dict = {"type": "scene", "integrator": {"type": "path", "max_depth": max_depth}}
    for i, inst in enumerate(scene.mesh_instances()):
        mesh = scene.meshes[scene.nodes[inst.node].mesh]  # type: ignore[index]
        for j, prim in enumerate(mesh.primitives):
            p = prim.positions.astype(np.float64) @ inst.world[:3, :3].T + inst.world[:3, 3]
            path = tmp_path / f"mesh{i}_{j}.ply"
            trimesh.Trimesh(p, prim.indices.reshape(-1, 3), process=False).export(path)
            rgb = list(scene.materials[prim.material].base_color_factor[:3])  # type: ignore[index]
            d[f"mesh{i}_{j}"] = {
                "type": "ply",
                "filename": str(path),
                "face_normals": True,
                "bsdf": {"type": "twosided",
                         "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": rgb}}},
            }  # fmt: skip
    for k, (light, world) in enumerate(scene.light_instances()):
        d[f"light{k}"] = {
            "type": "point",
            "position": [float(v) for v in world[:3, 3]],
            "intensity": {"type": "rgb", "value": [light.intensity * c for c in light.color]},
        }
    eye = camera.world[:3, 3]
    forward = -camera.world[:3, 2]
    up = camera.world[:3, 1]
    d["sensor"] = {
        "type": "perspective",
        "fov_axis": "y",
        "fov": math.degrees(camera.camera.yfov),
        "to_world": mi.ScalarTransform4f().look_at(
            origin=list(eye), target=list(eye + forward), up=list(up)
        ),
        "sampler": {"type": "independent", "sample_count": spp},
        "film": {"type": "hdrfilm", "width": size, "height": size, "rfilter": {"type": "box"},
                 "pixel_format": "rgb"},
    }  # fmt: skip
    return np.asarray(mi.render(mi.load_dict(d)), np.float64)


def test_cornell_box_agrees_with_mitsuba(gpu, tmp_path) -> None:
    scene = lambertian_cornell()
    camera = scene.camera_views()[0]
    size, bounces = 32, 4
    ours = Renderer(size=(size, size), technique="pathtrace", env=None, spp=128,
                    max_bounces=bounces, light_cutoff=1e-9, hdr_format="rgba32float",
                    gpu=gpu).render(scene, camera=camera, hdr=True).hdr  # fmt: skip
    assert ours is not None
    # Mitsuba's max_depth counts the camera ray's vertex: depth 2 is direct light only.
    theirs = mitsuba_render(scene, camera, size, 512, bounces + 1, tmp_path)
    a, b = block_means(ours, 8), block_means(theirs, 8)
    # The walls' colours show that the images are not mirrored.
    assert a[..., 0][1:3, 0].mean() > 2 * a[..., 1][1:3, 0].mean()  # red on the left
    np.testing.assert_allclose(a.mean(axis=(0, 1)), b.mean(axis=(0, 1)), rtol=0.02)
    np.testing.assert_allclose(a, b, rtol=0.06, atol=0.01 * float(b.max()))


def test_accumulation_restarts_when_the_camera_or_the_lights_change(gpu) -> None:
    """The viewer's progressive frames: samples add up while nothing changes; a moved camera
    or a changed light starts the sum over."""
    scene = lambertian_cornell()
    camera = scene.camera_views()[0]
    r = Renderer(size=(8, 8), technique="pathtrace", env=None, gpu=gpu)
    for _ in range(3):
        r.draw(scene, camera=camera)
    path = r.graph().passes["path_trace"]
    assert path.accumulated == 3  # type: ignore[attr-defined]
    moved = CameraView(camera.camera, camera.world @ translation((0.0, 0.05, 0.0)))
    r.draw(scene, camera=moved)
    assert path.accumulated == 1  # type: ignore[attr-defined]
    r.draw(scene, camera=moved, samples=4)
    assert path.accumulated == 5  # type: ignore[attr-defined]
    scene.lights[0] = dataclasses.replace(scene.lights[0], intensity=5.0)
    r.draw(scene, camera=moved)
    assert path.accumulated == 1  # type: ignore[attr-defined]
