"""What a pass sees while it encodes: the device, the encoder, the uploaded scene and the view."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.render.graph import View
from froxel.scene.types import CameraView

if TYPE_CHECKING:
    from froxel.gpu.timers import GpuTimer
    from froxel.render.gpu_scene import GpuScene
    from froxel.render.shared import SharedResources


@dataclass
class FrameContext:
    device: Any
    encoder: Any
    shared: SharedResources
    scene: GpuScene
    view: View
    timer: GpuTimer | None = None
    camera: CameraView | None = None
    frame: np.ndarray | None = None  # the FrameUniforms record uploaded for this view
    node: str = ""  # the render-graph node being encoded, for timings

    def render_pass(self, **descriptor: Any) -> Any:
        """Begin a raster pass, timed and labelled as the current node."""
        if self.timer is not None:
            writes = self.timer.writes(self.node)
            if writes is not None:
                descriptor["timestamp_writes"] = writes
        descriptor.setdefault("label", self.node)
        return self.encoder.begin_render_pass(**descriptor)

    def compute_pass(self) -> Any:
        """Begin a compute pass, timed and labelled as the current node."""
        descriptor: dict[str, Any] = {"label": self.node}
        if self.timer is not None:
            writes = self.timer.writes(self.node)
            if writes is not None:
                descriptor["timestamp_writes"] = writes
        return self.encoder.begin_compute_pass(**descriptor)
