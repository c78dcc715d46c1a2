"""froxel bench --camera end to end on a small frame: every configuration's stages are timed,
the sky's rebuild too, and the report names each stage with its budget."""

from __future__ import annotations

from froxel.app.bench import (
    CAMERA_CONFIGS,
    CAMERA_STAGES,
    camera_stage,
    format_camera,
    run_camera_bench,
)


def test_camera_stage_sums_its_nodes():
    times = {"bloom_down/0": 1.0, "bloom_up/2": 0.5, "bloom": 0.25, "taa": 2.0, "gtao": 3.0}
    assert camera_stage("bloom", times) == 1.75
    assert camera_stage("taa", times) == 2.0
    assert camera_stage("smaa", times) == 0.0


def test_camera_bench_runs(gpu):
    stats, sky, meta = run_camera_bench(
        size=(64, 48), frames=2, warmup=1, progress=False, sky_repeats=1
    )
    assert set(stats) == set(CAMERA_CONFIGS)
    full = stats["taa + bloom + auto exposure + gtao"]
    for stage in ("taa", "bloom", "exposure", "gtao"):
        assert full[f"[{stage}]"].median > 0.0
    assert stats["smaa"]["[smaa]"].median > 0.0 and "[taa]" not in stats["smaa"]
    assert sky["luts"] > 0.0 and sky["total"] >= sky["luts"]
    report = format_camera(stats, sky, meta)
    for _, budget in CAMERA_STAGES.values():
        if budget is not None:
            assert f"budget {budget:.2f} ms" in report
    assert "sky rebuild" in report
