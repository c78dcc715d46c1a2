"""What a pass sees while it encodes: the device, the encoder, the uploaded scene (if any), the
frame's extent and views, and the timer."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.gpu.bindings import VIEW_GROUP
from froxel.render.graph import Sizes

if TYPE_CHECKING:
    from froxel.gpu.timers import GpuTimer
    from froxel.render.scene_gpu import GpuScene
    from froxel.render.shared import SharedResources
    from froxel.render.view import View, ViewSet


@dataclass
class FrameContext:
    device: Any
    encoder: Any
    shared: SharedResources
    sizes: Sizes  # the frame's extent and buffer capacities
    scene: GpuScene | None = None  # None for scene-less graphs (IBL precomputation, LUTs)
    views: ViewSet | None = None  # view 0 is the main camera
    timer: GpuTimer | None = None
    node: str = ""  # the render-graph node being encoded, for timings
    # Progressive passes (the path tracer): samples per pixel to add this frame, and whether
    # to drop what was accumulated.
    path_samples: int = 1
    restart: bool = False

    @property
    def extent(self) -> Sizes:
        return self.sizes

    def require_scene(self) -> GpuScene:
        if self.scene is None:
            raise RuntimeError(f"pass {self.node!r} needs a scene, but this graph has none")
        return self.scene

    @property
    def view(self) -> View:
        """The main view (index 0)."""
        if self.views is None or not self.views.views:
            raise RuntimeError(f"pass {self.node!r} needs a view, but this graph has none")
        return self.views.views[0]

    def bind_view(self, encoder_pass: Any, index: int = 0) -> None:
        if self.views is None:
            raise RuntimeError(f"pass {self.node!r} needs a view, but this graph has none")
        encoder_pass.set_bind_group(VIEW_GROUP, self.views.bind_group, [self.views.offset(index)])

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
