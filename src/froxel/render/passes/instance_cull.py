"""GPU-driven drawing for one view: the instance table culled in compute every frame (frustum,
then optionally two-phase hierarchical-Z occlusion culling with last frame's depth pyramid),
survivors compacted into each draw group's region of an instance list and turned into
indexed-indirect records (shaders/instance_cull.wgsl, hiz.wgsl, hiz_build.wgsl).

The pass hands the frame's draw list of its view to every later raster pass through the frame
context (``ctx.draw_lists``; render/mesh_draw.py draws it), so the G-buffer, forward, depth and
AOV passes get GPU-driven drawing without changing. With occlusion culling it rasterises the
view's depth itself (phase 1, pyramid, phase 2, final pyramid: kept as history for the next
frame); with ``ids`` it also writes the visibility buffer, the 32-bit (instance, triangle) id
of every pixel (``Instance.first_id`` + triangle), for the visibility techniques.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.bindings import bind_group
from froxel.gpu.draws import COUNT_FEATURE, INDEXED_INDIRECT_BYTES
from froxel.gpu.layouts import CONSTANTS, CULL_PARAMS
from froxel.gpu.resources import BufferUsage, TextureUsage
from froxel.render.compute import SCENE_LIBRARY, ComputeKernel
from froxel.render.draw_list import DrawList
from froxel.render.graph import Lifetime, Pass, PassOptions, Resources, Sizes, Slot, SlotKind
from froxel.render.mesh_draw import (
    REVERSED_Z_DEPTH,
    MeshPipelines,
    depth_attachment,
    draw_list,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.scene_gpu import GpuScene
    from froxel.render.shared import SharedResources

STAT_COUNT = CONSTANTS["INSTANCE_STAT_COUNT"]
STAT_NAMES = ("frustum", "retry", "occluded", "first", "second")
VISIBILITY_FORMAT = "r32uint"
RECORD_SETS = 3  # phase 1, phase 2, the frame's
HIZ_BLOCK_LEVELS = 6  # levels one hiz_build dispatch makes (a 64x64 block)
MAX_GROUPS = 65535


def pyramid_levels(width: int, height: int) -> int:
    """Levels of a depth pyramid down to 1x1 (each level ceil-halves the previous)."""
    return (max(width, height) - 1).bit_length() + 1


def pyramid_texels(width: int, height: int) -> int:
    total = 0
    for level in range(pyramid_levels(width, height)):
        total += -(-width >> level) * -(-height >> level)
    return total


@dataclass(frozen=True)
class InstanceCullOptions(PassOptions):
    view: int = 0  # index in the frame's view set
    frustum: bool = True  # False: no test (every instance drawn, e.g. ids without culling)
    occlusion: bool = False  # two-phase depth-pyramid culling (rasterises the view's depth)
    ids: bool = False  # write the visibility buffer (implies rasterising depth)

    def __post_init__(self) -> None:
        if self.occlusion and not self.frustum:
            raise ValueError("occlusion culling comes with frustum culling")


class _Raster(Pass):
    """The pipeline layout of the pass's raster phases: scene and view only (the pass's own
    buffers are indirect records there, never bound)."""


def _instance_bytes(s: Sizes) -> int:
    return 4 * s.instances


class InstanceCullPass(Pass):
    Options = InstanceCullOptions
    options: InstanceCullOptions
    side_effect = True  # later raster passes read its draw list through the frame context

    def __init__(self, options: InstanceCullOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        raster = o.occlusion or o.ids

        def hiz_bytes(s: Sizes) -> int:
            return 4 * pyramid_texels(s.width, s.height) if o.occlusion else 16

        self.inputs = (
            Slot(
                "hiz_prev",
                SlotKind.BUFFER,
                "last frame's depth pyramid",
                wgsl_type="array<f32>",
            ),
        )
        outputs = [
            Slot(
                "hiz",
                SlotKind.BUFFER,
                "this frame's depth pyramid (hiz.wgsl)",
                wgsl_type="array<f32>",
                buffer_size=hiz_bytes,
                lifetime=Lifetime.HISTORY,
            ),
            Slot(
                "instance_stats",
                SlotKind.BUFFER,
                "culled and drawn instance counts (INSTANCE_STAT_*)",
                wgsl_type="array<atomic<u32>, INSTANCE_STAT_COUNT>",
                buffer_size=lambda s: 4 * STAT_COUNT,
            ),
        ]
        if raster:
            outputs.append(
                Slot(
                    "depth",
                    SlotKind.SAMPLED,
                    "reversed-Z depth of the view",
                    format="depth32float",
                    var="depth_texture",
                    usage=TextureUsage.RENDER_ATTACHMENT,
                )
            )
        if o.ids:
            outputs.append(
                Slot(
                    "visibility",
                    SlotKind.COLOR,
                    "Instance.first_id + triangle of the visible surface",
                    format=VISIBILITY_FORMAT,
                )
            )
        self.outputs = tuple(outputs)
        self.internals = (
            # A read-only storage buffer, not a uniform: lavapipe (Mesa 22.3) crashes on some
            # kernels here that branch on uniform-buffer values.
            Slot("cull", SlotKind.BUFFER, "culling constants", wgsl_type="CullParams",
                 access="read", buffer_size=lambda s: CULL_PARAMS.size),
            Slot("draw_args", SlotKind.BUFFER, "indexed-indirect records", wgsl_type="array<u32>",
                 usage=BufferUsage.INDIRECT,
                 buffer_size=lambda s: 2 * RECORD_SETS * INDEXED_INDIRECT_BYTES * s.draw_groups),
            Slot("bucket_counts", SlotKind.BUFFER, "packed records per bucket and set",
                 wgsl_type="array<atomic<u32>>", usage=BufferUsage.INDIRECT,
                 buffer_size=lambda s: 4 * RECORD_SETS * s.draw_groups),
            Slot("group_counts", SlotKind.BUFFER, "surviving instances per group",
                 wgsl_type="array<atomic<u32>>", buffer_size=lambda s: 4 * s.draw_groups),
            Slot("draw_instances", SlotKind.BUFFER, "the instance list (render/draw_list.py)",
                 wgsl_type="array<u32>", buffer_size=lambda s: 2 * _instance_bytes(s)),
            Slot("cull_state", SlotKind.BUFFER, "CULL_STATE_* per instance",
                 wgsl_type="array<u32>", buffer_size=_instance_bytes),
        )  # fmt: skip
        self._list_group: tuple[Any, Any] | None = None  # (instance list, its group 3)

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        library = [*SCENE_LIBRARY, "hiz.wgsl", "instance_cull.wgsl"]
        consts = {"FRUSTUM": o.frustum, "OCCLUSION": o.occlusion}
        self.cull = [
            ComputeKernel(shared, self, f"cull phase {p + 1}", library, "cs_cull",
                          {**consts, "PHASE": p})
            for p in range(2 if o.occlusion else 1)
        ]  # fmt: skip
        self.args = [
            ComputeKernel(shared, self, f"draw records {a + 1}", library, "cs_draw_args",
                          {**consts, "ARGS": a})
            for a in range(2 if o.occlusion else 1)
        ]  # fmt: skip
        self.hiz: list[ComputeKernel] = []
        if o.occlusion:
            build = [*SCENE_LIBRARY, "hiz.wgsl", "hiz_build.wgsl"]
            self.hiz = [
                ComputeKernel(shared, self, f"hiz from level {b}", build, "cs_hiz_build",
                              {"HIZ_BASE": b})
                for b in range(0, 15, HIZ_BLOCK_LEVELS)
            ]  # fmt: skip
        self.raster = _Raster()
        self.pipelines: MeshPipelines | None = None
        if o.ids:
            self.pipelines = MeshPipelines(
                shared,
                self.raster,
                "visibility",
                ["visibility.wgsl"],
                "fs_visibility",
                targets=[{"format": VISIBILITY_FORMAT}],
                depth_stencil=REVERSED_Z_DEPTH,
                constants={},
                preamble=[("<enable primitive_index>", "enable primitive_index;\n")],
            )
        elif o.occlusion:
            self.pipelines = MeshPipelines(
                shared,
                self.raster,
                "culling depth",
                ["depth_prepass.wgsl"],
                "fs_alpha_test",
                targets=[],
                depth_stencil=REVERSED_Z_DEPTH,
                constants={},
                fragment_only_when_masked=True,
            )
        self.packed = COUNT_FEATURE in shared.gpu.features

    def _draw_list(self, ctx: FrameContext, res: Resources, scene: GpuScene, set_: int) -> DrawList:
        """The draw list of record set ``set_`` (0 phase 1, 1 phase 2, 2 the frame's)."""
        groups = scene.groups
        instances = res.buffer("draw_instances")
        if self._list_group is None or self._list_group[0] is not instances:
            group = bind_group(ctx.device, ctx.shared.draw_layout, "culled draw list", [instances])
            self._list_group = (instances, group)
        g = len(groups)
        return DrawList(
            groups,
            len(scene.instances),
            self._list_group[1],
            args=res.buffer("draw_args"),
            first_record=set_ * g,
            counts=res.buffer("bucket_counts") if self.packed else None,
            first_packed=(RECORD_SETS + set_) * g,
            first_count=set_ * max(1, len(groups.buckets)),
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        o = self.options
        scene = ctx.require_scene()
        n, g = len(scene.instances), len(scene.groups)
        if n > ctx.sizes.instances or g > ctx.sizes.draw_groups:
            raise RuntimeError(
                f"instance culling sized for {ctx.sizes.instances} instances and "
                f"{ctx.sizes.draw_groups} draw groups, the scene has {n} and {g}"
            )
        w, h = ctx.extent.width, ctx.extent.height
        params = CULL_PARAMS.zeros()
        params["group_count"] = g
        params["bucket_count"] = max(1, len(scene.groups.buckets))
        params["hiz_levels"] = pyramid_levels(w, h) if o.occlusion else 0
        ctx.device.queue.write_buffer(res.buffer("cull"), 0, params.tobytes())
        # Counters are reset from the host before the dispatches, never inside a kernel.
        for name in ("group_counts", "bucket_counts", "instance_stats"):
            ctx.encoder.clear_buffer(res.buffer(name))
        final = 0 if not o.occlusion else 2
        self._cull(ctx, res, 0, n, g)
        if o.occlusion or o.ids:
            self._rasterise(ctx, res, self._draw_list(ctx, res, scene, 0), clear=True)
        if o.occlusion:
            self._pyramid(ctx, res, w, h)
            self._cull(ctx, res, 1, n, g)
            self._rasterise(ctx, res, self._draw_list(ctx, res, scene, 1), clear=False)
            self._pyramid(ctx, res, w, h)
        ctx.draw_lists[o.view] = self._draw_list(ctx, res, scene, final)

    def _cull(self, ctx: FrameContext, res: Resources, phase: int, n: int, g: int) -> None:
        cp = ctx.compute_pass(part=f"cull{phase + 1}")
        view = self.options.view
        if n:
            groups_x, groups_y = _grid((n + 63) // 64)
            self.cull[phase].dispatch(cp, ctx, res, groups_x, groups_y, view=view)
        groups_x, groups_y = _grid((g + 63) // 64)
        self.args[phase].dispatch(cp, ctx, res, groups_x, groups_y, view=view)
        cp.end()

    def _rasterise(self, ctx: FrameContext, res: Resources, draws: DrawList, clear: bool) -> None:
        assert self.pipelines is not None
        colors = []
        if self.options.ids:
            colors.append(
                {
                    "view": res.view("visibility"),
                    "load_op": "clear" if clear else "load",
                    "store_op": "store",
                    "clear_value": (0, 0, 0, 0),
                }
            )
        rp = ctx.render_pass(
            part="raster",
            color_attachments=colors,
            depth_stencil_attachment=depth_attachment(res.view("depth"), clear=clear),
        )
        self.raster.bind(rp, ctx, res, self.options.view)
        draw_list(rp, ctx, draws, self.pipelines)
        rp.end()

    def _pyramid(self, ctx: FrameContext, res: Resources, w: int, h: int) -> None:
        cp = ctx.compute_pass(part="hiz")
        levels = pyramid_levels(w, h)
        for k, kernel in enumerate(self.hiz):
            base = k * HIZ_BLOCK_LEVELS
            if base > 0 and base >= levels - 1:
                break
            bw, bh = -(-w >> base), -(-h >> base)
            kernel.dispatch(cp, ctx, res, -(-bw // 64), -(-bh // 64), view=self.options.view)
        cp.end()


def _grid(groups: int) -> tuple[int, int]:
    """A dispatch of ``groups`` workgroups in rows of at most 65535 (kernels index
    x + y * 65535 * 64)."""
    return min(max(groups, 1), MAX_GROUPS), max(1, -(-groups // MAX_GROUPS))


def decode_instance_stats(raw: np.ndarray, instances: int) -> dict[str, int]:
    """Instance counts of one frame: ``instances``, culled by the frustum, by occlusion, and
    drawn (in phase 1, phase 2, in all)."""
    stats = {name: int(raw[i]) for i, name in enumerate(STAT_NAMES)}
    return {
        "instances": instances,
        "frustum_culled": stats["frustum"],
        "occlusion_culled": stats["occluded"],
        "culled": stats["frustum"] + stats["occluded"],
        "drawn_first": stats["first"],
        "drawn_second": stats["second"],
        "drawn": stats["first"] + stats["second"],
    }
