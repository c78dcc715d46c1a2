"""Scene specs of the command line and the viewer: ``builtin:NAME`` or a glTF file."""

from __future__ import annotations

from collections.abc import Sequence

from froxel.scene import load_builtin
from froxel.scene.builtin import animate_lights, scatter_lights
from froxel.scene.gltf import load_gltf
from froxel.scene.types import Scene


def load_scene(spec: str, lights: int | None = None, allow_paths: Sequence[str] = ()) -> Scene:
    """``builtin:NAME`` (``lights``: its light count, for builtin:lights) or a .gltf/.glb file
    (``lights``: that many moving lights scattered over it)."""
    if spec.startswith("builtin:"):
        return load_builtin(spec.split(":", 1)[1], lights=lights)
    scene = load_gltf(spec, allow_paths=allow_paths)
    if lights:
        animate_lights(scene, scatter_lights(scene, lights))
    return scene
