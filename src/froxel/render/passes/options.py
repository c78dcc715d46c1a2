"""Options shared by every pass that shades: BRDF model, diffuse model, HDR target format,
shadow method."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from froxel.gpu.layouts import CONSTANTS
from froxel.render.graph import PassOptions

BRDF_MODELS = {"seed": 0, "gltf": 1, "gltf-ms": 2}
DIFFUSE_MODELS = {"lambert": 0, "burley": 1}
HDR_FORMATS = ("rgba16float", "rgba32float")
# shadow_visibility() in shaders/shadows.wgsl; "rt" (ray-traced) comes with the ray-tracing
# feature and is refused until then.
SHADOW_MODES = {"off": CONSTANTS["SHADOW_MODE_OFF"], "maps": CONSTANTS["SHADOW_MODE_MAPS"]}
SHADOW_CHOICES = ("off", "maps", "rt")


@dataclass(frozen=True)
class ShadingOptions(PassOptions):
    brdf: Literal["seed", "gltf", "gltf-ms"] = "gltf-ms"
    diffuse: Literal["lambert", "burley"] = "lambert"
    hdr_format: Literal["rgba16float", "rgba32float"] = "rgba16float"
    shadows: Literal["off", "maps"] = "maps"

    def __post_init__(self) -> None:
        if self.shadows == "rt":
            raise ValueError(
                "shadows 'rt' needs the ray-tracing feature (GPU BVH), which this build does "
                "not have yet; use 'maps' or 'off'"
            )
        for name, value, allowed in (
            ("brdf", self.brdf, BRDF_MODELS),
            ("diffuse", self.diffuse, DIFFUSE_MODELS),
            ("hdr_format", self.hdr_format, HDR_FORMATS),
            ("shadows", self.shadows, SHADOW_MODES),
        ):
            if value not in allowed:
                raise ValueError(f"{name} must be one of {', '.join(allowed)}, not {value!r}")

    @property
    def constants(self) -> dict[str, int]:
        return {
            "BRDF_MODEL": BRDF_MODELS[self.brdf],
            "DIFFUSE_MODEL": DIFFUSE_MODELS[self.diffuse],
            "SHADOW_MODE": SHADOW_MODES[self.shadows],
        }
