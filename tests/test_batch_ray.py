"""Batch jobs on a local Ray cluster of two CPU workers (lavapipe each): the same files as the
single-process run, a worker process that dies mid-chunk is restarted and its chunk retried,
and frames come back as object refs. One cluster serves the module (start-up ~3 s)."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ray = pytest.importorskip("ray", reason="the ray extra (pip install 'froxel[ray]')")

from froxel.batch import load_job  # noqa: E402
from froxel.batch.cluster import FrameWorker, ray_results  # noqa: E402
from froxel.batch.plan import make_plan  # noqa: E402
from froxel.batch.run import run_job  # noqa: E402
from froxel.batch.worker import Result  # noqa: E402
from tests.test_batch import JOB, folder_bytes, write_job  # noqa: E402

RAY_JOB: dict[str, Any] = dict(JOB, lights=["scene"], times=[0.0])  # 10 frames


@pytest.fixture(scope="module")
def cluster() -> Iterator[None]:
    # Workers must import froxel and these tests as the driver does.
    root = str(Path(__file__).resolve().parents[1])
    ray.init(
        address="local",
        num_cpus=2,
        include_dashboard=False,
        logging_level="WARNING",
        runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join([root, *sys.path])}},
    )
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    yield
    ray.shutdown()


class CrashOnce(FrameWorker):
    """Kills its own process in the first chunk it gets, once per test (a marker file)."""

    marker = ""

    def render(self, indices: list[int], write: bool = True) -> list[Result]:
        if not os.path.exists(self.marker):
            Path(self.marker).write_text("crashed")
            os._exit(1)
        return super().render(indices, write)


@pytest.mark.image
def test_ray_cluster_writes_the_same_files(cluster: None, tmp_path: Path) -> None:
    path = write_job(tmp_path, RAY_JOB)
    single = run_job(load_job(path, output=tmp_path / "single"), progress=False)
    assert single.rendered == 10
    summary = run_job(
        load_job(path, output=tmp_path / "ray"), ray_address="local", ray_workers=2, progress=False
    )
    assert (summary.mode, summary.workers, summary.rendered, summary.failed) == ("ray", 2, 10, {})
    assert folder_bytes(tmp_path / "ray") == folder_bytes(tmp_path / "single")


@pytest.mark.image
def test_ray_retries_a_crashed_worker(cluster: None, tmp_path: Path) -> None:
    from froxel.batch import cluster as backend
    from froxel.batch.run import plan_job, prepare_output

    path = write_job(tmp_path, RAY_JOB)
    run_job(load_job(path, output=tmp_path / "single"), progress=False)
    job = load_job(path, output=tmp_path / "ray")
    prepare_output(job)
    plan = plan_job(job)
    CrashOnce.marker = str(tmp_path / "crashed")
    results: list[Result] = []
    workers = backend.run_on_ray(
        plan, list(range(plan.total)), results.append, workers=2, actor_class=CrashOnce
    )
    assert workers == 2 and (tmp_path / "crashed").exists()
    assert sorted(r.index for r in results) == list(range(10))
    assert all(r.error is None for r in results)
    assert folder_bytes(tmp_path / "ray") == folder_bytes(tmp_path / "single")


@pytest.mark.image
def test_ray_returns_arrays(cluster: None, tmp_path: Path) -> None:
    path = write_job(tmp_path, RAY_JOB)
    run_job(load_job(path, output=tmp_path / "single"), progress=False)
    plan = make_plan(load_job(path, output=tmp_path / "none"))
    got = {r.index: r for r in ray_results(plan, [0, 3, 9], workers=2)}
    assert sorted(got) == [0, 3, 9]
    for index, result in got.items():
        assert result.error is None and result.arrays is not None and result.camera is not None
        saved = tmp_path / "single" / "frames" / f"{index:06d}"
        np.testing.assert_array_equal(result.arrays["depth"], np.load(saved / "depth.npy"))
    assert not (tmp_path / "none").exists()
