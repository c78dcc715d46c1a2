"""MSAA depth resolve (raster): the nearest sample of each pixel of a multisampled depth into a
single-sample depth, which passes after the forward pass read (background, AO, light tiles).
WebGPU resolves colour targets but not depth; a fragment shader writing frag_depth does it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.gpu.pipelines import create_render_pipeline
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

DEPTH = "depth32float"


@dataclass(frozen=True)
class DepthResolveOptions(PassOptions):
    samples: int = 4

    def __post_init__(self) -> None:
        if self.samples not in (2, 4, 8):
            raise ValueError(f"samples must be 2, 4 or 8, not {self.samples}")


class DepthResolvePass(Pass):
    uses_scene = False
    uses_view = False
    Options = DepthResolveOptions
    options: DepthResolveOptions

    def __init__(self, options: DepthResolveOptions | dict | None = None) -> None:
        super().__init__(options)
        n = self.options.samples
        self.inputs = (
            Slot("depth", SlotKind.SAMPLED, "multisampled depth", format=DEPTH, samples=n,
                 var="depth_samples"),
        )  # fmt: skip
        self.outputs = (Slot("depth", SlotKind.DEPTH, "the nearest sample's depth", format=DEPTH),)

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(
            ["fullscreen.wgsl", "depth_resolve.wgsl", self.io_source()], "depth resolve"
        )
        self.pipeline = create_render_pipeline(
            shared.device,
            f"depth resolve {self.options.samples}x",
            layout=self.pipeline_layout(shared),
            vertex={"module": module, "entry_point": "vs_fullscreen"},
            fragment={
                "module": module,
                "entry_point": "fs_depth_resolve",
                "targets": [],
                "constants": {"SAMPLES": self.options.samples},
            },
            primitive={"topology": "triangle-list"},
            depth_stencil={
                "format": DEPTH,
                "depth_write_enabled": True,
                "depth_compare": "always",
            },
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        rp = ctx.render_pass(
            color_attachments=[],
            depth_stencil_attachment={
                "view": res.view("depth"),
                "depth_load_op": "clear",
                "depth_store_op": "store",
                "depth_clear_value": 0.0,
            },
        )
        rp.set_pipeline(self.pipeline)
        self.bind(rp, ctx, res)
        rp.draw(3)
        rp.end()
