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


# Wrensch 2023, "Minimal AgX Implementation" (GLSL mat3 constructors are column-major: these
# are their transposes, out = M @ in).
AGX_INSET = np.array(
    [
        [0.842479062253094, 0.0784335999999992, 0.0792237451477643],
        [0.0423282422610123, 0.878468636469772, 0.0791661274605434],
        [0.0423756549057051, 0.0784336, 0.879142973793104],
    ]
)
AGX_OUTSET = np.array(
    [
        [1.19687900512017, -0.0980208811401368, -0.0990297440797205],
        [-0.0528968517574562, 1.15190312990417, -0.0989611768448433],
        [-0.0529716355144438, -0.0980434501171241, 1.15107367264116],
    ]
)
AGX_MIN_EV, AGX_MAX_EV = -12.47393, 4.026069
# look -> (slope, power, saturation) of the ASC CDL applied to the display-encoded signal.
AGX_LOOKS = {
    "base": ((1.0, 1.0, 1.0), (1.0, 1.0, 1.0), 1.0),
    "punchy": ((1.0, 1.0, 1.0), (1.35, 1.35, 1.35), 1.4),
    "golden": ((1.0, 0.9, 0.5), (0.8, 0.8, 0.8), 0.8),
}


def agx_contrast(x: np.ndarray) -> np.ndarray:
    """The 6th-order polynomial fit of AgX's default contrast sigmoid."""
    return (
        15.5 * x**6 - 40.14 * x**5 + 31.96 * x**4 - 6.868 * x**3 + 0.4298 * x**2 + 0.1191 * x
    ) - 0.00232


def tonemap_agx(color: np.ndarray, look: str = "base") -> np.ndarray:
    """Inset, log2 encoding, sigmoid, look (ASC CDL), outset, 2.2 EOTF; clamped to [0, 1]."""
    c = np.asarray(color, np.float64)
    v = np.clip(np.log2(np.maximum(c @ AGX_INSET.T, 1e-10)), AGX_MIN_EV, AGX_MAX_EV)
    v = agx_contrast((v - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV))
    slope, power, saturation = AGX_LOOKS[look]
    luma = (v @ np.array([0.2126, 0.7152, 0.0722]))[..., None]
    graded = np.maximum(v * np.array(slope), 0.0) ** np.array(power)
    v = luma + saturation * (graded - luma)
    return np.clip(np.maximum(v @ AGX_OUTSET.T, 0.0) ** 2.2, 0.0, 1.0)


TONEMAPPERS = {
    "none": lambda c: np.clip(c, 0.0, 1.0),
    "aces": tonemap_aces_fitted,
    "neutral": tonemap_pbr_neutral,
    "agx": tonemap_agx,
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
