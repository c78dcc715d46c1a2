"""A depth texture of the compute rasteriser's visibility buffer (shaders/depth_copy.wgsl): a
full-screen triangle writes each pixel's depth bits as its fragment depth. Passes that read a
depth texture after the visibility raster (transparency's depth test, GTAO, aerial
perspective, TAA's velocity) take this copy when no raster pass wrote one."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.gpu.pipelines import create_render_pipeline
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.mesh_draw import depth_attachment
from froxel.render.view import view_bindings_source

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


class DepthCopyPass(Pass):
    uses_scene = False
    inputs = (
        Slot("vis64", SlotKind.BUFFER, "depth bits, id per pixel (as two words)",
             wgsl_type="array<vec2u>"),
    )  # fmt: skip
    outputs = (Slot("depth", SlotKind.DEPTH, "the same depth", format="depth32float"),)

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(
            [
                "generated/layouts.wgsl",
                view_bindings_source(),
                "fullscreen.wgsl",
                "visibility_compute.wgsl",
                "depth_copy.wgsl",
                self.io_source(),
            ],
            "depth copy",
        )
        self.pipeline = create_render_pipeline(
            shared.device,
            "depth copy",
            layout=self.pipeline_layout(shared),
            vertex={"module": module, "entry_point": "vs_fullscreen", "buffers": []},
            fragment={"module": module, "entry_point": "fs_depth_copy", "targets": []},
            primitive={"topology": "triangle-list", "cull_mode": "none"},
            depth_stencil={
                "format": "depth32float",
                "depth_write_enabled": True,
                "depth_compare": "always",
            },
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        rp = ctx.render_pass(
            color_attachments=[],
            depth_stencil_attachment=depth_attachment(res.view("depth")),
        )
        rp.set_pipeline(self.pipeline)
        self.bind(rp, ctx, res)
        rp.draw(3)
        ctx.draw_calls += 1
        rp.end()
