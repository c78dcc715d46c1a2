"""``froxel bench``: every technique x light count in one process, timed per pass on the GPU;
``froxel bench --shadow-cases``: the shadow maps' cases of docs/shadows.md.

GPU times come from timestamp queries around each render-graph pass (median and p95 over the
measured frames, after a warm-up); where the adapter has no timestamps, whole frames are timed
on the CPU instead and the report says so. CPU time is the draw() call that prepares, encodes
and submits a frame: wall clock ("CPU ms", which includes waits when the driver throttles the
queue) and the calling thread's own CPU time ("thread"). A row also reports the draw commands
the CPU encoded, the instances GPU culling culled, and the frame split into raster, resolve,
lighting and culling (G-buffer against visibility paths, docs/scale.md).
"""

from __future__ import annotations

import itertools
import math
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from froxel.render import TECHNIQUES, TRANSPARENCY_MODES, DrawnFrame, Renderer, ShadowSettings
from froxel.scene.builtin import lights as lights_hall
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import orthonormalize
from froxel.scene.types import CameraView, LightType, Material, Scene

# Passes that build surfaces (or shadow maps) rather than light them; everything else but
# post-processing and instance culling (SPLIT) counts as lighting + (light) culling. In forward
# techniques the forward pass does both (raster and lighting) and is counted as lighting, as is
# the visibility resolve (material and lighting). Instance culling's raster phases (visibility
# buffer, occlusion depth, the compute rasteriser's depth copy) and the deformation of skins and
# morph targets are geometry too.
GEOMETRY_PASSES = frozenset(
    {"gbuffer", "depth_prepass", "instance_cull.raster", "depth_copy", "deform", "shadow_maps"}
)
POST_PASSES = frozenset(
    {"tonemap", "surface_aov", "shadow_aov", "background", "aerial_perspective"}
)
# The camera pipeline's stages (froxel bench --camera): graph nodes summed into each, with the
# issue's GPU budget at 1920x1080 in ms.
CAMERA_STAGES: dict[str, tuple[tuple[str, ...], float | None]] = {
    "taa": (("camera_velocity", "object_velocity", "taa"), 0.3),
    "bloom": (("bloom_down", "bloom_up", "bloom"), 0.3),
    "exposure": (("exposure_histogram", "exposure"), 0.1),
    "gtao": (("gtao", "gtao_denoise"), 0.5),
    "fxaa": (("fxaa",), None),
    "smaa": (("smaa_edges", "smaa_weights", "smaa_blend"), None),
    "msaa resolve": (("forward_resolve", "depth_prepass_resolve"), None),
    "aerial perspective": (("aerial_perspective",), None),
    "tonemap": (("tonemap",), None),
}
# Renderer settings of each configuration --camera times.
CAMERA_CONFIGS: dict[str, dict[str, Any]] = {
    "taa + bloom + auto exposure + gtao": {
        "aa": "taa", "bloom": 0.04, "exposure": "auto", "ao": "gtao",
    },
    "fxaa": {"aa": "fxaa"},
    "smaa": {"aa": "smaa"},
    "msaa 4x": {"aa": "msaa"},
}  # fmt: skip
# What transparent surfaces add to the opaque frame (render/techniques.py _transparent).
TRANSPARENCY_PASSES = frozenset(
    {
        "transparent_clusters",
        "transparent_light_cull",
        "transmission_copy",
        "transmission_mips",
        "transparent",
        "transparent_composite",
    }
)
GBUFFER_PASSES = frozenset({"gbuffer"})
BATCH = 8  # frames in flight between waits (the timer's ring must hold them)

