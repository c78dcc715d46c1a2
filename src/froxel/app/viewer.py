"""The interactive viewer: ``froxel view SCENE`` (a glfw window) or :func:`view` (any canvas).

Each frame: camera from the controllers, ``Renderer.draw`` (no readback), an optional debug view
of a graph output, the blit onto the canvas's surface texture, the imgui overlay on top. The
loop logic takes any rendercanvas canvas: glfw for the window, the offscreen canvas for tests,
the Jupyter canvas in a notebook. See docs/viewer.md for controls.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from froxel.errors import AssetError, FroxelError
from froxel.gpu.resources import read_texture
from froxel.gpu.timers import GpuTimer
from froxel.io import OutputSet, save_npy, save_png
from froxel.render import (
    AA_MODES,
    AGX_LOOKS,
    AO_MODES,
    AOV_OUTPUTS,
    BRDF_MODELS,
    CULLING,
    DEBUG_VIEWS,
    DIFFUSE_MODELS,
    EFFECT_MODES,
    RASTERS,
    SHADOW_MODES,
    TECHNIQUES,
    TONEMAPPERS,
    TRANSPARENCY_MODES,
    DrawnFrame,
    Renderer,
)
from froxel.scene.environment import Environment, solar_position
from froxel.scene.orbit import FlyController, OrbitController
from froxel.scene.types import CameraView, Scene

SceneLoader = Callable[[str], Scene]
Event = dict[str, Any]

FLY_KEYS = {"w": (1, 0, 0), "s": (-1, 0, 0), "d": (0, 1, 0), "a": (0, -1, 0)}
FLY_KEYS |= {"e": (0, 0, 1), "q": (0, 0, -1)}
LEFT, RIGHT, MIDDLE = 1, 2, 3  # rendercanvas / jupyter_rfb button numbers


def scene_center_radius(scene: Scene) -> tuple[np.ndarray, float]:
    bounds = scene.bounds()
    if bounds is None:
        return np.zeros(3), 1.0
    lo, hi = bounds
    return (lo + hi) / 2, max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)


class CameraInput:
    """Canvas events to camera controllers.

    Orbit mode: left drag orbits, middle or shift+left drag pans, the wheel zooms. Fly mode: left
    or right drag looks around, WASD moves, Q/E go down/up, the wheel changes speed. A *pinned*
    view (a glTF camera, roll and all) is shown exactly until the first camera input.
    """

    def __init__(self, view: CameraView, scene: Scene, *, pinned: bool) -> None:
        self.mode = "orbit"
        self.viewport = (1, 1)
        self.held: set[str] = set()
        self._drag: tuple[str, float, float] | None = None
        self.reset(view, scene, pinned=pinned)

    def reset(self, view: CameraView, scene: Scene, *, pinned: bool) -> None:
        center, radius = scene_center_radius(scene)
        forward = -view.world[:3, 2] / np.linalg.norm(view.world[:3, 2])
        along = float(np.dot(center - view.position, forward))
        distance = along if along > 1e-3 * radius else radius
        self.orbit = OrbitController.from_view(view, distance)
        self.fly = FlyController.from_view(view, speed=radius * 0.5)
        self.pinned = view if pinned else None

    def set_mode(self, mode: str) -> None:
        """Switch between "orbit" and "fly", keeping the current view."""
        if mode == self.mode:
            return
        current = self.view()
        if mode == "fly":
            self.fly = FlyController.from_view(current, self.fly.speed)
        else:
            self.orbit = OrbitController.from_view(current, self.orbit.distance)
        self.mode = mode

    def _unpin(self) -> None:
        self.pinned = None

    def handle(self, event: Event) -> None:
        kind = event["event_type"]
        if kind == "pointer_down":
            shift = "Shift" in event.get("modifiers", ())
            button = event.get("button", 0)
            if self.mode == "fly" and button in (LEFT, RIGHT):
                action = "look"
            elif button == MIDDLE or (button == LEFT and shift):
                action = "pan"
            elif button == LEFT:
                action = "orbit"
            else:
                return
            self._drag = (action, event["x"], event["y"])
        elif kind == "pointer_move" and self._drag is not None:
            action, x0, y0 = self._drag
            dx, dy = event["x"] - x0, event["y"] - y0
            self._drag = (action, event["x"], event["y"])
            self._unpin()
            if action == "look":
                self.fly.look(dx, dy)
            elif action == "pan":
                self.orbit.pan(dx, dy, self.viewport[1])
            else:
                self.orbit.orbit(dx, dy)
        elif kind == "pointer_up":
            self._drag = None
        elif kind == "wheel":
            steps = event.get("dy", 0.0) / 100.0
            if self.mode == "fly":
                self.fly.scale_speed(steps)
            else:
                self._unpin()
                self.orbit.zoom(steps)
        elif kind == "key_down" and event["key"].lower() in FLY_KEYS:
            self.held.add(event["key"].lower())
        elif kind == "key_up":
            self.held.discard(event["key"].lower())

    def update(self, dt: float) -> None:
        """Move the fly camera by the keys held for ``dt`` seconds."""
        if self.mode != "fly" or not self.held:
            return
        axes = np.sum([FLY_KEYS[k] for k in self.held], axis=0)
        self._unpin()
        self.fly.move(float(axes[0]), float(axes[1]), float(axes[2]), dt)

    def view(self) -> CameraView:
        if self.pinned is not None:
            return self.pinned
        return self.fly.view() if self.mode == "fly" else self.orbit.view()


class LightRig:
    """Light count and light animation, done on the scene's light nodes.

    The renderer packs lights from the nodes every frame, so neither touches the uploaded
    geometry. Animation turns free light nodes (no mesh, no children) about the vertical axis
    through the scene's centre; :meth:`restore` puts the nodes back.
    """

    RADIANS_PER_SECOND = 0.6

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.pivot, _ = scene_center_radius(scene)
        # (node index, light index, local matrix, parent's world matrix)
        self._lights: list[tuple[int, int, np.ndarray, np.ndarray]] = []
        for inst in scene.walk():
            node = scene.nodes[inst.node]
            if node.light is not None:
                parent = inst.world @ np.linalg.inv(node.matrix)
                self._lights.append((inst.node, node.light, node.matrix.copy(), parent))
        self.count = len(self._lights)
        self.animate = False
        self.angle = 0.0

    @property
    def total(self) -> int:
        return len(self._lights)

    def advance(self, dt: float) -> None:
        if self.animate:
            self.angle = (self.angle + self.RADIANS_PER_SECOND * dt) % (2 * math.pi)
        self.apply()

    def apply(self) -> None:
        c, s = math.cos(self.angle), math.sin(self.angle)
        turn = np.eye(4)
        turn[0, 0], turn[0, 2], turn[2, 0], turn[2, 2] = c, s, -s, c
        about = np.eye(4)
        about[:3, 3] = self.pivot
        back = np.eye(4)
        back[:3, 3] = -self.pivot
        rotation = about @ turn @ back
        for i, (index, light, local, parent) in enumerate(self._lights):
            node = self.scene.nodes[index]
            node.light = light if i < self.count else None
            if node.mesh is None and not node.children:
                node.matrix = np.linalg.inv(parent) @ rotation @ parent @ local

    def restore(self) -> None:
        for index, light, local, _ in self._lights:
            self.scene.nodes[index].light = light
            self.scene.nodes[index].matrix = local.copy()


class AnimationPlayer:
    """Plays, pauses and scrubs the scene's glTF animations (``Scene.set_time``).

    While playing, time advances with the frame clock and loops over the animation's duration.
    The renderer re-reads a changed pose into the uploaded scene (``Scene.transforms_version``;
    skins and morph targets are deformed on the GPU, geometry is never re-uploaded).
    """

    def __init__(self, scene: Scene, animation: int = 0, time_s: float = 0.0) -> None:
        self.scene = scene
        self.index = animation if scene.animations else 0
        self.time = time_s
        self.playing = False
        self.speed = 1.0
        if scene.animations:
            scene.set_time(self.time, self.index)

    @property
    def duration(self) -> float:
        if not self.scene.animations:
            return 0.0
        return self.scene.animations[self.index].duration

    def toggle(self) -> None:
        self.playing = not self.playing and bool(self.scene.animations)

    def select(self, index: int) -> None:
        self.index = index
        self.seek(0.0)

    def seek(self, time_s: float) -> None:
        """Pose the scene at ``time_s`` (clamped to the animation's span)."""
        self.time = min(max(time_s, 0.0), self.duration)
        if self.scene.animations:
            self.scene.set_time(self.time, self.index)

    def advance(self, dt: float) -> None:
        if self.playing and self.duration > 0.0:
            self.seek((self.time + dt * self.speed) % self.duration)


class FrameStats:
    """Frame intervals for the graph and smoothed per-pass GPU times for the table."""

    def __init__(self, history: int = 240, smoothing: float = 0.05) -> None:
        self.frame_ms: deque[float] = deque(maxlen=history)
        self.gpu_ms: dict[str, float] = {}
        self.smoothing = smoothing
        self._last: float | None = None

    def add(self, now: float, gpu_times: dict[str, float]) -> None:
        if self._last is not None:
            self.frame_ms.append((now - self._last) * 1e3)
        self._last = now
        a = self.smoothing
        self.gpu_ms = {
            name: t if name not in self.gpu_ms else (1 - a) * self.gpu_ms[name] + a * t
            for name, t in gpu_times.items()
        }

    @property
    def fps(self) -> float:
        if not self.frame_ms:
            return 0.0
        mean = float(np.mean(self.frame_ms))
        return 1e3 / mean if mean > 0 else 0.0


@dataclass(frozen=True)
class ViewerOptions:
    camera: int | None = None  # the scene's glTF camera to start from
    frames: int | None = None  # test hook: close after this many frames
    screenshot: Path | None = None  # written after the last frame (--frames) and by F12 / P
    hdr_screenshot: bool = False  # with every screenshot, linear radiance as <name>.npy
    overlay: bool = True
    animation: int = 0  # the glTF animation the player starts on
    time: float = 0.0  # and its time in seconds
    play: bool = False  # play from the start
    variant: str | None = None  # the KHR_materials_variants variant to show first


# Settings that some Renderer builds have; the overlay shows each one the renderer has.
# name -> (label, slider range for floats)
OPTIONAL_SETTINGS: dict[str, tuple[str, tuple[float, float] | None]] = {
    "environment": ("environment", None),
    "environment_intensity": ("env. intensity", (0.0, 4.0)),
    "sort_triangles": ("sort triangles", None),
    "denoise": ("denoise ray-traced effects", None),
}
SETTING_CHOICES: dict[str, Callable[[], list[str]]] = {
    "technique": lambda: list(TECHNIQUES),
    "transparency": lambda: list(TRANSPARENCY_MODES),
    "brdf": lambda: list(BRDF_MODELS),
    "diffuse": lambda: list(DIFFUSE_MODELS),
    "tonemap": lambda: list(TONEMAPPERS),
    "culling": lambda: list(CULLING),
    "raster": lambda: list(RASTERS),
    "look": lambda: list(AGX_LOOKS),
    "aa": lambda: list(AA_MODES),
    "shadows": lambda: list(SHADOW_MODES),
    "ao": lambda: list(AO_MODES),
    "reflections": lambda: list(EFFECT_MODES),
    "gi": lambda: list(EFFECT_MODES),
}
PCF_KERNELS = [1, 3, 5, 7, 9]
# The camera pipeline's other settings (docs/camera.md): the overlay's "Camera" section.
CAMERA_SETTINGS = frozenset(
    {
        "msaa_samples",
        "bloom",
        "exposure_compensation",
        "ao_radius",
        "color_lut",
        "env",
        "aerial_perspective",
    }
)


class Viewer:
    """Renders ``scene`` continuously onto ``canvas`` with camera input and an overlay."""

    def __init__(
        self,
        canvas: Any,
        scene: Scene,
        renderer: Renderer,
        options: ViewerOptions | None = None,
        *,
        loader: SceneLoader | None = None,
        error: str | None = None,
    ) -> None:
        self.canvas = canvas
        self.renderer = renderer
        self.options = options or ViewerOptions()
        self.loader = loader
        self.error = error
        self.gpu = renderer.gpu
        self.context = canvas.get_context("wgpu")
        surface_format = self.context.get_preferred_format(self.gpu.adapter)
        self.context.configure(device=self.gpu.device, format=surface_format)
        self.timer = (
            GpuTimer(self.gpu.device, passes_per_frame=4, ring=1)
            if self.gpu.has_timestamps
            else None
        )
        self.stats = FrameStats()
        self.debug_view: str | None = None
        self.frames_drawn = 0
        # Whether a scene ever loaded (an error-screen start has none), and the error that
        # ends a --frames run with a non-zero exit (a failed screenshot, a GPU error).
        self.scene_loaded = error is None
        self.failure: FroxelError | None = None
        self._time_s = 0.0  # the animation time of the last frame
        self.last: DrawnFrame | None = None
        self._shown: Any = None  # the display texture of the last frame
        self._revert: tuple[str, Any] | None = None
        self._screenshot_wanted: Path | None = None
        self._start = self._time = time.perf_counter()
        self.sky_hour = 12.0  # the sun-time slider (a sky environment)
        self.sky_latitude = 45.0
        self.scene = scene
        o = self.options
        if o.variant is not None:
            try:
                scene.select_variant(o.variant)
            except ValueError as exc:
                self.show_error(str(exc))
        self._start_scene(scene, o.camera, o.animation, o.time, o.play)
        self.overlay = Overlay(self) if self.options.overlay else None
        canvas.add_event_handler(self._on_event, "pointer_down", "pointer_move", "pointer_up")
        canvas.add_event_handler(self._on_event, "wheel", "key_down", "key_up")
        canvas.request_draw(self.draw_frame)

    # --- scene and camera ------------------------------------------------------------------
    def _start_scene(
        self,
        scene: Scene,
        camera: int | None,
        animation: int = 0,
        time_s: float = 0.0,
        play: bool = False,
    ) -> None:
        self.scene = scene
        self.lights = LightRig(scene)
        try:
            self.player = AnimationPlayer(scene, animation, time_s)
        except ValueError as exc:
            self.show_error(str(exc))
            self.player = AnimationPlayer(scene)
        self.player.playing = play and bool(scene.animations)
        views = scene.camera_views()
        if camera is not None and not 0 <= camera < len(views):
            self.show_error(f"scene has {len(views)} camera(s); camera {camera} is not one")
            camera = None
        w, h = self.renderer.size
        # The same first view as ``froxel render``: the chosen or first glTF camera, shown
        # exactly, else the auto framing (as an orbit around the scene's centre).
        view = self.renderer.camera_for(scene, camera)
        self.input = CameraInput(view, scene, pinned=bool(views))
        self.input.viewport = (w, h)
        if not views:
            self.frame_all()

    def load(self, spec: str) -> bool:
        """Load a scene (``builtin:NAME`` or a glTF path); on failure show why and keep the old."""
        if self.loader is None:
            self.show_error("this viewer has no scene loader")
            return False
        try:
            scene = self.loader(spec)
            self.renderer.gpu_scene(scene)  # upload now, so a GPU-side failure is caught too
        except (FroxelError, OSError, ValueError) as exc:
            self.show_error(f"could not load {spec}: {exc}")
            return False
        self.lights.restore()
        self._start_scene(scene, None)
        self.error = None
        self.scene_loaded = True
        return True

    def select_camera(self, index: int) -> None:
        """Show the scene's glTF camera ``index`` exactly (the controllers start from it)."""
        views = self.scene.camera_views()
        if 0 <= index < len(views):
            self.input.reset(views[index], self.scene, pinned=True)
            self.renderer.reset_history()  # a cut: TAA and exposure start over

    def pinned_camera(self) -> int | None:
        """Which glTF camera is shown exactly, if the user has not moved away from it."""
        pinned = self.input.pinned
        if pinned is None:
            return None
        for i, view in enumerate(self.scene.camera_views()):
            if view.camera == pinned.camera and np.array_equal(view.world, pinned.world):
                return i
        return None

    def frame_all(self) -> None:
        w, h = self.renderer.size
        self.input.set_mode("orbit")
        self.input.orbit = OrbitController.framing(self.scene, w / h)
        self.input.pinned = None
        self.renderer.reset_history()

    def show_error(self, message: str) -> None:
        self.error = message
        print(f"froxel view: {message}", file=sys.stderr)

    # --- settings --------------------------------------------------------------------------
    def set_setting(self, name: str, value: Any) -> None:
        """Change one renderer setting; only the render graph is rebuilt, never the upload.
        If the next frame fails with it, the old value comes back and the error is shown."""
        if name in SETTING_CHOICES and value not in SETTING_CHOICES[name]():
            raise ValueError(f"{name} must be one of {', '.join(SETTING_CHOICES[name]())}")
        known = name in SETTING_CHOICES or name in OPTIONAL_SETTINGS or name in CAMERA_SETTINGS
        if not known and name not in ("exposure", "shadow_settings"):
            raise ValueError(f"the viewer has no setting {name!r}")
        if not hasattr(self.renderer, name):
            raise ValueError(f"this renderer has no setting {name!r}")
        self._revert = (name, getattr(self.renderer, name))
        try:
            setattr(self.renderer, name, value)
        except (FroxelError, OSError, ValueError) as exc:  # e.g. a broken .cube file
            self._revert = None
            self.show_error(f"{name}: {exc}")

    def set_sun_time(self, hour: float) -> None:
        """Move the sky's sun to a local solar time (the viewer's slider): the sky's maps are
        rebuilt in memory only, in one submission."""
        sky = self.renderer.env.sky_model
        if sky is None:
            raise ValueError("the environment is not a sky")
        elevation, azimuth = solar_position(hour, self.sky_latitude, 172)
        self.sky_hour = hour
        self.renderer.persist_environments = False
        moved = dataclasses.replace(sky, sun_elevation=elevation, sun_azimuth=azimuth)
        self.set_setting("env", Environment.sky(moved))

    def set_shadow_option(self, name: str, value: Any) -> None:
        """One field of the renderer's ShadowSettings (budget, pcf, ...), as a setting."""
        settings = dataclasses.replace(self.renderer.shadow_settings, **{name: value})
        self.set_setting("shadow_settings", settings)

    def debug_views(self) -> list[str]:
        """The debug views the current technique's graph can show."""
        outputs = set(self.last.compiled.outputs) if self.last is not None else set()
        return [
            name
            for name, v in DEBUG_VIEWS.items()
            if v.output in outputs or v.output in AOV_OUTPUTS
        ]

    # --- the frame -------------------------------------------------------------------------
    def _on_event(self, event: Event) -> None:
        kind = event["event_type"]
        if kind == "key_down":
            key = event["key"]
            if key == "Escape":
                self.canvas.close()
                return
            if key.lower() == "h" and self.overlay is not None:
                self.overlay.visible = not self.overlay.visible
            elif key.lower() == "p" or key == "F12":
                self._screenshot_wanted = self.options.screenshot or default_screenshot_path()
            elif key.lower() == "f":
                self.frame_all()
            elif key == " ":
                self.player.toggle()
            elif key == "Tab":
                self.input.set_mode("orbit" if self.input.mode == "fly" else "fly")
            elif key.isdigit() and key != "0":
                self.select_camera(int(key) - 1)
        self.input.handle(event)

    def draw_frame(self) -> None:
        """One frame; a FroxelError (GPU, output) is shown and ends a --frames run, which then
        exits non-zero (the canvas loop would only log it and go on)."""
        try:
            self._draw_frame()
        except FroxelError as exc:
            self.show_error(str(exc))
            self.failure = exc
            if self.options.frames is not None:
                self.canvas.close()

    def _draw_frame(self) -> None:
        now = time.perf_counter()
        dt, self._time = min(now - self._time, 0.25), now
        w, h = self.canvas.get_physical_size()
        if (w, h) != tuple(self.renderer.size):
            # The graph recompiles for the new view: its old targets go with the old compile.
            self.renderer.size = (w, h)
        self.input.viewport = (w, h)
        self.input.update(dt)
        self.lights.advance(dt)
        self.player.advance(dt)
        self._time_s = now - self._start
        drawn = self._render(self._time_s)
        surface = self.context.get_current_texture()
        _, radius = scene_center_radius(self.scene)
        image = self.renderer.present(
            drawn, surface, debug_view=self.debug_view, scene_radius=radius, timer=self.timer
        )
        times = dict(drawn.gpu_times_ms)
        if self.timer is not None:
            times.update(self.timer.read())
        self.last, self._shown = drawn, image
        self.stats.add(now, times)
        if self.overlay is not None:
            self.overlay.render()
        self.frames_drawn += 1
        last_frame = self.options.frames is not None and self.frames_drawn >= self.options.frames
        if last_frame and self.options.screenshot is not None:
            self._screenshot_wanted = self.options.screenshot
        if self._screenshot_wanted is not None:
            wanted, self._screenshot_wanted = self._screenshot_wanted, None
            if self.scene_loaded:
                self.save_screenshot(wanted)
            else:
                self.show_error(f"no screenshot {wanted}: no scene was loaded")
        if last_frame:
            self.canvas.close()

    def _render(self, time_s: float) -> DrawnFrame:
        """Draw the scene; if that fails after a settings change, revert it and show why."""
        debug = DEBUG_VIEWS.get(self.debug_view or "")
        aovs = debug is not None and debug.output in AOV_OUTPUTS
        view = self.input.view()
        try:
            drawn = self.renderer.draw(self.scene, camera=view, aovs=aovs, time_s=time_s)
        except (FroxelError, ValueError) as exc:
            if self._revert is None:
                raise
            name, old = self._revert
            self._revert = None
            setattr(self.renderer, name, old)
            self.show_error(f"{name}: {exc}")
            drawn = self.renderer.draw(self.scene, camera=view, aovs=aovs, time_s=time_s)
        self._revert = None
        return drawn

    def save_screenshot(self, path: Path) -> list[Path]:
        """The last frame as shown without the overlay (PNG), and on request linear radiance
        (.npy, rendered again in float32 like ``froxel render --hdr-out``), written together;
        a failure raises OutputError naming the path."""
        if self.last is None:
            raise RuntimeError("no frame drawn yet")
        image = read_texture(self.gpu.device, self._shown)[..., :3]
        out = OutputSet()
        out.add(path, lambda p: save_png(p, image))
        if self.options.hdr_screenshot:
            frame = self.renderer.render(
                self.scene, camera=self.last.camera, hdr=True, time_s=self._time_s
            )
            assert frame.hdr is not None
            hdr = frame.hdr
            out.add(path.with_suffix(".npy"), lambda p: save_npy(p, hdr))
        written = [Path(p) for p in out.commit()]
        for p in written:
            print(f"wrote {p}")
        return written

    def close(self) -> None:
        self.lights.restore()
        self.canvas.close()


def default_screenshot_path() -> Path:
    return Path(time.strftime("froxel-%Y%m%d-%H%M%S.png"))


class Overlay:
    """The imgui overlay, drawn by wgpu-py's ImguiRenderer over the presented frame."""

    ERROR_COLOR = (1.0, 0.35, 0.3, 1.0)

    def __init__(self, viewer: Viewer) -> None:
        from imgui_bundle import imgui

        from froxel.gpu.overlay import ImguiRenderer

        self.imgui = imgui
        self.viewer = viewer
        self.visible = True
        self.scene_spec = ""
        self.lut_path = ""
        self.renderer = ImguiRenderer(viewer.gpu.device, viewer.canvas)
        self.renderer.set_gui(self._gui)
        imgui.get_io().set_ini_filename("")  # no imgui.ini next to the user's files

    def render(self) -> None:
        # Rendered when hidden too (with no window), so imgui stops capturing the pointer.
        self.renderer.render()

    def _gui(self) -> None:
        if not self.visible:
            return
        imgui, v = self.imgui, self.viewer
        imgui.set_next_window_pos((8, 8), imgui.Cond_.first_use_ever)
        imgui.set_next_window_bg_alpha(0.8)
        flags = imgui.WindowFlags_.always_auto_resize
        if imgui.begin("froxel", None, flags)[0]:
            self._performance()
            if v.error:
                imgui.push_text_wrap_pos(360)
                imgui.text_colored(self.ERROR_COLOR, v.error)
                imgui.pop_text_wrap_pos()
                if imgui.small_button("dismiss"):
                    v.error = None
            if imgui.collapsing_header("Scene and camera"):
                self._scene()
            scene = v.scene
            open_flag = imgui.TreeNodeFlags_.default_open
            if (scene.animations or scene.variants) and imgui.collapsing_header(
                "Animation and variants", open_flag
            ):
                self._animation()
            if imgui.collapsing_header("Shading", imgui.TreeNodeFlags_.default_open):
                self._shading()
            if imgui.collapsing_header("Camera"):
                self._camera()
            if imgui.collapsing_header("Shadows"):
                self._shadows()
            if imgui.collapsing_header("Debug view"):
                self._debug_view()
            imgui.text_disabled(
                "H overlay  P/F12 screenshot  F frame all  Tab fly  Space play  Esc quit"
            )
        imgui.end()

    def _performance(self) -> None:
        imgui, v = self.imgui, self.viewer
        w, h = v.renderer.size
        imgui.text(f"{v.gpu.name}  {w}x{h}")
        frames = np.array(v.stats.frame_ms, dtype=np.float32)
        last = f"{frames[-1]:.1f} ms" if frames.size else ""
        imgui.text(f"{v.stats.fps:6.1f} FPS  frame {last}")
        if frames.size:
            imgui.plot_lines("##frame", frames, graph_size=(280, 40), scale_min=0.0)
        gpu = v.stats.gpu_ms
        if gpu and imgui.begin_table("passes", 2, imgui.TableFlags_.row_bg):
            for name, ms in [*gpu.items(), ("total", sum(gpu.values()))]:
                imgui.table_next_row()
                imgui.table_next_column()
                imgui.text(name)
                imgui.table_next_column()
                imgui.text(f"{ms:8.3f} ms")
            imgui.end_table()
        elif not v.gpu.has_timestamps:
            imgui.text_disabled("no GPU timestamps on this adapter")

    def _scene(self) -> None:
        imgui, v = self.imgui, self.viewer
        entered, self.scene_spec = imgui.input_text(
            "##scene", self.scene_spec, imgui.InputTextFlags_.enter_returns_true
        )
        imgui.same_line()
        if (imgui.button("load") or entered) and self.scene_spec:
            v.load(self.scene_spec)
        views = v.scene.camera_views()
        if views:
            names = ["free"] + [view.camera.name or f"camera {i}" for i, view in enumerate(views)]
            pinned = v.pinned_camera()
            changed, index = imgui.combo("camera", 0 if pinned is None else pinned + 1, names)
            if changed and index > 0:
                v.select_camera(index - 1)
        if imgui.radio_button("orbit", v.input.mode == "orbit"):
            v.input.set_mode("orbit")
        imgui.same_line()
        if imgui.radio_button("fly", v.input.mode == "fly"):
            v.input.set_mode("fly")
        imgui.same_line()
        if imgui.button("frame all"):
            v.frame_all()
        rig = v.lights
        if rig.total > 1:
            _, rig.count = imgui.slider_int("lights", rig.count, 0, rig.total)
        if rig.total:
            _, rig.animate = imgui.checkbox("animate lights", rig.animate)

    def _animation(self) -> None:
        imgui, player, scene = self.imgui, self.viewer.player, self.viewer.scene
        if scene.variants:
            variants = ["default", *scene.variants]
            active = scene.active_variant
            changed, index = imgui.combo(
                "variant", 0 if active is None else variants.index(active), variants
            )
            if changed:
                scene.select_variant(None if index == 0 else variants[index])
        animations = self.viewer.scene.animations
        if not animations:
            return
        names = [a.name or f"animation {i}" for i, a in enumerate(animations)]
        changed, index = imgui.combo("animation", player.index, names)
        if changed:
            player.select(index)
        if imgui.button("pause" if player.playing else "play"):
            player.toggle()
        imgui.same_line()
        changed, t = imgui.slider_float("time (s)", player.time, 0.0, player.duration, "%.2f")
        if changed:
            player.playing = False
            player.seek(t)

    def _shading(self) -> None:
        imgui, v = self.imgui, self.viewer
        for name, choices in SETTING_CHOICES.items():
            items = choices()
            current = getattr(v.renderer, name)
            changed, index = imgui.combo(name, items.index(current), items)
            if changed:
                v.set_setting(name, items[index])
        exposure = v.renderer.exposure
        if exposure != "auto":
            changed, ev = imgui.slider_float("exposure (EV)", float(exposure), -10.0, 20.0, "%.1f")
            if changed:
                v.set_setting("exposure", ev)
        for name, (label, span) in OPTIONAL_SETTINGS.items():
            if hasattr(v.renderer, name):
                self._optional(name, label, span)

    def _camera(self) -> None:
        """The camera pipeline: AA samples, bloom, auto-exposure, colour grading, AO, the sun."""
        imgui, v = self.imgui, self.viewer
        r = v.renderer
        if r.aa == "msaa":
            counts = [2, 4, 8]
            changed, i = imgui.combo("msaa samples", counts.index(r.msaa_samples), ["2", "4", "8"])
            if changed:
                v.set_setting("msaa_samples", counts[i])
        changed, on = imgui.checkbox("bloom", r.bloom > 0.0)
        if changed:
            v.set_setting("bloom", 0.04 if on else 0.0)
        if r.bloom > 0.0:
            changed, strength = imgui.slider_float("bloom strength", r.bloom, 0.001, 0.3, "%.3f")
            if changed:
                v.set_setting("bloom", strength)
        changed, auto = imgui.checkbox("auto exposure", r.exposure == "auto")
        if changed:
            v.set_setting("exposure", "auto" if auto else 0.0)
        if r.exposure == "auto":
            changed, ev = imgui.slider_float(
                "compensation (EV)", r.exposure_compensation, -5.0, 5.0, "%.1f"
            )
            if changed:
                v.set_setting("exposure_compensation", ev)
        if r.ao != "off":
            changed, radius = imgui.slider_float("AO radius", r.ao_radius, 0.05, 5.0, "%.2f")
            if changed:
                v.set_setting("ao_radius", radius)
        flags = imgui.InputTextFlags_.enter_returns_true
        changed, self.lut_path = imgui.input_text("LUT (.cube)", self.lut_path, flags)
        if changed:
            v.set_setting("color_lut", self.lut_path or None)
        if r.env.sky_model is not None:
            changed, hour = imgui.slider_float("sun time (h)", v.sky_hour, 4.0, 20.0, "%.2f")
            if changed:
                v.set_sun_time(hour)
            changed, on = imgui.checkbox("aerial perspective", r.aerial_perspective)
            if changed:
                v.set_setting("aerial_perspective", on)

    def _shadows(self) -> None:
        imgui, v = self.imgui, self.viewer
        settings = v.renderer.shadow_settings
        # The method (off, maps, rt) is the Shading panel's "shadows"; these tune the maps.
        imgui.text(f"method: {v.renderer.shadows}")
        changed, budget = imgui.slider_int("budget (point/spot)", settings.budget, 0, 256)
        if changed:
            v.set_shadow_option("budget", budget)
        labels = [f"{k}x{k}" for k in PCF_KERNELS]
        changed, index = imgui.combo("PCF", PCF_KERNELS.index(settings.pcf), labels)
        if changed:
            v.set_shadow_option("pcf", PCF_KERNELS[index])
        changed, cascades = imgui.slider_int("cascades", settings.cascades, 1, 4)
        if changed:
            v.set_shadow_option("cascades", cascades)
        changed, cache = imgui.checkbox("cache static maps", settings.cache)
        if changed:
            v.set_shadow_option("cache", cache)
        plan = v.renderer.shadow_plan
        if plan is not None:
            imgui.text(f"{len(plan.shadowed)} lights shadowed, {plan.dropped} over budget")

    def _optional(self, name: str, label: str, span: tuple[float, float] | None) -> None:
        imgui, v = self.imgui, self.viewer
        value = getattr(v.renderer, name)
        if isinstance(value, bool):
            changed, value = imgui.checkbox(label, value)
        elif isinstance(value, float) and span is not None:
            changed, value = imgui.slider_float(label, value, span[0], span[1])
        else:
            flags = imgui.InputTextFlags_.enter_returns_true
            changed, value = imgui.input_text(label, "" if value is None else str(value), flags)
        if changed:
            v.set_setting(name, value)

    def _debug_view(self) -> None:
        imgui, v = self.imgui, self.viewer
        names = ["final image", *v.debug_views()]
        current = names.index(v.debug_view) if v.debug_view in names else 0
        changed, index = imgui.combo("view", current, names)
        if changed:
            v.debug_view = None if index == 0 else names[index]


def view(
    scene: Scene | str,
    canvas: Any = None,
    options: ViewerOptions | None = None,
    **renderer_settings: Any,
) -> Viewer:
    """Open a viewer on any rendercanvas canvas (default: ``rendercanvas.auto``, which is the
    Jupyter widget in a notebook and a glfw window elsewhere). In a notebook, show
    ``viewer.canvas`` as a cell's result."""
    from froxel.app.scenes import load_scene

    loaded = load_scene(scene) if isinstance(scene, str) else scene
    assert isinstance(loaded, Scene)
    if canvas is None:
        from rendercanvas.auto import RenderCanvas

        canvas = RenderCanvas(
            size=renderer_settings.get("size", (640, 480)), update_mode="continuous"
        )
    renderer = Renderer(**renderer_settings)
    return Viewer(canvas, loaded, renderer, options, loader=_loader())


def _loader(
    lights: int | None = None,
    allow_paths: Sequence[str] = (),
    light_sizes: tuple[float | None, float | None] = (None, None),
    objects: int | None = None,
) -> SceneLoader:
    from froxel.app.scenes import load_scene, size_lights

    def load(spec: str) -> Scene:
        # --objects sizes builtin:city only; other scenes opened in the window ignore it.
        scene = load_scene(spec, lights, allow_paths, objects if spec == "builtin:city" else None)
        assert isinstance(scene, Scene)
        size_lights(scene, *light_sizes)
        return scene

    return load


def run_window(
    spec: str,
    renderer: Renderer,
    options: ViewerOptions,
    *,
    vsync: bool = True,
    lights: int | None = None,
    allow_paths: Sequence[str] = (),
    light_sizes: tuple[float | None, float | None] = (None, None),
    objects: int | None = None,
) -> int:
    """``froxel view``: a glfw window until Esc, the window's close button or ``frames``.
    ``lights`` is the --lights option (builtin:lights count, or lights scattered over any
    scene), ``light_sizes`` --light-radius and --light-angle, ``objects`` --objects
    (builtin:city's size)."""
    _require_display()
    from rendercanvas.glfw import RenderCanvas, loop

    loader = _loader(lights, allow_paths, light_sizes, objects)
    error = None
    try:
        scene = loader(spec)
    except FroxelError as exc:
        # Start on an empty scene and say why: a typo in the path should not cost the window.
        scene, error = Scene(name="empty"), f"could not load {spec}: {exc}"
        print(f"froxel view: {error}", file=sys.stderr)
    canvas = RenderCanvas(
        size=renderer.size,
        title=f"froxel - {spec} - $fps FPS",
        update_mode="continuous" if vsync else "fastest",
        max_fps=1000,
        vsync=vsync,
    )
    viewer = Viewer(canvas, scene, renderer, options, loader=loader, error=error)
    loop.run()
    viewer.lights.restore()
    return exit_status(viewer)


def exit_status(viewer: Viewer) -> int:
    """0, or the exit code of what went wrong: the scene never loaded (a batch caller must
    see it), a screenshot or a frame failed."""
    if viewer.failure is not None:
        return viewer.failure.exit_code
    return 0 if viewer.scene_loaded else AssetError.exit_code


def _require_display() -> None:
    """Fail with a clear message where glfw has no display (glfw would abort the process)."""
    import warnings

    import glfw

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", glfw.GLFWError)
        if glfw.init():
            return
    raise FroxelError(
        "froxel view needs a display and glfw found none: set DISPLAY (X11) or "
        "WAYLAND_DISPLAY, or run under a virtual one: xvfb-run froxel view ..."
    )
