"""A generated corpus of command-line values that make no sense: every one must be refused
before any work, with exit status 2 and one line naming the option, never a traceback; and
the messages around it (warnings, --version, --help) are what a user and a log expect."""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from froxel.app import cli
from froxel.app.cli import build_parser, main
from froxel.render.renderer import AO_RADIUS_RANGE, EXPOSURE_COMPENSATION_RANGE, EXPOSURE_RANGE

NOT_NUMBERS = ["nan", "inf", "-inf", "1e308", "-1e308", "x", "", "1,2"]


def _numbers(lo: float, hi: float, *, whole: bool = False) -> list[str]:
    """Bad values of a number option in lo..hi: non-finite, huge, just outside, not numbers
    (and fractions for whole numbers)."""
    span = hi - lo
    bad = [*NOT_NUMBERS, repr(lo - max(1.0, span * 0.01)), repr(hi + max(1.0, span * 0.01))]
    if whole:
        bad += ["1.5", "0x10"]
    return bad


# (command prefix, option, bad values); every command gets a scene and an output that work.
RENDER = ["render", "builtin:spheres", "-o", "{out}"]
BENCH = ["bench"]
VIEW = ["view", "builtin:spheres"]
INFO = ["info", "builtin:city"]
BAD_BYTES = ["nan", "inf", "-1", "0", "x", "", "2PiB", "1e400", "4GiBs", "1,2"]
OPTIONS: list[tuple[list[str], str, list[str]]] = [
    (RENDER, "--exposure", [*_numbers(*EXPOSURE_RANGE), "Auto", "auto,1"]),
    (RENDER, "--exposure-compensation", _numbers(*EXPOSURE_COMPENSATION_RANGE)),
    (RENDER, "--bloom", _numbers(0.0, 1.0)),
    (RENDER, "--ao-radius", [*_numbers(*AO_RADIUS_RANGE), "0"]),
    (RENDER, "--msaa", ["0", "1", "3", "16", "nan", "x", "1.5"]),
    (RENDER, "--spp", _numbers(1, 1 << 20, whole=True)),
    (RENDER, "--aa", ["ssaa", "TAA"]),
    (RENDER, "--ao", ["on", "hbao"]),
    (RENDER, "--env-intensity", _numbers(0.0, 1e6)),
    (RENDER, "--env-rotation", _numbers(-360.0, 360.0)),
    (RENDER, "--lights", [*_numbers(0, 65536, whole=True), "1000000"]),
    (RENDER, "--camera", ["-1", "1.5", "nan", "2000000", "x"]),
    (RENDER, "--size", ["0x5", "5x0", "-1x4", "16385x4", "9000x9000", "4x4x4", "x", "nanxnan"]),
    (RENDER, "--clusters", ["3,32", "32,0", "32,257", "5000,4", "32", "a,b", "32,32,32"]),
    (RENDER, "--technique", ["warp", ""]),
    (RENDER, "--background", ["color:nan,0,0", "color:inf,1,1", "color:-1,0,0"]),
    (RENDER, "--background", ["color:1e39,0,0", "color:1,2", "colour:1,1,1", "sky"]),
    (RENDER, "--backend", ["opengl", "webgpu"]),
    (RENDER, "--shadows", ["soft", "", "MAPS"]),
    (RENDER, "--shadow-budget", _numbers(0, 4096, whole=True)),
    (RENDER, "--shadow-pcf", [*_numbers(1, 9, whole=True), "2", "4"]),
    (RENDER, "--shadow-resolution", [*_numbers(32, 8192, whole=True), "100", "33"]),
    (RENDER, "--shadow-cascades", _numbers(1, 4, whole=True)),
    (RENDER, "--shadow-lambda", _numbers(0.0, 1.0)),
    (RENDER, "--light-radius", _numbers(0.0, 1000.0)),
    (RENDER, "--light-angle", _numbers(0.0, 20.0)),
    (VIEW, "--shadow-pcf", ["8", "nan"]),
    (BENCH, "--shadows", ["soft"]),
    (BENCH, "--frames", _numbers(1, 100000, whole=True)),
    (BENCH, "--warmup", _numbers(0, 10000, whole=True)),
    (BENCH, "--max-seconds", [*_numbers(0.001, 86400.0), "0"]),
    (BENCH, "--lights", ["", "0,-5", "1,nan", "1,1000000", ",".join(["1"] * 65)]),
    (BENCH, "--size", ["0x0", "1e3x5", "100000x1"]),
    (BENCH, "--techniques", ["forward,warp", ",", "Forward"]),
    (VIEW, "--frames", ["0", "-3", "nan", "1.5"]),
    # GPU-driven scale (docs/scale.md)
    (RENDER, "--objects", [*_numbers(12, 1 << 20, whole=True), "0", "11"]),
    (RENDER, "--memory-budget", BAD_BYTES),
    (RENDER, "--drawing", ["sometimes", ""]),
    (RENDER, "--culling", ["always", ""]),
    (RENDER, "--raster", ["software", ""]),
    (BENCH, "--objects", ["0", "nan", "1.5", "2000000"]),
    (BENCH, "--memory-budget", ["0", "x"]),
    (VIEW, "--culling", ["sometimes"]),
    (INFO, "--objects", ["0", "x"]),
    (INFO, "--lights", ["-1", "nan", "1000000"]),
    (INFO, "--memory-budget", ["0", "nan", "x"]),
]
# Spec fields: refused after parsing, still before any work, naming --env.
ENV_SPECS = [
    "uniform:nan,1,1",
    "uniform:inf,1,1",
    "uniform:1e39,1,1",
    "uniform:-1,0,0",
    "uniform:1e21,0,0",
    "uniform:1,2",
    "sky:illuminance=inf",
    "sky:illuminance=nan",
    "sky:illuminance=-1",
    "sky:illuminance=1e7",
    "sky:latitude=1000,time=12",
    "sky:time=25",
    "sky:time=nan",
    "sky:day=0,time=12",
    "sky:day=1.5,time=12",
    "sky:day=400,time=12",
    "sky:elevation=nan",
    "sky:elevation=91",
    "sky:azimuth=1e9",
    "sky:turbidity=nan",
    "sky:turbidity=0.5",
    "sky:turbidity=100",
    "sky:albedo=-1",
    "sky:albedo=nan",
    "sky:altitude=1e9",
    "sky:altitude=-1",
    "sky:sun=maybe",
    "sky:elevation",
    "sky:colour=1",
    "moon",
]
CASES = {
    f"{prefix[0]} {option} {value!r}": (prefix, option, value)
    for prefix, option, values in OPTIONS
    for value in values
} | {f"render --env {spec}": (RENDER, "--env", spec) for spec in ENV_SPECS}


