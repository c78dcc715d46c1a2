"""The material table: glTF metallic-roughness parameters and the extension lobes the renderer
shades (grouped after them, see gpu/layouts.py MATERIAL) as a storage array, with each texture
slot naming its place in the material texture arrays (textures.py)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from froxel.gpu.layouts import CONSTANTS, MATERIAL
from froxel.scene.types import AlphaMode, Material, TextureRef

# The texture slots of a material, in TEXTURE_* order: how each is found on a Material.
MATERIAL_TEXTURES: dict[str, Callable[[Material], TextureRef | None]] = {
    "base_color": lambda m: m.base_color_texture,
    "metallic_roughness": lambda m: m.metallic_roughness_texture,
    "normal": lambda m: m.normal_texture,
    "occlusion": lambda m: m.occlusion_texture,
    "emissive": lambda m: m.emissive_texture,
    "transmission": lambda m: m.transmission.texture if m.transmission else None,
    "thickness": lambda m: m.volume.thickness_texture if m.volume else None,
    "specular": lambda m: m.specular.texture if m.specular else None,
    "specular_color": lambda m: m.specular.color_texture if m.specular else None,
    "clearcoat": lambda m: m.clearcoat.texture if m.clearcoat else None,
    "clearcoat_roughness": lambda m: m.clearcoat.roughness_texture if m.clearcoat else None,
    "clearcoat_normal": lambda m: m.clearcoat.normal_texture if m.clearcoat else None,
    "sheen_color": lambda m: m.sheen.color_texture if m.sheen else None,
    "sheen_roughness": lambda m: m.sheen.roughness_texture if m.sheen else None,
    "iridescence": lambda m: m.iridescence.texture if m.iridescence else None,
    "iridescence_thickness": lambda m: m.iridescence.thickness_texture if m.iridescence else None,
    "anisotropy": lambda m: m.anisotropy.texture if m.anisotropy else None,
}
SRGB_TEXTURES = frozenset({"base_color", "emissive", "specular_color", "sheen_color"})
LOBE_TRANSMISSION = CONSTANTS["MATERIAL_LOBE_TRANSMISSION"]
LOBE_VOLUME = CONSTANTS["MATERIAL_LOBE_VOLUME"]
LOBE_SPECULAR = CONSTANTS["MATERIAL_LOBE_SPECULAR"]
LOBE_CLEARCOAT = CONSTANTS["MATERIAL_LOBE_CLEARCOAT"]
LOBE_SHEEN = CONSTANTS["MATERIAL_LOBE_SHEEN"]
LOBE_IRIDESCENCE = CONSTANTS["MATERIAL_LOBE_IRIDESCENCE"]
LOBE_ANISOTROPY = CONSTANTS["MATERIAL_LOBE_ANISOTROPY"]
LOBE_UNLIT = CONSTANTS["MATERIAL_LOBE_UNLIT"]
LOBE_DISPERSION = CONSTANTS["MATERIAL_LOBE_DISPERSION"]
LOBES_LAYERED = CONSTANTS["MATERIAL_LOBES_LAYERED"]

ALPHA_MODE = {
    AlphaMode.OPAQUE: CONSTANTS["ALPHA_OPAQUE"],
    AlphaMode.MASK: CONSTANTS["ALPHA_MASK"],
    AlphaMode.BLEND: CONSTANTS["ALPHA_BLEND"],
}


def texture_ref(m: Material, slot: str) -> TextureRef | None:
    return MATERIAL_TEXTURES[slot](m)


def is_transmissive(m: Material) -> bool:
    """KHR_materials_transmission with a factor or texture that can let light through."""
    t = m.transmission
    return t is not None and t.factor > 0.0


def material_lobes(m: Material) -> int:
    """The MATERIAL_LOBE_* bits of the extension lobes that change how ``m`` shades: an
    extension at its neutral values (a sheen of colour 0, say) sets none."""
    lobes = 0
    if is_transmissive(m):
        lobes |= LOBE_TRANSMISSION
    if m.volume is not None and m.volume.thickness_factor > 0.0:
        # A volume of zero thickness is thin-walled (glTF): no refraction, no attenuation.
        lobes |= LOBE_VOLUME
    sp = m.specular
    if sp is not None and (
        sp.factor != 1.0
        or tuple(sp.color_factor) != (1.0, 1.0, 1.0)
        or sp.texture is not None
        or sp.color_texture is not None
    ):
        lobes |= LOBE_SPECULAR
    if m.clearcoat is not None and m.clearcoat.factor > 0.0:
        lobes |= LOBE_CLEARCOAT
    if m.sheen is not None and max(m.sheen.color_factor) > 0.0:
        lobes |= LOBE_SHEEN
    if m.iridescence is not None and m.iridescence.factor > 0.0:
        lobes |= LOBE_IRIDESCENCE
    if m.anisotropy is not None and m.anisotropy.strength > 0.0:
        lobes |= LOBE_ANISOTROPY
    if m.unlit:
        lobes |= LOBE_UNLIT
    if m.dispersion > 0.0 and lobes & LOBE_VOLUME:
        lobes |= LOBE_DISPERSION  # only refraction through a volume disperses
    return lobes


def is_layered(m: Material) -> bool:
    """Whether ``m`` has lobes the G-buffer does not hold (MATERIAL_LOBES_LAYERED): deferred
    techniques shade its pixels again in a forward pass."""
    return bool(material_lobes(m) & LOBES_LAYERED)


def pack_material(m: Material, locate: Callable[[str, TextureRef], int]) -> np.ndarray:
    """One ``MaterialParams`` record; ``locate(slot, ref)`` gives a texture's array location.
    Every lobe's fields are filled (neutral without its extension); its bit decides whether
    the shaders read them."""
    out = MATERIAL.zeros()
    out["base_color_factor"] = m.base_color_factor
    out["emissive"] = np.asarray(m.emissive_factor, float) * m.emissive_strength
    out["metallic"] = m.metallic_factor
    out["roughness"] = m.roughness_factor
    out["normal_scale"] = m.normal_texture.scale if m.normal_texture else 1.0
    out["occlusion_strength"] = m.occlusion_texture.scale if m.occlusion_texture else 1.0
    out["alpha_cutoff"] = m.alpha_cutoff
    out["alpha_mode"] = ALPHA_MODE[m.alpha_mode]
    out["ior"] = m.ior
    lobes = material_lobes(m)
    out["lobes"] = lobes
    if m.transmission is not None:
        out["transmission"] = m.transmission.factor
    if m.volume is not None:
        out["thickness"] = m.volume.thickness_factor
        out["attenuation_color"] = m.volume.attenuation_color
        distance = m.volume.attenuation_distance
        out["attenuation_distance"] = 0.0 if math.isinf(distance) else distance
    sp = m.specular
    out["specular"] = sp.factor if sp is not None else 1.0
    out["specular_color"] = sp.color_factor if sp is not None else (1.0, 1.0, 1.0)
    if m.clearcoat is not None:
        out["clearcoat"] = m.clearcoat.factor
        out["clearcoat_roughness"] = m.clearcoat.roughness_factor
        normal = m.clearcoat.normal_texture
        out["clearcoat_normal_scale"] = normal.scale if normal is not None else 1.0
    if m.sheen is not None:
        out["sheen_color"] = m.sheen.color_factor
        out["sheen_roughness"] = m.sheen.roughness_factor
    ir = m.iridescence
    if ir is not None:
        out["iridescence"] = ir.factor
        out["iridescence_ior"] = ir.ior
        out["iridescence_thickness_min"] = ir.thickness_minimum
        out["iridescence_thickness_max"] = ir.thickness_maximum
    if m.anisotropy is not None:
        out["anisotropy"] = m.anisotropy.strength
        out["anisotropy_rotation"] = m.anisotropy.rotation
    out["dispersion"] = m.dispersion
    mask = 0
    for slot, name in enumerate(MATERIAL_TEXTURES):
        ref = texture_ref(m, name)
        if ref is None:
            out["uv"][slot]["row0"] = (1.0, 0.0, 0.0)
            out["uv"][slot]["row1"] = (0.0, 1.0, 0.0)
            continue
        mask |= 1 << slot
        out["uv"][slot]["row0"] = ref.transform[0]
        out["uv"][slot]["row1"] = ref.transform[1]
        out["uv"][slot]["texcoord"] = ref.texcoord
        out["uv"][slot]["texture"] = locate(name, ref)
    out["texture_mask"] = mask
    return out


def used_textures(materials: list[Material]) -> list[tuple[str, TextureRef]]:
    """(slot, reference) of every texture the materials sample."""
    return [
        (name, ref)
        for m in materials
        for name in MATERIAL_TEXTURES
        if (ref := texture_ref(m, name)) is not None
    ]
