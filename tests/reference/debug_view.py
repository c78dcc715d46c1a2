"""float64 twins of shaders/debug_view.wgsl and shaders/present.wgsl (same names and order)."""

from __future__ import annotations

import numpy as np

MAPPINGS = {"color": 0, "signed": 1, "depth": 2, "scalar": 3, "heat": 4}


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 sRGB encoding."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(np.maximum(c, 0), 1 / 2.4) - 0.055)


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, np.power((c + 0.055) / 1.055, 2.4))


def turbo(x_in: np.ndarray) -> np.ndarray:
    """Ruofei Du's polynomial of Google's Turbo colour map; (..., 3) display sRGB."""
    x = np.clip(np.asarray(x_in, dtype=np.float64), 0.0, 1.0)[..., None]
    powers = np.concatenate([np.ones_like(x), x, x**2, x**3, x**4, x**5], axis=-1)
    coefficients = np.array(
        [
            [0.13572138, 4.61539260, -42.66032258, 132.13108234, -152.94239396, 59.28637943],
            [0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604],
            [0.10667330, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973],
        ]
    )
    return np.clip(powers @ coefficients.T, 0.0, 1.0)


def debug_color(v: np.ndarray, mapping: str, channel: int, scale: float) -> np.ndarray:
    """(..., 4) source texels -> (..., 3) display values in [0, 1]."""
    v = np.asarray(v, dtype=np.float64)
    c = v[..., channel]
    if mapping == "color":
        return linear_to_srgb(np.clip(v[..., :3] * scale, 0.0, 1.0))
    if mapping == "signed":
        return np.clip(v[..., :3] * 0.5 + 0.5, 0.0, 1.0)
    if mapping == "depth":
        grey = np.where(c > 0, 1.0 / (1.0 + np.maximum(c, 0) / scale), 0.0)
        return np.repeat(grey[..., None], 3, axis=-1)
    if mapping == "scalar":
        return np.repeat(np.clip(c * scale, 0.0, 1.0)[..., None], 3, axis=-1)
    return np.where((c > 0)[..., None], turbo(c / scale), 0.0)


def fs_present(image_rgb8: np.ndarray, decode_srgb: bool) -> np.ndarray:
    """What the surface holds after the present pass, as bytes: an -srgb surface encodes the
    decoded value again, a unorm one stores the value as written."""
    c = image_rgb8.astype(np.float64) / 255.0
    if decode_srgb:
        c = linear_to_srgb(srgb_to_linear(c))
    return np.round(c * 255.0).astype(np.uint8)
