"""Batch jobs on Ray (the optional extra ``froxel[ray]``): one actor per GPU, frames sharded by
index in chunks, outputs written to the job's (shared) folder or returned as object refs.

Ray does the scheduling and the fault tolerance: an actor whose process dies is restarted
(``max_restarts``) and its chunk runs again (``max_task_retries``); frames are written
atomically, so a chunk that ran halfway before a crash is simply written again.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from froxel.batch.plan import Plan
from froxel.batch.worker import Result, render_indices
from froxel.errors import FroxelError

CHUNK = 8  # frames per Ray task: few enough to spread work, enough to keep the GPU pipelined
MAX_RESTARTS = 3
MAX_TASK_RETRIES = 3


class FrameWorker:
    """A Ray actor rendering chunks of a plan's frames on its GPU (or the CPU adapter)."""

    def __init__(self, plan: Plan) -> None:
        import ray

        gpus = ray.get_gpu_ids()
        if gpus:
            # Ray hands out CUDA ordinals; froxel picks Vulkan adapters by index, which follow
            # the same PCI order on a host of identical GPUs.
            os.environ["FROXEL_ADAPTER"] = str(int(gpus[0]))
        self.plan = plan

    def render(self, indices: list[int], write: bool = True) -> list[Result]:
        results: list[Result] = []
        render_indices(self.plan, indices, results.append, write=write)
        return results


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise FroxelError("--ray needs Ray: pip install 'froxel[ray]'") from None
    return ray


def _start(ray: Any, address: str) -> bool:
    """Connect to (or start) the cluster; returns whether this call started Ray."""
    if ray.is_initialized():
        return False
    ray.init(address=address, include_dashboard=False, logging_level="WARNING")
    return True


def _actors(ray: Any, plan: Plan, workers: int | None, actor_class: type[FrameWorker]) -> list[Any]:
    gpus = int(ray.cluster_resources().get("GPU", 0))
    n = workers or max(gpus, 1)
    per_actor = min(1.0, gpus / n) if gpus else 0
    remote = ray.remote(
        num_gpus=per_actor,
        num_cpus=1,
        max_restarts=MAX_RESTARTS,
        max_task_retries=MAX_TASK_RETRIES,
    )(actor_class)
    plan_ref = ray.put(plan)
    return [remote.remote(plan_ref) for _ in range(n)]


def _dispatch(
    ray: Any, actors: list[Any], todo: Sequence[int], write: bool
) -> Iterator[tuple[list[int], list[Result] | BaseException]]:
    """Chunk k of ``todo`` goes to actor k mod n; yields each chunk's results as they come."""
    chunks = [list(todo[i : i + CHUNK]) for i in range(0, len(todo), CHUNK)]
    pending = {
        actors[k % len(actors)].render.remote(chunk, write): chunk for k, chunk in enumerate(chunks)
    }
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        chunk = pending.pop(ready[0])
        try:
            yield chunk, ray.get(ready[0])
        except ray.exceptions.RayError as exc:  # retries exhausted
            yield chunk, exc


def run_on_ray(
    plan: Plan,
    todo: Sequence[int],
    report: Callable[[Result], None],
    *,
    address: str = "local",
    workers: int | None = None,
    actor_class: type[FrameWorker] = FrameWorker,
) -> int:
    """Render ``todo`` into the job's folder on Ray; returns the number of actors."""
    ray = _ray()
    started = _start(ray, address)
    try:
        actors = _actors(ray, plan, workers, actor_class)
        for chunk, results in _dispatch(ray, actors, todo, write=True):
            if isinstance(results, BaseException):
                first = str(results).strip().splitlines()[-1] if str(results).strip() else ""
                for index in chunk:
                    report(Result(index, f"Ray task failed: {type(results).__name__}: {first}"))
                continue
            for result in results:
                report(result)
        return len(actors)
    finally:
        if started:
            ray.shutdown()


def ray_results(
    plan: Plan,
    indices: Sequence[int] | None = None,
    *,
    address: str = "local",
    workers: int | None = None,
) -> Iterator[Result]:
    """The frames' arrays computed on Ray and returned through the object store (no files),
    in completion order; a frame that failed carries its error."""
    ray = _ray()
    started = _start(ray, address)
    try:
        actors = _actors(ray, plan, workers, FrameWorker)
        todo = list(range(plan.total)) if indices is None else list(indices)
        for chunk, results in _dispatch(ray, actors, todo, write=False):
            if isinstance(results, BaseException):
                yield from (Result(i, f"Ray task failed: {results}") for i in chunk)
            else:
                yield from results
    finally:
        if started:
            ray.shutdown()
