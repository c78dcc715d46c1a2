"""AOV files: float32 .npy of each surface output plus a PNG preview a person can look at."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from froxel.io import write_npy, write_png

AOV_FILES = ("depth", "position", "normal", "base_color", "metallic", "roughness", "occlusion")


def _to_u8(values: np.ndarray) -> np.ndarray:
    return np.clip(values * 255.0 + 0.5, 0, 255).astype(np.uint8)


def preview(name: str, values: np.ndarray, coverage: np.ndarray) -> np.ndarray:
    """An 8-bit picture of one AOV: depth near = bright, position normalised to the covered
    bounds, normals as 0.5 + 0.5 n, base colour sRGB-encoded, scalars as grey."""
    if name == "depth":
        d = np.where(coverage, values, np.nan)
        lo, hi = (np.nanmin(d), np.nanmax(d)) if coverage.any() else (0.0, 1.0)
        img = np.where(coverage, 1.0 - (values - lo) / max(hi - lo, 1e-12), 0.0)
    elif name == "position":
        p = values[coverage] if coverage.any() else np.zeros((1, 3))
        lo, hi = p.min(axis=0), p.max(axis=0)
        img = np.where(coverage[..., None], (values - lo) / np.maximum(hi - lo, 1e-12), 0.0)
    elif name == "normal":
        img = np.where(coverage[..., None], values * 0.5 + 0.5, 0.0)
    elif name == "base_color":
        c = np.clip(values, 0.0, 1.0)
        img = np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    else:
        img = values
    return _to_u8(img)


def write_aovs(directory: Path, aovs: dict[str, np.ndarray]) -> list[Path]:
    coverage = aovs["coverage"]
    written = []
    for name in AOV_FILES:
        written.append(write_npy(directory / f"{name}.npy", aovs[name].astype(np.float32)))
        written.append(write_png(directory / f"{name}.png", preview(name, aovs[name], coverage)))
    return written
