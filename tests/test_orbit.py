"""Orbit and fly camera controllers: pure maths, checked by projecting points with the camera's
own projection (scene.camera.projection), independently of how the controllers compute."""

from __future__ import annotations

import math

import numpy as np
import pytest

from froxel.scene.builtin import load_builtin
from froxel.scene.camera import look_at, projection
from froxel.scene.orbit import (
    PITCH_LIMIT,
    FlyController,
    OrbitController,
    back_axis,
    yaw_pitch,
)
from froxel.scene.types import Camera, CameraView

W, H = 320, 200
PERSPECTIVE = Camera(type="perspective", yfov=math.radians(50.0), znear=0.1, zfar=None)
ORTHO = Camera(type="orthographic", xmag=3.0, ymag=2.0, znear=0.1, zfar=100.0)


def to_pixels(view: CameraView, point: np.ndarray) -> np.ndarray:
    """Pixel coordinates (x right, y down) of a world point."""
    clip = projection(view.camera, W / H) @ np.linalg.inv(view.world) @ np.append(point, 1.0)
    ndc = clip[:3] / clip[3]
    return np.array([(ndc[0] + 1) / 2 * W, (1 - ndc[1]) / 2 * H])


def forward_of(view: CameraView) -> np.ndarray:
    return -view.world[:3, 2]


@pytest.mark.parametrize(
    "back", [(0, 0, 1), (1, 0, 0), (0.3, 0.5, -0.8), (-0.6, -0.7, 0.2), (0, 0.999, 0.01)]
)
def test_yaw_pitch_inverts_back_axis(back):
    b = np.array(back, float) / np.linalg.norm(back)
    yaw, pitch = yaw_pitch(b)
    if abs(math.asin(b[1])) <= PITCH_LIMIT:
        np.testing.assert_allclose(back_axis(yaw, pitch), b, atol=1e-12)
    else:  # beyond the pole limit the pitch is clamped, the heading kept
        assert pitch == pytest.approx(PITCH_LIMIT)


def test_orbit_from_view_reproduces_a_view_without_roll():
    world = look_at(np.array([3.0, 2.0, 5.0]), np.array([0.5, 0.2, -1.0]))
    ctl = OrbitController.from_view(CameraView(PERSPECTIVE, world), distance=4.0)
    np.testing.assert_allclose(ctl.view().world, world, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(ctl.eye - ctl.target), 4.0)


def test_yaw_zero_looks_down_minus_z():
    ctl = OrbitController(np.zeros(3), 2.0, 0.0, 0.0, PERSPECTIVE)
    np.testing.assert_allclose(ctl.eye, [0, 0, 2], atol=1e-12)
    np.testing.assert_allclose(forward_of(ctl.view()), [0, 0, -1], atol=1e-12)


def test_orbit_keeps_target_centred_and_distance():
    target = np.array([1.0, 0.5, -2.0])
    ctl = OrbitController(target, 3.0, 0.2, 0.1, PERSPECTIVE)
    ctl.orbit(40.0, -25.0)
    view = ctl.view()
    np.testing.assert_allclose(to_pixels(view, target), [W / 2, H / 2], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(view.position - target), 3.0)
    np.testing.assert_allclose(ctl.target, target)


def test_orbit_direction_matches_the_drag():
    # Drag right: the camera moves left around the target (the scene turns right).
    ctl = OrbitController(np.zeros(3), 5.0, 0.0, 0.0, PERSPECTIVE)
    ctl.orbit(50.0, 0.0)
    assert ctl.eye[0] < 0
    # Drag down: the camera rises and looks down onto the target.
    ctl = OrbitController(np.zeros(3), 5.0, 0.0, 0.0, PERSPECTIVE)
    ctl.orbit(0.0, 50.0)
    assert ctl.eye[1] > 0
    assert forward_of(ctl.view())[1] < 0


def test_orbit_pitch_stops_short_of_the_poles():
    ctl = OrbitController(np.zeros(3), 1.0, 0.0, 0.0, PERSPECTIVE)
    ctl.orbit(0.0, 1e6)
    assert ctl.pitch == pytest.approx(PITCH_LIMIT)
    assert np.all(np.isfinite(ctl.view().world))


