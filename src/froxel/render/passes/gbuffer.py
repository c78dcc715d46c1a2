"""Geometry pass: depth plus one rgba32uint G-buffer texel per pixel (gbuffer_codec.wgsl)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.mesh_draw import (
    REVERSED_Z_DEPTH,
    MeshPipelines,
    depth_attachment,
    draw_meshes,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

GBUFFER_FORMAT = "rgba32uint"


class GBufferPass(Pass):
    outputs = (
        Slot(
            "gbuffer",
            SlotKind.COLOR,
            "base colour, metallic, normal, roughness, occlusion, emissive (packed)",
            format=GBUFFER_FORMAT,
        ),
        Slot("depth", SlotKind.DEPTH, "reversed-Z depth", format="depth32float"),
    )

    def setup(self, shared: SharedResources) -> None:
        self.pipelines = MeshPipelines(
            shared,
            self,
            "g-buffer",
            ["packing.wgsl", "gbuffer_codec.wgsl", "gbuffer.wgsl"],
            "fs_gbuffer",
            targets=[{"format": GBUFFER_FORMAT}],
            depth_stencil=REVERSED_Z_DEPTH,
            constants={},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        rp = ctx.render_pass(
            color_attachments=[
                {
                    "view": res.view("gbuffer"),
                    "load_op": "clear",
                    "store_op": "store",
                    "clear_value": (0, 0, 0, 0),
                }
            ],
            depth_stencil_attachment=depth_attachment(res.view("depth")),
        )
        draw_meshes(rp, ctx, self, res, self.pipelines)
        rp.end()
