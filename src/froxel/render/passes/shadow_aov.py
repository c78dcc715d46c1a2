"""The ``shadow`` AOV and the cascade debug view (compute, shaders/shadow_aov.wgsl): per pixel of
the surface AOVs, the visibility of one light through the shading hook, and the directional
shadow's cascades in colour."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.gpu.layouts import SHADOW_AOV
from froxel.render.compute import SHADING_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

_F32 = "rgba32float"


class ShadowAovPass(Pass):
    Options = ShadingOptions
    options: ShadingOptions
    inputs = (
        Slot("position_depth", SlotKind.SAMPLED, "world xyz, view depth", format=_F32),
        Slot("normal", SlotKind.SAMPLED, "world shading normal, w = coverage", format=_F32),
        Slot(
            "ids",
            SlotKind.SAMPLED,
            "x = instance id (its index + 1, 0: none): whether it receives shadows",
            format="rgba32uint",
        ),
    )
    outputs = (
        Slot(
            "shadow",
            SlotKind.STORAGE,
            "visibility of the light (1 where nothing was drawn)",
            format="r32float",
            var="shadow_out",
        ),
        Slot(
            "cascades",
            SlotKind.STORAGE,
            "cascade colours of the first shadowed directional light, darker in its shadow",
            format="rgba16float",
            var="cascades_out",
        ),
    )
    internals = (
        Slot(
            "params",
            SlotKind.UNIFORM,
            "which light",
            wgsl_type="ShadowAovParams",
            buffer_size=lambda s: SHADOW_AOV.size,
        ),
    )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "shadow aov",
            [*SHADING_LIBRARY, "shadow_aov.wgsl"],
            "cs_shadow_aov",
            self.options.constants,
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        params = SHADOW_AOV.zeros()
        params["light"] = ctx.require_scene().shadow_aov_light
        ctx.device.queue.write_buffer(res.buffer("params"), 0, params.tobytes())
        self.kernel.run_per_pixel(ctx, res)
