"""Image-based lighting maps precomputed on the GPU, as a render graph per environment
(docs/ibl.md):

1. source cube: equirect -> cube (``EquirectToCubePass``) or the sky (its LUTs, then
   ``SkyPass``: passes/sky.py), then its box-filtered mip chain (one ``CubeMipPass`` node per
   level);
2. irradiance cube: cosine convolution of a small source mip (``IrradiancePass``);
3. prefiltered radiance cube: mip 0 = source (``PrefilterCopyPass``), mip m = GGX of roughness
   m / (levels - 1) (one ``PrefilterPass`` node per level).

The cubes are created here and imported into the graph, whose passes write them through
in-out slots: the outputs persist, nothing is transient. The same executor as a frame's
(``RenderGraph.execute``) runs it, node by node for the progress bar.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from tqdm import tqdm

from froxel.gpu.resources import (
    BufferUsage,
    TextureUsage,
    create_buffer,
    create_texture,
    read_buffer,
)
from froxel.gpu.timers import GpuTimer
from froxel.render.frame import FrameContext
from froxel.render.graph import Pass, RenderGraph, Sizes, Slot, SlotKind
from froxel.render.ibl.checks import equirect_mean
from froxel.render.ibl.maps import GpuEnvironment
from froxel.render.passes.cube_mips import CubeMipPass
from froxel.render.passes.equirect_to_cube import (
    CUBE_FORMATS,
    CUBE_MAX,
    EquirectToCubePass,
    cube_format,
)
from froxel.render.passes.irradiance import IrradiancePass, source_level
from froxel.render.passes.prefilter import PrefilterCopyPass, PrefilterPass
from froxel.render.passes.sky import (
    AERIAL_SIZE,
    AERIAL_SLICES,
    LUT_FORMAT,
    MULTIPLE_SCATTERING_SIZE,
    SKY_VIEW_SIZE,
    TRANSMITTANCE_SIZE,
    SkyAerialPass,
    SkyMultipleScatteringPass,
    SkyPass,
    SkyTransmittancePass,
    SkyViewPass,
    pack_atmosphere,
)
from froxel.scene.environment import Environment

if TYPE_CHECKING:
    from froxel.render.shared import SharedResources

# Every shader file the precomputation composes: their text keys the disk cache.
PRECOMPUTE_SHADERS = (
    "generated/layouts.wgsl",
    "common.wgsl",
    "brdf.wgsl",
    "sampling.wgsl",
    "cubemap.wgsl",
    "equirect_to_cube.wgsl",
    "sky.wgsl",
    "sky_directions.wgsl",
    "sky_transmittance.wgsl",
    "sky_multiple_scattering.wgsl",
    "sky_view.wgsl",
    "sky_aerial.wgsl",
    "sky_cube.wgsl",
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
    ``cube_format`` None picks rgba32float where the device filters float32, else rgba16float
    (which clips radiance above 65504).
    """

    cube_size: int | None = None
    sky_size: int = 128  # the sky-view LUT it is made from is 192 x 108
    irradiance_size: int = 32
    irradiance_source_size: int = 32
    min_face_size: int = 8  # the smallest prefiltered mip (roughness 1)
    prefilter_samples: int = 128  # per texel of mip 1, x4 per further level ...
    prefilter_max_samples: int = 4096  # ... up to this
    sky_view_steps: int = 32  # along each ray of the sky-view LUT
    sky_transmittance_steps: int = 512
    sky_multiple_scattering_steps: int = 40
    sky_aerial_substeps: int = 4  # per slice of the aerial-perspective LUT
    cube_format: str | None = None

    def __post_init__(self) -> None:
        for name in ("sky_size", "irradiance_source_size", "min_face_size"):
            if not _is_power_of_two(getattr(self, name)):
                raise ValueError(f"{name} must be a power of two, not {getattr(self, name)}")
        if self.cube_size is not None and not _is_power_of_two(self.cube_size):
            raise ValueError(f"cube_size must be a power of two, not {self.cube_size}")
        if self.cube_format is not None and self.cube_format not in CUBE_FORMATS:
            raise ValueError(f"cube_format must be one of {CUBE_FORMATS}, not {self.cube_format}")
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


def _cube(fmt: str) -> Slot:
    return Slot("value", SlotKind.STORAGE, "an imported cube", format=fmt, layers=6)


