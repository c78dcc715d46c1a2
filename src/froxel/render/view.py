"""Views: a camera (or any view and projection matrix) and its viewport, with no scene data.

A frame renders any number of views (the main camera, shadow cascades, cube faces, probes).
Their uniforms live in one read-only storage buffer, a record every 256 bytes, bound at group 1
with a dynamic offset: a pass chooses its view by index (``ctx.bind_view(encoder_pass, index)``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from froxel.gpu.bindings import VIEW_GROUP, Binding, create_layout, wgsl_declarations
from froxel.gpu.layouts import VIEW, write_matrix
from froxel.gpu.resources import BufferUsage, create_buffer
from froxel.scene.camera import orthonormalize, projection
from froxel.scene.types import CameraView

# WebGPU's minUniformBufferOffsetAlignment is at most 256 bytes.
_ALIGN = 256
VIEW_STRIDE = (VIEW.size + _ALIGN - 1) // _ALIGN * _ALIGN

# Read-only storage, not uniform (render/graph.py SlotKind.UNIFORM: lavapipe leaks shaders that
# branch on uniform values).
VIEW_TABLE = (Binding("view", "storage", VIEW.name, dynamic_offset=True),)


def view_bindings_source() -> tuple[str, str]:
    """The WGSL declaration of group 1 (the view)."""
    return "<view bindings>", wgsl_declarations(VIEW_GROUP, VIEW_TABLE, "the view")


@dataclass(frozen=True, eq=False)
class View:
    """A view matrix pair and a viewport. ``world`` maps view space to world space (the
    camera's pose, orthonormal); ``proj`` maps view space to reversed-Z clip space."""

    world: np.ndarray
    proj: np.ndarray
    width: int
    height: int
    near: float
    far: float | None = None
    orthographic: bool = False
    jitter: tuple[float, float] = (0.0, 0.0)  # sub-pixel offset of the projection, in pixels
    camera: CameraView | None = field(default=None, compare=False)

    @classmethod
    def from_camera(cls, camera: CameraView, size: tuple[int, int]) -> View:
        w, h = size
        return cls(
            world=orthonormalize(camera.world),
            proj=projection(camera.camera, w / h),
            width=w,
            height=h,
            near=camera.camera.znear,
            far=camera.camera.zfar,
            orthographic=camera.camera.type == "orthographic",
            camera=camera,
        )

    # Cached: a frame plans hundreds of shadow views and reads each of these several times.
    @cached_property
    def view_matrix(self) -> np.ndarray:
        return np.linalg.inv(self.world)

    @cached_property
    def view_proj(self) -> np.ndarray:
        return self.jittered_proj @ self.view_matrix

    @property
    def jittered_proj(self) -> np.ndarray:
        """``proj`` shifted by ``jitter`` pixels (x right, y down): clip.xy += offset * clip.w
        moves every NDC point by the same offset, in perspective and orthographic views."""
        if self.jitter == (0.0, 0.0):
            return self.proj
        shift = np.eye(4)
        shift[0, 3] = 2.0 * self.jitter[0] / self.width
        shift[1, 3] = -2.0 * self.jitter[1] / self.height
        return shift @ self.proj

    def uniforms(self, previous: View | None = None) -> np.ndarray:
        """The ``ViewUniforms`` record; ``previous`` is this view a frame earlier."""
        if previous is None:
            return self._still_uniforms
        return self._uniforms(previous)

    @cached_property
    def _still_uniforms(self) -> np.ndarray:
        # A view without a previous one always has the same record (shadow views reused by
        # an unchanged frame are not recomputed).
        return self._uniforms(None)

    def _uniforms(self, previous: View | None) -> np.ndarray:
        view = self.view_matrix
        proj = self.jittered_proj
        view_proj = proj @ view
        u = VIEW.zeros()
        u["view"] = write_matrix(view)
        u["proj"] = write_matrix(proj)
        u["view_proj"] = write_matrix(view_proj)
        u["inv_view"] = write_matrix(self.world)
        u["inv_proj"] = write_matrix(np.linalg.inv(proj))
        u["inv_view_proj"] = write_matrix(np.linalg.inv(view_proj))
        before = previous if previous is not None else self
        u["previous_view_proj"] = write_matrix(before.proj @ before.view_matrix)
        u["camera_position"] = self.world[:3, 3]
        u["orthographic"] = int(self.orthographic)
        u["viewport"] = (self.width, self.height, 1.0 / self.width, 1.0 / self.height)
        u["jitter"] = self.jitter
        u["near"] = self.near
        u["far"] = 0.0 if self.far is None else self.far
        return u


class ViewSet:
    """The uniforms of a frame's views in one buffer, and their group-1 bind group."""

    def __init__(self, device: Any, layout: Any, capacity: int = 1, label: str = "views") -> None:
        self.device, self.layout, self.label = device, layout, label
        self.views: list[View] = []
        # The view that is view 0 without its jitter (AOVs are drawn through it); the renderer
        # uploads it after the others when view 0 is jittered.
        self.unjittered = 0
        self._allocate(max(1, capacity))

    def _allocate(self, capacity: int) -> None:
        self.capacity = capacity
        self.buffer = create_buffer(
            self.device,
            self.label,
            BufferUsage.STORAGE | BufferUsage.COPY_DST,
            size=VIEW_STRIDE * capacity,
        )
        self.bind_group = self.device.create_bind_group(
            label=self.label,
            layout=self.layout,
            entries=[
                {"binding": 0, "resource": {"buffer": self.buffer, "offset": 0, "size": VIEW.size}}
            ],
        )

    def write(
        self,
        views: Sequence[View],
        previous: Sequence[View | None] = (),
        *,
        unjittered: int = 0,
    ) -> None:
        """Upload ``views`` (index i at offset i * VIEW_STRIDE); ``unjittered`` is the index of
        view 0 without its jitter."""
        if len(views) > self.capacity:
            self.buffer.destroy()
            self._allocate(1 << (len(views) - 1).bit_length())
        data = bytearray(VIEW_STRIDE * len(views))
        for i, v in enumerate(views):
            before = previous[i] if i < len(previous) else None
            data[i * VIEW_STRIDE : i * VIEW_STRIDE + VIEW.size] = v.uniforms(before).tobytes()
        self.device.queue.write_buffer(self.buffer, 0, bytes(data))
        self.views = list(views)
        self.unjittered = unjittered

    def offset(self, index: int) -> int:
        if not 0 <= index < len(self.views):
            raise IndexError(f"view {index} of a set of {len(self.views)}")
        return index * VIEW_STRIDE


def view_layout(device: Any) -> Any:
    return create_layout(device, "view (group 1)", VIEW_TABLE)
