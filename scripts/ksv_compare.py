#!/usr/bin/env python3
"""froxel against the Khronos glTF Sample Renderer (the glTF working group's reference viewer),
model by model and environment by environment, under the same conditions.

    .venv/bin/python scripts/ksv_compare.py [--out DIR] [--size N] [--models Box,...]
        [--envs venice_sunset_1k,...] [--harness ../shared/ksv] [--assets ../shared/assets]

For every model (``<assets>/models/<name>/glTF-Binary/*.glb``) and ``.hdr`` environment of
``<assets>/environments`` it renders a reference image with the headless Sample Renderer harness
(``<harness>/render_reference.sh``, see its README.txt: Chromium + SwiftShader, no GPU needed;
the first use of an environment costs about 2.5 minutes of IBL prefiltering, then it is cached)
and the same view with froxel, and writes ``DIR/<model>__<env>.{ksv,froxel,diff}.png`` and
``DIR/results.json`` with the foreground PSNR and FLIP of each pair, printing a table.

Same conditions: the camera is the harness's own (its JSON's camera-to-world matrix, vertical
field of view and aspect); the environment orientation matches the viewer's default rotation of
90 degrees (froxel ``env_rotation = -(90 + 90) = 180`` degrees, derived in ``env_rotation``);
both images are linear radiance times exposure 1, clamped, then a pure 2.2 gamma (the viewer's
``linearTosRGB``), in 8 bits; tone mapping is off in both. froxel renders with its default
``gltf-ms`` BRDF, forward technique, no antialiasing; the viewer has 4x MSAA, which is why
the foreground mask is eroded by one pixel. The foreground is where froxel drew a surface
(its depth AOV is finite). FLIP is NVIDIA's (flip-evaluator, LDR, 67 pixels per degree), its
mean over the same mask.

The harness is copied to a cache folder first (``~/.cache/froxel/ksv-harness``) and run from
there, so the shared folder is never written; the copy keeps the viewer bundle, playwright-core
and the prefiltered environments between runs. It installs Debian's chromium with apt-get when
missing (root only).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from froxel.scene.types import CameraView

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
# render_set.sh's views: models whose default fit shows too little get an explicit camera.
CAMERAS = {"Box": "1.5,1.2,2.0,0,0,0,45"}
KSV_ROTATION = 90.0  # the viewer's default environmentRotation
GAMMA = 2.2


@dataclass
class Result:
    model: str
    environment: str
    psnr_db: float
    flip: float
    foreground_pixels: int


def env_rotation(ksv_degrees: float) -> float:
    """froxel's env_rotation that looks up the same texel as the viewer's environmentRotation.

    The viewer samples l = R_y(a) d at column atan2(l.z, l.x) (from +X towards +Z); froxel
    samples e = R_y(-r) d at atan2(e.x, -e.z) (from -Z towards +X), which is 90 degrees more.
    R_y(t) turns that azimuth by -t, so the columns agree when -a = r + 90: r = -(a + 90).
    """
    return (-(ksv_degrees + 90.0)) % 360.0


def harness_copy(harness: Path) -> Path:
    """The harness in a writable cache folder (its scripts refreshed on every run)."""
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "froxel"
    work = cache / "ksv-harness"
    work.mkdir(parents=True, exist_ok=True)
    for name in ("driver.mjs", "package.json", "render_reference.sh", "setup_viewer.sh"):
        target = work / name
        target.unlink(missing_ok=True)
        shutil.copy2(harness / name, target)
        target.chmod(0o755 if name.endswith(".sh") else 0o644)
    shutil.rmtree(work / "page", ignore_errors=True)
    shutil.copytree(harness / "page", work / "page")
    for path in (work / "page").rglob("*"):
        path.chmod(0o644)
    (work / "page").chmod(0o755)
    return work


def render_reference(work: Path, glb: Path, hdr: Path, out: Path, size: int) -> dict:
    args = [str(work / "render_reference.sh"), str(glb), str(hdr), str(out), "--size", str(size)]
    args += ["--env-rotation", str(KSV_ROTATION), "--tonemap", "NONE"]
    if glb.stem in CAMERAS:
        args += ["--cam", CAMERAS[glb.stem]]
    done = subprocess.run(args, capture_output=True, text=True, timeout=900)
    if done.returncode != 0 or not out.is_file():
        raise RuntimeError(f"render_reference.sh failed for {glb.name}: {done.stderr[-2000:]}")
    return json.loads(out.with_suffix(".json").read_text())


def _camera(meta: dict) -> CameraView:
    """froxel's CameraView of the harness's camera: its camera-to-world matrix (column-major
    in the JSON, as gl-matrix writes it), vertical field of view and aspect."""
    from froxel.scene.types import Camera, CameraView

    cam = meta["camera"]
    world = np.array(cam["camera_to_world"], dtype=np.float64).reshape(4, 4).T
    camera = Camera(
        type="perspective",
        yfov=float(cam["yfov_rad"]),
        aspect_ratio=cam.get("aspect"),
        znear=cam.get("znear", 0.01),
        zfar=cam.get("zfar"),
    )
    return CameraView(camera, world)


def render_froxel(glb: Path, hdr: Path, meta: dict, size: int) -> tuple[np.ndarray, np.ndarray]:
    """Gamma-2.2 8-bit image and foreground mask of froxel's render of the same view."""
    from froxel.render.renderer import Renderer
    from froxel.scene.gltf import load_gltf

    renderer = Renderer(
        size=(size, size),
        env=str(hdr),
        env_rotation=env_rotation(KSV_ROTATION),
        tonemap="none",
    )
    frame = renderer.render(load_gltf(glb), camera=_camera(meta), hdr=True, aovs=True)
    assert frame.hdr is not None
    exposure = float(meta.get("exposure", 1.0))
    display = np.clip(frame.hdr.astype(np.float64) * exposure, 0.0, 1.0) ** (1.0 / GAMMA)
    image = np.round(display * 255.0).astype(np.uint8)
    return image, np.isfinite(frame.aovs["depth"])