@dataclass
class PrecomputeJob:
    """The graph that fills one environment's maps, and the maps it fills."""

    graph: RenderGraph
    source: Any  # the source cube and its box-filtered mips (kept for tests and debugging)
    irradiance: Any
    prefiltered: Any
    source_mean: np.ndarray | None  # mean radiance of an equirect source (a cache check)
    sky_luts: dict[str, Any] = field(default_factory=dict)  # a sky's LUTs, by name


class IblPrecompute:
    """Builds the maps of environments on one device; passes are made once per option set
    (and set up once per device, whichever graph they join)."""

    def __init__(self, shared: SharedResources) -> None:
        self.shared = shared
        self.device = shared.device
        self._passes: dict[tuple[Any, ...], Pass] = {}
        self._fence = create_buffer(self.device, "ibl fence", BufferUsage.COPY_SRC, size=16)

    def _pass(self, kind: type[Pass], **options: Any) -> Pass:
        key = (kind, tuple(sorted(options.items())))
        if key not in self._passes:
            self._passes[key] = kind(options)
        return self._passes[key]

    def cube_format(self, settings: IblSettings) -> str:
        """The settings' cube format, or the best this device filters."""
        features = self.shared.gpu.features
        fmt = settings.cube_format or cube_format(features)
        if fmt == "rgba32float" and "float32-filterable" not in features:
            raise ValueError(f"{self.shared.gpu.name} cannot filter rgba32float cube maps")
        return fmt

    def job(self, environment: Environment, settings: IblSettings) -> PrecomputeJob:
        """The graph that builds ``environment``'s maps, with its cubes created and imported."""
        device = self.device
        fmt = self.cube_format(settings)
        # A map wider than the device's textures is reduced (2x2 means) while it is read.
        limit = int(self.shared.gpu.limits.get("max-texture-dimension-2d", 8192))
        equirect = None if environment.kind == "sky" else environment.equirect(max_width=limit)
        if equirect is not None and float(equirect.max(initial=0.0)) > CUBE_MAX[fmt]:
            warnings.warn(
                f"froxel: environment {environment.name}: radiance above {CUBE_MAX[fmt]:g} is "
                f"clipped in {fmt} cube maps (the adapter cannot filter rgba32float)",
                stacklevel=2,
            )
        size = settings.face_size(environment, None if equirect is None else equirect.shape[1])
        storage = TextureUsage.STORAGE_BINDING | TextureUsage.TEXTURE_BINDING
        copy = TextureUsage.COPY_SRC | TextureUsage.COPY_DST
        source = create_texture(
            device,
            f"environment source {environment.name}",
            (size, size),
            fmt,
            storage | copy,
            mip_levels=int(math.log2(size)) + 1,
            layers=6,
        )
        irradiance = create_texture(
            device,
            f"irradiance {environment.name}",
            (settings.irradiance_size, settings.irradiance_size),
            fmt,
            storage | copy,
            layers=6,
        )
        levels = settings.levels(size)
        prefiltered = create_texture(
            device,
            f"prefiltered {environment.name}",
            (size, size),
            fmt,
            storage | copy,
            mip_levels=levels,
            layers=6,
        )
        g = RenderGraph()
        g.import_resource("source_cube", _cube(fmt), source)
        g.import_resource("irradiance_cube", _cube(fmt), irradiance)
        g.import_resource("prefiltered_cube", _cube(fmt), prefiltered)
        luts: dict[str, Any] = {}
        if equirect is None:
            assert environment.sky_model is not None
            luts = self._sky(g, environment, settings, fmt)
            cube = "sky.cube"
        else:
            g.import_resource(
                "equirect",
                Slot("value", SlotKind.SAMPLED, "equirect map", format="rgba32float"),
                upload_equirect(device, equalize_rows(equirect), environment.name),
            )
            # Taps at half the map's pixel spacing (at the cube's finest texels): with the rows
            # equalised this keeps a small sun's energy within about 1 %.
            supersample = max(1, min(16, 2 * math.ceil(equirect.shape[1] / (4 * size))))
            convert = self._pass(EquirectToCubePass, supersample=supersample, cube_format=fmt)
            g.add("equirect_to_cube", convert, equirect="equirect.value", cube="source_cube.value")
            cube = "equirect_to_cube.cube"
        for level in range(1, source.mip_level_count):
            mips = self._pass(CubeMipPass, level=level, cube_format=fmt)
            g.add(f"cube_mips/{level}", mips, cube=cube)
            cube = f"cube_mips/{level}.cube"
        irradiance_pass = self._pass(
            IrradiancePass,
            source_level=source_level(size, settings.irradiance_source_size),
            cube_format=fmt,
        )
        g.add("irradiance", irradiance_pass, source=cube, irradiance="irradiance_cube.value")
        g.output("irradiance", "irradiance.irradiance")
        g.add(
            "prefilter/0",
            self._pass(PrefilterCopyPass, cube_format=fmt),
            source=cube,
            prefiltered="prefiltered_cube.value",
        )
        out = "prefilter/0.prefiltered"
        for level in range(1, levels):
            prefilter = self._pass(
                PrefilterPass,
                sample_count=settings.prefilter_samples,
                max_samples=settings.prefilter_max_samples,
                level=level,
                levels=levels,
                cube_format=fmt,
            )
            g.add(f"prefilter/{level}", prefilter, source=cube, prefiltered=out)
            out = f"prefilter/{level}.prefiltered"
        g.output("prefiltered", out)
        source_mean = None if equirect is None else equirect_mean(equirect)
        return PrecomputeJob(g, source, irradiance, prefiltered, source_mean, luts)

    def _sky(
        self, g: RenderGraph, environment: Environment, settings: IblSettings, fmt: str
    ) -> dict:
        """The sky's LUT passes into ``g``, ending in node "sky" (the source cube); returns the
        LUT textures (imported, so they outlive the graph)."""
        assert environment.sky_model is not None
        device = self.device
        params = create_buffer(
            device, "atmosphere", BufferUsage.STORAGE, data=pack_atmosphere(environment.sky_model)
        )
        g.import_resource(
            "atmosphere", Slot("value", SlotKind.UNIFORM, "atmosphere parameters"), params
        )
        usage = TextureUsage.STORAGE_BINDING | TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_SRC
        usage |= TextureUsage.COPY_DST
        luts = {
            name: create_texture(device, f"sky {name} LUT", size, LUT_FORMAT, usage, layers=layers)
            for name, size, layers in (
                ("transmittance", TRANSMITTANCE_SIZE, 1),
                ("multiple_scattering", MULTIPLE_SCATTERING_SIZE, 1),
                ("sky_view", SKY_VIEW_SIZE, 1),
                ("aerial", AERIAL_SIZE, AERIAL_SLICES),
            )
        }
        for name, tex in luts.items():
            layers = tex.depth_or_array_layers
            slot = Slot("value", SlotKind.STORAGE, f"the sky's {name} LUT", format=LUT_FORMAT,
                        layers=layers, dimension="2d-array" if layers > 1 else "2d")  # fmt: skip
            g.import_resource(f"{name}_lut", slot, tex)
        atmosphere = "atmosphere.value"
        g.add(
            "sky_transmittance",
            self._pass(SkyTransmittancePass, steps=settings.sky_transmittance_steps),
            atmosphere=atmosphere,
            transmittance="transmittance_lut.value",
        )
        transmittance = "sky_transmittance.transmittance"
        g.add(
            "sky_multiple_scattering",
            self._pass(SkyMultipleScatteringPass, steps=settings.sky_multiple_scattering_steps),
            atmosphere=atmosphere,
            transmittance=transmittance,
            multiple_scattering="multiple_scattering_lut.value",
        )
        lookups = {
            "atmosphere": atmosphere,
            "transmittance": transmittance,
            "multiple_scattering": "sky_multiple_scattering.multiple_scattering",
        }
        g.add(
            "sky_view",
            self._pass(SkyViewPass, steps=settings.sky_view_steps),
            sky_view="sky_view_lut.value",
            **lookups,
        )
        g.add(
            "sky_aerial",
            self._pass(SkyAerialPass, steps=settings.sky_aerial_substeps),
            aerial="aerial_lut.value",
            **lookups,
        )
        g.output("aerial", "sky_aerial.aerial")
        g.add(
            "sky",
            self._pass(SkyPass, cube_format=fmt),
            atmosphere=atmosphere,
            sky_view="sky_view.sky_view",
            cube="source_cube.value",
        )
        return luts

    def build(
        self,
        environment: Environment,
        settings: IblSettings,
        key: str = "",
        *,
        progress: bool = True,
    ) -> GpuEnvironment:
        """Precompute ``environment``'s maps: one submission per pass with a progress bar, or
        (``progress`` False: a sky whose sun moves) one submission without waiting."""
        job = self.job(environment, settings)
        compiled = job.graph.compile(self.device, Sizes(1, 1), self.shared)
        if not progress:
            self.run(job)
            job.graph.release()
            return self._maps(job, environment, key)
        bar = tqdm(
            total=len(compiled.order),
            desc=f"environment {environment.name}",
            unit="pass",
            disable=None,
            leave=False,
        )
        with bar:
            for node, _ in compiled.order:
                bar.set_postfix_str(node.name)
                self.run(job, only=node.name)
                read_buffer(self.device, self._fence, np.uint32)  # waits for the pass
                bar.update()
        job.graph.release()
        return self._maps(job, environment, key)

    @staticmethod
    def _maps(job: PrecomputeJob, environment: Environment, key: str) -> GpuEnvironment:
        return GpuEnvironment(
            job.irradiance,
            job.prefiltered,
            key or environment.source_key(),
            job.source_mean,
            aerial=job.sky_luts.get("aerial"),
        )

    def run(
        self, job: PrecomputeJob, timer: GpuTimer | None = None, only: str | None = None
    ) -> None:
        """Encode and submit the job's graph (or one node of it)."""
        sizes = Sizes(1, 1)
        compiled = job.graph.compile(self.device, sizes, self.shared)
        encoder = self.device.create_command_encoder(label="ibl precompute")
        ctx = FrameContext(self.device, encoder, self.shared, sizes, timer=timer)
        job.graph.execute(ctx, compiled, only=only)
        if timer is not None:
            timer.resolve(encoder)
        self.device.queue.submit([encoder.finish()])


