"""Image-based lighting: an Environment's maps precomputed on the GPU, and their caches.

Precomputation (compute passes, docs/ibl.md):

1. source cube: equirect -> cube (``EquirectToCubePass``) or the sky (``SkyPass``), then its
   box-filtered mip chain (``CubeMipsPass``);
2. irradiance cube: cosine convolution of a small source mip (``IrradiancePass``);
3. prefiltered radiance cube: mip 0 = source, mip m = GGX of roughness m / (levels - 1)
   (``PrefilterPass``).

These run outside the frame's render graph: their outputs are persistent, cached resources,
not per-frame transients. Results are cached in memory per renderer (keyed by the source's
content hash and the settings), and those of files and skies also on disk (like the split-sum
LUT), in :func:`cache_dir`.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from tqdm import tqdm

from froxel.cache import CacheKey, cache_dir  # noqa: F401 (cache_dir: documented here too)
from froxel.gpu.layouts import CONSTANTS, ENVIRONMENT, write_matrix
from froxel.gpu.resources import (
    BufferUsage,
    TextureUsage,
    create_buffer,
    create_texture,
    read_buffer,
    read_texture,
)
from froxel.gpu.timers import GpuTimer
from froxel.render import ibl_cache
from froxel.render.frame import FrameContext
from froxel.render.graph import Pass, Resources, View
from froxel.render.passes import dfg_lut
from froxel.render.passes.cube_mips import CubeMipsPass, face_view
from froxel.render.passes.equirect_to_cube import CUBE_FORMAT, EquirectToCubePass
from froxel.render.passes.irradiance import IrradiancePass
from froxel.render.passes.prefilter import PrefilterPass
from froxel.render.passes.sky import SkyPass, pack_atmosphere
from froxel.scene.environment import (
    SUN_ANGULAR_RADIUS,
    Background,
    Environment,
    rotation_y,
)

if TYPE_CHECKING:
    from froxel.gpu.context import GpuContext
    from froxel.render.gpu_scene import GpuScene
    from froxel.render.shared import SharedResources

_BACKGROUND_MODE = {
    "env": CONSTANTS["BACKGROUND_ENVIRONMENT"],
    "color": CONSTANTS["BACKGROUND_COLOR"],
    "transparent": CONSTANTS["BACKGROUND_TRANSPARENT"],
}

# Every shader file the precomputation composes: their text keys the disk cache.
_PRECOMPUTE_SHADERS = (
    "generated/layouts.wgsl",
    "common.wgsl",
    "brdf.wgsl",
    "sampling.wgsl",
    "cubemap.wgsl",
    "equirect_to_cube.wgsl",
    "sky.wgsl",
    "cube_downsample.wgsl",
    "irradiance.wgsl",
    "prefilter.wgsl",
)


def _is_power_of_two(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


@dataclass(frozen=True)
class IblSettings:
    """Sizes and sample counts of the precomputed maps.

    ``cube_size`` None picks the face size from the source: the power of two nearest a quarter
    of an equirect map's width (64..1024), ``sky_size`` for a sky, 16 for a constant.
    """

    cube_size: int | None = None
    sky_size: int = 256
    irradiance_size: int = 32
    irradiance_source_size: int = 32
    min_face_size: int = 8  # the smallest prefiltered mip (roughness 1)
    prefilter_samples: int = 128  # per texel of mip 1, x4 per further level ...
    prefilter_max_samples: int = 4096  # ... up to this
    sky_view_steps: int = 32
    sky_light_steps: int = 16

    def __post_init__(self) -> None:
        for name in ("sky_size", "irradiance_source_size", "min_face_size"):
            if not _is_power_of_two(getattr(self, name)):
                raise ValueError(f"{name} must be a power of two, not {getattr(self, name)}")
        if self.cube_size is not None and not _is_power_of_two(self.cube_size):
            raise ValueError(f"cube_size must be a power of two, not {self.cube_size}")
        if self.irradiance_size < 1 or self.prefilter_samples < 1:
            raise ValueError("irradiance_size and prefilter_samples must be positive")

    def face_size(self, environment: Environment, equirect_width: int | None) -> int:
        if self.cube_size is not None:
            return self.cube_size
        if environment.kind == "sky":
            return self.sky_size
        if environment.kind == "uniform" or equirect_width is None:
            return 16
        return 1 << max(6, min(10, round(math.log2(max(equirect_width / 4, 1)))))

    def levels(self, face_size: int) -> int:
        """Mip levels of the prefiltered cube: face_size down to min_face_size."""
        return max(1, int(math.log2(face_size // min(self.min_face_size, face_size))) + 1)


@dataclass
class GpuEnvironment:
    """The precomputed maps of one environment on the GPU."""

    irradiance: Any  # cube texture, E(n) in lux
    prefiltered: Any  # cube texture with the roughness mip chain; mip 0 = source radiance
    key: str
    source_mean: np.ndarray | None = None  # mean radiance of an equirect source (cache check)

    def __post_init__(self) -> None:
        self.irradiance_view = self.irradiance.create_view(dimension="cube")
        self.prefiltered_view = self.prefiltered.create_view(dimension="cube")

    @property
    def levels(self) -> int:
        return int(self.prefiltered.mip_level_count)

    @classmethod
    def black(cls, device: Any) -> GpuEnvironment:
        """No environment: 1x1 cubes of zero radiance."""
        usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST
        return cls(
            create_texture(device, "no irradiance", (1, 1), CUBE_FORMAT, usage, layers=6),
            create_texture(device, "no environment", (1, 1), CUBE_FORMAT, usage, layers=6),
            key="none",
        )

    def read(self, device: Any) -> dict[str, np.ndarray]:
        """Every map as float32 (6, size, size, 4) arrays: irradiance, prefiltered_<mip>."""
        out = {"irradiance": read_cube(device, self.irradiance)}
        for level in range(self.levels):
            out[f"prefiltered_{level}"] = read_cube(device, self.prefiltered, level)
        return out


def read_cube(device: Any, texture: Any, level: int = 0) -> np.ndarray:
    """One mip of a cube texture as float32 (6, size, size, 4), faces in WebGPU order."""
    faces = [read_texture(device, texture, mip_level=level, layer=f) for f in range(6)]
    return np.stack(faces).astype(np.float32)


def _write_cube(device: Any, texture: Any, level: int, data: np.ndarray) -> None:
    size = data.shape[1]
    device.queue.write_texture(
        {"texture": texture, "mip_level": level, "origin": (0, 0, 0)},
        np.ascontiguousarray(data, dtype=np.float16),
        {"offset": 0, "bytes_per_row": size * 8, "rows_per_image": size},
        (size, size, 6),
    )


# --- the split-sum LUT, cached on disk ------------------------------------------------------
def dfg_lut_cache_key(shared: SharedResources, size: int, sample_count: int) -> CacheKey:
    return ibl_cache.lut_key(shared.gpu, dfg_lut.SOURCES, size, sample_count)


def load_or_compute_dfg_lut(shared: SharedResources, size: int, sample_count: int = 1024) -> Any:
    """The split-sum LUT from the disk cache, or computed on the GPU (and then cached)."""
    device = shared.device
    key = dfg_lut_cache_key(shared, size, sample_count)
    data = ibl_cache.load_lut(key, size)
    if data is None:
        lut = dfg_lut.compute_dfg_lut(shared, size, sample_count)
        ibl_cache.store_lut(shared.gpu, key, read_texture(device, lut))
        return lut
    usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST | TextureUsage.COPY_SRC
    lut = create_texture(device, "dfg lut (cached)", (size, size), "rgba16float", usage)
    device.queue.write_texture(
        {"texture": lut, "mip_level": 0, "origin": (0, 0, 0)},
        np.ascontiguousarray(data),
        {"offset": 0, "bytes_per_row": size * 8, "rows_per_image": size},
        (size, size, 1),
    )
    return lut


# --- precomputation -------------------------------------------------------------------------
@dataclass
class Stage:
    """One precomputation pass and the resources bound to its slots."""

    name: str
    pass_: Pass
    resources: Resources


class IblPrecompute:
    """Builds the maps of environments on one device; passes are made once per option set."""

    def __init__(self, shared: SharedResources) -> None:
        self.shared = shared
        self.device = shared.device
        self._passes: dict[tuple[Any, ...], Pass] = {}
        self._fence = create_buffer(self.device, "ibl fence", BufferUsage.COPY_SRC, size=16)

    def _pass(self, kind: type[Pass], **options: Any) -> Pass:
        key = (kind, tuple(sorted(options.items())))
        if key not in self._passes:
            p = kind(options)
            p.setup(self.shared)
            self._passes[key] = p
        return self._passes[key]

    def stages(
        self, environment: Environment, settings: IblSettings
    ) -> tuple[list[Stage], Any, Any, np.ndarray | None]:
        """The passes that build ``environment``'s maps, the irradiance and prefiltered
        textures they fill, and the mean radiance of an equirect source."""
        device = self.device
        # A map wider than the device's textures is reduced (2x2 means) while it is read.
        limit = int(self.shared.gpu.limits.get("max-texture-dimension-2d", 8192))
        equirect = None if environment.kind == "sky" else environment.equirect(max_width=limit)
        size = settings.face_size(environment, None if equirect is None else equirect.shape[1])
        storage = TextureUsage.STORAGE_BINDING | TextureUsage.TEXTURE_BINDING
        source = create_texture(
            device,
            f"environment source {environment.name}",
            (size, size),
            CUBE_FORMAT,
            storage | TextureUsage.COPY_SRC,
            mip_levels=int(math.log2(size)) + 1,
            layers=6,
        )
        source_items = {"cube": source}
        source_views = {"cube": face_view(source, 0)}
        stages: list[Stage] = []
        if equirect is None:
            assert environment.sky_model is not None
            params = create_buffer(
                device,
                "atmosphere",
                BufferUsage.STORAGE,
                data=pack_atmosphere(environment.sky_model),
            )
            sky = self._pass(
                SkyPass,
                view_steps=settings.sky_view_steps,
                light_steps=settings.sky_light_steps,
            )
            res = Resources({**source_items, "atmosphere": params}, source_views)
            stages.append(Stage("sky", sky, res))
        else:
            h, w = equirect.shape[:2]
            usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST
            tex = create_texture(
                device, f"equirect {environment.name}", (w, h), "rgba32float", usage
            )
            _upload_rgb(device, tex, equirect)
            supersample = max(1, min(8, math.ceil(w / (4 * size))))
            convert = self._pass(EquirectToCubePass, supersample=supersample)
            res = Resources(
                {**source_items, "equirect": tex}, {**source_views, "equirect": tex.create_view()}
            )
            stages.append(Stage("equirect_to_cube", convert, res))
        stages.append(Stage("cube_mips", self._pass(CubeMipsPass), Resources(source_items, {})))

        irradiance = create_texture(
            device,
            f"irradiance {environment.name}",
            (settings.irradiance_size, settings.irradiance_size),
            CUBE_FORMAT,
            storage | TextureUsage.COPY_SRC,
            layers=6,
        )
        stages.append(
            Stage(
                "irradiance",
                self._pass(IrradiancePass, source_size=settings.irradiance_source_size),
                Resources(
                    {"source": source, "irradiance": irradiance},
                    {"irradiance": face_view(irradiance, 0)},
                ),
            )
        )
        prefiltered = create_texture(
            device,
            f"prefiltered {environment.name}",
            (size, size),
            CUBE_FORMAT,
            storage | TextureUsage.COPY_DST | TextureUsage.COPY_SRC,
            mip_levels=settings.levels(size),
            layers=6,
        )
        stages.append(
            Stage(
                "prefilter",
                self._pass(
                    PrefilterPass,
                    sample_count=settings.prefilter_samples,
                    max_samples=settings.prefilter_max_samples,
                ),
                Resources({"source": source, "prefiltered": prefiltered}, {}),
            )
        )
        source_mean = None if equirect is None else ibl_cache.equirect_mean(equirect)
        return stages, irradiance, prefiltered, source_mean

    def build(
        self, environment: Environment, settings: IblSettings, key: str = ""
    ) -> GpuEnvironment:
        """Precompute ``environment``'s maps, one submission per stage, with a progress bar."""
        stages, irradiance, prefiltered, source_mean = self.stages(environment, settings)
        bar = tqdm(
            total=len(stages),
            desc=f"environment {environment.name}",
            unit="stage",
            disable=None,
            leave=False,
        )
        with bar:
            for stage in stages:
                bar.set_postfix_str(stage.name)
                self.encode([stage])
                read_buffer(self.device, self._fence, np.uint32)  # waits for the stage
                bar.update()
        return GpuEnvironment(irradiance, prefiltered, key or environment.source_key(), source_mean)

    def encode(self, stages: list[Stage], timer: GpuTimer | None = None) -> None:
        encoder = self.device.create_command_encoder(label="ibl precompute")
        ctx = FrameContext(self.device, encoder, self.shared, None, View(1, 1), timer)  # type: ignore[arg-type]
        for stage in stages:
            encoder.push_debug_group(stage.name)
            ctx.node = stage.name
            stage.pass_.execute(ctx, stage.resources)
            encoder.pop_debug_group()
        if timer is not None:
            timer.resolve(encoder)
        self.device.queue.submit([encoder.finish()])


