"""Synthetic data at scale: batch jobs of scenes x cameras x environments x lights x times.

>>> import froxel.batch
>>> job = froxel.batch.load_job("job.yaml")
>>> for f in froxel.batch.frames(job):       # numpy arrays, rendering pipelined
...     f.arrays["color"], f.arrays["depth"], f.camera["K"]
>>> froxel.batch.run_job(job)                # the same into the job's folder, resumable

See docs/data.md for the job format, the folder layout and the camera conventions.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from froxel.batch.job import Job, load_job, parse_job
from froxel.batch.outputs import OUTPUTS
from froxel.batch.pipeline import DrawCall, render_pipelined, render_views
from froxel.batch.plan import FrameSpec, Plan, make_plan
from froxel.batch.run import Summary, run_job
from froxel.render.renderer import Renderer


@dataclass
class BatchFrame:
    """One frame of a job: its place in the job, the named outputs, the camera metadata."""

    spec: FrameSpec
    info: dict[str, Any]
    arrays: dict[str, np.ndarray]
    camera: dict[str, Any]


def frames(
    job: Job | str | Path,
    *,
    indices: Sequence[int] | None = None,
    renderer: Renderer | None = None,
) -> Iterator[BatchFrame]:
    """The frames of ``job`` (all, or ``indices``) as numpy arrays, without writing files;
    GPU work and readback are pipelined."""
    from froxel.batch.worker import FrameRenderer, camera_record

    loaded = job if isinstance(job, Job) else load_job(job)
    plan = make_plan(loaded)
    worker = FrameRenderer(plan, renderer)
    wanted = range(plan.total) if indices is None else indices
    for spec, frame in worker.frames(plan.frame(i) for i in wanted):
        yield BatchFrame(
            spec, plan.describe(spec), worker.arrays(frame), camera_record(plan, spec, frame)
        )


__all__ = [
    "OUTPUTS",
    "BatchFrame",
    "DrawCall",
    "FrameSpec",
    "Job",
    "Plan",
    "Summary",
    "frames",
    "load_job",
    "make_plan",
    "parse_job",
    "render_pipelined",
    "render_views",
    "run_job",
]
