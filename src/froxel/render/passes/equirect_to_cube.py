"""Equirectangular map -> mip 0 of a cube map (compute): see shaders/equirect_to_cube.wgsl."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

CUBE_FORMAT = "rgba16float"

# Shader files of the precomputation before each pass's own (their text keys the caches).
CUBE_LIBRARY = ("generated/layouts.wgsl", "common.wgsl", "cubemap.wgsl")


def cube_face_slots(name: str, description: str, *, mip: int = 0) -> tuple[Slot, Slot]:
    """The input and in-out output rows of a pass that writes one mip of an imported cube
    (as a 2d-array of its faces)."""
    row = Slot(
        name,
        SlotKind.STORAGE,
        description,
        format=CUBE_FORMAT,
        dimension="2d-array",
        layers=6,
        mip=mip,
    )
    return row, dataclasses.replace(row, inout=True)


def dispatch_faces(kernel: ComputeKernel, ctx: FrameContext, res: Resources, size: int) -> None:
    """8x8 texels of all six faces of a ``size`` cube mip per workgroup."""
    kernel.run(ctx, res, (size + 7) // 8, (size + 7) // 8, 6)


@dataclass(frozen=True)
class EquirectToCubeOptions(PassOptions):
    supersample: int = 1  # taps per cube texel along each axis

    def __post_init__(self) -> None:
        if not 1 <= self.supersample <= 16:
            raise ValueError(f"supersample must be in 1..16, not {self.supersample}")


class EquirectToCubePass(Pass):
    uses_scene = False
    uses_view = False
    Options = EquirectToCubeOptions
    options: EquirectToCubeOptions

    def __init__(self, options: EquirectToCubeOptions | dict | None = None) -> None:
        super().__init__(options)
        cube_in, cube_out = cube_face_slots("cube", "mip 0 of the source cube")
        self.inputs = (
            Slot(
                "equirect",
                SlotKind.SAMPLED,
                "linear radiance, equirectangular (read with textureLoad)",
                format="rgba32float",
            ),
            cube_in,
        )
        self.outputs = (cube_out,)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "equirect to cube",
            [*CUBE_LIBRARY, "equirect_to_cube.wgsl"],
            "cs_equirect_to_cube",
            {"SUPERSAMPLE": self.options.supersample},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        dispatch_faces(self.kernel, ctx, res, res.texture("cube").width)
