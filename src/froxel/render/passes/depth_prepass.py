"""Depth pre-pass: scene depth only (alpha-tested materials run a fragment stage)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.mesh_draw import (
    REVERSED_Z_DEPTH,
    MeshPipelines,
    depth_attachment,
    draw_meshes,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


@dataclass(frozen=True)
class DepthPrepassOptions(PassOptions):
    samples: int = 1  # MSAA: the depth of the forward pass that follows

    def __post_init__(self) -> None:
        if self.samples not in (1, 2, 4, 8):
            raise ValueError(f"samples must be 1, 2, 4 or 8, not {self.samples}")


class DepthPrepass(Pass):
    Options = DepthPrepassOptions
    options: DepthPrepassOptions

    def __init__(self, options: DepthPrepassOptions | dict | None = None) -> None:
        super().__init__(options)
        self.outputs = (
            Slot("depth", SlotKind.DEPTH, "reversed-Z depth", format="depth32float",
                 samples=self.options.samples),
        )  # fmt: skip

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
            samples=self.options.samples,
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        rp = ctx.render_pass(
            color_attachments=[],
            depth_stencil_attachment=depth_attachment(res.view("depth")),
        )
        draw_meshes(rp, ctx, self, res, self.pipelines)
        rp.end()