# Rows nearer the poles than this are box-filtered along u (equalize_rows).
_EQUALIZE_COS = 0.5


def equalize_rows(pixels: np.ndarray) -> np.ndarray:
    """Box-filter each row of an equirect map along u over 1 / cos(latitude) pixels where that
    is over two (latitudes beyond 60 degrees), so no row is finer in angle than the map's
    pixel height. Each row keeps its mean, so the map keeps its energy; without this the cube's
    taps, spaced for the equator, miss or double-count a small sun near a pole (15 % of
    royal_esplanade_1k's energy). numpy prefix sums: one pass over the map's polar rows."""
    h, w = pixels.shape[:2]
    lat = (0.5 - (np.arange(h) + 0.5) / h) * math.pi
    widths = 1.0 / np.maximum(np.cos(lat), 1.0 / w)
    rows = np.flatnonzero(np.cos(lat) < _EQUALIZE_COS)
    if rows.size == 0:
        return pixels
    out = pixels.copy()
    centre = np.arange(w) + 0.5
    knots = np.arange(3 * w + 1)
    for y in rows:
        width = min(float(widths[y]), float(w))
        lo, hi = centre - width / 2 + w, centre + width / 2 + w  # in the tripled row
        tripled = np.concatenate([pixels[y]] * 3).astype(np.float64)
        integral = np.concatenate([np.zeros((1, 3)), np.cumsum(tripled, axis=0)])
        for c in range(3):
            s = np.interp(hi, knots, integral[:, c]) - np.interp(lo, knots, integral[:, c])
            out[y, :, c] = s / width
    return out


def upload_equirect(device: Any, equirect: np.ndarray, name: str, rows: int = 256) -> Any:
    """(H, W, 3) float32 into an rgba32float texture, a band of rows at a time: no RGBA copy
    of a whole (possibly 8192-wide) map."""
    h, w = equirect.shape[:2]
    usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST
    tex = create_texture(device, f"equirect {name}", (w, h), "rgba32float", usage)
    for y in range(0, h, rows):
        band = equirect[y : y + rows]
        rgba = np.empty((band.shape[0], w, 4), np.float32)
        rgba[..., :3] = band
        rgba[..., 3] = 1.0
        device.queue.write_texture(
            {"texture": tex, "mip_level": 0, "origin": (0, y, 0)},
            rgba,
            {"offset": 0, "bytes_per_row": w * 16, "rows_per_image": band.shape[0]},
            (w, band.shape[0], 1),
        )
    return tex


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
