"""Pipeline and bind-group-layout creation with errors that name the pipeline."""

from __future__ import annotations

from typing import Any

import wgpu

from froxel.errors import ShaderError

ShaderStage = wgpu.ShaderStage
ALL_STAGES = ShaderStage.VERTEX | ShaderStage.FRAGMENT | ShaderStage.COMPUTE


def create_render_pipeline(device: Any, label: str, **descriptor: Any) -> Any:
    try:
        return device.create_render_pipeline(label=label, **descriptor)
    except wgpu.GPUError as exc:
        raise ShaderError(f"could not create render pipeline {label!r}: {exc}") from exc


def create_compute_pipeline(device: Any, label: str, **descriptor: Any) -> Any:
    try:
        return device.create_compute_pipeline(label=label, **descriptor)
    except wgpu.GPUError as exc:
        raise ShaderError(f"could not create compute pipeline {label!r}: {exc}") from exc


def create_bind_group_layout(device: Any, label: str, entries: list[dict[str, Any]]) -> Any:
    try:
        return device.create_bind_group_layout(label=label, entries=entries)
    except wgpu.GPUError as exc:
        raise ShaderError(f"could not create bind group layout {label!r}: {exc}") from exc
