"""Affine transforms in glTF's conventions: column vectors, quaternions as (x, y, z, w)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def translation(t: Sequence[float]) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = t
    return m


def quaternion_matrix(q: Sequence[float]) -> np.ndarray:
    """Rotation matrix of a unit quaternion (x, y, z, w); the quaternion is normalised first."""
    x, y, z, w = (float(v) for v in q)
    n = x * x + y * y + z * z + w * w
    if n < 1e-30:
        return np.eye(3)
    s = 2.0 / n
    return np.array(
        [
            [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
            [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
            [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)],
        ]
    )


def trs(
    t: Sequence[float] = (0.0, 0.0, 0.0),
    r: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
    s: Sequence[float] = (1.0, 1.0, 1.0),
) -> np.ndarray:
    """glTF node matrix T * R * S."""
    m = np.eye(4)
    m[:3, :3] = quaternion_matrix(r) * np.asarray(s, float)[None, :]
    m[:3, 3] = t
    return m


def normal_matrix(model: np.ndarray) -> np.ndarray:
    """Inverse transpose of the upper 3x3, as a 4x4; a singular matrix gives zeros (such an
    object has no area to shade)."""
    out = np.zeros((4, 4))
    upper = model[:3, :3]
    if abs(np.linalg.det(upper)) > 1e-30:
        out[:3, :3] = np.linalg.inv(upper).T
    out[3, 3] = 1.0
    return out
