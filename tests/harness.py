"""Shader-function test harness, modelled on wgpu-py's ``wgpu.utils.compute_with_buffers``.

A test composes the library files under test, a tiny WGSL source of its own and the fixed
kernel below (whole texts, concatenated in order by ``froxel.gpu.shaders.compose``), runs it on the
shared device and gets numpy arrays back.

Two levels:

* :func:`compute_with_buffers` binds numpy arrays as storage / uniform buffers of group 2 (groups
  0 and 1 stay free for the GPU scene and the view: pass a GpuScene and a ViewSet to bind them)
  and returns the read-write buffers after one dispatch.
* :func:`map_rows` maps every row of an ``(N, <=16)`` float32 argument grid through the test's
  ``fn under_test(x: HarnessArgs) -> HarnessResult`` and returns the ``(N, 16)`` results. The
  test's source is the one-line adapter from the 16 argument floats to the function under test;
  nothing is spliced into WGSL text.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import wgpu

from froxel.gpu.bindings import IO_GROUP, SCENE_GROUP, VIEW_GROUP
from froxel.gpu.pipelines import create_bind_group_layout, create_compute_pipeline
from froxel.gpu.resources import BufferUsage, create_buffer, read_buffer
from froxel.gpu.shaders import Source
from froxel.render.compute import SHADING_LIBRARY as COMPOSED_SHADING_LIBRARY
from froxel.render.frame import CameraFrame, FrameContext
from froxel.render.graph import CompiledGraph, RenderGraph, Sizes
from froxel.render.scene_gpu import GpuScene
from froxel.render.shared import SharedResources
from froxel.render.view import View, ViewSet
from froxel.scene.camera import look_at
from froxel.scene.types import Camera, CameraView, Light, Material, Mesh, Node, Primitive, Scene

WORKGROUP_SIZE = 64
ARGS_WIDTH = 16  # f32 per argument row: HarnessArgs is four vec4f
RESULT_WIDTH = 16  # f32 per result row: HarnessResult is four vec4f

# Library files of the shading code, as every shading pass composes them.
SHADING_LIBRARY = COMPOSED_SHADING_LIBRARY

MAP_KERNEL: Source = (
    "harness.wgsl",
    """\
// tests/harness.py: results[i] = under_test(args[i]).
struct HarnessArgs {
    a: vec4f,
    b: vec4f,
    c: vec4f,
    d: vec4f,
}

struct HarnessResult {
    a: vec4f,
    b: vec4f,
    c: vec4f,
    d: vec4f,
}

@group(2) @binding(0) var<storage, read> harness_args: array<HarnessArgs>;
@group(2) @binding(1) var<storage, read_write> harness_results: array<HarnessResult>;

