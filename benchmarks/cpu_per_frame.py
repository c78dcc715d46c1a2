"""CPU cost of a frame against the object count: builtin:city at several sizes, drawn with
GPU-driven indirect drawing (frustum and occlusion culling) and with a direct draw per draw
group; the median over frames of draw()'s own CPU time (DrawnFrame.cpu_thread_ms: the calling
thread's time, without waiting for the GPU) and its wall-clock time, with the draw commands
encoded per frame.

    .venv/bin/python benchmarks/cpu_per_frame.py [--objects 100,1000,10000,20000] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys

from froxel.render import Renderer
from froxel.scene.builtin import load_builtin

MODES = (("indirect", "frustum"), ("indirect", "occlusion"), ("direct", "off"))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--objects", default="100,1000,10000,20000")
    p.add_argument("--frames", type=int, default=15)
    p.add_argument("--json", default=None)
    args = p.parse_args()
    rows = []
    for n in (int(v) for v in args.objects.split(",")):
        scene = load_builtin("city", lights=64, objects=n)
        for drawing, culling in MODES:
            r = Renderer(size=(320, 180), technique="clustered", env=None, culling=culling,
                         drawing=drawing)  # fmt: skip
            for _ in range(3):
                r.draw(scene)
            thread, wall = [], []
            for _ in range(args.frames):
                drawn = r.draw(scene, sync=False, update_lights=False)
                thread.append(drawn.cpu_thread_ms)
                wall.append(drawn.cpu_time_ms)
                r.collect(drawn)
            row = {
                "objects": len(r.gpu_scene(scene).instances),
                "drawing": drawing,
                "culling": culling,
                "cpu_thread_ms": statistics.median(thread),
                "cpu_wall_ms": statistics.median(wall),
                "draw_calls": drawn.draw_calls,
            }
            rows.append(row)
            print(
                f"{row['objects']:>7} objects  {drawing:<8} {culling:<9} "
                f"thread {row['cpu_thread_ms']:6.2f} ms  wall {row['cpu_wall_ms']:6.2f} ms  "
                f"{row['draw_calls']:>5} draw commands",
                flush=True,
            )
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"adapter": r.gpu.name, "rows": rows}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
