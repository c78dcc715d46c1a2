"""Image-based lighting maps precomputed on the GPU, as a render graph per environment
(docs/ibl.md):

1. source cube: equirect -> cube (``EquirectToCubePass``) or the sky (``SkyPass``), then its
   box-filtered mip chain (one ``CubeMipPass`` node per level);
2. irradiance cube: cosine convolution of a small source mip (``IrradiancePass``);
3. prefiltered radiance cube: mip 0 = source (``PrefilterCopyPass``), mip m = GGX of roughness
   m / (levels - 1) (one ``PrefilterPass`` node per level).

The cubes are created here and imported into the graph, whose passes write them through
in-out slots: the outputs persist, nothing is transient. The same executor as a frame's
(``RenderGraph.execute``) runs it, node by node for the progress bar.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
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
from froxel.render.passes.equirect_to_cube import CUBE_FORMAT, EquirectToCubePass
from froxel.render.passes.irradiance import IrradiancePass, source_level
from froxel.render.passes.prefilter import PrefilterCopyPass, PrefilterPass
from froxel.render.passes.sky import SkyPass, pack_atmosphere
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


_CUBE = Slot("value", SlotKind.STORAGE, "an imported cube", format=CUBE_FORMAT, layers=6)


@dataclass
class PrecomputeJob:
    """The graph that fills one environment's maps, and the maps it fills."""

    graph: RenderGraph
    source: Any  # the source cube and its box-filtered mips (kept for tests and debugging)
    irradiance: Any
    prefiltered: Any
    source_mean: np.ndarray | None  # mean radiance of an equirect source (a cache check)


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

    def job(self, environment: Environment, settings: IblSettings) -> PrecomputeJob:
        """The graph that builds ``environment``'s maps, with its cubes created and imported."""
        device = self.device
        # A map wider than the device's textures is reduced (2x2 means) while it is read.
        limit = int(self.shared.gpu.limits.get("max-texture-dimension-2d", 8192))
        equirect = None if environment.kind == "sky" else environment.equirect(max_width=limit)
        size = settings.face_size(environment, None if equirect is None else equirect.shape[1])
        storage = TextureUsage.STORAGE_BINDING | TextureUsage.TEXTURE_BINDING
        copy = TextureUsage.COPY_SRC | TextureUsage.COPY_DST
        source = create_texture(
            device,
            f"environment source {environment.name}",
            (size, size),
            CUBE_FORMAT,
            storage | copy,
            mip_levels=int(math.log2(size)) + 1,
            layers=6,
        )
        irradiance = create_texture(
            device,
            f"irradiance {environment.name}",
            (settings.irradiance_size, settings.irradiance_size),
            CUBE_FORMAT,
            storage | copy,
            layers=6,
        )
        levels = settings.levels(size)
        prefiltered = create_texture(
            device,
            f"prefiltered {environment.name}",
            (size, size),
            CUBE_FORMAT,
            storage | copy,
            mip_levels=levels,
            layers=6,
        )
        g = RenderGraph()
        g.import_resource("source_cube", _CUBE, source)
        g.import_resource("irradiance_cube", _CUBE, irradiance)
        g.import_resource("prefiltered_cube", _CUBE, prefiltered)
        if equirect is None:
            assert environment.sky_model is not None
            params = create_buffer(
                device,
                "atmosphere",
                BufferUsage.STORAGE,
                data=pack_atmosphere(environment.sky_model),
            )
            g.import_resource(
                "atmosphere", Slot("value", SlotKind.UNIFORM, "atmosphere parameters"), params
            )
            sky = self._pass(
                SkyPass, view_steps=settings.sky_view_steps, light_steps=settings.sky_light_steps
            )
            g.add("sky", sky, atmosphere="atmosphere.value", cube="source_cube.value")
            cube = "sky.cube"
        else:
            g.import_resource(
                "equirect",
                Slot("value", SlotKind.SAMPLED, "equirect map", format="rgba32float"),
                upload_equirect(device, equirect, environment.name),
            )
            supersample = max(1, min(8, math.ceil(equirect.shape[1] / (4 * size))))
            convert = self._pass(EquirectToCubePass, supersample=supersample)
            g.add("equirect_to_cube", convert, equirect="equirect.value", cube="source_cube.value")
            cube = "equirect_to_cube.cube"
        for level in range(1, source.mip_level_count):
            g.add(f"cube_mips/{level}", self._pass(CubeMipPass, level=level), cube=cube)
            cube = f"cube_mips/{level}.cube"
        irradiance_pass = self._pass(
            IrradiancePass, source_level=source_level(size, settings.irradiance_source_size)
        )
        g.add("irradiance", irradiance_pass, source=cube, irradiance="irradiance_cube.value")
        g.output("irradiance", "irradiance.irradiance")
        g.add(
            "prefilter/0",
            self._pass(PrefilterCopyPass),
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
            )
            g.add(f"prefilter/{level}", prefilter, source=cube, prefiltered=out)
            out = f"prefilter/{level}.prefiltered"
        g.output("prefiltered", out)
        source_mean = None if equirect is None else equirect_mean(equirect)
        return PrecomputeJob(g, source, irradiance, prefiltered, source_mean)

    def build(
        self, environment: Environment, settings: IblSettings, key: str = ""
    ) -> GpuEnvironment:
        """Precompute ``environment``'s maps, one submission per pass, with a progress bar."""
        job = self.job(environment, settings)
        compiled = job.graph.compile(self.device, Sizes(1, 1), self.shared)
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
        key = key or environment.source_key()
        return GpuEnvironment(job.irradiance, job.prefiltered, key, job.source_mean)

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
