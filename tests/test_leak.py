"""Memory stays flat in a loop of frames: render() with readback, draw() without, the viewer.

Before the fix, process memory grew by about 0.33 MB per frame (1.9 MB with forward+): Mesa
22.3's lavapipe recompiled every shader that branches on uniform-buffer values at each dispatch
and never freed the copies, so froxel binds its constant blocks as read-only storage buffers
(render/graph.py, SlotKind.UNIFORM). The bound below is under a third of the smallest growth
that leak caused (54 KB a frame, the viewer at 32x32). benchmarks/memory_growth.py measures
the same on any adapter.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc
import os
import statistics
from collections.abc import Callable
from pathlib import Path

import pytest

from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin

pytestmark = pytest.mark.gpu

SIZE = (32, 32)
WARMUP = 16  # pipelines, caches and allocator pools settle
FRAMES = 200
SAMPLE_EVERY = 10
MAX_GROWTH_PER_FRAME = 16 * 1024  # bytes; the leak was 54 to 1900 KB a frame


def _libc_trim() -> Callable[[], object]:
    """glibc's malloc_trim: hands freed heap pages back, so the resident size follows live
    memory instead of what earlier tests freed (without it, the first samples can be 10 MB
    lower than the later ones after a test that freed a lot)."""
    name = ctypes.util.find_library("c")
    trim = getattr(ctypes.CDLL(name), "malloc_trim", None) if name else None
    return (lambda: trim(0)) if trim is not None else (lambda: None)


TRIM = _libc_trim()


def resident_bytes() -> int:
    statm = Path("/proc/self/statm")
    if not statm.exists():
        pytest.skip("needs /proc/self/statm (Linux) to read the resident set size")
    gc.collect()
    TRIM()
    return int(statm.read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def growth_per_frame(frame: Callable[[int], object]) -> float:
    """Resident bytes gained per call of ``frame``, after WARMUP calls: the median sample of
    the last quarter against the median of the second. A leak grows steadily; what this
    ignores are single samples 10-20 MB off either way (allocator pools of lavapipe's threads
    come and go) and one-off steps early on (a pool's first allocation)."""
    for i in range(WARMUP):
        frame(i)
    samples: list[int] = []
    for i in range(FRAMES):
        frame(WARMUP + i)
        if i % SAMPLE_EVERY == 0:
            samples.append(resident_bytes())
    quarter = len(samples) // 4
    frames_between = 2 * quarter * SAMPLE_EVERY
    late, early = samples[-quarter:], samples[quarter : 2 * quarter]
    return (statistics.median(late) - statistics.median(early)) / frames_between


def check(per_frame: float) -> None:
    assert per_frame < MAX_GROWTH_PER_FRAME, f"memory grew {per_frame / 1024:.0f} KB per frame"


def test_render_loop_with_readback_does_not_grow(gpu):
    # The default sky: the background pass branches on the environment's mode.
    renderer = Renderer(size=SIZE, gpu=gpu)
    scene = load_builtin("spheres")
    check(growth_per_frame(lambda i: renderer.render(scene, hdr=i % 2 == 0)))


def test_draw_loop_of_a_culled_technique_does_not_grow(gpu):
    # Clustered forward branches on the light grid in its fragment shader.
    renderer = Renderer(size=SIZE, technique="clustered-forward", env="none", gpu=gpu)
    scene = load_builtin("cornell")
    check(growth_per_frame(lambda i: renderer.draw(scene, time_s=i / 60.0)))


def test_viewer_loop_does_not_grow(gpu):
    from rendercanvas.offscreen import RenderCanvas

    from froxel.app.viewer import Viewer, ViewerOptions

    canvas = RenderCanvas(size=SIZE)
    viewer = Viewer(
        canvas, load_builtin("spheres"), Renderer(size=SIZE, gpu=gpu), ViewerOptions(overlay=False)
    )
    try:
        check(growth_per_frame(lambda i: canvas.draw()))
    finally:
        viewer.close()
