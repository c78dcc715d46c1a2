"""Interactive camera controllers as pure maths: orbit (turntable) and fly. No window, no GPU.

Both keep a yaw/pitch pair of the camera's *back* axis (camera +Z in world space, the
direction from the point looked at towards the eye) around world +Y, the glTF up axis:

    back(yaw, pitch) = (cos(pitch) sin(yaw), sin(pitch), cos(pitch) cos(yaw))

so yaw 0, pitch 0 looks down world -Z. Views are rebuilt with ``look_at`` and never roll;
a glTF camera with roll is shown exactly by the viewer until the user moves it.

Screen deltas are in pixels, x to the right and y down (the canvas event convention); a
pointer drag to the right turns the camera's view (fly) or the scene (orbit) the way
three.js's OrbitControls and most DCC tools do.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from froxel.scene.camera import frame_scene, look_at
from froxel.scene.types import Camera, CameraView, Scene

WORLD_UP = np.array([0.0, 1.0, 0.0])
# Pitch stops short of the poles, where look_at's up vector would be degenerate.
PITCH_LIMIT = math.radians(89.0)


def back_axis(yaw: float, pitch: float) -> np.ndarray:
    cp = math.cos(pitch)
    return np.array([cp * math.sin(yaw), math.sin(pitch), cp * math.cos(yaw)])


def yaw_pitch(back: np.ndarray) -> tuple[float, float]:
    """Inverse of :func:`back_axis` for a unit vector (pitch clamped to the limit)."""
    b = np.asarray(back, float) / np.linalg.norm(back)
    pitch = math.asin(float(np.clip(b[1], -1.0, 1.0)))
    yaw = math.atan2(float(b[0]), float(b[2])) if abs(b[1]) < 1.0 - 1e-12 else 0.0
    return yaw, _clamp_pitch(pitch)


def _clamp_pitch(pitch: float) -> float:
    return max(-PITCH_LIMIT, min(PITCH_LIMIT, pitch))


def world_per_pixel(camera: Camera, distance: float, viewport_height: int) -> float:
    """World-space length of one pixel at ``distance`` in front of the camera."""
    if camera.type == "orthographic":
        return 2.0 * camera.ymag / max(viewport_height, 1)
    return 2.0 * distance * math.tan(camera.yfov / 2.0) / max(viewport_height, 1)


@dataclass
class OrbitController:
    """Turntable camera around ``target``: orbit, pan (the target moves with the cursor), zoom.

    Orthographic cameras zoom by scaling ``ymag``/``xmag`` with the distance, so the picture
    changes the same way as a perspective one.
    """

    target: np.ndarray
    distance: float
    yaw: float = 0.0
    pitch: float = 0.0
    camera: Camera = field(default_factory=Camera)

    ORBIT_RADIANS_PER_PIXEL: ClassVar[float] = 0.005
    ZOOM_PER_STEP: ClassVar[float] = 1.1  # distance factor per wheel step (100 units of dy)
    MIN_DISTANCE: ClassVar[float] = 1e-4

    def __post_init__(self) -> None:
        self.target = np.asarray(self.target, dtype=float).copy()
        self.pitch = _clamp_pitch(self.pitch)
        self._ortho_ref = (self.distance, self.camera.xmag, self.camera.ymag)

    @classmethod
    def from_view(cls, view: CameraView, distance: float) -> OrbitController:
        """Orbit around the point ``distance`` in front of ``view`` (roll is dropped)."""
        back = view.world[:3, 2]
        yaw, pitch = yaw_pitch(back)
        back_unit = back / np.linalg.norm(back)
        target = view.position - back_unit * distance
        return cls(target, distance, yaw, pitch, view.camera)

    @classmethod
    def framing(cls, scene: Scene, aspect: float) -> OrbitController:
        """The auto-framed view of the whole scene (``camera.frame_scene``), orbiting its centre."""
        view = frame_scene(scene, aspect)
        bounds = scene.bounds()
        center = np.zeros(3) if bounds is None else (bounds[0] + bounds[1]) / 2
        return cls.from_view(view, float(np.linalg.norm(view.position - center)))

    @property
    def eye(self) -> np.ndarray:
        return self.target + back_axis(self.yaw, self.pitch) * self.distance

    def orbit(self, dx: float, dy: float) -> None:
        self.yaw -= dx * self.ORBIT_RADIANS_PER_PIXEL
        self.pitch = _clamp_pitch(self.pitch + dy * self.ORBIT_RADIANS_PER_PIXEL)

    def pan(self, dx: float, dy: float, viewport_height: int) -> None:
        """Move the target so that the point under the cursor (at the target's depth) follows it."""
        view = self.view()
        right, up = view.world[:3, 0], view.world[:3, 1]
        k = world_per_pixel(view.camera, self.distance, viewport_height)
        self.target = self.target - right * dx * k + up * dy * k

    def zoom(self, steps: float) -> None:
        """Positive steps (wheel towards the user) move away from the target."""
        self.distance = max(self.MIN_DISTANCE, self.distance * self.ZOOM_PER_STEP**steps)

    def view(self) -> CameraView:
        camera = self.camera
        if camera.type == "orthographic":
            d0, xmag, ymag = self._ortho_ref
            s = self.distance / d0
            camera = dataclasses.replace(camera, xmag=xmag * s, ymag=ymag * s)
        return CameraView(camera, look_at(self.eye, self.target, WORLD_UP))


@dataclass
class FlyController:
    """First-person camera: mouse look, move along the view axes at ``speed`` units/second."""

    position: np.ndarray
    yaw: float = 0.0
    pitch: float = 0.0
    camera: Camera = field(default_factory=Camera)
    speed: float = 1.0

    LOOK_RADIANS_PER_PIXEL: ClassVar[float] = 0.004
    SPEED_PER_STEP: ClassVar[float] = 1.25  # speed factor per wheel step towards the screen

    def __post_init__(self) -> None:
        self.position = np.asarray(self.position, dtype=float).copy()
        self.pitch = _clamp_pitch(self.pitch)

    @classmethod
    def from_view(cls, view: CameraView, speed: float) -> FlyController:
        yaw, pitch = yaw_pitch(view.world[:3, 2])
        return cls(view.position, yaw, pitch, view.camera, speed)

    @property
    def forward(self) -> np.ndarray:
        return -back_axis(self.yaw, self.pitch)

    def look(self, dx: float, dy: float) -> None:
        """Drag right turns right, drag down looks down."""
        self.yaw -= dx * self.LOOK_RADIANS_PER_PIXEL
        self.pitch = _clamp_pitch(self.pitch + dy * self.LOOK_RADIANS_PER_PIXEL)

    def move(self, forward: float, right: float, up: float, dt: float) -> None:
        """Axes in [-1, 1]: forward along the view direction, right along the view's right,
        up along world up (so Q/E climb straight whatever the pitch)."""
        right_axis = self.view().world[:3, 0]
        step = forward * self.forward + right * right_axis + up * WORLD_UP
        self.position = self.position + step * self.speed * dt

    def scale_speed(self, steps: float) -> None:
        """Positive steps (wheel towards the user) slow down."""
        self.speed = max(1e-6, self.speed / self.SPEED_PER_STEP**steps)

    def view(self) -> CameraView:
        eye = self.position
        return CameraView(self.camera, look_at(eye, eye + self.forward, WORLD_UP))
