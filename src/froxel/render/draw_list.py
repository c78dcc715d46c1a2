"""Draw lists: what raster passes draw for one view, group after group of the scene's draw
groups (render/scene_gpu/instances.py), through bind group 3, the list of instances the draws
index.

The instance list holds the identity (entry i is instance i, for draws of one item whose
``first_instance`` is its instance) and then one region per draw group: an instanced draw of
group g reads its instances from ``instance_count + first[g]`` on. A list is either static
(made on the CPU when the scene's transforms change: every instance of every group, drawn
directly or from indirect records) or written by a culling pass every frame for its view
(render/passes/instance_cull.py: only the instances that survive, as indirect records).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.bindings import Binding, bind_group, create_layout, wgsl_declarations
from froxel.gpu.draws import INDEXED_INDIRECT_WORDS
from froxel.gpu.resources import BufferUsage, create_buffer

if TYPE_CHECKING:
    from froxel.render.scene_gpu.instances import DrawGroups

DRAW_GROUP = 3
DRAW_TABLE = (Binding("draw_instances", "storage", "array<u32>"),)
DRAW_BINDINGS_SOURCE = (
    "<draw list bindings>",
    wgsl_declarations(DRAW_GROUP, DRAW_TABLE, "the draw list's instances"),
)


def draw_layout(device: Any) -> Any:
    return create_layout(device, "draw list (group 3)", DRAW_TABLE)


@dataclass
class DrawList:
    """One view's draws: the groups, the group-3 bind group of their instance list, and either
    indirect records (``args`` from record ``first_record`` on: one per group, in group order)
    or none (direct draws of every instance). With ``counts`` (multi-draw-indirect-count), the
    non-empty records of bucket b are packed from record ``first_packed + first_group(b)`` on
    and word ``first_count + b`` of ``counts`` says how many there are."""

    groups: DrawGroups
    instance_count: int  # where the group regions start in the instance list
    bind_group: Any
    args: Any = None
    first_record: int = 0
    counts: Any = None
    first_packed: int = 0
    first_count: int = 0

    @property
    def indirect(self) -> bool:
        return self.args is not None


def instance_list(order: np.ndarray) -> np.ndarray:
    """The static instance list: identity, then the instances group after group."""
    n = len(order)
    return np.concatenate([np.arange(n, dtype=np.uint32), order.astype(np.uint32)])


def static_records(groups: DrawGroups, instance_count: int) -> np.ndarray:
    """Indexed-indirect records drawing every instance of every group."""
    records = np.zeros((max(1, len(groups)), INDEXED_INDIRECT_WORDS), np.uint32)
    if len(groups):
        records[:, 0] = groups.index_count
        records[:, 1] = groups.count
        records[:, 2] = groups.first_index
        records[:, 3] = groups.base_vertex
        records[:, 4] = instance_count + groups.first
    return records


class StaticDraws:
    """The CPU-made draw lists of a scene's current groups (direct and indirect)."""

    def __init__(self, device: Any, layout: Any, groups: DrawGroups) -> None:
        n = len(groups.order)
        self.instances = create_buffer(
            device, "static instance list", BufferUsage.STORAGE, data=instance_list(groups.order)
        )
        self.args = create_buffer(
            device,
            "static draw records",
            BufferUsage.INDIRECT | BufferUsage.STORAGE,
            data=static_records(groups, n),
        )
        group = bind_group(device, layout, "static draw list", [self.instances])
        self.direct = DrawList(groups, n, group)
        self.indirect = DrawList(groups, n, group, args=self.args)

    def release(self) -> None:
        self.instances.destroy()
        self.args.destroy()
