"""froxel's disk cache of computed data (image-based-lighting maps, the split-sum LUT).

An entry is named by the SHA-256 of its key: everything that produced it (froxel's version,
the shader text, the adapter, its backend and driver, the parameters), and that key is
stored inside the entry again and compared on load, with each array's dtype, shape and SHA-256
and a plausibility check of the values the caller gives. Only regular files are read, opened
without blocking (a FIFO named like an entry cannot hang a render), and entries are written
to a temporary file and renamed. A bad entry costs one warning and a recomputation (which
replaces it); a cache that cannot be written costs one warning.

Layout of an entry: ``FROXEL-CACHE\\0\\0\\0\\1``, a little-endian u32 header length, the UTF-8
JSON header ``{"key": ..., "arrays": [{"name", "dtype", "shape", "offset", "nbytes",
"sha256"}, ...]}``, then the arrays' bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import struct
import tempfile
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

MAGIC = b"FROXEL-CACHE\0\0\0\1"
MAX_ENTRY_BYTES = 1 << 30
MAX_HEADER_BYTES = 1 << 20
DTYPES = {"float16": np.float16, "float32": np.float32}

# Returns why the arrays are implausible, or None when they are fine.
Validator = Callable[[Mapping[str, np.ndarray]], str | None]


class CacheWarning(UserWarning):
    """A cache entry was ignored (and recomputed) or could not be written."""


def cache_dir() -> Path:
    """Where froxel keeps computed data: $FROXEL_CACHE_DIR, else $XDG_CACHE_HOME/froxel, else
    ~/.cache/froxel."""
    if os.environ.get("FROXEL_CACHE_DIR"):
        return Path(os.environ["FROXEL_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "froxel"


def froxel_version() -> str:
    from froxel import __version__

    return __version__


@dataclass(frozen=True)
class CacheKey:
    """What produced an entry: ``kind`` names the file, ``fields`` (str -> str, e.g. shader
    digest, adapter, sizes) with froxel's version make up the key."""

    kind: str
    fields: tuple[tuple[str, str], ...]

    @classmethod
    def of(cls, kind: str, **fields: object) -> CacheKey:
        return cls(kind, tuple(sorted((k, str(v)) for k, v in fields.items())))

    @property
    def text(self) -> str:
        data = {"kind": self.kind, "froxel": froxel_version(), **dict(self.fields)}
        return json.dumps(data, sort_keys=True)

    @property
    def path(self) -> Path:
        digest = hashlib.sha256(self.text.encode()).hexdigest()
        return cache_dir() / f"{self.kind}-{digest[:32]}.fxc"


def _warn(message: str) -> None:
    warnings.warn(CacheWarning(message), stacklevel=3)


