"""Indirect draw commands: one call draws many indexed-indirect records (wgpu-native's
multi-draw, native on Vulkan/D3D12/Metal where the adapter has it and emulated as a loop
otherwise), optionally with a draw count the GPU wrote (``multi-draw-indirect-count``)."""

from __future__ import annotations

from typing import Any

from wgpu.backends.wgpu_native import extras

# DrawIndexedIndirect: index_count, instance_count, first_index, base_vertex, first_instance.
INDEXED_INDIRECT_WORDS = 5
INDEXED_INDIRECT_BYTES = 4 * INDEXED_INDIRECT_WORDS

# The adapter features indirect drawing needs (a non-zero first_instance selects the instance
# list entry) and can use (a GPU-written draw count).
FIRST_INSTANCE_FEATURE = "indirect-first-instance"
COUNT_FEATURE = "multi-draw-indirect-count"


def multi_draw_indexed(rp: Any, args: Any, first: int, count: int) -> None:
    """Draws records ``first .. first + count - 1`` of ``args``."""
    extras.multi_draw_indexed_indirect(rp, args, offset=first * INDEXED_INDIRECT_BYTES, count=count)


def multi_draw_indexed_count(
    rp: Any, args: Any, first: int, max_count: int, counts: Any, count_index: int
) -> None:
    """Draws records ``first ..`` of ``args``, as many as word ``count_index`` of ``counts``
    says (at most ``max_count``)."""
    extras.multi_draw_indexed_indirect_count(
        rp,
        args,
        offset=first * INDEXED_INDIRECT_BYTES,
        count_buffer=counts,
        count_buffer_offset=4 * count_index,
        max_count=max_count,
    )
