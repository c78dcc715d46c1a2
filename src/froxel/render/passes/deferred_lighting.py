"""Deferred lighting (compute): G-buffer surfaces lit by every light, by the directional
lights only (light volumes add the rest), or by their tile/cluster light list."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.render.compute import SHADING_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.gbuffer import GBUFFER_FORMAT
from froxel.render.passes.gtao import AO_FORMAT
from froxel.render.passes.light_lists import list_inputs
from froxel.render.passes.options import ShadingOptions, indirect_source
from froxel.render.passes.rt_effects import effect_inputs

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

LIGHT_LOOPS = {
    "all": ["lights_all.wgsl"],
    "directional": ["lights_directional.wgsl"],
    "culled": ["light_grid.wgsl", "lights_culled.wgsl"],
}


@dataclass(frozen=True)
class DeferredLightingOptions(ShadingOptions):
    lights: Literal["all", "directional", "culled"] = "all"
    # Screen-space AO (input ``ao``) scales the indirect light (shaders/indirect_gtao.wgsl).
    ambient_occlusion: bool = False


class DeferredLightingPass(Pass):
    Options = DeferredLightingOptions
    options: DeferredLightingOptions

    def __init__(self, options: DeferredLightingOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        if o.lights not in LIGHT_LOOPS:
            raise ValueError(f"lights must be one of {', '.join(LIGHT_LOOPS)}")
        self.inputs = (
            Slot(
                "depth",
                SlotKind.SAMPLED,
                "reversed-Z depth",
                format="depth32float",
                var="depth_texture",
            ),
            Slot("gbuffer", SlotKind.SAMPLED, "packed surface", format=GBUFFER_FORMAT),
            *(list_inputs() if o.lights == "culled" else ()),
            *(
                (Slot("ao", SlotKind.SAMPLED, "visibility and bent normals", format=AO_FORMAT),)
                if o.ambient_occlusion
                else ()
            ),
            *(effect_inputs() if o.has_effects else ()),
        )
        self.outputs = (
            Slot(
                "radiance",
                SlotKind.STORAGE,
                "pre-exposed linear radiance",
                format=o.hdr_format,
                var="radiance_out",
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        sources = [
            *SHADING_LIBRARY,
            "packing.wgsl",
            "gbuffer_codec.wgsl",
            *LIGHT_LOOPS[o.lights],
            indirect_source(o, o.ambient_occlusion),
            "deferred_lighting.wgsl",
        ]
        self.kernel = ComputeKernel(
            shared,
            self,
            f"deferred lighting ({o.lights})",
            sources,
            "cs_deferred_lighting",
            {**o.constants, **(o.effect_constants if o.has_effects else {})},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
