"""AOV files: float32 .npy of each surface output plus a PNG preview a person can look at."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from froxel.io import OutputSet, save_npy, save_png

AOV_FILES = (
    "depth",
    "distance",
    "position",
    "normal",
    "normal_camera",
    "base_color",
    "metallic",
    "roughness",
    "occlusion",
    "alpha",
    "uv",
    "shadow",
    "velocity",
)
# uint32 outputs (scene/semantics.py numbering, 0 = background) and their colourised PNGs.
ID_FILES = ("instance_id", "mesh_id", "material_id", "semantic_id")
GBUFFER_LAYERS = ("albedo", "normal", "metal_rough", "depth", "emissive")
# Every file name the two folders can receive (checked before rendering).
AOV_FILE_NAMES = tuple(f"{n}.{ext}" for n in (*AOV_FILES, *ID_FILES) for ext in ("npy", "png"))
DEBUG_VIEW_FILE_NAMES = (
    *(f"gbuffer_{n}.png" for n in GBUFFER_LAYERS),
    "light_count.npy",
    "light_count.png",
    "gbuffer.png",
    "shadow_cascades.png",
)
Writer = Callable[[Path], None]


def _to_u8(values: np.ndarray) -> np.ndarray:
    return np.clip(values * 255.0 + 0.5, 0, 255).astype(np.uint8)


def preview(name: str, values: np.ndarray, coverage: np.ndarray) -> np.ndarray:
    """An 8-bit picture of one AOV: depth near = bright, position normalised to the covered
    bounds, normals as 0.5 + 0.5 n, base colour sRGB-encoded, velocity's x and y in red and
    green around grey, scalars as grey."""
    if name in ("depth", "distance"):
        d = np.where(coverage, values, np.nan)
        lo, hi = (np.nanmin(d), np.nanmax(d)) if coverage.any() else (0.0, 1.0)
        img = np.where(coverage, 1.0 - (values - lo) / max(hi - lo, 1e-12), 0.0)
    elif name == "position":
        p = values[coverage] if coverage.any() else np.zeros((1, 3))
        lo, hi = p.min(axis=0), p.max(axis=0)
        img = np.where(coverage[..., None], (values - lo) / np.maximum(hi - lo, 1e-12), 0.0)
    elif name in ("normal", "normal_camera"):
        img = np.where(coverage[..., None], values * 0.5 + 0.5, 0.0)
    elif name == "uv":
        rg = np.where(coverage[..., None], values - np.floor(values), 0.0)
        img = np.concatenate([rg, np.zeros((*values.shape[:2], 1))], axis=-1)
    elif name == "base_color":
        c = np.clip(values, 0.0, 1.0)
        img = np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    elif name == "velocity":
        # x in red, y in green around mid grey, the largest motion at the extremes.
        peak = max(float(np.abs(values).max()), 1e-6)
        rg = 0.5 + 0.5 * values / peak
        img = np.concatenate([rg, np.full((*values.shape[:2], 1), 0.5)], axis=-1)
    else:
        img = values
    return _to_u8(img)


def _npy(values: np.ndarray) -> Writer:
    return lambda p: save_npy(p, values)


def _png(image: np.ndarray) -> Writer:
    return lambda p: save_png(p, image)


def id_colors(ids: np.ndarray) -> np.ndarray:
    """A distinct colour per id (a hash of it), black for 0 (the background)."""
    x = ids.astype(np.uint64)
    x = (x * np.uint64(0x9E3779B1)) & np.uint64(0xFFFFFFFF)
    x ^= x >> np.uint64(15)
    rgb = np.stack([(x >> np.uint64(s)) & np.uint64(255) for s in (0, 8, 16)], axis=-1)
    rgb = (rgb.astype(np.uint16) * 3 // 4 + 64).astype(np.uint8)  # no near-black ids
    return np.where((ids > 0)[..., None], rgb, 0).astype(np.uint8)


def aov_files(aovs: dict[str, np.ndarray]) -> dict[str, Writer]:
    """File name -> writer of each AOV file (float32 .npy and its PNG preview; the ids as
    uint32 .npy and a colourised PNG)."""
    coverage = aovs["coverage"]
    files: dict[str, Writer] = {}
    for name in AOV_FILES:
        files[f"{name}.npy"] = _npy(aovs[name].astype(np.float32))
        files[f"{name}.png"] = _png(preview(name, aovs[name], coverage))
    for name in ID_FILES:
        ids = aovs[name].astype(np.uint32)
        files[f"{name}.npy"] = _npy(ids)
        files[f"{name}.png"] = _png(id_colors(ids))
    return files


def write_aovs(directory: Path, aovs: dict[str, np.ndarray]) -> list[Path]:
    """Write the AOV files into ``directory``, all or none."""
    return _write_all(directory, aov_files(aovs))


def _write_all(directory: Path, files: dict[str, Writer]) -> list[Path]:
    out = OutputSet()
    for name, write in files.items():
        out.add(directory / name, write)
    out.commit()
    return [directory / name for name in files]


# Mikhailov 2019, "Turbo, An Improved Rainbow Colormap for Visualization": polynomial fit.
_TURBO = np.array(
    [
        [0.13572138, 4.61539260, -42.66032258, 132.13108234, -152.94239396, 59.28637943],
        [0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604],
        [0.10667330, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973],
    ]
)


def heat_map(counts: np.ndarray, peak: float) -> np.ndarray:
    """Light counts as Turbo colours (0 lights: black), scaled so ``peak`` is red."""
    x = np.clip(counts / max(peak, 1.0), 0.0, 1.0)
    powers = np.stack([x**k for k in range(6)], axis=-1)
    rgb = np.clip(powers @ _TURBO.T, 0.0, 1.0)
    return _to_u8(np.where((counts > 0)[..., None], rgb, 0.0))


def debug_view_files(debug: dict[str, np.ndarray]) -> dict[str, Writer]:
    """File name -> writer of each debug view: the G-buffer layers (albedo, normal,
    metallic/roughness, depth, emissive), the light-count heat map, gbuffer.png with the
    views side by side, and the shadow cascades (one colour per cascade, darker in the light's
    shadow)."""
    files: dict[str, Writer] = {}
    views: list[np.ndarray] = []
    if "gbuffer.albedo_metallic" in debug:
        am = debug["gbuffer.albedo_metallic"]
        nr = debug["gbuffer.normal_roughness"]
        pd = debug["gbuffer.position_depth"]
        eo = debug["gbuffer.emissive_occlusion"]
        covered = pd[..., 3] > 0
        layers = {
            "albedo": preview("base_color", am[..., :3], covered),
            "normal": preview("normal", nr[..., :3], covered),
            "metal_rough": _to_u8(
                np.stack([am[..., 3], nr[..., 3], np.zeros_like(am[..., 3])], axis=-1)
                * covered[..., None]
            ),
            "depth": np.repeat(
                preview("depth", np.where(covered, pd[..., 3], np.inf), covered)[..., None],
                3,
                axis=-1,
            ),
            "emissive": preview(
                "base_color", eo[..., :3] / max(float(eo[..., :3].max()), 1e-6), covered
            ),
        }
        for name, image in layers.items():
            files[f"gbuffer_{name}.png"] = _png(image)
            views.append(image)
    if "light_count" in debug:
        counts = debug["light_count"][..., 0]
        files["light_count.npy"] = _npy(counts.astype(np.float32))
        image = heat_map(counts, float(counts.max()))
        files["light_count.png"] = _png(image)
        views.append(image)
    if views:
        files["gbuffer.png"] = _png(np.concatenate(views, axis=1))
    if "shadow_cascades" in debug:
        colors = debug["shadow_cascades"][..., :3].astype(np.float32)
        files["shadow_cascades.png"] = _png(
            preview("base_color", colors, np.ones(colors.shape[:2], bool))
        )
    return files


def write_debug_views(directory: Path, debug: dict[str, np.ndarray]) -> list[Path]:
    """Write the debug views into ``directory``, all or none."""
    return _write_all(directory, debug_view_files(debug))
