"""``froxel bench``: every technique x light count in one process, timed per pass on the GPU;
``froxel bench --shadow-cases``: the shadow maps' cases of docs/shadows.md.

GPU times come from timestamp queries around each render-graph pass (median and p95 over the
measured frames, after a warm-up); where the adapter has no timestamps, whole frames are timed
on the CPU instead and the report says so. CPU time is the encoding and submission of a frame.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from tqdm import tqdm

from froxel.render import TECHNIQUES, DrawnFrame, Renderer, ShadowSettings
from froxel.scene.builtin import lights as lights_hall
from froxel.scene.builtin import load_builtin
from froxel.scene.types import Scene

# Passes that build surfaces (or shadow maps) rather than light them; everything else but
# post-processing counts as lighting + culling. In forward techniques the forward pass does
# both (raster and lighting) and is counted as lighting.
GEOMETRY_PASSES = frozenset({"gbuffer", "depth_prepass", "shadow_maps"})
POST_PASSES = frozenset({"tonemap", "surface_aov", "shadow_aov", "background"})
GBUFFER_PASSES = frozenset({"gbuffer"})
BATCH = 8  # frames in flight between waits (the timer's ring must hold them)


@dataclass
class Stat:
    median: float
    p95: float

    @classmethod
    def of(cls, values: Sequence[float]) -> Stat:
        if not values:
            return cls(math.nan, math.nan)
        return cls(float(statistics.median(values)), float(np.percentile(values, 95)))


@dataclass
class BenchResult:
    technique: str
    lights: int
    frames: int
    gpu_total_ms: Stat
    lighting_culling_ms: Stat
    cpu_encode_ms: Stat
    passes_ms: dict[str, Stat]
    gbuffer_bytes: int
    transient_bytes: int
    cull_stats: dict[str, int] = field(default_factory=dict)


def _lighting_culling(times: dict[str, float]) -> float:
    return sum(v for k, v in times.items() if k not in GEOMETRY_PASSES | POST_PASSES)


def bench_scene(scene_spec: str, lights: int) -> Scene:
    """The scene of one benchmark row: builtin:NAME with ``lights`` lights."""
    if not scene_spec.startswith("builtin:"):
        from froxel.scene.builtin import animate_lights, scatter_lights
        from froxel.scene.gltf import load_gltf

        scene = load_gltf(scene_spec)
        animate_lights(scene, scatter_lights(scene, lights))
        return scene
    return load_builtin(scene_spec.split(":", 1)[1], lights=lights)


def run_bench(
    scene_spec: str = "builtin:lights",
    techniques: Sequence[str] = tuple(TECHNIQUES),
    light_counts: Sequence[int] = (1, 64, 1024),
    size: tuple[int, int] = (1920, 1080),
    frames: int = 60,
    warmup: int = 10,
    animate: bool = False,
    progress: bool = True,
    max_seconds: float = 30.0,
    shadows: str = "off",
) -> tuple[list[BenchResult], dict[str, Any]]:
    """``max_seconds`` bounds each combination's measured frames (at least 3 are kept), so a
    brute-force technique at 65,536 lights does not take the whole run."""
    unknown = [t for t in techniques if t not in TECHNIQUES]
    if unknown:
        raise ValueError(f"unknown technique(s) {', '.join(unknown)}; have {', '.join(TECHNIQUES)}")
    renderer = Renderer(size=size, tonemap="aces", shadows=shadows)
    results: list[BenchResult] = []
    bar = tqdm(
        total=len(light_counts) * len(techniques) * (frames + warmup),
        unit="frame",
        disable=not progress,
        desc="bench",
    )
    for n in light_counts:
        scene = bench_scene(scene_spec, n)
        for technique in techniques:
            renderer.technique = technique
            results.append(measure(renderer, scene, n, frames, warmup, animate, max_seconds, bar))
    bar.close()
    meta = _meta(renderer, size, frames, warmup, max_seconds)
    meta.update(scene=scene_spec, animate=animate, shadows=shadows)
    return results, meta


def _meta(
    renderer: Renderer, size: tuple[int, int], frames: int, warmup: int, max_seconds: float
) -> dict[str, Any]:
    return {
        "adapter": renderer.gpu.describe()["adapter"],
        "backend": renderer.gpu.describe()["backend"],
        "size": list(size),
        "frames": frames,
        "warmup": warmup,
        "max_seconds": max_seconds,
        "timing": "gpu timestamps"
        if renderer.timer is not None
        else "CPU wall clock per frame (adapter has no timestamp queries)",
    }


def measure(
    renderer: Renderer,
    scene: Scene,
    lights: int,
    frames: int,
    warmup: int,
    animate: bool,
    max_seconds: float,
    bar: Any,
) -> BenchResult:
    """Time ``frames`` frames of ``scene`` with the renderer's settings (after ``warmup``)."""
    has_timestamps = renderer.timer is not None
    # Resolved once: finding the camera walks every node (tens of thousands of light nodes
    # here), CPU work that would otherwise starve the GPU between frames.
    camera = renderer.camera_for(scene, None)
    gpu_totals: list[float] = []
    lc: list[float] = []
    cpu: list[float] = []
    per_pass: dict[str, list[float]] = {}
    started = time.perf_counter()
    done = 0
    # Warm-up frames wait for the GPU one by one (they also grow the light lists). Measured
    # frames go in batches that keep the GPU busy so its clocks stay up: an idle gap after
    # every frame lets the driver fall back to idle clocks.
    drawn = None
    for i in range(warmup):
        if i >= 1 and time.perf_counter() - started > max_seconds / 4:
            break  # warm-up cut short: a slow combination
        drawn = renderer.draw(
            scene, camera=camera, time_s=i / 60.0, update_lights=animate or i == 0
        )
        done += 1
        bar.update()
    while len(gpu_totals) < frames:
        if len(gpu_totals) >= 3 and time.perf_counter() - started > max_seconds:
            break
        batch: list[DrawnFrame] = []
        for _ in range(min(BATCH, frames - len(gpu_totals) - len(batch))):
            t = (warmup + len(gpu_totals) + len(batch)) / 60.0
            if animate and scene.animate is not None:
                scene.animate(t)
            batch.append(
                renderer.draw(
                    scene, camera=camera, time_s=t, update_lights=animate, sync=not has_timestamps
                )
            )
        for drawn in batch:
            renderer.collect(drawn)
            if drawn.cull_stats.get("overflow"):  # moving lights outgrew the lists
                renderer.light_list_capacity = 1 << drawn.cull_stats["total"].bit_length()
            times = drawn.gpu_times_ms if has_timestamps else {"frame": drawn.cpu_time_ms}
            gpu_totals.append(sum(times.values()))
            lc.append(_lighting_culling(times))
            cpu.append(drawn.cpu_time_ms)
            for k, v in times.items():
                per_pass.setdefault(k, []).append(v)
        done += len(batch)
        bar.update(len(batch))
    bar.update(warmup + frames - done)
    assert drawn is not None
    gbuffer = sum(drawn.compiled.bytes_written_by(p) for p in GBUFFER_PASSES)
    # A pass without GPU work in a frame (shadow maps all cached) took 0 ms there.
    count = len(gpu_totals)
    return BenchResult(
        technique=renderer.technique,
        lights=lights,
        frames=count,
        gpu_total_ms=Stat.of(gpu_totals),
        lighting_culling_ms=Stat.of(lc),
        cpu_encode_ms=Stat.of(cpu),
        passes_ms={k: Stat.of(v + [0.0] * (count - len(v))) for k, v in per_pass.items()},
        gbuffer_bytes=gbuffer,
        transient_bytes=drawn.compiled.allocated_bytes,
        cull_stats=drawn.cull_stats,
    )


