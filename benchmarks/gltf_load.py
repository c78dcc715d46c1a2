"""Load time of a large glTF: writes a binary glTF of one textured, tessellated sheet of about
TRIANGLES triangles (positions, normals, UVs, uint32 indices) with tests/gltf_builder.py, then
times ``froxel info`` on it: parsing and decoding (``loaded in``) and the GPU upload.

    .venv/bin/python benchmarks/gltf_load.py [--triangles 1000000] [--out /tmp/big.glb]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.gltf_builder import GltfBuilder  # noqa: E402


def write_sheet(path: Path, triangles: int) -> Path:
    n = max(2, int(np.sqrt(triangles / 2)) + 1)  # vertices per side
    u, v = np.meshgrid(
        np.linspace(0, 1, n, dtype=np.float32), np.linspace(0, 1, n, dtype=np.float32)
    )
    pos = np.stack([u * 2 - 1, 0.1 * np.sin(8 * u) * np.cos(6 * v), v * 2 - 1], -1).reshape(-1, 3)
    normals = np.tile(np.array([0, 1, 0], np.float32), (n * n, 1))
    uv = np.stack([u, v], -1).reshape(-1, 2)
    k = np.arange(n - 1)
    a = (k[:, None] * n + k[None, :]).ravel().astype(np.uint32)
    indices = np.stack([a, a + n, a + n + 1, a, a + n + 1, a + 1], 1).ravel()
    b = GltfBuilder()
    texture = (np.random.default_rng(0).random((256, 256, 4)) * 255).astype(np.uint8)
    material = b.material(pbrMetallicRoughness={"baseColorTexture": {"index": b.texture(texture)}})
    mesh = b.mesh(b.primitive(pos, normals=normals, texcoords=(uv,), indices=indices,
                              material=material))  # fmt: skip
    b.scene([b.node(mesh=mesh)], default=True)
    return b.write_glb(path)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--triangles", type=int, default=1_000_000)
    p.add_argument("--out", type=Path, default=Path("/tmp/froxel-big.glb"))
    args = p.parse_args()
    t0 = time.perf_counter()
    path = write_sheet(args.out, args.triangles)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB) in {time.perf_counter() - t0:.1f} s")
    return subprocess.call([sys.executable, "-m", "froxel", "info", str(path)])


if __name__ == "__main__":
    sys.exit(main())
