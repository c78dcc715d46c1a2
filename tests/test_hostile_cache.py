"""A generated corpus of cache entries that lie: truncated, empty, bit-flipped, wrongly shaped,
all-NaN, all-zero (with a valid checksum: what a broken driver writes), made for other
settings, of an old format, and names taken by a FIFO, a folder, a socket, a link or a huge
file. Each is ignored with exactly one warning naming it, never blocks, and is recomputed;
through a render, the image is the one a clean cache gives."""

from __future__ import annotations

import hashlib
import json
import os
import socket
import struct
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from froxel import cache
from froxel.cache import CacheKey, CacheWarning

KEY = CacheKey.of("test", shaders="abc", size=4)
GOOD = {"lut": np.linspace(0.0, 1.0, 64, dtype=np.float16).reshape(4, 4, 4)}


def lut_like(arrays) -> str | None:
    """The kind of check a caller gives: shape, finite, range, not all zero."""
    a = arrays.get("lut")
    if a is None or a.shape != (4, 4, 4):
        return "shape"
    if cache.finite_within(arrays, 0.0, 1.0):
        return "range"
    return "all zero" if not a.any() else None


def entry(arrays=None, key: CacheKey = KEY) -> bytes:
    return cache.encode(key, GOOD if arrays is None else arrays)


def header_and_body(blob: bytes) -> tuple[dict, bytes]:
    n = struct.unpack_from("<I", blob, len(cache.MAGIC))[0]
    start = len(cache.MAGIC) + 4
    return json.loads(blob[start : start + n]), blob[start + n :]


def with_header(header: dict, body: bytes) -> bytes:
    raw = json.dumps(header).encode()
    return cache.MAGIC + struct.pack("<I", len(raw)) + raw + body


def edited(change: Callable[[dict], None]) -> Callable[[Path], None]:
    def build(path: Path) -> None:
        header, body = header_and_body(entry())
        change(header)
        path.write_bytes(with_header(header, body))

    return build


def flip(offset_from_end: int) -> Callable[[Path], None]:
    def build(path: Path) -> None:
        blob = bytearray(entry())
        blob[len(blob) - offset_from_end] ^= 0x10
        path.write_bytes(bytes(blob))

    return build


def write(data: bytes) -> Callable[[Path], None]:
    return lambda path: path.write_bytes(data)


def array_field(field: str, value: object) -> Callable[[dict], None]:
    def change(header: dict) -> None:
        header["arrays"][0][field] = value

    return change


def npz(path: Path) -> None:
    with open(path, "wb") as f:
        np.savez(f, **GOOD)


def unix_socket(path: Path) -> None:
    cwd = os.getcwd()
    os.chdir(path.parent)  # socket paths are limited to about 100 bytes
    try:
        s = socket.socket(socket.AF_UNIX)
        s.bind(path.name)
        s.close()
    finally:
        os.chdir(cwd)


def huge_sparse_file(path: Path) -> None:
    with open(path, "wb") as f:
        f.truncate(cache.MAX_ENTRY_BYTES + 1)


def with_valid_checksum(values: np.ndarray) -> Callable[[Path], None]:
    return write(entry({"lut": values}))


