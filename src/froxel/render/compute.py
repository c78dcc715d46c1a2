"""Compute kernels of a pass: pipelines with layout [scene, view, pass I/O], whose group-2
declarations come from the pass's I/O table."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.gpu.shaders import Source
from froxel.render.scene_gpu.bindings import SCENE_BINDINGS_SOURCE
from froxel.render.view import view_bindings_source

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.graph import Pass, Resources
    from froxel.render.shared import SharedResources

# Library sources every scene-aware kernel starts with: structs, common maths, the generated
# declarations of groups 0 (scene) and 1 (view), and helpers over them.
SCENE_LIBRARY: tuple[Source, ...] = (
    "generated/layouts.wgsl",
    "common.wgsl",
    SCENE_BINDINGS_SOURCE,
    view_bindings_source(),
    "scene.wgsl",
)

# What shading kernels add on top: BRDF (with the extensions' lobes), lights, surfaces
# (surface_at), the scene's triangles from compute (fetch, interpolation, ray-differential UV
# gradients), ray tracing against the scene's BVH, and the shadow hook of direct light (which
# may trace rays). WGSL declarations may come in any order, so each file can call the ones
# after it.
SHADING_LIBRARY: tuple[Source, ...] = (
    *SCENE_LIBRARY,
    "brdf.wgsl",
    "brdf_ext.wgsl",
    "lights.wgsl",
    "shading.wgsl",
    "ibl.wgsl",
    "surface.wgsl",
    "scene_geometry.wgsl",
    "random.wgsl",
    "ray_tracing.wgsl",
    "shadows.wgsl",
)

# Material evaluation (surface_at) for raster and compute passes.
SURFACE_LIBRARY: tuple[Source, ...] = SHADING_LIBRARY

# The scene's triangles and rays from compute.
GEOMETRY_LIBRARY: tuple[Source, ...] = SHADING_LIBRARY


class ComputeKernel:
    """One compute entry point of ``pass_``; its sources get the pass's I/O declarations."""

    def __init__(
        self,
        shared: SharedResources,
        pass_: Pass,
        label: str,
        sources: Sequence[Source],
        entry: str,
        constants: Mapping[str, float | int | bool] | None = None,
    ) -> None:
        self.pass_ = pass_
        module = shared.shaders.module([*sources, pass_.io_source()], label)
        self.pipeline = create_compute_pipeline(
            shared.device,
            label,
            layout=pass_.pipeline_layout(shared),
            compute={"module": module, "entry_point": entry, "constants": dict(constants or {})},
        )

    def dispatch(
        self,
        cp: Any,
        ctx: FrameContext,
        res: Resources,
        x: int,
        y: int = 1,
        z: int = 1,
        *,
        view: int = 0,
    ) -> None:
        """Dispatch x * y * z workgroups with groups 0-2 bound (``view``: index in the frame's
        view set)."""
        cp.set_pipeline(self.pipeline)
        self.pass_.bind(cp, ctx, res, view)
        cp.dispatch_workgroups(max(1, x), max(1, y), max(1, z))

    def run(
        self, ctx: FrameContext, res: Resources, x: int, y: int = 1, z: int = 1, *, view: int = 0
    ) -> None:
        """One timed compute pass with one dispatch (``view``: index in the frame's views)."""
        cp = ctx.compute_pass()
        self.dispatch(cp, ctx, res, x, y, z, view=view)
        cp.end()

    def run_per_pixel(self, ctx: FrameContext, res: Resources, *, view: int = 0) -> None:
        """One timed compute pass with an 8x8 workgroup per block of the frame's pixels."""
        self.run(ctx, res, (ctx.extent.width + 7) // 8, (ctx.extent.height + 7) // 8, view=view)
