"""One mip of a cube map from the mip above it by 2x2 box filtering (compute): see
cube_downsample.wgsl. The precomputation graph has one node per level; the prefilter and
irradiance passes read the chain (source-mip selection)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources
from froxel.render.passes.equirect_to_cube import (
    CubePassOptions,
    cube_face_slots,
    cube_source_slot,
    dispatch_faces,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


@dataclass(frozen=True)
class CubeMipOptions(CubePassOptions):
    level: int = 1  # the mip written (from level - 1)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.level < 1:
            raise ValueError(f"level must be >= 1, not {self.level}")


class CubeMipPass(Pass):
    uses_scene = False
    uses_view = False
    Options = CubeMipOptions
    options: CubeMipOptions

    def __init__(self, options: CubeMipOptions | dict | None = None) -> None:
        super().__init__(options)
        level, fmt = self.options.level, self.options.cube_format
        _, cube_out = cube_face_slots("cube", f"the same cube, mip {level} filled", fmt, mip=level)
        self.inputs = (
            cube_source_slot(
                "cube", f"the cube with mip {level - 1} written", fmt, var="source", mip=level - 1
            ),
        )
        self.outputs = (dataclasses.replace(cube_out, var="destination"),)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "cube downsample", ["cube_downsample.wgsl"], "cs_cube_downsample"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        size = max(1, res.texture("cube").width >> self.options.level)
        dispatch_faces(self.kernel, ctx, res, size)
