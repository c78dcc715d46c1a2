"""The split-sum BRDF integration LUT (compute): see shaders/dfg_lut.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.render.compute import ComputeKernel
from froxel.render.frame import FrameContext
from froxel.render.graph import Pass, PassOptions, RenderGraph, Resources, Sizes, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.gpu.timers import GpuTimer
    from froxel.render.shared import SharedResources

# The shader files of the LUT, in composition order (their text keys the LUT's disk cache).
SOURCES = ("common.wgsl", "brdf.wgsl", "sampling.wgsl", "dfg_lut.wgsl")
LUT_FORMAT = "rgba16float"


@dataclass(frozen=True)
class DfgLutOptions(PassOptions):
    sample_count: int = 1024
    size: int = 128


class DfgLutPass(Pass):
    """Integrates the specular BRDF over the hemisphere for every (NoV, roughness) texel."""

    uses_scene = False
    uses_view = False
    Options = DfgLutOptions
    options: DfgLutOptions

    def __init__(self, options: DfgLutOptions | dict | None = None) -> None:
        super().__init__(options)
        n = self.options.size
        self.outputs = (
            Slot(
                "lut",
                SlotKind.STORAGE,
                "rg: glTF scale/bias, ba: seed scale/bias",
                format=LUT_FORMAT,
                size=(n, n),
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "dfg lut",
            SOURCES,
            "cs_dfg_lut",
            {"SAMPLE_COUNT": self.options.sample_count},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        n = self.options.size
        self.kernel.run(ctx, res, (n + 7) // 8, (n + 7) // 8)


def compute_dfg_lut(
    shared: SharedResources, size: int, sample_count: int = 1024, timer: GpuTimer | None = None
) -> Any:
    """Run the LUT pass once and return its texture (the graph's resources stay with it)."""
    graph = RenderGraph()
    graph.add("dfg_lut", DfgLutPass({"sample_count": sample_count, "size": size}))
    graph.output("lut", "dfg_lut.lut")
    sizes = Sizes(size, size)
    compiled = graph.compile(shared.device, sizes, shared)
    encoder = shared.device.create_command_encoder(label="dfg lut")
    graph.execute(FrameContext(shared.device, encoder, shared, sizes, timer=timer), compiled)
    if timer is not None:
        timer.resolve(encoder)
    shared.device.queue.submit([encoder.finish()])
    return compiled.output("lut")