# The frame split of G-buffer against visibility paths (docs/scale.md): raster (the G-buffer
# or visibility raster, and forward's raster-and-shade), resolve (material evaluation from the
# visibility buffer, with its lighting), lighting (deferred lighting, light lists), culling
# (instance culling and depth pyramids, the shadow views' culling); the rest is
# post-processing.
SPLIT = {
    "raster": GEOMETRY_PASSES | {"forward"},
    "resolve": frozenset({"visibility_resolve"}),
    "culling": frozenset({"instance_cull", "instance_cull.cull1", "instance_cull.cull2",
                          "instance_cull.hiz", "shadow_maps.cull"}),
}  # fmt: skip


def split_times(times: dict[str, float]) -> dict[str, float]:
    """GPU ms of a frame per part of SPLIT, ``lighting`` for the other passes but
    post-processing and transparency (reported apart)."""
    out = dict.fromkeys((*SPLIT, "lighting"), 0.0)
    for name, ms in times.items():
        part = next((k for k, names in SPLIT.items() if name in names), None)
        if part is not None:
            out[part] += ms
        elif name not in POST_PASSES | TRANSPARENCY_PASSES:
            out["lighting"] += ms
    return out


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
    cpu_encode_ms: Stat  # the draw() call, wall clock
    cpu_thread_ms: Stat  # the draw() call's own CPU time (DrawnFrame.cpu_thread_ms)
    passes_ms: dict[str, Stat]
    gbuffer_bytes: int
    transient_bytes: int
    cull_stats: dict[str, int] = field(default_factory=dict)
    split_ms: dict[str, Stat] = field(default_factory=dict)  # split_times, median and p95
    draw_calls: int = 0  # draw commands the CPU encoded per frame
    instance_stats: dict[str, int] = field(default_factory=dict)  # of the last frame
    transparency: str = "sorted"
    transparency_ms: Stat = field(default_factory=lambda: Stat(0.0, 0.0))
    transparency_stats: dict[str, int] = field(default_factory=dict)


def _lighting_culling(times: dict[str, float]) -> float:
    """Light culling and lighting (instance culling and transparency are reported apart)."""
    skip = GEOMETRY_PASSES | POST_PASSES | TRANSPARENCY_PASSES | SPLIT["culling"]
    return sum(v for k, v in times.items() if k not in skip)


def _transparency(times: dict[str, float]) -> float:
    return sum(v for k, v in times.items() if k in TRANSPARENCY_PASSES)


def bench_scene(scene_spec: str, lights: int, objects: int | None = None) -> Scene:
    """The scene of one benchmark row: builtin:NAME with ``lights`` lights (and builtin:city
    with ``objects`` mesh instances)."""
    if not scene_spec.startswith("builtin:"):
        from froxel.scene.builtin import animate_lights, scatter_lights
        from froxel.scene.gltf import load_gltf

        scene = load_gltf(scene_spec)
        animate_lights(scene, scatter_lights(scene, lights))
        return scene
    return load_builtin(scene_spec.split(":", 1)[1], lights=lights, objects=objects)


