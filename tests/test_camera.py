"""scene/camera.py and the shader helpers that undo it: reversed-Z projections against the
independently derived twins of tests/reference/camera.py, look_at, frame_scene, position
reconstruction from depth (scene_bindings.wgsl) against the rasterised AOV position, and the
octahedral normal encoding of packing.wgsl."""

from __future__ import annotations

import math

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.render.graph import RenderGraph
from froxel.render.passes.forward import ForwardPass
from froxel.render.passes.surface_aov import SurfaceAovPass
from froxel.render.scene_gpu import GpuScene
from froxel.render.view import View
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import frame_scene, look_at, orthographic, perspective, projection
from froxel.scene.geometry import box
from froxel.scene.transforms import trs
from froxel.scene.types import Camera, Material, Scene
from tests.harness import SHADING_LIBRARY, add_mesh, default_views, map_rows, run_graph
from tests.reference import camera as ref
from tests.reference import packing as ref_packing


@pytest.mark.parametrize("zfar", [50.0, 1e4, None])
@pytest.mark.parametrize("aspect", [0.5, 1.0, 16 / 9])
def test_perspective_is_reversed_z(aspect: float, zfar: float | None) -> None:
    yfov, znear = math.radians(50.0), 0.1
    m = perspective(yfov, aspect, znear, zfar)
    np.testing.assert_allclose(
        m, ref.perspective_reversed_z(yfov, aspect, znear, zfar), rtol=1e-12, atol=1e-15
    )
    near = ref.project(m, np.array([0.0, 0.0, -znear]))
    assert near[2] == pytest.approx(1.0)
    if zfar is not None:
        assert ref.project(m, np.array([0.0, 0.0, -zfar]))[2] == pytest.approx(0.0, abs=1e-12)
    else:
        # Infinite far plane: depth = znear / distance, tending to 0.
        d = np.array([1.0, 10.0, 1e6])
        depth = ref.project(m, np.stack([0 * d, 0 * d, -d], -1))[:, 2]
        np.testing.assert_allclose(depth, znear / d, rtol=1e-12)
    # Depth decreases monotonically with distance (reversed Z; depth test "greater").
    d = np.geomspace(znear, zfar or 1e6, 50)
    depth = ref.project(m, np.stack([0 * d, 0 * d, -d], -1))[:, 2]
    assert np.all(np.diff(depth) < 0)
    # The vertical field of view is kept whatever the aspect.
    top = ref.project(m, np.array([0.0, math.tan(yfov / 2), -1.0]))
    assert top[1] == pytest.approx(1.0)
    side = ref.project(m, np.array([math.tan(yfov / 2) * aspect, 0.0, -1.0]))
    assert side[0] == pytest.approx(1.0)


def test_orthographic_is_reversed_z() -> None:
    m = orthographic(2.0, 1.5, 0.5, 20.0)
    np.testing.assert_allclose(m, ref.orthographic_reversed_z(2.0, 1.5, 0.5, 20.0), atol=1e-15)
    assert ref.project(m, np.array([2.0, 1.5, -0.5])) == pytest.approx([1.0, 1.0, 1.0])
    assert ref.project(m, np.array([-2.0, -1.5, -20.0])) == pytest.approx([-1.0, -1.0, 0.0])
    # projection() of a glTF orthographic camera keeps ymag and widens x to the viewport.
    cam = Camera(type="orthographic", xmag=9.0, ymag=1.5, znear=0.5, zfar=20.0)
    np.testing.assert_allclose(
        projection(cam, 2.0), ref.orthographic_reversed_z(3.0, 1.5, 0.5, 20.0)
    )


