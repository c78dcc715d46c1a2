"""Amplification: small files that would cost far more memory than they hold. Each is refused
by a budget on what the file really contains, fast and within a stated peak, in a fresh
process (its peak resident size, which also sees C allocations); and real files of the same
shape still load. docs/gltf.md states the budgets and the peak memory per input byte."""

from __future__ import annotations

import os
import struct
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from froxel.scene.gltf import load_gltf
from froxel.scene.limits import DEFAULT_LIMITS
from tests.gltf_builder import QUAD_INDICES, QUAD_POSITIONS, GltfBuilder, jpeg_bytes
from tests.test_hostile_assets import base, crafted_png, mutated, set_in

SRC = Path(__file__).resolve().parents[1] / "src"
MIB = 2**20

# Peak-size growth of the loading process, over its size after imports; a refused file's.
PEAK_SCRIPT = """
import resource, sys
from froxel.errors import AssetError
from froxel.scene.gltf import load_gltf
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
try:
    load_gltf(sys.argv[1])
    outcome = "loaded"
except AssetError as exc:
    outcome = "refused: " + str(exc)
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print((after - before) * 1024)
print(outcome)
"""


def peak_of_loading(path: Path) -> tuple[int, str]:
    """(bytes the process grew by, "loaded" or "refused: <message>")."""
    result = subprocess.run(
        [sys.executable, "-c", PEAK_SCRIPT, str(path)],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(SRC)},
        timeout=300,
        check=True,
    )
    grown, outcome = result.stdout.strip().split("\n", 1)
    return int(grown), outcome


def oversized_jpeg(side: int) -> bytes:
    """A real 16x16 JPEG whose frame header is patched to claim side x side pixels."""
    data = bytearray(jpeg_bytes(np.full((16, 16, 3), 120, np.uint8), quality=50))
    sof = data.index(b"\xff\xc0")
    data[sof + 5 : sof + 9] = struct.pack(">HH", side, side)
    return bytes(data)


def jpeg_texture(b: GltfBuilder, data: bytes) -> int:
    return b.add("textures", {"source": b.image(data, mime="image/jpeg")})


def four_big_jpegs(tmp: Path) -> Path:
    """The issue's case: four textures, each a ~700-byte JPEG claiming 8190 x 8190."""
    b = GltfBuilder()
    textures = [jpeg_texture(b, oversized_jpeg(8190)) for _ in range(4)]
    slots = ["baseColorTexture", "metallicRoughnessTexture"]
    mat = b.material(
        pbrMetallicRoughness={s: {"index": t} for s, t in zip(slots, textures[:2], strict=True)},
        normalTexture={"index": textures[2]},
        emissiveTexture={"index": textures[3]},
    )
    uvs = np.zeros((4, 2), np.float32)
    prim = b.primitive(QUAD_POSITIONS, texcoords=(uvs,), indices=QUAD_INDICES, material=mat)
    b.scene([b.node(mesh=b.mesh(prim))], default=True)
    return b.write_gltf(tmp / "asset.gltf")


def png_beyond_deflate(tmp: Path) -> Path:
    """8000 x 8000 8-bit grey (64 MB of scanlines) from a 60-byte file: no deflate stream
    expands that far, so the pixels are not there."""
    png = crafted_png(8000, 8000, b"x\x9c\x03\x00\x00\x00\x00\x01")
    b = base()
    b.doc["images"][0] = {"bufferView": b.buffer_view(png), "mimeType": "image/png"}
    return b.write_gltf(tmp / "asset.gltf")


def sparse_over_zeros(tmp: Path) -> Path:
    """The issue's case: POSITION of 30 M vertices with no bufferView (zeros) and one sparse
    value, in about 1 KB."""

    def mutate(doc: dict) -> None:
        doc["bufferViews"].append({"buffer": 0, "byteOffset": 0, "byteLength": 16})
        view = len(doc["bufferViews"]) - 1
        doc["accessors"][0] = {
            "componentType": 5126,
            "type": "VEC3",
            "count": 30_000_000,
            "sparse": {
                "count": 1,
                "indices": {"bufferView": view, "componentType": 5125},
                "values": {"bufferView": view, "byteOffset": 4},
            },
        }
        del doc["meshes"][0]["primitives"][0]["indices"]
        for name in ("NORMAL", "TEXCOORD_0"):
            del doc["meshes"][0]["primitives"][0]["attributes"][name]

    return mutated(tmp, mutate)


def shared_accessor(tmp: Path) -> Path:
    """One 1 MB POSITION accessor used by 300 primitives: 30 M vertices to decode."""
    b = GltfBuilder()
    n = 90_000
    positions = np.random.default_rng(0).uniform(-1, 1, (n, 3)).astype(np.float32)
    prim = b.primitive(positions)
    b.scene([b.node(mesh=b.mesh(*([prim] * 300)))], default=True)
    return b.write_gltf(tmp / "asset.gltf")


