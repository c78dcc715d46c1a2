"""AOV files: float32 .npy of each surface output plus a PNG preview a person can look at."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from froxel.io import write_npy, write_png

AOV_FILES = (
    "depth",
    "position",
    "normal",
    "base_color",
    "metallic",
    "roughness",
    "occlusion",
    "shadow",
)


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


def write_debug_views(directory: Path, debug: dict[str, np.ndarray]) -> list[Path]:
    """PNG views of the G-buffer layers (albedo, normal, metallic/roughness, depth, emissive),
    the light-count heat map and the shadow cascades (one colour per cascade, darker in the
    light's shadow), plus gbuffer.png with the layers side by side."""
    written: list[Path] = []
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
            written.append(write_png(directory / f"gbuffer_{name}.png", image))
            views.append(image)
    if "light_count" in debug:
        counts = debug["light_count"][..., 0]
        written.append(write_npy(directory / "light_count.npy", counts.astype(np.float32)))
        image = heat_map(counts, float(counts.max()))
        written.append(write_png(directory / "light_count.png", image))
        views.append(image)
    if views:
        written.append(write_png(directory / "gbuffer.png", np.concatenate(views, axis=1)))
    if "shadow_cascades" in debug:
        colors = debug["shadow_cascades"][..., :3].astype(np.float32)
        image = preview("base_color", colors, np.ones(colors.shape[:2], bool))
        written.append(write_png(directory / "shadow_cascades.png", image))
    return written