@dataclass
class ShadowCase:
    """One row of the shadow benchmark: a scene, and the shadow settings it is drawn with."""

    name: str
    scene: Any  # () -> Scene
    lights: int
    technique: str = "clustered"
    shadows: str = "maps"
    settings: ShadowSettings = field(default_factory=ShadowSettings)


def _hall(n: int, spot_fraction: float, moon_casts: bool) -> Scene:
    scene = lights_hall(n, spot_fraction=spot_fraction)
    for light in scene.lights:
        if light.name == "moon":
            light.casts_shadows = moon_casts
    return scene


def shadow_cases() -> list[ShadowCase]:
    """docs/shadows.md "Cost": the sun's cascades and 64 point lights, each with caching off
    (every map drawn every frame) and on (nothing moves), and the builtin:lights frame at 1,024
    lights with and without shadows."""
    cases = []
    for cache in (False, True):
        on = "on" if cache else "off"
        cases.append(
            ShadowCase(
                f"sun, 4 cascades of 2048^2, cache {on}",
                lambda: _hall(0, 0.25, True),
                0,
                settings=ShadowSettings(cascades=4, cascade_resolution=2048, cache=cache),
            )
        )
        cases.append(
            ShadowCase(
                f"64 point lights in the atlas, cache {on}",
                lambda: _hall(64, 0.0, False),
                64,
                settings=ShadowSettings(budget=64, cache=cache),
            )
        )
    for shadows in ("maps", "off"):
        cases.append(
            ShadowCase(
                f"builtin:lights 1024 lights, shadows {shadows}",
                lambda: _hall(1024, 0.25, True),
                1024,
                shadows=shadows,
            )
        )
    return cases


