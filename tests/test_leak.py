"""Memory stays flat in a loop of frames: render() with readback, draw() without, the viewer.

Before the fix, process memory grew by about 0.33 MB per frame (1.9 MB with forward+): Mesa
22.3's lavapipe recompiled every shader that branches on uniform-buffer values at each dispatch
and never freed the copies, so froxel binds its constant blocks as read-only storage buffers
(render/graph.py, SlotKind.UNIFORM). The bound below is under a third of the smallest growth
that leak caused (54 KB a frame, the viewer at 32x32). benchmarks/memory_growth.py measures
the same on any adapter.
"""

from __future__ import annotations

import gc
import os
from collections.abc import Callable
from pathlib import Path

import pytest

from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin

pytestmark = pytest.mark.gpu

SIZE = (32, 32)
WARMUP = 16  # pipelines, caches and allocator pools settle
FRAMES = 160
SAMPLE_EVERY = 8
MAX_GROWTH_PER_FRAME = 16 * 1024  # bytes; the leak was 54 to 1900 KB a frame


def resident_bytes() -> int:
    statm = Path("/proc/self/statm")
    if not statm.exists():
        pytest.skip("needs /proc/self/statm (Linux) to read the resident set size")
    return int(statm.read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def growth_per_frame(frame: Callable[[int], object]) -> float:
    """Resident bytes gained per call of ``frame``, after WARMUP calls. The lowest of several
    samples at the start and at the end are compared: allocators and lavapipe's threads make
    transient spikes of tens of MB that a single sample could catch."""
    for i in range(WARMUP):
        frame(i)
    samples: list[int] = []
    for i in range(FRAMES):
        frame(WARMUP + i)
        if i % SAMPLE_EVERY == 0:
            gc.collect()
            samples.append(resident_bytes())
    window = len(samples) // 4
    frames_between = (len(samples) - window) * SAMPLE_EVERY
    return (min(samples[-window:]) - min(samples[:window])) / frames_between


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
    scene = load_builtin("lights", lights=64)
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
