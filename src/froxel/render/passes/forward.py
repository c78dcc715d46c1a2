"""Forward shading: meshes rasterised with every light evaluated per fragment."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.mesh_draw import REVERSED_Z_DEPTH, MeshPipelines, draw_meshes
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


class ForwardPass(Pass):
    inputs = ()
    outputs = (
        Slot("radiance", SlotKind.COLOR, "pre-exposed linear radiance", format="rgba16float"),
        Slot("depth", SlotKind.DEPTH, "reversed-Z depth", format="depth32float"),
    )
    Options = ShadingOptions
    options: ShadingOptions

    def __init__(self, options: ShadingOptions | dict | None = None) -> None:
        super().__init__(options)
        self.outputs = (
            dataclasses.replace(ForwardPass.outputs[0], format=self.options.hdr_format),
            ForwardPass.outputs[1],
        )

    def setup(self, shared: SharedResources) -> None:
        self.pipelines = MeshPipelines(
            shared,
            "forward",
            ["forward.wgsl"],
            "fs_forward",
            targets=[{"format": self.options.hdr_format}],
            depth_stencil=REVERSED_Z_DEPTH,
            constants=self.options.constants,
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        rp = ctx.render_pass(
            color_attachments=[
                {
                    "view": res.view("radiance"),
                    "load_op": "clear",
                    "store_op": "store",
                    "clear_value": (0, 0, 0, 0),
                }
            ],
            depth_stencil_attachment={
                "view": res.view("depth"),
                "depth_load_op": "clear",
                "depth_store_op": "store",
                "depth_clear_value": 0.0,
            },
        )
        draw_meshes(rp, ctx.scene, self.pipelines)
        rp.end()
