"""Debug views of the G-buffer: its layers decoded to float (shaders/gbuffer_debug.wgsl), and
the number of lights each pixel's tile or cluster lists (shaders/light_count.wgsl)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from froxel.render.compute import SCENE_LIBRARY, SHADING_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.background import DEPTH_LOADS
from froxel.render.passes.gbuffer import GBUFFER_FORMAT
from froxel.render.passes.light_lists import list_inputs

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

_F32 = "rgba32float"
_DEPTH = Slot(
    "depth", SlotKind.SAMPLED, "reversed-Z depth", format="depth32float", var="depth_texture"
)

GBUFFER_LAYERS = ("albedo_metallic", "normal_roughness", "position_depth", "emissive_occlusion")


class GBufferDebugPass(Pass):
    inputs = (
        _DEPTH,
        Slot("gbuffer", SlotKind.SAMPLED, "packed surface", format=GBUFFER_FORMAT),
    )
    outputs = (
        Slot(
            "albedo_metallic",
            SlotKind.STORAGE,
            "decoded base colour, metallic",
            format=_F32,
        ),
        Slot(
            "normal_roughness",
            SlotKind.STORAGE,
            "decoded normal, roughness",
            format=_F32,
        ),
        Slot(
            "position_depth",
            SlotKind.STORAGE,
            "world position from depth, view depth",
            format=_F32,
        ),
        Slot(
            "emissive_occlusion",
            SlotKind.STORAGE,
            "decoded emission, occlusion",
            format=_F32,
        ),
    )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "g-buffer debug",
            [*SHADING_LIBRARY, "packing.wgsl", "gbuffer_codec.wgsl", "gbuffer_debug.wgsl"],
            "cs_gbuffer_debug",
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)


@dataclass(frozen=True)
class LightCountOptions(PassOptions):
    depth_format: Literal["depth32float", "r32float"] = "depth32float"


class LightCountPass(Pass):
    Options = LightCountOptions
    options: LightCountOptions
    outputs = (
        Slot(
            "light_count",
            SlotKind.STORAGE,
            "lights in the pixel's list",
            format="r32float",
        ),
    )

    def __init__(self, options: LightCountOptions | dict | None = None) -> None:
        super().__init__(options)
        depth = dataclasses.replace(_DEPTH, format=self.options.depth_format)
        self.inputs = (depth, *(s for s in list_inputs() if s.name != "cell_lights"))

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "light count",
            [
                *SCENE_LIBRARY,
                "light_grid.wgsl",
                DEPTH_LOADS[self.options.depth_format],
                "light_count.wgsl",
            ],
            "cs_light_count",
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)
