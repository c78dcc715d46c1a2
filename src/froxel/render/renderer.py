"""The public Renderer: scene + camera -> images, HDR radiance and AOVs as numpy arrays."""

from __future__ import annotations

import dataclasses
import hashlib
import math
import time
import warnings
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from froxel.gpu.context import GpuContext, get_context, gpu_operation
from froxel.gpu.draws import FIRST_INSTANCE_FEATURE
from froxel.gpu.layouts import CONSTANTS, FRAGMENT_NODE, TONEMAP
from froxel.gpu.resources import (
    BufferUsage,
    TextureUsage,
    create_buffer,
    create_texture,
    read_buffer,
    read_texture,
)
from froxel.gpu.timers import GpuTimer
from froxel.render.frame import CameraFrame, FrameContext
from froxel.render.graph import CompiledGraph, RenderGraph, Sizes
from froxel.render.ibl import EnvironmentCache, GpuEnvironment, IblSettings, environment_uniforms
from froxel.render.lighting import (
    DefaultLight,
    SceneLights,
    frame_light_arrays,
    pack_light_arrays,
)
from froxel.render.passes.bloom import bloom_levels
from froxel.render.passes.cluster_bounds import ClusterOptions
from froxel.render.passes.instance_cull import (
    COMPUTE_RASTER_FEATURES,
    RASTER_MODES,
    decode_instance_stats,
)
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.path_trace import MAX_BOUNCES
from froxel.render.passes.taa import supersample_offsets, taa_jitter
from froxel.render.passes.tonemap import (
    AGX_LOOKS,
    LUT_FORMAT,
    LUT_IMPORT,
    LUT_PARAMS_IMPORT,
    LUT_PARAMS_SLOT,
    LUT_SLOT,
    TONEMAPPERS,
)
from froxel.render.passes.transparent import TransparencyOptions
from froxel.render.present import DEBUG_VIEWS, DebugViewRunner, Presenter
from froxel.render.scene_gpu import GpuScene
from froxel.render.scene_gpu.budget import parse_bytes
from froxel.render.scene_gpu.shadow_maps import ShadowMaps
from froxel.render.shadows import (
    MAX_DIRECTIONAL,
    ShadowPlan,
    ShadowSettings,
    layers_to_draw,
    plan_shadows,
)
from froxel.render.shared import SharedResources, shared_resources
from froxel.render.techniques import (
    AA_MODES,
    DEFERRED_TECHNIQUES,
    RAY_TRACED_TECHNIQUES,
    TECHNIQUES,
    VISIBILITY_TECHNIQUES,
    CameraOptions,
    GraphSettings,
    build_graph,
    needs_bvh,
)
from froxel.render.techniques import CULLING as CULLING_MODES
from froxel.render.view import View, ViewSet
from froxel.scene.camera import frame_scene
from froxel.scene.color_lut import ColorLut, read_cube
from froxel.scene.environment import Background, Environment
from froxel.scene.types import CameraView, Scene

CULL_STATS = CONSTANTS["CULL_STAT_COUNT"]
DRAWING = ("auto", "direct", "indirect")
RASTERS = RASTER_MODES
CULLING = ("auto", *CULLING_MODES)
GRAPH_CACHE = 4  # compiled graphs kept per renderer (each holds its transient textures)
# --ao: screen-space (GTAO, the camera pipeline) or ray-traced (an rt effect).
AO_MODES = ("off", "gtao", "rt")
TAA_PERIOD = 16  # frames of the Halton jitter sequence
# The path tracer's samples per pixel when spp is not given (a raster render(): one frame).
PATH_SPP = 64
# The path tracer adds at most this many samples per pixel in one frame (one submission), so
# that no single dispatch runs long enough for a driver to call the GPU hung.
PATH_SAMPLES_PER_FRAME = 16


# EV100 from a moonless night to a sun-lit disk; beyond it, pre-exposed radiance loses precision
# in float16 (the default target) and reaches the limits of float32.
EXPOSURE_RANGE = (-32.0, 32.0)
# EV added to auto-exposure's metered value; GTAO's search radius (scene units: metres).
EXPOSURE_COMPENSATION_RANGE = (-16.0, 16.0)
AO_RADIUS_RANGE = (1e-4, 1e4)


@dataclass(frozen=True)
class AutoExposure:
    """How ``exposure="auto"`` meters (docs/camera.md): the EV100 range it may choose, how fast
    it adapts (1/s) towards a brighter and a darker scene, and the fractions of darkest and
    brightest pixels it ignores."""

    min_ev100: float = -10.0
    max_ev100: float = 20.0
    speed_up: float = 3.0
    speed_down: float = 1.0
    low_percent: float = 0.5
    high_percent: float = 0.95

    def __post_init__(self) -> None:
        if not self.min_ev100 <= self.max_ev100:
            raise ValueError("auto exposure: min_ev100 must not exceed max_ev100")
        if self.speed_up < 0.0 or self.speed_down < 0.0:
            raise ValueError("auto exposure: adaptation speeds must not be negative")
        if not 0.0 <= self.low_percent < self.high_percent <= 1.0:
            raise ValueError("auto exposure: need 0 <= low_percent < high_percent <= 1")


def exposure_scale(ev100: float) -> float:
    """Lagarde & de Rousiers 2014, "Moving Frostbite to PBR", sec. 5.1: saturation-based
    exposure, 1 / (1.2 * 2^EV100). EV 0 maps radiance 1.2 to 1; +1 EV halves the image."""
    return 1.0 / (1.2 * 2.0**ev100)


@dataclass
class DrawnFrame:
    """A submitted frame whose outputs are still on the GPU."""

    compiled: CompiledGraph
    camera: CameraView
    view: View
    exposure: float
    gpu_times_ms: dict[str, float]
    cpu_encode_ms: float  # encoding and submitting the command buffer
    cull_stats: dict[str, int]  # light-list totals of culled techniques (else empty)
    cpu_time_ms: float  # the whole draw() call (waiting for the GPU included when sync)
    timer_ticket: int | None = None
    draw_calls: int = 0  # draw commands encoded (a multi-draw counts once)
    # CPU time of the calling thread in draw(): the frame's cost on the CPU, without the time
    # it slept waiting for the GPU (or, on a software adapter, for the adapter's threads).
    cpu_thread_ms: float = 0.0
    # Instance culling (culling on): instances, frustum_culled, occlusion_culled, culled,
    # drawn_first, drawn_second, drawn; filled in by collect().
    instance_stats: dict[str, int] = field(default_factory=dict)
    # The light lists of transparent surfaces, where the technique has no clusters of its own.
    transparent_cull_stats: dict[str, int] = field(default_factory=dict)
    transparency_stats: dict[str, int] = field(default_factory=dict)  # exact mode's node pool

    @property
    def list_overflow(self) -> int | None:
        """When some light list was too short: the entries the longest one needed."""
        stats = [s for s in (self.cull_stats, self.transparent_cull_stats) if s]
        if not any(s["overflow"] > 0 for s in stats):
            return None
        return max(s["total"] for s in stats)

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
    instance_stats: dict[str, int] = field(default_factory=dict)
    # Exact transparency: fragments, node capacity, fragments the pool could not hold, pixels
    # and fragments past TRANSPARENCY_LAYERS (both composited by the fallback).
    transparency_stats: dict[str, int] = field(default_factory=dict)

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        return self.image if dtype is None else self.image.astype(dtype)


