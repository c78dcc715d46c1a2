"""Resident memory over a loop of frames, per technique: finds leaks on any adapter.

    python benchmarks/memory_growth.py [--frames 400] [--size 64x64] [--draw] [--json FILE]

Each technique renders ``builtin:lights`` (64 lights, default sky) ``--frames`` times after a
warm-up (``--draw``: draw() without readback); the report is resident KB gained per frame,
from the lowest of the first and of the last quarter of samples (transient spikes ignored).
tests/test_leak.py asserts the same on lavapipe.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
from pathlib import Path

from froxel.render.renderer import Renderer
from froxel.render.techniques import TECHNIQUES
from froxel.scene.builtin import load_builtin


def resident_bytes() -> int:
    return int(Path("/proc/self/statm").read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=400, help="measured frames per technique")
    p.add_argument("--size", default="64x64", help="image size WxH")
    p.add_argument("--draw", action="store_true", help="draw() without reading pixels back")
    p.add_argument("--json", default=None, help="also write the results as JSON here")
    args = p.parse_args()
    w, h = (int(v) for v in args.size.lower().split("x"))
    scene = load_builtin("lights", lights=64)
    renderer = Renderer(size=(w, h))
    results: dict[str, float] = {}
    for technique in TECHNIQUES:
        renderer.technique = technique
        for i in range(20):
            renderer.render(scene, time_s=i / 60.0)
        samples = []
        for i in range(args.frames):
            if args.draw:
                renderer.draw(scene, time_s=i / 60.0)
            else:
                renderer.render(scene, time_s=i / 60.0)
            if i % 10 == 0:
                gc.collect()
                samples.append(resident_bytes())
        window = max(1, len(samples) // 4)
        between = max(1, (len(samples) - window) * 10)
        results[technique] = (min(samples[-window:]) - min(samples[:window])) / between / 1024
        print(f"{technique:<18} {results[technique]:8.1f} KB/frame  ({samples[-1] / 2**20:.0f} MB)")
    if args.json:
        meta = renderer.gpu.describe()
        out = {"adapter": meta["adapter"], "backend": meta["backend"], "kb_per_frame": results}
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
