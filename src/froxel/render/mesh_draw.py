"""What every raster pass that draws the scene's meshes shares: pipeline variants per material
state and the draw loop."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.gpu.pipelines import create_render_pipeline
from froxel.gpu.shaders import Source
from froxel.render.compute import SHADING_LIBRARY
from froxel.render.shared import MESH_VERTEX_BUFFERS, SharedResources

if TYPE_CHECKING:
    from froxel.render.gpu_scene import DrawItem, GpuScene

# Library files of every mesh-drawing shader, before the pass's own file.
MESH_LIBRARY: tuple[str, ...] = (*SHADING_LIBRARY, "mesh.wgsl")


@dataclass(frozen=True)
class MaterialState:
    """The material properties that select a pipeline (everything else is buffer data)."""

    double_sided: bool
    mirrored: bool  # the object's transform flips winding
    masked: bool  # alpha mode MASK

    @property
    def cull_mode(self) -> str:
        return "none" if self.double_sided else "back"

    @property
    def front_face(self) -> str:
        return "cw" if self.mirrored else "ccw"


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


class MeshPipelines:
    """Render pipelines of one fragment entry point, one per MaterialState, made on first use."""

    def __init__(
        self,
        shared: SharedResources,
        label: str,
        sources: Sequence[Source],
        fragment_entry: str | None,
        targets: list[dict[str, Any]],
        depth_stencil: dict[str, Any],
        constants: Mapping[str, float | int | bool],
        io_layout: Any = None,
        fragment_only_when_masked: bool = False,
    ) -> None:
        self.shared = shared
        self.label = label
        self.module = shared.shaders.module([*MESH_LIBRARY, *sources], label)
        self.fragment_entry = fragment_entry
        self.targets = targets
        self.depth_stencil = depth_stencil
        self.constants = constants
        self.fragment_only_when_masked = fragment_only_when_masked
        self.layout = shared.device.create_pipeline_layout(
            bind_group_layouts=[
                shared.scene_layout,
                io_layout or shared.empty_layout,
                shared.material_layout,
            ]
        )
        self._pipelines: dict[MaterialState, Any] = {}

    def get(self, state: MaterialState) -> Any:
        if state not in self._pipelines:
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
            self._pipelines[state] = create_render_pipeline(
                self.shared.device,
                f"{self.label} {state}",
                layout=self.layout,
                vertex={
                    "module": self.module,
                    "entry_point": "vs_mesh",
                    "buffers": MESH_VERTEX_BUFFERS,
                },
                fragment=fragment,
                primitive={
                    "topology": "triangle-list",
                    "cull_mode": state.cull_mode,
                    "front_face": state.front_face,
                },
                depth_stencil=self.depth_stencil,
            )
        return self._pipelines[state]


def draw_meshes(
    rp: Any,
    scene: GpuScene,
    pipelines: MeshPipelines,
    io_bind_group: Any = None,
    include: Callable[[DrawItem], bool] | None = None,
) -> None:
    """Draw the scene's items (sorted by state, then material) with the given pipelines."""
    rp.set_bind_group(0, scene.bind_group)
    rp.set_bind_group(1, io_bind_group or pipelines.shared.empty_bind_group)
    rp.set_vertex_buffer(0, scene.position_buffer)
    rp.set_vertex_buffer(1, scene.attribute_buffer)
    rp.set_index_buffer(scene.index_buffer, "uint32")
    state: MaterialState | None = None
    material = -1
    for item in scene.draws:
        if include is not None and not include(item):
            continue
        if item.state != state:
            state = item.state
            rp.set_pipeline(pipelines.get(state))
        if item.material != material:
            material = item.material
            rp.set_bind_group(2, scene.material_bind_groups[material])
        rp.draw_indexed(item.index_count, 1, item.first_index, item.base_vertex, item.object)