def _animate(scene: Scene, t: float) -> None:
    """--animate: procedural motion (builtin:lights moves its lights) and the first glTF
    animation, looped (skins and morph targets are then deformed every frame)."""
    if scene.animate is not None:
        scene.animate(t)
    if scene.animations:
        duration = scene.animations[0].duration
        scene.set_time(t % duration if duration > 0 else 0.0)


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
    objects: int | None = None,
    drawing: str = "auto",
    culling: str = "auto",
    raster: str = "hardware",
    memory_budget: int | str | None = None,
    transparency: Sequence[str] = ("sorted",),
    shadows: str = "off",
) -> tuple[list[BenchResult], dict[str, Any]]:
    """``max_seconds`` bounds each combination's measured frames (at least 3 are kept), so a
    brute-force technique at 65,536 lights does not take the whole run. ``objects`` sizes
    builtin:city; ``drawing``, ``culling`` and ``raster`` are the Renderer's settings.
    ``transparency``: the modes to time each technique with (scenes with transparent
    surfaces). With ``progress`` a terminal gets a progress bar; a log (stderr not a terminal)
    gets one line per combination instead of a bar's carriage returns."""
    unknown = [t for t in techniques if t not in TECHNIQUES]
    if unknown:
        raise ValueError(f"unknown technique(s) {', '.join(unknown)}; have {', '.join(TECHNIQUES)}")
    modes = [m for m in transparency if m not in TRANSPARENCY_MODES]
    if modes or not transparency:
        raise ValueError(
            f"transparency modes must be some of {', '.join(TRANSPARENCY_MODES)}, not "
            f"{', '.join(modes) or 'none'}"
        )
    renderer = Renderer(
        size=size,
        tonemap="aces",
        drawing=drawing,
        culling=culling,
        raster=raster,
        memory_budget=memory_budget,
        shadows=shadows,
    )
    results: list[BenchResult] = []
    bar = tqdm(
        total=len(light_counts) * len(techniques) * len(transparency) * (frames + warmup),
        unit="frame",
        disable=None if progress else True,  # None: only on a terminal
        desc="bench",
    )
    log_lines = progress and bar.disable
    for n in light_counts:
        scene = bench_scene(scene_spec, n, objects)
        for technique, mode in itertools.product(techniques, transparency):
            renderer.technique = technique
            renderer.transparency = mode
            result = measure(renderer, scene, n, frames, warmup, animate, max_seconds, bar)
            if log_lines:
                print(
                    f"bench: {technique}, {n} lights: {result.frames} frames, "
                    f"{result.gpu_total_ms.median:.3f} ms",
                    file=sys.stderr,
                    flush=True,
                )
            results.append(result)
    bar.close()
    meta = _meta(renderer, size, frames, warmup, max_seconds)
    meta.update(
        scene=scene_spec,
        objects=objects,
        drawing="indirect" if renderer.indirect else "direct",
        culling=culling,
        raster=renderer.raster_mode,
        animate=animate,
        transparency=list(transparency),
        shadows=shadows,
    )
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
    tr: list[float] = []
    cpu: list[float] = []
    cpu_thread: list[float] = []
    per_pass: dict[str, list[float]] = {}
    split: dict[str, list[float]] = {}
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
            if animate:
                _animate(scene, t)
            batch.append(
                renderer.draw(
                    scene, camera=camera, time_s=t, update_lights=animate, sync=not has_timestamps
                )
            )
        for drawn in batch:
            renderer.collect(drawn)
            needed = drawn.list_overflow
            if needed is not None:  # moving lights outgrew the lists
                renderer.light_list_capacity = 1 << needed.bit_length()
            times = drawn.gpu_times_ms if has_timestamps else {"frame": drawn.cpu_time_ms}
            gpu_totals.append(sum(times.values()))
            lc.append(_lighting_culling(times))
            tr.append(_transparency(times))
            cpu.append(drawn.cpu_time_ms)
            cpu_thread.append(drawn.cpu_thread_ms)
            for k, v in times.items():
                per_pass.setdefault(k, []).append(v)
            for k, v in split_times(times).items():
                split.setdefault(k, []).append(v)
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
        cpu_thread_ms=Stat.of(cpu_thread),
        passes_ms={k: Stat.of(v + [0.0] * (count - len(v))) for k, v in per_pass.items()},
        gbuffer_bytes=gbuffer,
        transient_bytes=drawn.compiled.allocated_bytes,
        cull_stats=drawn.cull_stats,
        split_ms={k: Stat.of(v) for k, v in split.items()},
        draw_calls=drawn.draw_calls,
        instance_stats=drawn.instance_stats,
        transparency=renderer.transparency,
        transparency_ms=Stat.of(tr),
        transparency_stats=drawn.transparency_stats,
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
    bar = tqdm(
        total=len(cases) * (frames + warmup),
        unit="frame",
        disable=None if progress else True,  # None: only on a terminal
    )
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


