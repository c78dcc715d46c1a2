"""Generated glTF files rendered end to end, checked through the surface AOVs (linear values)
against what the file says: texture and factor colours, normal-mapped normals, and the texel a
KHR_texture_transform offset selects."""

from __future__ import annotations

import numpy as np
import pytest

import froxel
from froxel.app.aov import AOV_FILES, ID_FILES
from froxel.app.cli import main
from froxel.scene.gltf import load_gltf
from tests.gltf_builder import QUAD_INDICES, QUAD_NORMALS, QUAD_POSITIONS, QUAD_UVS, GltfBuilder

pytestmark = pytest.mark.gpu
SIZE = 64
CENTRE = (slice(24, 40), slice(24, 40))  # pixels well inside the quad


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 decoding, as rgba8unorm-srgb sampling applies it."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


@pytest.fixture(scope="module")
def renderer(gpu):
    return froxel.Renderer(size=(SIZE, SIZE))


def quad_file(tmp_path, material: dict, textures: dict[str, np.ndarray], sampler=None):
    """A 2x2 quad facing a glTF camera 3 units away; it covers the image's middle 79 %."""
    b = GltfBuilder()
    b.use_extension("KHR_texture_transform")
    refs = {name: b.texture(pixels, sampler=sampler) for name, pixels in textures.items()}
    fields = {k: v(refs) if callable(v) else v for k, v in material.items()}
    prim = b.primitive(
        QUAD_POSITIONS,
        normals=QUAD_NORMALS,
        texcoords=(QUAD_UVS,),
        indices=QUAD_INDICES,
        material=b.material(**fields),
    )
    cam = b.camera(type="perspective", perspective={"yfov": 0.8, "znear": 0.1, "zfar": 10})
    b.scene([b.node(mesh=b.mesh(prim)), b.node(camera=cam, translation=[0, 0, 3])])
    return b.write_gltf(tmp_path / "quad.gltf")


def test_base_color_aov_is_texture_times_factor_in_linear(tmp_path, renderer):
    texel = np.array([200, 100, 50, 255], np.uint8)
    factor = [0.5, 1.0, 0.25, 1.0]
    path = quad_file(
        tmp_path,
        {
            "pbrMetallicRoughness": lambda r: {
                "baseColorFactor": factor,
                "baseColorTexture": {"index": r["base"]},
                "metallicFactor": 0.0,
                "roughnessFactor": 0.7,
            }
        },
        {"base": np.tile(texel, (4, 4, 1))},
    )
    frame = renderer.render(load_gltf(path), aovs=True)
    expected = srgb_to_linear(texel[:3] / 255.0) * factor[:3]
    base = frame.aovs["base_color"][CENTRE]
    np.testing.assert_allclose(base, np.broadcast_to(expected, base.shape), atol=4e-3)
    np.testing.assert_allclose(frame.aovs["roughness"][CENTRE], 0.7, atol=2e-3)
    np.testing.assert_allclose(frame.aovs["metallic"][CENTRE], 0.0, atol=1e-3)
    assert frame.aovs["coverage"][CENTRE].all() and not frame.aovs["coverage"][0, 0]


def test_normal_map_uses_generated_tangent_frame(tmp_path, renderer):
    """The file has no TANGENT: tangents are generated; a texel tilted along +x of the
    texture must tilt the normal towards +u (world +x) and one along +y towards decreasing v,
    which is up the image and world +y on this quad."""
    tilt_u = np.array([0.6, 0.0, 0.8])
    tilt_v = np.array([0.0, 0.6, 0.8])
    pixels = np.zeros((4, 4, 4), np.uint8)
    pixels[:, :2, :3] = np.round((tilt_u * 0.5 + 0.5) * 255)  # left half of the texture
    pixels[:, 2:, :3] = np.round((tilt_v * 0.5 + 0.5) * 255)  # right half
    pixels[..., 3] = 255
    nearest = {"magFilter": 9728, "minFilter": 9728}
    path = quad_file(
        tmp_path, {"normalTexture": lambda r: {"index": r["n"]}}, {"n": pixels}, nearest
    )
    normal = renderer.render(load_gltf(path), aovs=True).aovs["normal"]
    decoded_u = np.round((tilt_u * 0.5 + 0.5) * 255) / 255 * 2 - 1
    decoded_v = np.round((tilt_v * 0.5 + 0.5) * 255) / 255 * 2 - 1
    left, right = normal[26:38, 16:24], normal[26:38, 40:48]
    for got, want in ((left, decoded_u), (right, decoded_v)):
        want = want / np.linalg.norm(want)
        np.testing.assert_allclose(got, np.broadcast_to(want, got.shape), atol=1e-2)


def test_flat_quad_normal_faces_the_camera(tmp_path, renderer):
    path = quad_file(tmp_path, {}, {})
    normal = renderer.render(load_gltf(path), aovs=True).aovs["normal"][CENTRE]
    np.testing.assert_allclose(normal, np.broadcast_to([0, 0, 1], normal.shape), atol=1e-3)


@pytest.mark.parametrize(
    ("offset", "left", "right"), [(None, "red", "green"), (0.5, "green", "red")]
)
def test_texture_transform_offset_selects_the_other_texel(tmp_path, renderer, offset, left, right):
    colours = {"red": [255, 0, 0, 255], "green": [0, 255, 0, 255]}
    pixels = np.array([[colours["red"], colours["green"]]], np.uint8)  # 2 x 1: red | green
    ref: dict = {}
    if offset is not None:
        ref["extensions"] = {"KHR_texture_transform": {"offset": [offset, 0.0]}}
    path = quad_file(
        tmp_path,
        {"pbrMetallicRoughness": lambda r: {"baseColorTexture": {"index": r["t"], **ref}}},
        {"t": pixels},
        {"magFilter": 9728, "minFilter": 9728, "wrapS": 10497},
    )
    base = renderer.render(load_gltf(path), aovs=True).aovs["base_color"]
    for name, patch in ((left, base[28:36, 14:22]), (right, base[28:36, 42:50])):
        want = srgb_to_linear(np.array(colours[name][:3]) / 255.0)
        np.testing.assert_allclose(patch, np.broadcast_to(want, patch.shape), atol=2e-3)


def test_cli_render_writes_every_aov(tmp_path, gpu):
    path = quad_file(tmp_path, {}, {})
    out, aov_dir = tmp_path / "out.png", tmp_path / "aovs"
    code = main(["render", str(path), "-o", str(out), "--size", "24x16", "--aov-dir", str(aov_dir)])
    assert code == 0 and out.is_file()
    from PIL import Image

    assert Image.open(out).size == (24, 16)
    channels = {"position": 3, "normal": 3, "normal_camera": 3, "base_color": 3, "uv": 2}
    channels["velocity"] = 2
    for name in AOV_FILES:
        values = np.load(aov_dir / f"{name}.npy")
        shape = (16, 24, channels[name]) if name in channels else (16, 24)
        assert values.shape == shape, name
        assert values.dtype == np.float32
        preview = np.asarray(Image.open(aov_dir / f"{name}.png"))
        assert preview.shape[:2] == (16, 24), name
    for name in ID_FILES:
        ids = np.load(aov_dir / f"{name}.npy")
        assert ids.dtype == np.uint32 and ids.shape == (16, 24), name
        assert np.asarray(Image.open(aov_dir / f"{name}.png")).shape[:2] == (16, 24)
    # The quad covers the middle: instance 1 there, background 0 in the corners.
    ids = np.load(aov_dir / "instance_id.npy")
    assert ids[8, 12] == 1
