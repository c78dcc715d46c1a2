"""The worker side of a batch job: render a list of frame indices of a plan and write them.

Every scale-out mode runs this: in-process, one process per GPU adapter, or a Ray actor. A
frame's files are written atomically, then its ``frame.json`` last: a frame is complete when
that file and every file it lists exist, so a killed job never leaves a frame that looks done.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import groupby
from pathlib import Path
from typing import Any

import numpy as np

from froxel.batch.job import LightSetup
from froxel.batch.outputs import OUTPUTS, file_name, needs
from froxel.batch.pipeline import DrawCall, render_pipelined
from froxel.batch.plan import FrameSpec, Plan, load_job_scene
from froxel.errors import FroxelError, GpuError
from froxel.io import write_json
from froxel.render.renderer import Frame, Renderer
from froxel.scene.builtin import directional_light_matrix
from froxel.scene.camera import camera_metadata, look_at
from froxel.scene.environment import Environment
from froxel.scene.transforms import translation
from froxel.scene.types import Light, LightType, Node, Scene

FRAME_FILE = "frame.json"
CAMERA_FILE = "camera.json"
WRITE_THREADS = 2  # PNG/EXR encoding releases the GIL: files are written while the GPU renders
MAX_PENDING_WRITES = 4


@dataclass
class Result:
    """What happened to one frame: ``error`` is None when it was written (or returned)."""

    index: int
    error: str | None = None
    arrays: dict[str, np.ndarray] | None = None  # when the worker returns arrays instead
    camera: dict[str, Any] | None = None  # with the arrays: the camera metadata


@contextmanager
def light_setup(scene: Scene, setup: LightSetup) -> Iterator[None]:
    """The scene with a job's light setup while a frame is drawn: its own lights switched off
    if asked, the added lights as extra root nodes; everything is put back afterwards (the
    renderer reads lights at draw time, so the scene may change as soon as draw returns)."""
    switched = [n for n in scene.nodes if n.light is not None] if not setup.scene_lights else []
    saved = [n.light for n in switched]
    counts = len(scene.nodes), len(scene.roots), len(scene.lights)
    for node in switched:
        node.light = None
    for k, added in enumerate(setup.add):
        kind = LightType(added.type)
        direction = np.array(added.direction, float)
        position = np.array(added.position, float)
        if kind == LightType.DIRECTIONAL:
            matrix = directional_light_matrix(-direction)
        elif kind == LightType.POINT:
            matrix = translation(added.position)
        else:
            matrix = look_at(position, position + direction)
        scene.lights.append(
            Light(
                kind,
                added.color,
                added.intensity,
                added.range,
                math.radians(added.inner_cone_deg),
                math.radians(added.outer_cone_deg),
                name=f"{setup.name} {k}",
            )
        )
        scene.add_node(Node(name=f"{setup.name} {k}", matrix=matrix, light=len(scene.lights) - 1))
    try:
        yield
    finally:
        del scene.nodes[counts[0] :], scene.roots[counts[1] :], scene.lights[counts[2] :]
        for node, light in zip(switched, saved, strict=True):
            node.light = light


class FrameRenderer:
    """Renders a plan's frames: one scene loaded at a time, environments parsed once."""

    def __init__(self, plan: Plan, renderer: Renderer | None = None) -> None:
        self.plan = plan
        job = plan.job
        self.renderer = renderer or Renderer(size=job.size, **dict(job.renderer))
        self._scene: tuple[int, Scene] | None = None
        self._envs: dict[int, Environment] = {}

    def scene(self, index: int) -> Scene:
        if self._scene is None or self._scene[0] != index:
            self._scene = None  # free the previous scene before loading the next
            self._scene = (index, load_job_scene(self.plan.job.scenes[index]))
        return self._scene[1]

    @contextmanager
    def prepare(self, spec: FrameSpec) -> Iterator[DrawCall]:
        job, r = self.plan.job, self.renderer
        scene = self.scene(spec.scene)
        env = job.environments[spec.environment]
        if spec.environment not in self._envs:
            self._envs[spec.environment] = Environment.parse(env.spec)
        r.env = self._envs[spec.environment]
        r.env_intensity, r.env_rotation = env.intensity, env.rotation_deg
        setup = job.lights[spec.lights]
        r.default_light = setup.default_light  # type: ignore[assignment]
        time_s = job.times[spec.time]
        if scene.animations:  # the first glTF animation: nodes, skins, morph targets
            scene.set_time(time_s)
        if scene.animate is not None:
            scene.animate(time_s)
        with light_setup(scene, setup):
            view = self.plan.views[spec.scene][spec.view].view
            yield DrawCall(scene, view, time_s, previous=self.plan.previous_view(spec))

    def frames(self, specs: Iterable[FrameSpec]) -> Iterator[tuple[FrameSpec, Frame]]:
        hdr, aovs = needs(self.plan.job.outputs)
        return render_pipelined(self.renderer, specs, self.prepare, hdr=hdr, aovs=aovs)

    def arrays(self, frame: Frame) -> dict[str, np.ndarray]:
        transparent = self.renderer.background.mode == "transparent"
        return {n: OUTPUTS[n].array(frame, transparent) for n in self.plan.job.outputs}


