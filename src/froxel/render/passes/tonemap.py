"""Exposure-scaled HDR radiance to display sRGB (compute): see shaders/tonemap.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

TONEMAPPERS = {"none": 0, "aces": 1, "neutral": 2}


@dataclass(frozen=True)
class TonemapOptions(PassOptions):
    tonemap: Literal["aces", "neutral", "none"] = "aces"

    def __post_init__(self) -> None:
        if self.tonemap not in TONEMAPPERS:
            raise ValueError(
                f"tonemap must be one of {', '.join(TONEMAPPERS)}, not {self.tonemap!r}"
            )


class TonemapPass(Pass):
    inputs = (Slot("hdr", SlotKind.SAMPLED, "pre-exposed linear radiance", binding=0),)
    outputs = (
        Slot(
            "ldr",
            SlotKind.STORAGE,
            "sRGB-encoded display colour, alpha = coverage",
            format="rgba8unorm",
            binding=1,
        ),
    )
    Options = TonemapOptions
    options: TonemapOptions

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(["common.wgsl", "tonemap.wgsl"], "tonemap.wgsl")
        self.pipeline = create_compute_pipeline(
            shared.device,
            "tonemap",
            layout="auto",
            compute={
                "module": module,
                "entry_point": "cs_tonemap",
                "constants": {"TONEMAP": TONEMAPPERS[self.options.tonemap]},
            },
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.io_bind_group(ctx, res, self.pipeline.get_bind_group_layout(0)))
        cp.dispatch_workgroups((ctx.view.width + 7) // 8, (ctx.view.height + 7) // 8)
        cp.end()
