"""Depth pre-pass: scene depth only (alpha-tested materials run a fragment stage)."""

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


class DepthPrepass(Pass):
    outputs = (Slot("depth", SlotKind.DEPTH, "reversed-Z depth", format="depth32float"),)

    def setup(self, shared: SharedResources) -> None:
        self.pipelines = MeshPipelines(
            shared,
            self,
            "depth pre-pass",
            ["depth_prepass.wgsl"],
            "fs_alpha_test",
            targets=[],
            depth_stencil=REVERSED_Z_DEPTH,
            constants={},
            fragment_only_when_masked=True,
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        rp = ctx.render_pass(
            color_attachments=[],
            depth_stencil_attachment=depth_attachment(res.view("depth")),
        )
        draw_meshes(rp, ctx, self, res, self.pipelines)
        rp.end()
