"""The interactive viewer.

Most checks run the real render loop in-process on rendercanvas' offscreen canvas (the same
Viewer code a window runs; events go through the canvas event API). One group runs the
``froxel view`` command in a glfw window under Xvfb in a subprocess.
"""

from __future__ import annotations

import gc
import json
import math
import os
import shutil
import subprocess
import sys
import weakref
from pathlib import Path

import numpy as np
import pytest

from froxel.app.viewer import CameraInput, LightRig, Viewer, ViewerOptions, view
from froxel.errors import UnsupportedError
from froxel.gpu.resources import TextureUsage, create_texture, read_texture
from froxel.render.frame import FrameContext
from froxel.render.graph import Extent, Sizes
from froxel.render.present import DebugView, DebugViewRunner, Presenter
from froxel.render.renderer import Renderer
from froxel.render.techniques import TECHNIQUES, forward
from froxel.scene.builtin import load_builtin
from froxel.scene.orbit import OrbitController
from froxel.scene.transforms import translation
from froxel.scene.types import Light, LightType, Node
from tests.reference.debug_view import debug_color, fs_present

pytestmark = pytest.mark.gpu
SIZE = (96, 64)
SRC = Path(__file__).resolve().parents[1] / "src"


def offscreen_canvas(size=SIZE):
    from rendercanvas.offscreen import RenderCanvas

    return RenderCanvas(size=size)


def flush(canvas) -> None:
    """Dispatch submitted events, as the canvas scheduler does before each draw."""
    canvas._process_events()


def bitmap(canvas) -> np.ndarray:
    return np.asarray(canvas.draw())[..., :3]


@pytest.fixture
def make_viewer(gpu):
    made = []

    def make(scene_name="spheres", *, overlay=False, size=SIZE, **options):
        from froxel.app.viewer import _loader

        canvas = offscreen_canvas(size)
        renderer = Renderer(size=size)
        v = Viewer(
            canvas,
            load_builtin(scene_name),
            renderer,
            ViewerOptions(overlay=overlay, **options),
            loader=_loader(),
        )
        made.append(v)
        return v

    yield make
    for v in made:
        v.close()


def assert_images_close(a: np.ndarray, b: np.ndarray, max_diff: int = 1) -> None:
    assert a.shape == b.shape
    diff = np.abs(a.astype(int) - b.astype(int))
    assert diff.max() <= max_diff, f"max difference {diff.max()}"


# --- debug view and present passes against their float64 twins -----------------------------
def _upload(gpu, data: np.ndarray, fmt: str):
    h, w = data.shape[:2]
    usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST
    tex = create_texture(gpu.device, "test source", (w, h), fmt, usage)
    gpu.device.queue.write_texture(
        {"texture": tex, "mip_level": 0, "origin": (0, 0, 0)},
        np.ascontiguousarray(data),
        {"offset": 0, "bytes_per_row": w * data.itemsize * data.shape[2], "rows_per_image": h},
        (w, h, 1),
    )
    return tex


def _run_debug_view(shared, source, debug: DebugView, radius: float = 2.0) -> np.ndarray:
    device = shared.device
    encoder = device.create_command_encoder()
    ctx = FrameContext(device, encoder, shared, Sizes(source.width, source.height))
    out = DebugViewRunner(shared).encode(ctx, source, debug, radius)
    device.queue.submit([encoder.finish()])
    return read_texture(device, out)[..., :3].astype(np.float64) / 255.0


@pytest.mark.parametrize(
    ("mapping", "channel", "scale"),
    [
        ("color", 0, 1.0),
        ("color", 0, 0.25),
        ("signed", 0, 1.0),
        ("depth", 3, 2.0),
        ("scalar", 1, 1.0),
        ("scalar", 2, 3.0),
        ("heat", 0, 4.0),
    ],
)
def test_debug_view_matches_twin(gpu, shared, mapping, channel, scale):
    rng = np.random.default_rng(7)
    data = rng.uniform(-1.5, 5.0, size=(9, 13, 4)).astype(np.float32)
    data[0, :4] = 0.0  # zero / no surface
    data[1, :, :] = np.linspace(0.0, 4.0, 13)[:, None]  # a ramp through the heat range
    got = _run_debug_view(
        shared, _upload(gpu, data, "rgba32float"), DebugView("x", mapping, channel, scale)
    )
    np.testing.assert_allclose(
        got, debug_color(data, mapping, channel, scale), atol=0.6 / 255 + 1e-4
    )


