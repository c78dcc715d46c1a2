"""froxel bench --batch end to end at a tiny size: froxel's rates, and the pyrender side run
through benchmarks/pyrender_bench.py with froxel.compat.pyrender standing in for pyrender
(which also checks that the exported scene rebuilds to the same depth)."""

from __future__ import annotations

import stat
import sys
from pathlib import Path

import numpy as np
import pytest

from froxel.app.bench import (
    _pyrender_rate,
    export_for_pyrender,
    format_batch,
    orbit_views,
    run_batch_bench,
)
from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin


def shim_python(folder: Path) -> Path:
    """An interpreter for which ``import pyrender`` is froxel's drop-in."""
    (folder / "pyrender.py").write_text(
        "from froxel.compat.pyrender import *  # noqa\n"
        "from froxel.compat.pyrender import __version__\n"
    )
    wrapper = folder / "python"
    wrapper.write_text(f'#!/bin/sh\nPYTHONPATH="{folder}" exec "{sys.executable}" "$@"\n')
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)
    return wrapper


@pytest.mark.image
def test_batch_bench_runs_both_sides(tmp_path: Path) -> None:
    python = shim_python(tmp_path)
    rates, meta = run_batch_bench(
        "builtin:spheres", (48, 32), frames=4, warmup=1, views=3, pyrender_python=python
    )
    assert [r.name for r in rates][:2] == [
        "froxel, pipelined (froxel.batch)",
        "froxel, one frame at a time",
    ]
    assert rates[2].name == "pyrender 0.1.45+froxel (osmesa)" and meta["note"] == ""
    assert all(r.frames == 4 and r.fps > 0 for r in rates)
    assert "frames/s" in format_batch(rates, meta)
    scene = load_builtin("spheres")
    rate, note = _pyrender_rate(scene, orbit_views(scene, (8, 8), 1), (8, 8), 1, tmp_path / "none")
    assert rate is None and "pyrender not run" in note


@pytest.mark.image
def test_exported_scene_rebuilds_to_the_same_depth() -> None:
    import froxel.compat.pyrender as pyrender

    scene = load_builtin("spheres")
    size = (64, 48)
    views = orbit_views(scene, size, 2)
    data = export_for_pyrender(scene, views, size)
    assert data["meshes"] == 37 and len(data["sun_poses"]) == 1
    rebuilt = pyrender.Scene(bg_color=[0, 0, 0, 1])
    for k in range(data["meshes"]):
        prim = pyrender.Primitive(positions=data[f"positions_{k}"], normals=data[f"normals_{k}"],
                                  indices=data[f"indices_{k}"].reshape(-1, 3))  # fmt: skip
        rebuilt.add(pyrender.Mesh([prim]), pose=data[f"pose_{k}"])
    camera = pyrender.PerspectiveCamera(yfov=float(data["yfov"]), znear=float(data["znear"]))
    rebuilt.add(camera, pose=data["camera_poses"][1])
    depth = pyrender.OffscreenRenderer(*size).render(rebuilt, pyrender.RenderFlags.DEPTH_ONLY)
    reference = Renderer(size=size, env=None).render(scene, camera=views[1], aovs=True)
    expected = np.where(reference.aovs["coverage"], reference.aovs["depth"], 0.0)
    np.testing.assert_allclose(depth, expected, rtol=1e-5)
