"""Draws docs/images/camera_sky.png (builtin:spheres under the sky from morning to sunset, AgX)
and docs/images/camera_aa.png (one crop of a slanted edge and thin bars with every AA mode)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from froxel.render import Renderer
from froxel.scene.builtin import load_builtin
from froxel.scene.environment import Environment, Sky

ROOT = Path(__file__).resolve().parents[1]


def label(image: np.ndarray, text: str) -> np.ndarray:
    img = Image.fromarray(image)
    draw = ImageDraw.Draw(img)
    draw.rectangle((0, 0, 8 + 7 * len(text), 16), fill=(0, 0, 0))
    draw.text((4, 2), text, fill=(255, 255, 255))
    return np.asarray(img)


def sky_strip() -> np.ndarray:
    scene = load_builtin("spheres")
    tiles = []
    for hour in (7.0, 10.0, 13.0, 18.5):
        r = Renderer(size=(320, 240), env=Environment.sky(Sky.at_time(hour)), tonemap="agx",
                     spp=4)  # fmt: skip
        tiles.append(label(r.render(scene).image[..., :3], f"sky:time={hour:g}"))
    return np.concatenate(tiles, axis=1)


def aa_strip() -> np.ndarray:
    from tests.test_antialiasing import CAMERA, renderer, thin_scene

    scene = thin_scene()
    tiles = []
    modes = [("none", {}), ("fxaa", {"aa": "fxaa"}), ("smaa", {"aa": "smaa"}),
             ("msaa 4x", {"aa": "msaa", "hdr_format": "rgba16float"}),
             ("taa (16 frames)", {"aa": "taa", "spp": 16}), ("--spp 16", {"spp": 16})]  # fmt: skip
    for name, settings in modes:
        image = renderer((64, 64), **settings).render(scene, camera=CAMERA).image[..., :3]
        big = np.asarray(Image.fromarray(image).resize((192, 192), Image.NEAREST))
        tiles.append(label(big, name))
    return np.concatenate(tiles, axis=1)


def main() -> None:
    out = ROOT / "docs" / "images"
    Image.fromarray(sky_strip()).save(out / "camera_sky.png")
    Image.fromarray(aa_strip()).save(out / "camera_aa.png")
    print(f"wrote {out / 'camera_sky.png'} and {out / 'camera_aa.png'}")


if __name__ == "__main__":
    main()
