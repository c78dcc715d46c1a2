"""Batch jobs: the job format and its errors, the plan's order and determinism, pipelined
readback against Renderer.render, the folder layout, resuming a killed job (byte-identical to an
uninterrupted run), one process per adapter, and the Python API."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from froxel.app.cli import main
from froxel.batch import frames, load_job, make_plan, parse_job, render_views
from froxel.errors import AssetError
from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import look_at
from froxel.scene.types import Camera, CameraView

# 2 light setups x 2 environments x 2 times x (1 glTF + 2 orbit + 2 random) cameras = 40 frames.
JOB: dict[str, Any] = {
    "output": "out",
    "size": [40, 30],
    "seed": 11,
    "scenes": ["builtin:spheres"],
    "cameras": [
        "gltf",
        {"type": "orbit", "count": 2, "elevation": 30},
        {"type": "random", "count": 2, "hemisphere": True},
    ],
    "environments": [{"spec": "sky", "rotations": [0, 120]}],
    "lights": [
        "scene",
        {
            "name": "lamp",
            "scene_lights": False,
            "add": [{"type": "point", "position": [0, 3, 3], "intensity": 40}],
        },
    ],
    "times": [0.0, 0.5],
    "outputs": ["color", "depth", "hdr"],
}


def write_job(folder: Path, job: dict[str, Any], name: str = "job.yaml") -> Path:
    path = folder / name
    path.write_text(yaml.safe_dump(job) if name.endswith(".yaml") else json.dumps(job))
    return path


def folder_bytes(out: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(out)): p.read_bytes()
        for p in sorted((out / "frames").rglob("*"))
        if p.is_file()
    }


def test_plan_order_and_determinism(tmp_path: Path) -> None:
    job = load_job(write_job(tmp_path, JOB))
    plan = make_plan(job)
    assert plan.total == 40
    # Camera fastest, then time, environment, light setup; scene slowest.
    specs = [plan.frame(i) for i in range(plan.total)]
    assert [s.view for s in specs[:6]] == [0, 1, 2, 3, 4, 0]
    assert [s.time for s in specs[:11]] == [0] * 5 + [1] * 5 + [0]
    assert specs[10].environment == 1 and specs[20].lights == 1
    assert len({(s.scene, s.view, s.environment, s.lights, s.time) for s in specs}) == 40
    # The same seed gives the same random views; another seed others.
    again = make_plan(load_job(write_job(tmp_path, JOB)))
    other = make_plan(load_job(write_job(tmp_path, JOB | {"seed": 12})))
    worlds = [v.view.world for v in plan.views[0]]
    np.testing.assert_array_equal(worlds, [v.view.world for v in again.views[0]])
    assert not np.allclose(worlds[3], other.views[0][3].view.world)
    np.testing.assert_array_equal(worlds[1], other.views[0][1].view.world)  # orbits: no seed
    # Hemisphere views look from above the target.
    bounds = load_builtin("spheres").bounds()
    assert bounds is not None
    target = (bounds[0] + bounds[1]) / 2
    for planned in plan.views[0][3:]:
        assert planned.kind == "random"
        assert planned.view.position[1] >= target[1] - 1e-9


@pytest.mark.parametrize(
    ("change", "pointer", "message"),
    [
        ({"colour": 1}, "/colour", "unknown key"),
        ({"size": "640by480"}, "/size", "640x480"),
        ({"size": [0, 10]}, "/size/0", "outside"),
        ({"scenes": []}, "/scenes", "non-empty list"),
        ({"scenes": ["builtin:nope"]}, "/scenes/0/source", "no built-in scene"),
        ({"scenes": ["missing.glb"]}, "/scenes/0/source", "no such scene file"),
        ({"scenes": ["builtin:spheres", "builtin:spheres"]}, "/scenes/1", "two scenes"),
        ({"cameras": [{"type": "drone"}]}, "/cameras/0/type", "not one of"),
        ({"cameras": [{"type": "orbit"}]}, "/cameras/0/count", "missing"),
        ({"cameras": [{"type": "orbit", "count": -1}]}, "/cameras/0/count", "outside"),
        ({"cameras": [{"type": "random", "count": 2, "distance": [3, 1]}]}, "distance", "min"),
        (
            {"cameras": [{"type": "pose", "world_from_camera": np.diag([2, 1, 1, 1]).tolist()}]},
            "/cameras/0/world_from_camera",
            "rotation",
        ),
        ({"cameras": [{"type": "look_at", "eye": [0, 0], "target": [0, 0, 0]}]}, "eye", "3"),
        ({"environments": ["sunset.png"]}, "/environments/0/spec", "environment must be"),
        ({"environments": ["missing.hdr"]}, "/environments/0/spec", "no such environment"),
        ({"lights": [{"add": [{"type": "laser"}]}]}, "/lights/0/add/0/type", "not one of"),
        ({"outputs": ["colour"]}, "/outputs", "unknown output"),
        ({"outputs": ["color", "color"]}, "/outputs", "twice"),
        ({"renderer": {"technique": "raytraced"}}, "/renderer/technique", "not one of"),
        ({"renderer": {"shadows": "soft"}}, "/renderer/shadows", "not one of"),
        ({"times": ["noon"]}, "/times/0", "number"),
        ({"hdr_format": "tiff"}, "/hdr_format", "not one of"),
    ],
)
def test_job_errors_name_file_and_place(
    tmp_path: Path, change: dict[str, Any], pointer: str, message: str
) -> None:
    path = write_job(tmp_path, JOB | change, "job.json")
    with pytest.raises(AssetError, match=message) as info:
        load_job(path)
    assert str(info.value).startswith(f"{path}") and pointer in str(info.value)
    assert "\n" not in str(info.value)


def test_malformed_job_files(tmp_path: Path) -> None:
    (tmp_path / "bad.yaml").write_text("scenes: [builtin:spheres\n")
    with pytest.raises(AssetError, match="invalid YAML"):
        load_job(tmp_path / "bad.yaml")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(AssetError, match="invalid JSON"):
        load_job(tmp_path / "bad.json")
    (tmp_path / "job.txt").write_text("{}")
    with pytest.raises(AssetError, match=r"\.json, \.yaml"):
        load_job(tmp_path / "job.txt")
    with pytest.raises(AssetError, match="no such job file"):
        load_job(tmp_path)
    # Nested aliases would expand exponentially; deep nesting would overflow the stack.
    laughs = "a: &a [x, x]\nb: &b [*a, *a]\nc: [*b, *b]\n"
    (tmp_path / "laughs.yaml").write_text(laughs)
    with pytest.raises(AssetError, match="aliases are not allowed"):
        load_job(tmp_path / "laughs.yaml")
    (tmp_path / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(AssetError, match="nested too deeply"):
        load_job(tmp_path / "deep.json")
    # YAML's bare off is a boolean: default_light accepts it.
    (tmp_path / "off.yaml").write_text(
        "output: o\nscenes: [builtin:spheres]\nlights: [{default_light: off}]\n"
    )
    assert load_job(tmp_path / "off.yaml").lights[0].default_light == "off"


@pytest.mark.image
def test_pipelined_frames_equal_renderer_render() -> None:
    """Frame i+1 is submitted before frame i is read back: the results are still frame i's
    own, bit for bit, for every output (tiled also reads its light-list statistics back)."""
    scene = load_builtin("spheres")
    views = [
        CameraView(
            Camera(yfov=0.8, znear=0.1), look_at(np.array([x, 2.0, 9.0]), np.array([0, 2.0, 0]))
        )
        for x in (-4.0, 0.0, 4.0, 8.0)
    ]
    for technique in ("forward", "tiled"):
        renderer = Renderer(size=(48, 32), technique=technique)
        piped = list(render_views(renderer, scene, views, hdr=True, aovs=True))
        for view, frame in zip(views, piped, strict=True):
            ref = renderer.render(scene, camera=view, hdr=True, aovs=True)
            np.testing.assert_array_equal(frame.image, ref.image)
            assert frame.hdr is not None and ref.hdr is not None
            np.testing.assert_array_equal(frame.hdr, ref.hdr)
            for name in ("depth", "position", "normal", "base_color", "shadow"):
                np.testing.assert_array_equal(frame.aovs[name], ref.aovs[name])
        # The views differ, so equal frames mean each read its own frame.
        assert not np.array_equal(piped[0].image, piped[1].image)


@pytest.mark.image
def test_job_folder_layout_and_api(tmp_path: Path) -> None:
    job = dict(JOB, times=[0.0], lights=["scene"], cameras=["gltf", {"type": "auto"}])
    path = write_job(tmp_path, job)
    code = main(["batch", str(path), "--no-progress"])
    assert code == 0
    out = tmp_path / "out"
    assert json.loads((out / "job.json").read_text())["job"] == job
    ids = json.loads((out / "scenes" / "spheres.json").read_text())
    assert len(ids["instances"]) == 37 and ids["instances"][0]["instance_id"] == 1
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["total"], summary["rendered"], summary["failed"]) == (4, 4, {})
    frame = out / "frames" / "000003"
    record = json.loads((frame / "frame.json").read_text())
    assert record["environment"]["rotation_deg"] == 120.0
    assert record["camera"]["type"] == "auto"
    assert record["files"] == {
        "color": "color.png",
        "depth": "depth.npy",
        "hdr": "hdr.exr",
        "camera": "camera.json",
    }
    camera = json.loads((frame / "camera.json").read_text())
    assert (camera["width"], camera["height"]) == (40, 30)
    depth = np.load(frame / "depth.npy")
    assert depth.shape == (30, 40) and depth.dtype == np.float32
    # froxel.batch.frames yields the same arrays without writing anything.
    from PIL import Image

    for f in frames(load_job(path, output=tmp_path / "unused")):
        saved = out / "frames" / f"{f.spec.index:06d}"
        np.testing.assert_array_equal(
            f.arrays["color"], np.asarray(Image.open(saved / "color.png"))
        )
        np.testing.assert_array_equal(f.arrays["depth"], np.load(saved / "depth.npy"))
        assert f.camera == json.loads((saved / "camera.json").read_text())
    assert not (tmp_path / "unused").exists()
    # Running again skips every frame; another job may not use the folder.
    assert main(["batch", str(path), "--no-progress"]) == 0
    assert json.loads((out / "summary.json").read_text())["skipped"] == 4
    other = write_job(tmp_path, job | {"seed": 5}, "other.yaml")
    assert main(["batch", str(other), "--no-progress"]) == 3
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "keep.txt").write_text("mine")
    assert main(["batch", str(path), "-o", str(tmp_path / "junk"), "--no-progress"]) == 3
    assert (tmp_path / "junk" / "keep.txt").read_text() == "mine"


def batch_command(path: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "froxel.app.cli", "batch", str(path), "--no-progress", *extra]


def child_env() -> dict[str, str]:
    return dict(os.environ, XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp"))


@pytest.mark.image
def test_killed_job_resumes_to_the_same_files(tmp_path: Path) -> None:
    """SIGKILL mid-way (no chance to clean up), then resume: the folder ends up byte-identical
    to an uninterrupted run, and no temporary or half-written file is left."""
    job = dict(JOB, size=[64, 48])
    path = write_job(tmp_path, job)
    reference = tmp_path / "reference"
    subprocess.run(
        batch_command(path, "-o", str(reference)), check=True, env=child_env(), timeout=300
    )
    out = tmp_path / "out"
    proc = subprocess.Popen(batch_command(path), env=child_env())
    deadline = time.monotonic() + 240
    while len(list(out.glob("frames/*/frame.json"))) < 6 and proc.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done_before = len(list(out.glob("frames/*/frame.json")))
    assert 6 <= done_before < 40, "killed mid-way"
    result = subprocess.run(
        batch_command(path), env=child_env(), timeout=300, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["skipped"] >= done_before and summary["skipped"] + summary["rendered"] == 40
    assert folder_bytes(out) == folder_bytes(reference)
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]


@pytest.mark.image
def test_one_process_per_device(tmp_path: Path) -> None:
    """--devices 0,0: two worker processes (here both on the one adapter) write the same files
    as a single process."""
    job = dict(JOB, lights=["scene"], times=[0.0])
    path = write_job(tmp_path, job)
    assert main(["batch", str(path), "-o", str(tmp_path / "one"), "--no-progress"]) == 0
    args = ["batch", str(path), "-o", str(tmp_path / "two"), "--devices", "0,0", "--no-progress"]
    assert main(args) == 0
    summary = json.loads((tmp_path / "two" / "summary.json").read_text())
    assert (summary["mode"], summary["workers"], summary["rendered"]) == ("process", 2, 10)
    assert folder_bytes(tmp_path / "two") == folder_bytes(tmp_path / "one")
    assert main(["batch", str(path), "--devices", "7", "--no-progress"]) == 2


def test_parse_job_in_python(tmp_path: Path) -> None:
    job = parse_job({"output": str(tmp_path / "o"), "scenes": ["builtin:cornell"]})
    plan = make_plan(job)
    assert plan.total == 1 and job.outputs == ("color",) and plan.views[0][0].kind == "gltf"
    assert plan.folder(0) == tmp_path / "o" / "frames" / "000000"


def test_the_documented_job_parses(tmp_path: Path) -> None:
    """The example job of docs/data.md is a valid job (its files made up here)."""
    doc = (Path(__file__).resolve().parents[1] / "docs" / "data.md").read_text()
    example = doc.split("```yaml\n", 1)[1].split("```", 1)[0]
    (tmp_path / "job.yaml").write_text(example)
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "room.glb").write_bytes(b"")
    (tmp_path / "studio.hdr").write_bytes(b"")
    job = load_job(tmp_path / "job.yaml")
    assert [s.name for s in job.scenes] == ["spheres", "room"]
    assert job.scenes[1].labels == (("Chair_01", "chair"),)
    assert len(job.cameras) == 6 and len(job.environments) == 6 and len(job.times) == 2
    assert [len(s.add) for s in job.lights] == [0, 3] and job.lights[1].default_light == "off"
    assert job.outputs == ("color", "depth", "normal", "hdr") and job.classes == (
        ("chair", 1),
        ("table", 2),
    )


def test_velocity_output_is_the_motion_from_the_entrys_previous_view(tmp_path: Path) -> None:
    """A job's velocity: view k of a camera entry against view k-1 of the same entry (an
    orbit's previous azimuth), computed here in numpy from the position output and both
    cameras' projections; an entry's first view, and a lone look_at, report no motion. Frames
    rendered alone or out of order give the same values. The shadow AOV comes out next to it."""
    from froxel.render.view import View

    size = (40, 30)
    job = dict(
        JOB,
        size=list(size),
        times=[0.0],
        lights=["scene"],
        environments=["sky"],
        cameras=[
            {"type": "orbit", "count": 12, "elevation": 20},
            {"type": "look_at", "eye": [0, 1, 6], "target": [0, 0, 0]},
        ],
        outputs=["position", "velocity", "shadow", "depth"],
    )
    loaded = load_job(write_job(tmp_path, job))
    plan = make_plan(loaded)
    views = [v.view for v in plan.views[0]]
    got = {f.spec.view: f.arrays for f in frames(loaded)}
    # Reversed and one at a time: the same motion (it depends on the plan, not the order).
    for k in (3, 1):
        (alone,) = frames(loaded, indices=[k])
        np.testing.assert_allclose(alone.arrays["velocity"], got[k]["velocity"], atol=1e-4)
        np.testing.assert_array_equal(alone.arrays["shadow"], got[k]["shadow"])

    def pixels(cam: CameraView, points: np.ndarray) -> np.ndarray:
        clip = np.c_[points, np.ones(len(points))] @ View.from_camera(cam, size).view_proj.T
        ndc = clip[:, :2] / clip[:, 3:]
        return np.c_[(ndc[:, 0] + 1) * 0.5 * size[0], (1 - ndc[:, 1]) * 0.5 * size[1]]

    for k in range(1, 12):
        arrays = got[k]
        velocity = arrays["velocity"]
        assert velocity.shape == (30, 40, 2) and velocity.dtype == np.float32
        covered = np.isfinite(arrays["depth"])
        assert covered.sum() > 100
        points = arrays["position"][covered].astype(np.float64)
        expected = pixels(views[k], points) - pixels(views[k - 1], points)
        assert np.abs(expected).max() > 2.0  # 30 degrees of orbit move pixels
        np.testing.assert_allclose(velocity[covered], expected, atol=2e-3)
        assert np.all(velocity[~covered] == 0.0)
        shadow = arrays["shadow"]
        assert shadow.shape == (30, 40) and shadow.dtype == np.float32
        assert np.all((shadow >= 0.0) & (shadow <= 1.0)) and np.all(shadow[~covered] == 1.0)
    for first in (0, 12):  # the orbit's first view; the look_at entry's only one
        np.testing.assert_allclose(got[first]["velocity"], 0.0, atol=1e-4)
