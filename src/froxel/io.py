"""Output files, written atomically: a temporary file in the same folder, then a rename, so an
interrupted or failed write never leaves a truncated file or replaces a good one.

:class:`OutputSet` writes the files of one command as a unit: all of them to temporary files
first, renamed only when every one was written, and all temporaries removed on any failure or
signal. Only regular files are ever replaced (a device, FIFO or folder in the way is an error),
and a symbolic link is written through, to the file it names.
"""

from __future__ import annotations

import contextlib
import json
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from froxel.errors import OutputError


def resolve_target(path: str | Path) -> Path:
    """Where writing ``path`` lands: symbolic links followed to the file they name."""
    return Path(os.path.realpath(Path(path).expanduser()))


def check_replaceable(target: Path) -> None:
    """Raise an OSError unless ``target`` is missing or a regular file."""
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        return
    if not stat.S_ISREG(mode):
        kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
        raise FileExistsError(f"{target} is {kind}; only regular files are replaced")


def _temporary(target: Path) -> Path:
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=".tmp" + target.suffix, dir=target.parent
    )
    os.close(fd)
    # mkstemp creates 0600 files; give the result the permissions a plain open() would.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    return Path(tmp)


def _sync(path: Path) -> None:
    with open(path, "rb+") as f:
        os.fsync(f.fileno())


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yields a temporary path next to ``path``; on success it replaces ``path``."""
    target = resolve_target(path)
    check_replaceable(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp_path = _temporary(target)
    try:
        yield tmp_path
        _sync(tmp_path)
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)


def atomic_write(path: str | Path, writer: Callable[[Path], Any]) -> Path:
    with atomic_path(path) as tmp:
        writer(tmp)
    return Path(path)


# --- encoders: each writes one file at the path it is given ----------------------------------
def save_png(path: Path, image: np.ndarray) -> None:
    """An 8-bit RGB or RGBA image (H, W, 3|4)."""
    from PIL import Image

    arr = np.ascontiguousarray(image, dtype=np.uint8)
    Image.fromarray(arr).save(path, format="PNG")


def save_jpeg(path: Path, image: np.ndarray) -> None:
    """An 8-bit RGB image (H, W, 3) at quality 95; JPEG has no alpha."""
    from PIL import Image

    arr = np.ascontiguousarray(image[..., :3], dtype=np.uint8)
    Image.fromarray(arr).save(path, format="JPEG", quality=95)


def save_npy(path: Path, array: np.ndarray) -> None:
    with open(path, "wb") as f:
        np.save(f, array)


def save_exr(path: Path, rgb: np.ndarray) -> None:
    """Linear float32 RGB (H, W, 3) as a ZIP-compressed scanline OpenEXR file."""
    import OpenEXR

    data = np.ascontiguousarray(rgb[..., :3], dtype=np.float32)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGB": data}) as f:
        f.write(str(path))


def save_hdr(path: Path, rgb: np.ndarray, suffix: str | None = None) -> None:
    """HDR radiance as .npy (float32 HxWx3) or .exr, by ``suffix`` (default: the path's)."""
    kind = (suffix or path.suffix).lower()
    if kind == ".npy":
        save_npy(path, np.asarray(rgb, dtype=np.float32))
    elif kind == ".exr":
        save_exr(path, rgb)
    else:
        raise ValueError(f"{path}: HDR output must end in .npy or .exr")


# Output formats by file extension.
IMAGE_FORMATS: dict[str, Callable[[Path, np.ndarray], None]] = {
    ".png": save_png,
    ".jpg": save_jpeg,
    ".jpeg": save_jpeg,
}
HDR_FORMATS = (".npy", ".exr")


def write_png(path: str | Path, image: np.ndarray) -> Path:
    """An 8-bit RGB or RGBA image (H, W, 3|4)."""
    return atomic_write(path, lambda p: save_png(p, image))


def write_npy(path: str | Path, array: np.ndarray) -> Path:
    return atomic_write(path, lambda p: save_npy(p, array))


def write_exr(path: str | Path, rgb: np.ndarray) -> Path:
    """Linear float32 RGB (H, W, 3) as a ZIP-compressed scanline OpenEXR file."""
    return atomic_write(path, lambda p: save_exr(p, rgb))


def save_json(path: Path, data: Any) -> None:
    path.write_text(json.dumps(data, indent=2, sort_keys=False) + "\n")


def write_json(path: str | Path, data: Any) -> Path:
    return atomic_write(path, lambda p: save_json(p, data))


def write_hdr(path: str | Path, rgb: np.ndarray) -> Path:
    """HDR radiance as .npy (float32 HxWx3) or .exr, by extension."""
    suffix = Path(path).suffix.lower()
    if suffix not in HDR_FORMATS:
        raise ValueError(f"{path}: HDR output must end in .npy or .exr")
    return atomic_write(path, lambda p: save_hdr(p, rgb, suffix))


# --- several files as one unit ------------------------------------------------------------------
@dataclass
class _Entry:
    given: str  # the path as the user wrote it, for messages
    target: Path
    write: Callable[[Path], Any]
    tmp: Path | None = None


@dataclass
class OutputSet:
    """Files written together: :meth:`add` each, then :meth:`commit` writes every one to a
    temporary file and renames them all only when all were written. On any failure (an
    OSError or a library's error, raised as :class:`OutputError` naming the path as given)
    or interruption, every temporary file and every folder made for them is removed, and no
    existing file has been touched."""

    entries: list[_Entry] = field(default_factory=list)

    def add(self, path: str | Path, write: Callable[[Path], Any], given: str | None = None) -> None:
        target = resolve_target(path)
        if any(e.target == target for e in self.entries):
            raise OutputError(f"{given or path}: written twice by this command")
        self.entries.append(_Entry(given or str(path), target, write))

    def commit(self) -> list[str]:
        """Write everything; returns the paths as given, in the order added."""
        made: list[Path] = []
        try:
            for e in self.entries:
                with _mapped(e, None):
                    check_replaceable(e.target)
                    made += _make_folders(e.target.parent)
                    e.tmp = _temporary(e.target)
                with _mapped(e, e.tmp):
                    e.write(e.tmp)
                    _sync(e.tmp)
            for e in self.entries:
                assert e.tmp is not None
                with _mapped(e, e.tmp):
                    check_replaceable(e.target)
                    os.replace(e.tmp, e.target)
                e.tmp = None
        finally:
            for e in self.entries:
                if e.tmp is not None:
                    e.tmp.unlink(missing_ok=True)
                    e.tmp = None
            for folder in reversed(made):
                with contextlib.suppress(OSError):
                    folder.rmdir()  # only the empty ones we made
        return [e.given for e in self.entries]


def _make_folders(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; returns those created, outermost first."""
    missing = []
    while not folder.exists():
        missing.append(folder)
        folder = folder.parent
    for f in reversed(missing):
        f.mkdir()
    return list(reversed(missing))


@contextlib.contextmanager
def _mapped(entry: _Entry, tmp: Path | None) -> Iterator[None]:
    """One-line OutputErrors from what writing raises (OSError, OpenEXR's RuntimeError,
    Pillow's ValueError), with the temporary file's name replaced by the path as given."""
    try:
        yield
    except OutputError:
        raise
    except (OSError, RuntimeError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        if tmp is not None:
            reason = reason.replace(str(tmp), entry.given)
        reason = reason.replace(str(entry.target), entry.given).strip().rstrip(".")
        raise OutputError(f"cannot write {entry.given}: {reason}") from exc
