"""KHR_materials_* extensions and KHR_materials_variants: what the loader reads into
froxel.scene.types.Material (values written here, defaults from the extension specifications),
how it clamps and rejects, and variant switching from the API."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from froxel.errors import AssetError, AssetWarning
from froxel.scene import gltf_materials
from froxel.scene.gltf import load_gltf
from froxel.scene.types import Material
from tests.gltf_builder import GltfBuilder, quad_scene

PIXELS = np.full((2, 2, 4), 200, np.uint8)


def _textured(tmp_path, extensions: dict) -> tuple[Material, int]:
    b = quad_scene({"extensions": extensions})
    b.texture(PIXELS)
    for name in extensions:
        b.use_extension(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AssetWarning)
        scene = load_gltf(b.write_gltf(tmp_path / "m.gltf"))
    return scene.materials[0], len(scene.textures)


def test_defaults_of_every_extension(tmp_path):
    names = (
        "KHR_materials_specular",
        "KHR_materials_clearcoat",
        "KHR_materials_sheen",
        "KHR_materials_iridescence",
        "KHR_materials_anisotropy",
        "KHR_materials_transmission",
        "KHR_materials_volume",
        "KHR_materials_ior",
        "KHR_materials_dispersion",
        "KHR_materials_unlit",
    )
    m, _ = _textured(tmp_path, {n: {} for n in names})
    assert m.ior == 1.5 and m.unlit and m.dispersion == 0.0
    assert m.specular is not None and (m.specular.factor, m.specular.color_factor) == (
        1.0,
        (1, 1, 1),
    )
    assert m.clearcoat is not None and (m.clearcoat.factor, m.clearcoat.roughness_factor) == (0, 0)
    assert m.sheen is not None and m.sheen.color_factor == (0, 0, 0)
    assert m.iridescence is not None
    i = m.iridescence
    assert (i.factor, i.ior, i.thickness_minimum, i.thickness_maximum) == (0, 1.3, 100, 400)
    assert m.anisotropy is not None and (m.anisotropy.strength, m.anisotropy.rotation) == (0, 0)
    assert m.transmission is not None and m.transmission.factor == 0
    assert m.volume is not None and m.volume.attenuation_distance == math.inf
    assert m.volume.attenuation_color == (1, 1, 1) and m.volume.thickness_factor == 0


def test_values_and_textures_with_transforms(tmp_path):
    ref = {"index": 0, "texCoord": 1}
    transformed = {
        "index": 0,
        "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.0], "scale": [2.0, 2.0]}},
    }
    ext = {
        "KHR_materials_specular": {
            "specularFactor": 0.3,
            "specularTexture": ref,
            "specularColorFactor": [2.0, 0.5, 0.25],
            "specularColorTexture": transformed,
        },
        "KHR_materials_clearcoat": {
            "clearcoatFactor": 0.8,
            "clearcoatTexture": ref,
            "clearcoatRoughnessFactor": 0.2,
            "clearcoatRoughnessTexture": ref,
            "clearcoatNormalTexture": {"index": 0, "scale": 0.5},
        },
        "KHR_materials_sheen": {
            "sheenColorFactor": [0.9, 0.1, 0.2],
            "sheenColorTexture": ref,
            "sheenRoughnessFactor": 0.7,
            "sheenRoughnessTexture": ref,
        },
        "KHR_materials_iridescence": {
            "iridescenceFactor": 1.0,
            "iridescenceTexture": ref,
            "iridescenceIor": 1.8,
            "iridescenceThicknessMinimum": 200,
            "iridescenceThicknessMaximum": 800,
            "iridescenceThicknessTexture": ref,
        },
        "KHR_materials_anisotropy": {
            "anisotropyStrength": 0.6,
            "anisotropyRotation": 1.25,
            "anisotropyTexture": ref,
        },
        "KHR_materials_ior": {"ior": 2.4},
        "KHR_materials_dispersion": {"dispersion": 0.5},
        "KHR_materials_transmission": {"transmissionFactor": 0.9, "transmissionTexture": ref},
        "KHR_materials_volume": {
            "thicknessFactor": 0.01,
            "thicknessTexture": ref,
            "attenuationDistance": 0.3,
            "attenuationColor": [0.5, 0.6, 0.7],
        },
    }
    m, textures = _textured(tmp_path, ext)
    assert textures == 1  # every reference shares texture 0
    assert m.specular is not None and m.specular.factor == 0.3
    assert m.specular.color_factor == (2.0, 0.5, 0.25)  # specular colour may exceed 1
    assert m.specular.texture is not None and m.specular.texture.texcoord == 1
    assert m.specular.color_texture is not None
    np.testing.assert_allclose(
        m.specular.color_texture.transform, [[2, 0, 0.5], [0, 2, 0], [0, 0, 1]]
    )
    assert m.clearcoat is not None and (m.clearcoat.factor, m.clearcoat.roughness_factor) == (
        0.8,
        0.2,
    )
    assert m.clearcoat.normal_texture is not None and m.clearcoat.normal_texture.scale == 0.5
    assert m.sheen is not None and m.sheen.color_factor == (0.9, 0.1, 0.2)
    assert m.sheen.roughness_factor == 0.7 and m.sheen.roughness_texture is not None
    i = m.iridescence
    assert i is not None and (i.factor, i.ior, i.thickness_minimum, i.thickness_maximum) == (
        1.0,
        1.8,
        200,
        800,
    )
    assert i.thickness_texture is not None and i.texture is not None
    assert m.anisotropy is not None and (m.anisotropy.strength, m.anisotropy.rotation) == (
        0.6,
        1.25,
    )
    assert m.ior == 2.4 and m.dispersion == 0.5
    assert m.transmission is not None and m.transmission.factor == 0.9
    v = m.volume
    assert v is not None and (v.thickness_factor, v.attenuation_distance) == (0.01, 0.3)
    assert v.attenuation_color == (0.5, 0.6, 0.7) and v.thickness_texture is not None


def test_ior_zero_is_allowed(tmp_path):
    m, _ = _textured(tmp_path, {"KHR_materials_ior": {"ior": 0}})
    assert m.ior == 0.0


@pytest.mark.parametrize(
    ("ext", "pattern"),
    [
        (
            {"KHR_materials_ior": {"ior": 0.5}},
            r"materials/0/extensions/KHR_materials_ior/ior: .*below 1",
        ),
        ({"KHR_materials_ior": {"ior": "1.5"}}, "expected a number"),
        ({"KHR_materials_iridescence": {"iridescenceIor": 0.9}}, "iridescenceIor"),
        ({"KHR_materials_iridescence": {"iridescenceThicknessMinimum": -1}}, "Minimum"),
        ({"KHR_materials_volume": {"attenuationDistance": 0}}, "attenuationDistance"),
        ({"KHR_materials_volume": {"thicknessFactor": -1}}, "thicknessFactor"),
        ({"KHR_materials_dispersion": {"dispersion": -0.1}}, "dispersion"),
        ({"KHR_materials_sheen": {"sheenColorTexture": {"index": 5}}}, "textures index 5"),
        ({"KHR_materials_clearcoat": {"clearcoatFactor": None}}, "null"),
        ({"KHR_materials_anisotropy": {"anisotropyRotation": 1e39}}, "float32"),
        ({"KHR_materials_specular": {"specularColorFactor": [1, 1]}}, "expected 3 numbers"),
        ({"KHR_materials_sheen": []}, "expected an object"),
    ],
)
def test_bad_values_are_one_line_errors(tmp_path, ext, pattern):
    with pytest.raises(AssetError, match=pattern) as info:
        _textured(tmp_path, ext)
    assert "\n" not in str(info.value)


def test_out_of_range_factors_are_clamped_with_warnings(tmp_path):
    b = quad_scene(
        {
            "extensions": {
                "KHR_materials_clearcoat": {"clearcoatFactor": 1.5},
                "KHR_materials_sheen": {"sheenColorFactor": [2, -1, 0.5]},
                "KHR_materials_specular": {"specularColorFactor": [-1, 3, 1]},
                "KHR_materials_anisotropy": {"anisotropyStrength": 2},
            }
        }
    )
    with pytest.warns(AssetWarning) as record:
        m = load_gltf(b.write_gltf(tmp_path / "m.gltf")).materials[0]
    assert m.clearcoat is not None and m.clearcoat.factor == 1.0
    assert m.sheen is not None and m.sheen.color_factor == (1.0, 0.0, 0.5)
    assert m.specular is not None and m.specular.color_factor == (0.0, 3.0, 1.0)
    assert m.anisotropy is not None and m.anisotropy.strength == 1.0
    text = " ".join(str(r.message) for r in record)
    assert "KHR_materials_clearcoat/clearcoatFactor" in text
    assert "KHR_materials_sheen/sheenColorFactor" in text


def test_unrendered_extensions_warn_once_each(tmp_path, monkeypatch):
    """An extension read but not (yet) rendered warns once per file: sheen, pretended
    unrendered (every extension froxel reads is rendered today)."""
    monkeypatch.setattr(
        gltf_materials,
        "RENDERED_MATERIAL_EXTENSIONS",
        gltf_materials.RENDERED_MATERIAL_EXTENSIONS - {"KHR_materials_sheen"},
    )
    b = quad_scene({"extensions": {"KHR_materials_sheen": {}}})
    b.doc["materials"].append({"extensions": {"KHR_materials_sheen": {}}})
    b.use_extension("KHR_materials_sheen", required=True)
    with pytest.warns(AssetWarning) as record:
        load_gltf(b.write_gltf(tmp_path / "m.gltf"))
    messages = [str(r.message) for r in record if "KHR_materials_sheen" in str(r.message)]
    assert len(messages) == 1 and "not yet rendered" in messages[0]


def test_every_read_material_extension_is_rendered(tmp_path):
    """Each KHR_materials_* extension the loader reads loads without a warning."""
    assert gltf_materials.MATERIAL_EXTENSIONS == gltf_materials.RENDERED_MATERIAL_EXTENSIONS
    b = quad_scene(
        {
            "extensions": {
                "KHR_materials_transmission": {"transmissionFactor": 1.0},
                "KHR_materials_volume": {"thicknessFactor": 0.5},
                "KHR_materials_ior": {"ior": 1.33},
                "KHR_materials_specular": {"specularFactor": 0.5},
                "KHR_materials_clearcoat": {"clearcoatFactor": 1.0},
                "KHR_materials_sheen": {"sheenColorFactor": [1.0, 1.0, 1.0]},
                "KHR_materials_iridescence": {"iridescenceFactor": 1.0},
                "KHR_materials_anisotropy": {"anisotropyStrength": 0.5},
                "KHR_materials_dispersion": {"dispersion": 0.1},
            }
        }
    )
    for name in b.doc["materials"][0]["extensions"]:
        b.use_extension(name, required=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error", AssetWarning)
        m = load_gltf(b.write_gltf(tmp_path / "m.gltf")).materials[0]
    assert m.ior == 1.33 and m.transmission is not None and m.volume is not None
    assert m.clearcoat is not None and m.sheen is not None and m.anisotropy is not None


# --- variants ---------------------------------------------------------------------------------
def _variants_builder() -> GltfBuilder:
    b = quad_scene({"name": "default"})
    for name in ("red", "blue"):
        b.material(name=name)
    b.doc["extensions"] = {
        "KHR_materials_variants": {
            "variants": [{"name": "Red"}, {"name": "Blue"}, {"name": "Plain"}]
        }
    }
    b.use_extension("KHR_materials_variants")
    prim = b.doc["meshes"][0]["primitives"][0]
    prim["extensions"] = {
        "KHR_materials_variants": {
            "mappings": [{"material": 1, "variants": [0]}, {"material": 2, "variants": [1]}]
        }
    }
    return b


def test_variants_switch_from_the_api(tmp_path):
    scene = load_gltf(_variants_builder().write_gltf(tmp_path / "v.gltf"))
    assert scene.variants == ["Red", "Blue", "Plain"]
    prim = scene.meshes[0].primitives[0]
    assert prim.variant_materials == {0: 1, 1: 2} and prim.material == 0
    version = scene.version
    scene.select_variant("Blue")
    assert prim.material == 2 and scene.active_variant == "Blue"
    assert scene.version > version  # the GPU upload is redone with the new materials
    scene.select_variant("Plain")  # unmapped for this primitive: its default material
    assert prim.material == 0
    scene.select_variant("Red")
    scene.select_variant(None)
    assert prim.material == 0 and scene.active_variant is None
    with pytest.raises(ValueError, match=r"'Green'.*'Red', 'Blue', 'Plain'"):
        scene.select_variant("Green")


@pytest.mark.parametrize(
    ("edit", "pattern"),
    [
        (lambda m, d: m.append({"material": 0, "variants": [0]}), "mapped twice"),
        (lambda m, d: m[0].update(variants=[7]), "variants index 7"),
        (lambda m, d: m[0].update(material=9), "materials index 9"),
        (lambda m, d: m[0].update(variants=[]), "at least one variant"),
        (
            lambda m, d: d["extensions"]["KHR_materials_variants"]["variants"].append(
                {"name": "Red"}
            ),
            "used twice",
        ),
        (lambda m, d: d["extensions"]["KHR_materials_variants"]["variants"][0].pop("name"), "name"),
    ],
)
def test_hostile_variants(tmp_path, edit, pattern):
    b = _variants_builder()
    mappings = b.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"][
        "mappings"
    ]
    edit(mappings, b.doc)
    with pytest.raises(AssetError, match=pattern) as info:
        load_gltf(b.write_gltf(tmp_path / "v.gltf"))
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    "extension",
    [
        {
            "KHR_materials_clearcoat": {
                "clearcoatFactor": 1.0,
                "clearcoatNormalTexture": {"index": 0},
            }
        },
        {"KHR_materials_anisotropy": {"anisotropyStrength": 0.5}},
    ],
    ids=["clearcoat normal", "anisotropy"],
)
def test_tangents_made_for_extension_tangent_frames(tmp_path, extension):
    """Without TANGENT, a clearcoat normal texture or anisotropy gets generated tangents (the
    frame their directions are given in), as a normal texture does; a plain material none."""
    for ext, want in ((extension, True), ({}, False)):
        b = quad_scene({"extensions": ext} if ext else {})
        if ext:
            b.texture(np.full((2, 2, 4), 255, np.uint8))
            b.use_extension(next(iter(ext)))
        prim = load_gltf(b.write_gltf(tmp_path / "t.gltf")).meshes[0].primitives[0]
        assert (prim.tangents is not None) == want
        if want:
            assert prim.tangents is not None
            np.testing.assert_allclose(np.abs(prim.tangents[:, 3]), 1.0)
