"""GPU timestamps around every GPU pass, summed per render-graph node."""

from __future__ import annotations

from collections import defaultdict
from typing import Any

import numpy as np
import wgpu

from froxel.gpu.resources import create_buffer


class GpuTimer:
    """Hands out a begin/end timestamp pair per GPU pass and reads them back after submit.

    wgpu-native reports timestamps in nanoseconds (it applies the Vulkan timestamp period).
    """

    def __init__(self, device: Any, capacity: int = 64) -> None:
        self.device = device
        self._allocate(capacity)
        self._names: list[str] = []

    def _allocate(self, capacity: int) -> None:
        self.capacity = capacity
        self.query_set = self.device.create_query_set(type="timestamp", count=2 * capacity)
        self.resolve_buffer = create_buffer(
            self.device,
            "timestamps",
            wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC,
            size=16 * capacity,
        )

    def begin_frame(self) -> None:
        self._names = []

    def writes(self, name: str) -> dict[str, Any] | None:
        """``timestamp_writes`` for one more GPU pass attributed to node ``name``."""
        if len(self._names) >= self.capacity:
            return None  # grown for the next frame, see resolve()
        i = len(self._names)
        self._names.append(name)
        return {
            "query_set": self.query_set,
            "beginning_of_pass_write_index": 2 * i,
            "end_of_pass_write_index": 2 * i + 1,
        }

    def resolve(self, encoder: Any) -> None:
        if self._names:
            encoder.resolve_query_set(
                self.query_set, 0, 2 * len(self._names), self.resolve_buffer, 0
            )

    def read(self) -> dict[str, float]:
        """Milliseconds per node of the frame just submitted."""
        if not self._names:
            return {}
        raw = np.frombuffer(
            self.device.queue.read_buffer(self.resolve_buffer, 0, 16 * len(self._names)), np.uint64
        ).reshape(-1, 2)
        out: dict[str, float] = defaultdict(float)
        for name, (t0, t1) in zip(self._names, raw, strict=True):
            out[name] += max(0.0, float(np.int64(t1 - t0))) * 1e-6
        if len(self._names) == self.capacity:
            self._allocate(self.capacity * 2)
        return dict(out)