def camera_stage(name: str, times: dict[str, float]) -> float:
    """GPU ms of one camera-pipeline stage: its nodes, per-level ones ("bloom_down/3")
    included."""
    nodes = CAMERA_STAGES[name][0]
    return sum(v for k, v in times.items() if k.split("/")[0] in nodes)


def run_camera_bench(
    scene_spec: str = "builtin:spheres",
    size: tuple[int, int] = (1920, 1080),
    frames: int = 60,
    warmup: int = 10,
    progress: bool = True,
    sky_repeats: int = 9,
) -> tuple[dict[str, dict[str, Stat]], dict[str, float], dict[str, Any]]:
    """Per-pass GPU time of the camera pipeline (docs/camera.md) on one scene under the sky:
    each configuration of CAMERA_CONFIGS drawn ``frames`` times after ``warmup`` (the view
    orbits slowly, so TAA reprojects), with medians per graph node and per CAMERA_STAGES
    stage; and the sky's rebuild when its sun moves (benchmark_sky)."""
    from froxel.render import benchmark_sky

    scene = bench_scene(scene_spec, 0) if scene_spec == "builtin:lights" else None
    if scene is None:
        from froxel.app.scenes import load_scene

        loaded = load_scene(scene_spec)
        assert isinstance(loaded, Scene)
        scene = loaded
    renderer = Renderer(size=size, env="sky")
    if renderer.timer is None:
        raise RuntimeError(f"{renderer.gpu.name} has no timestamp queries; cannot time the GPU")
    base = renderer.camera_for(scene, None)
    results: dict[str, dict[str, Stat]] = {}
    bar = tqdm(total=len(CAMERA_CONFIGS) * (frames + warmup), unit="frame",
               disable=not progress, desc="bench --camera")  # fmt: skip
    for label, settings in CAMERA_CONFIGS.items():
        renderer = Renderer(size=size, env="sky", **settings)
        per: dict[str, list[float]] = {}
        for i in range(warmup + frames):
            angle = 0.002 * i  # a slow orbit about +Y: every pixel moves a little
            c, s = math.cos(angle), math.sin(angle)
            turn = np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])
            camera = CameraView(base.camera, turn @ base.world)
            drawn = renderer.draw(scene, camera=camera, time_s=i / 60.0)
            bar.update()
            if i < warmup:
                continue
            times = drawn.gpu_times_ms
            for k, v in times.items():
                per.setdefault(k, []).append(v)
            for stage in CAMERA_STAGES:
                per.setdefault(f"[{stage}]", []).append(camera_stage(stage, times))
            per.setdefault("[frame]", []).append(sum(times.values()))
        results[label] = {k: Stat.of(v) for k, v in per.items() if any(v)}
    bar.close()
    sky = benchmark_sky(repeats=sky_repeats)
    meta = {
        "adapter": renderer.gpu.describe()["adapter"],
        "backend": renderer.gpu.describe()["backend"],
        "scene": scene_spec,
        "size": list(size),
        "frames": frames,
        "warmup": warmup,
    }
    return results, sky, meta


def format_camera(
    results: dict[str, dict[str, Stat]], sky: dict[str, float], meta: dict[str, Any]
) -> str:
    w, h = meta["size"]
    lines = [
        f"froxel bench --camera: {meta['scene']} at {w}x{h} on {meta['adapter']} "
        f"({meta['backend']}), {meta['frames']} frames after {meta['warmup']}; GPU timestamps"
    ]
    for label, stats in results.items():
        lines.append(f"{label}:")
        for stage, (_, budget) in CAMERA_STAGES.items():
            stat = stats.get(f"[{stage}]")
            if stat is None:
                continue
            target = f"  (budget {budget:.2f} ms)" if budget is not None else ""
            lines.append(f"  {stage:<20}{stat.median:9.3f} ms  p95 {stat.p95:7.3f}{target}")
        lines.append(f"  {'frame':<20}{stats['[frame]'].median:9.3f} ms")
        passes = ", ".join(f"{k} {v.median:.3f}" for k, v in stats.items() if not k.startswith("["))
        lines.append(f"  per pass: {passes}")
    lines.append(
        "sky rebuild when the sun moves (median ms): "
        + ", ".join(f"{k} {v:.3f}" for k, v in sky.items())
        + "  (LUT budget 0.50 ms)"
    )
    return "\n".join(lines)


