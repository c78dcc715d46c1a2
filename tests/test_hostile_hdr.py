"""A generated corpus of HDR environment files that lie (Radiance .hdr and OpenEXR): broken
headers and exposures, sizes the file cannot hold or memory cannot afford, truncated and
overflowing scanlines, names taken by FIFOs and folders. Each fails with an AssetError naming
the file (and the byte, where there is one), quickly and with bounded memory; and the decoder
reads every orientation, reduces while decoding and clips what float16 cannot hold."""

from __future__ import annotations

import math
import os
import struct
import subprocess
import sys
import tracemalloc
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from froxel.errors import AssetError, AssetWarning, UnsupportedError
from froxel.scene import environment as env
from tests.test_ibl_environment import make_map, rgbe_decoded, write_rgbe

HEADER = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n"
MAX_TRACED = 16 * 2**20  # bytes a refused file may make Python allocate


def rgbe_file(header: bytes, resolution: bytes, body: bytes = b"") -> Callable[[Path], Path]:
    def build(tmp: Path) -> Path:
        path = tmp / "map.hdr"
        path.write_bytes(header + b"\n" + resolution + b"\n" + body)
        return path

    return build


def exposure(value: bytes) -> Callable[[Path], Path]:
    body = bytes([128, 128, 128, 129]) * 8
    return rgbe_file(HEADER + b"EXPOSURE=" + value + b"\n", b"-Y 2 +X 4", body)


def good_file(rle: bool, h: int = 8) -> Callable[[Path], Path]:
    def build(tmp: Path) -> Path:
        write_rgbe(tmp / "map.hdr", make_map(h), rle=rle)
        return tmp / "map.hdr"

    return build


def cut(build: Callable[[Path], Path], keep: Callable[[int], int]) -> Callable[[Path], Path]:
    def wrapped(tmp: Path) -> Path:
        path = build(tmp)
        data = path.read_bytes()
        path.write_bytes(data[: keep(len(data))])
        return path

    return wrapped


def rle_row(width: int, codes: bytes) -> bytes:
    return bytes([2, 2, width >> 8, width & 255]) + codes


def exr_claiming(width: int, height: int) -> Callable[[Path], Path]:
    """A real 8x4 OpenEXR file whose header's dataWindow is patched to claim more."""

    def build(tmp: Path) -> Path:
        from froxel.io import write_exr

        path = write_exr(tmp / "map.exr", np.ones((4, 8, 3), np.float32))
        data = bytearray(path.read_bytes())
        at = data.index(b"dataWindow\x00box2i\x00") + len(b"dataWindow\x00box2i\x00") + 4
        data[at : at + 16] = struct.pack("<4i", 0, 0, width - 1, height - 1)
        path.write_bytes(bytes(data))
        return path

    return build


def exr_with(values: np.ndarray, name: str = "map.exr") -> Callable[[Path], Path]:
    def build(tmp: Path) -> Path:
        from froxel.io import write_exr

        return write_exr(tmp / name, values)

    return build


def fifo(name: str) -> Callable[[Path], Path]:
    def build(tmp: Path) -> Path:
        os.mkfifo(tmp / name)
        return tmp / name

    return build


def folder(name: str) -> Callable[[Path], Path]:
    def build(tmp: Path) -> Path:
        (tmp / name).mkdir()
        return tmp / name

    return build


def sparse(size: int) -> Callable[[Path], Path]:
    def build(tmp: Path) -> Path:
        path = tmp / "map.hdr"
        with open(path, "wb") as f:
            f.write(HEADER)
            f.truncate(size)
        return path

    return build


