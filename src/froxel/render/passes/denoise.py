"""The denoiser of the ray-traced effects (compute, shaders/denoise*.wgsl): temporal
accumulation with reprojection (``step`` 0), or one edge-avoiding a-trous iteration of
``step`` pixels guided by depth and normals. docs/raytracing.md describes both."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.gpu.layouts import HYBRID
from froxel.render.compute import SCENE_LIBRARY, ComputeKernel
from froxel.render.graph import Lifetime, Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.rt_effects import EFFECT_FORMAT, surface_inputs

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


@dataclass(frozen=True)
class DenoiseOptions(PassOptions):
    step: int = 0  # 0: temporal accumulation; 1, 2, 4, ...: an a-trous iteration
    temporal_alpha: float = 0.1  # weight of the new frame once the history is long

    def __post_init__(self) -> None:
        if self.step < 0 or not 0.0 < self.temporal_alpha <= 1.0:
            raise ValueError("step must be >= 0 and temporal_alpha in (0, 1]")


def _texture(name: str, description: str, **kw) -> Slot:  # type: ignore[no-untyped-def]
    return Slot(name, SlotKind.SAMPLED, description, format=EFFECT_FORMAT, **kw)


class DenoisePass(Pass):
    Options = DenoiseOptions
    options: DenoiseOptions

    def __init__(self, options: DenoiseOptions | dict | None = None) -> None:
        super().__init__(options)
        params = Slot("params", SlotKind.BUFFER, "HybridParams", wgsl_type="HybridParams",
                      access="read", buffer_size=lambda s: HYBRID.size)  # fmt: skip
        self.internals = (params,)
        if self.options.step == 0:
            self.inputs = (
                *surface_inputs(),
                _texture("noisy", "this frame's samples"),
                _texture("previous", "last frame's accumulation", var="value_prev"),
                _texture("previous_guide", "last frame's count, depth, normal", var="guide_prev"),
            )
            self.outputs = (
                Slot("value", SlotKind.STORAGE, "accumulated", format=EFFECT_FORMAT,
                     lifetime=Lifetime.HISTORY),
                Slot("guide", SlotKind.STORAGE, "count, clip w, octahedral normal",
                     format=EFFECT_FORMAT, lifetime=Lifetime.HISTORY),
            )  # fmt: skip
        else:
            self.inputs = (*surface_inputs(), _texture("source", "the input"))
            self.outputs = (Slot("filtered", SlotKind.STORAGE, "filtered", format=EFFECT_FORMAT),)
        self._frames = 0

    def setup(self, shared: SharedResources) -> None:
        kind = "temporal" if self.options.step == 0 else "atrous"
        entry = f"cs_{kind}"
        sources = [*SCENE_LIBRARY, "packing.wgsl", "denoise.wgsl", f"denoise_{kind}.wgsl"]
        self.kernel = ComputeKernel(shared, self, f"denoise {entry}", sources, entry)

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        p = HYBRID.zeros()
        p["step"] = self.options.step
        p["temporal_alpha"] = self.options.temporal_alpha
        p["reset"] = int(self._frames == 0)
        self._frames += 1
        ctx.device.queue.write_buffer(res.buffer("params"), 0, p.tobytes())
        self.kernel.run_per_pixel(ctx, res)