BAD: dict[str, Callable[[Path], None]] = {
    "zero bytes": write(b""),
    "magic only": write(cache.MAGIC),
    "half an entry": lambda p: p.write_bytes(entry()[: len(entry()) // 2]),
    "one byte short": lambda p: p.write_bytes(entry()[:-1]),
    "header cut": lambda p: p.write_bytes(entry()[: len(cache.MAGIC) + 10]),
    "bit flip in the data": flip(3),
    "bit flip in the header": lambda p: p.write_bytes(
        entry()[:30] + bytes([entry()[30] ^ 0x01]) + entry()[31:]
    ),
    "bit flip in the magic": lambda p: p.write_bytes(b"G" + entry()[1:]),
    "an old .npz": npz,
    "text": write(b"not a cache entry\n"),
    "header length 4 GB": lambda p: p.write_bytes(cache.MAGIC + b"\xff\xff\xff\xff" + b"{}"),
    "header not JSON": lambda p: p.write_bytes(cache.MAGIC + struct.pack("<I", 5) + b"{{{{{"),
    "header without arrays": edited(lambda h: h.pop("arrays")),
    "arrays not a list": edited(lambda h: h.update(arrays={"lut": 1})),
    "made for other settings": write(entry(key=CacheKey.of("test", shaders="abc", size=8))),
    "made by other shaders": write(entry(key=CacheKey.of("test", shaders="abd", size=4))),
    "made by another version": edited(
        lambda h: h.update(key=h["key"].replace('"froxel": "', '"froxel": "0.0.0-'))
    ),
    "float64 record": edited(array_field("dtype", "float64")),
    "object record": edited(array_field("dtype", "object")),
    "shape against bytes": edited(array_field("shape", [4, 4, 8])),
    "negative shape": edited(array_field("shape", [-4, -4, 4])),
    "shape not numbers": edited(array_field("shape", ["a"])),
    "offset past the end": edited(array_field("offset", 10**9)),
    "negative offset": edited(array_field("offset", -16)),
    "checksum of other data": edited(array_field("sha256", hashlib.sha256(b"x").hexdigest())),
    "wrong shape, valid checksum": with_valid_checksum(np.zeros((2, 2, 4), np.float16)),
    "all NaN, valid checksum": with_valid_checksum(np.full((4, 4, 4), np.nan, np.float16)),
    "all inf, valid checksum": with_valid_checksum(np.full((4, 4, 4), np.inf, np.float16)),
    "all zero, valid checksum": with_valid_checksum(np.zeros((4, 4, 4), np.float16)),
    "too bright, valid checksum": with_valid_checksum(np.full((4, 4, 4), 9.0, np.float16)),
    "a FIFO": lambda p: os.mkfifo(p),
    "a folder": lambda p: p.mkdir(),
    "a socket": unix_socket,
    "a link to /dev/zero": lambda p: p.symlink_to("/dev/zero"),
    "a link to a good entry": lambda p: (
        p.with_name("elsewhere").write_bytes(entry()),
        p.symlink_to(p.with_name("elsewhere")),
    ),
    "larger than any entry": huge_sparse_file,
}


@pytest.fixture
def cache_dir(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv("FROXEL_CACHE_DIR", str(tmp_path / "cache"))
    (tmp_path / "cache").mkdir()
    return tmp_path / "cache"


def test_corpus_is_large():
    assert len(BAD) >= 30


def test_a_good_entry_round_trips_and_a_missing_one_is_silent(cache_dir, recwarn):
    assert cache.load(KEY, lut_like) is None
    cache.store(KEY, GOOD)
    loaded = cache.load(KEY, lut_like)
    assert loaded is not None and loaded.keys() == GOOD.keys()
    np.testing.assert_array_equal(loaded["lut"], GOOD["lut"])
    assert not recwarn.list
    assert [p.name for p in cache_dir.iterdir()] == [KEY.path.name]


def test_keys_name_everything_that_made_the_entry():
    paths = {
        CacheKey.of("test", shaders="abc", size=4).path,
        CacheKey.of("test", shaders="abd", size=4).path,
        CacheKey.of("test", shaders="abc", size=8).path,
        CacheKey.of("other", shaders="abc", size=4).path,
    }
    assert len(paths) == 4
    assert CacheKey.of("t", a=1, b=2).path == CacheKey.of("t", b=2, a=1).path


@pytest.mark.timeout(20)
@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_entry_is_ignored_with_one_warning_and_replaced(name, cache_dir):
    BAD[name](KEY.path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert cache.load(KEY, lut_like) is None
    messages = [str(w.message) for w in caught]
    assert len(messages) == 1 and issubclass(caught[0].category, CacheWarning), messages
    assert str(KEY.path) in messages[0] and "computing it again" in messages[0]
    # The recomputed entry replaces it (a folder cannot be replaced: that warns once more).
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        cache.store(KEY, GOOD)
    if name == "a folder":
        assert len(caught) == 1 and "cannot write to the cache" in str(caught[0].message)
        return
    assert not caught
    assert KEY.path.is_file() and not KEY.path.is_symlink()
    assert cache.load(KEY, lut_like) is not None
    assert not [p for p in cache_dir.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("kind", ["a file", "under a file"])
def test_a_cache_that_cannot_be_written_warns_once(tmp_path, monkeypatch, kind):
    blocker = tmp_path / "blocker"
    blocker.write_bytes(b"x")
    where = blocker if kind == "a file" else blocker / "cache"
    monkeypatch.setenv("FROXEL_CACHE_DIR", str(where))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        cache.store(KEY, GOOD)
        assert cache.load(KEY, lut_like) is None
    assert len(caught) == 1 and "cannot write to the cache" in str(caught[0].message)
    assert blocker.read_bytes() == b"x"


# --- through the renderer --------------------------------------------------------------------
def _poison(path: Path, change: Callable[[dict[str, np.ndarray]], None]) -> None:
    """Rewrite an entry with its arrays changed and a valid checksum: what a broken driver's
    results look like to the cache."""
    header, _ = header_and_body(path.read_bytes())
    arrays = cache._decode(path.read_bytes(), _key_of(header))
    change(arrays)
    path.write_bytes(cache.encode(_key_of(header), arrays))


def _key_of(header: dict) -> CacheKey:
    data = json.loads(header["key"])
    kind = data.pop("kind")
    data.pop("froxel")
    return CacheKey.of(kind, **data)


def _render(gpu) -> np.ndarray:
    from froxel.render.ibl import IblSettings
    from froxel.render.renderer import Renderer
    from froxel.scene.builtin import load_builtin

    small = IblSettings(sky_size=16, irradiance_size=4, min_face_size=8)
    renderer = Renderer(size=(24, 16), ibl=small, gpu=gpu)
    return renderer.render(load_builtin("spheres"), hdr=True).hdr


def _zero(arrays: dict[str, np.ndarray]) -> None:
    for name in list(arrays):
        if name != "source_mean":
            arrays[name] = np.zeros_like(arrays[name])


def _nan(arrays: dict[str, np.ndarray]) -> None:
    arrays["irradiance"] = np.full_like(arrays["irradiance"], np.nan)


def _white(arrays: dict[str, np.ndarray]) -> None:
    for name in list(arrays):
        arrays[name] = np.ones_like(arrays[name])


def _no_aerial(arrays: dict[str, np.ndarray]) -> None:
    del arrays["aerial"]


def _nan_aerial(arrays: dict[str, np.ndarray]) -> None:
    arrays["aerial"] = np.full_like(arrays["aerial"], np.nan)


def _opaque_air(arrays: dict[str, np.ndarray]) -> None:
    arrays["aerial"][..., 3] = 2.0  # a transmittance above 1: the air would add light


POISONED_MAPS = {
    "all zero": _zero,
    "NaN irradiance": _nan,
    "all one": _white,
    "no aerial LUT": _no_aerial,
    "NaN aerial LUT": _nan_aerial,
    "aerial transmittance above 1": _opaque_air,
}


@pytest.mark.parametrize("name", sorted(POISONED_MAPS))
def test_a_poisoned_sky_entry_renders_the_right_sky(name, gpu, cache_dir):
    reference = _render(gpu)
    (entry_path,) = cache_dir.glob("ibl-*.fxc")
    _poison(entry_path, POISONED_MAPS[name])
    with pytest.warns(CacheWarning, match="ignoring the cache entry") as caught:
        again = _render(gpu)
    assert len([w for w in caught if "ibl-" in str(w.message)]) == 1
    np.testing.assert_allclose(again, reference, rtol=1e-6)
    # The recomputed maps replaced the poisoned ones: a third render warns nothing.
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        _render(gpu)


@pytest.mark.timeout(60)
def test_a_fifo_named_like_the_entries_does_not_hang_a_render(gpu, cache_dir):
    reference = _render(gpu)
    for path in cache_dir.glob("*.fxc"):
        path.unlink()
        os.mkfifo(path)
    with pytest.warns(CacheWarning, match="not a regular file"):
        np.testing.assert_allclose(_render(gpu), reference, rtol=1e-6)
    assert all(p.is_file() for p in cache_dir.glob("*.fxc"))


def test_a_poisoned_lut_is_recomputed(gpu, cache_dir):
    from froxel.gpu.resources import read_texture
    from froxel.render.shared import SharedResources

    first = read_texture(gpu.device, SharedResources(gpu).dfg_lut)
    (lut,) = cache_dir.glob("dfg_lut-*.fxc")
    _poison(lut, _white)  # every lobe reflecting twice the light that arrives
    with pytest.warns(CacheWarning, match="directional albedo above 1"):
        second = read_texture(gpu.device, SharedResources(gpu).dfg_lut)
    np.testing.assert_array_equal(second, first)


def test_an_unwritable_cache_only_costs_a_warning(gpu, tmp_path, monkeypatch):
    blocker = tmp_path / "blocker"
    blocker.write_bytes(b"x")
    monkeypatch.setenv("FROXEL_CACHE_DIR", str(blocker))
    with pytest.warns(CacheWarning, match="cannot write to the cache"):
        hdr = _render(gpu)
    assert np.isfinite(hdr).all() and hdr.max() > 0
