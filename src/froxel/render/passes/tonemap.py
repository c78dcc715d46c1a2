"""Exposure-scaled HDR radiance to display sRGB (compute): tone mapping (shaders/tonemap.wgsl),
the auto-exposure's metered scale when it runs, and a colour-grading 3D LUT (docs/camera.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

TONEMAPPERS = {"none": 0, "aces": 1, "neutral": 2, "agx": 3}
AGX_LOOKS = {"base": 0, "punchy": 1, "golden": 2}
LUT_FORMAT = "rgba16float"

# The colour-grading LUT as the renderer imports it into a graph (the import names the
# techniques' edges use): a 3D texture and its TonemapParams.
LUT_IMPORT = "color_lut"
LUT_PARAMS_IMPORT = "color_lut_params"
LUT_SLOT = Slot("value", SlotKind.SAMPLED, "colour-grading LUT", format=LUT_FORMAT, dimension="3d")
LUT_PARAMS_SLOT = Slot("value", SlotKind.UNIFORM, "the LUT's domain", wgsl_type="TonemapParams")


@dataclass(frozen=True)
class TonemapOptions(PassOptions):
    tonemap: Literal["aces", "neutral", "agx", "none"] = "aces"
    look: Literal["base", "punchy", "golden"] = "base"  # AgX's looks
    grading: bool = False  # a colour-grading LUT is connected
    auto_exposure: bool = False  # the auto-exposure's state is connected

    def __post_init__(self) -> None:
        if self.tonemap not in TONEMAPPERS:
            raise ValueError(
                f"tonemap must be one of {', '.join(TONEMAPPERS)}, not {self.tonemap!r}"
            )
        if self.look not in AGX_LOOKS:
            raise ValueError(f"look must be one of {', '.join(AGX_LOOKS)}, not {self.look!r}")


class TonemapPass(Pass):
    uses_scene = False
    uses_view = False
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

    def __init__(self, options: TonemapOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        inputs = [Slot("hdr", SlotKind.SAMPLED, "pre-exposed linear radiance")]
        if o.auto_exposure:
            inputs.append(
                Slot(
                    "exposure",
                    SlotKind.BUFFER,
                    "the auto-exposure's state",
                    wgsl_type="ExposureState",
                    var="exposure_state",
                )
            )
        if o.grading:
            inputs += [
                Slot("lut", SlotKind.SAMPLED, "colour-grading LUT", format=LUT_FORMAT,
                     dimension="3d"),
                Slot("lut_params", SlotKind.UNIFORM, "the LUT's domain",
                     wgsl_type="TonemapParams"),
                Slot("lut_sampler", SlotKind.SAMPLER, "trilinear, clamped"),
            ]  # fmt: skip
        self.inputs = tuple(inputs)

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        self.kernel = ComputeKernel(
            shared,
            self,
            "tonemap",
            [
                "generated/layouts.wgsl",
                "common.wgsl",
                "tonemap.wgsl",
                "exposure_metered.wgsl" if o.auto_exposure else "exposure_fixed.wgsl",
                "grading_lut.wgsl" if o.grading else "grading_none.wgsl",
                "tonemap_pass.wgsl",
            ],
            "cs_tonemap",
            {"TONEMAP": TONEMAPPERS[o.tonemap], "AGX_LOOK": AGX_LOOKS[o.look]},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
