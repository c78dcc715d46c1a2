"""Camera matrices: right-handed view space looking down -Z, reversed-Z projections.

Reversed Z (near plane at depth 1, far or infinity at 0) spends float32 depth precision evenly in
view distance; depth tests use ``greater``.
"""

from __future__ import annotations

import math

import numpy as np

from froxel.scene.types import Camera, CameraView, Scene


def perspective(yfov: float, aspect: float, znear: float, zfar: float | None) -> np.ndarray:
    f = 1.0 / math.tan(yfov / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[3, 2] = -1.0
    if zfar is None or not math.isfinite(zfar):
        m[2, 3] = znear  # depth = znear / distance
    else:
        m[2, 2] = znear / (zfar - znear)
        m[2, 3] = znear * zfar / (zfar - znear)
    return m


def orthographic(xmag: float, ymag: float, znear: float, zfar: float) -> np.ndarray:
    m = np.zeros((4, 4))
    m[0, 0] = 1.0 / xmag
    m[1, 1] = 1.0 / ymag
    m[2, 2] = 1.0 / (zfar - znear)
    m[2, 3] = zfar / (zfar - znear)
    m[3, 3] = 1.0
    return m


def projection(camera: Camera, aspect: float) -> np.ndarray:
    """The projection for a viewport of ``aspect`` = width / height.

    The viewport's aspect wins over the camera's ``aspect_ratio`` (the image is never stretched);
    the vertical field of view or ``ymag`` is kept.
    """
    if camera.type == "orthographic":
        zfar = camera.zfar if camera.zfar is not None else camera.znear + 1e4
        return orthographic(camera.ymag * aspect, camera.ymag, camera.znear, zfar)
    return perspective(camera.yfov, aspect, camera.znear, camera.zfar)


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray | None = None) -> np.ndarray:
    """Camera-to-world matrix of a camera at ``eye`` looking at ``target``."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    up = np.array([0.0, 1.0, 0.0]) if up is None else np.asarray(up, float)
    z = eye - target
    z /= np.linalg.norm(z)
    x = np.cross(up, z)
    if np.linalg.norm(x) < 1e-8:  # looking straight along up
        x = np.cross(np.array([0.0, 0.0, 1.0]), z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, eye
    return m


def orthonormalize(world: np.ndarray) -> np.ndarray:
    """A camera-to-world matrix without scale (glTF cameras ignore node scale)."""
    m = np.array(world, dtype=float)
    for c in range(3):
        n = np.linalg.norm(m[:3, c])
        if n > 0:
            m[:3, c] /= n
    return m


def frame_scene(scene: Scene, aspect: float, yfov: float = math.radians(40.0)) -> CameraView:
    """A perspective camera that shows the whole scene from the front (+Z), slightly above."""
    bounds = scene.bounds()
    if bounds is None:
        lo, hi = np.full(3, -1.0), np.full(3, 1.0)
    else:
        lo, hi = bounds
    center = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
    # Fit the bounding sphere in the narrower of the two fields of view.
    half = min(yfov / 2, math.atan(math.tan(yfov / 2) * aspect))
    distance = radius / math.sin(half) * 1.05
    direction = np.array([0.0, 0.35, 1.0])
    direction /= np.linalg.norm(direction)
    cam = Camera(type="perspective", yfov=yfov, znear=radius * 0.005, zfar=None, name="auto")
    return CameraView(cam, look_at(center + direction * distance, center))


def directional_light_matrix(towards_light: np.ndarray) -> np.ndarray:
    """Node matrix of a directional light whose light arrives from ``towards_light``."""
    d = np.asarray(towards_light, float)
    return look_at(
        d, np.zeros(3), np.array([0.0, 0.0, 1.0]) if abs(d[1]) > 0.99 * np.linalg.norm(d) else None
    )