def _speedups(
    results: list[BenchResult],
    baseline: str,
    median: Callable[[BenchResult], float],
    with_baseline: bool,
) -> dict[str, dict[str, float]]:
    """Speed-up of each technique over ``baseline`` in ``median``, per light count (with the
    first transparency mode timed)."""
    out: dict[str, dict[str, float]] = {}
    first = results[0].transparency if results else "sorted"
    results = [r for r in results if r.transparency == first]
    for n in sorted({r.lights for r in results}):
        base = next((r for r in results if r.lights == n and r.technique == baseline), None)
        if base is None:
            continue
        out[str(n)] = {
            r.technique: median(base) / median(r)
            for r in results
            if r.lights == n and (with_baseline or r.technique != baseline) and median(r) > 0
        }
    return out


def ratios(results: list[BenchResult], baseline: str = "deferred") -> dict[str, dict[str, float]]:
    """Lighting+culling speed-up of each technique over ``baseline``, per light count."""
    return _speedups(results, baseline, lambda r: r.lighting_culling_ms.median, True)


def frame_ratios(results: list[BenchResult], baseline: str = "clustered") -> dict[str, dict]:
    """Whole-frame GPU speed-up of each technique over ``baseline`` (the G-buffer path), per
    light count: the visibility paths' target is >= 3x."""
    return _speedups(results, baseline, lambda r: r.gpu_total_ms.median, False)


def transparency_costs(results: list[BenchResult]) -> list[str]:
    """Per technique and light count, each transparency mode's GPU ms against the rest of the
    frame (the opaque frame and post-processing)."""
    lines = []
    for r in results:
        t = r.transparency_ms.median
        if t > 0:
            opaque = r.gpu_total_ms.median - t
            lines.append(
                f"  {r.technique:<21}{r.lights:>7} lights  {r.transparency:<7}{t:9.3f} ms "
                f"= {t / opaque:6.2f} x the opaque frame ({opaque:.3f} ms)"
            )
    return lines


def format_table(results: list[BenchResult], meta: dict[str, Any]) -> str:
    w, h = meta["size"]
    objects = f" ({meta['objects']} objects)" if meta.get("objects") else ""
    lines = [
        f"froxel bench: {meta['scene']}{objects} at {w}x{h} on {meta['adapter']} "
        f"({meta['backend']}), up to {meta['frames']} frames after {meta['warmup']} warm-up; "
        f"{meta['timing']}; drawing {meta.get('drawing')}, culling {meta.get('culling')}, "
        f"raster {meta.get('raster')}",
        f"{'technique':<21}{'transp.':<8}{'lights':>7}{'frames':>7}{'GPU ms':>10}{'p95':>10}"
        f"{'light+cull':>11}{'CPU ms':>8}{'thread':>8}{'draws':>6}{'culled':>15}{'G-buf MB':>9}"
        f"  raster / resolve / lighting / culling ms; per pass (median ms)",
    ]
    for r in results:
        passes = ", ".join(f"{k} {v.median:.3f}" for k, v in r.passes_ms.items())
        parts = " / ".join(
            f"{r.split_ms[k].median:.3f}" if k in r.split_ms else "-"
            for k in ("raster", "resolve", "lighting", "culling")
        )
        stats = r.instance_stats
        culled = f"{stats['culled']}/{stats['instances']}" if stats else "-"
        lines.append(
            f"{r.technique:<21}{r.transparency:<8}{r.lights:>7}{r.frames:>7}"
            f"{r.gpu_total_ms.median:>10.3f}"
            f"{r.gpu_total_ms.p95:>10.3f}"
            f"{r.lighting_culling_ms.median:>11.3f}{r.cpu_encode_ms.median:>8.2f}"
            f"{r.cpu_thread_ms.median:>8.2f}{r.draw_calls:>6}{culled:>15}"
            f"{r.gbuffer_bytes / 1e6:>9.1f}  {parts}; {passes}"
        )
    costs = transparency_costs(results)
    if costs:
        lines.append("transparent surfaces (all transparency passes) against the opaque frame:")
        lines += costs
    rat = ratios(results)
    if rat:
        lines.append("lighting+culling speed-up over deferred:")
        for n, row in rat.items():
            lines.append(f"  {n:>6} lights: " + ", ".join(f"{k} {v:.1f}x" for k, v in row.items()))
    frames = frame_ratios(results)
    if any(frames.values()):
        lines.append("whole-frame GPU speed-up over clustered (the G-buffer path):")
        for n, row in frames.items():
            lines.append(f"  {n:>6} lights: " + ", ".join(f"{k} {v:.2f}x" for k, v in row.items()))
    return "\n".join(lines)


