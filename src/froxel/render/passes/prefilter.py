"""GGX-prefiltered radiance in the mip chain of a cube (compute): see shaders/prefilter.wgsl.
Mip 0 is a copy of the source (``PrefilterCopyPass``); level ``m`` of ``n`` holds perceptual
roughness ``m / (n - 1)`` (one ``PrefilterPass`` node per level), so shaders sample LOD
``roughness * (n - 1)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.gpu.layouts import PREFILTER_LEVEL
from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.equirect_to_cube import (
    CUBE_LIBRARY,
    CubePassOptions,
    cube_face_slots,
    cube_source_slot,
    dispatch_faces,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


@dataclass(frozen=True)
class PrefilterOptions(CubePassOptions):
    # GGX samples per texel of mip 1; each further level has a quarter of the texels and gets
    # four times the samples (its lobe is wider), up to max_samples: the cost per level stays
    # even while the roughest levels, which few samples would leave noisy, converge.
    sample_count: int = 128
    max_samples: int = 4096
    # Source-mip bias in levels. GPU Gems 3 ch. 20 uses 1; against the exact convolution of a
    # small bright light (tests/test_ibl_precompute.py) 0.5 blurs low roughness half as much
    # while the roughest levels stay within 4 %.
    lod_bias: float = 0.5
    level: int = 1  # the mip this node writes
    levels: int = 2  # mips of the prefiltered cube

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 1 <= self.sample_count <= self.max_samples:
            raise ValueError("sample_count must be in 1..max_samples")
        if not 1 <= self.level < self.levels:
            raise ValueError(f"level must be in 1..{self.levels - 1}, not {self.level}")

    def samples(self, level: int) -> int:
        """GGX samples per texel at mip ``level`` >= 1."""
        return min(self.sample_count * 4 ** (level - 1), self.max_samples)


def level_roughness(level: int, levels: int) -> float:
    """Perceptual roughness stored in mip ``level`` of a chain of ``levels``."""
    return level / (levels - 1) if levels > 1 else 0.0


class PrefilterCopyPass(Pass):
    """Mip 0 of the prefiltered cube: the source's mip 0 (roughness 0 is a mirror)."""

    uses_scene = False
    uses_view = False
    Options = CubePassOptions
    options: CubePassOptions

    def __init__(self, options: CubePassOptions | dict | None = None) -> None:
        super().__init__(options)
        fmt = self.options.cube_format
        self.inputs = (
            Slot("source", SlotKind.COPY_SRC, "source cube", format=fmt, layers=6),
            Slot("prefiltered", SlotKind.COPY_DST, "prefiltered cube", format=fmt, layers=6),
        )
        self.outputs = (
            Slot("prefiltered", SlotKind.COPY_DST, "mip 0 filled", format=fmt, layers=6,
                 inout=True),
        )  # fmt: skip

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        source, out = res.texture("source"), res.texture("prefiltered")
        size = out.width
        ctx.encoder.copy_texture_to_texture(
            {"texture": source, "mip_level": 0, "origin": (0, 0, 0)},
            {"texture": out, "mip_level": 0, "origin": (0, 0, 0)},
            (size, size, 6),
        )


class PrefilterPass(Pass):
    uses_scene = False
    uses_view = False
    Options = PrefilterOptions
    options: PrefilterOptions

    def __init__(self, options: PrefilterOptions | dict | None = None) -> None:
        super().__init__(options)
        level, fmt = self.options.level, self.options.cube_format
        out_in, out = cube_face_slots(
            "prefiltered", f"prefiltered radiance, mip {level} filled", fmt, mip=level
        )
        self.inputs = (
            cube_source_slot(
                "source", "source cube with its box-filtered mip chain", fmt, dimension="cube"
            ),
            Slot("source_sampler", SlotKind.SAMPLER, "trilinear, clamped"),
            out_in,
        )
        self.outputs = (out,)
        self.internals = (
            Slot(
                "level",
                SlotKind.UNIFORM,
                "this mip's roughness and sample count",
                wgsl_type="PrefilterLevel",
                buffer_size=lambda s: PREFILTER_LEVEL.size,
            ),
        )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "prefilter",
            [*CUBE_LIBRARY, "brdf.wgsl", "sampling.wgsl", "prefilter.wgsl"],
            "cs_prefilter",
            {"LOD_BIAS": self.options.lod_bias},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        o = self.options
        source = res.texture("source")
        p = PREFILTER_LEVEL.zeros()
        p["perceptual_roughness"] = level_roughness(o.level, o.levels)
        p["source_size"] = source.width
        p["sample_count"] = o.samples(o.level)
        ctx.device.queue.write_buffer(res.buffer("level"), 0, p.tobytes())
        size = max(1, res.texture("prefiltered").width >> o.level)
        dispatch_faces(self.kernel, ctx, res, size)