def test_look_at() -> None:
    eye, target = np.array([3.0, 2.0, 5.0]), np.array([-1.0, 0.5, 0.0])
    m = look_at(eye, target)
    R = m[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(m[:3, 3], eye)
    forward = (target - eye) / np.linalg.norm(target - eye)
    np.testing.assert_allclose(-R[:, 2], forward, atol=1e-12)  # the camera looks down -Z
    assert R[:, 1] @ np.array([0.0, 1.0, 0.0]) > 0  # +Y stays up
    assert abs(R[:, 0] @ np.array([0.0, 1.0, 0.0])) < 1e-12  # no roll
    # The target is straight ahead in view space.
    view = np.linalg.inv(m)
    t = view @ np.append(target, 1.0)
    np.testing.assert_allclose(t[:2], 0.0, atol=1e-12)
    assert t[2] < 0
    # Looking straight down the up vector still gives a rotation.
    down = look_at(np.array([0.0, 5.0, 0.0]), np.zeros(3))
    np.testing.assert_allclose(-down[:3, 2], [0.0, -1.0, 0.0], atol=1e-12)
    assert np.linalg.det(down[:3, :3]) == pytest.approx(1.0)


def corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )


@pytest.mark.parametrize("aspect", [0.5, 1.0, 2.5])
def test_frame_scene_fits_bounds(aspect: float) -> None:
    scene = Scene()
    add_mesh(scene, box((4.0, 1.0, 0.5)), Material(), trs(t=(10.0, -3.0, 2.0)))
    add_mesh(scene, box((0.5, 2.0, 0.5)), Material(), trs(t=(7.0, -1.0, -1.0)))
    for s in (scene, load_builtin("spheres")):
        bounds = s.bounds()
        assert bounds is not None
        view = frame_scene(s, aspect)
        proj = projection(view.camera, aspect)
        ndc = ref.project(proj @ np.linalg.inv(view.world), corners(*bounds))
        assert np.all(np.abs(ndc[:, :2]) <= 1.0), ndc
        assert np.all((ndc[:, 2] > 0.0) & (ndc[:, 2] <= 1.0)), "in front of the near plane"
        # Fitted, not lost in the distance. frame_scene fits the bounding sphere, so a flat box's
        # corners may reach only ~0.4 of the view; a camera 3x too far would stay under 0.15.
        assert np.abs(ndc[:, :2]).max() > 0.3


# --- Position from depth ------------------------------------------------------------------

WORLD_FROM_DEPTH: tuple[str, str] = (
    "test_camera_world_from_depth.wgsl",
    """\
// a.x: depth, a.yz: uv
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(world_from_depth(x.a.x, x.a.yz), view_depth(x.a.x, x.a.yz));
    return r;
}
""",
)


@pytest.mark.image
def test_world_from_depth_matches_rasterised_position(shared) -> None:
    """A depth buffer and the surface AOVs of the same raster: world_from_depth(depth, uv) at
    each pixel centre recovers the interpolated world position. The bound is float32 depth
    precision: reversed Z keeps relative distance error near 2^-24, amplified by the f32
    inverse view-projection to ~1e-6 of the distance (5e-6 allowed)."""
    w, h = 96, 72
    scene = load_builtin("spheres")
    camera = scene.camera_views()[0]
    graph = RenderGraph()
    graph.add("forward", ForwardPass())
    graph.add("surface_aov", SurfaceAovPass())
    graph.output("depth", "forward.depth")
    graph.output("position_depth", "surface_aov.position_depth")
    graph.output("normal", "surface_aov.normal")
    gscene = GpuScene(shared, scene)
    compiled = run_graph(shared, graph, gscene, camera, (w, h))
    views = default_views(shared, View.from_camera(camera, (w, h)))
    depth = read_texture(shared.device, compiled.output("depth"))[..., 0]
    pd = read_texture(shared.device, compiled.output("position_depth"))
    covered = read_texture(shared.device, compiled.output("normal"))[..., 3] > 0.5
    assert covered.mean() > 0.4  # spheres and the ground below the horizon
    y, x = np.mgrid[0:h, 0:w]
    uv = np.stack([(x + 0.5) / w, (y + 0.5) / h], -1)
    args = np.column_stack([depth[covered], uv[covered]])
    out = map_rows(
        shared, SHADING_LIBRARY, WORLD_FROM_DEPTH, args, scene=gscene, views=views
    ).astype(np.float64)
    P_aov = pd[..., :3][covered].astype(np.float64)
    distance = np.linalg.norm(P_aov - camera.position, axis=-1)
    err = np.linalg.norm(out[:, :3] - P_aov, axis=-1)
    assert np.all(err <= 5e-6 * distance), float((err / distance).max())
    np.testing.assert_allclose(out[:, 3], pd[..., 3][covered], rtol=2e-5)
    # The float64 twin from the same (f32) inverse matrix agrees with the shader.
    inv_view_proj = (
        View.from_camera(camera, (w, h))
        .uniforms()["inv_view_proj"]
        .reshape(4, 4)
        .T.astype(np.float64)
    )
    twin = ref.world_from_depth(inv_view_proj, depth[covered].astype(np.float64), uv[covered])
    err = np.linalg.norm(out[:, :3] - twin, axis=-1)
    assert np.all(err <= 2e-6 * distance)


