"""A render-graph texture mapped to display colour (compute): see shaders/debug_view.wgsl.

The viewer runs it on a graph output (a surface AOV, a G-buffer target, a light-count map) and
presents its ``display`` output like the tonemapped image. Every option is a WGSL ``override``:
a view is chosen rarely and the pipeline is rebuilt then; nothing changes per frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

MAPPINGS = {"color": 0, "signed": 1, "depth": 2, "scalar": 3, "heat": 4}


@dataclass(frozen=True)
class DebugViewOptions(PassOptions):
    mapping: Literal["color", "signed", "depth", "scalar", "heat"] = "color"
    channel: int = 0  # which component depth, scalar and heat read
    scale: float = 1.0  # colour/scalar gain, depth half-grey distance, heat full-scale value
    source_format: str = "rgba32float"  # the source texture's format (float or uint)

    def __post_init__(self) -> None:
        if self.mapping not in MAPPINGS:
            raise ValueError(f"mapping must be one of {', '.join(MAPPINGS)}, not {self.mapping!r}")
        if not 0 <= self.channel <= 3:
            raise ValueError(f"channel must be 0..3, not {self.channel}")
        if not self.scale > 0:
            raise ValueError(f"scale must be positive, not {self.scale}")
        if self.source_format.startswith("depth") or self.source_format.endswith("sint"):
            raise ValueError(f"cannot show a {self.source_format} texture")


class DebugViewPass(Pass):
    uses_scene = False
    uses_view = False
    Options = DebugViewOptions
    options: DebugViewOptions
    outputs = (
        Slot(
            "display",
            SlotKind.STORAGE,
            "sRGB-encoded display colour of the source",
            format="rgba8unorm",
        ),
    )

    def __init__(self, options: DebugViewOptions | dict[str, object] | None = None) -> None:
        super().__init__(options)
        self.inputs = (
            Slot(
                "source",
                SlotKind.SAMPLED,
                "the texture to show (any float or uint format)",
                format=self.options.source_format,
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        self.kernel = ComputeKernel(
            shared,
            self,
            f"debug view {o.mapping}",
            ["common.wgsl", "debug_view.wgsl"],
            "cs_debug_view",
            {"MAPPING": MAPPINGS[o.mapping], "CHANNEL": o.channel, "SCALE": o.scale},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
