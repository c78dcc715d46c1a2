"""Options shared by every pass that shades: BRDF model, diffuse model, HDR target format, and
how direct light is shadowed (shaders/shadows.wgsl)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from froxel.gpu.layouts import CONSTANTS
from froxel.render.graph import PassOptions

BRDF_MODELS = {"seed": 0, "gltf": 1, "gltf-ms": 2}
DIFFUSE_MODELS = {"lambert": 0, "burley": 1}
HDR_FORMATS = ("rgba16float", "rgba32float")
# shadow_visibility() in shaders/shadows.wgsl: none, shadow maps (render/shadows.py) or one
# shadow ray per light against the scene's BVH (docs/raytracing.md).
SHADOW_MODES = {
    "off": CONSTANTS["SHADOW_MODE_OFF"],
    "maps": CONSTANTS["SHADOW_MODE_MAPS"],
    "rt": CONSTANTS["SHADOW_MODE_RT"],
}
EFFECT_MODES = ("off", "rt")


@dataclass(frozen=True)
class ShadingOptions(PassOptions):
    brdf: Literal["seed", "gltf", "gltf-ms"] = "gltf-ms"
    diffuse: Literal["lambert", "burley"] = "lambert"
    hdr_format: Literal["rgba16float", "rgba32float"] = "rgba16float"
    shadows: Literal["off", "maps", "rt"] = "maps"
    # Ray-traced effects on the indirect light (passes/rt_effects.py, shaders/indirect_rt.wgsl).
    ao: Literal["off", "rt"] = "off"
    reflections: Literal["off", "rt"] = "off"
    gi: Literal["off", "rt"] = "off"

    def __post_init__(self) -> None:
        for name, value, allowed in (
            ("brdf", self.brdf, BRDF_MODELS),
            ("diffuse", self.diffuse, DIFFUSE_MODELS),
            ("hdr_format", self.hdr_format, HDR_FORMATS),
            ("shadows", self.shadows, SHADOW_MODES),
            ("ao", self.ao, EFFECT_MODES),
            ("reflections", self.reflections, EFFECT_MODES),
            ("gi", self.gi, EFFECT_MODES),
        ):
            if value not in allowed:
                raise ValueError(f"{name} must be one of {', '.join(allowed)}, not {value!r}")

    @property
    def has_effects(self) -> bool:
        """Whether indirect light takes ray-traced AO, reflections or GI."""
        return "rt" in (self.ao, self.reflections, self.gi)

    @property
    def effect_constants(self) -> dict[str, bool]:
        """The overrides of shaders/indirect_rt.wgsl and rt_effects.wgsl."""
        return {
            "RT_AO": self.ao == "rt",
            "RT_REFLECTIONS": self.reflections == "rt",
            "RT_GI": self.gi == "rt",
        }

    @property
    def constants(self) -> dict[str, int]:
        return {
            "BRDF_MODEL": BRDF_MODELS[self.brdf],
            "DIFFUSE_MODEL": DIFFUSE_MODELS[self.diffuse],
            "SHADOW_MODE": SHADOW_MODES[self.shadows],
        }


def indirect_source(o: ShadingOptions, screen_space_ao: bool) -> str:
    """The shader file that supplies a shading pass's ``indirect_light()``: the environment
    with ray-traced effects, with GTAO (``screen_space_ao``), or alone."""
    if o.has_effects:
        if screen_space_ao:
            raise ValueError("GTAO does not combine with ray-traced AO, reflections or GI")
        return "indirect_rt.wgsl"
    return "indirect_gtao.wgsl" if screen_space_ao else "indirect_ibl.wgsl"