@pytest.mark.parametrize("camera", [PERSPECTIVE, ORTHO], ids=["perspective", "orthographic"])
def test_pan_moves_the_target_depth_point_with_the_cursor(camera):
    ctl = OrbitController(np.array([0.3, 1.0, 0.0]), 4.0, 0.7, 0.3, camera)
    before = ctl.view()
    # A point at the target's depth, off centre, that the cursor grabs.
    world_point = ctl.target + before.world[:3, 0] * 0.4 - before.world[:3, 1] * 0.25
    grabbed = to_pixels(before, world_point)
    ctl.pan(30.0, -12.0, H)
    np.testing.assert_allclose(
        to_pixels(ctl.view(), world_point), grabbed + np.array([30.0, -12.0]), atol=1e-6
    )
    # Panning keeps the orientation.
    np.testing.assert_allclose(ctl.view().world[:3, :3], before.world[:3, :3], atol=1e-12)


def test_zoom_scales_distance_and_keeps_direction():
    ctl = OrbitController(np.zeros(3), 2.0, 0.4, -0.2, PERSPECTIVE)
    direction = forward_of(ctl.view())
    ctl.zoom(2.0)
    assert ctl.distance == pytest.approx(2.0 * OrbitController.ZOOM_PER_STEP**2)
    ctl.zoom(-3.0)
    assert ctl.distance == pytest.approx(2.0 / OrbitController.ZOOM_PER_STEP)
    np.testing.assert_allclose(forward_of(ctl.view()), direction, atol=1e-12)


def test_orthographic_zoom_scales_the_view_volume():
    ctl = OrbitController(np.zeros(3), 2.0, 0.0, 0.0, ORTHO)
    edge = np.array([ORTHO.ymag * W / H * 0.5, ORTHO.ymag * 0.5, 0.0])
    x0 = to_pixels(ctl.view(), edge)[0] - W / 2
    ctl.zoom(math.log(2.0) / math.log(OrbitController.ZOOM_PER_STEP))  # distance x2
    assert ctl.view().camera.ymag == pytest.approx(2 * ORTHO.ymag)
    np.testing.assert_allclose(to_pixels(ctl.view(), edge)[0] - W / 2, x0 / 2, rtol=1e-9)


def test_framing_shows_the_whole_scene():
    scene = load_builtin("cornell")
    ctl = OrbitController.framing(scene, W / H)
    lo, hi = scene.bounds()
    view = ctl.view()
    for corner in np.array(np.meshgrid(*zip(lo, hi, strict=True))).reshape(3, -1).T:
        px = to_pixels(view, corner)
        assert 0 <= px[0] <= W and 0 <= px[1] <= H, corner
    np.testing.assert_allclose(ctl.target, (lo + hi) / 2, atol=1e-9)


def test_fly_moves_along_the_view_and_world_up():
    world = look_at(np.array([0.0, 1.0, 5.0]), np.array([2.0, 0.0, 0.0]))
    ctl = FlyController.from_view(CameraView(PERSPECTIVE, world), speed=2.0)
    np.testing.assert_allclose(ctl.view().world, world, atol=1e-12)
    start, forward, right = ctl.position.copy(), forward_of(ctl.view()), world[:3, 0]
    ctl.move(1.0, 0.0, 0.0, dt=0.5)
    np.testing.assert_allclose(ctl.position, start + forward * 1.0, atol=1e-12)
    ctl.move(0.0, -1.0, 1.0, dt=0.25)
    np.testing.assert_allclose(
        ctl.position, start + forward - right * 0.5 + np.array([0, 0.5, 0]), atol=1e-12
    )
    # Moving never turns the camera.
    np.testing.assert_allclose(ctl.view().world[:3, :3], world[:3, :3], atol=1e-12)


def test_fly_look_turns_without_moving():
    ctl = FlyController(np.array([1.0, 2.0, 3.0]), 0.0, 0.0, PERSPECTIVE)
    ctl.look(100.0, 0.0)  # drag right: look right (+X from a -Z heading)
    f = forward_of(ctl.view())
    assert f[0] > 0
    np.testing.assert_allclose(f, [math.sin(0.4), 0, -math.cos(0.4)], atol=1e-12)
    ctl.look(0.0, 50.0)  # drag down: look down
    assert forward_of(ctl.view())[1] < 0
    np.testing.assert_allclose(ctl.view().position, [1, 2, 3])


def test_fly_speed_follows_the_wheel():
    ctl = FlyController(np.zeros(3), speed=1.0)
    ctl.scale_speed(-2.0)  # wheel away from the user: faster
    assert ctl.speed == pytest.approx(FlyController.SPEED_PER_STEP**2)
    ctl.scale_speed(2.0)
    assert ctl.speed == pytest.approx(1.0)
