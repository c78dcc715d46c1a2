"""Visibility-buffer resolve (compute): every pixel's triangle from its id, attributes rebuilt
from the GPU scene, the material through surface_at(), the lights of every light or of the
pixel's cluster list, and the indirect light (image-based, with GTAO, or the ray-traced
effects) (shaders/visibility_resolve.wgsl); the ids come from instance culling's raster
(render/passes/instance_cull.py): a depth texture and an id target (hardware raster) or the
compute rasteriser's 64-bit buffer. It also writes the depth as an r32float texture, for the
passes after it (background, debug views), whichever raster made it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.render.compute import GEOMETRY_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.deferred_lighting import LIGHT_LOOPS
from froxel.render.passes.gtao import AO_FORMAT
from froxel.render.passes.instance_cull import VISIBILITY_FORMAT
from froxel.render.passes.light_lists import list_inputs
from froxel.render.passes.options import ShadingOptions, indirect_source
from froxel.render.passes.rt_effects import effect_inputs

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


@dataclass(frozen=True)
class VisibilityResolveOptions(ShadingOptions):
    lights: Literal["all", "culled"] = "all"
    # Which visibility buffer: hardware raster's textures, or the compute rasteriser's buffer
    # ("compute" and "hybrid" both write it).
    raster: Literal["hardware", "compute", "hybrid"] = "hardware"
    # Screen-space AO (input ``ao``) scales the indirect light (shaders/indirect_gtao.wgsl).
    ambient_occlusion: bool = False


class VisibilityResolvePass(Pass):
    Options = VisibilityResolveOptions
    options: VisibilityResolveOptions

    def __init__(self, options: VisibilityResolveOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        if o.lights not in ("all", "culled"):
            raise ValueError("lights must be all or culled")
        if o.raster != "hardware":
            buffers: tuple[Slot, ...] = (
                Slot("vis64", SlotKind.BUFFER, "depth bits, id per pixel (as two words)",
                     wgsl_type="array<vec2u>"),
            )  # fmt: skip
        else:
            buffers = (
                Slot("depth", SlotKind.SAMPLED, "reversed-Z depth", format="depth32float",
                     var="depth_texture"),
                Slot("visibility", SlotKind.SAMPLED, "visible triangle ids",
                     format=VISIBILITY_FORMAT),
            )  # fmt: skip
        self.inputs = (
            *buffers,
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
            Slot("depth", SlotKind.STORAGE, "reversed-Z depth", format="r32float",
                 var="depth_out"),
        )  # fmt: skip

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        sources = [
            *GEOMETRY_LIBRARY,
            *LIGHT_LOOPS[o.lights],
            "visibility_ids.wgsl",
            *(
                ("visibility_compute.wgsl",)
                if o.raster != "hardware"
                else ("scene_depth_texture.wgsl", "visibility_hardware.wgsl")
            ),
            indirect_source(o, o.ambient_occlusion),
            "visibility_resolve.wgsl",
        ]
        self.kernel = ComputeKernel(
            shared,
            self,
            f"visibility resolve ({o.lights}, {o.raster} raster)",
            sources,
            "cs_visibility_resolve",
            {**o.constants, **(o.effect_constants if o.has_effects else {})},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
