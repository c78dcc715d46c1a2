"""Choosing the adapter (--backend, --adapter, $FROXEL_ADAPTER) and what a --frames viewer run
tells a batch caller through its exit status."""

from __future__ import annotations

from pathlib import Path

import pytest
import wgpu

from froxel.errors import GpuError, OutputError
from froxel.gpu.context import (
    AdapterChoice,
    _choose_adapter,
    choose_adapter,
    describe_adapters,
    get_context,
)

pytestmark = pytest.mark.gpu


def _listed() -> list[dict]:
    adapters = describe_adapters()
    if not any(a["usable"] for a in adapters):
        pytest.skip("no usable adapter")
    return adapters


def test_adapters_are_listed_in_wgpu_order_with_their_backend(gpu):
    adapters = _listed()
    assert [a["index"] for a in adapters] == list(range(len(adapters)))
    for a, raw in zip(adapters, wgpu.gpu.enumerate_adapters_sync(), strict=True):
        assert a["backend"] == raw.info["backend_type"]
        assert a["usable"] == (a["backend"] in ("Vulkan", "Metal", "D3D12"))


def test_an_index_and_a_name_choose_that_adapter(gpu, monkeypatch):
    adapters = _listed()
    first = next(a for a in adapters if a["usable"])
    chosen = _choose_adapter(AdapterChoice(adapter=str(first["index"])))
    assert chosen.info["backend_type"] == first["backend"]
    by_name = _choose_adapter(AdapterChoice(adapter=first["adapter"][:6].upper()))
    assert by_name.info["backend_type"] in ("Vulkan", "Metal", "D3D12")
    monkeypatch.setenv("FROXEL_ADAPTER", str(first["index"]))
    assert _choose_adapter(AdapterChoice()).info["device"] == first["adapter"]
    backend = first["backend"].lower()
    assert _choose_adapter(AdapterChoice(backend=backend)).info["backend_type"] == first["backend"]


@pytest.mark.parametrize(
    ("choice", "message"),
    [
        (AdapterChoice(adapter="99"), "no such adapter"),
        (AdapterChoice(adapter="no adapter is called this"), "matches no adapter"),
        (AdapterChoice(backend="gl"), "OpenGL"),
    ],
)
def test_a_choice_that_cannot_work_is_a_gpu_error(gpu, choice, message):
    _listed()
    with pytest.raises(GpuError, match=message) as info:
        _choose_adapter(choice)
    assert info.value.exit_code == 4 and "\n" not in str(info.value)


def test_an_unusable_adapter_named_explicitly_is_refused(gpu):
    gl = [a for a in _listed() if a["backend"] == "OpenGL"]
    if not gl:
        pytest.skip("no OpenGL adapter on this machine")
    with pytest.raises(GpuError, match="mesa-vulkan-drivers"):
        _choose_adapter(AdapterChoice(adapter=str(gl[0]["index"])))


def test_backend_names_are_checked():
    with pytest.raises(ValueError, match="backend must be one of"):
        AdapterChoice(backend="opengl")


def test_choosing_another_adapter_makes_a_new_shared_context(gpu, monkeypatch):
    from froxel.gpu import context

    # The session's shared context comes back when the test ends.
    for name in ("_shared", "_shared_choice", "_choice"):
        monkeypatch.setattr(context, name, getattr(context, name))
    first = next(a for a in _listed() if a["usable"])
    choose_adapter(adapter=str(first["index"]))
    ctx = get_context()
    assert ctx is not gpu and ctx.info["device"] == first["adapter"]
    assert get_context() is ctx  # the same choice keeps it


# --- viewer exit status -------------------------------------------------------------------
def _viewer(tmp_path: Path, screenshot: Path, error: str | None):
    from rendercanvas.offscreen import RenderCanvas

    from froxel.app.viewer import Viewer, ViewerOptions
    from froxel.render.renderer import Renderer
    from froxel.scene.builtin import load_builtin
    from froxel.scene.types import Scene

    scene = Scene(name="empty") if error else load_builtin("spheres")
    options = ViewerOptions(frames=2, screenshot=screenshot, overlay=False)
    canvas = RenderCanvas(size=(16, 16))
    return Viewer(canvas, scene, Renderer(size=(16, 16)), options, error=error), canvas


def test_a_viewer_whose_scene_never_loaded_exits_3_without_a_screenshot(gpu, tmp_path):
    from froxel.app.viewer import exit_status

    shot = tmp_path / "shot.png"
    viewer, canvas = _viewer(tmp_path, shot, error="could not load missing.glb")
    for _ in range(2):
        canvas.draw()
    assert canvas.get_closed()
    assert exit_status(viewer) == 3 and not shot.exists()


def test_a_failed_screenshot_ends_the_run_with_its_exit_status(gpu, tmp_path):
    from froxel.app.viewer import exit_status

    (tmp_path / "file").write_bytes(b"x")
    viewer, canvas = _viewer(tmp_path, tmp_path / "file" / "shot.png", error=None)
    for _ in range(2):
        canvas.draw()
    assert canvas.get_closed()
    assert isinstance(viewer.failure, OutputError)
    assert exit_status(viewer) == OutputError.exit_code == 5
    assert "cannot write" in (viewer.error or "")


def test_a_good_run_exits_0_with_its_screenshot(gpu, tmp_path):
    from froxel.app.viewer import exit_status

    shot = tmp_path / "shot.png"
    viewer, canvas = _viewer(tmp_path, shot, error=None)
    for _ in range(2):
        canvas.draw()
    assert exit_status(viewer) == 0 and shot.read_bytes()[:4] == b"\x89PNG"
