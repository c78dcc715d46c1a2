"""A job expanded into numbered frames, and the views each camera entry generates.

Frame order: scene (slowest), light setup, environment, time, camera (fastest); frame indices
are dense from 0. Random views are drawn from ``numpy.random.default_rng([seed, scene,
camera entry])``, so a view depends on nothing but the seed and its place in the job, and every
environment, light setup and time of a scene sees the same views.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from froxel.batch.job import (
    AutoCamera,
    CameraSpec,
    GltfCameras,
    Job,
    Lens,
    LookAtCamera,
    OrbitCameras,
    PoseCamera,
    RandomCameras,
    SceneSpec,
)
from froxel.errors import AssetError
from froxel.scene.camera import OPENCV_FROM_OPENGL, IntrinsicsCamera, frame_scene, look_at
from froxel.scene.semantics import label_nodes
from froxel.scene.types import Camera, CameraView, Scene


@dataclass(frozen=True)
class FrameSpec:
    """One frame: indices into the plan's scenes, the scene's views, and the job's
    environments, light setups and times."""

    index: int
    scene: int
    view: int
    environment: int
    lights: int
    time: int


@dataclass(frozen=True)
class PlannedView:
    view: CameraView
    entry: int  # which camera entry of the job made it
    kind: str


@dataclass
class Plan:
    job: Job
    views: list[list[PlannedView]]  # per scene
    offsets: list[int]  # first frame of each scene, and the total at the end

    @property
    def total(self) -> int:
        return self.offsets[-1]

    def frame(self, index: int) -> FrameSpec:
        if not 0 <= index < self.total:
            raise IndexError(f"frame {index} is not in 0..{self.total - 1}")
        s = bisect.bisect_right(self.offsets, index) - 1
        r = index - self.offsets[s]
        job = self.job
        r, view = divmod(r, len(self.views[s]))
        r, time = divmod(r, len(job.times))
        lights, env = divmod(r, len(job.environments))
        return FrameSpec(index, s, view, env, lights, time)

    def previous_view(self, spec: FrameSpec) -> CameraView:
        """The view a frame's velocity is measured from: the one before it in its camera entry
        (an orbit's previous azimuth, say), or the frame's own for an entry's first view."""
        views = self.views[spec.scene]
        k = spec.view
        if k > 0 and views[k - 1].entry == views[k].entry:
            k -= 1
        return views[k].view

    def folder(self, index: int) -> Path:
        width = max(6, len(str(self.total - 1)))
        return self.job.output / "frames" / f"{index:0{width}d}"

    def describe(self, spec: FrameSpec) -> dict[str, Any]:
        """The frame's place in the job, as written to frame.json."""
        job = self.job
        scene, env = job.scenes[spec.scene], job.environments[spec.environment]
        planned = self.views[spec.scene][spec.view]
        return {
            "index": spec.index,
            "scene": {"index": spec.scene, "name": scene.name, "source": scene.source},
            "camera": {"index": spec.view, "entry": planned.entry, "type": planned.kind},
            "environment": {
                "index": spec.environment,
                "spec": env.spec,
                "intensity": env.intensity,
                "rotation_deg": env.rotation_deg,
            },
            "lights": {"index": spec.lights, "name": job.lights[spec.lights].name},
            "time_s": job.times[spec.time],
        }


def load_job_scene(spec: SceneSpec) -> Scene:
    """The scene of a job entry, with its node labels applied."""
    from froxel.app.scenes import load_scene

    scene = load_scene(spec.source, None, spec.allow_paths)
    assert isinstance(scene, Scene)
    if spec.labels:
        try:
            label_nodes(scene, dict(spec.labels))
        except ValueError as exc:
            raise AssetError(f"classes: {exc}", path=spec.source) from None
    return scene


def make_plan(job: Job, scenes: Sequence[Scene] | None = None) -> Plan:
    """Expand ``job`` (loading each scene once, unless given) into its frames."""
    views: list[list[PlannedView]] = []
    offsets = [0]
    per_view = len(job.times) * len(job.environments) * len(job.lights)
    for s, spec in enumerate(job.scenes):
        scene = scenes[s] if scenes is not None else load_job_scene(spec)
        planned = []
        for c, entry in enumerate(job.cameras):
            rng = np.random.default_rng([job.seed, s, c])
            kind = CAMERA_TYPES[type(entry)]
            planned += [PlannedView(v, c, kind) for v in entry_views(entry, scene, job.size, rng)]
        views.append(planned)
        offsets.append(offsets[-1] + len(planned) * per_view)
        if offsets[-1] > 10_000_000:
            raise AssetError("the job has more than 10,000,000 frames", path=job.source)
    return Plan(job, views, offsets)


CAMERA_TYPES: dict[type, str] = {
    GltfCameras: "gltf",
    AutoCamera: "auto",
    PoseCamera: "pose",
    LookAtCamera: "look_at",
    OrbitCameras: "orbit",
    RandomCameras: "random",
}


def _center_radius(scene: Scene) -> tuple[np.ndarray, float]:
    bounds = scene.bounds()
    lo, hi = bounds if bounds is not None else (np.full(3, -1.0), np.full(3, 1.0))
    return (lo + hi) / 2, max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)


