"""Visibility-buffer resolve (compute): every pixel's triangle from its id, attributes rebuilt
from the GPU scene, the material through surface_at() and the lights of every light or of the
pixel's cluster list (shaders/visibility_resolve.wgsl); the ids come from instance culling's
raster (render/passes/instance_cull.py)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.render.compute import GEOMETRY_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.deferred_lighting import LIGHT_LOOPS
from froxel.render.passes.instance_cull import VISIBILITY_FORMAT
from froxel.render.passes.light_lists import list_inputs
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


@dataclass(frozen=True)
class VisibilityResolveOptions(ShadingOptions):
    lights: Literal["all", "culled"] = "all"


class VisibilityResolvePass(Pass):
    Options = VisibilityResolveOptions
    options: VisibilityResolveOptions

    def __init__(self, options: VisibilityResolveOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        if o.lights not in ("all", "culled"):
            raise ValueError("lights must be all or culled")
        self.inputs = (
            Slot("depth", SlotKind.SAMPLED, "reversed-Z depth", format="depth32float",
                 var="depth_texture"),
            Slot("visibility", SlotKind.SAMPLED, "visible triangle ids",
                 format=VISIBILITY_FORMAT),
            *(list_inputs() if o.lights == "culled" else ()),
        )  # fmt: skip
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
            *GEOMETRY_LIBRARY,
            *LIGHT_LOOPS[o.lights],
            "visibility_hardware.wgsl",
            "visibility_resolve.wgsl",
        ]
        self.kernel = ComputeKernel(
            shared,
            self,
            f"visibility resolve ({o.lights})",
            sources,
            "cs_visibility_resolve",
            o.constants,
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