def test_debug_view_reads_unsigned_counters(gpu, shared):
    counts = np.arange(8 * 6, dtype=np.uint32).reshape(6, 8, 1) % 17
    got = _run_debug_view(shared, _upload(gpu, counts, "r32uint"), DebugView("x", "heat", 0, 16.0))
    expected = debug_color(np.concatenate([counts, np.zeros((6, 8, 3))], axis=-1), "heat", 0, 16.0)
    np.testing.assert_allclose(got, expected, atol=0.6 / 255 + 1e-4)
    assert np.all(got[counts[..., 0] == 0] == 0)  # no light: black


def test_depth_scale_none_uses_scene_radius(gpu, shared):
    data = np.full((4, 4, 4), 3.0, dtype=np.float32)
    got = _run_debug_view(
        shared, _upload(gpu, data, "rgba32float"), DebugView("x", "depth", 3, None), radius=6.0
    )
    np.testing.assert_allclose(got, 1.0 / (1.0 + 3.0 / 6.0), atol=0.6 / 255)


@pytest.mark.parametrize("surface_format", ["rgba8unorm-srgb", "rgba8unorm", "bgra8unorm"])
def test_present_keeps_the_rendered_bytes(gpu, shared, surface_format):
    rng = np.random.default_rng(3)
    image = rng.integers(0, 256, size=(20, 30, 4), dtype=np.uint8)
    source = _upload(gpu, image, "rgba8unorm")
    usage = TextureUsage.RENDER_ATTACHMENT | TextureUsage.COPY_SRC
    surface = create_texture(gpu.device, "surface", (30, 20), surface_format, usage)
    encoder = gpu.device.create_command_encoder()
    ctx = FrameContext(gpu.device, encoder, shared, Sizes(30, 20))
    Presenter(shared, surface_format).encode(ctx, source, surface)
    gpu.device.queue.submit([encoder.finish()])
    shown = read_texture(gpu.device, surface)
    if surface_format.startswith("bgra"):
        shown = shown[..., [2, 1, 0, 3]]
    expected = fs_present(image[..., :3], surface_format.endswith("-srgb"))
    assert_images_close(shown[..., :3], expected, max_diff=0)
    np.testing.assert_array_equal(expected, image[..., :3])  # the round trip is lossless
    assert np.all(shown[..., 3] == 255)


# --- the render loop on an offscreen canvas ------------------------------------------------
def test_viewer_shows_the_offscreen_render(make_viewer, tmp_path):
    shot = tmp_path / "shot.png"
    v = make_viewer(screenshot=shot, hdr_screenshot=True)
    shown = bitmap(v.canvas)
    frame = v.renderer.render(v.scene, camera=0)
    # The first view is the scene's first glTF camera, exactly as `froxel render` uses it.
    np.testing.assert_array_equal(v.last.camera.world, frame.camera.world)
    assert_images_close(shown, frame.image[..., :3])
    v.save_screenshot(shot)
    from PIL import Image

    assert_images_close(np.asarray(Image.open(shot)), frame.image[..., :3], max_diff=0)
    # Radiance comes from a float32 render of the same view, as `froxel render --hdr-out`.
    hdr = np.load(shot.with_suffix(".npy"))
    expected = v.renderer.render(v.scene, camera=0, hdr=True).hdr
    np.testing.assert_allclose(hdr, expected, rtol=1e-5, atol=1e-6)


