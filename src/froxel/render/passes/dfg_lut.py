"""The split-sum BRDF integration LUT (compute): see shaders/dfg_lut.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


# The shader files of the LUT, in composition order (their text keys the LUT's disk cache).
SOURCES = ("common.wgsl", "brdf.wgsl", "sampling.wgsl", "dfg_lut.wgsl")


@dataclass(frozen=True)
class DfgLutOptions(PassOptions):
    sample_count: int = 1024


class DfgLutPass(Pass):
    """Integrates the specular BRDF over the hemisphere for every (NoV, roughness) texel."""

    inputs = ()
    outputs = (
        Slot(
            "lut",
            SlotKind.STORAGE,
            "rg: glTF scale/bias, ba: seed scale/bias",
            format="rgba16float",
            binding=0,
        ),
    )
    Options = DfgLutOptions
    options: DfgLutOptions

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(SOURCES, "dfg_lut.wgsl")
        self.pipeline = create_compute_pipeline(
            shared.device,
            "dfg lut",
            layout="auto",
            compute={
                "module": module,
                "entry_point": "cs_dfg_lut",
                "constants": {"SAMPLE_COUNT": self.options.sample_count},
            },
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        layout = self.pipeline.get_bind_group_layout(0)
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.io_bind_group(ctx, res, layout))
        w, h = ctx.view.width, ctx.view.height
        cp.dispatch_workgroups((w + 7) // 8, (h + 7) // 8)
        cp.end()


def compute_dfg_lut(shared: SharedResources, size: int, sample_count: int = 1024) -> Any:
    """Run the LUT pass once and return its texture."""
    from froxel.render.frame import FrameContext
    from froxel.render.graph import RenderGraph, View

    graph = RenderGraph()
    graph.add("dfg_lut", DfgLutPass({"sample_count": sample_count}))
    graph.output("lut", "dfg_lut.lut")
    view = View(size, size)
    compiled = graph.compile(shared.device, view, shared)
    encoder = shared.device.create_command_encoder(label="dfg lut")
    ctx = FrameContext(shared.device, encoder, shared, None, view)  # type: ignore[arg-type]
    graph.execute(ctx, compiled)
    shared.device.queue.submit([encoder.finish()])
    return compiled.output("lut")
