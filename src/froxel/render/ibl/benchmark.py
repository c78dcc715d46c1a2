"""GPU time of the IBL precomputation (``froxel bench --ibl``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from froxel.gpu.context import GpuContext, get_context
from froxel.gpu.timers import GpuTimer
from froxel.render.ibl.precompute import IblPrecompute, IblSettings, synthetic_equirect
from froxel.render.passes import dfg_lut
from froxel.render.shared import DFG_LUT_SIZE, shared_resources
from froxel.scene.environment import Environment

STAGES = ("equirect_to_cube", "cube_mips", "irradiance", "prefilter")


def benchmark_precompute(
    equirect: np.ndarray | str | Path | None = None,
    *,
    cube_size: int = 512,
    irradiance_size: int = 64,
    prefilter_samples: int = 128,
    repeats: int = 5,
    gpu: GpuContext | None = None,
) -> dict[str, float]:
    """Median GPU milliseconds per precomputation stage (GPU timestamps) of an equirect map
    (default: a synthetic 2048x1024 one with a small bright sun) to a ``cube_size`` prefiltered
    cube with all its mips and an ``irradiance_size`` irradiance cube; plus "total" and the
    split-sum LUT ("dfg_lut"). Stages: equirect_to_cube, cube_mips, irradiance, prefilter
    (the per-level nodes of a stage summed)."""
    ctx = gpu or get_context()
    if not ctx.has_timestamps:
        raise RuntimeError(f"{ctx.name} has no timestamp queries; cannot time the GPU")
    shared = shared_resources(ctx)
    if equirect is None:
        environment = Environment.from_image(synthetic_equirect(1024), name="synthetic 2k")
    elif isinstance(equirect, np.ndarray):
        environment = Environment.from_image(equirect, name="benchmark")
    else:
        environment = Environment.from_file(equirect)
    settings = IblSettings(
        cube_size=cube_size, irradiance_size=irradiance_size, prefilter_samples=prefilter_samples
    )
    precompute = IblPrecompute(shared)
    timer = GpuTimer(ctx.device)
    runs: list[dict[str, float]] = []
    for _ in range(repeats + 1):  # the first run warms pipelines and caches up
        job = precompute.job(environment, settings)
        timer.begin_frame()
        precompute.run(job, timer)
        per_node = timer.read()
        job.graph.release()
        times = {s: sum(v for k, v in per_node.items() if k.split("/")[0] == s) for s in STAGES}
        times["total"] = sum(times.values())
        timer.begin_frame()
        dfg_lut.compute_dfg_lut(shared, DFG_LUT_SIZE, timer=timer)
        times["dfg_lut"] = timer.read().get("dfg_lut", 0.0)
        runs.append(times)
    return {k: float(np.median([r[k] for r in runs[1:]])) for k in runs[0]}


SKY_LUTS = ("sky_transmittance", "sky_multiple_scattering", "sky_view", "sky_aerial")


def benchmark_sky(
    *, repeats: int = 9, settings: IblSettings | None = None, gpu: GpuContext | None = None
) -> dict[str, float]:
    """Median GPU milliseconds of rebuilding a sky whose sun moved: each of its LUT passes,
    their sum ("luts"), the cube and its filtering ("maps": cube, mips, irradiance,
    prefilter) and "total"; at the default IblSettings (what the viewer's slider does)."""
    from froxel.scene.environment import Sky

    ctx = gpu or get_context()
    if not ctx.has_timestamps:
        raise RuntimeError(f"{ctx.name} has no timestamp queries; cannot time the GPU")
    shared = shared_resources(ctx)
    precompute = IblPrecompute(shared)
    timer = GpuTimer(ctx.device)
    runs: list[dict[str, float]] = []
    for k in range(repeats + 1):  # the first run warms pipelines up
        environment = Environment.sky(Sky.at_time(8.0 + 0.5 * k))
        job = precompute.job(environment, settings or IblSettings())
        timer.begin_frame()
        precompute.run(job, timer)
        per_node = timer.read()
        job.graph.release()
        times = {name: per_node.get(name, 0.0) for name in SKY_LUTS}
        times["luts"] = sum(times.values())
        times["maps"] = sum(per_node.values()) - times["luts"]
        times["total"] = times["luts"] + times["maps"]
        runs.append(times)
    return {k: float(np.median([r[k] for r in runs[1:]])) for k in runs[0]}
