"""froxel.io writes atomically: a writer that fails half way leaves the old file and no
temporary file; success replaces the file."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from froxel import io

IMAGE = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)
OLD_BYTES = b"the previous, good file"


def _write_half(target: object) -> None:
    """What a library's save might leave behind when it dies half way."""
    if isinstance(target, str | Path):
        Path(target).write_bytes(b"x" * 32)
    else:  # an open binary file
        target.write(b"x" * 32)  # type: ignore[attr-defined]


def break_pil_save(monkeypatch: pytest.MonkeyPatch, exc: BaseException) -> None:
    from PIL import Image

    def save(self: object, fp: object, *args: object, **kwargs: object) -> None:
        _write_half(fp)
        raise exc

    monkeypatch.setattr(Image.Image, "save", save)


def break_numpy_save(monkeypatch: pytest.MonkeyPatch, exc: BaseException) -> None:
    def save(file: object, *args: object, **kwargs: object) -> None:
        _write_half(file)
        raise exc

    monkeypatch.setattr(np, "save", save)


def break_write_text(monkeypatch: pytest.MonkeyPatch, exc: BaseException) -> None:
    def write_text(self: Path, *args: object, **kwargs: object) -> None:
        _write_half(self)
        raise exc

    monkeypatch.setattr(Path, "write_text", write_text)


def break_exr_file(monkeypatch: pytest.MonkeyPatch, exc: BaseException) -> None:
    import OpenEXR

    class File:
        def __init__(self, *args: object) -> None:
            pass

        def __enter__(self) -> File:
            return self

        def __exit__(self, *args: object) -> None:
            pass

        def write(self, path: str) -> None:
            _write_half(path)
            raise exc

    monkeypatch.setattr(OpenEXR, "File", File)


RGB = IMAGE.astype(np.float32) / 7
# name -> (writer, how to break the library call it makes, file name)
CASES = {
    "png": (lambda p: io.write_png(p, IMAGE), break_pil_save, "out.png"),
    "npy": (lambda p: io.write_npy(p, IMAGE), break_numpy_save, "out.npy"),
    "hdr-npy": (lambda p: io.write_hdr(p, RGB), break_numpy_save, "out.npy"),
    "hdr-exr": (lambda p: io.write_hdr(p, RGB), break_exr_file, "out.exr"),
    "json": (lambda p: io.write_json(p, {"a": 1}), break_write_text, "out.json"),
}


@pytest.mark.parametrize(
    "exc", [OSError("disk full"), KeyboardInterrupt()], ids=["error", "interrupt"]
)
@pytest.mark.parametrize("case", sorted(CASES))
def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path, monkeypatch, case, exc):
    write, breaker, name = CASES[case]
    path = tmp_path / name
    path.write_bytes(OLD_BYTES)
    breaker(monkeypatch, exc)
    with pytest.raises(type(exc)):
        write(path)
    assert path.read_bytes() == OLD_BYTES
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


@pytest.mark.parametrize("case", sorted(CASES))
def test_successful_write_replaces_the_file(tmp_path, case):
    write, _, name = CASES[case]
    path = tmp_path / name
    path.write_bytes(OLD_BYTES)
    write(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]
    if name.endswith(".png"):
        from PIL import Image

        np.testing.assert_array_equal(np.asarray(Image.open(path)), IMAGE)
    elif case == "npy":
        np.testing.assert_array_equal(np.load(path), IMAGE)
    elif case == "hdr-npy":
        np.testing.assert_array_equal(np.load(path), RGB)
    elif case == "hdr-exr":
        np.testing.assert_array_equal(_read_exr(path), RGB)
    else:
        assert json.loads(path.read_text()) == {"a": 1}


def test_writers_create_missing_folders(tmp_path):
    path = tmp_path / "a" / "b" / "image.png"
    io.write_png(path, IMAGE)
    assert path.is_file()


def _read_exr(path: Path) -> np.ndarray:
    import OpenEXR

    with OpenEXR.File(str(path)) as f:
        channels = f.channels()
        if "RGB" in channels:
            return np.asarray(channels["RGB"].pixels)
        return np.stack([channels[c].pixels for c in "RGB"], axis=-1)


@pytest.mark.parametrize("name", ["r.png", "r.hdr", "r", "r.npy.txt"])
def test_write_hdr_refuses_other_extensions(tmp_path, name):
    with pytest.raises(ValueError, match=r"\.npy or \.exr"):
        io.write_hdr(tmp_path / name, np.zeros((2, 2, 3), np.float32))
    assert list(tmp_path.iterdir()) == []
