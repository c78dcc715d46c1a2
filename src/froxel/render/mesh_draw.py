"""What every raster pass that draws the scene's meshes shares: pipeline variants per material
state (layout [scene, view, pass I/O, draw list]) and the draws of the frame's draw list for a
view (render/draw_list.py): one multi-draw per pipeline state from indirect records, or
instanced direct draws group by group."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.gpu.draws import INDEXED_INDIRECT_BYTES, multi_draw_indexed, multi_draw_indexed_count
from froxel.gpu.layouts import vertex_buffer_layouts
from froxel.gpu.pipelines import create_render_pipeline
from froxel.gpu.shaders import Source
from froxel.render.compute import SURFACE_LIBRARY
from froxel.render.draw_list import DRAW_BINDINGS_SOURCE, DRAW_GROUP, DrawList
from froxel.render.scene_gpu import MaterialState

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.graph import Pass, Resources
    from froxel.render.scene_gpu import DrawItem
    from froxel.render.shared import SharedResources

# Library files of every mesh-drawing shader, before the pass's own files.
MESH_LIBRARY: tuple[Source, ...] = (*SURFACE_LIBRARY, DRAW_BINDINGS_SOURCE, "mesh.wgsl")

REVERSED_Z_DEPTH = {
    "format": "depth32float",
    "depth_write_enabled": True,
    "depth_compare": "greater",
}


def depth_attachment(view: Any, *, clear: bool = True) -> dict[str, Any]:
    """A depth attachment, cleared to the reversed-Z far value 0 or loaded (after a pre-pass)."""
    if not clear:
        return {"view": view, "depth_load_op": "load", "depth_store_op": "store"}
    return {
        "view": view,
        "depth_load_op": "clear",
        "depth_store_op": "store",
        "depth_clear_value": 0.0,
    }


@dataclass(frozen=True)
class DrawCall:
    """One draw of an item with overrides: its cull mode (``"front"``: back faces only), and
    where its indices are (``index_buffer`` from ``first_index``, e.g. a per-frame order of its
    triangles; default: its range in the scene's index store)."""

    item: DrawItem
    cull: str | None = None
    first_index: int | None = None
    index_buffer: Any = None


class MeshPipelines:
    """Render pipelines of one pass's fragment entry point, one per MaterialState, made on
    first use. ``vertex_entry`` is the vertex stage (``vs_mesh``: instances through the bound
    view). ``preamble`` comes before the library (WGSL ``enable`` directives)."""

    def __init__(
        self,
        shared: SharedResources,
        pass_: Pass,
        label: str,
        sources: Sequence[Source],
        fragment_entry: str | None,
        targets: list[dict[str, Any]],
        depth_stencil: dict[str, Any] | None,
        constants: Mapping[str, float | int | bool],
        *,
        vertex_entry: str = "vs_mesh",
        fragment_only_when_masked: bool = False,
        preamble: Sequence[Source] = (),
        samples: int = 1,
    ) -> None:
        self.shared = shared
        self.label = label
        self.module = shared.shaders.module(
            [*preamble, *MESH_LIBRARY, *sources, pass_.io_source()], label
        )
        self.vertex_entry = vertex_entry
        self.fragment_entry = fragment_entry
        self.targets = targets
        self.depth_stencil = depth_stencil
        self.constants = constants
        self.fragment_only_when_masked = fragment_only_when_masked
        self.samples = samples  # MSAA sample count of the pass's targets
        self.layout = shared.device.create_pipeline_layout(
            bind_group_layouts=[*pass_.bind_group_layouts(shared), shared.draw_layout]
        )
        self._pipelines: dict[tuple[MaterialState, str | None], Any] = {}

    def built(self) -> list[Any]:
        """The pipelines made so far (tests check that they are reused)."""
        return list(self._pipelines.values())

    def get(self, state: MaterialState, cull: str | None = None) -> Any:
        """The pipeline of ``state``; ``cull`` overrides its cull mode ("front" draws only back
        faces: the first half of a double-sided transparent surface)."""
        key = (state, cull)
        if key not in self._pipelines:
            fragment = None
            if self.fragment_entry is not None and (
                state.masked or not self.fragment_only_when_masked
            ):
                fragment = {
                    "module": self.module,
                    "entry_point": self.fragment_entry,
                    "targets": self.targets,
                    "constants": {**self.constants, "ALPHA_TEST": state.masked},
                }
            self._pipelines[key] = create_render_pipeline(
                self.shared.device,
                f"{self.label} {state} cull {cull or state.cull_mode}",
                layout=self.layout,
                vertex={
                    "module": self.module,
                    "entry_point": self.vertex_entry,
                    "buffers": vertex_buffer_layouts(),
                },
                fragment=fragment,
                primitive={
                    "topology": "triangle-list",
                    "cull_mode": cull or state.cull_mode,
                    "front_face": state.front_face,
                },
                depth_stencil=self.depth_stencil,
                multisample={"count": self.samples},
            )
        return self._pipelines[key]


def draw_meshes(
    rp: Any,
    ctx: FrameContext,
    pass_: Pass,
    res: Resources,
    pipelines: MeshPipelines,
    *,
    view: int = 0,
    include: Callable[[DrawItem], bool] | None = None,
    items: Sequence[DrawItem | DrawCall] | None = None,
) -> None:
    """Draw the frame's draw list for view ``view`` of the frame's view set (its opaque
    buckets, sorted by state) with the given pipelines. ``include`` filters draw groups: it
    sees each group's first item, so it may test anything of an item but its ``instance``.
    ``items`` draws those items (or calls, filtered by ``include`` too) instead, one draw each
    in the order given (the transparent pass's), through the identity part of the view's
    instance list."""
    pass_.bind(rp, ctx, res, view)
    if items is not None:
        if include is not None:
            items = [e for e in items if include(e.item if isinstance(e, DrawCall) else e)]
        draw_items(rp, ctx, ctx.draws(view), pipelines, items)
        return
    draw_list(rp, ctx, ctx.draws(view), pipelines, include)


def prepare_draws(rp: Any, ctx: FrameContext, draws: DrawList) -> None:
    """Bind the scene's vertex and index stores and ``draws``' instance list (group 3). A pass
    that then draws single items itself passes ``first_instance = item.instance``: the list
    starts with the identity."""
    scene = ctx.require_scene()
    for slot, buffer in enumerate(scene.geometry.vertex_buffers):
        rp.set_vertex_buffer(slot, buffer)
    rp.set_index_buffer(scene.geometry.index_buffer, "uint32")
    ctx.set_bind_group(rp, DRAW_GROUP, draws.bind_group)


def draw_list(
    rp: Any,
    ctx: FrameContext,
    draws: DrawList,
    pipelines: MeshPipelines,
    include: Callable[[DrawItem], bool] | None = None,
) -> None:
    """Encode the opaque buckets of ``draws`` on a render pass whose groups 0-2 are bound: one
    multi-draw per pipeline state when the list is indirect and nothing is filtered, else one
    draw per group (instanced)."""
    prepare_draws(rp, ctx, draws)
    groups = draws.groups
    if include is None and draws.indirect:
        opaque = groups.opaque_buckets
        for b, bucket in enumerate(opaque):
            rp.set_pipeline(pipelines.get(bucket.state))
            if draws.counts is not None:
                multi_draw_indexed_count(
                    rp,
                    draws.args,
                    draws.first_packed + bucket.first_group,
                    bucket.group_count,
                    draws.counts,
                    draws.first_count + b,
                )
            else:
                multi_draw_indexed(
                    rp, draws.args, draws.first_record + bucket.first_group, bucket.group_count
                )
        ctx.draw_calls += len(opaque)
        return
    state: MaterialState | None = None
    first, count = groups.first.tolist(), groups.count.tolist()
    for g, item in enumerate(groups.items):
        if item.transparent or (include is not None and not include(item)):
            continue
        if item.state != state:
            state = item.state
            rp.set_pipeline(pipelines.get(state))
        if draws.indirect:
            rp.draw_indexed_indirect(draws.args, (draws.first_record + g) * INDEXED_INDIRECT_BYTES)
        else:
            rp.draw_indexed(
                item.index_count,
                count[g],
                item.first_index,
                item.base_vertex,
                draws.instance_count + first[g],
            )
        ctx.draw_calls += 1


def draw_items(
    rp: Any,
    ctx: FrameContext,
    draws: DrawList,
    pipelines: MeshPipelines,
    items: Sequence[DrawItem | DrawCall],
) -> None:
    """One draw per item or call, in order, on a render pass whose groups 0-2 are bound
    (``first_instance = item.instance``: the identity part of ``draws``' instance list)."""
    prepare_draws(rp, ctx, draws)
    scene = ctx.require_scene()
    indices = scene.geometry.index_buffer
    pipeline: tuple[MaterialState, str | None] | None = None
    for entry in items:
        call = entry if isinstance(entry, DrawCall) else DrawCall(entry)
        item = call.item
        if (item.state, call.cull) != pipeline:
            pipeline = (item.state, call.cull)
            rp.set_pipeline(pipelines.get(*pipeline))
        buffer = scene.geometry.index_buffer if call.index_buffer is None else call.index_buffer
        if buffer is not indices:
            indices = buffer
            rp.set_index_buffer(indices, "uint32")
        first = item.first_index if call.first_index is None else call.first_index
        rp.draw_indexed(item.index_count, 1, first, item.base_vertex, item.instance)
        ctx.draw_calls += 1
