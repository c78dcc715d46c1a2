"""The progressive path tracer (compute): see shaders/path_trace.wgsl and docs/raytracing.md.

Each frame adds ``ctx.path_samples`` samples per pixel to a history accumulation; it starts
over when the camera, the scene (transforms, poses, lights, environment) or ``ctx.restart`` says
so.
Reads the scene's BVH (group 0), which the renderer builds for techniques that trace rays."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.layouts import CONSTANTS, PATH_TRACE
from froxel.render.compute import SHADING_LIBRARY, ComputeKernel
from froxel.render.graph import Lifetime, Pass, Resources, Slot, SlotKind
from froxel.render.passes.options import ShadingOptions

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

ACCUMULATION_FORMAT = "rgba32float"
ENV_CELLS = CONSTANTS["ENV_SAMPLING_WIDTH"] * CONSTANTS["ENV_SAMPLING_HEIGHT"]
MAX_BOUNCES = 64


@dataclass(frozen=True)
class PathTraceOptions(ShadingOptions):
    max_bounces: int = 8  # surface scatterings: 1 = direct light only
    seed: int = 0

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 1 <= self.max_bounces <= MAX_BOUNCES:
            raise ValueError(f"max_bounces must be in 1..{MAX_BOUNCES}, not {self.max_bounces}")


class PathTracePass(Pass):
    Options = PathTraceOptions
    options: PathTraceOptions

    def __init__(self, options: PathTraceOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        self.inputs = (
            Slot(
                "previous",
                SlotKind.SAMPLED,
                "last frame's accumulation",
                format=ACCUMULATION_FORMAT,
                var="accumulation_prev",
            ),
        )
        self.outputs = (
            Slot("radiance", SlotKind.STORAGE, "pre-exposed mean radiance", format=o.hdr_format),
            Slot(
                "accumulation",
                SlotKind.STORAGE,
                "sum of every sample's radiance (rgb) and coverage (a)",
                format=ACCUMULATION_FORMAT,
                lifetime=Lifetime.HISTORY,
            ),
            Slot(
                "stats",
                SlotKind.BUFFER,
                "ray segments traced this frame",
                wgsl_type="array<atomic<u32>>",
                buffer_size=lambda s: 16,
            ),
        )
        self.internals = (
            Slot(
                "params",
                SlotKind.BUFFER,
                "PathTraceParams of the frame",
                wgsl_type="PathTraceParams",
                access="read",
                buffer_size=lambda s: PATH_TRACE.size,
            ),
            Slot(
                "env_cdf",
                SlotKind.BUFFER,
                "environment sampling grid: conditional and marginal CDFs, cell probabilities",
                wgsl_type="array<f32>",
                buffer_size=lambda s: 4 * (3 * ENV_CELLS + CONSTANTS["ENV_SAMPLING_HEIGHT"]),
            ),
        )
        self._state: int | None = None
        self.accumulated = 0  # samples per pixel in the accumulation

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        sources = [*SHADING_LIBRARY, "cubemap.wgsl", "background_radiance.wgsl", "path_trace.wgsl"]
        label = f"path tracer ({o.brdf})"
        self.env_kernel = ComputeKernel(
            shared, self, f"{label} environment", sources, "cs_env_distribution", o.constants
        )
        self.kernel = ComputeKernel(shared, self, label, sources, "cs_path_trace", o.constants)

    def _scene_state(self, ctx: FrameContext) -> int:
        """What the accumulated image depends on: a change starts it over."""
        g = ctx.require_scene()
        view = ctx.view
        return hash(
            (
                id(g),
                g.version,
                g.instances["model"].tobytes(),
                g.pose_generation,  # skins and morph targets
                g.lights_array.tobytes(),
                id(g.environment),
                g.environment_uniforms.tobytes(),
                view.world.tobytes(),
                view.proj.tobytes(),
                view.width,
                view.height,
            )
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        g = ctx.require_scene()
        state = self._scene_state(ctx)
        reset = ctx.restart or state != self._state or self.accumulated == 0
        if reset:
            self.accumulated = 0
        self._state = state
        samples = max(1, ctx.path_samples)
        p = PATH_TRACE.zeros()
        p["sample_offset"] = self.accumulated
        p["samples"] = samples
        p["max_bounces"] = self.options.max_bounces
        p["emissive_count"] = g.emissive_count
        p["emissive_total"] = g.emissive_total
        p["seed"] = self.options.seed
        p["reset"] = int(reset)
        queue = ctx.device.queue
        queue.write_buffer(res.buffer("params"), 0, p.tobytes())
        queue.write_buffer(res.buffer("stats"), 0, np.zeros(4, np.uint32).tobytes())
        self.accumulated += samples
        cp = ctx.compute_pass()
        self.env_kernel.dispatch(cp, ctx, res, 1)
        w, h = ctx.extent.width, ctx.extent.height
        self.kernel.dispatch(cp, ctx, res, (w + 7) // 8, (h + 7) // 8)
        cp.end()


def read_stats(device: Any, buffer: Any) -> int:
    """Ray segments the last frame traced."""
    return int(np.frombuffer(device.queue.read_buffer(buffer, 0, 16), np.uint32)[0])
