"""A generated corpus of output paths that lie: devices, FIFOs, sockets, folders, inputs of
the command, impossible folders, wrong formats, and writes that fail half way (a full disk,
a signal). Each must end in one line naming the path as the user gave it, before the render
when the path is wrong, and leave nothing behind: no temporary file, no partial set of
outputs, every existing file as it was."""

from __future__ import annotations

import errno
import json
import os
import signal
import socket
import subprocess
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from froxel.app.cli import main
from tests.gltf_builder import png_bytes
from tests.test_hostile_assets import mutated, set_in

FAST = ["--size", "8x8", "--env", "none"]
OLD = b"an existing file, which must survive"


@dataclass(frozen=True)
class Case:
    build: Callable[[Path], list[str]]  # argv, made in a temporary folder
    message: str  # part of the one-line error
    code: int = 2
    before_work: bool = True  # refused before anything is rendered


CASES: dict[str, Case] = {}


def case(message: str, *, code: int = 2, before_work: bool = True):
    def register(build: Callable[[Path], list[str]]) -> Callable[[Path], list[str]]:
        CASES[build.__name__] = Case(build, message, code, before_work)
        return build

    return register


def render(*args: str) -> list[str]:
    return ["render", "builtin:spheres", *FAST, *args]


def scene_with_texture(tmp: Path) -> Path:
    """A glTF whose base-colour image is the external file t.png."""
    (tmp / "t.png").write_bytes(png_bytes(np.full((2, 2, 4), 90, np.uint8)))
    return mutated(tmp, lambda d: set_in(d, "images/0", {"uri": "t.png"}))


def fifo(path: Path) -> Path:
    os.mkfifo(path)
    return path


# --- refused before rendering -------------------------------------------------------------------
@case("is a device")
def output_is_dev_null(tmp: Path) -> list[str]:
    return render("-o", "/dev/null")


@case("is a folder")
def output_is_a_folder(tmp: Path) -> list[str]:
    (tmp / "dir").mkdir()
    return render("-o", str(tmp / "dir"))


@case("is a folder")
def output_is_a_folder_with_an_image_name(tmp: Path) -> list[str]:
    (tmp / "dir.png").mkdir()
    return render("-o", str(tmp / "dir.png"))


@case("is a FIFO")
def output_is_a_fifo(tmp: Path) -> list[str]:
    return render("-o", str(fifo(tmp / "pipe.png")))


@case("is a socket")
def output_is_a_socket(tmp: Path) -> list[str]:
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(tmp / "s.png"))
    sock.close()
    return render("-o", str(tmp / "s.png"))


@case("cannot make folder")
def output_under_a_file(tmp: Path) -> list[str]:
    (tmp / "file").write_bytes(OLD)
    return render("-o", str(tmp / "file" / "x.png"))


@case("is the scene")
def output_is_the_scene_file(tmp: Path) -> list[str]:
    scene = scene_with_texture(tmp)
    return ["render", str(scene), *FAST, "-o", str(scene)]


@case("is the scene's file")
def output_is_the_scenes_texture(tmp: Path) -> list[str]:
    scene = scene_with_texture(tmp)
    return ["render", str(scene), *FAST, "-o", str(tmp / "t.png")]


@case("is the scene")
def output_is_a_scene_named_like_an_image(tmp: Path) -> list[str]:
    scene = scene_with_texture(tmp)
    alias = tmp / "scene.png"
    alias.symlink_to(scene)
    return ["render", str(scene), *FAST, "-o", str(alias)]


@case("is the environment map")
def hdr_out_is_the_environment_map(tmp: Path) -> list[str]:
    from froxel.io import write_exr

    env = write_exr(tmp / "env.exr", np.ones((4, 8, 3), np.float32))
    outputs = ["-o", str(tmp / "o.png"), "--hdr-out", str(env)]
    return ["render", "builtin:spheres", "--size", "8x8", "--env", str(env), *outputs]


@case("unsupported format '.exr'")
def output_exr_as_image(tmp: Path) -> list[str]:
    return render("-o", str(tmp / "out.exr"))


@case("unsupported format '.tif'")
def output_tif(tmp: Path) -> list[str]:
    return render("-o", str(tmp / "out.tif"))


@case("file without an extension")
def output_without_extension(tmp: Path) -> list[str]:
    return render("-o", str(tmp / "out"))


@case("empty path")
def output_empty(tmp: Path) -> list[str]:
    return render("-o", "")


@case("unsupported format '.png'")
def hdr_out_png(tmp: Path) -> list[str]:
    return render("-o", str(tmp / "o.png"), "--hdr-out", str(tmp / "h.png"))


@case("unsupported format '.hdr'")
def hdr_out_radiance_hdr(tmp: Path) -> list[str]:
    return render("-o", str(tmp / "o.png"), "--hdr-out", str(tmp / "h.hdr"))


