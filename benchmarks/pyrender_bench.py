"""pyrender's side of ``froxel bench --batch``: render the exported scene at the exported camera
poses, colour + depth read back per frame, and print frames per second as JSON.

Runs in its own environment (pyrender pins old PyOpenGL; benchmarks/pyrender_env.sh makes it):

    benchmarks/.venv-pyrender/bin/python benchmarks/pyrender_bench.py SCENE.npz --frames 100

PYOPENGL_PLATFORM picks the headless GL: osmesa (Mesa's software GL) or egl.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("scene", help="the .npz froxel bench --batch writes")
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--warmup", type=int, default=5)
    args = parser.parse_args()
    os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
    import pyrender

    data = np.load(args.scene)
    w, h = (int(v) for v in data["size"])
    scene = pyrender.Scene(bg_color=[0.0, 0.0, 0.0, 1.0], ambient_light=[0.0, 0.0, 0.0])
    for k in range(int(data["meshes"])):
        material = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=data[f"color_{k}"],
            metallicFactor=float(data[f"metallic_{k}"]),
            roughnessFactor=float(data[f"roughness_{k}"]),
        )
        prim = pyrender.Primitive(
            positions=data[f"positions_{k}"],
            normals=data[f"normals_{k}"],
            indices=data[f"indices_{k}"].reshape(-1, 3),
            material=material,
        )
        scene.add(pyrender.Mesh([prim]), pose=data[f"pose_{k}"])
    for pose, intensity, color in zip(
        data["sun_poses"], data["sun_intensity"], data["sun_color"], strict=True
    ):
        scene.add(pyrender.DirectionalLight(color=color, intensity=float(intensity)), pose=pose)
    camera = pyrender.PerspectiveCamera(yfov=float(data["yfov"]), znear=float(data["znear"]))
    camera_node = scene.add(camera, pose=data["camera_poses"][0])
    renderer = pyrender.OffscreenRenderer(w, h)
    poses = data["camera_poses"]
    for i in range(args.warmup):
        scene.set_pose(camera_node, poses[i % len(poses)])
        renderer.render(scene)
    started = time.perf_counter()
    for i in range(args.frames):
        scene.set_pose(camera_node, poses[i % len(poses)])
        color, depth = renderer.render(scene)
    seconds = time.perf_counter() - started
    renderer.delete()
    print(
        json.dumps(
            {
                "renderer": f"pyrender {pyrender.__version__} ({os.environ['PYOPENGL_PLATFORM']})",
                "frames": args.frames,
                "seconds": seconds,
                "fps": args.frames / seconds,
                "color_shape": list(color.shape),
                "depth_max": float(depth.max()),
            }
        )
    )


if __name__ == "__main__":
    main()