class Renderer:
    """Renders scenes headless. Settings are attributes; changing one rebuilds only the graph.

    The environment (``env``: an :class:`Environment`, a spec such as ``"sky"``,
    ``"studio.exr"``, ``"uniform:1,1,1"``, or ``None``/``"none"``) lights the scene and, with
    ``background="env"``, is drawn behind it; ``env_intensity`` scales its radiance and
    ``env_rotation`` turns it about +Y (degrees). Its maps are precomputed once and cached.

    ``shadows`` is ``"maps"`` (default: shadow maps, docs/shadows.md), ``"off"``, or ``"rt"``
    (a shadow ray per light and pixel against the scene's BVH, docs/raytracing.md);
    ``shadow_settings`` holds the maps' budget, cascades, filtering and biases;
    ``shadow_aov_light`` picks the light whose visibility the ``shadow`` AOV shows (an index
    into the frame's lights: the scene's, then the default light, then the sky's sun; None:
    the strongest light at each pixel).
    ``drawing`` is ``"indirect"`` (one multi-draw per pipeline state from indirect records),
    ``"direct"`` (a draw per draw group from the CPU), or ``"auto"`` (indirect where the adapter
    has ``indirect-first-instance``); instances of one primitive and material are drawn
    instanced either way (docs/scale.md).

    Transparent surfaces (alpha BLEND, KHR_materials_transmission) are composited by
    ``transparency``: ``"sorted"`` (back to front per object; ``sort_triangles`` also per
    triangle), ``"oit"`` (weighted blended) or ``"exact"`` (per-pixel linked lists of at most
    ``transparency_nodes`` nodes a pixel on average); docs/transparency.md.

    Ray tracing: ``technique="pathtrace"`` renders ``spp`` samples per pixel of paths of up to
    ``max_bounces`` scatterings; ``shadows="rt"`` traces shadow rays in every technique, and
    ``ao``, ``reflections``, ``gi`` = ``"rt"`` add ray-traced effects to the indirect light of
    the raster techniques (``denoise`` filters them over space and time).

    The camera pipeline (docs/camera.md): ``aa`` (``"none"``, ``"fxaa"``, ``"smaa"``,
    ``"taa"``, ``"msaa"`` with ``msaa_samples``), supersampling (``render`` averages ``spp``
    jittered frames of a raster technique), ``bloom``, ``exposure="auto"`` (metered, with
    ``exposure_compensation`` and ``auto_exposure``), AgX ``look``, a ``color_lut``
    (``.cube``), ``ao="gtao"`` (screen-space, ``ao_radius``) and the sky's
    ``aerial_perspective``. ``spp`` None means 1 for raster techniques and 64 (PATH_SPP) for
    the path tracer, which antialiases and accumulates by itself (TAA leaves it alone).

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
        exposure: float | str = 0.0,
        aa: str = "none",
        msaa_samples: int = 4,
        bloom: float = 0.0,
        exposure_compensation: float = 0.0,
        auto_exposure: AutoExposure | None = None,
        look: str = "base",
        color_lut: ColorLut | str | Path | None = None,
        ao_radius: float = 0.5,
        aerial_perspective: bool = True,
        hdr_format: str = "rgba16float",
        default_light: DefaultLight = "auto",
        light_cutoff: float = 1e-4,
        semantic_classes: Mapping[str, int] | None = None,
        light_list_capacity: int = 1 << 16,
        clusters: ClusterOptions | None = None,
        env: Environment | str | None = "sky",
        env_intensity: float = 1.0,
        env_rotation: float = 0.0,
        background: Background | str = "env",
        ibl: IblSettings | None = None,
        drawing: str = "auto",
        culling: str = "auto",
        raster: str = "hardware",
        memory_budget: int | str | None = None,
        transparency: str = "sorted",
        sort_triangles: bool = False,
        transparency_nodes: int = 4,
        spp: int | None = None,
        max_bounces: int = 8,
        shadows: str = "maps",
        shadow_settings: ShadowSettings | None = None,
        shadow_aov_light: int | None = None,
        ao: str = "off",
        reflections: str = "off",
        gi: str = "off",
        denoise: bool = True,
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
        # The camera pipeline (docs/camera.md).
        self.aa = aa
        self.msaa_samples = msaa_samples
        self.bloom = bloom
        self.exposure_compensation = exposure_compensation
        self.auto_exposure = auto_exposure or AutoExposure()
        self.look = look
        self.color_lut = color_lut  # the setter reads .cube files
        self.ao_radius = ao_radius
        self.aerial_perspective = aerial_perspective
        self.persist_environments = True  # False: a moving sun's maps stay in memory only
        self.hdr_format = hdr_format
        self.default_light = default_light
        self.light_cutoff = light_cutoff
        # Semantic id of each class name (scene/semantics.py class_table); others follow it.
        self.semantic_classes: Mapping[str, int] = dict(semantic_classes or {})
        self.env = env  # the setter parses specs
        self.env_intensity = env_intensity
        self.env_rotation = env_rotation
        self.background = background
        self.ibl = ibl or IblSettings()
        self.drawing = drawing
        self.culling = culling
        self.raster = raster
        self._raster_warned = False
        # Bytes a scene's upload may take (None: only the adapter's limits); "4GiB" is fine.
        self.memory_budget = (
            parse_bytes(memory_budget) if isinstance(memory_budget, str) else memory_budget
        )
        self.spp = spp
        self.max_bounces = max_bounces
        self.shadows = shadows
        self.shadow_settings = shadow_settings or ShadowSettings()
        self.shadow_aov_light = shadow_aov_light
        # Shared by every graph of this renderer, so cached maps survive technique switches.
        self._shadow_maps: ShadowMaps | None = None
        self.shadow_plan: ShadowPlan | None = None  # the last frame's (render/shadows.py)
        self._plan_key = b""  # what the last plan was made from
        self._budget_warned: set[int] = set()  # scenes already told of lights over budget
        self.ao = ao
        self.reflections = reflections
        self.gi = gi
        self.denoise = denoise
        self.environments = EnvironmentCache(self.shared)
        self.timer = GpuTimer(self.gpu.device) if self.gpu.has_timestamps else None
        self._graphs: OrderedDict[tuple[Any, ...], RenderGraph] = OrderedDict()
        self._gpu_scene: GpuScene | None = None
        self._views = ViewSet(self.gpu.device, self.shared.view_layout, label="camera view")
        self._previous_view: View | None = None
        # The camera of a scene without an explicit one, and its lights: found again only when
        # the scene changes (resolving walks every node).
        self._camera_key: tuple[Any, ...] | None = None
        self._camera: CameraView | None = None
        self._camera_scene: Scene | None = None
        self._scene_lights = SceneLights()
        self._taa_frame = 0
        self._reset_history = True
        self._presenter: Presenter | None = None
        self._debug_runner: DebugViewRunner | None = None
        self._frame_index = 0
        # Entries of the tile/cluster light lists; grows (and the frame is redrawn) whenever a
        # frame needs more.
        self.light_list_capacity = light_list_capacity
        # The froxel grid of clustered techniques: square screen tiles x depth slices.
        self.clusters = clusters or ClusterOptions()
        self.transparency = transparency
        self.sort_triangles = sort_triangles
        self.transparency_nodes = transparency_nodes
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
        return self.environments.get(self.env, self.ibl, persist=self.persist_environments)

    @property
    def color_lut(self) -> ColorLut | None:
        """The colour-grading 3D LUT applied after tone mapping (a ``.cube`` path or a
        :class:`ColorLut`), or None."""
        return self._color_lut

    @color_lut.setter
    def color_lut(self, value: ColorLut | str | Path | None) -> None:
        self._color_lut = read_cube(value) if isinstance(value, (str, Path)) else value
        self._lut_gpu: tuple[Any, Any] | None = None

    def reset_history(self) -> None:
        """Start temporal effects (TAA, auto-exposure's adaptation) over on the next frame: a
        camera cut."""
        self._reset_history = True

    @property
    def samples_per_pixel(self) -> int:
        """``spp``, or its technique's default: PATH_SPP for the path tracer, else 1."""
        if self.spp is not None:
            return self.spp
        return PATH_SPP if self.technique in RAY_TRACED_TECHNIQUES else 1

    def _validate(self) -> None:
        if self.technique not in TECHNIQUES:
            raise ValueError(
                f"technique must be one of {', '.join(TECHNIQUES)}, not {self.technique!r}"
            )
        if self.tonemap not in TONEMAPPERS:
            raise ValueError(f"tonemap must be one of {', '.join(TONEMAPPERS)}")
        if self.drawing not in DRAWING:
            raise ValueError(f"drawing must be one of {', '.join(DRAWING)}, not {self.drawing!r}")
        if self.drawing == "indirect" and not self.can_draw_indirect:
            raise ValueError(
                f"drawing='indirect' needs the adapter feature {FIRST_INSTANCE_FEATURE}, which "
                f"{self.gpu.name} lacks (froxel info lists the features)"
            )
        if self.culling not in CULLING:
            raise ValueError(f"culling must be one of {', '.join(CULLING)}, not {self.culling!r}")
        if self.culling not in ("auto", "off") and not self.indirect:
            raise ValueError(
                f"culling={self.culling!r} needs indirect drawing (drawing='indirect')"
            )
        if self.technique in VISIBILITY_TECHNIQUES and not self.indirect:
            raise ValueError(
                f"technique {self.technique!r} draws GPU-driven: it needs indirect drawing and "
                f"the adapter feature {FIRST_INSTANCE_FEATURE}"
            )
        if self.raster not in RASTERS:
            raise ValueError(f"raster must be one of {', '.join(RASTERS)}, not {self.raster!r}")
        if self.default_light not in ("auto", "on", "off"):
            raise ValueError("default_light must be auto, on or off")
        if not (math.isfinite(self.env_intensity) and self.env_intensity >= 0.0):
            raise ValueError(f"env_intensity must be finite and >= 0, not {self.env_intensity}")
        if not math.isfinite(self.env_rotation):
            raise ValueError("env_rotation must be finite")
        lo, hi = EXPOSURE_RANGE
        if self.exposure != "auto" and not (
            isinstance(self.exposure, (int, float)) and lo <= self.exposure <= hi  # NaN fails
        ):
            raise ValueError(
                f"exposure must be an EV100 in {lo:g}..{hi:g} or 'auto', not {self.exposure!r}"
            )
        self._validate_camera()
        w, h = self.size
        limit = self.gpu.limits.get("max-texture-dimension-2d", 8192)
        if not (1 <= w <= limit and 1 <= h <= limit):
            raise ValueError(f"size {w}x{h} is outside 1..{limit}")
        self._shading()
        if not isinstance(self.shadow_settings, ShadowSettings):
            raise ValueError("shadow_settings must be a froxel.render.ShadowSettings")
        self.transparency_options()
        if not (self.spp is None or (isinstance(self.spp, int) and self.spp >= 1)):
            raise ValueError(f"spp must be None or an integer >= 1, not {self.spp!r}")
        if not (isinstance(self.max_bounces, int) and 1 <= self.max_bounces <= MAX_BOUNCES):
            raise ValueError(f"max_bounces must be in 1..{MAX_BOUNCES}, not {self.max_bounces!r}")

    def transparency_options(self) -> TransparencyOptions:
        return TransparencyOptions(
            self.transparency,  # type: ignore[arg-type]
            sort_triangles=self.sort_triangles,
            nodes_per_pixel=self.transparency_nodes,
        )

    def _shading(self, hdr_format: str | None = None) -> ShadingOptions:
        return ShadingOptions(
            self.brdf,  # type: ignore[arg-type]
            self.diffuse,  # type: ignore[arg-type]
            hdr_format or self.hdr_format,  # type: ignore[arg-type]
            self.shadows,  # type: ignore[arg-type]
            "rt" if self.ao == "rt" else "off",
            self.reflections,  # type: ignore[arg-type]
            self.gi,  # type: ignore[arg-type]
        )

    @property
    def can_draw_indirect(self) -> bool:
        return FIRST_INSTANCE_FEATURE in self.gpu.features

    @property
    def indirect(self) -> bool:
        """Whether frames draw from indirect records (``drawing``, resolved)."""
        return self.drawing == "indirect" or (self.drawing == "auto" and self.can_draw_indirect)

    @property
    def culling_mode(self) -> str:
        """``culling``, resolved: off, frustum or occlusion."""
        if self.technique in RAY_TRACED_TECHNIQUES:
            return "off"  # rays see every instance: nothing is culled
        if self.culling == "auto":
            if not self.indirect:
                return "off"
            # The visibility raster is culling's own: its two phases cost no extra pass.
            return "occlusion" if self.technique in VISIBILITY_TECHNIQUES else "frustum"
        return self.culling

    @property
    def raster_mode(self) -> str:
        """``raster``, resolved: compute or hybrid only where the adapter has 64-bit atomics."""
        if self.raster == "hardware":
            return "hardware"
        missing = [f for f in COMPUTE_RASTER_FEATURES if f not in self.gpu.features]
        if not missing:
            return self.raster
        if not self._raster_warned:
            self._raster_warned = True
            warnings.warn(
                f"froxel: {self.gpu.name} lacks {', '.join(missing)}: rasterising with "
                "hardware instead of the compute rasteriser",
                stacklevel=3,
            )
        return "hardware"

    def _validate_camera(self) -> None:
        if self.aa not in AA_MODES:
            raise ValueError(f"aa must be one of {', '.join(AA_MODES)}, not {self.aa!r}")
        if self.msaa_samples not in (2, 4, 8):
            raise ValueError(f"msaa samples must be 2, 4 or 8, not {self.msaa_samples}")
        if self.aa == "msaa" and self.hdr_format != "rgba16float":
            raise ValueError(
                "aa msaa needs hdr_format rgba16float: float32 targets cannot be multisampled"
            )
        if self.aa == "msaa" and not self.shared.msaa_supported(self.msaa_samples):
            raise ValueError(
                f"this adapter ({self.gpu.name}) cannot multisample at {self.msaa_samples} "
                "samples per pixel; 4 always works"
            )
        if not (math.isfinite(self.bloom) and 0.0 <= self.bloom <= 1.0):
            raise ValueError(f"bloom strength must be in 0..1, not {self.bloom}")
        lo, hi = EXPOSURE_COMPENSATION_RANGE
        if not lo <= self.exposure_compensation <= hi:  # NaN fails too
            raise ValueError(
                f"exposure compensation must be in {lo:g}..{hi:g} EV, not "
                f"{self.exposure_compensation}"
            )
        if self.look not in AGX_LOOKS:
            raise ValueError(f"look must be one of {', '.join(AGX_LOOKS)}, not {self.look!r}")
        if self.ao not in AO_MODES:
            raise ValueError(f"ao must be one of {', '.join(AO_MODES)}, not {self.ao!r}")
        if self.ao == "gtao" and "rt" in (self.reflections, self.gi):
            raise ValueError(
                "ao gtao does not combine with ray-traced reflections or gi (their indirect "
                "light has its own occlusion); use ao rt"
            )
        lo, hi = AO_RADIUS_RANGE
        if not lo <= self.ao_radius <= hi:
            raise ValueError(
                f"ao radius must be in {lo:g}..{hi:g} scene units, not {self.ao_radius}"
            )

    def camera_options(self) -> CameraOptions:
        """The camera pipeline's part of the graph for the current settings."""
        bloom = bloom_levels(self.size) if self.bloom > 0.0 else 0
        traced = self.technique in RAY_TRACED_TECHNIQUES
        return CameraOptions(
            # The path tracer jitters its samples and accumulates them itself.
            aa="none" if traced and self.aa == "taa" else self.aa,  # type: ignore[arg-type]
            msaa_samples=self.msaa_samples,
            accumulate=not traced and self.samples_per_pixel > 1 and self.aa != "taa",
            bloom_levels=bloom if bloom >= 2 else 0,
            auto_exposure=self.exposure == "auto",
            look=self.look,  # type: ignore[arg-type]
            grading=self._color_lut is not None,
            ao="gtao" if self.ao == "gtao" else "off",
            aerial_perspective=self.aerial_perspective and self.env.kind == "sky",
            float32_filterable="float32-filterable" in self.gpu.features,
        )

    @property
    def pre_exposure(self) -> float:
        """What radiance targets are multiplied by: the manual exposure, or EV 0's with
        auto-exposure (which then rescales in the tone mapper)."""
        return exposure_scale(0.0 if self.exposure == "auto" else float(self.exposure))

    def _camera_frame(self, time_s: float, sample_index: int, reset: bool) -> CameraFrame:
        a = self.auto_exposure
        return CameraFrame(
            time=time_s,
            reset_history=reset,
            sample_index=sample_index,
            bloom_strength=self.bloom,
            exposure_compensation=self.exposure_compensation,
            exposure_range=(a.min_ev100, a.max_ev100),
            exposure_speed=(a.speed_up, a.speed_down),
            exposure_percentiles=(a.low_percent, a.high_percent),
            pre_exposure=self.pre_exposure,
            ao_radius=self.ao_radius,
        )

    def _import_lut(self, graph: RenderGraph) -> None:
        """Upload the colour-grading LUT (once) and import it into ``graph``."""
        lut = self._color_lut
        assert lut is not None
        if self._lut_gpu is None:
            device, n = self.gpu.device, lut.size
            usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST
            tex = create_texture(
                device, f"LUT {lut.name}", (n, n), LUT_FORMAT, usage, layers=n, dimension="3d"
            )
            rgba = np.concatenate([lut.table, np.ones((n, n, n, 1), np.float32)], axis=-1)
            device.queue.write_texture(
                {"texture": tex, "mip_level": 0, "origin": (0, 0, 0)},
                np.ascontiguousarray(rgba, dtype=np.float16),
                {"offset": 0, "bytes_per_row": n * 8, "rows_per_image": n},
                (n, n, n),
            )
            params = TONEMAP.zeros()
            params["lut_domain_min"], params["lut_domain_max"] = lut.domain_min, lut.domain_max
            params["lut_size"] = n
            buffer = create_buffer(device, "LUT domain", BufferUsage.STORAGE, data=params)
            self._lut_gpu = (tex, buffer)
        graph.import_resource(LUT_IMPORT, LUT_SLOT, self._lut_gpu[0])
        graph.import_resource(LUT_PARAMS_IMPORT, LUT_PARAMS_SLOT, self._lut_gpu[1])

    # --- scene upload --------------------------------------------------------------------
    def gpu_scene(self, scene: Scene) -> GpuScene:
        """The uploaded copy of ``scene``, reused while the scene object and version match."""
        cached = self._gpu_scene
        if (
            cached is None
            or cached.scene is not scene
            or cached.version != scene.version
            or cached.light_cutoff != self.light_cutoff
            or cached.semantic_classes != dict(self.semantic_classes)
        ):
            if cached is not None:
                cached.release()  # the old upload goes before the new one is made
                self._gpu_scene = None
            cached = GpuScene(
                self.shared,
                scene,
                light_cutoff=self.light_cutoff,
                memory_budget=self.memory_budget,
                semantic_classes=self.semantic_classes,
            )
            self._gpu_scene = cached
            if self._shadow_maps is not None:
                self._shadow_maps.signatures.clear()  # its tiles show the old upload
        elif cached.transforms_version != scene.transforms_version:
            cached.update_transforms()
        return cached

    def scene_info(self, scene: Scene) -> dict[str, Any]:
        """What the scene is on the GPU (uploading it if needed): objects, triangles, draws,
        materials, textures, lights, and GPU memory in bytes (``froxel info SCENE``)."""
        t0 = time.perf_counter()
        fresh = self._gpu_scene is None or self._gpu_scene.scene is not scene
        gscene = self.gpu_scene(scene)
        upload_s = time.perf_counter() - t0 if fresh else None
        groups = gscene.groups
        return {
            "name": scene.name,
            "nodes": len(scene.nodes),
            "instances": len(gscene.instances),
            "triangles": gscene.triangle_count,
            "stored_triangles": gscene.geometry.triangle_count,
            "vertices": gscene.vertex_count,
            "draw_groups": len(groups),
            "instanced_groups": int((groups.count > 1).sum()),
            "pipeline_states": len(groups.buckets),
            # Draw commands an opaque raster pass encodes: one multi-draw per state, or one per
            # group (the transparent pass draws its items one by one).
            "draw_calls": len(groups.opaque_buckets)
            if self.indirect
            else sum(not item.transparent for item in groups.items),
            "materials": len(scene.materials),
            "textures": len(gscene.textures.location),
            "texture_arrays": len(gscene.textures.arrays),
            "lights": len(scene.lights),
            "gpu_bytes": {
                "geometry": gscene.geometry.bytes,
                "textures": gscene.textures_bytes,
                "instances": int(
                    gscene.instance_buffer.buffer.size + gscene.group_buffer.buffer.size
                ),
                "lights": int(gscene.light_buffer.buffer.size),
            },
            "upload_s": upload_s,
        }

    def graph(
        self,
        aovs: bool = False,
        debug: bool = False,
        *,
        transparent: bool = False,
        transmission: bool = False,
        layered: bool = False,
        hdr_format: str | None = None,
    ) -> RenderGraph:
        """The render graph of the current settings; ``transparent`` adds the transparent
        passes (the scene has alpha-blended or transmissive surfaces), ``transmission`` the
        opaque frame's mip chain they refract, ``layered`` the forward pass of deferred
        techniques for surfaces with lobes the G-buffer does not hold; ``hdr_format``
        overrides the radiance target's."""
        settings = self.graph_settings(
            aovs,
            debug,
            transparent=transparent,
            transmission=transmission,
            layered=layered,
            hdr_format=hdr_format,
        )
        # A new LUT is a new graph: its import is part of the graph.
        key = (self.technique, settings, id(self._color_lut))
        if key in self._graphs:
            self._graphs.move_to_end(key)
        else:
            graph = build_graph(self.technique, settings)
            if settings.camera.grading:
                self._import_lut(graph)
            self._graphs[key] = graph
            while len(self._graphs) > GRAPH_CACHE:
                _, evicted = self._graphs.popitem(last=False)
                evicted.release()  # its textures and buffers go now, not at exit
        return self._graphs[key]

    def graph_settings(
        self,
        aovs: bool = False,
        debug: bool = False,
        *,
        transparent: bool = False,
        transmission: bool = False,
        layered: bool = False,
        hdr_format: str | None = None,
    ) -> GraphSettings:
        blendable = "float32-blendable" in self.gpu.features
        return GraphSettings(
            self._shading(hdr_format),
            tonemap=self.tonemap,
            with_aovs=aovs,
            with_debug=debug,
            clusters=self.clusters,
            transparency=self.transparency_options() if transparent else None,
            transmission=transparent and transmission,
            accum_format="rgba32float" if blendable else "rgba16float",
            max_bounces=self.max_bounces,
            denoise=self.denoise,
            culling=self.culling_mode,
            raster=self.raster_mode,
            camera=self.camera_options(),
            layered=layered and self.technique in DEFERRED_TECHNIQUES,
        )

    @property
    def cached_graphs(self) -> int:
        return len(self._graphs)

    def camera_for(self, scene: Scene, camera: int | CameraView | None) -> CameraView:
        """``camera`` itself, the scene's glTF camera of that index, or (None) its first camera
        else an automatic framing; resolved again only when the scene, its versions or the
        image size change."""
        if isinstance(camera, CameraView):
            return camera
        # The scene object by identity (Scene's dataclass equality compares its arrays).
        key = (
            id(scene),
            scene.version,
            scene.transforms_version,
            len(scene.nodes),
            camera,
            self.size,
        )
        if self._camera is None or self._camera_scene is not scene or self._camera_key != key:
            self._camera_scene = scene
            self._camera = self._resolve_camera(scene, camera)
            self._camera_key = key
        return self._camera

    def _resolve_camera(self, scene: Scene, camera: int | None) -> CameraView:
        views = scene.camera_views()
        if camera is not None:
            if not 0 <= camera < len(views):
                raise ValueError(f"scene has {len(views)} camera(s); --camera {camera} is not one")
            return views[camera]
        w, h = self.size
        return views[0] if views else frame_scene(scene, w / h)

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
        samples: int = 1,
        restart: bool = False,
        hdr_format: str | None = None,
        jitter: tuple[float, float] | None = None,
        previous_camera: CameraView | None = None,
    ) -> DrawnFrame:
        """Encode and submit one frame without reading pixels back (viewers present
        ``drawn.texture("ldr")`` themselves). ``update_lights`` False keeps the lights of the
        previous frame of this scene (benchmarks of static lights). With ``sync`` False the
        call returns without waiting for the GPU; :meth:`collect` reads the frame's timings
        later (light lists are then not grown for that frame). The path tracer adds
        ``samples`` samples per pixel to its accumulation, which starts over on ``restart``
        or when the camera or scene changed. ``hdr_format`` overrides the renderer's radiance
        target for this frame. ``jitter`` shifts a raster technique's projection by a
        sub-pixel offset (pixels, x right, y down; default: none, or the TAA sequence with
        ``aa="taa"``). Motion (TAA, the velocity AOV) is measured from the last frame drawn,
        or, with ``previous_camera``, from that camera's view of the scene as posed now (the
        camera's motion alone). GPU failures (out of memory, device lost)
        raise GpuError."""
        with gpu_operation(self.gpu, f"drawing {scene.name or 'a scene'}"):
            return self._draw(
                scene, camera, aovs, debug, time_s, update_lights, sync, samples, restart,
                hdr_format, jitter=jitter, previous_camera=previous_camera,
            )  # fmt: skip

    def _draw(
        self,
        scene: Scene,
        camera: int | CameraView | None,
        aovs: bool,
        debug: bool,
        time_s: float,
        update_lights: bool,
        sync: bool,
        samples: int = 1,
        restart: bool = False,
        hdr_format: str | None = None,
        *,
        jitter: tuple[float, float] | None = None,
        previous_camera: CameraView | None = None,
        sample_index: int = 0,
        advance: bool = True,
    ) -> DrawnFrame:
        """``advance`` False (supersampling's frames but the last) keeps last frame's view and
        transforms as the "previous" ones, so the velocity AOV reports the motion since the
        frame before the still."""
        self._validate()
        t0, thread0 = time.perf_counter(), time.thread_time()
        cam = self.camera_for(scene, camera)
        fresh = self._gpu_scene is None or self._gpu_scene.scene is not scene
        gscene = self.gpu_scene(scene)
        if gscene.transforms_version != scene.transforms_version:  # posed (Scene.set_time)
            gscene.update_transforms()
        # After a pose: transforms updated now are this frame's motion, unless the motion is
        # the camera's alone (from previous_camera).
        gscene.begin_frame(at_rest=previous_camera is not None)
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
            lights, worlds = frame_light_arrays(
                self._scene_lights.gather(scene),
                cam,
                self.env,
                default=self.default_light,
                env_rotation=self.env_rotation,
                env_intensity=self.env_intensity,
            )
            gscene.set_packed_lights(pack_light_arrays(lights, worlds, self.light_cutoff), lights)
        w, h = self.size
        exposure = self.pre_exposure
        traced = self.technique in RAY_TRACED_TECHNIQUES
        if jitter is None and self.aa == "taa" and not traced:
            jitter = taa_jitter(self._taa_frame, TAA_PERIOD)
            self._taa_frame += 1
        view = View.from_camera(cam, (w, h))
        # Shadows first: they set each light's shadow record before the lights are uploaded.
        # They are planned from the unjittered view, so that TAA's jitter moves no cascade.
        plan = self._shadows(scene, gscene, view)
        gscene.write_frame(exposure=exposure, frame_index=self._frame_index, time=time_s)
        previous = self._previous_view
        if previous_camera is not None:
            previous = View.from_camera(previous_camera, (w, h))
        # View 0 is the camera, the shadow views follow it (passes/shadow_maps.py); with a
        # jitter, the same camera without it comes last: AOVs are drawn through it.
        shadow_previous = [None] * len(plan.views)
        if jitter is not None and jitter != (0.0, 0.0) and not traced:
            jittered = dataclasses.replace(view, jitter=(float(jitter[0]), float(jitter[1])))
            self._views.write(
                [jittered, *plan.views, view],
                [previous, *shadow_previous, previous],
                unjittered=1 + len(plan.views),
            )
            view = jittered
        else:
            self._views.write([view, *plan.views], [previous, *shadow_previous])
        if advance:
            self._previous_view = view
        reset, self._reset_history = self._reset_history, False
        camera_frame = self._camera_frame(time_s, sample_index, reset)
        graph = self.graph(
            aovs,
            debug,
            transparent=gscene.has_transparency,
            transmission=gscene.has_transmission,
            layered=gscene.has_layered,
            hdr_format=hdr_format,
        )
        while True:
            sizes = Sizes(
                w,
                h,
                local_lights=_pow2(max(gscene.local_light_count, 64)),
                light_list=self.light_list_capacity,
                instances=_pow2(len(gscene.instances)),
                draw_groups=_pow2(len(gscene.groups)),
                triangles=_pow2(gscene.triangle_count),
                raster_chunks=_pow2(gscene.raster_chunks),
                shadow_views=_pow2(sum(len(layer.tiles) for layer in gscene.shadow_layers)),
            )
            compiled = graph.compile(self.gpu.device, sizes, self.shared)
            ticket, cpu_ms, draw_calls = self._encode_and_submit(
                gscene, graph, compiled, sizes, camera_frame,
                needs_bvh(self.technique, self.graph_settings()), samples, restart, advance,
            )  # fmt: skip
            drawn = DrawnFrame(
                compiled,
                cam,
                view,
                exposure,
                {},
                cpu_ms,
                {},
                (time.perf_counter() - t0) * 1e3,
                ticket,
                draw_calls,
                (time.thread_time() - thread0) * 1e3,
            )
            if not sync:
                return drawn
            self.collect(drawn)
            # Light lists too short for this frame: grow them and draw it again.
            needed = drawn.list_overflow
            if needed is not None:
                self.light_list_capacity = _pow2(needed)
                continue
            drawn.cpu_time_ms = (time.perf_counter() - t0) * 1e3
            drawn.cpu_thread_ms = (time.thread_time() - thread0) * 1e3
            return drawn

    def _shadows(self, scene: Scene, gscene: GpuScene, view: View) -> ShadowPlan:
        """Plan the frame's shadow maps and hand them to the GPU scene (render/shadows.py).
        Without maps (``off``, ``rt``, or the path tracer, which traces its own shadow rays)
        every light reads no map."""
        if self.shadows != "maps" or self.technique in RAY_TRACED_TECHNIQUES:
            plan = ShadowPlan.empty(gscene.light_count)
            maps = self.shared.no_shadow_maps
        else:
            key = self._shadow_inputs(gscene, view)
            if key == self._plan_key and self.shadow_plan is not None:
                plan = self.shadow_plan  # nothing it depends on changed
            else:
                plan = plan_shadows(
                    self.shadow_settings,
                    view,
                    gscene.packed_lights,
                    gscene.lights_array,
                    gscene.instances,
                    gscene.vertex_versions(),
                    gscene.table.casters(),
                    gscene.bounds,
                )
                self._plan_key = key
            maps = self._maps_for(plan)
            if plan.dropped and id(scene) not in self._budget_warned:
                self._budget_warned.add(id(scene))
                warnings.warn(
                    f"froxel: {plan.dropped} shadow-casting light(s) of {scene.name or 'the scene'}"
                    f" are beyond the shadow budget ({self.shadow_settings.budget} point/spot, "
                    f"{MAX_DIRECTIONAL} directional) and stay unshadowed: the least important "
                    "by screen contribution (docs/shadows.md)",
                    stacklevel=4,
                )
        aov_light = CONSTANTS["SHADOW_NONE"]
        if self.shadow_aov_light is not None:
            if not 0 <= self.shadow_aov_light < gscene.light_count:
                raise ValueError(
                    f"shadow_aov_light {self.shadow_aov_light}: the frame has "
                    f"{gscene.light_count} light(s)"
                )
            aov_light = gscene.light_order.index(self.shadow_aov_light)
        gscene.set_shadows(
            maps,
            plan.light_shadow,
            plan.params,
            plan.records,
            layers_to_draw(plan, maps, self.shadow_settings.cache),
            aov_light,
        )
        self.shadow_plan = plan
        return plan

    def _shadow_inputs(self, gscene: GpuScene, view: View) -> bytes:
        """A digest of everything a shadow plan depends on: settings, camera, lights and their
        shadow flags, instance transforms, flags and vertex versions, and the scene upload."""
        h = hashlib.blake2b(repr(self.shadow_settings).encode(), digest_size=16)
        h.update(repr((id(gscene), view.width, view.height, view.near, view.far)).encode())
        h.update(view.world.tobytes())
        h.update(view.jittered_proj.tobytes())
        lights = gscene.lights_array.copy()
        lights["shadow"] = 0  # what the plan writes
        h.update(lights.tobytes())
        h.update(
            repr([(lt.casts_shadows, lt.source_radius) for lt in gscene.packed_lights]).encode()
        )
        h.update(gscene.instances["model"].tobytes())
        h.update(gscene.instances["flags"].tobytes())
        h.update(gscene.vertex_versions().tobytes())
        return h.digest()

    def _maps_for(self, plan: ShadowPlan) -> ShadowMaps:
        """The renderer's shadow textures, grown (never shrunk) to hold ``plan``: atlas pages
        in powers of two, within the atlas memory bound."""
        old = self._shadow_maps
        c_size, c_layers = (
            (plan.cascade_size, plan.cascade_layers) if plan.cascade_layers else (1, 1)
        )
        p_size, pages = (plan.page_size, plan.pages) if plan.pages else (1, 1)
        if plan.pages:
            bound = -(-self.shadow_settings.atlas_texels // (p_size * p_size))
            pages = min(_pow2(pages), max(pages, bound))
        if old is not None:
            if not plan.cascade_layers or c_size == old.cascade_size:
                c_size, c_layers = old.cascade_size, max(c_layers, old.cascade_layers)
            if not plan.pages or p_size == old.page_size:
                p_size, pages = old.page_size, max(pages, old.pages)
            if old.fits(c_size, c_layers, p_size, pages):
                return old
            old.destroy()
        self._shadow_maps = ShadowMaps(self.gpu.device, c_size, c_layers, p_size, pages)
        return self._shadow_maps

    @property
    def shadow_maps(self) -> ShadowMaps | None:
        """The shadow textures of the last frame (None before one was drawn with shadows)."""
        return self._shadow_maps

    def present(
        self,
        drawn: DrawnFrame,
        surface: Any,
        *,
        debug_view: str | None = None,
        scene_radius: float = 1.0,
        timer: GpuTimer | None = None,
    ) -> Any:
        """Draw a drawn frame's image, or one of its debug views (render/present.py
        DEBUG_VIEWS, when the frame has that output), onto a window's surface texture; returns
        the display image shown. ``timer`` times the debug view and the blit."""
        device = self.gpu.device
        encoder = device.create_command_encoder(label="present")
        sizes = Sizes(*self.size)
        ctx = FrameContext(device, encoder, self.shared, sizes, timer=timer)
        if timer is not None:
            timer.begin_frame()
        image = drawn.texture("ldr")
        debug = DEBUG_VIEWS.get(debug_view or "")
        if debug is not None and debug.output in drawn.compiled.outputs:
            if self._debug_runner is None:
                self._debug_runner = DebugViewRunner(self.shared)
            image = self._debug_runner.encode(ctx, drawn.texture(debug.output), debug, scene_radius)
        fmt = str(surface.format)
        if self._presenter is None or self._presenter.surface_format != fmt:
            self._presenter = Presenter(self.shared, fmt)
        self._presenter.encode(ctx, image, surface)
        if timer is not None:
            timer.resolve(encoder)
        device.queue.submit([encoder.finish()])
        return image

    def collect(self, drawn: DrawnFrame) -> DrawnFrame:
        """Wait for a frame drawn with ``sync=False`` and fill in its GPU timings and light-list
        statistics. Frames must be collected before ``timer.ring`` newer ones are drawn."""
        if self.timer is not None and drawn.timer_ticket is not None:
            drawn.gpu_times_ms = self.timer.read(drawn.timer_ticket)
        drawn.cull_stats = _read_cull_stats(self.gpu.device, drawn.compiled, "cull_stats")
        drawn.transparent_cull_stats = _read_cull_stats(
            self.gpu.device, drawn.compiled, "transparent_cull_stats"
        )
        drawn.transparency_stats = _read_transparency_stats(self.gpu.device, drawn.compiled)
        if "instance_stats" in drawn.compiled.outputs and self._gpu_scene is not None:
            raw = read_buffer(self.gpu.device, drawn.compiled.output("instance_stats"), np.uint32)
            drawn.instance_stats = decode_instance_stats(raw, len(self._gpu_scene.instances))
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
        previous_camera: CameraView | None = None,
    ) -> Frame:
        """Render one frame and read it back: the sRGB image, and on request linear HDR
        radiance (scene units, before exposure), the surface AOVs, and ``debug`` views (the
        decoded G-buffer layers and per-pixel light-list lengths, where the technique has
        them). With ``hdr`` the frame renders into an rgba32float target, so the radiance read
        back does not clip or lose precision at any exposure.

        The path tracer renders ``spp`` samples per pixel. For raster techniques, ``spp`` > 1
        gives the mean of that many jittered frames of the static scene (the supersampled
        image; with ``aa="taa"``, that many TAA frames); AOVs stay at pixel centres. Each call
        starts temporal effects afresh. The velocity AOV is the motion since the frame drawn
        before, or from ``previous_camera`` (see :meth:`draw`)."""
        fmt = self.full_range_hdr_format() if hdr else None
        spp = self.samples_per_pixel
        if self.technique in RAY_TRACED_TECHNIQUES:
            done = 0
            while done < spp:
                n = min(spp - done, PATH_SAMPLES_PER_FRAME)
                drawn = self.draw(
                    scene, camera=camera, aovs=aovs, debug=debug, time_s=time_s, samples=n,
                    restart=done == 0, hdr_format=fmt, previous_camera=previous_camera,
                )  # fmt: skip
                done += n
        else:
            self.reset_history()
            taa = self.aa == "taa"
            self._taa_frame = 0
            jitters: list[tuple[float, float] | None] = [None] * spp  # TAA jitters by itself
            if spp > 1 and not taa:
                jitters = [(float(x), float(y)) for x, y in supersample_offsets(spp)]
            with gpu_operation(self.gpu, f"drawing {scene.name or 'a scene'}"):
                for k, jitter in enumerate(jitters):
                    # TAA's frames are frames; supersampling's are one still.
                    last = taa or k == spp - 1
                    drawn = self._draw(
                        scene, camera, aovs, debug, time_s, True, True, hdr_format=fmt,
                        jitter=jitter, previous_camera=previous_camera, sample_index=k,
                        advance=last,
                    )  # fmt: skip
        with gpu_operation(self.gpu, "reading the frame back"):
            return self._read_back(drawn, hdr=hdr, aovs=aovs, debug=debug)

    def full_range_hdr_format(self) -> str:
        """The radiance target that HDR readback uses: rgba32float, unless the adapter cannot
        blend float32 (deferred light volumes and sorted transparency blend into it) or the
        frame is multisampled (float32 targets cannot be): then the renderer's own."""
        if "float32-blendable" not in self.gpu.features or self.aa == "msaa":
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
            instance_stats=drawn.instance_stats,
            transparency_stats=drawn.transparency_stats,
        )
        if hdr:
            radiance = read_texture(device, drawn.texture("radiance")).astype(np.float32)
            frame.hdr = radiance[..., :3] / drawn.exposure
        if aovs:
            frame.aovs = read_aovs(device, drawn.compiled, drawn.camera)
        if debug:
            frame.debug = {
                name: read_texture(device, drawn.texture(name))
                for name in drawn.compiled.outputs
                if name.startswith("gbuffer.") or name in ("light_count", "shadow_cascades")
            }
        return frame

    def _encode_and_submit(
        self,
        gscene: GpuScene,
        graph: RenderGraph,
        compiled: CompiledGraph,
        sizes: Sizes,
        camera: CameraFrame,
        trace_rays: bool = False,
        samples: int = 1,
        restart: bool = False,
        advance: bool = True,
    ) -> tuple[int | None, float, int]:
        """Encode the graph (after the deformation of skinned and morphed meshes, when the
        pose changed, and then the scene's BVH, when the graph traces rays) and submit it;
        returns the frame's timer ticket, the CPU ms spent encoding and submitting, and the
        draw commands encoded."""
        t0 = time.perf_counter()
        device = self.gpu.device
        encoder = device.create_command_encoder(label=f"frame {self._frame_index}")
        ctx = FrameContext(
            device,
            encoder,
            self.shared,
            sizes,
            scene=gscene,
            views=self._views,
            timer=self.timer,
            indirect=self.indirect,
            camera=camera,
            path_samples=samples,
            restart=restart,
        )
        ticket = self.timer.begin_frame() if self.timer is not None else None
        gscene.deform(encoder, self.timer)  # before the BVH: it refits to the new pose
        if trace_rays:
            gscene.update_bvh(encoder, self.timer)
        graph.execute(ctx, compiled)
        if self.timer is not None:
            self.timer.resolve(encoder)
        device.queue.submit([encoder.finish()])
        if advance:
            gscene.end_frame()
        cpu_ms = (time.perf_counter() - t0) * 1e3
        self._frame_index += 1
        return ticket, cpu_ms, ctx.draw_calls


