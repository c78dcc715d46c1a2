"""Float64 twins of shaders/tonemap.wgsl and the sRGB transfer functions of common.wgsl, written
from their sources (names as the WGSL). Colours are (..., 3)."""

from __future__ import annotations

import numpy as np

# Hill 2016, BakingLab ACES.hlsl, as published (row-major: out = M @ in).
# sRGB => XYZ => D65_2_D60 => AP1 => RRT_SAT
ACES_INPUT = np.array(
    [
        [0.59719, 0.35458, 0.04823],
        [0.07600, 0.90834, 0.01566],
        [0.02840, 0.13383, 0.83777],
    ]
)
# ODT_SAT => XYZ => D60_2_D65 => sRGB
ACES_OUTPUT = np.array(
    [
        [1.60475, -0.53108, -0.07367],
        [-0.10208, 1.10813, -0.00605],
        [-0.00327, -0.07276, 1.07602],
    ]
)


def rrt_and_odt_fit(v: np.ndarray) -> np.ndarray:
    """Hill's rational fit of the ACES RRT + sRGB ODT (BakingLab RRTAndODTFit)."""
    a = v * (v + 0.0245786) - 0.000090537
    b = v * (0.983729 * v + 0.4329510) + 0.238081
    return a / b


def tonemap_aces_fitted(color: np.ndarray) -> np.ndarray:
    """Hill 2016, BakingLab ACESFitted: saturate(ODT_mat @ fit(RRT_mat @ color))."""
    c = np.asarray(color, np.float64)
    v = c @ ACES_INPUT.T
    return np.clip(rrt_and_odt_fit(v) @ ACES_OUTPUT.T, 0.0, 1.0)


def tonemap_pbr_neutral(color: np.ndarray) -> np.ndarray:
    """Khronos PBR Neutral tone mapper (KhronosGroup/ToneMapping, PBR_Neutral reference GLSL)."""
    c = np.array(color, np.float64, copy=True)
    start_compression = 0.8 - 0.04
    desaturation = 0.15
    x = c.min(axis=-1, keepdims=True)
    offset = np.where(x < 0.08, x - 6.25 * x * x, 0.04)
    c = c - offset
    peak = c.max(axis=-1, keepdims=True)
    d = 1.0 - start_compression
    new_peak = 1.0 - d * d / (peak + d - start_compression)
    g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0)
    compressed = c * (new_peak / np.where(peak > 0, peak, 1.0))
    compressed = compressed * (1.0 - g) + new_peak * g
    return np.where(peak < start_compression, c, compressed)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 sRGB OETF."""
    c = np.asarray(c, np.float64)
    return np.where(
        c <= 0.0031308, 12.92 * c, 1.055 * np.power(np.maximum(c, 0.0), 1 / 2.4) - 0.055
    )


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 sRGB EOTF."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


TONEMAPPERS = {
    "none": lambda c: np.clip(c, 0.0, 1.0),
    "aces": tonemap_aces_fitted,
    "neutral": tonemap_pbr_neutral,
}


def exposure_scale(ev100: float) -> float:
    """Lagarde & de Rousiers 2014, "Moving Frostbite to PBR", sec. 5.1: the saturation-based
    maximum luminance is 1.2 * 2^EV100; exposure = 1 / L_max."""
    return 1.0 / (1.2 * 2.0**ev100)


def display_rgb8(hdr: np.ndarray, tonemap: str, exposure: float) -> np.ndarray:
    """What the tonemap pass writes for linear radiance ``hdr``: 8-bit sRGB of the tonemapped,
    pre-exposed radiance (unorm conversion rounds to nearest)."""
    mapped = TONEMAPPERS[tonemap](np.maximum(np.asarray(hdr, np.float64) * exposure, 0.0))
    return np.round(linear_to_srgb(np.clip(mapped, 0.0, 1.0)) * 255.0)