def _upload_rgb(device: Any, texture: Any, rgb: np.ndarray, rows: int = 256) -> None:
    """(H, W, 3) float32 into an rgba32float texture, a band of rows at a time: no RGBA copy
    of a whole (possibly 8192-wide) map."""
    h, w = rgb.shape[:2]
    for y in range(0, h, rows):
        band = rgb[y : y + rows]
        rgba = np.empty((band.shape[0], w, 4), np.float32)
        rgba[..., :3] = band
        rgba[..., 3] = 1.0
        device.queue.write_texture(
            {"texture": texture, "mip_level": 0, "origin": (0, y, 0)},
            rgba,
            {"offset": 0, "bytes_per_row": w * 16, "rows_per_image": band.shape[0]},
            (w, band.shape[0], 1),
        )


# --- caches ---------------------------------------------------------------------------------
class EnvironmentCache:
    """Precomputed environments of one renderer: in memory (the last few, so animating the sun
    does not pile up GPU memory) and, for files and skies, on disk."""

    def __init__(self, shared: SharedResources, capacity: int = 4) -> None:
        self.shared = shared
        self.capacity = capacity
        self.precompute = IblPrecompute(shared)
        self._maps: OrderedDict[str, GpuEnvironment] = OrderedDict()
        self._source_keys: dict[Environment, tuple[tuple[int, int], str]] = {}
        self.builds = 0  # precomputations run on the GPU (for tests and statistics)

    def source_key(self, environment: Environment) -> str:
        """The environment's content key; a file is hashed again only when it changes."""
        stamp = (0, 0)
        if environment.kind == "file":
            assert environment.path is not None
            st = environment.path.stat()
            stamp = (st.st_mtime_ns, st.st_size)
        cached = self._source_keys.get(environment)
        if cached is None or cached[0] != stamp:
            cached = (stamp, environment.source_key())
            self._source_keys[environment] = cached
        return cached[1]

    def get(self, environment: Environment, settings: IblSettings) -> GpuEnvironment:
        if environment.kind == "none":
            return self.shared.black_environment
        key = f"{self.source_key(environment)}|{settings!r}"
        if key in self._maps:
            self._maps.move_to_end(key)
            return self._maps[key]
        on_disk = environment.kind in ("file", "sky")
        limit = int(self.shared.gpu.limits.get("max-texture-dimension-2d", 8192))
        disk = ibl_cache.maps_key(self.shared.gpu, key, _PRECOMPUTE_SHADERS, limit)
        arrays = ibl_cache.load_maps(disk, settings, environment) if on_disk else None
        if arrays is not None:
            gpu_env = _upload_maps(self.shared.device, arrays, key)
        else:
            gpu_env = self.precompute.build(environment, settings, key)
            self.builds += 1
            if on_disk:
                maps = gpu_env.read(self.shared.device)
                ibl_cache.store_maps(
                    self.shared.gpu, disk, maps, settings, environment, gpu_env.source_mean
                )
        self._maps[key] = gpu_env
        while len(self._maps) > self.capacity:
            self._maps.popitem(last=False)
        return gpu_env


