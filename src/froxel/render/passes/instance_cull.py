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

``raster="compute"`` rasterises with a compute rasteriser instead (shaders/raster.wgsl, after
Nanite's software raster): a 64-bit atomic maximum of depth | id per pixel into a storage
buffer; small triangles a thread each, large ones binned into 16x16 tiles a workgroup each,
and what compute cannot take (triangles crossing the near or far plane, alpha-tested ones) by
hardware raster into the same buffer. ``raster="hybrid"`` sends large triangles to hardware
raster too (Nanite's split). Both need the adapter features ``shader-int64`` and
``shader-int64-atomic-min-max``; any view can use them (a shadow map reads the depth bits).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.bindings import bind_group
from froxel.gpu.draws import COUNT_FEATURE, INDEXED_INDIRECT_BYTES
from froxel.gpu.layouts import CONSTANTS, CULL_PARAMS
from froxel.gpu.pipelines import create_render_pipeline
from froxel.gpu.resources import BufferUsage, TextureUsage
from froxel.render.compute import GEOMETRY_LIBRARY, SCENE_LIBRARY, ComputeKernel
from froxel.render.draw_list import DrawList
from froxel.render.graph import (
    Extent,
    Lifetime,
    Pass,
    PassOptions,
    Resources,
    Sizes,
    Slot,
    SlotKind,
)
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
COMPUTE_RASTER_FEATURES = ("shader-int64", "shader-int64-atomic-min-max")
# Hardware raster; the compute rasteriser; the compute rasteriser with large triangles drawn by
# hardware raster (see the module docstring).
RASTER_MODES = ("hardware", "compute", "hybrid")
CHUNK_TRIANGLES = 64  # triangles per workgroup of the compute rasteriser (raster.wgsl)
STAT_NAMES = ("frustum", "retry", "occluded", "first", "second")
VISIBILITY_FORMAT = "r32uint"
RECORD_SETS = 3  # phase 1, phase 2, the frame's
HIZ_BLOCK_LEVELS = 6  # levels one hiz_build dispatch makes (a 64x64 block)
MAX_GROUPS = 65535


def pyramid_levels(width: int, height: int) -> int:
    """Levels of a depth pyramid down to 1x1 (each level ceil-halves the previous)."""
    return (max(width, height) - 1).bit_length() + 1


def tile_capacity(width: int, height: int) -> int:
    """Entries of the compute rasteriser's tile list: large triangles covering every 16x16
    tile of the view 16 times over fit; beyond, hardware raster draws them."""
    return 16 * -(-width // 16) * -(-height // 16)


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
    raster: str = "hardware"  # "compute" or "hybrid" (COMPUTE_RASTER_FEATURES)
    # The view's viewport when it is not the frame's (a shadow map's), for its depth, pyramid
    # and visibility buffer.
    size: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        if self.occlusion and not self.frustum:
            raise ValueError("occlusion culling comes with frustum culling")
        if self.raster not in RASTER_MODES:
            raise ValueError(
                f"raster must be one of {', '.join(RASTER_MODES)}, not {self.raster!r}"
            )

    @property
    def rasterises(self) -> bool:
        return self.occlusion or self.ids

    def extent(self, sizes: Extent) -> tuple[int, int]:
        return self.size if self.size is not None else (sizes.width, sizes.height)


class _Rows(Pass):
    """Some of the pass's rows, for a kernel or pipeline that binds only those (possibly
    declared with other WGSL types); they are bound from the pass's resources by name. Each
    kernel binds what it uses: all rows with the scene's would pass the 32 storage buffers a
    shader stage may have on some adapters (lavapipe)."""

    def __init__(self, rows: tuple[Slot, ...] = (), inputs: tuple[Slot, ...] = ()) -> None:
        super().__init__()
        self.inputs = inputs
        self.outputs = rows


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
            return 4 * pyramid_texels(*o.extent(s)) if o.occlusion else 16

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
        compute = o.raster != "hardware" and raster
        depth = Slot(
            "depth",
            SlotKind.SAMPLED,
            "reversed-Z depth of the view (compute raster: only a render target)",
            format="depth32float",
            var="depth_texture",
            usage=TextureUsage.RENDER_ATTACHMENT,
            size=o.size,
        )
        vis64 = dataclasses.replace(VIS64, buffer_size=lambda s: 8 * math.prod(o.extent(s)))
        if raster and not compute:
            outputs.append(depth)
        if raster and compute:
            outputs.append(vis64)
        if o.ids and not compute:
            outputs.append(
                Slot(
                    "visibility",
                    SlotKind.COLOR,
                    "Instance.first_id + triangle of the visible surface",
                    format=VISIBILITY_FORMAT,
                    size=o.size,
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
            # The compute rasteriser's work (raster.wgsl); a few bytes when it is not used.
            Slot("raster_chunks", SlotKind.BUFFER, "(instance, first triangle) per workgroup",
                 wgsl_type="array<vec2u>",
                 buffer_size=lambda s: 8 * s.raster_chunks if compute else 16),
            Slot("raster_chunk_counts", SlotKind.BUFFER, "chunks of phase 1 and 2",
                 wgsl_type="array<atomic<u32>>", buffer_size=lambda s: 16),
            Slot("raster_dispatch", SlotKind.BUFFER, "indirect dispatches of phase 1 and 2",
                 wgsl_type="array<u32>", usage=BufferUsage.INDIRECT, buffer_size=lambda s: 32),
            Slot("raster_list_args", SlotKind.BUFFER, "draw records of the hardware list",
                 wgsl_type="array<atomic<u32>>", usage=BufferUsage.INDIRECT,
                 buffer_size=lambda s: 32),
            RASTER_LIST if compute else dataclasses.replace(RASTER_LIST, buffer_size=lambda s: 16),
            Slot("raster_tiles", SlotKind.BUFFER, "(large triangle id, tile) entries",
                 wgsl_type="array<vec2u>",
                 buffer_size=lambda s: 8 * tile_capacity(*o.extent(s)) if compute else 16),
            Slot("raster_tile_counts", SlotKind.BUFFER, "tile entries of phase 1 and 2",
                 wgsl_type="array<atomic<u32>>", buffer_size=lambda s: 16),
            Slot("raster_tile_dispatch", SlotKind.BUFFER, "tile dispatches of phase 1 and 2",
                 wgsl_type="array<u32>", usage=BufferUsage.INDIRECT, buffer_size=lambda s: 32),
            *((dataclasses.replace(depth, description="render target of the hardware list"),)
              if raster and compute else ()),
        )  # fmt: skip
        self._list_group: tuple[Any, Any] | None = None  # (instance list, its group 3)

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        compute = o.raster != "hardware" and o.rasterises
        if compute:
            missing = [f for f in COMPUTE_RASTER_FEATURES if f not in shared.gpu.features]
            if missing:
                raise ValueError(
                    f"the compute rasteriser needs the adapter feature(s) {', '.join(missing)}"
                )
        library = [*SCENE_LIBRARY, "hiz.wgsl", "cull_box.wgsl", "instance_cull.wgsl"]
        consts = {"FRUSTUM": o.frustum, "OCCLUSION": o.occlusion, "RASTER_CHUNKS": compute}
        culler = _Rows(
            self._rows("hiz", "instance_stats", "cull", "draw_args", "bucket_counts",
                       "group_counts", "draw_instances", "cull_state", "raster_chunks",
                       "raster_chunk_counts"),
            inputs=self.inputs,
        )  # fmt: skip
        self.cull = [
            ComputeKernel(shared, culler, f"cull phase {p + 1}", library, "cs_cull",
                          {**consts, "PHASE": p})
            for p in range(2 if o.occlusion else 1)
        ]  # fmt: skip
        self.args = [
            ComputeKernel(shared, culler, f"draw records {a + 1}", library, "cs_draw_args",
                          {**consts, "ARGS": a})
            for a in range(2 if o.occlusion else 1)
        ]  # fmt: skip
        self.hiz: list[ComputeKernel] = []
        if o.occlusion:
            # The pyramid reads the depth texture, or the compute raster's buffer as words.
            depth_source = "visibility_compute.wgsl" if compute else "scene_depth_texture.wgsl"
            build = [*SCENE_LIBRARY, "hiz.wgsl", depth_source, "hiz_build.wgsl"]
            reader = _Rows(
                self._rows("cull", "hiz", read_vis64=True)
                if compute
                else self._rows("cull", "hiz", "depth")
            )
            self.hiz = [
                ComputeKernel(shared, reader, f"hiz from level {b}", build, "cs_hiz_build",
                              {"HIZ_BASE": b})
                for b in range(0, 15, HIZ_BLOCK_LEVELS)
            ]  # fmt: skip
        self.raster = _Rows()  # the mesh raster phases bind scene and view only
        self.pipelines: MeshPipelines | None = None
        self.compute_raster: list[ComputeKernel] = []
        self.list_pipeline: Any = None
        if compute:
            sources = [*GEOMETRY_LIBRARY, "visibility_ids.wgsl", "raster.wgsl"]
            phases = range(2 if o.occlusion else 1)
            # The raster dispatches read their arguments indirectly: those are not bound there.
            workers = _Rows(
                self._rows(
                    "raster_chunks",
                    "raster_chunk_counts",
                    "raster_list_args",
                    "raster_list",
                    "raster_tiles",
                    "raster_tile_counts",
                    "vis64",
                )
            )
            large = {"LARGE_TO_HARDWARE": o.raster == "hybrid"}
            self.compute_raster = [
                ComputeKernel(shared, workers, f"compute raster {p + 1}", sources, "cs_raster",
                              {"RASTER_PHASE": p, **large})
                for p in phases
            ]  # fmt: skip
            self.tile_raster = [
                ComputeKernel(shared, workers, f"tile raster {p + 1}", sources,
                              "cs_raster_tiles", {"RASTER_PHASE": p})
                for p in phases
            ]  # fmt: skip
            args = [*SCENE_LIBRARY, "raster_args.wgsl"]
            counters = _Rows(
                self._rows("raster_chunk_counts", "raster_dispatch", "raster_list_args",
                           "raster_tiles", "raster_tile_counts", "raster_tile_dispatch")
            )  # fmt: skip
            self.raster_args = [
                ComputeKernel(shared, counters, f"raster arguments {p + 1}", args,
                              "cs_raster_args", {"RASTER_PHASE": p})
                for p in phases
            ]  # fmt: skip
            self.tile_args = [
                ComputeKernel(shared, counters, f"tile arguments {p + 1}", args, "cs_tile_args",
                              {"RASTER_PHASE": p})
                for p in phases
            ]  # fmt: skip
            # The vertex stage reads the list: read-only there.
            self.list_rows = _Rows((VIS64, dataclasses.replace(RASTER_LIST, access="read")))
            self.list_pipeline = _list_pipeline(shared, self.list_rows)
        elif o.ids:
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

    def _rows(self, *names: str, read_vis64: bool = False) -> tuple[Slot, ...]:
        """The pass's rows of ``names``, as declared, for a kernel of its own; ``read_vis64``
        adds the 64-bit visibility buffer as read-only words (a 64-bit atomic allows no plain
        load)."""
        every = {s.name: s for s in (*self.outputs, *self.internals)}
        rows = [every[n] for n in names]
        if read_vis64:
            rows.append(dataclasses.replace(VIS64, wgsl_type="array<vec2u>", access="read"))
        return tuple(rows)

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
        w, h = o.extent(ctx.extent)
        params = CULL_PARAMS.zeros()
        params["group_count"] = g
        params["bucket_count"] = max(1, len(scene.groups.buckets))
        params["hiz_levels"] = pyramid_levels(w, h) if o.occlusion else 0
        ctx.device.queue.write_buffer(res.buffer("cull"), 0, params.tobytes())
        if o.ids and scene.triangle_count >= 1 << 32:
            raise ValueError(
                f"the visibility buffer's 32-bit ids name at most 2^32 triangles; the scene "
                f"draws {scene.triangle_count}"
            )
        compute = bool(self.compute_raster)
        if compute:
            chunks = scene.raster_chunks
            triangles = scene.triangle_count
            if chunks > ctx.sizes.raster_chunks or triangles > ctx.sizes.triangles:
                raise RuntimeError(
                    f"the compute rasteriser is sized for {ctx.sizes.triangles} triangles and "
                    f"{ctx.sizes.raster_chunks} chunks, the scene has {triangles} and {chunks}"
                )
        # Counters are reset from the host before the dispatches, never inside a kernel.
        counters = ["group_counts", "bucket_counts", "instance_stats"]
        if compute:
            counters += ["raster_chunk_counts", "raster_list_args", "raster_tile_counts", "vis64"]
        for name in counters:
            ctx.encoder.clear_buffer(res.buffer(name))
        final = 0 if not o.occlusion else 2
        self._cull(ctx, res, 0, n, g)
        if o.rasterises:
            self._rasterise(ctx, res, self._draw_list(ctx, res, scene, 0), 0)
        if o.occlusion:
            self._pyramid(ctx, res, w, h)
            self._cull(ctx, res, 1, n, g)
            self._rasterise(ctx, res, self._draw_list(ctx, res, scene, 1), 1)
            self._pyramid(ctx, res, w, h)
        ctx.draw_lists[o.view] = self._draw_list(ctx, res, scene, final)

    def _cull(self, ctx: FrameContext, res: Resources, phase: int, n: int, g: int) -> None:
        cp = ctx.compute_pass(part=f"cull{phase + 1}")
        view = self.options.view
        if n:
            groups_x, groups_y = workgroup_grid((n + 63) // 64)
            self.cull[phase].dispatch(cp, ctx, res, groups_x, groups_y, view=view)
        groups_x, groups_y = workgroup_grid((g + 63) // 64)
        self.args[phase].dispatch(cp, ctx, res, groups_x, groups_y, view=view)
        if self.compute_raster:
            self.raster_args[phase].dispatch(cp, ctx, res, 1, view=view)
        cp.end()

    def _rasterise(self, ctx: FrameContext, res: Resources, draws: DrawList, phase: int) -> None:
        if self.compute_raster:
            self._compute_raster(ctx, res, phase)
            return
        assert self.pipelines is not None
        clear = phase == 0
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

    def _compute_raster(self, ctx: FrameContext, res: Resources, phase: int) -> None:
        view = self.options.view
        cp = ctx.compute_pass(part="raster")
        for kernel, args in (
            (self.compute_raster[phase], "raster_dispatch"),
            (self.tile_raster[phase], "raster_tile_dispatch"),
        ):
            if kernel is self.tile_raster[phase]:
                self.tile_args[phase].dispatch(cp, ctx, res, 1, view=view)
            cp.set_pipeline(kernel.pipeline)
            kernel.pass_.bind(cp, ctx, res, view)
            cp.dispatch_workgroups_indirect(res.buffer(args), 12 * phase)
        cp.end()
        rp = ctx.render_pass(
            part="raster",
            color_attachments=[],
            depth_stencil_attachment=depth_attachment(res.view("depth")),
        )
        rp.set_pipeline(self.list_pipeline)
        self.list_rows.bind(rp, ctx, res, view)
        rp.draw_indirect(res.buffer("raster_list_args"), 16 * phase)
        ctx.draw_calls += 1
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


# The compute rasteriser's visibility buffer: depth bits << 32 | id per pixel.
VIS64 = Slot(
    "vis64",
    SlotKind.BUFFER,
    "64-bit visibility buffer of the compute rasteriser: depth bits << 32 | id",
    wgsl_type="array<atomic<u64>>",
    buffer_size=lambda s: 8 * s.width * s.height,
)
RASTER_LIST = Slot(
    "raster_list",
    SlotKind.BUFFER,
    "ids of the triangles the compute rasteriser leaves to hardware",
    wgsl_type="array<u32>",
    buffer_size=lambda s: 4 * s.triangles,
)


def _list_pipeline(shared: SharedResources, rows: Pass) -> Any:
    """Hardware raster of the compute rasteriser's list (shaders/raster_list.wgsl): no vertex
    buffers, no culling (done in compute), a depth target only because a pass needs one."""
    sources = [*GEOMETRY_LIBRARY, "visibility_ids.wgsl", "raster_list.wgsl", rows.io_source()]
    module = shared.shaders.module(sources, "raster list")
    return create_render_pipeline(
        shared.device,
        "raster list",
        layout=rows.pipeline_layout(shared),
        vertex={"module": module, "entry_point": "vs_raster_list", "buffers": []},
        fragment={"module": module, "entry_point": "fs_raster_list", "targets": []},
        primitive={"topology": "triangle-list", "cull_mode": "none"},
        depth_stencil={
            "format": "depth32float",
            "depth_write_enabled": False,
            "depth_compare": "always",
        },
    )


def workgroup_grid(groups: int) -> tuple[int, int]:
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
