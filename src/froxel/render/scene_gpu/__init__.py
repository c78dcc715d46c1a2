"""The GPU-resident scene: what every pass, raster or compute, can read (bind group 0)."""

from froxel.render.scene_gpu.instances import DrawItem, MaterialState
from froxel.render.scene_gpu.scene import GpuScene

__all__ = ["DrawItem", "GpuScene", "MaterialState"]
