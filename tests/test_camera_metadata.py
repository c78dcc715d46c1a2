"""Camera metadata and cameras from OpenCV K + pose: projecting the world position rendered at
each pixel (the position AOV) with the K and pose written to JSON lands on that pixel's own
coordinates, for glTF cameras (through the CLI), intrinsics with an off-centre principal point,
unequal focal lengths and skew, and at a size other than K's own."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from froxel.app.cli import main
from froxel.io import write_json
from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import (
    OPENCV_FROM_OPENGL,
    camera_from_metadata,
    camera_from_opencv,
    camera_metadata,
    look_at,
)
from froxel.scene.types import Camera, CameraView

# Positions are float32 and interpolated at pixel centres: reprojection error is ~1e-4 px.
PIXEL_TOLERANCE = 0.01


def reproject_error(meta: dict, position: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """Pixel distance between each covered pixel's centre (u = column, v = row) and its world
    position projected with the record's OpenCV K and camera_from_world."""
    K = np.array(meta["K"])
    cfw = np.array(meta["opencv"]["camera_from_world"])
    P = position[covered].astype(np.float64)
    X = P @ cfw[:3, :3].T + cfw[:3, 3]
    assert np.all(X[:, 2] > 0), "OpenCV z is forward"
    uv = (X / X[:, 2:3]) @ K.T
    rows, cols = np.nonzero(covered)
    return np.hypot(uv[:, 0] - cols, uv[:, 1] - rows)