@compute @workgroup_size(64)
fn harness_main(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x + id.y * 65535u * 64u;
    if (i >= arrayLength(&harness_results)) {
        return;
    }
    harness_results[i] = under_test(harness_args[i]);
}
""",
)

_pipelines: dict[tuple[Any, ...], tuple[Any, Any]] = {}


def _io_layout(
    shared: SharedResources,
    inputs: Sequence[int],
    outputs: Sequence[int],
    uniforms: Sequence[int],
) -> Any:
    stage = wgpu.ShaderStage.COMPUTE
    entries = [
        {"binding": b, "visibility": stage, "buffer": {"type": "read-only-storage"}} for b in inputs
    ]
    entries += [{"binding": b, "visibility": stage, "buffer": {"type": "storage"}} for b in outputs]
    entries += [
        {"binding": b, "visibility": stage, "buffer": {"type": "uniform"}} for b in uniforms
    ]
    return create_bind_group_layout(shared.device, "harness io (group 2)", entries)


def _pipeline(
    shared: SharedResources,
    sources: tuple[Source, ...],
    entry: str,
    constants: Mapping[str, float | int | bool],
    bindings: tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]],
    with_scene: bool,
) -> tuple[Any, Any]:
    key = (
        id(shared.device),
        sources,
        entry,
        tuple(sorted(constants.items())),
        bindings,
        with_scene,
    )
    if key not in _pipelines:
        io_layout = _io_layout(shared, *bindings)
        group0 = shared.scene_layout if with_scene else shared.empty_layout
        group1 = shared.view_layout if with_scene else shared.empty_layout
        layout = shared.device.create_pipeline_layout(
            bind_group_layouts=[group0, group1, io_layout]
        )
        module = shared.shaders.module(sources, label=f"harness {entry}")
        pipeline = create_compute_pipeline(
            shared.device,
            f"harness {entry}",
            layout=layout,
            compute={"module": module, "entry_point": entry, "constants": dict(constants)},
        )
        _pipelines[key] = (pipeline, io_layout)
    return _pipelines[key]


def compute_with_buffers(
    shared: SharedResources,
    sources: Sequence[Source],
    *,
    entry: str,
    outputs: Mapping[int, np.ndarray],
    inputs: Mapping[int, np.ndarray] | None = None,
    uniforms: Mapping[int, np.ndarray] | None = None,
    workgroups: tuple[int, int, int],
    constants: Mapping[str, float | int | bool] | None = None,
    scene: GpuScene | None = None,
    views: ViewSet | None = None,
) -> dict[int, np.ndarray]:
    """Dispatch ``entry`` once with group-2 buffers made from numpy arrays.

    ``outputs`` are read-write storage buffers holding the arrays' bytes at the start (so a test
    can pre-fill a sentinel); they are read back with the same dtype and shape. ``scene`` binds
    its group 0 (frame uniforms, lights, instances, materials, geometry, split-sum LUT) and
    ``views`` group 1 (view 0; a default one when omitted).
    """
    inputs, uniforms, constants = dict(inputs or {}), dict(uniforms or {}), dict(constants or {})
    device = shared.device
    bindings = (tuple(sorted(inputs)), tuple(sorted(outputs)), tuple(sorted(uniforms)))
    pipeline, io_layout = _pipeline(
        shared, tuple(sources), entry, constants, bindings, scene is not None
    )
    buffers: dict[int, Any] = {}
    for b, arr in inputs.items():
        buffers[b] = create_buffer(device, f"harness in {b}", BufferUsage.STORAGE, data=arr)
    for b, arr in uniforms.items():
        buffers[b] = create_buffer(device, f"harness uniform {b}", BufferUsage.UNIFORM, data=arr)
    for b, arr in outputs.items():
        usage = BufferUsage.STORAGE | BufferUsage.COPY_SRC
        buffers[b] = create_buffer(device, f"harness out {b}", usage, data=arr)
    bind = device.create_bind_group(
        layout=io_layout,
        entries=[{"binding": b, "resource": {"buffer": buf}} for b, buf in buffers.items()],
    )
    encoder = device.create_command_encoder(label=f"harness {entry}")
    cp = encoder.begin_compute_pass()
    cp.set_pipeline(pipeline)
    if scene is not None:
        scene.write_frame(exposure=1.0)  # binds what the scene holds now
        cp.set_bind_group(SCENE_GROUP, scene.bind_group)
        views = views or default_views(shared)
        cp.set_bind_group(VIEW_GROUP, views.bind_group, [views.offset(0)])
    else:
        cp.set_bind_group(SCENE_GROUP, shared.empty_bind_group)
        cp.set_bind_group(VIEW_GROUP, shared.empty_bind_group)
    cp.set_bind_group(IO_GROUP, bind)
    cp.dispatch_workgroups(*workgroups)
    cp.end()
    device.queue.submit([encoder.finish()])
    result = {}
    for b, arr in outputs.items():
        raw = read_buffer(device, buffers[b], np.uint8)[: arr.nbytes]
        result[b] = raw.view(arr.dtype).reshape(arr.shape)
    for buf in buffers.values():
        buf.destroy()
    return result


def map_rows(
    shared: SharedResources,
    library: Sequence[Source],
    under_test: Source,
    args: np.ndarray,
    *,
    constants: Mapping[str, float | int | bool] | None = None,
    inputs: Mapping[int, np.ndarray] | None = None,
    scene: GpuScene | None = None,
    views: ViewSet | None = None,
) -> np.ndarray:
    """``under_test`` applied to every row of ``args`` ((N, k) with k <= 16, float32; pass u32
    arguments as their float32 bit patterns and ``bitcast`` them back). Returns (N, 16) float32.

    ``inputs`` adds read-only storage buffers at group 2 bindings >= 2 (e.g. an ``array<Light>``).
    """
    args = np.asarray(args)
    if args.ndim == 1:
        args = args[:, None]
    n, k = args.shape
    if k > ARGS_WIDTH:
        raise ValueError(f"at most {ARGS_WIDTH} argument floats per row, got {k}")
    if n == 0:
        return np.zeros((0, RESULT_WIDTH), np.float32)
    if args.dtype != np.float32:
        args = args.astype(np.float32)
    grid = np.zeros((n, ARGS_WIDTH), np.float32)
    grid[:, :k] = args
    extra = dict(inputs or {})
    if {0, 1} & set(extra):
        raise ValueError("bindings 0 and 1 of group 2 are the harness's own")
    groups = -(-n // WORKGROUP_SIZE)
    workgroups = (min(groups, 65535), -(-groups // 65535), 1)
    out = compute_with_buffers(
        shared,
        [*library, under_test, MAP_KERNEL],
        entry="harness_main",
        inputs={0: grid, **extra},
        outputs={1: np.full((n, RESULT_WIDTH), np.nan, np.float32)},
        workgroups=workgroups,
        constants=constants,
        scene=scene,
        views=views,
    )
    return out[1]


def default_views(shared: SharedResources, view: View | None = None) -> ViewSet:
    """A view set holding ``view`` (default: a 1x1 perspective camera at the origin)."""
    views = ViewSet(shared.device, shared.view_layout, label="harness view")
    if view is None:
        view = View.from_camera(CameraView(Camera(), np.eye(4)), (1, 1))
    views.write([view])
    return views


def run_graph(
    shared: SharedResources,
    graph: RenderGraph,
    scene: GpuScene | None,
    camera: CameraView | None,
    size: tuple[int, int],
    camera_frame: CameraFrame | None = None,
) -> CompiledGraph:
    """Compile and execute ``graph`` once for ``camera`` at ``size`` (the renderer's steps,
    without its lights and environment policy); returns the compiled graph."""
    w, h = size
    sizes = Sizes(w, h)
    views = None
    if camera is not None:
        views = default_views(shared, View.from_camera(camera, size))
    if scene is not None:
        scene.write_frame(exposure=1.0)
    compiled = graph.compile(shared.device, sizes, shared)
    encoder = shared.device.create_command_encoder()
    ctx = FrameContext(shared.device, encoder, shared, sizes, scene, views)
    if camera_frame is not None:
        ctx.camera = camera_frame
    graph.execute(ctx, compiled)
    shared.device.queue.submit([encoder.finish()])
    return compiled


def as_f32_bits(values: np.ndarray) -> np.ndarray:
    """u32 values as float32 bit patterns, for ``bitcast<u32>`` in an adapter."""
    return np.ascontiguousarray(values, dtype=np.uint32).view(np.float32)


# --- Image comparison -------------------------------------------------------------------------


def relative_error(actual: np.ndarray, expected: np.ndarray, floor: float) -> np.ndarray:
    """Per-pixel max over channels of |a - b| / max(|b|, floor): relative where the expected
    radiance is above ``floor``, absolute against ``floor`` where it is darker."""
    a = np.asarray(actual, np.float64)
    b = np.asarray(expected, np.float64)
    err = np.abs(a - b) / np.maximum(np.abs(b), floor)
    return err.max(axis=-1) if err.ndim == 3 else err


def assert_images_close(
    actual: np.ndarray,
    expected: np.ndarray,
    mask: np.ndarray,
    *,
    rtol: float,
    floor: float,
    artifacts: Path,
    name: str,
) -> None:
    """Linear HDR images (H, W, 3) agree within ``rtol`` (see relative_error) on ``mask``. On
    failure writes ``name``-actual/-expected (clipped to [0, 1] as 8-bit) and -diff
    (|a - b| / max |a - b|, white = largest difference, pixels outside the mask blue)."""
    err = relative_error(actual, expected, floor)
    bad = mask & ~(err <= rtol)
    if not bad.any():
        return
    from froxel.io import write_png

    scale = max(float(np.abs(expected[mask]).max()), 1e-30)
    diff = np.abs(np.asarray(actual, np.float64) - expected).max(axis=-1)
    diff_img = np.zeros((*diff.shape, 3))
    peak = max(float(diff[mask].max()), 1e-30)
    diff_img[...] = (np.where(mask, diff, 0.0) / peak)[..., None]
    diff_img[~mask] = (0.0, 0.0, 0.3)
    for suffix, img in (("actual", actual / scale), ("expected", expected / scale)):
        write_png(artifacts / f"{name}-{suffix}.png", np.clip(img * 255 + 0.5, 0, 255))
    write_png(artifacts / f"{name}-diff.png", np.clip(diff_img * 255 + 0.5, 0, 255))
    worst = np.unravel_index(np.argmax(np.where(mask, err, -1)), err.shape)
    x, y = int(worst[1]), int(worst[0])
    raise AssertionError(
        f"{name}: {int(bad.sum())} of {int(mask.sum())} pixels differ by more than {rtol:g} "
        f"(worst {float(err[worst]):.3g} at pixel x={x} y={y}: actual "
        f"{np.asarray(actual)[worst]}, expected {np.asarray(expected)[worst]}); "
        f"diff images in {artifacts}"
    )


def eroded(mask: np.ndarray, pixels: int = 1) -> np.ndarray:
    """``mask`` without the pixels within ``pixels`` (8-neighbourhood) of its outside."""
    out = mask.copy()
    for _ in range(pixels):
        m = out.copy()
        padded = np.pad(m, 1, constant_values=False)
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                out &= padded[1 + dy : 1 + dy + m.shape[0], 1 + dx : 1 + dx + m.shape[1]]
    return out


# --- Scenes for render tests ------------------------------------------------------------------


def add_mesh(scene: Scene, prim: Primitive, material: Material, matrix: np.ndarray) -> int:
    """Add ``prim`` with its own material as a root node; returns the node index."""
    scene.materials.append(material)
    prim.material = len(scene.materials) - 1
    scene.meshes.append(Mesh([prim]))
    return scene.add_node(Node(matrix=np.asarray(matrix, float), mesh=len(scene.meshes) - 1))


def add_light(scene: Scene, light: Light, matrix: np.ndarray) -> int:
    scene.lights.append(light)
    return scene.add_node(Node(matrix=np.asarray(matrix, float), light=len(scene.lights) - 1))


def light_matrix(position: Sequence[float], direction: Sequence[float]) -> np.ndarray:
    """Node matrix of a light at ``position`` shining along ``direction`` (its -Z)."""
    p = np.asarray(position, float)
    return look_at(p, p + np.asarray(direction, float))


def orthographic_view(
    eye: Sequence[float], target: Sequence[float], half_height: float, up: Sequence[float]
) -> CameraView:
    """An orthographic camera (constant view vector) at ``eye`` looking at ``target``."""
    camera = Camera(type="orthographic", xmag=half_height, ymag=half_height, znear=0.01, zfar=100.0)
    return CameraView(camera, look_at(np.asarray(eye, float), np.asarray(target, float), up))