def to_json(results: list[BenchResult], meta: dict[str, Any]) -> dict[str, Any]:
    return {
        "meta": meta,
        "results": [asdict(r) for r in results],
        "ratios": ratios(results),
        "frame_ratios": frame_ratios(results),
    }


# --- froxel bench --batch ---------------------------------------------------------------------
PYRENDER_SCRIPT = Path(__file__).resolve().parents[3] / "benchmarks" / "pyrender_bench.py"
PYRENDER_PYTHON = PYRENDER_SCRIPT.parent / ".venv-pyrender" / "bin" / "python"


@dataclass
class BatchRate:
    name: str
    frames: int
    seconds: float

    @property
    def fps(self) -> float:
        return self.frames / self.seconds if self.seconds > 0 else math.nan


def orbit_views(scene: Scene, size: tuple[int, int], count: int) -> list[CameraView]:
    """``count`` views around the scene, as a batch job's orbit entry makes them."""
    from froxel.batch.job import Lens, OrbitCameras
    from froxel.batch.plan import entry_views

    entry = OrbitCameras(count, 20.0, 0.0, None, None, Lens(yfov_deg=40.0))
    return entry_views(entry, scene, size, np.random.default_rng(0))


def export_for_pyrender(scene: Scene, views: list[CameraView], size: tuple[int, int]) -> dict:
    """The scene as arrays pyrender_bench.py rebuilds: every mesh instance's primitives with
    their world poses and material factors, the directional lights and the camera poses."""
    out: dict[str, Any] = {"size": np.array(size), "meshes": 0}
    k = 0
    for inst in scene.mesh_instances():
        mesh = scene.meshes[scene.nodes[inst.node].mesh]  # type: ignore[index]
        for prim in mesh.primitives:
            m = scene.materials[prim.material] if prim.material is not None else Material()
            normals = prim.normals if prim.normals is not None else np.zeros_like(prim.positions)
            out |= {
                f"positions_{k}": prim.positions,
                f"normals_{k}": normals,
                f"indices_{k}": prim.indices,
                f"pose_{k}": inst.world,
                f"color_{k}": np.array(m.base_color_factor),
                f"metallic_{k}": m.metallic_factor,
                f"roughness_{k}": m.roughness_factor,
            }
            k += 1
    out["meshes"] = k
    suns = [(lt, w) for lt, w in scene.light_instances() if lt.type == LightType.DIRECTIONAL]
    out["sun_poses"] = np.array([w for _, w in suns]).reshape(-1, 4, 4)
    out["sun_intensity"] = np.array([lt.intensity for lt, _ in suns])
    out["sun_color"] = np.array([lt.color for lt, _ in suns]).reshape(-1, 3)
    out["camera_poses"] = np.array([orthonormalize(v.world) for v in views])
    out["yfov"], out["znear"] = views[0].camera.yfov, views[0].camera.znear
    return out


