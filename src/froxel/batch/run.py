"""Running a job into its output folder: check the folder, plan, skip complete frames, render
the rest here, on one process per GPU adapter, or on Ray; progress bar and summary.

Folder layout (docs/data.md)::

    OUT/job.json                    the job as given (a resumed job must match it)
    OUT/scenes/NAME.json            id tables of each scene (instances, meshes, materials, classes)
    OUT/frames/000123/frame.json    the frame's place in the job and its files (written last)
    OUT/frames/000123/camera.json   camera metadata (K, poses in OpenCV and OpenGL axes)
    OUT/frames/000123/color.png     the outputs the job names (depth.npy, hdr.exr, ...)
    OUT/summary.json                counts, failures and speed of the last run
"""

from __future__ import annotations

import json
import multiprocessing
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from tqdm import tqdm

from froxel.batch.job import Job
from froxel.batch.plan import Plan, load_job_scene, make_plan
from froxel.batch.worker import Result, frame_complete, render_indices
from froxel.errors import AssetError
from froxel.io import write_json
from froxel.scene.semantics import id_metadata

JOB_FILE = "job.json"
SUMMARY_FILE = "summary.json"
JOB_FORMAT = "froxel-batch/1"


@dataclass
class Summary:
    total: int
    skipped: int  # complete before this run
    rendered: int = 0
    failed: dict[int, str] = field(default_factory=dict)
    seconds: float = 0.0
    workers: int = 1
    mode: str = "local"

    @property
    def frames_per_second(self) -> float:
        return self.rendered / self.seconds if self.seconds > 0 else 0.0

    def line(self) -> str:
        text = (
            f"{self.rendered} frame(s) rendered, {self.skipped} already complete, "
            f"{len(self.failed)} failed, of {self.total}, in {self.seconds:.1f} s "
            f"({self.frames_per_second:.2f} frames/s, {self.workers} {self.mode} worker(s))"
        )
        for index, error in list(self.failed.items())[:5]:
            text += f"\n  frame {index}: {error}"
        if len(self.failed) > 5:
            text += f"\n  ... and {len(self.failed) - 5} more (see {SUMMARY_FILE})"
        return text

    def to_json(self) -> dict[str, Any]:
        return asdict(self) | {"frames_per_second": self.frames_per_second}


def prepare_output(job: Job) -> None:
    """Create the output folder, or check that it holds this same job: a folder of another job
    or with other files in it is never written into."""
    out = job.output
    record = {"format": JOB_FORMAT, "job": job.document}
    if out.exists() and not out.is_dir():
        raise AssetError("the output exists and is not a folder", path=out)
    marker = out / JOB_FILE
    if marker.exists():
        try:
            previous = json.loads(marker.read_text())
        except (OSError, ValueError) as exc:
            raise AssetError(f"unreadable {JOB_FILE}: {exc}", path=out) from None
        if previous != json.loads(json.dumps(record)):
            raise AssetError(
                f"this folder holds a different job ({JOB_FILE} differs); resume it with the "
                "same job file or choose another output folder",
                path=out,
            )
        return
    if out.is_dir() and any(out.iterdir()):
        raise AssetError(f"the output folder is not empty and has no {JOB_FILE}", path=out)
    write_json(marker, record)


def plan_job(job: Job) -> Plan:
    """The plan; writes each scene's id tables on the way (the scenes are loaded once here)."""
    scenes = [load_job_scene(s) for s in job.scenes]
    classes = dict(job.classes)
    for spec, scene in zip(job.scenes, scenes, strict=True):
        write_json(job.output / "scenes" / f"{spec.name}.json", id_metadata(scene, classes))
    return make_plan(job, scenes)


Reporter = Callable[[Result], None]


def run_job(
    job: Job,
    *,
    devices: Sequence[int] | None = None,
    ray_address: str | None = None,
    ray_workers: int | None = None,
    progress: bool = True,
) -> Summary:
    """Render every incomplete frame of ``job`` and write the summary. ``devices``: adapter
    indices, one worker process each; ``ray_address``: run on Ray ("local" starts a cluster
    here), with one actor per GPU (or ``ray_workers`` actors on a cluster without GPUs)."""
    prepare_output(job)
    plan = plan_job(job)
    todo = [i for i in range(plan.total) if not frame_complete(plan, i)]
    summary = Summary(total=plan.total, skipped=plan.total - len(todo))
    bar = tqdm(total=len(todo), unit="frame", desc="froxel batch", disable=not progress)

    def report(result: Result) -> None:
        if result.error is None:
            summary.rendered += 1
        else:
            summary.failed[result.index] = result.error
        bar.update()

    started = time.perf_counter()
    if todo and ray_address is not None:
        from froxel.batch.cluster import run_on_ray

        summary.mode = "ray"
        summary.workers = run_on_ray(plan, todo, report, address=ray_address, workers=ray_workers)
    elif todo and devices is not None and len(devices) > 1:
        summary.mode = "process"
        summary.workers = len(devices)
        run_on_devices(plan, todo, report, devices)
    elif todo:
        if devices:
            os.environ["FROXEL_ADAPTER"] = str(devices[0])
        render_indices(plan, todo, report)
    bar.close()
    summary.seconds = time.perf_counter() - started
    write_json(job.output / SUMMARY_FILE, summary.to_json())
    return summary


# --- one process per adapter ------------------------------------------------------------------
def _device_worker(plan: Plan, indices: list[int], adapter: int, queue: Any) -> None:
    os.environ["FROXEL_ADAPTER"] = str(adapter)  # read when this process makes its GPU context
    try:
        render_indices(plan, indices, queue.put)
    finally:
        queue.put(None)


def run_on_devices(plan: Plan, todo: list[int], report: Reporter, devices: Sequence[int]) -> None:
    """One spawned process per entry of ``devices`` (an adapter index each); frame k of
    ``todo`` goes to worker k mod n. A worker that dies fails its remaining frames."""
    ctx = multiprocessing.get_context("spawn")
    queue = ctx.Queue()
    n = len(devices)
    shards = [todo[k::n] for k in range(n)]
    procs = [
        ctx.Process(target=_device_worker, args=(plan, shard, dev, queue), daemon=True)
        for shard, dev in zip(shards, devices, strict=True)
    ]
    for p in procs:
        p.start()
    reported: set[int] = set()
    running = n
    while running:
        try:
            item = queue.get(timeout=1.0)
        except Exception:  # queue.Empty: check for workers that died without a word
            if all(not p.is_alive() for p in procs) and queue.empty():
                break
            continue
        if item is None:
            running -= 1
            continue
        reported.add(item.index)
        report(item)
    for p in procs:
        p.join()
    for shard, p in zip(shards, procs, strict=True):
        for index in shard:
            if index not in reported:
                report(Result(index, f"worker process exited with code {p.exitcode}"))


def adapter_indices(spec: str) -> list[int]:
    """``all`` (every GPU adapter, else every adapter) or a list like ``0,1``."""
    from froxel.gpu.context import usable_adapters

    adapters = usable_adapters()
    if spec == "all":
        gpus = [i for i, a in enumerate(adapters) if a.info.get("adapter_type") != "CPU"]
        return gpus or list(range(len(adapters)))
    try:
        chosen = [int(v) for v in spec.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"--devices takes all or indices like 0,1, not {spec!r}") from None
    bad = [i for i in chosen if not 0 <= i < len(adapters)]
    if bad or not chosen:
        raise ValueError(f"--devices {spec}: there are {len(adapters)} adapter(s) (froxel info)")
    return chosen


def print_summary(summary: Summary) -> None:
    print(summary.line(), file=sys.stderr if summary.failed else sys.stdout)