@dataclass
class ShadowBenchResult:
    case: str
    result: BenchResult
    shadow_maps_ms: Stat
    tiles_drawn: int  # shadow tiles drawn in the last frame (0: all cached)
    shadowed_lights: int
    shadow_bytes: int


def run_shadow_bench(
    size: tuple[int, int] = (1920, 1080),
    frames: int = 60,
    warmup: int = 10,
    max_seconds: float = 30.0,
    progress: bool = True,
    cases: Sequence[ShadowCase] | None = None,
) -> tuple[list[ShadowBenchResult], dict[str, Any]]:
    cases = list(shadow_cases() if cases is None else cases)
    bar = tqdm(total=len(cases) * (frames + warmup), unit="frame", disable=not progress)
    out = []
    renderer = None
    for case in cases:
        renderer = Renderer(
            size=size,
            technique=case.technique,
            env=None,
            shadows=case.shadows,
            shadow_settings=case.settings,
        )
        scene = case.scene()
        result = measure(renderer, scene, case.lights, frames, warmup, False, max_seconds, bar)
        plan = renderer.shadow_plan
        maps = renderer.shadow_maps
        gscene = renderer.gpu_scene(scene)
        out.append(
            ShadowBenchResult(
                case.name,
                result,
                result.passes_ms.get("shadow_maps", Stat(0.0, 0.0)),
                sum(len(layer.tiles) for layer in gscene.shadow_layers),
                0 if plan is None else len(plan.shadowed),
                0 if maps is None or case.shadows == "off" else maps.nbytes,
            )
        )
    bar.close()
    assert renderer is not None
    return out, _meta(renderer, size, frames, warmup, max_seconds)


def format_shadow_table(results: list[ShadowBenchResult], meta: dict[str, Any]) -> str:
    w, h = meta["size"]
    lines = [
        f"froxel bench --shadow-cases at {w}x{h} on {meta['adapter']} ({meta['backend']}), "
        f"up to {meta['frames']} frames after {meta['warmup']} warm-up; {meta['timing']}",
        f"{'case':<44}{'shadow ms':>10}{'p95':>8}{'GPU ms':>9}{'tiles':>7}{'lights':>7}"
        f"{'maps MB':>9}",
    ]
    for r in results:
        lines.append(
            f"{r.case:<44}{r.shadow_maps_ms.median:>10.3f}{r.shadow_maps_ms.p95:>8.3f}"
            f"{r.result.gpu_total_ms.median:>9.3f}{r.tiles_drawn:>7}{r.shadowed_lights:>7}"
            f"{r.shadow_bytes / 2**20:>9.1f}"
        )
    return "\n".join(lines)


def ratios(results: list[BenchResult], baseline: str = "deferred") -> dict[str, dict[str, float]]:
    """Lighting+culling speed-up of each technique over ``baseline``, per light count."""
    out: dict[str, dict[str, float]] = {}
    for n in sorted({r.lights for r in results}):
        base = next((r for r in results if r.lights == n and r.technique == baseline), None)
        if base is None:
            continue
        out[str(n)] = {
            r.technique: base.lighting_culling_ms.median / r.lighting_culling_ms.median
            for r in results
            if r.lights == n and r.lighting_culling_ms.median > 0
        }
    return out


def format_table(results: list[BenchResult], meta: dict[str, Any]) -> str:
    w, h = meta["size"]
    lines = [
        f"froxel bench: {meta['scene']} at {w}x{h} on {meta['adapter']} ({meta['backend']}), "
        f"up to {meta['frames']} frames after {meta['warmup']} warm-up; {meta['timing']}",
        f"{'technique':<18}{'lights':>7}{'frames':>7}{'GPU ms':>10}{'p95':>10}{'light+cull':>11}"
        f"{'CPU ms':>8}{'G-buf MB':>9}  per pass (median ms)",
    ]
    for r in results:
        passes = ", ".join(f"{k} {v.median:.3f}" for k, v in r.passes_ms.items())
        lines.append(
            f"{r.technique:<18}{r.lights:>7}{r.frames:>7}{r.gpu_total_ms.median:>10.3f}"
            f"{r.gpu_total_ms.p95:>10.3f}"
            f"{r.lighting_culling_ms.median:>11.3f}{r.cpu_encode_ms.median:>8.2f}"
            f"{r.gbuffer_bytes / 1e6:>9.1f}  {passes}"
        )
    rat = ratios(results)
    if rat:
        lines.append("lighting+culling speed-up over deferred:")
        for n, row in rat.items():
            lines.append(f"  {n:>6} lights: " + ", ".join(f"{k} {v:.1f}x" for k, v in row.items()))
    return "\n".join(lines)


def to_json(results: list[BenchResult], meta: dict[str, Any]) -> dict[str, Any]:
    return {"meta": meta, "results": [asdict(r) for r in results], "ratios": ratios(results)}