def test_camera_less_scene_starts_auto_framed(make_viewer, gpu):
    v = make_viewer()
    v.scene.nodes = [n for n in v.scene.nodes if n.camera is None]
    v.scene.roots = list(range(len(v.scene.nodes)))
    v._start_scene(v.scene, None)
    shown = bitmap(v.canvas)
    expected = v.renderer.render(v.scene).image[..., :3]  # Renderer's own auto framing
    np.testing.assert_allclose(
        v.last.camera.world, v.renderer.camera_for(v.scene, None).world, atol=1e-9
    )
    assert_images_close(shown, expected)


def _drag(canvas, start, end, button=1, modifiers=()):
    base = {"buttons": (button,), "modifiers": modifiers, "button": button}
    canvas.submit_event({"event_type": "pointer_down", "x": start[0], "y": start[1], **base})
    canvas.submit_event({"event_type": "pointer_move", "x": end[0], "y": end[1], **base})
    canvas.submit_event(
        {"event_type": "pointer_up", "x": end[0], "y": end[1], **base, "buttons": ()}
    )


def _key(canvas, key, kind="key_down"):
    canvas.submit_event({"event_type": kind, "key": key, "modifiers": ()})


def test_orbit_drag_turns_about_the_target(make_viewer):
    v = make_viewer()
    bitmap(v.canvas)
    target, distance, yaw0 = v.input.orbit.target.copy(), v.input.orbit.distance, v.input.orbit.yaw
    before = v.last.camera.position
    _drag(v.canvas, (40, 30), (80, 30))
    flush(v.canvas)
    bitmap(v.canvas)
    after = v.last.camera.position
    assert v.input.pinned is None  # moved off the glTF camera
    np.testing.assert_allclose(np.linalg.norm(after - target), distance, rtol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(before - target), distance, rtol=1e-6)
    assert v.input.orbit.yaw == pytest.approx(yaw0 - 40 * OrbitController.ORBIT_RADIANS_PER_PIXEL)
    assert after[0] < before[0]  # dragged right: the camera went left around the spheres


def test_wheel_zooms_and_shift_drag_pans(make_viewer):
    v = make_viewer()
    bitmap(v.canvas)
    distance = v.input.orbit.distance
    v.canvas.submit_event(
        {"event_type": "wheel", "dx": 0.0, "dy": 200.0, "x": 5, "y": 5, "modifiers": ()}
    )
    flush(v.canvas)
    bitmap(v.canvas)
    assert v.input.orbit.distance == pytest.approx(distance * OrbitController.ZOOM_PER_STEP**2)
    target = v.input.orbit.target.copy()
    right = v.last.camera.world[:3, 0]
    _drag(v.canvas, (10, 10), (30, 10), modifiers=("Shift",))
    flush(v.canvas)
    bitmap(v.canvas)
    moved = v.input.orbit.target - target
    assert np.dot(moved, right) < 0 and np.linalg.norm(np.cross(moved, right)) < 1e-9


def test_keys_frame_all_fly_and_quit(make_viewer):
    v = make_viewer()
    bitmap(v.canvas)
    _key(v.canvas, "f")
    flush(v.canvas)
    bitmap(v.canvas)
    framed = OrbitController.framing(v.scene, SIZE[0] / SIZE[1]).view()
    np.testing.assert_allclose(v.last.camera.world, framed.world, atol=1e-12)
    _key(v.canvas, "Tab")
    flush(v.canvas)
    assert v.input.mode == "fly"
    start, forward_axis = v.last.camera.position, -v.last.camera.world[:3, 2]
    _key(v.canvas, "w")
    flush(v.canvas)
    v.input.update(0.5)  # the loop calls this with the frame time
    _key(v.canvas, "w", "key_up")
    flush(v.canvas)
    bitmap(v.canvas)
    step = v.last.camera.position - start
    np.testing.assert_allclose(step / np.linalg.norm(step), forward_axis, atol=1e-9)
    assert np.linalg.norm(step) == pytest.approx(v.input.fly.speed * 0.5)
    _key(v.canvas, "Escape")
    flush(v.canvas)
    assert v.canvas.get_closed()


