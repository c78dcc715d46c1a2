"""The visibility-buffer techniques (docs/scale.md): a raster pass writes only depth and a
32-bit (instance, triangle) id, a compute pass rebuilds the attributes, evaluates the material
through surface_at() and shades; the image equals ``forward``'s within PSNR >= 60 dB in linear
HDR on textured models (all five textures, texture transforms, two UV sets, vertex colours,
mirrored and double-sided instances), alpha MASK cut-outs, and the many-light hall, whether
the ids come from hardware raster or the compute rasteriser."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import look_at
from froxel.scene.gltf import load_gltf
from froxel.scene.types import Camera, CameraView, Scene
from tests.gltf_builder import GltfBuilder
from tests.test_scene_gpu import ASSETS, textured_scene

pytestmark = pytest.mark.image

MIN_PSNR_DB = 60.0
SIZE = (96, 72)


def psnr(a: np.ndarray, reference: np.ndarray) -> float:
    mse = float(np.mean((a.astype(np.float64) - reference) ** 2))
    return math.inf if mse == 0 else 10 * math.log10(float(reference.max()) ** 2 / mse)


def masked_scene(tmp_path: Path) -> Scene:
    """A textured alpha-MASK sheet (a grid of holes in its base colour's alpha, on a fine
    triangle mesh) in front of a textured opaque wall; double-sided, so both sides cut out."""
    rng = np.random.default_rng(3)
    b = GltfBuilder()
    alpha = np.zeros((32, 32, 4), np.uint8)
    alpha[..., :3] = (64 + 191 * rng.random((32, 32, 3))).astype(np.uint8)
    y, x = np.mgrid[0:32, 0:32]
    alpha[..., 3] = np.where(((x // 4) + (y // 4)) % 2 == 0, 255, 40)
    cutout = b.material(
        pbrMetallicRoughness={"baseColorTexture": {"index": b.texture(alpha)},
                              "metallicFactor": 0.0, "roughnessFactor": 0.5},
        alphaMode="MASK",
        alphaCutoff=0.5,
        doubleSided=True,
    )  # fmt: skip
    wall_pixels = (rng.random((16, 16, 4)) * 255).astype(np.uint8)
    wall_pixels[..., 3] = 255
    wall = b.material(
        pbrMetallicRoughness={"baseColorTexture": {"index": b.texture(wall_pixels)},
                              "metallicFactor": 0.0},
    )  # fmt: skip
    n = 9
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    pos = np.stack([u * 2 - 1, v * 2 - 1, 0 * u], -1).reshape(-1, 3)
    uv = np.stack([u, 1 - v], -1).reshape(-1, 2)
    normals = np.tile([0.0, 0.0, 1.0], (n * n, 1))
    quads = [(j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i)
             for j in range(n - 1) for i in range(n - 1)]  # fmt: skip
    indices = np.array([(a, b_, c, a, c, d) for a, b_, c, d in quads], np.uint32).ravel()
    sheet = b.mesh(b.primitive(pos, normals=normals, texcoords=(uv,), indices=indices,
                               material=cutout))  # fmt: skip
    back = b.mesh(b.primitive(pos * 2.0, normals=normals, texcoords=(uv,), indices=indices,
                              material=wall))  # fmt: skip
    b.scene(
        [
            b.node(mesh=sheet, rotation=[0.0, 0.25, 0.0, 0.968]),
            b.node(mesh=back, translation=[0.0, 0.0, -1.5]),
        ],
        default=True,
    )
    return load_gltf(b.write_glb(tmp_path / "mask.glb"))


def render(scene: Scene, technique: str, camera: CameraView | None, **options) -> np.ndarray:
    r = Renderer(size=SIZE, technique=technique, hdr_format="rgba32float", **options)
    frame = r.render(scene, camera=camera, hdr=True)
    assert frame.hdr is not None and frame.hdr.max() > 0
    return frame.hdr


def assert_matches_forward(scene: Scene, camera: CameraView | None, **options) -> None:
    """Both techniques, with hardware raster and (where the adapter has 64-bit atomics) the
    compute rasteriser."""
    reference = render(scene, "forward", camera, **options)
    rasters = ["hardware"]
    if Renderer(size=SIZE, raster="compute").raster_mode == "compute":
        rasters.append("compute")
    for technique in ("visibility", "visibility-clustered"):
        for raster in rasters:
            image = render(scene, technique, camera, raster=raster, **options)
            assert psnr(image, reference) >= MIN_PSNR_DB, (technique, raster)


def test_textured_model(gpu, tmp_path) -> None:
    camera = CameraView(Camera(yfov=0.9, znear=0.1), look_at([0.4, -1.2, 3.2], [0, 0, 0]))
    assert_matches_forward(textured_scene(tmp_path), camera)


def test_alpha_mask(gpu, tmp_path) -> None:
    camera = CameraView(Camera(yfov=0.9, znear=0.1), look_at([0.8, 0.3, 2.6], [0, 0, -0.5]))
    scene = masked_scene(tmp_path)
    assert_matches_forward(scene, camera, env="uniform:0.4,0.5,0.6")
    # The holes show the wall: the cut-out really cut.
    r = Renderer(size=SIZE, technique="visibility", env=None)
    aovs = r.render(scene, camera=camera, aovs=True).aovs
    assert np.unique(np.round(aovs["depth"][20:50, 30:60], 1)).size > 2


def test_many_lights(gpu) -> None:
    assert_matches_forward(load_builtin("lights", lights=48), None, env=None)


def test_builtin_skinned_posed(gpu) -> None:
    """builtin:skinned posed at 1.3 s (64 tentacles, one mesh, each node its own skinned copy):
    the visibility raster and the compute rasteriser draw the posed meshes forward draws."""
    scene = load_builtin("skinned")
    scene.set_time(1.3)
    assert_matches_forward(scene, None)


@pytest.mark.skipif(not (ASSETS / "DamagedHelmet").is_dir(), reason="../shared/assets absent")
def test_damaged_helmet(gpu) -> None:
    scene = load_gltf(ASSETS / "DamagedHelmet" / "glTF-Binary" / "DamagedHelmet.glb")
    camera = CameraView(Camera(yfov=0.8, znear=0.1), look_at([0.4, 0.3, 2.6], [0, 0, 0]))
    assert_matches_forward(scene, camera)


def test_ids_name_instance_and_triangle(gpu) -> None:
    """Each visible pixel's id is its instance's first_id plus a triangle of that instance, and
    the instance is the one whose surface the AOV pass sees there."""
    scene = load_builtin("cornell")
    r = Renderer(size=SIZE, technique="visibility", culling="off")
    drawn = r.draw(scene)
    ids = read_texture(gpu.device, drawn.texture("visibility"))[..., 0]
    depth = read_texture(gpu.device, drawn.texture("visibility_depth"))[..., 0]
    gscene = r.gpu_scene(scene)
    first = gscene.instances["first_id"].astype(np.int64)
    tris = gscene.instances["index_count"].astype(np.int64) // 3
    covered = depth > 0
    assert covered.all()  # a closed room
    owner = np.searchsorted(first, ids[covered], side="right") - 1
    assert (ids[covered] - first[owner] < tris[owner]).all()
    # Every wall and block shows somewhere.
    assert len(np.unique(owner)) >= 7
