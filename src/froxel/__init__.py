"""froxel: a real-time, physically based rendering engine for Python on wgpu."""

from froxel.errors import AssetError, FroxelError, GpuError, ShaderError, UnsupportedError
from froxel.render.renderer import Frame, Renderer, exposure_scale
from froxel.scene import Scene, load_builtin
from froxel.scene.types import Camera, CameraView, Light, LightType, Material

__version__ = "0.1.0"

__all__ = [
    "AssetError",
    "Camera",
    "CameraView",
    "Frame",
    "FroxelError",
    "GpuError",
    "Light",
    "LightType",
    "Material",
    "Renderer",
    "Scene",
    "ShaderError",
    "UnsupportedError",
    "exposure_scale",
    "load_builtin",
]
