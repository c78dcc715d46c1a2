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
}
SRGB_TEXTURES = frozenset({"base_color", "emissive"})
LOBE_TRANSMISSION = CONSTANTS["MATERIAL_LOBE_TRANSMISSION"]
LOBE_VOLUME = CONSTANTS["MATERIAL_LOBE_VOLUME"]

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


def pack_material(m: Material, locate: Callable[[str, TextureRef], int]) -> np.ndarray:
    """One ``MaterialParams`` record; ``locate(slot, ref)`` gives a texture's array location."""
    out = MATERIAL.zeros()
    out["base_color_factor"] = m.base_color_factor
    out["emissive"] = np.asarray(m.emissive_factor, float) * m.emissive_strength
    out["metallic"] = m.metallic_factor
    out["roughness"] = m.roughness_factor
    out["normal_scale"] = m.normal_texture.scale if m.normal_texture else 1.0
    out["occlusion_strength"] = m.occlusion_texture.scale if m.occlusion_texture else 1.0
    out["alpha_cutoff"] = m.alpha_cutoff
    out["alpha_mode"] = ALPHA_MODE[m.alpha_mode]
    out["specular"] = m.specular.factor if m.specular is not None else 1.0
    out["ior"] = m.ior
    lobes = 0
    if is_transmissive(m):
        assert m.transmission is not None
        lobes |= LOBE_TRANSMISSION
        out["transmission"] = m.transmission.factor
    if m.volume is not None and m.volume.thickness_factor > 0.0:
        # A volume of zero thickness is thin-walled (glTF): no refraction, no attenuation.
        lobes |= LOBE_VOLUME
        out["thickness"] = m.volume.thickness_factor
        out["attenuation_color"] = m.volume.attenuation_color
        distance = m.volume.attenuation_distance
        out["attenuation_distance"] = 0.0 if math.isinf(distance) else distance
    out["lobes"] = lobes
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
