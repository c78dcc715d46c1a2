"""froxel: a real-time, physically based rendering engine for Python on wgpu."""

from froxel.errors import (
    AssetError,
    AssetWarning,
    FroxelError,
    GpuError,
    ShaderError,
    UnsupportedError,
)
from froxel.notebook import show
from froxel.render.renderer import AutoExposure, Frame, Renderer, exposure_scale
from froxel.scene import Limits, Scene, load_builtin, load_gltf
from froxel.scene.camera import IntrinsicsCamera, camera_from_opencv, camera_metadata
from froxel.scene.types import Camera, CameraView, Light, LightType, Material

__version__ = "0.1.0"

__all__ = [
    "AssetError",
    "AssetWarning",
    "AutoExposure",
    "Camera",
    "CameraView",
    "Frame",
    "FroxelError",
    "GpuError",
    "IntrinsicsCamera",
    "Light",
    "LightType",
    "Limits",
    "Material",
    "Renderer",
    "Scene",
    "ShaderError",
    "UnsupportedError",
    "camera_from_opencv",
    "camera_metadata",
    "exposure_scale",
    "load_builtin",
    "load_gltf",
    "show",
]
