"""What a pass sees while it encodes: the device, the encoder, the uploaded scene (if any), the
frame's extent and views, and the timer."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from froxel.gpu.bindings import VIEW_GROUP
from froxel.render.graph import Sizes

if TYPE_CHECKING:
    from froxel.gpu.timers import GpuTimer
    from froxel.render.draw_list import DrawList
    from froxel.render.scene_gpu import GpuScene
    from froxel.render.shared import SharedResources
    from froxel.render.view import View, ViewSet


@dataclass(frozen=True)
class CameraFrame:
    """Per-frame values of the camera pipeline (docs/camera.md): uniforms of its passes, which
    change from frame to frame without rebuilding the graph. Structural choices (which AA,
    how many bloom levels) are graph options instead (``techniques.CameraOptions``)."""

    time: float = 0.0  # the frame's clock in seconds (temporal passes adapt over its steps)
    reset_history: bool = False  # temporal passes drop what they accumulated (a camera cut)
    sample_index: int = 0  # supersampling: this frame's index among the accumulated ones
    bloom_strength: float = 0.04
    exposure_compensation: float = 0.0  # EV; > 0 brightens the auto-exposed image
    exposure_range: tuple[float, float] = (-10.0, 20.0)  # EV100 the meter may choose
    exposure_speed: tuple[float, float] = (3.0, 1.0)  # 1/s towards brighter, darker scenes
    exposure_percentiles: tuple[float, float] = (0.5, 0.95)
    pre_exposure: float = 1.0  # the radiance targets' exposure (FrameUniforms.exposure)
    ao_radius: float = 0.5  # world units: occluders further away do not darken (GTAO, rt AO)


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
    # Drawing (render/draw_list.py): the static lists draw from indirect records (else with
    # direct draws), unless a culling pass set this frame's list of a view.
    indirect: bool = False
    draw_lists: dict[int, DrawList] = field(default_factory=dict)
    draw_calls: int = 0  # draw commands encoded (a multi-draw counts once)
    # The bind groups set on the current GPU pass (set_bind_group skips repeats).
    _bound_pass: Any = None
    _bound: dict[int, tuple[Any, tuple[int, ...]]] = field(default_factory=dict)
    camera: CameraFrame = field(default_factory=CameraFrame)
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

    def draws(self, view: int = 0) -> DrawList:
        """What raster passes draw for ``view`` this frame."""
        if view in self.draw_lists:
            return self.draw_lists[view]
        static = self.require_scene().static_draws
        return static.indirect if self.indirect else static.direct

    def set_bind_group(
        self, encoder_pass: Any, group: int, bind_group: Any, offsets: tuple[int, ...] = ()
    ) -> None:
        """Set a bind group on a compute or render pass unless that pass has it already (a
        frame of many dispatches would otherwise set the scene and view again for each)."""
        if encoder_pass is not self._bound_pass:
            self._bound_pass, self._bound = encoder_pass, {}
        # The objects themselves are kept (and compared): an id could be reused.
        bound = self._bound.get(group)
        if bound is None or bound[0] is not bind_group or bound[1] != offsets:
            encoder_pass.set_bind_group(group, bind_group, list(offsets))
            self._bound[group] = (bind_group, offsets)

    @property
    def unjittered_view(self) -> int:
        """Index of the main view without its sub-pixel jitter (AOVs are sampled at pixel
        centres whatever the antialiasing): ``ViewSet.unjittered``."""
        return 0 if self.views is None else self.views.unjittered

    def bind_view(self, encoder_pass: Any, index: int = 0) -> None:
        if self.views is None:
            raise RuntimeError(f"pass {self.node!r} needs a view, but this graph has none")
        self.set_bind_group(
            encoder_pass, VIEW_GROUP, self.views.bind_group, (self.views.offset(index),)
        )

    def _timed_name(self, part: str) -> str:
        return f"{self.node}.{part}" if part else self.node

    def render_pass(self, *, part: str = "", **descriptor: Any) -> Any:
        """Begin a raster pass, timed and labelled as the current node (or its ``part``: timed
        as "node.part")."""
        name = self._timed_name(part)
        if self.timer is not None:
            writes = self.timer.writes(name)
            if writes is not None:
                descriptor["timestamp_writes"] = writes
        descriptor.setdefault("label", name)
        return self.encoder.begin_render_pass(**descriptor)

    def compute_pass(self, part: str = "") -> Any:
        """Begin a compute pass, timed and labelled as the current node (or its ``part``)."""
        name = self._timed_name(part)
        descriptor: dict[str, Any] = {"label": name}
        if self.timer is not None:
            writes = self.timer.writes(name)
            if writes is not None:
                descriptor["timestamp_writes"] = writes
        return self.encoder.begin_compute_pass(**descriptor)