def test_corpus_is_large():
    assert len(CASES) >= 120


def _line(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, stderr
    assert "Traceback" not in stderr
    return lines[0]


@pytest.mark.parametrize("name", sorted(CASES))
def test_nonsense_value_is_refused_in_one_line(name, tmp_path, capsys, monkeypatch):
    prefix, option, value = CASES[name]
    out = tmp_path / "out.png"
    argv = [a.format(out=out) for a in prefix] + [f"{option}={value}"]

    def no_work(*args: object, **kwargs: object) -> None:
        raise AssertionError("work started before the options were checked")

    # Nothing may reach the GPU, the loader or the benchmark.
    monkeypatch.setattr("froxel.render.renderer.Renderer.__init__", no_work)
    monkeypatch.setattr(cli, "load_scene", no_work)
    monkeypatch.setattr("froxel.app.bench.run_bench", no_work)
    with pytest.raises(SystemExit) as exit_info:
        raise SystemExit(main(argv))
    assert exit_info.value.code == 2
    line = _line(capsys.readouterr().err)
    assert option in line, line
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_values_at_the_ends_of_the_ranges_are_accepted():
    lo, hi = EXPOSURE_RANGE
    parser = build_parser()
    ends = ["--env-rotation=-360", "--lights=65536", "--size=16384x4096", "--clusters=4,256"]
    ends += ["--shadow-pcf=9", "--shadow-resolution=8192", "--shadow-budget=0", "--light-angle=20"]
    args = parser.parse_args(
        ["render", "x.glb", "-o", "o.png", f"--exposure={lo}", "--env-intensity=0", *ends]
    )
    assert args.exposure == lo and args.lights == 65536 and args.size == (16384, 4096)
    assert (args.shadow_pcf, args.shadow_resolution, args.shadow_budget) == (9, 8192, 0)
    assert parser.parse_args(["render", "x", "-o", "o.png", f"--exposure={hi}"]).exposure == hi
    b = parser.parse_args(["bench", "--frames=1", "--warmup=0", "--max-seconds=0.001"])
    assert (b.frames, b.warmup, b.max_seconds) == (1, 0, 0.001)
    scale = ["--objects=12", "--memory-budget=1PiB"]
    c = parser.parse_args(["render", "builtin:city", "-o", "o.png", *scale])
    assert (c.objects, c.memory_budget) == (12, 1 << 50)
    c = parser.parse_args(["info", "builtin:city", "--objects=1048576", "--memory-budget=1"])
    assert (c.objects, c.memory_budget) == (1 << 20, 1)


def test_camera_values_at_the_ends_of_their_ranges_are_accepted():
    parser = build_parser()
    lo, hi = EXPOSURE_COMPENSATION_RANGE
    r_lo, r_hi = AO_RADIUS_RANGE
    args = parser.parse_args(
        ["render", "x.glb", "-o", "o.png", "--exposure=auto", f"--exposure-compensation={lo}",
         "--bloom=1", f"--ao-radius={r_hi}", "--msaa=8", "--spp=1"]
    )  # fmt: skip
    assert (args.exposure, args.exposure_compensation, args.bloom) == ("auto", lo, 1.0)
    assert (args.ao_radius, args.msaa, args.spp) == (r_hi, 8, 1)
    args = parser.parse_args(
        ["render", "x.glb", "-o", "o.png", f"--exposure-compensation={hi}", "--bloom",
         f"--ao-radius={r_lo}", "--msaa=2"]
    )  # fmt: skip
    assert (args.exposure_compensation, args.bloom, args.ao_radius) == (hi, 0.04, r_lo)


def test_a_hostile_lut_is_refused_before_the_scene_loads(tmp_path, capsys, monkeypatch):
    """--lut names an input: a folder, a FIFO (never opened blocking), a missing or malformed
    file exits 3 with one line naming it, before the scene is loaded; an output that is the
    LUT is refused (exit 2)."""

    def no_work(*args: object, **kwargs: object) -> None:
        raise AssertionError("the scene was loaded before --lut was read")

    monkeypatch.setattr(cli, "load_scene", no_work)
    fifo = tmp_path / "fifo.cube"
    os.mkfifo(fifo)
    bad = tmp_path / "bad.cube"
    bad.write_text("LUT_3D_SIZE 2\n0 0 0\n0 0 x\n")
    out = tmp_path / "out.png"
    for lut, message in [(tmp_path, "not a regular file"), (fifo, "not a regular file"),
                         (tmp_path / "none.cube", "no such"), (bad, "line 3")]:  # fmt: skip
        assert main(["render", "builtin:spheres", "-o", str(out), "--lut", str(lut)]) == 3
        line = _line(capsys.readouterr().err)
        assert str(lut) in line and message in line, line
    lut = tmp_path / "grade.png"  # a LUT named like an image: -o may not overwrite it
    lut.write_bytes(b"not a png")
    assert main(["render", "builtin:spheres", "-o", str(lut), "--lut", str(lut)]) == 2
    assert "LUT" in _line(capsys.readouterr().err)
    assert not out.exists() and lut.read_bytes() == b"not a png"


def test_sky_spec_fields_accept_their_whole_ranges():
    from froxel.scene.environment import Environment

    for spec in (
        "sky:time=0,latitude=-90,day=1",
        "sky:time=24,latitude=90,day=366",
        "sky:elevation=-90,azimuth=-360,turbidity=1,albedo=0,illuminance=0,altitude=0",
        "sky:elevation=90,azimuth=360,turbidity=10,albedo=1,illuminance=1e6,altitude=99",
        "uniform:0,1e20,1",
    ):
        assert Environment.parse(spec).kind in ("sky", "uniform")


def test_api_refuses_the_same_values(gpu):
    from froxel.render.renderer import Renderer
    from froxel.scene.environment import Background, Environment, Sky

    for bad in (math.nan, math.inf, 1e308):
        with pytest.raises(ValueError):
            Renderer(size=(8, 8), exposure=bad, gpu=gpu)
        with pytest.raises(ValueError):
            Environment.uniform(bad, 1.0, 1.0)
        with pytest.raises(ValueError):
            Background("color", (bad, 0.0, 0.0))
        with pytest.raises(ValueError):
            Sky(sun_illuminance=bad)
        with pytest.raises(ValueError):
            Sky(turbidity=bad)
    with pytest.raises(ValueError):
        Sky.at_time(12.0, latitude=1000.0)


# --- messages ---------------------------------------------------------------------------------
def test_version(capsys):
    import froxel

    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"froxel {froxel.__version__}"


@pytest.mark.parametrize("command", ["render", "view", "bench", "info", "batch"])
def test_every_option_has_help_and_shows_its_default(command, capsys):
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    subparser = sub.choices[command]
    for action in subparser._actions:
        if action.option_strings and action.dest != "help":
            assert action.help, f"{command} {action.option_strings[0]} has no help text"
    with pytest.raises(SystemExit):
        parser.parse_args([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    expected = {
        "render": ["(default: 640x480)", "(default: forward)", "(default: 0.0)", "(default: aces)"],
        "view": ["(default: 640x480)", "(default: gltf-ms)"],
        "bench": ["(default: 1920x1080)", "(default: 60)", "(default: 1,64,1024,16384,65536)"],
        "info": [],
        "batch": ["(default: one per GPU"],
    }[command]
    for default in expected:
        assert default in text, default


def test_warnings_print_as_one_line_each_once(tmp_path, capsys, monkeypatch):
    """Warnings raised during a command: `froxel: warning: MESSAGE`, no source path or code
    line, and a repeated message once."""

    def warn_twice(*args: object, **kwargs: object) -> int:
        for _ in range(2):
            warnings.warn("froxel: the same thing happened", stacklevel=2)
        warnings.warn("another thing", UserWarning, stacklevel=2)
        return 0

    monkeypatch.setitem(cli.COMMANDS, "info", warn_twice)
    assert main(["info"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == ["froxel: warning: the same thing happened", "froxel: warning: another thing"]


SHORT = ["--frames", "2", "--warmup", "0", "--techniques", "forward"]


def test_bench_logs_one_line_per_combination(tmp_path):
    """stderr not a terminal: no progress bar and its carriage returns, a line per result."""
    src = Path(cli.__file__).resolve().parents[2]
    result = subprocess.run(
        [sys.executable, "-m", "froxel", "bench", "--size", "16x16", "--lights", "1,2", *SHORT],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(src), "XDG_RUNTIME_DIR": "/tmp"},
        timeout=300,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert "\r" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith("bench: ")]
    assert [line.split(":")[1].strip() for line in lines] == [
        "forward, 1 lights",
        "forward, 2 lights",
    ]