def _upload_maps(device: Any, arrays: dict[str, np.ndarray], key: str) -> GpuEnvironment:
    """Cube textures of maps loaded from the cache (checked by ibl_cache.check_maps)."""
    usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST | TextureUsage.COPY_SRC
    irr = arrays["irradiance"]
    irradiance = create_texture(
        device, "irradiance (cached)", irr.shape[1:3][::-1], CUBE_FORMAT, usage, layers=6
    )
    _write_cube(device, irradiance, 0, irr)
    levels = sum(k.startswith("prefiltered_") for k in arrays)
    size = arrays["prefiltered_0"].shape[1]
    prefiltered = create_texture(
        device,
        "prefiltered (cached)",
        (size, size),
        CUBE_FORMAT,
        usage,
        mip_levels=levels,
        layers=6,
    )
    for level in range(levels):
        _write_cube(device, prefiltered, level, arrays[f"prefiltered_{level}"])
    source = arrays.get("source_mean")
    return GpuEnvironment(irradiance, prefiltered, key, source)


# --- per-frame uniforms ---------------------------------------------------------------------
def environment_uniforms(
    environment: Environment,
    maps: GpuEnvironment,
    *,
    intensity: float,
    rotation: float,
    background: Background,
) -> np.ndarray:
    """The ``EnvironmentUniforms`` of a frame: the map's rotation about +Y (degrees), its
    intensity, the background, and the sky's sun disk."""
    u = ENVIRONMENT.zeros()
    to_env = np.eye(4)
    to_env[:3, :3] = rotation_y(-rotation)
    u["rotation"] = write_matrix(to_env)
    u["intensity"] = intensity
    u["max_lod"] = maps.levels - 1
    u["enabled"] = int(environment.lights_scene)
    u["background"] = _BACKGROUND_MODE[background.mode]
    u["background_color"] = background.color
    u["sun_cos_radius"] = 2.0  # no disk
    sun = environment.sky_model
    if sun is not None:
        u["sun_cos_radius"] = math.cos(SUN_ANGULAR_RADIUS)
        u["sun_direction"] = rotation_y(rotation) @ sun.sun_direction
        u["sun_radiance"] = sun.sun_disk_radiance() * intensity
    return u