def _pow2(n: int) -> int:
    return 1 << max(0, math.ceil(math.log2(max(n, 1))))


def _read_cull_stats(device: Any, compiled: CompiledGraph, output: str) -> dict[str, int]:
    if output not in compiled.outputs:
        return {}
    raw = read_buffer(device, compiled.output(output), np.uint32, CULL_STATS)
    return decode_cull_stats(raw)


def decode_cull_stats(raw: np.ndarray) -> dict[str, int]:
    """Light-list totals from the ``cull_stats`` buffer's uint32 words."""
    return {
        name: int(raw[CONSTANTS[f"CULL_STAT_{name.upper()}"]])
        for name in ("total", "max", "overflow", "cells")
    }


def _read_transparency_stats(device: Any, compiled: CompiledGraph) -> dict[str, int]:
    if "transparency_stats" not in compiled.outputs:
        return {}
    raw = read_buffer(device, compiled.output("transparency_stats"), np.uint32)
    capacity = int(compiled.output("transparency_nodes").size) // FRAGMENT_NODE.size
    fragments = int(raw[CONSTANTS["TRANSPARENCY_STAT_FRAGMENTS"]])
    return {
        "fragments": fragments,
        "capacity": capacity,
        "overflow": max(0, fragments - capacity),
        "tail_pixels": int(raw[CONSTANTS["TRANSPARENCY_STAT_TAIL_PIXELS"]]),
        "tail_fragments": int(raw[CONSTANTS["TRANSPARENCY_STAT_TAIL_FRAGMENTS"]]),
    }