# name -> (build, expected text in the message, error type)
CASES: dict[str, tuple[Callable[[Path], Path], str, type[AssetError]]] = {
    "EXPOSURE=0": (exposure(b"0"), "EXPOSURE must be a positive number", AssetError),
    "EXPOSURE=-1": (exposure(b"-1"), "EXPOSURE must be a positive number", AssetError),
    "EXPOSURE=nan": (exposure(b"nan"), "EXPOSURE must be a positive number", AssetError),
    "EXPOSURE=inf": (exposure(b"inf"), "EXPOSURE must be a positive number", AssetError),
    "EXPOSURE=abc": (exposure(b"abc"), "EXPOSURE must be a positive number", AssetError),
    "EXPOSURE=1e-400": (exposure(b"1e-400"), "EXPOSURE must be a positive number", AssetError),
    "EXPOSURE overflows": (
        rgbe_file(HEADER + b"EXPOSURE=1e300\nEXPOSURE=1e300\n", b"-Y 2 +X 4", b"\0" * 32),
        "multiply to 0 or infinity",
        AssetError,
    ),
    "no signature": (rgbe_file(b"RADIANCE", b"-Y 2 +X 4"), "no '#?' signature", AssetError),
    "no resolution": (lambda t: _bytes(t, HEADER), "no resolution line", AssetError),
    "bad resolution": (rgbe_file(HEADER, b"-Y 2 -Y 4"), "bad resolution line", AssetError),
    "zero size": (rgbe_file(HEADER, b"-Y 0 +X 4"), "implausible size", AssetError),
    "huge side": (rgbe_file(HEADER, b"-Y 70000 +X 4"), "implausible size", AssetError),
    "pixels beyond the budget": (
        rgbe_file(HEADER, b"-Y 32768 +X 65536", b"\2\2\0\0"),
        "the limit is",
        AssetError,
    ),
    "pixels beyond the budget, transposed": (
        rgbe_file(HEADER, b"+X 65536 -Y 32768"),
        "the limit is",
        AssetError,
    ),
    "XYZE pixels": (
        rgbe_file(b"#?RADIANCE\nFORMAT=32-bit_rle_xyze\n", b"-Y 2 +X 4"),
        "xyze",
        UnsupportedError,
    ),
    "flat, truncated": (cut(good_file(False), lambda n: n - 7), "truncated", AssetError),
    "flat, half": (cut(good_file(False), lambda n: n // 2), "truncated", AssetError),
    "rle, truncated": (cut(good_file(True), lambda n: n - 3), "scanline", AssetError),
    "rle, one byte left": (cut(good_file(True), lambda n: n - 1), "scanline", AssetError),
    "rle width mismatch": (
        rgbe_file(HEADER, b"-Y 1 +X 16", rle_row(17, b"")),
        "width does not match",
        AssetError,
    ),
    "rle run overflows": (
        rgbe_file(HEADER, b"-Y 1 +X 16", rle_row(16, bytes([128 + 100, 7]))),
        "run overflows",
        AssetError,
    ),
    "rle empty literal": (
        rgbe_file(HEADER, b"-Y 1 +X 16", rle_row(16, bytes([0, 1]))),
        "literal run is empty",
        AssetError,
    ),
    "rle literal overflows": (
        rgbe_file(HEADER, b"-Y 1 +X 16", rle_row(16, bytes([100]) + b"\1" * 100)),
        "overflows",
        AssetError,
    ),
    "repeat with no pixel": (
        rgbe_file(HEADER, b"-Y 1 +X 4", bytes([1, 1, 1, 3]) + b"\0" * 12),
        "repeat marker with no pixel",
        AssetError,
    ),
    "repeat overflows": (
        rgbe_file(HEADER, b"-Y 1 +X 4", bytes([9, 9, 9, 130, 1, 1, 1, 200])),
        "repeat overflows",
        AssetError,
    ),
    "not 2:1": (lambda t: _rgbe(t, make_map(8)[:, :12]), "2:1", UnsupportedError),
    "a FIFO named .hdr": (fifo("map.hdr"), "not a regular file", AssetError),
    "a folder named .hdr": (folder("map.hdr"), "not a regular file", AssetError),
    "missing": (lambda t: t / "map.hdr", "no such environment file", AssetError),
    "larger than any map": (sparse(env.MAX_ENV_FILE_BYTES + 1), "the limit is", AssetError),
    "EXR claims a huge window": (exr_claiming(100_000, 50_000), "the limit is", AssetError),
    "EXR cut short": (
        cut(exr_with(np.ones((8, 16, 3), np.float32)), lambda n: n // 2),
        "cannot read OpenEXR",
        AssetError,
    ),
    "EXR holds NaN": (exr_with(np.full((4, 8, 3), np.nan, np.float32)), "NaN", AssetError),
    "EXR is text": (lambda t: _bytes(t, b"not an exr", "map.exr"), "OpenEXR", AssetError),
    "EXR not 2:1": (exr_with(np.ones((4, 4, 3), np.float32)), "2:1", UnsupportedError),
    "a FIFO named .exr": (fifo("map.exr"), "not a regular file", AssetError),
    "other extension": (lambda t: _bytes(t, b"x", "map.png"), ".hdr", UnsupportedError),
}


def _rgbe(tmp: Path, img: np.ndarray) -> Path:
    write_rgbe(tmp / "map.hdr", img, rle=True)
    return tmp / "map.hdr"


def _bytes(tmp: Path, data: bytes, name: str = "map.hdr") -> Path:
    (tmp / name).write_bytes(data)
    return tmp / name


def test_corpus_is_large():
    assert len(CASES) >= 30


@pytest.mark.timeout(30)
@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_map_is_refused(name, tmp_path):
    build, text, error = CASES[name]
    path = build(tmp_path)
    tracemalloc.start()
    try:
        with pytest.raises(AssetError) as info:
            env.load_equirect(path, max_width=8192)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert isinstance(info.value, error), info.value
    assert info.value.path == str(path) and str(info.value).startswith(str(path))
    assert text in str(info.value), str(info.value)
    assert peak < MAX_TRACED, f"{peak / 2**20:.1f} MiB traced"


@pytest.mark.timeout(30)
def test_a_fifo_named_like_a_map_does_not_hang_the_environment(tmp_path):
    os.mkfifo(tmp_path / "map.hdr")
    with pytest.raises(AssetError, match="not a regular file"):
        env.Environment.parse(str(tmp_path / "map.hdr"))


# --- what is decoded ----------------------------------------------------------------------------
ORIENTATIONS = {
    # resolution line -> the stored scanlines of an image (rows first, then transposed)
    "-Y {h} +X {w}": lambda img: img,
    "+Y {h} +X {w}": lambda img: img[::-1],
    "-Y {h} -X {w}": lambda img: img[:, ::-1],
    "+Y {h} -X {w}": lambda img: img[::-1, ::-1],
    "+X {w} -Y {h}": lambda img: img.transpose(1, 0, 2),
    "+X {w} +Y {h}": lambda img: img[::-1].transpose(1, 0, 2),
    "-X {w} -Y {h}": lambda img: img[:, ::-1].transpose(1, 0, 2),
    "-X {w} +Y {h}": lambda img: img[::-1, ::-1].transpose(1, 0, 2),
}


@pytest.mark.parametrize("rle", [False, True])
@pytest.mark.parametrize("resolution", sorted(ORIENTATIONS))
def test_every_orientation_decodes_to_the_same_image(tmp_path, resolution, rle):
    img = make_map(16)
    h, w = img.shape[:2]
    stored = ORIENTATIONS[resolution](img)
    write_rgbe(tmp_path / "o.hdr", stored, rle=rle, resolution=resolution.format(h=h, w=w))
    out = env.load_equirect(tmp_path / "o.hdr")
    np.testing.assert_allclose(out, rgbe_decoded(img), rtol=1e-6)
    # Reduced while decoding: the same as reducing the full map afterwards.
    half = env.load_equirect(tmp_path / "o.hdr", max_width=w // 4)
    assert half.shape == (h // 4, w // 4, 3) and half.dtype == np.float32
    np.testing.assert_allclose(half, env.halve_to_width(out, w // 4), rtol=1e-5)


def test_exposure_divides_and_overbright_values_are_clipped_with_a_warning(tmp_path):
    img = make_map(8)
    write_rgbe(tmp_path / "a.hdr", img, rle=False)
    raw = (tmp_path / "a.hdr").read_bytes()
    (tmp_path / "b.hdr").write_bytes(raw.replace(b"FORMAT", b"EXPOSURE=4\nFORMAT", 1))
    np.testing.assert_allclose(
        env.load_equirect(tmp_path / "b.hdr"), rgbe_decoded(img) / 4, rtol=1e-6
    )
    bright = img.copy()
    bright[0, :3] = 1e22
    bright[1, :3] = 1e6  # a sun: kept (the cube maps are float32 where filterable)
    write_rgbe(tmp_path / "c.hdr", bright, rle=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = env.load_equirect(tmp_path / "c.hdr")
    assert out.max() == np.float32(env.MAX_RADIANCE)
    np.testing.assert_allclose(out[1, :3], 1e6, rtol=1e-2)  # RGBE keeps 8 mantissa bits
    assert len(caught) == 1 and issubclass(caught[0].category, AssetWarning)
    assert "9 values brighter than 1e+20 were clipped" in str(caught[0].message)


def test_negative_exr_values_become_zero(tmp_path):
    from froxel.io import write_exr

    values = np.ones((4, 8, 3), np.float32)
    values[0, 0] = -2.0
    out = env.load_equirect(write_exr(tmp_path / "n.exr", values))
    assert out[0, 0].tolist() == [0.0, 0.0, 0.0] and out.min() == 0.0


def _big_rle(path: Path, width: int, height: int) -> None:
    """A constant map, run-length coded: a few bytes per 127 pixels, so tiny for its size."""

    def channel(value: int) -> bytes:
        runs = [min(127, width - x) for x in range(0, width, 127)]
        return b"".join(bytes([128 + n, value]) for n in runs)

    row = rle_row(width, channel(128) + channel(100) + channel(64) + channel(129))
    path.write_bytes(HEADER + f"\n-Y {height} +X {width}\n".encode() + row * height)


PEAK_SCRIPT = """
import resource, sys
import numpy as np
from froxel.scene.environment import load_equirect
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
out = load_equirect(sys.argv[1], max_width=int(sys.argv[2]))
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(out.shape[0], out.shape[1], (after - before) * 1024, float(out[0, 0, 0]))
"""


@pytest.mark.timeout(120)
def test_peak_memory_follows_the_result_not_the_file(tmp_path):
    """A 2 MB file of an 8192 x 4096 map (34 Mpx), reduced to 2048 wide while decoding: the
    process grows by the 25 MB result and bands of 64 scanlines, never the full-size map
    (400 MB as float32; the old float64 decoding needed over 1.5 GB). Measured as the peak
    resident size of a fresh process (tracemalloc would slow the decoder tenfold)."""
    path = tmp_path / "big.hdr"
    _big_rle(path, 8192, 4096)
    assert path.stat().st_size < 3 * 2**20
    src = Path(env.__file__).resolve().parents[2]
    result = subprocess.run(
        [sys.executable, "-c", PEAK_SCRIPT, str(path), "2048"],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(src)},
        timeout=120,
        check=True,
    )
    h, w, grown, first = result.stdout.split()
    assert (int(h), int(w)) == (1024, 2048)
    assert math.isclose(float(first), (128 + 0.5) * 2.0 ** (129 - 136))
    result_bytes = 1024 * 2048 * 12
    budget = result_bytes + 64 * 8192 * 32 + path.stat().st_size + 16 * 2**20
    assert int(grown) < budget, f"grew {int(grown) / 2**20:.0f} MiB, budget {budget / 2**20:.0f}"
