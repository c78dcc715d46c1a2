"""The outputs a batch job can name: which renderer results each needs and the file it writes
(docs/data.md)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from froxel.io import write_hdr, write_npy, write_png
from froxel.render.renderer import Frame

HDR_FORMATS = ("exr", "npy")


@dataclass(frozen=True)
class Output:
    """``needs``: "image" (always read back), "hdr" or "aovs"; ``array`` takes it from a Frame
    (and whether the background is transparent); ``write`` stores it as ``<name>.<suffix>``."""

    name: str
    needs: str
    suffix: str
    description: str
    array: Callable[[Frame, bool], np.ndarray]
    write: Callable[[Path, np.ndarray], Path]


def _color(frame: Frame, transparent: bool) -> np.ndarray:
    # RGB unless the background is transparent (then the coverage alpha matters).
    return frame.image if transparent else frame.image[..., :3]


def _hdr(frame: Frame, transparent: bool) -> np.ndarray:
    assert frame.hdr is not None
    return frame.hdr


def _aov(name: str) -> Callable[[Frame, bool], np.ndarray]:
    def get(frame: Frame, transparent: bool) -> np.ndarray:
        return np.ascontiguousarray(frame.aovs[name], dtype=np.float32)

    return get


def _npy(path: Path, array: np.ndarray) -> Path:
    return write_npy(path, array)


def _ids(name: str) -> Callable[[Frame, bool], np.ndarray]:
    def get(frame: Frame, transparent: bool) -> np.ndarray:
        return np.ascontiguousarray(frame.aovs[name], dtype=np.uint32)

    return get


_AOV_DOCS = {
    "depth": "camera-space depth along the view axis, float32, +inf where nothing was drawn",
    "position": "world-space position, float32 HxWx3",
    "normal": "world-space shading normal, float32 HxWx3",
    "base_color": "linear base colour, float32 HxWx3",
    "metallic": "metallic, float32",
    "roughness": "perceptual roughness, float32",
    "occlusion": "ambient occlusion, float32",
    "distance": "distance along the pixel's ray, float32, +inf where nothing was drawn",
    "normal_camera": "shading normal in camera axes (x right, y up, z back), float32 HxWx3",
    "alpha": "coverage alpha of the material, float32 (0 where nothing was drawn)",
    "uv": "TEXCOORD_0, float32 HxWx2",
    "shadow": "visibility of the light adding the most illuminance, float32 0..1 "
    "(1 where nothing was drawn)",
    "velocity": "pixels each surface moved since the camera entry's previous view (x right, "
    "y down), float32 HxWx2, 0 where nothing was drawn",
}
_ID_DOCS = {
    "instance_id": "node x primitive id, uint32, 0 = background",
    "mesh_id": "glTF mesh index + 1, uint32",
    "material_id": "glTF material index + 1, uint32",
    "semantic_id": 'semantic class id (node extras "class"), uint32',
}

OUTPUTS: dict[str, Output] = {
    "color": Output("color", "image", "png", "tonemapped sRGB, 8-bit", _color, write_png),
    "hdr": Output("hdr", "hdr", "exr", "linear radiance, float32 HxWx3", _hdr, write_hdr),
} | {name: Output(name, "aovs", "npy", doc, _aov(name), _npy) for name, doc in _AOV_DOCS.items()}
OUTPUTS |= {
    name: Output(name, "aovs", "npy", doc, _ids(name), _npy) for name, doc in _ID_DOCS.items()
}


def check_outputs(names: Sequence[str]) -> None:
    for i, name in enumerate(names):
        if name not in OUTPUTS:
            raise ValueError(f"unknown output {name!r} (have: {', '.join(OUTPUTS)})")
        if name in names[:i]:
            raise ValueError(f"output {name!r} is named twice")


def file_name(name: str, hdr_format: str) -> str:
    return f"{name}.{hdr_format if name == 'hdr' else OUTPUTS[name].suffix}"


def needs(names: Sequence[str]) -> tuple[bool, tuple[str, ...]]:
    """Whether the outputs need HDR radiance, and the surface AOVs they need."""
    return "hdr" in names, tuple(n for n in names if OUTPUTS[n].needs == "aovs")
