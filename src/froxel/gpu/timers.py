"""GPU timestamps around every GPU pass, summed per render-graph node.

Timings of a frame can be read as soon as it is submitted (which waits for the GPU) or later:
a ring of query sets lets several frames be in flight, so a benchmark can keep the GPU busy
(and its clocks up) instead of idling between frames while the CPU waits.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from typing import Any

import numpy as np
import wgpu

from froxel.gpu.resources import create_buffer


@dataclass
class _Slot:
    query_set: Any
    resolve_buffer: Any
    names: list[str]


class GpuTimer:
    """Hands out a begin/end timestamp pair per GPU pass; ``ring`` frames may be in flight.

    wgpu-native reports timestamps in nanoseconds (it applies the Vulkan timestamp period).
    """

    def __init__(self, device: Any, passes_per_frame: int = 64, ring: int = 16) -> None:
        self.device = device
        self.passes_per_frame = passes_per_frame
        self._slots = [self._make_slot() for _ in range(ring)]
        self._current = -1

    def _make_slot(self) -> _Slot:
        n = self.passes_per_frame
        return _Slot(
            self.device.create_query_set(type="timestamp", count=2 * n),
            create_buffer(
                self.device,
                "timestamps",
                wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC,
                size=16 * n,
            ),
            [],
        )

    @property
    def ring(self) -> int:
        return len(self._slots)

    def begin_frame(self) -> int:
        """Start timing a new frame; returns its ticket for :meth:`read`. The ticket's slot is
        reused ``ring`` frames later, so read it before then."""
        self._current = (self._current + 1) % len(self._slots)
        self._slots[self._current].names = []
        return self._current

    def writes(self, name: str) -> dict[str, Any] | None:
        """``timestamp_writes`` for one more GPU pass attributed to node ``name``."""
        slot = self._slots[self._current]
        if len(slot.names) >= self.passes_per_frame:
            return None  # more GPU passes than slots: the rest go untimed
        i = len(slot.names)
        slot.names.append(name)
        return {
            "query_set": slot.query_set,
            "beginning_of_pass_write_index": 2 * i,
            "end_of_pass_write_index": 2 * i + 1,
        }

    def resolve(self, encoder: Any) -> None:
        slot = self._slots[self._current]
        if slot.names:
            encoder.resolve_query_set(
                slot.query_set, 0, 2 * len(slot.names), slot.resolve_buffer, 0
            )

    def read(self, ticket: int | None = None) -> dict[str, float]:
        """Milliseconds per node of a submitted frame (default: the latest); waits for it."""
        slot = self._slots[self._current if ticket is None else ticket]
        if not slot.names:
            return {}
        raw = np.frombuffer(
            self.device.queue.read_buffer(slot.resolve_buffer, 0, 16 * len(slot.names)),
            np.uint64,
        ).reshape(-1, 2)
        out: dict[str, float] = defaultdict(float)
        for name, (t0, t1) in zip(slot.names, raw, strict=True):
            out[name] += max(0.0, float(np.int64(t1 - t0))) * 1e-6
        return dict(out)
