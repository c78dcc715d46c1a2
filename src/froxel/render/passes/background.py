"""Background: the environment, a colour or transparency where no surface was drawn (compute):
see shaders/background.wgsl."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

# Everything group 0 (scene_bindings.wgsl) needs to compile, then the pass.
_LIBRARY = (
    "generated/layouts.wgsl",
    "common.wgsl",
    "brdf.wgsl",
    "lights.wgsl",
    "shading.wgsl",
    "ibl.wgsl",
    "scene_bindings.wgsl",
    "cubemap.wgsl",
)


class BackgroundPass(Pass):
    inputs = (
        Slot(
            "depth",
            SlotKind.SAMPLED,
            "reversed-Z depth (0 = nothing drawn)",
            format="depth32float",
            binding=0,
        ),
        # Bound through the in-out output row.
        Slot(
            "radiance",
            SlotKind.STORAGE,
            "pre-exposed radiance of the surfaces",
            format="rgba16float",
        ),
    )
    outputs = (
        Slot(
            "radiance",
            SlotKind.STORAGE,
            "pre-exposed radiance with the background",
            format="rgba16float",
            binding=1,
            inout=True,
        ),
    )
    Options = ShadingOptions
    options: ShadingOptions

    def __init__(self, options: ShadingOptions | dict | None = None) -> None:
        super().__init__(options)
        fmt = self.options.hdr_format
        self.inputs = (
            BackgroundPass.inputs[0],
            dataclasses.replace(BackgroundPass.inputs[1], format=fmt),
        )
        self.outputs = (dataclasses.replace(BackgroundPass.outputs[0], format=fmt),)

    def setup(self, shared: SharedResources) -> None:
        fmt = self.options.hdr_format
        module = shared.shaders.module(
            [*_LIBRARY, f"background_target_{fmt}.wgsl", "background.wgsl"], "background.wgsl"
        )
        self.layout = self.io_layout(shared.device)
        layout = shared.device.create_pipeline_layout(
            bind_group_layouts=[shared.scene_layout, self.layout]
        )
        self.pipeline = create_compute_pipeline(
            shared.device,
            f"background {fmt}",
            layout=layout,
            compute={"module": module, "entry_point": "cs_background"},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, ctx.scene.bind_group)
        cp.set_bind_group(1, self.io_bind_group(ctx, res, self.layout))
        cp.dispatch_workgroups((ctx.view.width + 7) // 8, (ctx.view.height + 7) // 8)
        cp.end()