def test_number_keys_select_gltf_cameras(make_viewer):
    v = make_viewer()
    _drag(v.canvas, (10, 10), (50, 40))
    flush(v.canvas)
    bitmap(v.canvas)
    assert v.pinned_camera() is None
    _key(v.canvas, "1")
    flush(v.canvas)
    bitmap(v.canvas)
    assert v.pinned_camera() == 0
    np.testing.assert_array_equal(v.last.camera.world, v.scene.camera_views()[0].world)


def test_overlay_draws_over_the_frame_and_h_hides_it(make_viewer):
    v = make_viewer(overlay=True, size=(200, 160))
    with_overlay = [bitmap(v.canvas) for _ in range(2)][-1]
    plain = v.renderer.render(v.scene, camera=v.last.camera).image[..., :3]
    assert np.mean(np.any(with_overlay != plain, axis=-1)) > 0.05
    _key(v.canvas, "h")
    flush(v.canvas)
    assert_images_close(bitmap(v.canvas), plain)
    assert v.overlay is not None and not v.overlay.visible


def test_p_saves_a_screenshot(make_viewer, tmp_path):
    shot = tmp_path / "key.png"
    v = make_viewer(screenshot=shot)
    bitmap(v.canvas)
    _key(v.canvas, "p")
    flush(v.canvas)
    shown = bitmap(v.canvas)
    from PIL import Image

    assert_images_close(np.asarray(Image.open(shot)), shown)
    assert not shot.with_suffix(".npy").exists()  # HDR only on request


def test_resize_renders_the_new_size_and_releases_old_targets(make_viewer):
    v = make_viewer()
    bitmap(v.canvas)
    old_ldr = weakref.ref(v.last.texture("ldr"))
    for size in [(80, 48), (120, 72), (64, 64)]:
        v.canvas.set_physical_size(*size)
        shown = bitmap(v.canvas)
        assert shown.shape[:2] == (size[1], size[0])
        assert v.last.compiled.extent == Extent(*size)
        expected = v.renderer.render(v.scene, camera=v.last.camera).image[..., :3]
        assert_images_close(shown, expected)
    gc.collect()
    assert old_ldr() is None, "the first size's targets are still alive"


def test_debug_views_show_aovs(make_viewer):
    v = make_viewer()
    bitmap(v.canvas)
    assert {"normal", "depth", "base colour"} <= set(v.debug_views())
    v.debug_view = "normal"
    shown = bitmap(v.canvas).astype(np.float64) / 255
    frame = v.renderer.render(v.scene, camera=v.last.camera, aovs=True)
    normal = np.concatenate([frame.aovs["normal"], np.ones((*SIZE[::-1], 1))], axis=-1)
    np.testing.assert_allclose(shown, debug_color(normal, "signed", 0, 1.0), atol=1.0 / 255 + 1e-4)
    assert "debug_view" in v.stats.gpu_ms or not v.gpu.has_timestamps


def test_shadow_views_and_controls(make_viewer):
    v = make_viewer()
    bitmap(v.canvas)
    assert {"shadow (strongest light)", "shadow cascades"} <= set(v.debug_views())
    v.debug_view = "shadow cascades"
    shown = bitmap(v.canvas).astype(np.float64) / 255
    drawn = v.renderer.draw(v.scene, camera=v.last.camera, aovs=True)
    cascades = read_texture(v.gpu.device, drawn.texture("shadow_cascades")).astype(np.float64)
    np.testing.assert_allclose(shown, debug_color(cascades, "color", 0, 1.0), atol=1.0 / 255 + 1e-3)
    v.debug_view = None
    shadowed = bitmap(v.canvas).astype(np.float64)
    v.set_shadow_option("budget", 3)
    v.set_shadow_option("pcf", 5)
    bitmap(v.canvas)
    assert (v.renderer.shadow_settings.budget, v.renderer.shadow_settings.pcf) == (3, 5)
    v.set_setting("shadows", "off")
    unshadowed = bitmap(v.canvas).astype(np.float64).mean()
    assert unshadowed > shadowed.mean()
    v.set_setting("shadows", "rt")  # ray-traced: shadowed again
    assert bitmap(v.canvas).astype(np.float64).mean() < unshadowed
    with pytest.raises(ValueError, match="shadows must be one of"):
        v.set_setting("shadows", "soft")


