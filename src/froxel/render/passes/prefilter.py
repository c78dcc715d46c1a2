"""GGX-prefiltered radiance in the mip chain of a cube (compute): see shaders/prefilter.wgsl.

Mip 0 is a copy of the source; level ``m`` of ``n`` holds perceptual roughness ``m / (n - 1)``,
so shaders sample LOD ``roughness * (n - 1)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.gpu.layouts import PREFILTER_LEVEL
from froxel.gpu.pipelines import create_compute_pipeline
from froxel.gpu.resources import BufferUsage, create_buffer
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.cube_mips import face_view
from froxel.render.passes.equirect_to_cube import CUBE_FORMAT

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

# WebGPU's minStorageBufferOffsetAlignment (at most 256): one PrefilterLevel per 256 bytes.
_LEVEL_STRIDE = 256


@dataclass(frozen=True)
class PrefilterOptions(PassOptions):
    # GGX samples per texel of mip 1; each further level has a quarter of the texels and gets
    # four times the samples (its lobe is wider), up to max_samples: the cost per level stays
    # even while the roughest levels, which few samples would leave noisy, converge.
    sample_count: int = 128
    max_samples: int = 4096
    # Source-mip bias in levels. GPU Gems 3 ch. 20 uses 1; against the exact convolution of a
    # small bright light (tests/test_ibl_precompute.py) 0.5 blurs low roughness half as much
    # while the roughest levels stay within 4 %.
    lod_bias: float = 0.5

    def __post_init__(self) -> None:
        if not 1 <= self.sample_count <= self.max_samples:
            raise ValueError("sample_count must be in 1..max_samples")

    def samples(self, level: int) -> int:
        """GGX samples per texel at mip ``level`` >= 1."""
        return min(self.sample_count * 4 ** (level - 1), self.max_samples)


def level_roughness(level: int, levels: int) -> float:
    """Perceptual roughness stored in mip ``level`` of a chain of ``levels``."""
    return level / (levels - 1) if levels > 1 else 0.0


class PrefilterPass(Pass):
    inputs = (
        Slot(
            "source",
            SlotKind.SAMPLED,
            "source cube with its box-filtered mip chain (cube view)",
            format=CUBE_FORMAT,
            binding=0,
            layers=6,
        ),
    )
    outputs = (
        Slot(
            "prefiltered",
            SlotKind.STORAGE,
            "prefiltered radiance, perceptual roughness level / (levels - 1) per mip",
            format=CUBE_FORMAT,
            binding=2,
            layers=6,
        ),
    )
    Options = PrefilterOptions
    options: PrefilterOptions

    def setup(self, shared: SharedResources) -> None:
        self.shared = shared
        module = shared.shaders.module(
            [
                "generated/layouts.wgsl",
                "common.wgsl",
                "brdf.wgsl",
                "sampling.wgsl",
                "cubemap.wgsl",
                "prefilter.wgsl",
            ],
            "prefilter.wgsl",
        )
        self.pipeline = create_compute_pipeline(
            shared.device,
            "prefilter",
            layout="auto",
            compute={
                "module": module,
                "entry_point": "cs_prefilter",
                "constants": {"LOD_BIAS": self.options.lod_bias},
            },
        )
        self._level_buffers: dict[tuple[int, int], Any] = {}

    def _levels_buffer(self, levels: int, source_size: int) -> Any:
        """Per-level parameters; the same for every cube of this size, so written once."""
        key = (levels, source_size)
        if key not in self._level_buffers:
            data = bytearray(_LEVEL_STRIDE * levels)
            for level in range(levels):
                p = PREFILTER_LEVEL.zeros()
                p["perceptual_roughness"] = level_roughness(level, levels)
                p["source_size"] = source_size
                p["sample_count"] = self.options.samples(max(level, 1))
                data[level * _LEVEL_STRIDE : level * _LEVEL_STRIDE + PREFILTER_LEVEL.size] = (
                    p.tobytes()
                )
            self._level_buffers[key] = create_buffer(
                self.shared.device, "prefilter levels", BufferUsage.STORAGE, data=bytes(data)
            )
        return self._level_buffers[key]

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        source, out = res.texture("source"), res.texture("prefiltered")
        levels = out.mip_level_count
        size = out.width
        ctx.encoder.copy_texture_to_texture(
            {"texture": source, "mip_level": 0, "origin": (0, 0, 0)},
            {"texture": out, "mip_level": 0, "origin": (0, 0, 0)},
            (size, size, 6),
        )
        params = self._levels_buffer(levels, source.width)
        layout = self.pipeline.get_bind_group_layout(0)
        cube_view = source.create_view(dimension="cube")
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        for level in range(1, levels):
            bind = ctx.device.create_bind_group(
                layout=layout,
                entries=[
                    {"binding": 0, "resource": cube_view},
                    {"binding": 1, "resource": self.shared.clamp_sampler},
                    {"binding": 2, "resource": face_view(out, level)},
                    {
                        "binding": 3,
                        "resource": {
                            "buffer": params,
                            "offset": level * _LEVEL_STRIDE,
                            "size": PREFILTER_LEVEL.size,
                        },
                    },
                ],
            )
            n = max(1, size >> level)
            cp.set_bind_group(0, bind)
            cp.dispatch_workgroups((n + 7) // 8, (n + 7) // 8, 6)
        cp.end()