# Which graph output (texture) each surface AOV is decoded from; "normal" also holds coverage.
AOV_SOURCES: dict[str, str] = {
    "depth": "position_depth",
    "distance": "position_depth",
    "position": "position_depth",
    "normal": "normal",
    "normal_camera": "normal",
    "coverage": "normal",
    "base_color": "base_color",
    "metallic": "material",
    "roughness": "material",
    "occlusion": "material",
    "alpha": "material",
    "instance_id": "ids",
    "mesh_id": "ids",
    "material_id": "ids",
    "semantic_id": "ids",
    "uv": "uv",
    "shadow": "shadow",
    "velocity": "velocity",
}
AOV_TEXTURES = tuple(dict.fromkeys(AOV_SOURCES.values()))
_IDS = ("instance_id", "mesh_id", "material_id", "semantic_id")


def read_aovs(
    device: Any, compiled: CompiledGraph, camera: CameraView | None = None
) -> dict[str, np.ndarray]:
    textures = {name: read_texture(device, compiled.output(name)) for name in AOV_TEXTURES}
    return decode_aovs(textures, camera)


def decode_aovs(
    textures: dict[str, np.ndarray], camera: CameraView | None = None
) -> dict[str, np.ndarray]:
    """The named AOVs (AOV_SOURCES) from read-back AOV textures; "normal" (which holds the
    coverage) is needed, the others are optional (pipelined readback fetches only what it
    needs). ``camera`` adds the camera-relative ones: ``distance`` (along the pixel's ray) and
    ``normal_camera`` (camera axes: x right, y up, z towards the viewer)."""
    normal = textures["normal"]
    covered = normal[..., 3] > 0.5
    out = {"normal": normal[..., :3], "coverage": covered}
    if "position_depth" in textures:
        pd = textures["position_depth"]
        out["depth"] = np.where(covered, pd[..., 3], np.inf).astype(np.float32)
        out["position"] = pd[..., :3]
        if camera is not None:
            if camera.camera.type == "orthographic":
                distance = pd[..., 3]  # parallel rays start on the camera's plane
            else:
                distance = np.linalg.norm(pd[..., :3] - camera.position.astype(np.float32), axis=-1)
            out["distance"] = np.where(covered, distance, np.inf).astype(np.float32)
    if camera is not None:
        rotation = camera.world[:3, :3].astype(np.float32)
        unit = rotation / np.linalg.norm(rotation, axis=0, keepdims=True)
        out["normal_camera"] = (normal[..., :3] @ unit).astype(np.float32)
    if "base_color" in textures:
        out["base_color"] = textures["base_color"][..., :3]
    if "material" in textures:
        mat = textures["material"]
        out |= {
            "metallic": mat[..., 0],
            "roughness": mat[..., 1],
            "occlusion": mat[..., 2],
            "alpha": np.where(covered, mat[..., 3], 0.0).astype(np.float32),
        }
    if "ids" in textures:
        ids = textures["ids"]
        out |= {name: np.ascontiguousarray(ids[..., k]) for k, name in enumerate(_IDS)}
    if "uv" in textures:
        out["uv"] = np.ascontiguousarray(textures["uv"][..., :2])
    if "shadow" in textures:
        out["shadow"] = np.ascontiguousarray(textures["shadow"][..., 0])
    if "velocity" in textures:
        # Pixels moved since the last frame (x right, y down), 0 where nothing was drawn.
        velocity = np.where(covered[..., None], textures["velocity"][..., :2], 0.0)
        out["velocity"] = velocity.astype(np.float32)
    return out
