"""The Khronos sample models in the shared asset folder: both encodings load, agree, and the
helmet renders without NaN."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import froxel
from froxel.scene.gltf import load_gltf

# As tests/conftest.py's ASSETS: the shared folder next to the repository.
ASSETS = Path(__file__).resolve().parents[2] / "shared" / "assets"
MODELS = ASSETS / "models"

pytestmark = pytest.mark.skipif(
    not ASSETS.is_dir(), reason=f"the shared sample assets are not present at {ASSETS}"
)

# Counts read off the files (DamagedHelmet: 46,356 indices = 15,452 triangles).
EXPECTED = {
    "Box": {"meshes": 1, "vertices": 24, "triangles": 12, "materials": 1, "textures": 0},
    "DamagedHelmet": {
        "meshes": 1,
        "vertices": 14556,
        "triangles": 15452,
        "materials": 1,
        "textures": 5,
    },
    "TextureCoordinateTest": {
        "meshes": 5,
        "vertices": 20,
        "triangles": 10,
        "materials": 5,
        "textures": 1,
    },
}
VARIANTS = {"glTF": ".gltf", "glTF-Binary": ".glb"}


def sample(name: str, variant: str) -> Path:
    return MODELS / name / variant / f"{name}{VARIANTS[variant]}"


def counts(scene: froxel.Scene) -> dict[str, int]:
    prims = [p for m in scene.meshes for p in m.primitives]
    return {
        "meshes": len(scene.meshes),
        "vertices": sum(p.vertex_count for p in prims),
        "triangles": sum(p.triangle_count for p in prims),
        "materials": len(scene.materials),
        "textures": len(scene.textures),
    }


@pytest.mark.parametrize("variant", sorted(VARIANTS))
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_sample_model_loads_with_expected_counts(name, variant):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # valid files need no repair
        scene = load_gltf(sample(name, variant))
    assert counts(scene) == EXPECTED[name]
    for image in scene.images:
        assert image.pixels.dtype == np.uint8 and image.pixels.shape[2] == 4


def test_damaged_helmet_material_and_tangents():
    scene = load_gltf(sample("DamagedHelmet", "glTF-Binary"))
    m = scene.materials[0]
    refs = [
        m.base_color_texture,
        m.metallic_roughness_texture,
        m.normal_texture,
        m.occlusion_texture,
        m.emissive_texture,
    ]
    assert all(r is not None for r in refs)
    assert len({r.texture for r in refs}) == 5
    assert [img.pixels.shape for img in scene.images] == [(2048, 2048, 4)] * 5
    prim = scene.meshes[0].primitives[0]
    t, n = prim.tangents.astype(np.float64), prim.normals.astype(np.float64)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-3)
    assert np.all(np.isfinite(t)) and set(np.unique(t[:, 3])) <= {-1.0, 1.0}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_gltf_and_glb_encodings_agree(name):
    a, b = (load_gltf(sample(name, v)) for v in sorted(VARIANTS))
    for ma, mb in zip(a.meshes, b.meshes, strict=True):
        for pa, pb in zip(ma.primitives, mb.primitives, strict=True):
            np.testing.assert_array_equal(pa.positions, pb.positions)
            np.testing.assert_array_equal(pa.indices, pb.indices)
            np.testing.assert_array_equal(pa.normals, pb.normals)
    for ia, ib in zip(a.images, b.images, strict=True):
        np.testing.assert_array_equal(ia.pixels, ib.pixels)
    for na, nb in zip(a.nodes, b.nodes, strict=True):
        np.testing.assert_array_equal(na.matrix, nb.matrix)


@pytest.mark.gpu
def test_damaged_helmet_renders_without_nan(gpu):
    scene = load_gltf(sample("DamagedHelmet", "glTF-Binary"))
    # The file's trilinear samplers get 16x anisotropic filtering (render/shared.py), which
    # lavapipe emulates about 150x slower than trilinear: that made this 64x64 frame take
    # ~3 minutes. Mipmap-nearest filtering keeps the test fast and changes no value checked.
    for texture in scene.textures:
        texture.sampler.mipmap_filter = "nearest"
    frame = froxel.Renderer(size=(64, 64)).render(scene, hdr=True, aovs=True)
    assert np.all(np.isfinite(frame.hdr))
    covered = frame.aovs["coverage"]
    assert covered.mean() > 0.1  # auto framing puts the helmet in the middle of the image
    for name in ("position", "normal", "base_color", "metallic", "roughness", "occlusion"):
        assert np.all(np.isfinite(frame.aovs[name][covered])), name
    assert frame.hdr[covered].max() > 0.0
