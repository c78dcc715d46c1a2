"""Equirectangular map -> mip 0 of a cube map (compute): see shaders/equirect_to_cube.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

CUBE_FORMAT = "rgba16float"


@dataclass(frozen=True)
class EquirectToCubeOptions(PassOptions):
    supersample: int = 1  # taps per cube texel along each axis

    def __post_init__(self) -> None:
        if not 1 <= self.supersample <= 16:
            raise ValueError(f"supersample must be in 1..16, not {self.supersample}")


class EquirectToCubePass(Pass):
    inputs = (
        Slot(
            "equirect",
            SlotKind.SAMPLED,
            "linear radiance, equirectangular (read with textureLoad)",
            format="rgba32float",
            binding=0,
        ),
    )
    outputs = (
        Slot(
            "cube",
            SlotKind.STORAGE,
            "mip 0 of the source cube, as a 2d-array view of its six faces",
            format=CUBE_FORMAT,
            binding=1,
            layers=6,
        ),
    )
    Options = EquirectToCubeOptions
    options: EquirectToCubeOptions

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(
            ["generated/layouts.wgsl", "common.wgsl", "cubemap.wgsl", "equirect_to_cube.wgsl"],
            "equirect_to_cube.wgsl",
        )
        self.pipeline = create_compute_pipeline(
            shared.device,
            "equirect to cube",
            layout="auto",
            compute={
                "module": module,
                "entry_point": "cs_equirect_to_cube",
                "constants": {"SUPERSAMPLE": self.options.supersample},
            },
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        size = res.texture("cube").width
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.io_bind_group(ctx, res, self.pipeline.get_bind_group_layout(0)))
        cp.dispatch_workgroups((size + 7) // 8, (size + 7) // 8, 6)
        cp.end()