def lens_camera(lens: Lens, size: tuple[int, int], radius: float) -> Camera:
    """The camera of a lens; near defaults to half a percent of the scene's radius."""
    near = lens.near if lens.near is not None else radius * 0.005
    if lens.K is None:
        return Camera(yfov=math.radians(lens.yfov_deg), znear=near, zfar=lens.far)
    (fx, skew, cx), (_, fy, cy), _ = lens.K
    w, h = size
    return IntrinsicsCamera(
        fx=fx, fy=fy, cx=cx, cy=cy, skew=skew, width=w, height=h, znear=near, zfar=lens.far
    )


def framing_distance(camera: Camera, size: tuple[int, int], radius: float) -> float:
    """How far a camera must stand to see a sphere of ``radius`` whole (as frame_scene)."""
    w, h = size
    half_y = camera.yfov / 2
    if isinstance(camera, IntrinsicsCamera):
        half_x = math.atan(w / (2.0 * camera.fx))
    else:
        half_x = math.atan(math.tan(half_y) * w / h)
    return radius / math.sin(min(half_x, half_y)) * 1.05


def entry_views(
    entry: CameraSpec, scene: Scene, size: tuple[int, int], rng: np.random.Generator
) -> list[CameraView]:
    """The views one camera entry gives for ``scene``."""
    center, radius = _center_radius(scene)
    if isinstance(entry, GltfCameras):
        views = scene.camera_views()
        if entry.index is None:
            return views
        if entry.index >= len(views):
            raise AssetError(
                f"the scene has {len(views)} camera(s); camera index {entry.index} is not one",
                path=scene.source or scene.name,
            )
        return [views[entry.index]]
    if isinstance(entry, AutoCamera):
        return [frame_scene(scene, size[0] / size[1])]
    if isinstance(entry, PoseCamera):
        camera = lens_camera(entry.lens, size, radius)
        return [CameraView(camera, np.array(entry.world_from_camera) @ OPENCV_FROM_OPENGL)]
    camera = lens_camera(entry.lens, size, radius)
    if isinstance(entry, LookAtCamera):
        world = look_at(np.array(entry.eye), np.array(entry.target), np.array(entry.up))
        return [CameraView(camera, world)]
    target = center if entry.target is None else np.array(entry.target)
    auto = framing_distance(camera, size, radius)
    out = []
    if isinstance(entry, OrbitCameras):
        e = math.radians(entry.elevation_deg)
        distance = auto if entry.distance is None else entry.distance
        for k in range(entry.count):
            a = math.radians(entry.start_deg) + 2.0 * math.pi * k / entry.count
            direction = np.array(
                [math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a)]
            )
            out.append(CameraView(camera, look_at(target + direction * distance, target)))
        return out
    assert isinstance(entry, RandomCameras)
    for _ in range(entry.count):
        direction = rng.normal(size=3)
        direction /= max(float(np.linalg.norm(direction)), 1e-12)
        if entry.hemisphere:
            direction[1] = abs(direction[1])
        lo, hi = entry.distance if entry.distance is not None else (auto, auto)
        distance = float(rng.uniform(lo, hi))
        out.append(CameraView(camera, look_at(target + direction * distance, target)))
    return out
