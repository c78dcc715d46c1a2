"""``froxel bench --rt``: the ray-tracing numbers of docs/raytracing.md, GPU timestamps.

On a scene of about ``triangles`` triangles (distinct tessellated spheres over a ground plane,
so every sphere has its own bottom-level BVH) under the sky's sun: the bottom-level BVH build,
its refit, the top-level build, one sun shadow ray per pixel (deferred lighting with and
without ``--shadows rt``), the path tracer (ray segments per second) and the denoiser; and the
hybrid frame (clustered + rt shadows + rt AO at 1 spp + denoise) on builtin:lights with 1,024
lights. Medians over ``frames`` frames after a warm-up."""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable
from typing import Any

import numpy as np

from froxel.render import Renderer, read_path_stats
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import look_at
from froxel.scene.geometry import plane, uv_sphere
from froxel.scene.transforms import translation
from froxel.scene.types import Camera, CameraView, Material, Mesh, Node, Scene

DENOISE_PASSES = ("_temporal", "_atrous")


def triangle_scene(triangles: int) -> tuple[Scene, CameraView]:
    """Distinct spheres of 64 x 32 quads (4,032 triangles each) on a grid, over a plane."""
    per_sphere = uv_sphere(0.45, 64, 32)
    count = max(1, triangles // per_sphere.triangle_count)
    side = math.ceil(math.sqrt(count))
    scene = Scene(name=f"{count} spheres")
    scene.materials.append(Material(base_color_factor=(0.8, 0.8, 0.8, 1.0), metallic_factor=0.0))
    for i in range(count):
        prim = uv_sphere(0.45, 64, 32)
        prim.material = 0
        scene.meshes.append(Mesh([prim]))
        x, z = i % side - side / 2, i // side - side / 2
        scene.add_node(Node(matrix=translation((x, 0.45, z)), mesh=len(scene.meshes) - 1))
    ground = plane(2.0 * side + 4, 2.0 * side + 4)
    ground.material = 0
    scene.meshes.append(Mesh([ground]))
    scene.add_node(Node(mesh=len(scene.meshes) - 1))
    eye = np.array([0.0, side * 0.45, side * 0.75])
    camera = CameraView(Camera(yfov=math.radians(50), znear=0.1), look_at(eye, np.zeros(3)))
    return scene, camera


def _median(values: list[float]) -> float:
    return float(statistics.median(values)) if values else math.nan


def _timed(renderer: Renderer, frames: int, draw: Callable[[], Any]) -> dict[str, float]:
    """Median GPU ms per pass over ``frames`` synchronous frames (after two warm-up ones)."""
    for _ in range(2):
        draw()
    per_pass: dict[str, list[float]] = {}
    for _ in range(frames):
        drawn = draw()
        for k, v in drawn.gpu_times_ms.items():
            per_pass.setdefault(k, []).append(v)
    return {k: _median(v) for k, v in per_pass.items()}


def run_rt_bench(
    size: tuple[int, int], frames: int = 20, triangles: int = 1_000_000
) -> dict[str, float]:
    scene, camera = triangle_scene(triangles)
    out: dict[str, float] = {"triangles": float(sum(
        p.triangle_count for m in scene.meshes for p in m.primitives
    ))}  # fmt: skip
    r = Renderer(size=size, technique="deferred", shadows="rt", env="sky")
    if r.timer is None:
        raise RuntimeError("froxel bench --rt needs GPU timestamps (timestamp-query)")
    gscene = r.gpu_scene(scene)

    def build() -> Any:
        gscene.bvh.invalidate()
        return r.draw(scene, camera=camera)

    t = _timed(r, frames, build)
    out["bvh_build_ms"] = t.get("bvh_build", math.nan)
    out["tlas_build_ms"] = t.get("tlas_build", math.nan)

    def refit() -> Any:
        gscene.bvh.mark_moved_vertices()
        return r.draw(scene, camera=camera)

    out["bvh_refit_ms"] = _timed(r, frames, refit).get("bvh_refit", math.nan)
    shadowed = _timed(r, frames, lambda: r.draw(scene, camera=camera))
    r.shadows = "off"
    lit = _timed(r, frames, lambda: r.draw(scene, camera=camera))
    out["sun_shadow_rays_ms"] = shadowed["deferred_lighting"] - lit["deferred_lighting"]
    pixels = size[0] * size[1]
    out["shadow_rays_per_s"] = pixels / (out["sun_shadow_rays_ms"] * 1e-3)
    r.technique = "pathtrace"
    segments: list[int] = []

    def trace() -> Any:
        drawn = r.draw(scene, camera=camera, samples=1)
        segments.append(read_path_stats(r.gpu.device, drawn.texture("path_stats")))
        return drawn

    pt = _timed(r, frames, trace)
    out["path_trace_ms"] = pt["path_trace"]
    out["path_segments_per_s"] = _median([float(s) for s in segments]) / (pt["path_trace"] * 1e-3)
    # The hybrid frame at 1,024 lights.
    lights = load_builtin("lights", lights=1024)
    h = Renderer(size=size, technique="clustered", shadows="rt", ao="rt", env="sky")
    hybrid = _timed(h, frames, lambda: h.draw(lights))
    out["hybrid_frame_ms"] = sum(hybrid.values())
    out["hybrid_rt_effects_ms"] = hybrid.get("rt_effects", math.nan)
    out["denoise_ms"] = sum(v for k, v in hybrid.items() if k.endswith(DENOISE_PASSES))
    out["hybrid_bvh_ms"] = hybrid.get("tlas_build", 0.0)
    return out


def format_rt(results: dict[str, float], size: tuple[int, int]) -> str:
    lines = [f"ray tracing at {size[0]}x{size[1]}, median GPU ms:"]
    for key, value in results.items():
        text = f"{value:,.0f}" if value >= 1e4 else f"{value:.3f}"
        lines.append(f"  {key:<24}{text}")
    return "\n".join(lines)