def test_overlay_shadow_panel_draws(make_viewer):
    """The Shadows panel's widgets run (the panel is collapsed by default)."""
    v = make_viewer(overlay=True, size=(200, 160))
    imgui = v.overlay.imgui

    def panel():
        imgui.begin("shadows")
        v.overlay._shadows()
        imgui.end()

    v.overlay.renderer.set_gui(panel)
    bitmap(v.canvas)
    bitmap(v.canvas)
    assert v.renderer.shadow_plan is not None


def test_technique_switch_reuses_the_scene_upload(make_viewer, monkeypatch):
    built = []

    def forward_again(settings):
        built.append(settings)
        return forward(settings)

    monkeypatch.setitem(TECHNIQUES, "forward-again", forward_again)
    v = make_viewer()
    bitmap(v.canvas)
    uploaded = v.renderer.gpu_scene(v.scene)
    v.set_setting("technique", "forward-again")
    bitmap(v.canvas)
    assert built, "the new technique's graph was not built"
    assert v.renderer.technique == "forward-again"
    assert v.last.compiled is v.renderer.graph().compile(
        v.gpu.device, Sizes(*SIZE), v.renderer.shared
    )
    assert v.renderer.gpu_scene(v.scene) is uploaded
    v.set_setting("brdf", "seed")
    bitmap(v.canvas)
    assert v.renderer.gpu_scene(v.scene) is uploaded
    with pytest.raises(ValueError, match="technique must be one of"):
        v.set_setting("technique", "no-such-technique")


def test_failing_setting_is_reverted_and_shown(make_viewer, monkeypatch):
    def unsupported(settings):
        raise UnsupportedError("needs a feature this adapter lacks")

    monkeypatch.setitem(TECHNIQUES, "broken", unsupported)
    v = make_viewer()
    bitmap(v.canvas)
    v.set_setting("technique", "broken")
    bitmap(v.canvas)
    assert v.renderer.technique == "forward"
    assert "needs a feature" in (v.error or "")


def test_bad_asset_shows_the_error_and_keeps_running(make_viewer):
    v = make_viewer()
    before = bitmap(v.canvas)
    scene = v.scene
    assert not v.load("builtin:nope")
    assert "nope" in v.error
    assert v.scene is scene
    assert_images_close(bitmap(v.canvas), before, max_diff=0)
    assert v.load("builtin:cornell")
    assert v.error is None and v.scene is not scene
    bitmap(v.canvas)
    assert v.last.camera.camera.name == "inside"


def test_view_function_takes_any_canvas(gpu):
    canvas = offscreen_canvas()
    v = view("builtin:cornell", canvas=canvas, options=ViewerOptions(overlay=False), size=SIZE)
    try:
        shown = bitmap(canvas)
        assert_images_close(shown, v.renderer.render(v.scene, camera=0).image[..., :3])
    finally:
        v.close()


def test_jupyter_canvas_is_importable():
    pytest.importorskip(
        "jupyter_rfb", reason="jupyter_rfb not installed (optional notebook canvas)"
    )
    from rendercanvas.jupyter import RenderCanvas

    assert RenderCanvas is not None


# --- light count and animation: CPU only ----------------------------------------------------
def _three_light_scene():
    scene = load_builtin("cornell")
    for i in range(2):
        scene.lights.append(Light(LightType.POINT, intensity=5.0, name=f"extra {i}"))
        scene.add_node(Node(matrix=translation((0.5 * i, 1.0, 1.0)), light=len(scene.lights) - 1))
    return scene


