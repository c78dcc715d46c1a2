"""The public Renderer: scene + camera -> images, HDR radiance and AOVs as numpy arrays."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from froxel.gpu.context import GpuContext, get_context, gpu_operation
from froxel.gpu.layouts import CONSTANTS
from froxel.gpu.resources import read_buffer, read_texture
from froxel.gpu.timers import GpuTimer
from froxel.render.frame import FrameContext
from froxel.render.gpu_scene import GpuScene
from froxel.render.graph import CompiledGraph, RenderGraph, View
from froxel.render.ibl import (
    EnvironmentCache,
    GpuEnvironment,
    IblSettings,
    environment_uniforms,
    sun_light_direction,
)
from froxel.render.passes.cluster_bounds import ClusterOptions
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.tonemap import TONEMAPPERS
from froxel.render.shared import SharedResources, shared_resources
from froxel.render.techniques import TECHNIQUES, GraphSettings, build_graph
from froxel.scene.camera import frame_scene
from froxel.scene.environment import Background, Environment
from froxel.scene.types import CameraView, Light, LightType, Scene

DefaultLight = Literal["auto", "on", "off"]
CULL_STATS = CONSTANTS["CULL_STAT_COUNT"]

# The default light: a directional light of pi lux, so that a white Lambertian surface facing
# it has radiance 1, arriving from above and behind the camera's right shoulder.
DEFAULT_LIGHT_LUX = math.pi
DEFAULT_LIGHT_FROM_CAMERA = np.array([0.4, 0.7, 0.6])  # camera space: right, up, back


# EV100 from a moonless night to a sun-lit disk; beyond it, pre-exposed radiance loses precision
# in float16 (the default target) and reaches the limits of float32.
EXPOSURE_RANGE = (-32.0, 32.0)


def exposure_scale(ev100: float) -> float:
    """Lagarde & de Rousiers 2014, "Moving Frostbite to PBR", sec. 5.1: saturation-based
    exposure, 1 / (1.2 * 2^EV100). EV 0 maps radiance 1.2 to 1; +1 EV halves the image."""
    return 1.0 / (1.2 * 2.0**ev100)


def default_light(camera: CameraView) -> tuple[Light, np.ndarray]:
    towards = camera.world[:3, :3] @ DEFAULT_LIGHT_FROM_CAMERA
    towards = towards / np.linalg.norm(towards)
    from froxel.scene.builtin import directional_light_matrix

    return (
        Light(LightType.DIRECTIONAL, intensity=DEFAULT_LIGHT_LUX, name="default light"),
        directional_light_matrix(towards),
    )


@dataclass
class DrawnFrame:
    """A submitted frame whose outputs are still on the GPU."""

    compiled: CompiledGraph
    camera: CameraView
    exposure: float
    gpu_times_ms: dict[str, float]
    cpu_encode_ms: float  # encoding and submitting the command buffer
    cull_stats: dict[str, int]  # light-list totals of culled techniques (else empty)
    cpu_time_ms: float  # the whole draw() call (waiting for the GPU included when sync)
    timer_ticket: int | None = None

    def texture(self, name: str) -> Any:
        return self.compiled.output(name)


@dataclass
class Frame:
    """One rendered frame."""

    image: np.ndarray  # (H, W, 4) uint8, sRGB, alpha = coverage
    camera: CameraView
    hdr: np.ndarray | None = None  # (H, W, 3) float32 linear radiance in scene units
    aovs: dict[str, np.ndarray] = field(default_factory=dict)
    gpu_times_ms: dict[str, float] = field(default_factory=dict)
    cpu_time_ms: float = 0.0
    cull_stats: dict[str, int] = field(default_factory=dict)
    debug: dict[str, np.ndarray] = field(default_factory=dict)

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        return self.image if dtype is None else self.image.astype(dtype)


class Renderer:
    """Renders scenes headless. Settings are attributes; changing one rebuilds only the graph.

    The environment (``env``: an :class:`Environment`, a spec such as ``"sky"``,
    ``"studio.exr"``, ``"uniform:1,1,1"``, or ``None``/``"none"``) lights the scene and, with
    ``background="env"``, is drawn behind it; ``env_intensity`` scales its radiance and
    ``env_rotation`` turns it about +Y (degrees). Its maps are precomputed once and cached.

    >>> r = Renderer(size=(256, 256), brdf="gltf-ms", env="sky")
    >>> frame = r.render(load_builtin("spheres"), hdr=True)
    """

    def __init__(
        self,
        size: tuple[int, int] = (640, 480),
        *,
        technique: str = "forward",
        brdf: str = "gltf-ms",
        diffuse: str = "lambert",
        tonemap: str = "aces",
        exposure: float = 0.0,
        hdr_format: str = "rgba16float",
        default_light: DefaultLight = "auto",
        light_cutoff: float = 1e-4,
        light_list_capacity: int = 1 << 16,
        clusters: ClusterOptions | None = None,
        env: Environment | str | None = "sky",
        env_intensity: float = 1.0,
        env_rotation: float = 0.0,
        background: Background | str = "env",
        ibl: IblSettings | None = None,
        gpu: GpuContext | None = None,
    ) -> None:
        self.gpu = gpu or get_context()
        self.shared: SharedResources = shared_resources(self.gpu)
        self.size = size
        self.technique = technique
        self.brdf = brdf
        self.diffuse = diffuse
        self.tonemap = tonemap
        self.exposure = exposure
        self.hdr_format = hdr_format
        self.default_light = default_light
        self.light_cutoff = light_cutoff
        self.env = env  # the setter parses specs
        self.env_intensity = env_intensity
        self.env_rotation = env_rotation
        self.background = background
        self.ibl = ibl or IblSettings()
        self.environments = EnvironmentCache(self.shared)
        self.timer = GpuTimer(self.gpu.device) if self.gpu.has_timestamps else None
        self._graphs: dict[tuple[Any, ...], RenderGraph] = {}
        self._gpu_scene: GpuScene | None = None
        self._frame_index = 0
        # Entries of the tile/cluster light lists; grows (and the frame is redrawn) whenever a
        # frame needs more.
        self.light_list_capacity = light_list_capacity
        # The froxel grid of clustered techniques: square screen tiles x depth slices.
        self.clusters = clusters or ClusterOptions()
        self._validate()

    @property
    def env(self) -> Environment:
        return self._env

    @env.setter
    def env(self, value: Environment | str | None) -> None:
        self._env = Environment.coerce(value)

    @property
    def background(self) -> Background:
        return self._background

    @background.setter
    def background(self, value: Background | str) -> None:
        self._background = Background.coerce(value)

    def environment_maps(self) -> GpuEnvironment:
        """The precomputed maps of ``env`` (computed now unless cached)."""
        return self.environments.get(self.env, self.ibl)

    def _validate(self) -> None:
        if self.technique not in TECHNIQUES:
            raise ValueError(
                f"technique must be one of {', '.join(TECHNIQUES)}, not {self.technique!r}"
            )
        if self.tonemap not in TONEMAPPERS:
            raise ValueError(f"tonemap must be one of {', '.join(TONEMAPPERS)}")
        if self.default_light not in ("auto", "on", "off"):
            raise ValueError("default_light must be auto, on or off")
        if not (math.isfinite(self.env_intensity) and self.env_intensity >= 0.0):
            raise ValueError(f"env_intensity must be finite and >= 0, not {self.env_intensity}")
        if not math.isfinite(self.env_rotation):
            raise ValueError("env_rotation must be finite")
        lo, hi = EXPOSURE_RANGE
        if not lo <= self.exposure <= hi:  # NaN fails too
            raise ValueError(f"exposure must be an EV100 in {lo:g}..{hi:g}, not {self.exposure}")
        w, h = self.size
        limit = self.gpu.limits.get("max-texture-dimension-2d", 8192)
        if not (1 <= w <= limit and 1 <= h <= limit):
            raise ValueError(f"size {w}x{h} is outside 1..{limit}")
        ShadingOptions(self.brdf, self.diffuse, self.hdr_format)  # type: ignore[arg-type]

    # --- scene upload --------------------------------------------------------------------
    def gpu_scene(self, scene: Scene) -> GpuScene:
        """The uploaded copy of ``scene``, reused while the scene object and version match."""
        cached = self._gpu_scene
        if (
            cached is None
            or cached.scene is not scene
            or cached.version != scene.version
            or cached.light_cutoff != self.light_cutoff
        ):
            cached = GpuScene(self.shared, scene, light_cutoff=self.light_cutoff)
            self._gpu_scene = cached
        return cached

    def graph(
        self, aovs: bool = False, debug: bool = False, hdr_format: str | None = None
    ) -> RenderGraph:
        fmt = hdr_format or self.hdr_format
        settings = GraphSettings(
            ShadingOptions(self.brdf, self.diffuse, fmt),  # type: ignore[arg-type]
            tonemap=self.tonemap,
            with_aovs=aovs,
            with_debug=debug,
            clusters=self.clusters,
        )
        key = (self.technique, settings)
        if key not in self._graphs:
            self._graphs[key] = build_graph(self.technique, settings)
        return self._graphs[key]

    def camera_for(self, scene: Scene, camera: int | CameraView | None) -> CameraView:
        if isinstance(camera, CameraView):
            return camera
        views = scene.camera_views()
        if camera is not None:
            if not 0 <= camera < len(views):
                raise ValueError(f"scene has {len(views)} camera(s); --camera {camera} is not one")
            return views[camera]
        w, h = self.size
        return views[0] if views else frame_scene(scene, w / h)

    def _lights(self, scene: Scene, camera: CameraView) -> list[tuple[Light, np.ndarray]]:
        """The scene's lights, the sky's sun, and the default light: with ``auto`` only when
        the scene has no lights and no environment lights it."""
        lights = scene.light_instances()
        if self.default_light == "on" or (
            self.default_light == "auto" and not lights and not self.env.lights_scene
        ):
            lights = [*lights, default_light(camera)]
        sun = self._sun_light()
        return lights if sun is None else [*lights, sun]

    def _sun_light(self) -> tuple[Light, np.ndarray] | None:
        towards = sun_light_direction(self.env, self.env_rotation)
        sky = self.env.sky_model
        if towards is None or sky is None:
            return None
        color, lux = sky.sun_light()
        if max(color) <= 0.0 or lux <= 0.0:
            return None  # below the horizon
        from froxel.scene.builtin import directional_light_matrix

        light = Light(LightType.DIRECTIONAL, color, lux * self.env_intensity, name="sky sun")
        return light, directional_light_matrix(towards)

    # --- rendering -----------------------------------------------------------------------
    def draw(
        self,
        scene: Scene,
        *,
        camera: int | CameraView | None = None,
        aovs: bool = False,
        debug: bool = False,
        time_s: float = 0.0,
        update_lights: bool = True,
        sync: bool = True,
        hdr_format: str | None = None,
    ) -> DrawnFrame:
        """Encode and submit one frame without reading pixels back (viewers present
        ``drawn.texture("ldr")`` themselves). ``update_lights`` False keeps the lights of the
        previous frame of this scene (benchmarks of static lights). With ``sync`` False the
        call returns without waiting for the GPU; :meth:`collect` reads the frame's timings
        later (light lists are then not grown for that frame). ``hdr_format`` overrides the
        renderer's radiance target for this frame. GPU failures (out of memory, device lost)
        raise GpuError."""
        with gpu_operation(self.gpu, f"drawing {scene.name or 'a scene'}"):
            return self._draw(scene, camera, aovs, debug, time_s, update_lights, sync, hdr_format)

    def _draw(
        self,
        scene: Scene,
        camera: int | CameraView | None,
        aovs: bool,
        debug: bool,
        time_s: float,
        update_lights: bool,
        sync: bool,
        hdr_format: str | None = None,
    ) -> DrawnFrame:
        self._validate()
        t0 = time.perf_counter()
        cam = self.camera_for(scene, camera)
        fresh = self._gpu_scene is None or self._gpu_scene.scene is not scene
        gscene = self.gpu_scene(scene)
        maps = self.environment_maps()
        gscene.set_environment(
            maps,
            environment_uniforms(
                self.env,
                maps,
                intensity=self.env_intensity,
                rotation=self.env_rotation,
                background=self.background,
            ),
        )
        if update_lights or fresh:
            gscene.set_lights(self._lights(scene, cam))
        w, h = self.size
        exposure = exposure_scale(self.exposure)
        uniforms = gscene.write_frame(
            cam, (w, h), exposure=exposure, frame_index=self._frame_index, time=time_s
        )
        graph = self.graph(aovs, debug, hdr_format)
        local = gscene.light_count - gscene.directional_count
        while True:
            view = View(
                w, h, light_slots=_pow2(max(local, 64)), light_capacity=self.light_list_capacity
            )
            compiled = graph.compile(self.gpu.device, view, self.shared)
            ticket, cpu_ms = self._encode_and_submit(gscene, graph, compiled, cam, uniforms)
            drawn = DrawnFrame(
                compiled, cam, exposure, {}, cpu_ms, {}, (time.perf_counter() - t0) * 1e3, ticket
            )
            if not sync:
                return drawn
            self.collect(drawn)
            # Light lists too short for this frame: grow them and draw it again.
            if drawn.cull_stats and drawn.cull_stats["overflow"] > 0:
                self.light_list_capacity = _pow2(drawn.cull_stats["total"])
                continue
            drawn.cpu_time_ms = (time.perf_counter() - t0) * 1e3
            return drawn

    def collect(self, drawn: DrawnFrame) -> DrawnFrame:
        """Wait for a frame drawn with ``sync=False`` and fill in its GPU timings and light-list
        statistics. Frames must be collected before ``timer.ring`` newer ones are drawn."""
        if self.timer is not None and drawn.timer_ticket is not None:
            drawn.gpu_times_ms = self.timer.read(drawn.timer_ticket)
        drawn.cull_stats = _read_cull_stats(self.gpu.device, drawn.compiled)
        return drawn

    def render(
        self,
        scene: Scene,
        *,
        camera: int | CameraView | None = None,
        hdr: bool = False,
        aovs: bool = False,
        debug: bool = False,
        time_s: float = 0.0,
    ) -> Frame:
        """Render one frame and read it back: the sRGB image, and on request linear HDR
        radiance (scene units, before exposure), the surface AOVs, and ``debug`` views (the
        decoded G-buffer layers and per-pixel light-list lengths, where the technique has
        them). With ``hdr`` the frame renders into an rgba32float target, so the radiance read
        back does not clip or lose precision at any exposure."""
        fmt = self.full_range_hdr_format() if hdr else None
        drawn = self.draw(
            scene, camera=camera, aovs=aovs, debug=debug, time_s=time_s, hdr_format=fmt
        )
        with gpu_operation(self.gpu, "reading the frame back"):
            return self._read_back(drawn, hdr=hdr, aovs=aovs, debug=debug)

    def full_range_hdr_format(self) -> str:
        """The radiance target that HDR readback uses: rgba32float, unless the technique
        blends into it and the adapter cannot blend float32 (then the renderer's own)."""
        if self.technique == "deferred-volumes" and "float32-blendable" not in self.gpu.features:
            return self.hdr_format
        return "rgba32float"

    def _read_back(self, drawn: DrawnFrame, *, hdr: bool, aovs: bool, debug: bool) -> Frame:
        device = self.gpu.device
        frame = Frame(
            image=read_texture(device, drawn.texture("ldr")),
            camera=drawn.camera,
            gpu_times_ms=drawn.gpu_times_ms,
            cpu_time_ms=drawn.cpu_time_ms,
            cull_stats=drawn.cull_stats,
        )
        if hdr:
            radiance = read_texture(device, drawn.texture("radiance")).astype(np.float32)
            frame.hdr = radiance[..., :3] / drawn.exposure
        if aovs:
            frame.aovs = read_aovs(device, drawn.compiled)
        if debug:
            frame.debug = {
                name: read_texture(device, drawn.texture(name))
                for name in drawn.compiled.outputs
                if name.startswith("gbuffer.") or name == "light_count"
            }
        return frame

    def _encode_and_submit(
        self,
        gscene: GpuScene,
        graph: RenderGraph,
        compiled: CompiledGraph,
        camera: CameraView,
        uniforms: np.ndarray,
    ) -> tuple[int | None, float]:
        """Encode the graph and submit it; returns the frame's timer ticket and the CPU ms spent
        encoding and submitting."""
        t0 = time.perf_counter()
        device = self.gpu.device
        encoder = device.create_command_encoder(label=f"frame {self._frame_index}")
        ctx = FrameContext(
            device,
            encoder,
            self.shared,
            gscene,
            compiled.view,
            self.timer,
            camera=camera,
            frame=uniforms,
        )
        ticket = self.timer.begin_frame() if self.timer is not None else None
        graph.execute(ctx, compiled)
        if self.timer is not None:
            self.timer.resolve(encoder)
        device.queue.submit([encoder.finish()])
        cpu_ms = (time.perf_counter() - t0) * 1e3
        self._frame_index += 1
        return ticket, cpu_ms


def _pow2(n: int) -> int:
    return 1 << max(0, math.ceil(math.log2(max(n, 1))))


def _read_cull_stats(device: Any, compiled: CompiledGraph) -> dict[str, int]:
    if "cull_stats" not in compiled.outputs:
        return {}
    raw = read_buffer(device, compiled.output("cull_stats"), np.uint32, CULL_STATS)
    return {
        name: int(raw[CONSTANTS[f"CULL_STAT_{name.upper()}"]])
        for name in ("total", "max", "overflow", "cells")
    }


def read_aovs(device: Any, compiled: CompiledGraph) -> dict[str, np.ndarray]:
    pd = read_texture(device, compiled.output("position_depth"))
    normal = read_texture(device, compiled.output("normal"))
    base = read_texture(device, compiled.output("base_color"))
    mat = read_texture(device, compiled.output("material"))
    covered = normal[..., 3] > 0.5
    depth = np.where(covered, pd[..., 3], np.inf).astype(np.float32)
    return {
        "depth": depth,
        "position": pd[..., :3],
        "normal": normal[..., :3],
        "base_color": base[..., :3],
        "metallic": mat[..., 0],
        "roughness": mat[..., 1],
        "occlusion": mat[..., 2],
        "coverage": covered,
    }
