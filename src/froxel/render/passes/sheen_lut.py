"""The sheen albedo LUT of KHR_materials_sheen (compute): see shaders/sheen_lut.wgsl.

The layered material scales the base under a sheen by 1 - max(sheen colour) E, with E the
sheen lobe's directional albedo at (NoV, sheen roughness); this pass tabulates E once, as the
split-sum LUT pass (dfg_lut.py) tabulates the GGX lobe. Wiring it into the shared resources and
the shading is the render core's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

# The shader files of the LUT, in composition order.
SOURCES = ("common.wgsl", "brdf.wgsl", "brdf_ext.wgsl", "sheen_lut.wgsl")


@dataclass(frozen=True)
class SheenLutOptions(PassOptions):
    sample_grid: int = 64  # the quadrature's (cos theta_L, phi) grid is sample_grid^2


class SheenLutPass(Pass):
    """Integrates the Charlie sheen lobe over the hemisphere for every (NoV, roughness) texel."""

    inputs = ()
    outputs = (
        Slot(
            "lut",
            SlotKind.STORAGE,
            "r: directional albedo of a white sheen",
            format="rgba16float",
            binding=0,
        ),
    )
    Options = SheenLutOptions
    options: SheenLutOptions

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(SOURCES, "sheen_lut.wgsl")
        self.pipeline = create_compute_pipeline(
            shared.device,
            "sheen lut",
            layout="auto",
            compute={
                "module": module,
                "entry_point": "cs_sheen_lut",
                "constants": {"SAMPLE_GRID": self.options.sample_grid},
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


def compute_sheen_lut(shared: SharedResources, size: int, sample_grid: int = 64) -> Any:
    """Run the LUT pass once and return its texture (size x size)."""
    from froxel.render.frame import FrameContext
    from froxel.render.graph import RenderGraph, View

    graph = RenderGraph()
    graph.add("sheen_lut", SheenLutPass({"sample_grid": sample_grid}))
    graph.output("lut", "sheen_lut.lut")
    view = View(size, size)
    compiled = graph.compile(shared.device, view, shared)
    encoder = shared.device.create_command_encoder(label="sheen lut")
    ctx = FrameContext(shared.device, encoder, shared, None, view)  # type: ignore[arg-type]
    graph.execute(ctx, compiled)
    shared.device.queue.submit([encoder.finish()])
    return compiled.output("lut")
