"""Camera matrices: right-handed view space looking down -Z, reversed-Z projections.

Reversed Z (near plane at depth 1, far or infinity at 0) spends float32 depth precision evenly in
view distance; depth tests use ``greater``.

Cameras also come from OpenCV intrinsics K and a pose (:func:`camera_from_opencv`), and every
camera describes itself in both conventions (:func:`camera_metadata`): OpenCV camera space is
x right, y down, z forward, with pixel (0, 0)'s centre at image coordinates (0, 0); OpenGL (and
glTF, and froxel's view space) is x right, y up, looking down -z. See docs/data.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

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


# Camera-space axis flip between OpenCV (x right, y down, z forward) and OpenGL (x right, y up,
# looking down -z); it is its own inverse.
OPENCV_FROM_OPENGL = np.diag([1.0, -1.0, -1.0, 1.0])


@dataclass
class IntrinsicsCamera(Camera):
    """A pinhole camera given by OpenCV intrinsics for an image of ``width`` x ``height``
    pixels: a camera-space point (X, Y, Z) (OpenCV axes) lands at image coordinates
    u = fx X/Z + skew Y/Z + cx, v = fy Y/Z + cy, where pixel (row i, column j) has its centre at
    (u, v) = (j, i). Rendered at another size, K scales with the image (see :func:`intrinsics`).
    ``yfov`` is set from fy for code that wants a field of view."""

    fx: float = 1.0
    fy: float = 1.0
    cx: float = 0.0
    cy: float = 0.0
    skew: float = 0.0
    width: int = 1
    height: int = 1

    def __post_init__(self) -> None:
        values = (self.fx, self.fy, self.cx, self.cy, self.skew, self.znear)
        if not all(math.isfinite(v) for v in values):
            raise ValueError("camera intrinsics must be finite")
        if self.fx <= 0 or self.fy <= 0:
            raise ValueError(f"focal lengths must be positive, not fx={self.fx}, fy={self.fy}")
        if self.width < 1 or self.height < 1:
            raise ValueError(f"image size must be positive, not {self.width}x{self.height}")
        if self.znear <= 0 or (self.zfar is not None and not self.zfar > self.znear):
            raise ValueError(f"need 0 < near < far, not near={self.znear}, far={self.zfar}")
        self.type = "perspective"
        self.yfov = 2.0 * math.atan(self.height / (2.0 * self.fy))
        self.aspect_ratio = self.width / self.height


def intrinsics_projection(camera: IntrinsicsCamera) -> np.ndarray:
    """Reversed-Z projection of OpenCV intrinsics. Derivation: the WebGPU viewport puts NDC x at
    framebuffer x = (x_ndc + 1) W / 2, whose pixel centres lie at j + 0.5 = u + 0.5; NDC y is up
    while v runs down. In OpenGL camera space (Y = -y, Z = -z = d), x_clip = x_ndc d gives the
    first row, y_clip the second; depth rows are those of :func:`perspective`."""
    w, h = camera.width, camera.height
    m = perspective(math.pi / 2, 1.0, camera.znear, camera.zfar)
    m[0, :3] = (2.0 * camera.fx / w, -2.0 * camera.skew / w, 1.0 - 2.0 * (camera.cx + 0.5) / w)
    m[1, :3] = (0.0, 2.0 * camera.fy / h, 2.0 * (camera.cy + 0.5) / h - 1.0)
    return m


def projection(camera: Camera, aspect: float) -> np.ndarray:
    """The projection for a viewport of ``aspect`` = width / height.

    The viewport's aspect wins over the camera's ``aspect_ratio`` (the image is never stretched);
    the vertical field of view or ``ymag`` is kept. Intrinsics map their own image onto the
    viewport: render at their aspect (or the pixels are no longer those K describes).
    """
    if isinstance(camera, IntrinsicsCamera):
        return intrinsics_projection(camera)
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


# --- OpenCV cameras and metadata ------------------------------------------------------------


def _matrix(value: Any, shape: tuple[int, int], what: str) -> np.ndarray:
    m = np.asarray(value, dtype=np.float64)
    if m.shape != shape or not np.all(np.isfinite(m)):
        raise ValueError(f"{what} must be a finite {shape[0]}x{shape[1]} matrix")
    return m


def rigid(matrix: Any, what: str) -> np.ndarray:
    """A 4x4 rotation + translation, checked: a pose with scale, shear or reflection would put
    pixels where K does not say."""
    m = _matrix(matrix, (4, 4), what)
    r = m[:3, :3]
    if not np.allclose(m[3], (0.0, 0.0, 0.0, 1.0), atol=1e-9):
        raise ValueError(f"{what}: the last row must be 0, 0, 0, 1")
    if not np.allclose(r.T @ r, np.eye(3), atol=1e-5) or np.linalg.det(r) < 0:
        raise ValueError(f"{what}: the upper 3x3 must be a rotation (orthonormal, det +1)")
    return m


def camera_from_opencv(
    K: Any,
    size: Sequence[int],
    *,
    world_from_camera: Any = None,
    camera_from_world: Any = None,
    znear: float = 0.05,
    zfar: float | None = None,
    name: str = "",
) -> CameraView:
    """A camera from OpenCV intrinsics ``K`` (3x3, pixels of an image of ``size`` = (W, H)) and
    a pose in OpenCV camera axes (x right, y down, z forward): either ``world_from_camera``
    (camera-to-world) or ``camera_from_world`` ([R | t], the extrinsics), 4x4."""
    k = _matrix(K, (3, 3), "K")
    if not np.allclose(k[2], (0.0, 0.0, 1.0)) or k[1, 0] != 0.0:
        raise ValueError("K must look like [[fx, s, cx], [0, fy, cy], [0, 0, 1]]")
    if (world_from_camera is None) == (camera_from_world is None):
        raise ValueError("give exactly one of world_from_camera and camera_from_world")
    if world_from_camera is not None:
        pose = rigid(world_from_camera, "world_from_camera")
    else:
        pose = np.linalg.inv(rigid(camera_from_world, "camera_from_world"))
    w, h = (int(v) for v in size)
    camera = IntrinsicsCamera(
        fx=float(k[0, 0]),
        fy=float(k[1, 1]),
        cx=float(k[0, 2]),
        cy=float(k[1, 2]),
        skew=float(k[0, 1]),
        width=w,
        height=h,
        znear=znear,
        zfar=zfar,
        name=name,
    )
    return CameraView(camera, pose @ OPENCV_FROM_OPENGL)


def intrinsics(camera: Camera, size: tuple[int, int]) -> np.ndarray | None:
    """The OpenCV K of ``camera`` rendered at ``size`` (None for orthographic cameras). A glTF
    perspective camera keeps its vertical field of view and has square pixels with the principal
    point at the image centre; intrinsics are scaled from their own image size."""
    w, h = size
    if isinstance(camera, IntrinsicsCamera):
        sx, sy = w / camera.width, h / camera.height
        return np.array(
            [
                [camera.fx * sx, camera.skew * sx, (camera.cx + 0.5) * sx - 0.5],
                [0.0, camera.fy * sy, (camera.cy + 0.5) * sy - 0.5],
                [0.0, 0.0, 1.0],
            ]
        )
    if camera.type == "orthographic":
        return None
    f = h / (2.0 * math.tan(camera.yfov / 2.0))
    return np.array([[f, 0.0, w / 2.0 - 0.5], [0.0, f, h / 2.0 - 0.5], [0.0, 0.0, 1.0]])


def gl_projection(camera: Camera, size: tuple[int, int]) -> np.ndarray:
    """The conventional OpenGL projection (clip z in [-1, 1], near -> -1) of the same frustum,
    for tools that expect it (froxel itself renders with :func:`projection`, reversed Z)."""
    w, h = size
    n, f = camera.znear, camera.zfar
    m = projection(camera, w / h)
    if camera.type == "orthographic":
        far = f if f is not None else n + 1e4
        m[2, 2:] = (-2.0 / (far - n), -(far + n) / (far - n))
        return m
    m[2, 2:] = (
        (-1.0, -2.0 * n)
        if f is None or not math.isfinite(f)
        else (
            -(f + n) / (f - n),
            -2.0 * f * n / (f - n),
        )
    )
    return m


def _rows(m: np.ndarray) -> list[list[float]]:
    return [[float(v) for v in row] for row in m]


CAMERA_FORMAT = "froxel-camera/1"


def camera_metadata(view: CameraView, size: tuple[int, int]) -> dict[str, Any]:
    """Everything needed to reproject the frame: image size, K (OpenCV pixel convention), near
    and far, and world-from-camera / camera-from-world in OpenCV and OpenGL axes (docs/data.md).
    The pose is the one the renderer uses (scale removed, as glTF cameras ignore it)."""
    w, h = size
    camera = view.camera
    gl_world = orthonormalize(view.world)
    cv_world = gl_world @ OPENCV_FROM_OPENGL
    k = intrinsics(camera, size)
    out: dict[str, Any] = {
        "format": CAMERA_FORMAT,
        "name": camera.name,
        "width": w,
        "height": h,
        "projection": camera.type,
        "K": None if k is None else _rows(k),
        "near": camera.znear,
        "far": camera.zfar,
    }
    if k is None:
        out["xmag"], out["ymag"] = camera.ymag * w / h, camera.ymag
    else:
        out["fov_deg"] = {
            "x": math.degrees(2.0 * math.atan(w / (2.0 * k[0, 0]))),
            "y": math.degrees(2.0 * math.atan(h / (2.0 * k[1, 1]))),
        }
    out["opencv"] = {
        "axes": "x right, y down, z forward",
        "world_from_camera": _rows(cv_world),
        "camera_from_world": _rows(np.linalg.inv(cv_world)),
    }
    out["opengl"] = {
        "axes": "x right, y up, looking down -z",
        "world_from_camera": _rows(gl_world),
        "camera_from_world": _rows(np.linalg.inv(gl_world)),
        "projection": _rows(gl_projection(camera, size)),
    }
    return out


def camera_from_metadata(data: dict[str, Any]) -> CameraView:
    """The camera of a :func:`camera_metadata` record (K and the OpenCV pose), e.g. to render a
    frame again; orthographic records give an orthographic camera."""
    if data.get("format") != CAMERA_FORMAT:
        raise ValueError(f"not a {CAMERA_FORMAT} record (format is {data.get('format')!r})")
    size = (int(data["width"]), int(data["height"]))
    near = float(data["near"])
    far = None if data.get("far") is None else float(data["far"])
    pose = data["opencv"]["world_from_camera"]
    name = str(data.get("name", ""))
    if data.get("K") is None:
        cam = Camera(
            type="orthographic",
            xmag=float(data["xmag"]),
            ymag=float(data["ymag"]),
            znear=near,
            zfar=far,
            name=name,
        )
        return CameraView(cam, rigid(pose, "world_from_camera") @ OPENCV_FROM_OPENGL)
    return camera_from_opencv(
        data["K"], size, world_from_camera=pose, znear=near, zfar=far, name=name
    )
