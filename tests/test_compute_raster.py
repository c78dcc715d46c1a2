"""The compute rasteriser (raster="compute" or "hybrid", shaders/raster.wgsl): its 64-bit
visibility buffer holds the hardware rasteriser's ids and depths (same coverage rules: snapped
vertices, exact edge functions, top-left rule), triangles take the path they should (small ones
a thread each, large ones binned into tiles, near-clipped and alpha-tested ones through hardware
into the same buffer), any view of a view set can use it (a shadow map's), and adapters without
64-bit atomics fall back to hardware raster."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

from froxel.gpu.resources import read_buffer, read_texture
from froxel.render.frame import FrameContext
from froxel.render.graph import RenderGraph, Sizes
from froxel.render.passes.instance_cull import COMPUTE_RASTER_FEATURES, InstanceCullPass
from froxel.render.renderer import Renderer
from froxel.render.scene_gpu import GpuScene
from froxel.render.view import View, ViewSet
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import look_at
from froxel.scene.geometry import plane, uv_sphere
from froxel.scene.transforms import translation
from froxel.scene.types import Camera, CameraView, Material, Mesh, Node, Scene
from tests.test_visibility import masked_scene, textured_scene

pytestmark = pytest.mark.image

SIZE = (96, 72)


@pytest.fixture(autouse=True)
def _needs_atomics(gpu) -> None:
    missing = [f for f in COMPUTE_RASTER_FEATURES if f not in gpu.features]
    if missing:
        pytest.skip(f"the adapter lacks {', '.join(missing)} (hardware raster only)")


def visibility_buffers(
    scene: Scene, camera: CameraView | None, raster: str, size: tuple[int, int] = SIZE
) -> tuple[np.ndarray, np.ndarray]:
    """(ids, depth) of a visibility frame; ids are -1 where nothing was drawn."""
    r = Renderer(size=size, technique="visibility", raster=raster, culling="off", env=None)
    drawn = r.draw(scene, camera=camera)
    device = r.gpu.device
    if raster != "hardware":
        words = read_buffer(device, drawn.texture("vis64"), np.uint32).reshape(-1, 2)
        words = words[: size[0] * size[1]].reshape(size[1], size[0], 2)
        ids, depth = words[..., 0].astype(np.int64), words[..., 1].view(np.float32)
    else:
        ids = read_texture(device, drawn.texture("visibility"))[..., 0].astype(np.int64)
        depth = read_texture(device, drawn.texture("visibility_depth"))[..., 0]
    return np.where(depth > 0, ids, -1), depth


def scenes(tmp_path) -> dict[str, tuple[Scene, CameraView | None]]:
    return {
        # The camera stands inside a closed room: walls cross the near plane.
        "cornell": (load_builtin("cornell"), None),
        "spheres": (load_builtin("spheres"), None),
        "textured": (
            textured_scene(tmp_path),
            CameraView(Camera(yfov=0.9, znear=0.1), look_at([0.4, -1.2, 3.2], [0, 0, 0])),
        ),
        "masked": (
            masked_scene(tmp_path),
            CameraView(Camera(yfov=0.9, znear=0.1), look_at([0.8, 0.3, 2.6], [0, 0, -0.5])),
        ),
        "city": (load_builtin("city", objects=120, lights=8), None),
    }


@pytest.mark.parametrize("raster", ["compute", "hybrid"])
@pytest.mark.parametrize("name", ["cornell", "spheres", "textured", "masked", "city"])
def test_compute_raster_matches_hardware_raster(tmp_path, name, raster) -> None:
    """Large triangles binned into tiles (compute) or drawn by hardware (hybrid)."""
    scene, camera = scenes(tmp_path)[name]
    hw_ids, hw_depth = visibility_buffers(scene, camera, "hardware")
    ids, depth = visibility_buffers(scene, camera, raster)
    assert (hw_ids >= 0).mean() > 0.2
    # The same pixels are covered, by the same triangles (a pixel on an edge shared by two
    # triangles may rarely go either way where rounding differs), at the same depth up to
    # float rounding: both interpolate the vertices' depths linearly in screen space, the
    # hardware-list fragments through the fragment position's z (lavapipe rounds it within
    # 4e-4 of the depth-buffer value).
    assert ((ids >= 0) != (hw_ids >= 0)).mean() <= 0.001
    assert (ids != hw_ids).mean() <= 0.002
    same = (ids == hw_ids) & (ids >= 0)
    np.testing.assert_allclose(depth[same], hw_depth[same], rtol=5e-4)


def test_triangles_take_their_path(gpu, tmp_path) -> None:
    """Small spheres are rasterised a thread per triangle; a floor across the view (two large
    triangles, all in front of the camera) is binned into 16x16 tiles; an alpha-masked cut-out
    and a floor reaching behind the camera (crossing the near plane) go to the hardware
    list."""
    scene = Scene(name="paths")
    grey = Material(base_color_factor=(0.5, 0.5, 0.5, 1.0))
    scene.materials = [grey]
    scene.meshes = [
        Mesh([dataclasses.replace(plane(8.0, 8.0), material=0)]),
        Mesh([dataclasses.replace(uv_sphere(0.2, 12, 6), material=0)]),
    ]
    scene.add_node(Node(mesh=0))
    for i in range(5):
        scene.add_node(Node(mesh=1, matrix=translation((-2.0 + i, 0.5, 0.0))))
    camera = CameraView(Camera(yfov=math.radians(50), znear=0.1), look_at([0, 3, 6], [0, 0, 0]))
    r = Renderer(size=SIZE, technique="visibility", raster="compute", culling="frustum")
    drawn = r.draw(scene, camera=camera)

    def words(name: str) -> np.ndarray:
        buffer = drawn.compiled.resource(f"instance_cull.{name}")
        return read_buffer(gpu.device, buffer, np.uint32)

    assert words("raster_list_args")[:2].tolist() == [0, 1]  # no triangle for hardware
    count = int(words("raster_tile_counts")[0])
    tiles = words("raster_tiles")[: 2 * count].reshape(-1, 2)
    floor_ids = r.gpu_scene(scene).instances["first_id"][0] + np.arange(2)
    assert set(tiles[:, 0].tolist()) == set(floor_ids.tolist())
    # Each triangle's bounds in whole tiles of the 96x72 image (6 x 5 tiles).
    assert 2 * 6 <= count <= 2 * 6 * 5
    # A floor that reaches behind the camera: hardware clips it.
    scene.meshes[0] = Mesh([dataclasses.replace(plane(60.0, 60.0), material=0)])
    scene.version += 1
    drawn = r.draw(scene, camera=camera)
    assert words("raster_list_args")[0] == 3 * 2
    # An alpha-masked sheet: every triangle it shows goes to hardware raster.
    masked = masked_scene(tmp_path)
    r = Renderer(size=SIZE, technique="visibility", raster="compute", culling="off")
    view = CameraView(Camera(yfov=0.9, znear=0.1), look_at([0.8, 0.3, 2.6], [0, 0, -0.5]))
    drawn = r.draw(masked, camera=view)
    assert words("raster_list_args")[0] > 0


def test_compute_raster_serves_any_view(shared) -> None:
    """An orthographic light's view at index 1 of a view set, with its own size (as a shadow
    map is drawn): the compute rasteriser's depths equal hardware raster's for that view."""
    scene = GpuScene(shared, load_builtin("spheres"))
    w, h = 80, 80
    light = CameraView(
        Camera(type="orthographic", xmag=6.0, ymag=6.0, znear=0.5, zfar=40.0),
        look_at([8.0, 14.0, 9.0], [0.0, 2.5, 0.0]),
    )
    main = CameraView(Camera(yfov=1.0, znear=0.1), look_at([0, 3, 11], [0, 3, 0]))
    views = ViewSet(shared.device, shared.view_layout, capacity=2)
    views.write([View.from_camera(main, (96, 64)), View.from_camera(light, (w, h))])
    depths = {}
    for raster in ("hardware", "compute"):
        g = RenderGraph()
        cull = InstanceCullPass({"view": 1, "ids": True, "raster": raster, "size": (w, h)})
        g.add("shadow", cull, hiz_prev="shadow.hiz@prev")
        g.output("out", "shadow.vis64" if raster == "compute" else "shadow.depth")
        # The frame (the main view) is another size than the light's view.
        sizes = Sizes(96, 64, instances=64, draw_groups=64, triangles=1 << 17, raster_chunks=4096)
        scene.write_frame(exposure=1.0)
        compiled = g.compile(shared.device, sizes, shared)
        encoder = shared.device.create_command_encoder()
        g.execute(FrameContext(shared.device, encoder, shared, sizes, scene, views), compiled)
        shared.device.queue.submit([encoder.finish()])
        if raster == "compute":
            words = read_buffer(shared.device, compiled.output("out"), np.uint32)[: 2 * w * h]
            depths[raster] = words.reshape(h, w, 2)[..., 1].view(np.float32)
        else:
            depths[raster] = read_texture(shared.device, compiled.output("out"))[..., 0]
    hw, sw = depths["hardware"], depths["compute"]
    assert (hw > 0).mean() > 0.3
    assert ((hw > 0) != (sw > 0)).mean() <= 0.002
    assert (~np.isclose(sw, hw, rtol=5e-4, atol=0.0)).mean() <= 0.002


def test_missing_atomics_fall_back_to_hardware(gpu) -> None:
    lacking = dataclasses.replace(gpu, features=gpu.features - set(COMPUTE_RASTER_FEATURES))
    r = Renderer(size=SIZE, technique="visibility", raster="compute", gpu=lacking)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert r.raster_mode == "hardware"
        assert r.raster_mode == "hardware"
    assert len(caught) == 1 and "hardware" in str(caught[0].message)
    frame = r.render(load_builtin("cornell"))
    assert frame.image[..., :3].max() > 0
