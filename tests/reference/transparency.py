"""Float64 twins of shaders/transparency.wgsl (same names and argument order), and the
composites the transparency modes must produce for a stack of layers over a background
(docs/transparency.md). Layers are premultiplied RGBA: rgb = alpha x radiance."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

LAYERS = 16  # TRANSPARENCY_LAYERS of gpu/layouts.py: the exact mode's sorted layers per pixel


def over(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Porter & Duff 1984, premultiplied: src + (1 - src.a) dst."""
    src, dst = np.asarray(src, np.float64), np.asarray(dst, np.float64)
    return src + (1.0 - src[..., 3:4]) * dst


def oit_weight(view_depth: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """McGuire & Bavoil 2013, eq. 7."""
    z = np.abs(np.asarray(view_depth, np.float64))
    w = 10.0 / (1e-5 + (z / 5.0) ** 2 + (z / 200.0) ** 6)
    return np.asarray(alpha, np.float64) * np.clip(w, 1e-2, 3e3)


def resolve_weighted(accum: np.ndarray, revealage: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """McGuire & Bavoil 2013, eq. 6: (sum C w / sum a w) (1 - prod(1 - a)) + dst prod(1 - a)."""
    accum = np.asarray(accum, np.float64)
    r = np.asarray(revealage, np.float64)[..., None]
    a = accum[..., 3:4]
    color = np.where(a > 0, accum[..., :3] / np.where(a > 0, a, 1.0), 0.0)
    out = np.concatenate([color * (1.0 - r), 1.0 - r], axis=-1)
    return out + r * np.asarray(dst, np.float64)


def composite_sorted(layers: Sequence[tuple[np.ndarray, float]], dst: np.ndarray) -> np.ndarray:
    """The exact composite: (premultiplied RGBA, view depth) layers "over" dst, farthest first."""
    out = np.asarray(dst, np.float64)
    for color, _ in sorted(layers, key=lambda layer: -layer[1]):
        out = over(color, out)
    return out


def composite_weighted(layers: Sequence[tuple[np.ndarray, float]], dst: np.ndarray) -> np.ndarray:
    """Weighted blended OIT of the layers over dst, with the weights of ``oit_weight``."""
    accum = np.zeros(4)
    revealage = 1.0
    for color, depth in layers:
        color = np.asarray(color, np.float64)
        accum = accum + color * oit_weight(depth, color[3])
        revealage *= 1.0 - color[3]
    return resolve_weighted(accum, np.array(revealage), dst)


def composite_exact(layers: Sequence[tuple[np.ndarray, float]], dst: np.ndarray) -> np.ndarray:
    """Exact mode with its fallback: the LAYERS nearest layers sorted "over" the weighted
    blended composite of the others over dst."""
    ordered = sorted(layers, key=lambda layer: layer[1])
    return composite_sorted(ordered[:LAYERS], composite_weighted(ordered[LAYERS:], dst))
