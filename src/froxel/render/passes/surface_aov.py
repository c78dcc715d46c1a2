"""Full-precision surface AOVs of the visible surface (float32), for outputs and tests; drawn
through the unjittered view, so they are sampled at pixel centres whatever the antialiasing."""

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

_F32 = "rgba32float"
_IDS = "rgba32uint"
COLOR_TARGETS = 6


class SurfaceAovPass(Pass):
    inputs = ()
    outputs = (
        Slot("position_depth", SlotKind.COLOR, "world xyz, view depth", format=_F32),
        Slot("normal", SlotKind.COLOR, "world shading normal, w = coverage", format=_F32),
        Slot("base_color", SlotKind.COLOR, "linear base colour, alpha", format=_F32),
        Slot("material", SlotKind.COLOR, "metallic, roughness, occlusion, alpha", format=_F32),
        Slot("ids", SlotKind.COLOR, "instance, mesh, material, semantic id", format=_IDS),
        Slot("uv", SlotKind.COLOR, "TEXCOORD_0 xy, TEXCOORD_1 xy", format=_F32),
        Slot("depth", SlotKind.DEPTH, "reversed-Z depth", format="depth32float"),
    )

    def setup(self, shared: SharedResources) -> None:
        self.pipelines = MeshPipelines(
            shared,
            self,
            "surface aov",
            ["surface_aov.wgsl"],
            "fs_surface_aov",
            targets=[{"format": s.format} for s in self.outputs[:COLOR_TARGETS]],
            depth_stencil=REVERSED_Z_DEPTH,
            constants={},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        colors = [
            {
                "view": res.view(s.name),
                "load_op": "clear",
                "store_op": "store",
                "clear_value": (0, 0, 0, 0),
            }
            for s in self.outputs[:COLOR_TARGETS]
        ]
        rp = ctx.render_pass(
            color_attachments=colors,
            depth_stencil_attachment=depth_attachment(res.view("depth")),
        )
        draw_meshes(rp, ctx, self, res, self.pipelines, view=ctx.unjittered_view)
        rp.end()