def sun_light_direction(environment: Environment, rotation: float) -> np.ndarray | None:
    """World-space direction towards the sky's sun, when it lights the scene."""
    sky = environment.sky_model
    if environment.kind != "sky" or sky is None or not sky.sun:
        return None
    return rotation_y(rotation) @ sky.sun_direction


# --- benchmark ------------------------------------------------------------------------------
def benchmark_precompute(
    equirect: np.ndarray | str | Path | None = None,
    *,
    cube_size: int = 512,
    irradiance_size: int = 64,
    prefilter_samples: int = 128,
    repeats: int = 5,
    gpu: GpuContext | None = None,
) -> dict[str, float]:
    """Median GPU milliseconds per precomputation stage (GPU timestamps) of an equirect map
    (default: a synthetic 2048x1024 one with a small bright sun) to a ``cube_size`` prefiltered
    cube with all its mips and an ``irradiance_size`` irradiance cube; plus "total" and the
    split-sum LUT ("dfg_lut"). Stages: equirect_to_cube, cube_mips, irradiance, prefilter."""
    from froxel.gpu.context import get_context
    from froxel.render.shared import DFG_LUT_SIZE, shared_resources

    ctx = gpu or get_context()
    if not ctx.has_timestamps:
        raise RuntimeError(f"{ctx.name} has no timestamp queries; cannot time the GPU")
    shared = shared_resources(ctx)
    if equirect is None:
        environment = Environment.from_image(synthetic_equirect(1024), name="synthetic 2k")
    elif isinstance(equirect, np.ndarray):
        environment = Environment.from_image(equirect, name="benchmark")
    else:
        environment = Environment.from_file(equirect)
    settings = IblSettings(
        cube_size=cube_size, irradiance_size=irradiance_size, prefilter_samples=prefilter_samples
    )
    precompute = IblPrecompute(shared)
    timer = GpuTimer(ctx.device)
    lut_pass = dfg_lut.DfgLutPass()
    lut_pass.setup(shared)
    runs: list[dict[str, float]] = []
    for _ in range(repeats + 1):  # the first run warms pipelines and caches up
        stages, *_ = precompute.stages(environment, settings)
        timer.begin_frame()
        precompute.encode(stages, timer)
        times = timer.read()
        times["total"] = sum(times.values())
        times["dfg_lut"] = _time_lut(shared, lut_pass, timer, DFG_LUT_SIZE)
        runs.append(times)
    return {k: float(np.median([r[k] for r in runs[1:]])) for k in runs[0]}


