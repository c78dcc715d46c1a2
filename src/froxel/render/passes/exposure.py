"""Auto-exposure (compute): a histogram of the image's log2 luminance (``HistogramPass``) and
the metered, adapted exposure it gives (``ExposurePass``), kept across frames in a persistent
``ExposureState`` that the tone mapper reads (see shaders/exposure.wgsl, docs/camera.md)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from froxel.gpu.layouts import CONSTANTS, EXPOSURE, EXPOSURE_STATE
from froxel.render.compute import ComputeKernel
from froxel.render.graph import Lifetime, Pass, Resources, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.render.frame import CameraFrame, FrameContext
    from froxel.render.shared import SharedResources

BINS = CONSTANTS["EXPOSURE_BINS"]
# The histogram spans 2^-16 .. 2^32 cd/m^2: starlight to the sun's disk, 0.19 stop a bin.
MIN_LOG2_LUMINANCE = -16.0
LOG2_LUMINANCE_RANGE = 48.0
_LIBRARY = ["generated/layouts.wgsl", "common.wgsl", "exposure.wgsl"]


def exposure_params(camera: CameraFrame, pixels: int, reset: bool, dt: float) -> np.ndarray:
    p = EXPOSURE.zeros()
    p["min_log2_luminance"] = MIN_LOG2_LUMINANCE
    p["log2_luminance_range"] = LOG2_LUMINANCE_RANGE
    p["pre_exposure"] = camera.pre_exposure
    p["compensation"] = camera.exposure_compensation
    p["min_ev100"], p["max_ev100"] = camera.exposure_range
    p["low_percent"], p["high_percent"] = camera.exposure_percentiles
    p["speed_up"], p["speed_down"] = camera.exposure_speed
    p["delta_time"] = dt
    p["reset"] = int(reset)
    p["pixel_count"] = pixels
    return p


def _params_slot() -> Slot:
    return Slot(
        "params",
        SlotKind.UNIFORM,
        "metering range, limits and adaptation",
        wgsl_type="ExposureParams",
        buffer_size=lambda s: EXPOSURE.size,
    )


class HistogramPass(Pass):
    uses_scene = False
    uses_view = False
    inputs = (Slot("hdr", SlotKind.SAMPLED, "pre-exposed radiance"),)
    outputs = (
        Slot(
            "histogram",
            SlotKind.BUFFER,
            "pixel counts per log2-luminance bin, then the sums of their in-bin positions",
            wgsl_type="array<atomic<u32>>",
            buffer_size=lambda s: 2 * BINS * 4,
        ),
    )
    internals = (_params_slot(),)
    _zeros = bytes(2 * BINS * 4)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "exposure histogram", [*_LIBRARY, "exposure_histogram.wgsl"],
            "cs_histogram",
        )  # fmt: skip

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        w, h = ctx.extent.width, ctx.extent.height
        # Counters are reset from the host, before the submission runs (STYLE.md sec. 6).
        ctx.device.queue.write_buffer(res.buffer("histogram"), 0, self._zeros)
        params = exposure_params(ctx.camera, w * h, False, 0.0)
        ctx.device.queue.write_buffer(res.buffer("params"), 0, params.tobytes())
        self.kernel.run(ctx, res, (w + 15) // 16, (h + 15) // 16)


class ExposurePass(Pass):
    """One workgroup: the histogram's percentile-trimmed mean log2 luminance -> EV100 (a
    reflected-light meter, K = 12.5) -> adapted towards it over the frame's time step."""

    uses_scene = False
    uses_view = False
    inputs = (
        Slot(
            "histogram",
            SlotKind.BUFFER,
            "the luminance histogram",
            wgsl_type=f"array<u32, {2 * BINS}>",
        ),
    )
    outputs = (
        Slot(
            "state",
            SlotKind.BUFFER,
            "the adapted exposure, kept across frames",
            wgsl_type="ExposureState",
            var="exposure_state",
            buffer_size=lambda s: EXPOSURE_STATE.size,
            lifetime=Lifetime.PERSISTENT,
        ),
    )
    internals = (_params_slot(),)

    def __init__(self) -> None:
        super().__init__()
        self._state_written: int | None = None  # id of the state buffer this pass has filled
        self._time = 0.0

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "exposure", [*_LIBRARY, "exposure_adapt.wgsl"], "cs_exposure"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        state = res.buffer("state")
        camera = ctx.camera
        # A state this pass never wrote (a new graph), a cut, or a clock that does not advance
        # (stills, batch frames): jump to the metered value.
        reset = (
            camera.reset_history or self._state_written != id(state) or camera.time <= self._time
        )
        dt = 0.0 if reset else min(camera.time - self._time, 1.0)
        self._state_written, self._time = id(state), camera.time
        pixels = ctx.extent.width * ctx.extent.height
        params = exposure_params(camera, pixels, reset, dt)
        ctx.device.queue.write_buffer(res.buffer("params"), 0, params.tobytes())
        self.kernel.run(ctx, res, 1)


def metered_ev100(average_luminance: float) -> float:
    """The EV100 a reflected-light meter (calibration K = 12.5, ISO 2720) gives a scene of
    that average luminance: log2(L * 100 / 12.5)."""
    return math.log2(average_luminance * 100.0 / 12.5)
