"""Ray-traced effects of the raster techniques (compute): ambient occlusion, reflections and
one-bounce diffuse GI per G-buffer pixel, one sample each per frame (shaders/rt_effects.wgsl);
the denoiser (passes/denoise.py) accumulates and filters them, and the shading passes read
them through shaders/indirect_rt.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.gpu.layouts import HYBRID
from froxel.render.compute import SHADING_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.gbuffer import GBUFFER_FORMAT
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

EFFECT_FORMAT = "rgba16float"
EFFECTS = ("ao", "reflections", "gi")


def surface_inputs() -> tuple[Slot, ...]:
    """The G-buffer rows effect and denoise passes read."""
    return (
        Slot("depth", SlotKind.SAMPLED, "reversed-Z depth", format="depth32float",
             var="depth_texture"),
        Slot("gbuffer", SlotKind.SAMPLED, "packed surface", format=GBUFFER_FORMAT),
    )  # fmt: skip


def effect_inputs() -> tuple[Slot, ...]:
    """The rows a shading pass with ray-traced effects reads (shaders/indirect_rt.wgsl)."""
    return tuple(
        Slot(name, SlotKind.SAMPLED, f"ray-traced {name}", format=EFFECT_FORMAT, var=f"rt_{name}")
        for name in EFFECTS
    )


@dataclass(frozen=True)
class RtEffectsOptions(ShadingOptions):
    ao_rays: int = 1  # per pixel and frame
    reflection_roughness: float = 0.4  # perceptual roughness above which IBL takes over

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.ao_rays < 1 or not 0 < self.reflection_roughness <= 1:
            raise ValueError("ao_rays >= 1 and reflection_roughness in (0, 1]")


class RtEffectsPass(Pass):
    Options = RtEffectsOptions
    options: RtEffectsOptions

    def __init__(self, options: RtEffectsOptions | dict | None = None) -> None:
        super().__init__(options)
        self.inputs = surface_inputs()
        self.outputs = tuple(
            Slot(name, SlotKind.STORAGE, f"one ray-traced sample of {name}", format=EFFECT_FORMAT)
            for name in EFFECTS
        )
        self.internals = (
            Slot("params", SlotKind.BUFFER, "HybridParams", wgsl_type="HybridParams",
                 access="read", buffer_size=lambda s: HYBRID.size),
        )  # fmt: skip

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        sources = [*SHADING_LIBRARY, "packing.wgsl", "gbuffer_codec.wgsl", "rt_effects.wgsl"]
        self.kernel = ComputeKernel(
            shared, self, "ray-traced effects", sources, "cs_rt_effects",
            {**o.constants, **o.effect_constants},
        )  # fmt: skip

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        o = self.options
        p = HYBRID.zeros()
        p["ao_rays"] = o.ao_rays
        p["ao_radius"] = ctx.camera.ao_radius  # the one radius of --ao gtao and --ao rt
        p["reflection_roughness"] = o.reflection_roughness
        ctx.device.queue.write_buffer(res.buffer("params"), 0, p.tobytes())
        self.kernel.run_per_pixel(ctx, res)