def nested_empty_lists(tmp: Path) -> Path:
    """The issue's case: 63 MiB of empty JSON lists (21 M of them)."""
    count = 63 * MIB // 3
    text = b'{"asset":{"version":"2.0"},"extras":[' + b"[]," * count + b"[]]}"
    path = tmp / "asset.gltf"
    path.write_bytes(text)
    return path


def many_numbers(tmp: Path) -> Path:
    """32 M zeros in one 64 MB JSON array."""
    count = 31 * MIB
    path = tmp / "asset.gltf"
    path.write_bytes(b'{"asset":{"version":"2.0"},"extras":[' + b"0," * count + b"0]}")
    return path


# name -> (build, expected text, bound on the peak growth in bytes)
CASES: dict[str, tuple[Callable[[Path], Path], str, int]] = {
    "four 700-byte JPEGs claiming 8190^2": (four_big_jpegs, "pixels per byte", 64 * MIB),
    "PNG beyond deflate": (png_beyond_deflate, "deflate expands at most", 64 * MIB),
    "sparse accessor of 30 M over zeros": (sparse_over_zeros, "max_zero_filled", 64 * MIB),
    "one accessor in 300 primitives": (shared_accessor, "max_geometry_ratio", 320 * MIB),
    "63 MiB of nested empty lists": (nested_empty_lists, "max_json_containers", 256 * MIB),
    "32 M numbers": (many_numbers, "max_json_values", 256 * MIB),
}


@pytest.mark.timeout(120)
@pytest.mark.parametrize("name", sorted(CASES))
def test_amplifying_file_is_refused_within_its_peak(name, tmp_path):
    build, text, bound = CASES[name]
    path = build(tmp_path)
    grown, outcome = peak_of_loading(path)
    assert outcome.startswith(f"refused: {path}") and text in outcome, outcome
    assert grown < bound, f"peak grew {grown / MIB:.0f} MiB (bound {bound / MIB:.0f} MiB)"


def test_brackets_and_commas_inside_strings_are_not_counted(tmp_path):
    """Counting is on the text, but a string full of brackets is one value."""
    path = mutated(tmp_path, lambda d: set_in(d, "asset/generator", "[{," * 1_500_000))
    assert load_gltf(path).meshes


def _mesh_file(tmp: Path, vertices: int) -> Path:
    rng = np.random.default_rng(1)
    positions = rng.uniform(-1, 1, (vertices, 3)).astype(np.float32)
    normals = np.tile(np.array([0, 0, 1], np.float32), (vertices, 1))
    uvs = rng.uniform(0, 1, (vertices, 2)).astype(np.float32)
    indices = rng.integers(0, vertices, 3 * vertices).astype(np.uint32)
    b = GltfBuilder()
    prim = b.primitive(positions, normals=normals, texcoords=(uvs,), indices=indices)
    b.scene([b.node(mesh=b.mesh(prim))], default=True)
    return b.write_glb(tmp / "mesh.glb")


@pytest.mark.timeout(120)
def test_a_real_mesh_loads_within_the_documented_peak(tmp_path):
    """A 1 M-vertex float32 mesh (44 MB .glb): loads, and the loader's peak stays within the
    bound docs/gltf.md states, 6 bytes per input byte plus 64 MiB (measured: about 4.4; the
    file, its accessors' copies, float32 attributes and the primitive's arrays)."""
    path = _mesh_file(tmp_path, 1_000_000)
    size = path.stat().st_size
    grown, outcome = peak_of_loading(path)
    assert outcome == "loaded"
    assert grown < 6 * size + 64 * MIB, f"peak grew {grown / size:.2f} bytes per input byte"


def test_the_budgets_leave_room_for_real_geometry():
    """Quantized and strip geometry decode to several times their bytes, well inside the
    ratio; only shared or zero-filled accessors reach it."""
    assert DEFAULT_LIMITS.max_geometry_ratio >= 12  # uint8 strips: 12 decoded bytes per byte
    assert DEFAULT_LIMITS.max_zero_filled_elements >= 2**20


def test_an_honest_jpeg_of_the_same_build_loads(tmp_path):
    b = GltfBuilder()
    tex = jpeg_texture(b, jpeg_bytes(np.full((8, 8, 3), 200, np.uint8)))
    mat = b.material(pbrMetallicRoughness={"baseColorTexture": {"index": tex}})
    uvs = np.zeros((4, 2), np.float32)
    prim = b.primitive(QUAD_POSITIONS, texcoords=(uvs,), indices=QUAD_INDICES, material=mat)
    b.scene([b.node(mesh=b.mesh(prim))], default=True)
    scene = load_gltf(b.write_gltf(tmp_path / "ok.gltf"))
    assert scene.images[0].pixels.shape == (8, 8, 4)
