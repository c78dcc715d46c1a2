"""Float64 twins of shaders/packing.wgsl (names as the WGSL)."""

from __future__ import annotations

import numpy as np


def _sign_not_zero(v: np.ndarray) -> np.ndarray:
    return np.where(v >= 0.0, 1.0, -1.0)


def oct_encode(n: np.ndarray) -> np.ndarray:
    """Cigolle et al. 2014, "A Survey of Efficient Representations for Independent Unit
    Vectors", listing 1 (float32x3_to_oct), remapped from [-1, 1]^2 to [0, 1]^2."""
    n = np.asarray(n, np.float64)
    p = n[..., :2] / np.abs(n).sum(axis=-1, keepdims=True)
    folded = (1.0 - np.abs(p[..., ::-1])) * _sign_not_zero(p)
    p = np.where(n[..., 2:3] < 0.0, folded, p)
    return p * 0.5 + 0.5


def oct_decode(e: np.ndarray) -> np.ndarray:
    """Cigolle et al. 2014, listing 1 (oct_to_float32x3), from [0, 1]^2."""
    f = np.asarray(e, np.float64) * 2.0 - 1.0
    z = 1.0 - np.abs(f[..., 0]) - np.abs(f[..., 1])
    xy = np.where((z < 0.0)[..., None], (1.0 - np.abs(f[..., ::-1])) * _sign_not_zero(f), f)
    v = np.concatenate([xy, z[..., None]], axis=-1)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)
