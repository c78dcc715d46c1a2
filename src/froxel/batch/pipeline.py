"""Pipelined rendering: frame i+1 is submitted before frame i is read back.

Each frame's outputs are copied into mappable buffers right after its submission (the graph's
targets are reused by the next frame), so the GPU works on the next frames while the CPU waits
for, converts and writes this one. Tiled and clustered techniques also read back their
light-list statistics; a frame whose lists overflowed is drawn again, synchronously, with
longer lists (as ``Renderer.render`` does).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Collection, Iterable, Iterator
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import numpy as np

from froxel.gpu.context import gpu_operation
from froxel.gpu.resources import PendingRead, read_async
from froxel.render.renderer import (
    AOV_SOURCES,
    AOV_TEXTURES,
    DrawnFrame,
    Frame,
    Renderer,
    decode_aovs,
    decode_cull_stats,
)
from froxel.scene.types import CameraView, Scene

T = TypeVar("T")
IN_FLIGHT = 2  # frames submitted ahead of the one being read back
Aovs = bool | Collection[str]  # all surface AOVs, or these names (fewer textures read back)


@dataclass
class DrawCall:
    """What to draw for one item: the scene, its camera and the time; ``previous`` is the
    camera motion (the velocity AOV) is measured from (None: the frame drawn before)."""

    scene: Scene
    camera: CameraView | int | None = None
    time_s: float = 0.0
    previous: CameraView | None = None


Prepare = Callable[[T], AbstractContextManager[DrawCall]]


@dataclass
class _InFlight(Generic[T]):
    item: T
    drawn: DrawnFrame
    reads: dict[str, PendingRead]


def render_pipelined(
    renderer: Renderer,
    items: Iterable[T],
    prepare: Prepare[T],
    *,
    hdr: bool = False,
    aovs: Aovs = False,
    in_flight: int = IN_FLIGHT,
) -> Iterator[tuple[T, Frame]]:
    """Render every item and yield ``(item, frame)`` in order. ``prepare(item)`` is a context
    manager that sets the renderer up for the item (environment, lights, ...) and gives its
    DrawCall; it is entered around each draw."""
    flight: deque[_InFlight[T]] = deque()
    for item in items:
        flight.append(_submit(renderer, item, prepare, hdr=hdr, aovs=aovs))
        if len(flight) > in_flight:
            yield _collect(renderer, flight.popleft(), prepare, hdr=hdr, aovs=aovs)
    while flight:
        yield _collect(renderer, flight.popleft(), prepare, hdr=hdr, aovs=aovs)


def render_views(
    renderer: Renderer,
    scene: Scene,
    cameras: Iterable[CameraView | int | None],
    *,
    hdr: bool = False,
    aovs: Aovs = False,
    time_s: float = 0.0,
) -> Iterator[Frame]:
    """The frames of ``scene`` seen from each camera, pipelined."""

    def prepare(camera: CameraView | int | None) -> AbstractContextManager[DrawCall]:
        return nullcontext(DrawCall(scene, camera, time_s))

    for _, frame in render_pipelined(renderer, cameras, prepare, hdr=hdr, aovs=aovs):
        yield frame


def _texture_names(hdr: bool, aovs: Aovs) -> list[str]:
    if isinstance(aovs, bool):
        textures = list(AOV_TEXTURES) if aovs else []
    else:
        unknown = set(aovs) - AOV_SOURCES.keys()
        if unknown:
            raise ValueError(f"unknown AOV(s) {', '.join(sorted(unknown))}")
        wanted = {"normal", *(AOV_SOURCES[n] for n in aovs)} if aovs else set()
        textures = [t for t in AOV_TEXTURES if t in wanted]
    return ["ldr", *(["radiance"] if hdr else []), *textures]


def _submit(
    renderer: Renderer, item: T, prepare: Prepare[T], *, hdr: bool, aovs: Aovs
) -> _InFlight[T]:
    with prepare(item) as call:
        drawn = renderer.draw(
            call.scene,
            camera=call.camera,
            aovs=bool(aovs),
            time_s=call.time_s,
            sync=False,
            hdr_format=renderer.full_range_hdr_format() if hdr else None,
            previous_camera=call.previous,
        )
    names = _texture_names(hdr, aovs)
    sources: list[Any] = [drawn.texture(n) for n in names]
    if "cull_stats" in drawn.compiled.outputs:
        names.append("cull_stats")
        sources.append(drawn.compiled.output("cull_stats"))
    with gpu_operation(renderer.gpu, "reading frames back"):
        reads = dict(zip(names, read_async(renderer.gpu.device, sources), strict=True))
    return _InFlight(item, drawn, reads)


def _collect(
    renderer: Renderer, flight: _InFlight[T], prepare: Prepare[T], *, hdr: bool, aovs: Aovs
) -> tuple[T, Frame]:
    with gpu_operation(renderer.gpu, "reading frames back"):
        data = {name: read.result() for name, read in flight.reads.items()}
    stats: dict[str, int] = {}
    if "cull_stats" in data:
        stats = decode_cull_stats(data["cull_stats"].view(np.uint32))
        if stats["overflow"] > 0:
            # Lists too short for this frame: grow them and draw it again, waiting for it.
            renderer.light_list_capacity = max(
                renderer.light_list_capacity, 1 << max(0, stats["total"] - 1).bit_length()
            )
            with prepare(flight.item) as call:
                frame = renderer.render(
                    call.scene,
                    camera=call.camera,
                    hdr=hdr,
                    aovs=bool(aovs),
                    time_s=call.time_s,
                    previous_camera=call.previous,
                )
            return flight.item, frame
    drawn = flight.drawn
    frame = Frame(image=data["ldr"], camera=drawn.camera, cull_stats=stats)
    if hdr:
        frame.hdr = data["radiance"][..., :3].astype(np.float32) / drawn.exposure
    if aovs:
        frame.aovs = decode_aovs({n: data[n] for n in AOV_TEXTURES if n in data}, drawn.camera)
    return flight.item, frame
