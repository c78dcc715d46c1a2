"""The only package that imports wgpu: context, resources, shaders, timers, layouts."""

from froxel.gpu.context import GpuContext, get_context

__all__ = ["GpuContext", "get_context"]
