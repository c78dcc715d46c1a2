"""The shadow maps of a frame: each planned tile (render/shadows.py) drawn depth-only from its
light view into the renderer's shadow textures (render/scene_gpu/shadow_maps.py).

The tiles come from the GPU scene (``GpuScene.shadow_layers``, only those whose signature
changed); one render pass per texture layer, a viewport per tile. The pass writes no graph
slot: shading reads the maps through bind group 0, so the pass is a side effect that every
technique adds first (render/techniques.py).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from froxel.gpu.pipelines import create_render_pipeline
from froxel.render.graph import Pass, Resources
from froxel.render.mesh_draw import (
    REVERSED_Z_DEPTH,
    MeshPipelines,
    depth_attachment,
    draw_meshes,
)
from froxel.render.scene_gpu.shadow_maps import DEPTH_FORMAT

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


class ShadowMapPass(Pass):
    side_effect = True

    def setup(self, shared: SharedResources) -> None:
        self.pipelines = MeshPipelines(
            shared,
            self,
            "shadow maps",
            ["depth_prepass.wgsl", "shadow_maps.wgsl"],
            "fs_alpha_test",
            targets=[],
            depth_stencil=REVERSED_Z_DEPTH,
            constants={},
            fragment_only_when_masked=True,
        )
        self.clear = create_render_pipeline(
            shared.device,
            "shadow tile clear",
            layout=shared.device.create_pipeline_layout(bind_group_layouts=[]),
            vertex={"module": self.pipelines.module, "entry_point": "vs_shadow_clear"},
            primitive={"topology": "triangle-list"},
            depth_stencil={
                "format": DEPTH_FORMAT,
                "depth_write_enabled": True,
                "depth_compare": "always",
            },
        )

    def scene_bind_group(self, ctx: FrameContext) -> Any:
        return ctx.require_scene().caster_bind_group

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        scene = ctx.require_scene()
        maps = scene.shadow_maps
        for layer in scene.shadow_layers:
            rp = ctx.render_pass(
                color_attachments=[],
                depth_stencil_attachment=depth_attachment(
                    maps.layer_view(layer.texture, layer.layer), clear=layer.whole
                ),
            )
            for tile in layer.tiles:
                rp.set_viewport(tile.x, tile.y, tile.size, tile.size, 0.0, 1.0)
                rp.set_scissor_rect(tile.x, tile.y, tile.size, tile.size)
                if not layer.whole:
                    rp.set_pipeline(self.clear)
                    rp.draw(3)
                # View 0 of the frame's set is the camera; the light views follow it.
                draw_meshes(
                    rp, ctx, self, res, self.pipelines, view=1 + tile.view, items=tile.items
                )
            rp.end()
