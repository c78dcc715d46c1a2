"""Pure scene data: no GPU. Scenes come from glTF files or built-in generators."""

from froxel.scene.builtin import BUILTIN_SCENES, load_builtin
from froxel.scene.gltf import load_gltf
from froxel.scene.limits import Limits
from froxel.scene.types import (
    AlphaMode,
    Camera,
    CameraView,
    Image,
    Light,
    LightType,
    Material,
    Mesh,
    Node,
    Primitive,
    Sampler,
    Scene,
    Texture,
    TextureRef,
)

__all__ = [
    "BUILTIN_SCENES",
    "AlphaMode",
    "Camera",
    "CameraView",
    "Image",
    "Light",
    "LightType",
    "Limits",
    "Material",
    "Mesh",
    "Node",
    "Primitive",
    "Sampler",
    "Scene",
    "Texture",
    "TextureRef",
    "load_builtin",
    "load_gltf",
]