def _pyrender_rate(
    scene: Scene, views: list[CameraView], size: tuple[int, int], frames: int, python: Path
) -> tuple[BatchRate | None, str]:
    """pyrender in its own interpreter (its pins clash with froxel's); the reason if not run."""
    import json
    import subprocess
    import tempfile

    if not python.exists() or not PYRENDER_SCRIPT.exists():
        return None, f"pyrender not run: no {python} (make it with benchmarks/pyrender_env.sh)"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scene.npz"
        np.savez(path, **export_for_pyrender(scene, views, size))
        done = subprocess.run(
            [str(python), str(PYRENDER_SCRIPT), str(path), "--frames", str(frames)],
            capture_output=True,
            text=True,
            timeout=3600,
        )
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        return None, f"pyrender failed: {tail}"
    report = json.loads(done.stdout.strip().splitlines()[-1])
    return BatchRate(report["renderer"], report["frames"], report["seconds"]), ""


def run_batch_bench(
    scene_spec: str = "builtin:spheres",
    size: tuple[int, int] = (640, 480),
    frames: int = 100,
    warmup: int = 5,
    views: int = 24,
    pyrender_python: Path | None = None,
) -> tuple[list[BatchRate], dict[str, Any]]:
    """Frames per second of colour + depth with readback: froxel.batch's pipeline, froxel one
    frame at a time, and pyrender on the same scene and camera poses (direct lights only, no
    environment, as pyrender has)."""
    from froxel.app.scenes import load_scene
    from froxel.batch.pipeline import render_views

    scene = load_scene(scene_spec)
    assert isinstance(scene, Scene)
    cameras = orbit_views(scene, size, views)
    # pyrender draws no shadows unless asked: neither does froxel here.
    renderer = Renderer(size=size, env=None, shadows="off")
    sequence = [cameras[i % len(cameras)] for i in range(frames)]
    for frame in render_views(renderer, scene, sequence[:warmup], aovs=["depth"]):
        assert frame.aovs["depth"].shape == (size[1], size[0])
    rates = []
    started = time.perf_counter()
    for _ in render_views(renderer, scene, sequence, aovs=["depth"]):
        pass
    rates.append(
        BatchRate("froxel, pipelined (froxel.batch)", frames, time.perf_counter() - started)
    )
    started = time.perf_counter()
    for camera in sequence:
        renderer.render(scene, camera=camera, aovs=True)
    rates.append(BatchRate("froxel, one frame at a time", frames, time.perf_counter() - started))
    rate, note = _pyrender_rate(scene, cameras, size, frames, pyrender_python or PYRENDER_PYTHON)
    if rate is not None:
        rates.append(rate)
    meta = {
        "adapter": renderer.gpu.describe()["adapter"],
        "backend": renderer.gpu.describe()["backend"],
        "scene": scene_spec,
        "size": list(size),
        "frames": frames,
        "outputs": "colour (8-bit) + depth (float32), read back every frame",
        "note": note,
    }
    return rates, meta


def format_batch(rates: list[BatchRate], meta: dict[str, Any]) -> str:
    w, h = meta["size"]
    lines = [
        f"froxel bench --batch: {meta['scene']} at {w}x{h}, {meta['outputs']}, "
        f"{meta['frames']} frames on {meta['adapter']} ({meta['backend']})"
    ]
    lines += [f"  {r.name:<40}{r.fps:9.2f} frames/s" for r in rates]
    if len(rates) > 2:
        lines.append(f"  froxel pipelined / {rates[2].name}: {rates[0].fps / rates[2].fps:.2f}x")
    if meta["note"]:
        lines.append(f"  ({meta['note']})")
    return "\n".join(lines)
