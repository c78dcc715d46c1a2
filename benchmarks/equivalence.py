"""Render one scene with every technique and compare each HDR image with forward's.

    python benchmarks/equivalence.py [--lights 1024] [--size 256x256] [--json FILE]

Prints PSNR (peak = the reference's maximum) and the largest per-pixel difference relative to
that peak. Used on GPUs where the test suite does not run (the tests check the same on lavapipe).
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from froxel.render.renderer import Renderer
from froxel.render.techniques import TECHNIQUES
from froxel.scene.builtin import load_builtin


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--lights", type=int, default=1024)
    p.add_argument("--size", default="256x256")
    p.add_argument("--json", default=None)
    args = p.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    scene = load_builtin("lights", lights=args.lights)
    renderer = Renderer(size=(w, h), hdr_format="rgba32float")
    reference = None
    rows = {}
    for technique in TECHNIQUES:
        renderer.technique = technique
        hdr = renderer.render(scene, hdr=True).hdr
        assert hdr is not None
        if reference is None:
            reference = hdr
        peak = float(reference.max())
        diff = np.abs(hdr - reference)
        mse = float(np.mean(diff**2))
        psnr = float("inf") if mse == 0 else 10 * np.log10(peak**2 / mse)
        rows[technique] = {"psnr_db": psnr, "max_diff_over_peak": float(diff.max() / peak)}
        print(f"{technique:<18} PSNR {psnr:8.2f} dB   max |diff| / peak {diff.max() / peak:.2e}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                {
                    "adapter": renderer.gpu.name,
                    "lights": args.lights,
                    "size": [w, h],
                    "techniques": rows,
                },
                f,
                indent=2,
            )


if __name__ == "__main__":
    main()
