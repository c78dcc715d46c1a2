"""Exposure-scaled HDR radiance to display sRGB (compute): see shaders/tonemap.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.render.compute import ComputeKernel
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
    uses_scene = False
    uses_view = False
    inputs = (Slot("hdr", SlotKind.SAMPLED, "pre-exposed linear radiance"),)
    outputs = (
        Slot(
            "ldr",
            SlotKind.STORAGE,
            "sRGB-encoded display colour, alpha = coverage",
            format="rgba8unorm",
        ),
    )
    Options = TonemapOptions
    options: TonemapOptions

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "tonemap",
            ["common.wgsl", "tonemap.wgsl", "tonemap_pass.wgsl"],
            "cs_tonemap",
            {"TONEMAP": TONEMAPPERS[self.options.tonemap]},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