@case("is a device")
def hdr_out_dev_null(tmp: Path) -> list[str]:
    return render("-o", str(tmp / "o.png"), "--hdr-out", "/dev/null")


@case("writes it too")
def hdr_out_collides_with_an_aov(tmp: Path) -> list[str]:
    aov = tmp / "aov"
    return render(
        "-o", str(tmp / "o.png"), "--aov-dir", str(aov), "--hdr-out", str(aov / "depth.npy")
    )


@case("is a file, not a folder")
def aov_dir_is_a_file(tmp: Path) -> list[str]:
    (tmp / "aov").write_bytes(OLD)
    return render("-o", str(tmp / "o.png"), "--aov-dir", str(tmp / "aov"))


@case("is a FIFO")
def aov_dir_holds_a_fifo(tmp: Path) -> list[str]:
    (tmp / "aov").mkdir()
    fifo(tmp / "aov" / "normal.npy")
    return render("-o", str(tmp / "o.png"), "--aov-dir", str(tmp / "aov"))


@case("cannot make folder")
def aov_dir_under_a_file(tmp: Path) -> list[str]:
    (tmp / "file").write_bytes(OLD)
    return render("-o", str(tmp / "o.png"), "--aov-dir", str(tmp / "file" / "aov"))


@case("is a folder")
def debug_views_holds_a_folder(tmp: Path) -> list[str]:
    (tmp / "dbg" / "gbuffer.png").mkdir(parents=True)
    return render(
        "-o", str(tmp / "o.png"), "--technique", "deferred", "--debug-views", str(tmp / "dbg")
    )


@case("is a device")
def debug_views_is_a_device(tmp: Path) -> list[str]:
    return render("-o", str(tmp / "o.png"), "--debug-views", "/dev/null")


@case("JPEG has no alpha")
def jpeg_with_transparency(tmp: Path) -> list[str]:
    return render("-o", str(tmp / "o.jpg"), "--background", "transparent")


@case("unsupported format '.txt'")
def bench_json_txt(tmp: Path) -> list[str]:
    return ["bench", "--json", str(tmp / "b.txt")]


@case("is a device")
def bench_json_device(tmp: Path) -> list[str]:
    return ["bench", "--json", "/dev/null"]


@case("unsupported format '.jpg'")
def view_screenshot_jpg(tmp: Path) -> list[str]:
    return ["view", "builtin:spheres", "--screenshot", str(tmp / "s.jpg")]


@case("is a FIFO")
def view_screenshot_fifo(tmp: Path) -> list[str]:
    return ["view", "builtin:spheres", "--screenshot", str(fifo(tmp / "s.png"))]


def snapshot(folder: Path) -> dict[str, bytes | str]:
    """Every entry under ``folder``: file bytes, or the kind of anything else."""
    out: dict[str, bytes | str] = {}
    for p in sorted(folder.rglob("*")):
        key = str(p.relative_to(folder))
        if p.is_symlink():
            out[key] = f"link -> {os.readlink(p)}"
        elif p.is_file():
            out[key] = p.read_bytes()
        else:
            out[key] = "folder" if p.is_dir() else "special"
    return out


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return code, lines[0]


def test_corpus_is_large():
    assert len(CASES) >= 25


@pytest.mark.timeout(60)
@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_output_is_refused_before_work(name, tmp_path, capsys, monkeypatch):
    c = CASES[name]
    argv = c.build(tmp_path)
    before = snapshot(tmp_path)
    started = []
    from froxel.render.renderer import Renderer

    monkeypatch.setattr(Renderer, "render", lambda *a, **k: started.append(1))
    monkeypatch.setattr("froxel.app.bench.run_bench", lambda *a, **k: started.append(1))
    monkeypatch.setattr("froxel.app.viewer.run_window", lambda *a, **k: started.append(1))
    code, line = run(argv, capsys)
    assert code == c.code
    assert line.startswith("froxel: error:") and c.message in line, line
    assert not started
    assert snapshot(tmp_path) == before


# --- written correctly ----------------------------------------------------------------------
def test_jpeg_by_extension_and_png_in_upper_case(tmp_path, capsys, gpu):
    assert main(render("-o", str(tmp_path / "a.jpg"), "-o", str(tmp_path / "b.JPEG"))) == 0
    assert (tmp_path / "b.JPEG").read_bytes()[:3] == b"\xff\xd8\xff"
    assert main(render("-o", str(tmp_path / "C.PNG"))) == 0
    assert (tmp_path / "C.PNG").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["C.PNG", "b.JPEG"]


def test_a_link_is_written_through_and_folders_are_made(tmp_path, capsys, gpu):
    target = tmp_path / "real.png"
    target.write_bytes(OLD)
    link = tmp_path / "link.png"
    link.symlink_to(target)
    assert main(render("-o", str(link), "--aov-dir", str(tmp_path / "a" / "b"))) == 0
    assert link.is_symlink() and target.read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "a" / "b" / "depth.npy").is_file()