def load(key: CacheKey, validate: Validator | None = None) -> dict[str, np.ndarray] | None:
    """The arrays of ``key``'s entry, or None: missing (silently), or bad (one warning)."""
    path = key.path
    try:
        data = _read_entry(path)
        if data is None:
            return None
        arrays = _decode(data, key)
        reason = validate(arrays) if validate is not None else None
        if reason is not None:
            raise ValueError(reason)
    except (OSError, ValueError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        _warn(f"ignoring the cache entry {path} ({why}); computing it again")
        return None
    return arrays


def store(key: CacheKey, arrays: Mapping[str, np.ndarray]) -> None:
    """Write ``key``'s entry (through a temporary file and a rename, which also replaces a
    FIFO or link squatting on the name: the folder is froxel's); failures only warn, since a
    missing cache costs time, not results."""
    path = key.path
    blob = encode(key, arrays)
    tmp: Path | None = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        tmp = Path(name)
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        why = exc.strerror or str(exc)
        _warn(f"cannot write to the cache in {path.parent} ({why}); results are not kept")
    finally:
        if tmp is not None:
            tmp.unlink(missing_ok=True)


def encode(key: CacheKey, arrays: Mapping[str, np.ndarray]) -> bytes:
    entries, chunks, offset = [], [], 0
    for name, array in arrays.items():
        a = np.ascontiguousarray(array)
        if a.dtype.name not in DTYPES:
            raise TypeError(f"cache arrays are float16 or float32, not {a.dtype}")
        raw = a.tobytes()
        entries.append(
            {
                "name": name,
                "dtype": a.dtype.name,
                "shape": list(a.shape),
                "offset": offset,
                "nbytes": len(raw),
                "sha256": hashlib.sha256(raw).hexdigest(),
            }
        )
        chunks.append(raw)
        offset += len(raw)
    header = json.dumps({"key": key.text, "arrays": entries}).encode()
    return MAGIC + struct.pack("<I", len(header)) + header + b"".join(chunks)


def _read_entry(path: Path) -> bytes | None:
    """The bytes of a regular file, or None when there is none; never blocks."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    flags |= getattr(os, "O_NOFOLLOW", 0)  # a link planted in the cache is not followed
    try:
        fd = os.open(path, flags)
    except (FileNotFoundError, NotADirectoryError):  # no entry (or no cache folder)
        return None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ValueError("not a regular file")
        if info.st_size > MAX_ENTRY_BYTES:
            raise ValueError(f"{info.st_size} bytes, more than any entry")
        with os.fdopen(os.dup(fd), "rb") as f:
            return f.read(info.st_size)  # read(n) allocates n bytes: never more than the file
    finally:
        os.close(fd)


def _decode(data: bytes, key: CacheKey) -> dict[str, np.ndarray]:
    start = len(MAGIC) + 4
    if len(data) < start or not data.startswith(MAGIC):
        raise ValueError("not a froxel cache entry of this version")
    (header_bytes,) = struct.unpack_from("<I", data, len(MAGIC))
    if header_bytes > min(MAX_HEADER_BYTES, len(data) - start):
        raise ValueError("truncated header")
    try:
        header = json.loads(data[start : start + header_bytes])
        stored_key, entries = header["key"], header["arrays"]
    except (ValueError, KeyError, TypeError):
        raise ValueError("unreadable header") from None
    if stored_key != key.text:
        raise ValueError("made by other settings, shaders, adapter or froxel version")
    body = memoryview(data)[start + header_bytes :]
    arrays: dict[str, np.ndarray] = {}
    for e in entries if isinstance(entries, list) else [None]:
        arrays.update([_array(e, body)])
    return arrays


def _array(entry: Any, body: memoryview) -> tuple[str, np.ndarray]:
    try:
        name, dtype = str(entry["name"]), DTYPES[entry["dtype"]]
        shape = tuple(int(n) for n in entry["shape"])
        offset, nbytes, digest = int(entry["offset"]), int(entry["nbytes"]), entry["sha256"]
    except (KeyError, TypeError, ValueError):
        raise ValueError("unreadable array record") from None
    if any(n < 0 for n in shape) or nbytes != int(np.prod(shape)) * np.dtype(dtype).itemsize:
        raise ValueError(f"array {name}: shape {shape} does not match its {nbytes} bytes")
    if offset < 0 or offset + nbytes > len(body):
        raise ValueError(f"array {name}: truncated")
    raw = body[offset : offset + nbytes]
    if hashlib.sha256(raw).hexdigest() != digest:
        raise ValueError(f"array {name}: checksum mismatch")
    return name, np.frombuffer(raw, dtype=dtype).reshape(shape).copy()


def finite_within(arrays: Mapping[str, np.ndarray], lo: float, hi: float) -> str | None:
    """Why the arrays are not all finite and within lo..hi, or None."""
    for name, a in arrays.items():
        values = a.astype(np.float32)
        if not np.all(np.isfinite(values)):
            return f"{name} holds NaN or infinity"
        if values.size and (values.min() < lo or values.max() > hi):
            return f"{name} has values outside {lo:g}..{hi:g}"
    return None