def test_light_rig_count_and_animation():
    scene = _three_light_scene()
    original = [w[:3, 3].copy() for _, w in scene.light_instances()]
    rig = LightRig(scene)
    assert rig.total == 3
    rig.count = 1
    rig.apply()
    assert len(scene.light_instances()) == 1
    rig.count = 3
    rig.animate = True
    rig.advance(0.5)
    angle = LightRig.RADIANS_PER_SECOND * 0.5
    moved = [w[:3, 3] for _, w in scene.light_instances()]
    for p0, p1 in zip(original, moved, strict=True):
        r0, r1 = p0 - rig.pivot, p1 - rig.pivot
        assert r1[1] == pytest.approx(r0[1])  # about the vertical axis
        np.testing.assert_allclose(np.hypot(r1[0], r1[2]), np.hypot(r0[0], r0[2]), atol=1e-12)
        turned = math.atan2(r0[0], r0[2]) - math.atan2(r1[0], r1[2])
        if np.hypot(r0[0], r0[2]) > 1e-9:
            assert math.remainder(turned + angle, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    rig.restore()
    np.testing.assert_allclose([w[:3, 3] for _, w in scene.light_instances()], original)


def test_camera_input_ignores_moves_without_a_drag():
    scene = load_builtin("spheres")
    ci = CameraInput(scene.camera_views()[0], scene, pinned=True)
    ci.handle({"event_type": "pointer_move", "x": 50.0, "y": 10.0, "buttons": (), "modifiers": ()})
    assert ci.pinned is not None


# --- the `froxel view` window under Xvfb ----------------------------------------------------
@pytest.fixture(scope="module")
def display():
    """A DISPLAY for glfw: a private Xvfb when installed, else the session's display."""
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        if os.environ.get("DISPLAY"):
            yield os.environ["DISPLAY"]
            return
        pytest.skip("neither Xvfb nor a DISPLAY: install xvfb (scripts/bootstrap.sh does)")
    read, write = os.pipe()
    proc = subprocess.Popen(
        [xvfb, "-displayfd", str(write), "-screen", "0", "640x480x24", "-nolisten", "tcp"],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    with os.fdopen(read) as f:
        number = f.readline().strip()
    try:
        assert number.isdigit(), "Xvfb did not report a display number"
        yield f":{number}"
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def _run(display, *args, timeout=300):
    env = {**os.environ, "DISPLAY": display, "PYTHONPATH": str(SRC), "XDG_RUNTIME_DIR": "/tmp"}
    return subprocess.run(
        [sys.executable, *args], env=env, capture_output=True, text=True, timeout=timeout
    )


def test_window_screenshot_matches_offscreen_render(display, gpu, tmp_path):
    """With the single-sample image (the viewer's TAA would blend its jittered frames)."""
    shot = tmp_path / "window.png"
    cmd = ["-m", "froxel", "view", "builtin:spheres", "--size", "96x64", "--frames", "3"]
    cmd += ["--aa", "none"]
    result = _run(display, *cmd, "--screenshot", str(shot), "--hdr-screenshot", "--no-vsync")
    assert result.returncode == 0, result.stderr
    from PIL import Image

    shown = np.asarray(Image.open(shot))
    frame = Renderer(size=(96, 64)).render(load_builtin("spheres"), hdr=True)
    assert_images_close(shown, frame.image[..., :3])
    np.testing.assert_allclose(np.load(shot.with_suffix(".npy")), frame.hdr, rtol=1e-3, atol=1e-4)


def test_window_with_a_bad_asset_keeps_running_and_exits_non_zero(display, tmp_path):
    """The window shows the error for all its frames; a batch caller sees exit status 3 and
    no (empty) screenshot."""
    shot = tmp_path / "empty.png"
    cmd = ["-m", "froxel", "view", "builtin:nope", "--size", "64x48", "--frames", "2"]
    result = _run(display, *cmd, "--screenshot", str(shot))
    assert result.returncode == 3, result.stderr
    assert "no built-in scene 'nope'" in result.stderr
    assert "no screenshot" in result.stderr
    assert not shot.exists()


WINDOW_SCRIPT = """
import json, sys
import numpy as np
from rendercanvas.glfw import RenderCanvas, loop
from froxel.app.viewer import Viewer, ViewerOptions
from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin

canvas = RenderCanvas(size=(96, 64), update_mode="fastest", vsync=False)
viewer = Viewer(canvas, load_builtin("spheres"), Renderer(size=(96, 64)), ViewerOptions(frames=8))
report = {"sizes": [], "eyes": []}
def event(e):
    canvas.submit_event({"modifiers": (), "buttons": (1,), "button": 1, "x": 0, "y": 0, **e})
def script(_):
    n = viewer.frames_drawn
    drawn = viewer.last
    size = None if drawn is None else [drawn.compiled.extent.width, drawn.compiled.extent.height]
    report["sizes"].append(size)
    report["eyes"].append(viewer.input.view().position.tolist())
    report.setdefault("distance0", viewer.input.orbit.distance)
    if n == 2:
        event({"event_type": "pointer_down", "x": 20, "y": 20})
        event({"event_type": "pointer_move", "x": 60, "y": 20})
        event({"event_type": "pointer_up", "x": 60, "y": 20, "buttons": ()})
        event({"event_type": "wheel", "dx": 0.0, "dy": 100.0})
        event({"event_type": "key_down", "key": "Tab"})
    if n == 4:
        canvas.set_logical_size(80, 56)
canvas.add_event_handler(script, "before_draw")
loop.run()
report["mode"] = viewer.input.mode
report["distance"] = viewer.input.orbit.distance
report["yaw"] = viewer.input.orbit.yaw
report["size"] = list(viewer.renderer.size)
print(json.dumps(report))
"""


def test_window_events_and_resize(display):
    result = _run(display, "-c", WINDOW_SCRIPT)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["mode"] == "fly"  # the Tab key went through
    start = OrbitController.from_view(load_builtin("spheres").camera_views()[0], 1.0)
    assert report["yaw"] == pytest.approx(start.yaw - 40 * OrbitController.ORBIT_RADIANS_PER_PIXEL)
    assert report["distance"] == pytest.approx(report["distance0"] * OrbitController.ZOOM_PER_STEP)
    eyes = np.array(report["eyes"])
    assert np.linalg.norm(eyes[-1] - eyes[0]) > 0.1  # the drawn camera moved
    assert report["size"] == [80, 56]
    assert report["sizes"][-1] == [80, 56]
    assert report["sizes"][4] == [96, 64]  # the size asked for, before the resize


def test_window_without_a_display_says_so():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env |= {"PYTHONPATH": str(SRC), "XDG_RUNTIME_DIR": "/tmp"}
    result = subprocess.run(
        [sys.executable, "-m", "froxel", "view", "builtin:spheres", "--frames", "1"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 1
    assert "needs a display" in result.stderr


def test_camera_pipeline_settings_and_sun_time(make_viewer, tmp_path):
    """The overlay's Camera section: AA, bloom, auto-exposure, AO and LUT settings change the
    graph, a broken LUT shows its error, the sun-time slider moves the sky's sun (maps kept
    in memory only) and camera cuts restart TAA."""
    v = make_viewer(overlay=True, size=(160, 120))
    bitmap(v.canvas)
    for name, value in [("aa", "taa"), ("bloom", 0.1), ("exposure", "auto"), ("ao", "gtao")]:
        v.set_setting(name, value)
    bitmap(v.canvas)
    names = set(v.last.compiled.outputs)
    assert {"velocity_buffer", "bloom", "exposure_state", "ao"} <= names
    bad = tmp_path / "bad.cube"
    bad.write_text("LUT_3D_SIZE 2\n0 0 0\n")
    v.set_setting("color_lut", str(bad))
    assert "truncated" in (v.error or "") and v.renderer.color_lut is None
    before = v.renderer.env.sky_model
    assert before is not None
    v.set_sun_time(7.0)
    bitmap(v.canvas)
    after = v.renderer.env.sky_model
    assert after is not None and after.sun_elevation < before.sun_elevation
    assert v.renderer.persist_environments is False
    assert after.turbidity == before.turbidity  # only the sun moved
    v.frame_all()
    assert v.renderer._reset_history
