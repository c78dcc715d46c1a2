"""Float64 reversed-Z projection helpers, derived independently of scene/camera.py: the
conventional [0, 1]-depth projections (D3D style, view space looking down -Z) followed by the
depth flip d -> 1 - d, which is what "reversed Z" means (near -> 1, far -> 0)."""

from __future__ import annotations

import math

import numpy as np

# Clip-space row that maps z_clip to w_clip - z_clip: depth d = z / w becomes 1 - d.
REVERSE_DEPTH = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.0], [0.0, 0.0, 0.0, 1.0]]
)


def perspective_forward_z(yfov: float, aspect: float, znear: float, zfar: float) -> np.ndarray:
    """Right-handed perspective to depth [0, 1] (near -> 0, far -> 1), as
    D3DXMatrixPerspectiveFovRH (transposed to column vectors)."""
    f = 1.0 / math.tan(yfov / 2.0)
    return np.array(
        [
            [f / aspect, 0.0, 0.0, 0.0],
            [0.0, f, 0.0, 0.0],
            [0.0, 0.0, zfar / (znear - zfar), znear * zfar / (znear - zfar)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )


def perspective_reversed_z(
    yfov: float, aspect: float, znear: float, zfar: float | None
) -> np.ndarray:
    """Reversed-Z perspective; ``zfar`` None is the limit zfar -> infinity."""
    if zfar is None:
        f = 1.0 / math.tan(yfov / 2.0)
        # lim_{far -> inf} of REVERSE_DEPTH @ perspective_forward_z.
        return np.array(
            [
                [f / aspect, 0.0, 0.0, 0.0],
                [0.0, f, 0.0, 0.0],
                [0.0, 0.0, 0.0, znear],
                [0.0, 0.0, -1.0, 0.0],
            ]
        )
    return REVERSE_DEPTH @ perspective_forward_z(yfov, aspect, znear, zfar)


def orthographic_reversed_z(xmag: float, ymag: float, znear: float, zfar: float) -> np.ndarray:
    """glTF orthographic (xmag, ymag half extents), depth flipped to near -> 1, far -> 0."""
    forward = np.array(
        [
            [1.0 / xmag, 0.0, 0.0, 0.0],
            [0.0, 1.0 / ymag, 0.0, 0.0],
            [0.0, 0.0, 1.0 / (znear - zfar), znear / (znear - zfar)],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
    return REVERSE_DEPTH @ forward


def project(view_proj: np.ndarray, P: np.ndarray) -> np.ndarray:
    """World points (..., 3) to normalised device coordinates (..., 3): x, y in [-1, 1]
    (y up), depth in [0, 1]."""
    P = np.asarray(P, np.float64)
    h = np.concatenate([P, np.ones((*P.shape[:-1], 1))], axis=-1) @ np.asarray(view_proj).T
    return h[..., :3] / h[..., 3:4]


def ndc_to_pixel(ndc: np.ndarray, width: int, height: int) -> np.ndarray:
    """NDC x, y to pixel coordinates (x right, y down, pixel centres at +0.5) as WebGPU's
    viewport transform does."""
    x = (ndc[..., 0] * 0.5 + 0.5) * width
    y = (0.5 - ndc[..., 1] * 0.5) * height
    return np.stack([x, y], axis=-1)


def world_from_depth(inv_view_proj: np.ndarray, depth: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """World position of a pixel at normalised uv (y down) and depth-buffer value."""
    ndc = np.stack(
        [uv[..., 0] * 2.0 - 1.0, 1.0 - uv[..., 1] * 2.0, depth, np.ones_like(depth)], axis=-1
    )
    h = ndc @ np.asarray(inv_view_proj).T
    return h[..., :3] / h[..., 3:4]