def frame_complete(plan: Plan, index: int) -> bool:
    folder = plan.folder(index)
    try:
        record = json.loads((folder / FRAME_FILE).read_text())
        return all((folder / name).is_file() for name in record["files"].values())
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return False


def _remove_stale_temporaries(folder: Path) -> None:
    """Temporary files of a killed worker (froxel.io names them .NAME.XXXX.tmp.SUFFIX)."""
    if folder.is_dir():
        for p in folder.glob(".*.tmp*"):
            if p.is_file():
                p.unlink(missing_ok=True)


def write_frame(
    plan: Plan, spec: FrameSpec, arrays: dict[str, np.ndarray], camera: dict[str, Any]
) -> None:
    job = plan.job
    folder = plan.folder(spec.index)
    _remove_stale_temporaries(folder)
    files = {}
    for name, array in arrays.items():
        files[name] = file_name(name, job.hdr_format)
        OUTPUTS[name].write(folder / files[name], array)
    files["camera"] = CAMERA_FILE
    write_json(folder / CAMERA_FILE, camera)
    write_json(folder / FRAME_FILE, plan.describe(spec) | {"files": files})


def camera_record(plan: Plan, spec: FrameSpec, frame: Frame) -> dict[str, Any]:
    return camera_metadata(frame.camera, plan.job.size) | {"time_s": plan.job.times[spec.time]}


def render_indices(
    plan: Plan,
    indices: Sequence[int],
    on_result: Callable[[Result], None],
    *,
    write: bool = True,
    renderer: Renderer | None = None,
) -> None:
    """Render ``indices`` (in order) and report each frame. With ``write`` False, results carry
    the arrays instead. A failing scene fails its frames and the others go on; a lost device
    gets a new renderer."""
    worker = FrameRenderer(plan, renderer)
    specs = [plan.frame(i) for i in sorted(indices)]
    with ThreadPoolExecutor(WRITE_THREADS, thread_name_prefix="froxel-write") as pool:
        pending: list[tuple[int, Future[None]]] = []

        def drain(limit: int) -> None:
            while len(pending) > limit:
                index, future = pending.pop(0)
                error = future.exception()
                on_result(Result(index, None if error is None else _describe(error)))

        for _, group in groupby(specs, key=lambda s: s.scene):
            todo = list(group)
            done = 0
            try:
                for spec, frame in worker.frames(todo):
                    done += 1
                    arrays = worker.arrays(frame)
                    camera = camera_record(plan, spec, frame)
                    if not write:
                        on_result(Result(spec.index, None, arrays, camera))
                        continue
                    pending.append(
                        (spec.index, pool.submit(write_frame, plan, spec, arrays, camera))
                    )
                    drain(MAX_PENDING_WRITES)
            except (FroxelError, ValueError, OSError) as exc:
                for spec in todo[done:]:
                    on_result(Result(spec.index, _describe(exc)))
                if isinstance(exc, GpuError):
                    worker = FrameRenderer(plan)
        drain(0)


def _describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"
