"""The shadow maps of a frame: each planned tile (render/shadows.py) drawn depth-only from its
light view into the renderer's shadow textures (render/scene_gpu/shadow_maps.py).

The tiles come from the GPU scene (``GpuScene.shadow_layers``, only those whose signature
changed); one render pass per texture layer, a viewport per tile. Their views are culled on
the GPU first, all in one compute pass (shaders/shadow_cull.wgsl: the casters whose bounds
meet each view, opaque ones only), and each tile draws its view's list with one multi-draw per
pipeline state (docs/scale.md). Without indirect drawing every tile draws every caster. The
pass writes no graph slot: shading reads the maps through bind group 0, so the pass is a side
effect that every technique adds before any shading (render/techniques.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.bindings import bind_group
from froxel.gpu.draws import INDEXED_INDIRECT_BYTES
from froxel.gpu.layouts import CULL_PARAMS
from froxel.gpu.pipelines import create_render_pipeline
from froxel.gpu.resources import BufferUsage
from froxel.render.compute import SCENE_LIBRARY, ComputeKernel
from froxel.render.draw_list import DrawList
from froxel.render.graph import Pass, Resources, Sizes, Slot, SlotKind
from froxel.render.mesh_draw import (
    REVERSED_Z_DEPTH,
    MeshPipelines,
    depth_attachment,
    draw_list,
)
from froxel.render.passes.instance_cull import workgroup_grid
from froxel.render.scene_gpu.instances import DrawItem
from froxel.render.scene_gpu.shadow_maps import DEPTH_FORMAT

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.scene_gpu import GpuScene
    from froxel.render.shared import SharedResources


def _per_view(bytes_each: int) -> Callable[[Sizes], int]:
    return lambda s: bytes_each * s.draw_groups * s.shadow_views


def _instance_list_bytes(s: Sizes) -> int:
    return 4 * s.instances * (1 + s.shadow_views)


class _Casters(Pass):
    """The tiles' raster binds the scene and the light's view only; its scene group has empty
    maps (a texture may not be sampled in the pass that renders it)."""

    def scene_bind_group(self, ctx: FrameContext) -> Any:
        return ctx.require_scene().caster_bind_group


class ShadowMapPass(Pass):
    side_effect = True
    internals = (
        # A read-only storage buffer, not a uniform, as instance culling's (lavapipe).
        Slot("cull", SlotKind.BUFFER, "group count (CullParams)", wgsl_type="CullParams",
             access="read", buffer_size=lambda s: CULL_PARAMS.size),
        Slot("shadow_slots", SlotKind.BUFFER, "the ShadowView record of each culled view",
             wgsl_type="array<u32>", access="read", buffer_size=lambda s: 4 * s.shadow_views),
        Slot("group_counts", SlotKind.BUFFER, "casters per view and draw group",
             wgsl_type="array<atomic<u32>>", buffer_size=_per_view(4)),
        Slot("draw_instances", SlotKind.BUFFER, "the views' instance lists (draw_list.py)",
             wgsl_type="array<u32>", buffer_size=_instance_list_bytes),
        Slot("draw_args", SlotKind.BUFFER, "indexed-indirect records per view and group",
             wgsl_type="array<u32>", usage=BufferUsage.INDIRECT,
             buffer_size=_per_view(INDEXED_INDIRECT_BYTES)),
    )  # fmt: skip

    def setup(self, shared: SharedResources) -> None:
        self.raster = _Casters()
        self.pipelines = MeshPipelines(
            shared,
            self.raster,
            "shadow maps",
            ["depth_prepass.wgsl", "shadow_maps.wgsl"],
            "fs_alpha_test",
            targets=[],
            depth_stencil=REVERSED_Z_DEPTH,
            constants={},
            fragment_only_when_masked=True,
        )
        self.clear = create_render_pipeline(
            shared.device,
            "shadow tile clear",
            layout=shared.device.create_pipeline_layout(bind_group_layouts=[]),
            vertex={"module": self.pipelines.module, "entry_point": "vs_shadow_clear"},
            primitive={"topology": "triangle-list"},
            depth_stencil={
                "format": DEPTH_FORMAT,
                "depth_write_enabled": True,
                "depth_compare": "always",
            },
        )
        library = [*SCENE_LIBRARY, "cull_box.wgsl", "shadow_cull.wgsl"]
        self.cull = ComputeKernel(shared, self, "shadow cull", library, "cs_shadow_cull")
        self.args = ComputeKernel(shared, self, "shadow records", library, "cs_shadow_draw_args")
        self._list_group: tuple[Any, Any] | None = None  # (instance list, its group 3)

    def scene_bind_group(self, ctx: FrameContext) -> Any:
        return ctx.require_scene().caster_bind_group

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        scene = ctx.require_scene()
        maps = scene.shadow_maps
        tiles = [tile for layer in scene.shadow_layers for tile in layer.tiles]
        if not tiles:
            return
        draws = self._cull(ctx, res, scene, [t.view for t in tiles]) if ctx.indirect else None
        slot = 0
        for layer in scene.shadow_layers:
            rp = ctx.render_pass(
                color_attachments=[],
                depth_stencil_attachment=depth_attachment(
                    maps.layer_view(layer.texture, layer.layer), clear=layer.whole
                ),
            )
            for tile in layer.tiles:
                rp.set_viewport(tile.x, tile.y, tile.size, tile.size, 0.0, 1.0)
                rp.set_scissor_rect(tile.x, tile.y, tile.size, tile.size)
                if not layer.whole:
                    rp.set_pipeline(self.clear)
                    rp.draw(3)
                # View 0 of the frame's set is the camera; the light views follow it.
                view = 1 + tile.view
                self.raster.bind(rp, ctx, res, view)
                if draws is None:
                    draw_list(rp, ctx, ctx.draws(view), self.pipelines, _casts)
                else:
                    draw_list(rp, ctx, draws(slot), self.pipelines)
                slot += 1
            rp.end()

    def _cull(
        self, ctx: FrameContext, res: Resources, scene: GpuScene, views: list[int]
    ) -> Callable[[int], DrawList]:
        """Cull every instance for each of ``views`` (ShadowPlan view indices) in one compute
        pass; returns the draw list of each view's slot (its place in ``views``)."""
        n, g = len(scene.instances), len(scene.groups)
        sizes = ctx.sizes
        if n > sizes.instances or g > sizes.draw_groups or len(views) > sizes.shadow_views:
            raise RuntimeError(
                f"shadow culling sized for {ctx.sizes.instances} instances, "
                f"{ctx.sizes.draw_groups} draw groups and {ctx.sizes.shadow_views} views; the "
                f"frame has {n}, {g} and {len(views)}"
            )
        params = CULL_PARAMS.zeros()
        params["group_count"] = g
        ctx.device.queue.write_buffer(res.buffer("cull"), 0, params.tobytes())
        slots = np.asarray(views, np.uint32)
        ctx.device.queue.write_buffer(res.buffer("shadow_slots"), 0, slots.tobytes())
        # Counters are reset from the host before the dispatches, never inside a kernel.
        ctx.encoder.clear_buffer(res.buffer("group_counts"))
        cp = ctx.compute_pass(part="cull")
        if n:
            self.cull.dispatch(cp, ctx, res, *workgroup_grid((n + 63) // 64), len(views))
        self.args.dispatch(cp, ctx, res, *workgroup_grid((g + 63) // 64), len(views))
        cp.end()
        instances = res.buffer("draw_instances")
        if self._list_group is None or self._list_group[0] is not instances:
            group = bind_group(ctx.device, ctx.shared.draw_layout, "shadow draw lists", [instances])
            self._list_group = (instances, group)
        list_group, args = self._list_group[1], res.buffer("draw_args")

        def draws(slot: int) -> DrawList:
            return DrawList(
                scene.groups, n * (1 + slot), list_group, args=args, first_record=slot * g
            )

        return draws


def _casts(item: DrawItem) -> bool:
    """Draw groups of casters (``casts_shadows`` is a group key: ITEM_COLUMNS)."""
    return bool(item.casts_shadows)
