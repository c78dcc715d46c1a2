"""Equirectangular map -> mip 0 of a cube map (compute): see shaders/equirect_to_cube.wgsl."""

from __future__ import annotations

import dataclasses
from collections.abc import Collection
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.scene.environment import HALF_MAX, MAX_RADIANCE

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

# Environment cubes: float32 where the device filters it, so a sunny HDR keeps its energy
# (float16 stops at 65504 and cut 8-16 % of such a map); float16 elsewhere (clipped, warned).
CUBE_FORMATS = ("rgba32float", "rgba16float")
CUBE_MAX = {"rgba32float": MAX_RADIANCE, "rgba16float": HALF_MAX}  # the radiance a cube holds

# Shader files of the precomputation before each pass's own (their text keys the caches).
CUBE_LIBRARY = ("generated/layouts.wgsl", "common.wgsl", "cubemap.wgsl")


def cube_format(features: Collection[str]) -> str:
    """The cube format of a device with these features."""
    return CUBE_FORMATS[0] if "float32-filterable" in features else CUBE_FORMATS[1]


@dataclass(frozen=True)
class CubePassOptions(PassOptions):
    """Options of every pass that reads or writes an environment cube."""

    cube_format: str = CUBE_FORMATS[0]

    def __post_init__(self) -> None:
        if self.cube_format not in CUBE_FORMATS:
            raise ValueError(f"cube_format must be one of {CUBE_FORMATS}, not {self.cube_format}")


def cube_source_slot(name: str, description: str, fmt: str, **fields: Any) -> Slot:
    """A sampled cube input (filtered: float32 cubes need float32-filterable)."""
    return Slot(name, SlotKind.SAMPLED, description, format=fmt, filterable=True, layers=6,
                **{"dimension": "2d-array", **fields})  # fmt: skip


def cube_face_slots(name: str, description: str, fmt: str, *, mip: int = 0) -> tuple[Slot, Slot]:
    """The input and in-out output rows of a pass that writes one mip of an imported cube
    (as a 2d-array of its faces)."""
    row = Slot(
        name,
        SlotKind.STORAGE,
        description,
        format=fmt,
        dimension="2d-array",
        layers=6,
        mip=mip,
    )
    return row, dataclasses.replace(row, inout=True)


def dispatch_faces(kernel: ComputeKernel, ctx: FrameContext, res: Resources, size: int) -> None:
    """8x8 texels of all six faces of a ``size`` cube mip per workgroup."""
    kernel.run(ctx, res, (size + 7) // 8, (size + 7) // 8, 6)


@dataclass(frozen=True)
class EquirectToCubeOptions(CubePassOptions):
    supersample: int = 1  # taps per cube texel along each axis

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 1 <= self.supersample <= 16:
            raise ValueError(f"supersample must be in 1..16, not {self.supersample}")


class EquirectToCubePass(Pass):
    uses_scene = False
    uses_view = False
    Options = EquirectToCubeOptions
    options: EquirectToCubeOptions

    def __init__(self, options: EquirectToCubeOptions | dict | None = None) -> None:
        super().__init__(options)
        cube_in, cube_out = cube_face_slots(
            "cube", "mip 0 of the source cube", self.options.cube_format
        )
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
            {
                "SUPERSAMPLE": self.options.supersample,
                "CUBE_MAX": CUBE_MAX[self.options.cube_format],
            },
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        dispatch_faces(self.kernel, ctx, res, res.texture("cube").width)
