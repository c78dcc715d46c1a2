"""Supersampling (compute): the running mean of jittered frames of a static scene, so N frames
give the exact N-sample supersampled image (see shaders/accumulate.wgsl)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from froxel.gpu.layouts import ACCUMULATE
from froxel.render.compute import ComputeKernel
from froxel.render.graph import Lifetime, Pass, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

# float32: the mean of many float16 frames keeps its low bits.
ACCUMULATE_FORMAT = "rgba32float"


class AccumulatePass(Pass):
    uses_scene = False
    uses_view = False
    inputs = (
        Slot("radiance", SlotKind.SAMPLED, "this frame's (jittered) radiance"),
        Slot(
            "previous",
            SlotKind.SAMPLED,
            "the mean up to the last frame: this pass's own mean@prev",
            format=ACCUMULATE_FORMAT,
        ),
    )
    outputs = (
        Slot(
            "mean",
            SlotKind.STORAGE,
            "mean radiance of the frames accumulated so far",
            format=ACCUMULATE_FORMAT,
            lifetime=Lifetime.HISTORY,
        ),
    )
    internals = (
        Slot(
            "params",
            SlotKind.UNIFORM,
            "the frame's index among the accumulated ones",
            wgsl_type="AccumulateParams",
            buffer_size=lambda s: ACCUMULATE.size,
        ),
    )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "accumulate", ["generated/layouts.wgsl", "accumulate.wgsl"],
            "cs_accumulate",
        )  # fmt: skip

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        p = ACCUMULATE.zeros()
        p["sample_index"] = ctx.camera.sample_index
        ctx.device.queue.write_buffer(res.buffer("params"), 0, p.tobytes())
        self.kernel.run_per_pixel(ctx, res)