# --- failures while writing ---------------------------------------------------------------------
def break_exr_with_a_full_disk(monkeypatch: pytest.MonkeyPatch) -> None:
    """What OpenEXR raises on a full disk (its message names the file it writes)."""
    import OpenEXR

    class File:
        def __init__(self, *args: object) -> None:
            pass

        def __enter__(self) -> File:
            return self

        def __exit__(self, *args: object) -> None:
            pass

        def write(self, path: str) -> None:
            Path(path).write_bytes(b"half an EXR")
            raise RuntimeError(
                f'Failed to write pixel data to image file "{path}". No space left on device.'
            )

    monkeypatch.setattr(OpenEXR, "File", File)


def break_png_permissions(monkeypatch: pytest.MonkeyPatch) -> None:
    from PIL import Image

    def save(self: object, fp: object, *args: object, **kwargs: object) -> None:
        raise PermissionError(errno.EACCES, "Permission denied", str(fp))

    monkeypatch.setattr(Image.Image, "save", save)


def break_numpy_in_the_middle(monkeypatch: pytest.MonkeyPatch) -> None:
    """The third .npy of the AOV folder fails with a full disk."""
    calls = []
    save = np.save

    def failing(file: object, array: object, *args: object, **kwargs: object) -> None:
        calls.append(1)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        save(file, array, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(np, "save", failing)


WRITE_FAILURES = {
    "full disk on the EXR": (break_exr_with_a_full_disk, "h.exr", "No space left on device"),
    "no permission on the PNG": (break_png_permissions, "o.png", "Permission denied"),
    "full disk in the AOVs": (break_numpy_in_the_middle, "aov", "No space left on device"),
}


@pytest.mark.parametrize("name", sorted(WRITE_FAILURES))
def test_a_failed_write_leaves_every_file_as_it_was(name, tmp_path, capsys, monkeypatch, gpu):
    breaker, named, reason = WRITE_FAILURES[name]
    (tmp_path / "o.png").write_bytes(OLD)
    before = snapshot(tmp_path)
    breaker(monkeypatch)
    argv = render("-o", str(tmp_path / "o.png"), "--hdr-out", str(tmp_path / "h.exr"))
    code, line = run([*argv, "--aov-dir", str(tmp_path / "aov")], capsys)
    assert code == 5
    assert line.startswith(f"froxel: error: cannot write {tmp_path / named}") and reason in line
    assert ".tmp" not in line
    assert snapshot(tmp_path) == before  # no PNG, no EXR, no AOV folder, no temporary file


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP])
def test_a_signal_while_writing_leaves_no_temporary_file(
    tmp_path, capsys, monkeypatch, gpu, signum
):
    import OpenEXR

    class File:
        def __init__(self, *args: object) -> None:
            pass

        def __enter__(self) -> File:
            return self

        def __exit__(self, *args: object) -> None:
            pass

        def write(self, path: str) -> None:
            Path(path).write_bytes(b"half an EXR")
            os.kill(os.getpid(), signum)

    monkeypatch.setattr(OpenEXR, "File", File)
    (tmp_path / "o.png").write_bytes(OLD)
    before = snapshot(tmp_path)
    argv = render("-o", str(tmp_path / "o.png"), "--hdr-out", str(tmp_path / "h.exr"))
    code, line = run(argv, capsys)
    assert code == 128 + signum
    assert "terminated" in line
    assert snapshot(tmp_path) == before
    assert signal.getsignal(signum) is signal.SIG_DFL or callable(signal.getsignal(signum))


def test_bench_json_written_after_a_good_run(tmp_path, capsys, gpu):
    out = tmp_path / "b.json"
    argv = ["bench", "--size", "8x8", "--lights", "1", "--frames", "1", "--warmup", "0"]
    assert main([*argv, "--techniques", "forward", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["results"][0]["technique"] == "forward"


@pytest.fixture
def full_disk(tmp_path):
    """A 64 KiB tmpfs, where mounting is allowed (root with CAP_SYS_ADMIN)."""
    mount = tmp_path / "full"
    mount.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mount)],
        capture_output=True,
        check=False,
    )
    if done.returncode != 0:
        pytest.skip("cannot mount a small tmpfs here (needs root with CAP_SYS_ADMIN)")
    yield mount
    subprocess.run(["umount", str(mount)], check=False)


def test_a_really_full_disk(full_disk, capsys, gpu):
    (full_disk / "o.png").write_bytes(OLD)
    argv = ["render", "builtin:spheres", "--size", "256x256", "--env", "none"]
    code, line = run(
        [*argv, "-o", str(full_disk / "o.png"), "--hdr-out", str(full_disk / "h.exr")], capsys
    )
    assert code == 5 and "No space left on device" in line
    assert sorted(p.name for p in full_disk.iterdir()) == ["o.png"]
    assert (full_disk / "o.png").read_bytes() == OLD