# --- Octahedral normals -------------------------------------------------------------------

PACKING: tuple[str, str] = (
    "test_camera_packing.wgsl",
    """\
// a.xyz: unit vector, b.xy: encoding
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    let e = oct_encode(x.a.xyz);
    r.a = vec4f(e, 0.0, 0.0);
    r.b = vec4f(oct_decode(x.b.xy), 0.0);
    r.c = vec4f(oct_decode(e), 0.0);
    return r;
}
""",
)


def unit_vectors() -> np.ndarray:
    rng = np.random.default_rng(5)
    v = rng.normal(size=(4000, 3))
    axes = np.concatenate([np.eye(3), -np.eye(3)])
    special = np.array(
        [
            [1, 1, 0],
            [-1, 1, 0],
            [1, -1, 0],
            [-1, -1, 0],
            [0.3, 0.4, -1e-7],
            [0.3, -0.4, 1e-7],
            [1e-7, 0, -1],
        ],
        float,
    )
    v = np.concatenate([v, axes, special])
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_octahedral_encoding_matches_twin_and_round_trips(shared) -> None:
    n = unit_vectors().astype(np.float32).astype(np.float64)
    e_twin = ref_packing.oct_encode(n)
    args = np.column_stack([n, np.zeros(len(n)), e_twin])
    out = map_rows(shared, ("common.wgsl", "packing.wgsl"), PACKING, args).astype(np.float64)
    assert np.all((out[:, 0:2] >= 0.0) & (out[:, 0:2] <= 1.0))
    np.testing.assert_allclose(out[:, 0:2], e_twin, atol=2e-7)
    np.testing.assert_allclose(
        out[:, 4:7], ref_packing.oct_decode(e_twin.astype(np.float32)), atol=2e-6
    )
    # Round trip in float32: the angle between n and decode(encode(n)) is ulp-sized.
    cos = np.clip(np.sum(out[:, 8:11] * n, -1), -1, 1)
    assert np.arccos(cos).max() < 1e-3 and np.abs(out[:, 8:11] - n).max() < 2e-6


def test_octahedral_16_bit_precision() -> None:
    """Stored as 2 x 16-bit unorm (a G-buffer's rg16unorm), the twin's round trip stays within
    0.005 degrees (the largest error over 400k random directions is 0.0037 degrees: a 16-bit
    cell is 2 / 65535 wide in [-1, 1]^2, stretched by at most ~2x onto the sphere)."""
    n = unit_vectors()
    e = np.round(ref_packing.oct_encode(n) * 65535.0) / 65535.0
    cos = np.clip(np.sum(ref_packing.oct_decode(e) * n, -1), -1, 1)
    assert np.degrees(np.arccos(cos)).max() < 0.005
