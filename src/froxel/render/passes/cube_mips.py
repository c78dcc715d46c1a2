"""The mip chain of a cube map by 2x2 box filtering (compute): see cube_downsample.wgsl."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.equirect_to_cube import CUBE_FORMAT

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


def face_view(texture: Any, level: int) -> Any:
    """The six faces of one mip level as a 2d-array view."""
    return texture.create_view(dimension="2d-array", base_mip_level=level, mip_level_count=1)


class CubeMipsPass(Pass):
    """Fills mips 1.. of a cube from mip 0; the prefilter pass reads them (source-mip
    selection) and so does the irradiance pass."""

    inputs = (
        Slot(
            "cube",
            SlotKind.SAMPLED,
            "cube with mip 0 written; level n - 1 is read to make level n",
            format=CUBE_FORMAT,
            binding=0,
            layers=6,
        ),
    )
    outputs = (
        Slot(
            "cube",
            SlotKind.STORAGE,
            "the same cube, every mip filled",
            format=CUBE_FORMAT,
            binding=1,
            layers=6,
            inout=True,
        ),
    )

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(["cube_downsample.wgsl"], "cube_downsample.wgsl")
        self.pipeline = create_compute_pipeline(
            shared.device,
            "cube downsample",
            layout="auto",
            compute={"module": module, "entry_point": "cs_cube_downsample"},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        cube = res.texture("cube")
        layout = self.pipeline.get_bind_group_layout(0)
        source, target = self.inputs[0].binding, self.outputs[0].binding
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        for level in range(1, cube.mip_level_count):
            bind = ctx.device.create_bind_group(
                layout=layout,
                entries=[
                    {"binding": source, "resource": face_view(cube, level - 1)},
                    {"binding": target, "resource": face_view(cube, level)},
                ],
            )
            size = max(1, cube.width >> level)
            cp.set_bind_group(0, bind)
            cp.dispatch_workgroups((size + 7) // 8, (size + 7) // 8, 6)
        cp.end()
