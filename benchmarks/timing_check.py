"""Cross-check GPU timestamps against wall-clock time of fully synchronised frames.

    python benchmarks/timing_check.py [--lights 4096] [--size 1920x1080]

For a few techniques, each frame is drawn and its image read back (which waits for the GPU);
the wall time of that must be at least the GPU time the timestamps report.
"""

from __future__ import annotations

import argparse
import json
import time

from froxel.gpu.resources import read_texture
from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--lights", type=int, default=4096)
    p.add_argument("--size", default="1920x1080")
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--techniques", default="forward,deferred,clustered")
    p.add_argument("--json", default=None)
    args = p.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    scene = load_builtin("lights", lights=args.lights)
    renderer = Renderer(size=(w, h))
    rows = {}
    for technique in args.techniques.split(","):
        renderer.technique = technique
        renderer.draw(scene)
        walls, gpus = [], []
        for _ in range(args.frames):
            t0 = time.perf_counter()
            drawn = renderer.draw(scene, update_lights=False)
            read_texture(renderer.gpu.device, drawn.texture("ldr"))
            walls.append((time.perf_counter() - t0) * 1e3)
            gpus.append(sum(drawn.gpu_times_ms.values()))
        rows[technique] = {"wall_ms": walls, "gpu_ms": gpus}
        print(f"{technique:<12} wall {min(walls):9.3f} ms   gpu timestamps {min(gpus):9.3f} ms")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
