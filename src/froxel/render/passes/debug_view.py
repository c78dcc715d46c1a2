"""A render-graph texture mapped to display colour (compute): see shaders/debug_view.wgsl.

The viewer runs it on a graph output (a surface AOV, a G-buffer target, a light-count map) and
presents its ``display`` output like the tonemapped image. Every option is a WGSL ``override``:
a view is chosen rarely and the pipeline is rebuilt then; nothing changes per frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

MAPPINGS = {"color": 0, "signed": 1, "depth": 2, "scalar": 3, "heat": 4}
SampleKind = Literal["float", "uint"]


@dataclass(frozen=True)
class DebugViewOptions(PassOptions):
    mapping: Literal["color", "signed", "depth", "scalar", "heat"] = "color"
    channel: int = 0  # which component depth, scalar and heat read
    scale: float = 1.0  # colour/scalar gain, depth half-grey distance, heat full-scale value
    sample_kind: SampleKind = "float"  # the source texture's sample type

    def __post_init__(self) -> None:
        if self.mapping not in MAPPINGS:
            raise ValueError(f"mapping must be one of {', '.join(MAPPINGS)}, not {self.mapping!r}")
        if not 0 <= self.channel <= 3:
            raise ValueError(f"channel must be 0..3, not {self.channel}")
        if not self.scale > 0:
            raise ValueError(f"scale must be positive, not {self.scale}")
        if self.sample_kind not in ("float", "uint"):
            raise ValueError(f"sample_kind must be float or uint, not {self.sample_kind!r}")


class DebugViewPass(Pass):
    Options = DebugViewOptions
    options: DebugViewOptions
    outputs = (
        Slot(
            "display",
            SlotKind.STORAGE,
            "sRGB-encoded display colour of the source",
            format="rgba8unorm",
            binding=1,
        ),
    )

    def __init__(self, options: DebugViewOptions | dict[str, object] | None = None) -> None:
        super().__init__(options)
        uint = self.options.sample_kind == "uint"
        # Float and unsigned textures bind differently, so each kind has its own binding.
        self.inputs = (
            Slot(
                "source",
                SlotKind.SAMPLED,
                "the texture to show (any float or uint format)",
                binding=2 if uint else 0,
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(["common.wgsl", "debug_view.wgsl"], "debug_view.wgsl")
        o = self.options
        self.pipeline = create_compute_pipeline(
            shared.device,
            f"debug view {o.mapping}",
            layout="auto",
            compute={
                "module": module,
                "entry_point": "cs_debug_view_uint" if o.sample_kind == "uint" else "cs_debug_view",
                "constants": {
                    "MAPPING": MAPPINGS[o.mapping],
                    "CHANNEL": o.channel,
                    "SCALE": o.scale,
                },
            },
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.io_bind_group(ctx, res, self.pipeline.get_bind_group_layout(0)))
        cp.dispatch_workgroups((ctx.view.width + 7) // 8, (ctx.view.height + 7) // 8)
        cp.end()
