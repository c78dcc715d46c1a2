"""What every raster pass that draws the scene's meshes shares: pipeline variants per material
state (layout [scene, view, pass I/O]) and the draw loop over the instance table."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.gpu.layouts import vertex_buffer_layouts
from froxel.gpu.pipelines import create_render_pipeline
from froxel.gpu.shaders import Source
from froxel.render.compute import SURFACE_LIBRARY
from froxel.render.scene_gpu import MaterialState

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.graph import Pass, Resources
    from froxel.render.scene_gpu import DrawItem
    from froxel.render.shared import SharedResources

# Library files of every mesh-drawing shader, before the pass's own files.
MESH_LIBRARY: tuple[Source, ...] = (*SURFACE_LIBRARY, "mesh.wgsl")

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
    view)."""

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
        samples: int = 1,
    ) -> None:
        self.shared = shared
        self.label = label
        self.module = shared.shaders.module([*MESH_LIBRARY, *sources, pass_.io_source()], label)
        self.vertex_entry = vertex_entry
        self.fragment_entry = fragment_entry
        self.targets = targets
        self.depth_stencil = depth_stencil
        self.constants = constants
        self.fragment_only_when_masked = fragment_only_when_masked
        self.samples = samples  # MSAA sample count of the pass's targets
        self.layout = pass_.pipeline_layout(shared)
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
    """Draw ``items`` in order (default: the scene's opaque items, sorted by state) with the
    given pipelines, as seen from view ``view`` of the frame's view set."""
    scene = ctx.require_scene()
    pass_.bind(rp, ctx, res, view)
    for slot, buffer in enumerate(scene.geometry.vertex_buffers):
        rp.set_vertex_buffer(slot, buffer)
    indices = scene.geometry.index_buffer
    rp.set_index_buffer(indices, "uint32")
    pipeline: tuple[MaterialState, str | None] | None = None
    for entry in scene.opaque_draws if items is None else items:
        call = entry if isinstance(entry, DrawCall) else DrawCall(entry)
        item = call.item
        if include is not None and not include(item):
            continue
        if (item.state, call.cull) != pipeline:
            pipeline = (item.state, call.cull)
            rp.set_pipeline(pipelines.get(*pipeline))
        buffer = scene.geometry.index_buffer if call.index_buffer is None else call.index_buffer
        if buffer is not indices:
            indices = buffer
            rp.set_index_buffer(indices, "uint32")
        first = item.first_index if call.first_index is None else call.first_index
        rp.draw_indexed(item.index_count, 1, first, item.base_vertex, item.instance)
