"""Diffuse irradiance cube by convolution of a small source mip (compute): see
shaders/irradiance.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.cube_mips import face_view
from froxel.render.passes.equirect_to_cube import CUBE_FORMAT

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


@dataclass(frozen=True)
class IrradianceOptions(PassOptions):
    # Face size of the source mip that is convolved: irradiance is so smooth that 32^2 texels
    # a face resolve it; the cost is (output texels) x (6 source_size^2).
    source_size: int = 32

    def __post_init__(self) -> None:
        if self.source_size < 1 or self.source_size & (self.source_size - 1):
            raise ValueError(f"source_size must be a power of two, not {self.source_size}")


def source_level(cube_size: int, source_size: int) -> int:
    """The mip of a cube whose faces are ``source_size`` texels (or mip 0 if it is smaller)."""
    level = 0
    while (cube_size >> level) > source_size:
        level += 1
    return level


class IrradiancePass(Pass):
    inputs = (
        Slot(
            "source",
            SlotKind.SAMPLED,
            "source cube with its box-filtered mip chain",
            format=CUBE_FORMAT,
            binding=0,
            layers=6,
        ),
    )
    outputs = (
        Slot(
            "irradiance",
            SlotKind.STORAGE,
            "irradiance E(n) (lux) per face texel",
            format=CUBE_FORMAT,
            binding=1,
            layers=6,
        ),
    )
    Options = IrradianceOptions
    options: IrradianceOptions

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(
            ["generated/layouts.wgsl", "common.wgsl", "cubemap.wgsl", "irradiance.wgsl"],
            "irradiance.wgsl",
        )
        self.pipeline = create_compute_pipeline(
            shared.device,
            "irradiance",
            layout="auto",
            compute={"module": module, "entry_point": "cs_irradiance"},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        source = res.texture("source")
        level = source_level(source.width, self.options.source_size)
        if level >= source.mip_level_count:
            raise ValueError(f"source cube has no mip of {self.options.source_size} texels")
        size = res.texture("irradiance").width
        bind = ctx.device.create_bind_group(
            layout=self.pipeline.get_bind_group_layout(0),
            entries=[
                {"binding": self.inputs[0].binding, "resource": face_view(source, level)},
                {"binding": self.outputs[0].binding, "resource": res.view("irradiance")},
            ],
        )
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, bind)
        cp.dispatch_workgroups((size + 7) // 8, (size + 7) // 8, 6)
        cp.end()
