"""Output files, written atomically: a temporary file in the same folder, then a rename, so an
interrupted or failed write never leaves a truncated file or replaces a good one."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yields a temporary path next to ``path``; on success it replaces ``path``."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=".tmp" + target.suffix, dir=target.parent
    )
    os.close(fd)
    tmp_path = Path(tmp)
    # mkstemp creates 0600 files; give the result the permissions a plain open() would.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)
    try:
        yield tmp_path
        with open(tmp_path, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)


def atomic_write(path: str | Path, writer: Callable[[Path], Any]) -> Path:
    with atomic_path(path) as tmp:
        writer(tmp)
    return Path(path)


def write_png(path: str | Path, image: np.ndarray) -> Path:
    """An 8-bit RGB or RGBA image (H, W, 3|4)."""
    from PIL import Image

    arr = np.ascontiguousarray(image, dtype=np.uint8)
    return atomic_write(path, lambda p: Image.fromarray(arr).save(p, format="PNG"))


def write_npy(path: str | Path, array: np.ndarray) -> Path:
    def save(p: Path) -> None:
        with open(p, "wb") as f:
            np.save(f, array)

    return atomic_write(path, save)


def write_exr(path: str | Path, rgb: np.ndarray) -> Path:
    """Linear float32 RGB (H, W, 3) as a ZIP-compressed scanline OpenEXR file."""
    import OpenEXR

    data = np.ascontiguousarray(rgb[..., :3], dtype=np.float32)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}

    def save(p: Path) -> None:
        with OpenEXR.File(header, {"RGB": data}) as f:
            f.write(str(p))

    return atomic_write(path, save)


def write_json(path: str | Path, data: Any) -> Path:
    text = json.dumps(data, indent=2, sort_keys=False) + "\n"
    return atomic_write(path, lambda p: p.write_text(text))


def write_hdr(path: str | Path, rgb: np.ndarray) -> Path:
    """HDR radiance as .npy (float32 HxWx3) or .exr, by extension."""
    suffix = Path(path).suffix.lower()
    if suffix == ".npy":
        return write_npy(path, np.asarray(rgb, dtype=np.float32))
    if suffix == ".exr":
        return write_exr(path, rgb)
    raise ValueError(f"{path}: HDR output must end in .npy or .exr")
