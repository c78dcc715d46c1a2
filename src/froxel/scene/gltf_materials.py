"""glTF material extensions (KHR_materials_*) and KHR_materials_variants, read into the pure
data of froxel.scene.types with the loader's conventions: every field type-checked where it is
read, factors outside their range clamped with a warning naming the JSON pointer, values that
have no meaning (an IOR below 1, a negative thickness) an AssetError.

``read_material_extensions`` fills one Material; ``read_variants`` the document's variant names
and ``read_variant_mappings`` one primitive's mappings.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Protocol

from froxel.scene.types import (
    Anisotropy,
    Clearcoat,
    Iridescence,
    Material,
    Sheen,
    Specular,
    TextureRef,
    Transmission,
    Volume,
)

if TYPE_CHECKING:
    from froxel.scene.gltf import JsonNode

MATERIAL_EXTENSIONS = frozenset(
    {
        "KHR_materials_anisotropy",
        "KHR_materials_clearcoat",
        "KHR_materials_dispersion",
        "KHR_materials_ior",
        "KHR_materials_iridescence",
        "KHR_materials_sheen",
        "KHR_materials_specular",
        "KHR_materials_transmission",
        "KHR_materials_unlit",
        "KHR_materials_variants",
        "KHR_materials_volume",
    }
)


# Extensions whose parameters the renderer's shading uses; the others are read into the
# Material but drawn as the base metallic-roughness material, with one warning per file each.
# The render core adds an extension here when its shading lands.
RENDERED_MATERIAL_EXTENSIONS: frozenset[str] = frozenset(
    {
        "KHR_materials_variants",
        "KHR_materials_ior",
        "KHR_materials_transmission",
        "KHR_materials_volume",
        "KHR_materials_specular",
        "KHR_materials_clearcoat",
        "KHR_materials_sheen",
        "KHR_materials_iridescence",
        "KHR_materials_anisotropy",
        "KHR_materials_unlit",
        "KHR_materials_dispersion",
    }
)


def warn_unrendered(root: JsonNode) -> None:
    """One warning per material extension the file uses that is read but not yet rendered."""
    extensions = root.strings("extensionsUsed", root.ctx.limits.max_array_items)
    for i, name in enumerate(extensions):
        if name in MATERIAL_EXTENSIONS - RENDERED_MATERIAL_EXTENSIONS:
            root.ctx.warn(
                f"{name} is read, but not yet rendered: such materials draw as their base "
                "metallic-roughness material",
                f"/extensionsUsed/{i}",
                once=name,
            )


class TextureRefReader(Protocol):
    def texture_ref(
        self, owner: JsonNode, key: str, scale_key: str | None = None
    ) -> TextureRef | None: ...


def clamped(node: JsonNode, key: str, default: float, lo: float = 0.0, hi: float = 1.0) -> float:
    """A scalar factor: non-finite is an error, outside [lo, hi] clamped with a warning."""
    value = node.number(key, default)
    out = min(max(value, lo), hi)
    if out != value:
        node.warn(f"{value} is outside [{lo}, {hi}]; clamped", key)
    return out


def clamped3(
    node: JsonNode, key: str, default: tuple[float, float, float], hi: float = 1.0
) -> tuple[float, float, float]:
    values = node.numbers(key, 3, default)
    out = tuple(min(max(v, 0.0), hi) for v in values)
    if out != values:
        node.warn(f"{list(values)} is outside [0, {hi}]; clamped", key)
    return (out[0], out[1], out[2])


def read_material_extensions(node: JsonNode, m: Material, textures: TextureRefReader) -> None:
    """The KHR_materials_* extensions of material ``node`` into ``m``."""
    if node.extension("KHR_materials_unlit") is not None:
        m.unlit = True
    ior = node.extension("KHR_materials_ior")
    if ior is not None:
        m.ior = ior.number("ior", 1.5, lo=0.0)
        if 0.0 < m.ior < 1.0:
            raise ior.error(f"ior {m.ior} is below 1 (only 0 or >= 1 are valid)", "ior")
    ext = node.extension("KHR_materials_specular")
    if ext is not None:
        m.specular = Specular(
            factor=clamped(ext, "specularFactor", 1.0),
            texture=textures.texture_ref(ext, "specularTexture"),
            color_factor=clamped3(ext, "specularColorFactor", (1.0, 1.0, 1.0), hi=math.inf),
            color_texture=textures.texture_ref(ext, "specularColorTexture"),
        )
    ext = node.extension("KHR_materials_clearcoat")
    if ext is not None:
        m.clearcoat = Clearcoat(
            factor=clamped(ext, "clearcoatFactor", 0.0),
            texture=textures.texture_ref(ext, "clearcoatTexture"),
            roughness_factor=clamped(ext, "clearcoatRoughnessFactor", 0.0),
            roughness_texture=textures.texture_ref(ext, "clearcoatRoughnessTexture"),
            normal_texture=textures.texture_ref(ext, "clearcoatNormalTexture", scale_key="scale"),
        )
    ext = node.extension("KHR_materials_sheen")
    if ext is not None:
        m.sheen = Sheen(
            color_factor=clamped3(ext, "sheenColorFactor", (0.0, 0.0, 0.0)),
            color_texture=textures.texture_ref(ext, "sheenColorTexture"),
            roughness_factor=clamped(ext, "sheenRoughnessFactor", 0.0),
            roughness_texture=textures.texture_ref(ext, "sheenRoughnessTexture"),
        )
    ext = node.extension("KHR_materials_iridescence")
    if ext is not None:
        m.iridescence = Iridescence(
            factor=clamped(ext, "iridescenceFactor", 0.0),
            texture=textures.texture_ref(ext, "iridescenceTexture"),
            ior=ext.number("iridescenceIor", 1.3, lo=1.0),
            thickness_minimum=ext.number("iridescenceThicknessMinimum", 100.0, lo=0.0),
            thickness_maximum=ext.number("iridescenceThicknessMaximum", 400.0, lo=0.0),
            thickness_texture=textures.texture_ref(ext, "iridescenceThicknessTexture"),
        )
    ext = node.extension("KHR_materials_anisotropy")
    if ext is not None:
        m.anisotropy = Anisotropy(
            strength=clamped(ext, "anisotropyStrength", 0.0),
            rotation=ext.number("anisotropyRotation", 0.0),
            texture=textures.texture_ref(ext, "anisotropyTexture"),
        )
    ext = node.extension("KHR_materials_dispersion")
    if ext is not None:
        m.dispersion = ext.number("dispersion", 0.0, lo=0.0)
    ext = node.extension("KHR_materials_transmission")
    if ext is not None:
        m.transmission = Transmission(
            factor=clamped(ext, "transmissionFactor", 0.0),
            texture=textures.texture_ref(ext, "transmissionTexture"),
        )
    ext = node.extension("KHR_materials_volume")
    if ext is not None:
        m.volume = Volume(
            thickness_factor=ext.number("thicknessFactor", 0.0, lo=0.0),
            thickness_texture=textures.texture_ref(ext, "thicknessTexture"),
            attenuation_distance=ext.number(
                "attenuationDistance", math.inf, lo=0.0, lo_exclusive=True
            ),
            attenuation_color=clamped3(ext, "attenuationColor", (1.0, 1.0, 1.0)),
        )


def read_variants(root: JsonNode) -> list[str]:
    """The names of the document's KHR_materials_variants (an empty list without them)."""
    ext = root.extension("KHR_materials_variants")
    if ext is None:
        return []
    variants = ext.objects("variants", max_items=root.ctx.limits.max_array_items, required=True)
    names = [v.string("name") for v in variants]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise variants[i].error(f"variant name {name!r} is used twice", "name")
    return names


def read_variant_mappings(primitive: JsonNode, variants: int, materials: int) -> dict[int, int]:
    """Variant index -> material index of one primitive's KHR_materials_variants mappings."""
    ext = primitive.extension("KHR_materials_variants")
    if ext is None:
        return {}
    out: dict[int, int] = {}
    for mapping in ext.objects("mappings", max_items=max(variants, 1), required=True):
        material = mapping.index("material", materials, "materials", required=True)
        assert material is not None
        listed = mapping.indices("variants", variants, "variants")
        if not listed:
            raise mapping.error("a mapping must name at least one variant", "variants")
        for k, v in enumerate(listed):
            if v in out:
                raise mapping.ctx.error(
                    f"variant {v} is mapped twice in this primitive",
                    f"{mapping.at('variants')}/{k}",
                )
            out[v] = material
    return out
