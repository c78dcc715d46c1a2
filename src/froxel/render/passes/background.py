"""Background: the environment, a colour or transparency where no surface was drawn (compute):
see shaders/background.wgsl. Behind an MSAA-resolved image (``coverage``) it also fills the
uncovered part of edge pixels (shaders/background_msaa.wgsl)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.render.compute import SHADING_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


DEPTH_LOADS = {"depth32float": "scene_depth_texture.wgsl", "r32float": "scene_depth_float.wgsl"}
# The brightest value each radiance format holds (float16's largest; float32's, about).
RADIANCE_MAX = {"rgba16float": 65504.0, "rgba32float": 3.0e38}


@dataclass(frozen=True)
class BackgroundOptions(ShadingOptions):
    # The depth input: a depth texture, or an r32float one (written by a compute pass).
    depth_format: Literal["depth32float", "r32float"] = "depth32float"
    # The radiance's alpha is the pixel's coverage (an MSAA resolve): composite by it. The
    # radiance is then read and written anew, instead of written in place where depth is 0.
    coverage: bool = False


class BackgroundPass(Pass):
    Options = BackgroundOptions
    options: BackgroundOptions

    def __init__(self, options: BackgroundOptions | ShadingOptions | dict | None = None) -> None:
        if isinstance(options, ShadingOptions) and not isinstance(options, BackgroundOptions):
            options = BackgroundOptions(**options.to_dict())
        super().__init__(options)
        fmt = self.options.hdr_format
        depth = Slot(
            "depth",
            SlotKind.SAMPLED,
            "reversed-Z depth (0 = nothing drawn)",
            format=self.options.depth_format,
            var="depth_texture",
        )
        if self.options.coverage:
            self.inputs = (
                depth,
                Slot("radiance", SlotKind.SAMPLED, "resolved radiance, alpha = coverage",
                     format=fmt, var="surfaces"),
            )  # fmt: skip
            self.outputs = (
                Slot("radiance", SlotKind.STORAGE, "pre-exposed radiance with the background",
                     format=fmt),
            )  # fmt: skip
            return
        self.inputs = (
            depth,
            # Bound through the in-out output row.
            Slot("radiance", SlotKind.STORAGE, "pre-exposed radiance of the surfaces", format=fmt),
        )
        self.outputs = (
            Slot(
                "radiance",
                SlotKind.STORAGE,
                "pre-exposed radiance with the background",
                format=fmt,
                inout=True,
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        coverage = self.options.coverage
        self.kernel = ComputeKernel(
            shared,
            self,
            f"background {self.options.hdr_format}",
            [
                *SHADING_LIBRARY,
                "cubemap.wgsl",
                DEPTH_LOADS[self.options.depth_format],
                "background_radiance.wgsl",
                "background.wgsl",
                *(["background_msaa.wgsl"] if coverage else []),
            ],
            "cs_background_coverage" if coverage else "cs_background",
            {"RADIANCE_MAX": RADIANCE_MAX[self.options.hdr_format]},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