def gl_reproject_error(meta: dict, position: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """The same through the OpenGL record: projection @ camera_from_world, then the OpenGL
    viewport transform (pixel centres at +0.5, row 0 at the top of the image)."""
    w, h = meta["width"], meta["height"]
    m = np.array(meta["opengl"]["projection"]) @ np.array(meta["opengl"]["camera_from_world"])
    P = position[covered].astype(np.float64)
    clip = np.column_stack([P, np.ones(len(P))]) @ m.T
    ndc = clip[:, :3] / clip[:, 3:4]
    assert np.all(np.abs(ndc[:, 2]) <= 1.0), "inside the OpenGL depth range"
    x = (ndc[:, 0] + 1) * w / 2 - 0.5
    y = (1 - ndc[:, 1]) * h / 2 - 0.5
    rows, cols = np.nonzero(covered)
    return np.hypot(x - cols, y - rows)


def test_cli_camera_json_matches_rendered_pixels(tmp_path: Path) -> None:
    out = tmp_path / "x.png"
    code = main(
        [
            "render",
            "builtin:spheres",
            "--size",
            "80x60",
            "--camera-json",
            str(tmp_path / "camera.json"),
            "--aov-dir",
            str(tmp_path / "aov"),
            "-o",
            str(out),
        ]
    )
    assert code == 0
    meta = json.loads((tmp_path / "camera.json").read_text())
    assert (meta["width"], meta["height"], meta["projection"]) == (80, 60, "perspective")
    position = np.load(tmp_path / "aov" / "position.npy")
    covered = np.isfinite(np.load(tmp_path / "aov" / "depth.npy"))
    assert covered.mean() > 0.3
    assert reproject_error(meta, position, covered).max() < PIXEL_TOLERANCE
    assert gl_reproject_error(meta, position, covered).max() < PIXEL_TOLERANCE
    # A glTF camera: square pixels, principal point at the image centre, its vertical FOV.
    K = np.array(meta["K"])
    yfov = load_builtin("spheres").cameras[0].yfov
    assert K[0, 0] == pytest.approx(K[1, 1]) == pytest.approx(30.0 / math.tan(yfov / 2))
    assert (K[0, 2], K[1, 2]) == (39.5, 29.5)
    assert meta["fov_deg"]["y"] == pytest.approx(math.degrees(yfov))


def opencv_pose(eye: tuple[float, ...], target: tuple[float, ...]) -> np.ndarray:
    """world_from_camera in OpenCV axes, built without froxel's conversion: z forward towards
    the target, x right, y down."""
    e, t = np.array(eye), np.array(target)
    z = (t - e) / np.linalg.norm(t - e)
    x = np.cross(z, np.array([0.0, -1.0, 0.0]))  # right of forward, for world up = +Y
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, e
    return m


@pytest.mark.image
@pytest.mark.parametrize(
    ("K", "render_size"),
    [
        # Off-centre principal point, fx != fy, rendered at K's own size.
        ([[70.0, 0.0, 40.3], [0.0, 85.0, 27.8], [0.0, 0.0, 1.0]], (96, 64)),
        # Skew, rendered at twice K's size (K scales with the image).
        ([[60.0, 4.0, 50.0], [0.0, 60.0, 30.0], [0.0, 0.0, 1.0]], (192, 128)),
    ],
)
def test_opencv_camera_lands_on_rendered_pixels(
    K: list[list[float]], render_size: tuple[int, int], tmp_path: Path
) -> None:
    pose = opencv_pose((1.5, 2.0, 6.0), (0.3, 0.2, 0.0))
    view = camera_from_opencv(K, (96, 64), world_from_camera=pose, znear=0.1)
    renderer = Renderer(size=render_size, env=None)
    frame = renderer.render(load_builtin("spheres"), camera=view, aovs=True)
    path = write_json(tmp_path / "camera.json", camera_metadata(frame.camera, render_size))
    meta = json.loads(path.read_text())
    covered = frame.aovs["coverage"]
    assert covered.mean() > 0.3
    assert reproject_error(meta, frame.aovs["position"], covered).max() < PIXEL_TOLERANCE
    assert gl_reproject_error(meta, frame.aovs["position"], covered).max() < PIXEL_TOLERANCE
    np.testing.assert_allclose(meta["opencv"]["world_from_camera"], pose, atol=1e-12)
    scale = render_size[0] / 96
    np.testing.assert_allclose(np.array(meta["K"])[:2, :2], np.array(K)[:2, :2] * scale)


def test_metadata_round_trip_and_conventions() -> None:
    K = [[500.0, 0.0, 319.5], [0.0, 480.0, 241.0], [0.0, 0.0, 1.0]]
    pose = opencv_pose((0.0, 1.0, 3.0), (0.0, 0.0, 0.0))
    view = camera_from_opencv(K, (640, 480), world_from_camera=pose, znear=0.2, zfar=50.0)
    meta = camera_metadata(view, (640, 480))
    again = camera_metadata(camera_from_metadata(json.loads(json.dumps(meta))), (640, 480))
    assert again == meta
    cv = np.array(meta["opencv"]["world_from_camera"])
    gl = np.array(meta["opengl"]["world_from_camera"])
    np.testing.assert_allclose(gl, cv @ OPENCV_FROM_OPENGL)
    np.testing.assert_allclose(
        np.array(meta["opencv"]["camera_from_world"]) @ cv, np.eye(4), atol=1e-12
    )
    # The extrinsics form gives the same camera.
    same = camera_from_opencv(
        K, (640, 480), camera_from_world=np.linalg.inv(pose), znear=0.2, zfar=50.0
    )
    other = camera_metadata(same, (640, 480))
    for convention in ("opencv", "opengl"):
        for key in ("world_from_camera", "camera_from_world"):
            np.testing.assert_allclose(other[convention][key], meta[convention][key], atol=1e-12)
    # The OpenGL projection is the textbook one: near -> -1, far -> +1.
    P = np.array(meta["opengl"]["projection"])
    for z, expected in ((-0.2, -1.0), (-50.0, 1.0)):
        clip = P @ np.array([0.0, 0.0, z, 1.0])
        assert clip[2] / clip[3] == pytest.approx(expected)
    ortho = CameraView(
        Camera(type="orthographic", xmag=1.0, ymag=2.0, znear=0.1, zfar=10.0),
        look_at(np.array([0.0, 0.0, 5.0]), np.zeros(3)),
    )
    meta = camera_metadata(ortho, (300, 200))
    assert meta["K"] is None and (meta["xmag"], meta["ymag"]) == (3.0, 2.0)
    assert camera_metadata(camera_from_metadata(meta), (300, 200)) == meta


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"K": [[1.0, 0.0], [0.0, 1.0]]}, "3x3"),
        ({"K": [[-5.0, 0, 1], [0, 5.0, 1], [0, 0, 1]]}, "positive"),
        ({"K": [[5.0, 0, 1], [0, 5.0, 1], [0, 1, 1]]}, "look like"),
        ({"world_from_camera": np.diag([2.0, 2.0, 2.0, 1.0])}, "rotation"),
        ({"world_from_camera": np.diag([1.0, 1.0, -1.0, 1.0])}, "rotation"),
        ({"world_from_camera": np.full((4, 4), np.nan)}, "finite"),
        ({"camera_from_world": np.eye(4)}, "exactly one"),
        ({"znear": 0.0}, "near"),
        ({"zfar": 0.01}, "near"),
    ],
)
def test_bad_cameras_are_refused(kwargs: dict, message: str) -> None:
    args: dict = {
        "K": [[5.0, 0, 1], [0, 5.0, 1], [0, 0, 1]],
        "world_from_camera": np.eye(4),
        "znear": 0.05,
    }
    args.update(kwargs)
    K = args.pop("K")
    with pytest.raises(ValueError, match=message):
        camera_from_opencv(K, (4, 4), **args)
