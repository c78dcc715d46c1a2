"""Diffuse irradiance cube by convolution of a small source mip (compute): see
shaders/irradiance.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources
from froxel.render.passes.equirect_to_cube import (
    CUBE_LIBRARY,
    CubePassOptions,
    cube_face_slots,
    cube_source_slot,
    dispatch_faces,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


def source_level(cube_size: int, source_size: int) -> int:
    """The mip of a cube whose faces are ``source_size`` texels (or mip 0 if it is smaller)."""
    level = 0
    while (cube_size >> level) > source_size:
        level += 1
    return level


@dataclass(frozen=True)
class IrradianceOptions(CubePassOptions):
    # The source mip that is convolved (source_level(): irradiance is so smooth that 32^2
    # texels a face resolve it; the cost is (output texels) x (6 source_size^2)).
    source_level: int = 0

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.source_level < 0:
            raise ValueError(f"source_level must be >= 0, not {self.source_level}")


class IrradiancePass(Pass):
    uses_scene = False
    uses_view = False
    Options = IrradianceOptions
    options: IrradianceOptions

    def __init__(self, options: IrradianceOptions | dict | None = None) -> None:
        super().__init__(options)
        fmt = self.options.cube_format
        irradiance_in, irradiance_out = cube_face_slots(
            "irradiance", "irradiance E(n) (lux) per face texel", fmt
        )
        self.inputs = (
            cube_source_slot(
                "source",
                "source cube with its box-filtered mip chain",
                fmt,
                mip=self.options.source_level,
            ),
            irradiance_in,
        )
        self.outputs = (irradiance_out,)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "irradiance", [*CUBE_LIBRARY, "irradiance.wgsl"], "cs_irradiance"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        source = res.texture("source")
        if self.options.source_level >= source.mip_level_count:
            raise ValueError(f"source cube has no mip {self.options.source_level}")
        dispatch_faces(self.kernel, ctx, res, res.texture("irradiance").width)
