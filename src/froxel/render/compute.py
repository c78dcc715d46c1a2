"""Compute kernels that see the scene (group 0) and a pass's I/O table (group 1)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.gpu.shaders import Source
from froxel.render.shared import SharedResources

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext

# Library files every scene-aware kernel starts with.
SCENE_LIBRARY: tuple[str, ...] = (
    "generated/layouts.wgsl",
    "common.wgsl",
    "scene_bindings.wgsl",
)

# What shading kernels add on top: BRDF, lights, surfaces.
SHADING_LIBRARY: tuple[str, ...] = (
    *SCENE_LIBRARY,
    "brdf.wgsl",
    "lights.wgsl",
    "shading.wgsl",
    "ibl.wgsl",
)


class ComputeKernel:
    """One compute entry point with layout [scene, io]."""

    def __init__(
        self,
        shared: SharedResources,
        label: str,
        sources: Sequence[Source],
        entry: str,
        io_layout: Any,
        constants: Mapping[str, float | int | bool] | None = None,
    ) -> None:
        self.shared = shared
        module = shared.shaders.module(list(sources), label)
        layout = shared.device.create_pipeline_layout(
            bind_group_layouts=[shared.scene_layout, io_layout]
        )
        self.pipeline = create_compute_pipeline(
            shared.device,
            label,
            layout=layout,
            compute={"module": module, "entry_point": entry, "constants": dict(constants or {})},
        )

    def dispatch(
        self, cp: Any, scene_group: Any, io_group: Any, x: int, y: int = 1, z: int = 1
    ) -> None:
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, scene_group)
        cp.set_bind_group(1, io_group)
        cp.dispatch_workgroups(max(1, x), max(1, y), max(1, z))

    def run_per_pixel(self, ctx: FrameContext, io_group: Any) -> None:
        """One timed compute pass with an 8x8 workgroup per block of the view's pixels."""
        cp = ctx.compute_pass()
        self.dispatch(
            cp,
            ctx.scene.bind_group,
            io_group,
            (ctx.view.width + 7) // 8,
            (ctx.view.height + 7) // 8,
        )
        cp.end()