def _eroded(mask: np.ndarray) -> np.ndarray:
    out = mask.copy()
    padded = np.pad(mask, 1, constant_values=False)
    h, w = mask.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            out &= padded[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]
    return out


def compare(reference: np.ndarray, test: np.ndarray, mask: np.ndarray) -> tuple[float, float]:
    """Foreground PSNR (dB, peak 1) and mean FLIP of two 8-bit RGB images over ``mask``."""
    import flip_evaluator

    a = reference.astype(np.float64) / 255.0
    b = test.astype(np.float64) / 255.0
    mse = float(np.mean((a[mask] - b[mask]) ** 2))
    psnr = math.inf if mse == 0.0 else 10.0 * math.log10(1.0 / mse)
    error_map, _, _ = flip_evaluator.evaluate(
        a.astype(np.float32), b.astype(np.float32), "LDR", applyMagma=False
    )
    error = np.asarray(error_map, np.float64)
    if error.ndim == 3:
        error = error[..., 0]
    return psnr, float(error[mask].mean())


def run(args: argparse.Namespace) -> list[Result]:
    from froxel.io import write_png

    harness, assets = Path(args.harness), Path(args.assets)
    if not (harness / "render_reference.sh").is_file():
        raise SystemExit(f"no Sample Renderer harness at {harness}")
    work = harness_copy(harness)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    models = sorted((assets / "models").glob("*/glTF-Binary/*.glb"))
    envs = sorted((assets / "environments").glob("*.hdr"))
    if args.models:
        models = [m for m in models if m.stem in args.models.split(",")]
    if args.envs:
        envs = [e for e in envs if e.stem in args.envs.split(",")]
    if not models or not envs:
        raise SystemExit(f"no models or .hdr environments selected in {assets}")
    results = []
    for hdr in envs:
        for glb in models:
            name = f"{glb.stem}__{hdr.stem}"
            ksv_png = out / f"{name}.ksv.png"
            meta = render_reference(work, glb, hdr, ksv_png, args.size)
            from PIL import Image

            reference = np.asarray(Image.open(ksv_png).convert("RGB"))
            image, covered = render_froxel(glb, hdr, meta, args.size)
            write_png(out / f"{name}.froxel.png", image)
            diff = np.abs(reference.astype(int) - image.astype(int)).max(axis=-1)
            write_png(out / f"{name}.diff.png", np.clip(diff * 4, 0, 255).astype(np.uint8))
            mask = _eroded(covered)
            psnr, flip = compare(reference, image, mask)
            results.append(Result(glb.stem, hdr.stem, psnr, flip, int(mask.sum())))
            print(f"{glb.stem:24} {hdr.stem:22} PSNR {psnr:6.2f} dB  FLIP {flip:.4f}", flush=True)
    (out / "results.json").write_text(
        json.dumps(
            {
                "size": args.size,
                "env_rotation_ksv": KSV_ROTATION,
                "env_rotation_froxel": env_rotation(KSV_ROTATION),
                "results": [asdict(r) for r in results],
            },
            indent=1,
        )
    )
    return results


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    parser.add_argument("--out", default=str(ROOT / "out" / "ksv"), help="output folder")
    parser.add_argument("--size", type=int, default=256, help="square image size (pixels)")
    parser.add_argument("--models", default="", help="comma-separated model names (default all)")
    parser.add_argument("--envs", default="", help="comma-separated .hdr stems (default all)")
    parser.add_argument("--harness", default=str(SHARED / "ksv"), help="the KSV harness folder")
    parser.add_argument("--assets", default=str(SHARED / "assets"), help="the sample assets")
    return parser


def main(argv: list[str] | None = None) -> int:
    run(build_parser().parse_args(argv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