def _time_lut(shared: SharedResources, lut_pass: Any, timer: GpuTimer, size: int) -> float:
    usage = TextureUsage.STORAGE_BINDING | TextureUsage.TEXTURE_BINDING
    lut = create_texture(shared.device, "dfg lut (benchmark)", (size, size), "rgba16float", usage)
    encoder = shared.device.create_command_encoder(label="dfg lut benchmark")
    # The LUT pass needs no scene.
    no_scene = cast("GpuScene", None)
    ctx = FrameContext(
        shared.device, encoder, shared, no_scene, View(size, size), timer, node="dfg_lut"
    )
    timer.begin_frame()
    lut_pass.execute(ctx, Resources({"lut": lut}, {"lut": lut.create_view()}))
    timer.resolve(encoder)
    shared.device.queue.submit([encoder.finish()])
    return timer.read().get("dfg_lut", 0.0)


def synthetic_equirect(height: int) -> np.ndarray:
    """A (height, 2 height, 3) sky-like test map: a gradient, a ground, and a small sun."""
    from froxel.scene.environment import compass_direction, equirect_direction

    v, u = np.mgrid[0:height, 0 : 2 * height].astype(float)
    d = equirect_direction((u + 0.5) / (2 * height), (v + 0.5) / height)
    up = d[..., 1:2]
    sky = np.where(up > 0, 0.3 + 0.7 * up, 0.1) * np.array([0.5, 0.7, 1.0])
    sun = compass_direction(30.0, 200.0)
    sky += 2.0e4 * (d @ sun > math.cos(math.radians(0.5)))[..., None]
    return sky.astype(np.float32)
