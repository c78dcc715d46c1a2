"""Energy-conserving bloom (compute): the HDR image's mip chain, blurred back up and mixed in at
a small strength, with no threshold (see shaders/bloom.wgsl and docs/camera.md).

Jimenez 2014, "Next Generation Post Processing in Call of Duty: Advanced Warfare": a chain of
13-tap downsamples from half resolution (``BloomDownPass``, one node per level), then 3x3 tent
upsamples that add each level to the blur of the one below (``BloomUpPass``, one node per
level), and ``BloomCompositePass``: ``mix(hdr, blur / levels, strength)``. Every filter is
normalised, so each level keeps the image's mean and so does the mix: light is spread, never
added.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.gpu.layouts import BLOOM
from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.options import HDR_FORMATS

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

BLOOM_FORMAT = "rgba16float"
MAX_LEVELS = 6
_LIBRARY = ["generated/layouts.wgsl", "common.wgsl", "bloom.wgsl"]


MIN_LEVEL_SIZE = 8  # pixels: smaller mips' filters no longer keep the mean (borders)


def bloom_levels(size: tuple[int, int], most: int = MAX_LEVELS) -> int:
    """Levels of the chain for an image of ``size``: from half resolution down while the
    mip is at least MIN_LEVEL_SIZE pixels, at most ``most``."""
    side = min(size) // 2
    levels = 0
    while side >= MIN_LEVEL_SIZE and levels < most:
        levels += 1
        side //= 2
    return levels


@dataclass(frozen=True)
class BloomLevelOptions(PassOptions):
    level: int = 0  # the mip this node writes
    levels: int = MAX_LEVELS  # mips of the chain

    def __post_init__(self) -> None:
        if not 0 <= self.level < self.levels:
            raise ValueError(f"level must be in 0..{self.levels - 1}, not {self.level}")


def _chain(name: str, description: str, levels: int, mip: int, **kw: object) -> Slot:
    return Slot(
        name, SlotKind.STORAGE, description, format=BLOOM_FORMAT, scale=0.5, mips=levels,
        mip=mip, **kw,  # type: ignore[arg-type]
    )  # fmt: skip


class BloomDownPass(Pass):
    """Mip ``level`` of the chain: a 13-tap downsample of the HDR image (level 0) or of the
    mip above it."""

    uses_scene = False
    uses_view = False
    Options = BloomLevelOptions
    options: BloomLevelOptions

    def __init__(self, options: BloomLevelOptions | dict | None = None) -> None:
        super().__init__(options)
        level, levels = self.options.level, self.options.levels
        sampler = Slot("source_sampler", SlotKind.SAMPLER, "bilinear, clamped")
        if level == 0:
            self.inputs = (Slot("hdr", SlotKind.SAMPLED, "pre-exposed radiance", var="source"),
                           sampler)  # fmt: skip
            self.outputs = (_chain("chain", "the downsampled chain, mip 0", levels, 0,
                                   var="destination"),)  # fmt: skip
        else:
            self.inputs = (
                Slot("chain", SlotKind.SAMPLED, f"the chain with mip {level - 1} written",
                     format=BLOOM_FORMAT, mip=level - 1, var="source"),
                sampler,
            )  # fmt: skip
            self.outputs = (_chain("chain", f"the chain, mip {level} filled", levels, level,
                                   var="destination", inout=True),)  # fmt: skip

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "bloom down", [*_LIBRARY, "bloom_down.wgsl"], "cs_bloom_down"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        w, h = res.texture("chain").width, res.texture("chain").height
        level = self.options.level
        self.kernel.run(ctx, res, (max(1, w >> level) + 7) // 8, (max(1, h >> level) + 7) // 8)


class BloomUpPass(Pass):
    """Mip ``level`` of the blur: the chain's mip ``level`` plus the tent-filtered blur of the
    level below (the chain's last mip for the lowest)."""

    uses_scene = False
    uses_view = False
    Options = BloomLevelOptions
    options: BloomLevelOptions

    def __init__(self, options: BloomLevelOptions | dict | None = None) -> None:
        super().__init__(options)
        level, levels = self.options.level, self.options.levels
        if level > levels - 2:
            raise ValueError(f"the blur's lowest level is {levels - 2}, not {level}")
        lowest = level == levels - 2
        inputs = [
            Slot("chain", SlotKind.SAMPLED, "the downsampled chain", format=BLOOM_FORMAT,
                 mip=level, var="detail"),
            Slot("coarse", SlotKind.SAMPLED, "the level below", format=BLOOM_FORMAT,
                 mip=level + 1),
            Slot("source_sampler", SlotKind.SAMPLER, "bilinear, clamped"),
        ]  # fmt: skip
        if lowest:
            self.outputs = (_chain("blur", "the blur, lowest level", levels - 1, level,
                                   var="destination"),)  # fmt: skip
        else:
            inputs.append(Slot("blur", SlotKind.STORAGE, "the blur", format=BLOOM_FORMAT,
                               mip=level, var="destination"))  # fmt: skip
            self.outputs = (_chain("blur", f"the blur, mip {level} filled", levels - 1, level,
                                   var="destination", inout=True),)  # fmt: skip
        self.inputs = tuple(inputs)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "bloom up", [*_LIBRARY, "bloom_up.wgsl"], "cs_bloom_up"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        w, h = res.texture("chain").width, res.texture("chain").height
        level = self.options.level
        self.kernel.run(ctx, res, (max(1, w >> level) + 7) // 8, (max(1, h >> level) + 7) // 8)


@dataclass(frozen=True)
class BloomCompositeOptions(PassOptions):
    levels: int = MAX_LEVELS
    hdr_format: str = "rgba16float"

    def __post_init__(self) -> None:
        if self.levels < 2:
            raise ValueError("bloom needs at least 2 levels")
        if self.hdr_format not in HDR_FORMATS:
            raise ValueError(f"hdr_format must be one of {', '.join(HDR_FORMATS)}")


class BloomCompositePass(Pass):
    uses_scene = False
    uses_view = False
    Options = BloomCompositeOptions
    options: BloomCompositeOptions

    def __init__(self, options: BloomCompositeOptions | dict | None = None) -> None:
        super().__init__(options)
        self.inputs = (
            Slot("hdr", SlotKind.SAMPLED, "pre-exposed radiance"),
            Slot("blur", SlotKind.SAMPLED, "the blur's top level", format=BLOOM_FORMAT, mip=0),
            Slot("source_sampler", SlotKind.SAMPLER, "bilinear, clamped"),
        )
        self.outputs = (
            Slot("radiance", SlotKind.STORAGE, "radiance with the bloom mixed in",
                 format=self.options.hdr_format),
        )  # fmt: skip
        self.internals = (
            Slot("params", SlotKind.UNIFORM, "strength and levels", wgsl_type="BloomParams",
                 buffer_size=lambda s: BLOOM.size),
        )  # fmt: skip

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "bloom composite", [*_LIBRARY, "bloom_composite.wgsl"],
            "cs_bloom_composite",
        )  # fmt: skip

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        p = BLOOM.zeros()
        p["strength"] = ctx.camera.bloom_strength
        p["levels"] = self.options.levels
        ctx.device.queue.write_buffer(res.buffer("params"), 0, p.tobytes())
        self.kernel.run_per_pixel(ctx, res)
