"""Scene specs of the command line and the viewer: ``builtin:NAME`` or a glTF file."""

from __future__ import annotations

import math
from collections.abc import Sequence

from froxel.scene import load_builtin
from froxel.scene.builtin import animate_lights, scatter_lights
from froxel.scene.gltf import load_gltf
from froxel.scene.types import LightType, Scene


def load_scene(
    spec: str,
    lights: int | None = None,
    allow_paths: Sequence[str] = (),
    objects: int | None = None,
) -> Scene:
    """``builtin:NAME`` (``lights``: its light count, for builtin:lights and builtin:city;
    ``objects``: builtin:city's size) or a .gltf/.glb file (``lights``: that many moving lights
    scattered over it)."""
    if spec.startswith("builtin:"):
        return load_builtin(spec.split(":", 1)[1], lights=lights, objects=objects)
    if objects is not None:
        raise ValueError("--objects sets the size of builtin:city, not of a glTF file")
    scene = load_gltf(spec, allow_paths=allow_paths)
    if lights:
        animate_lights(scene, scatter_lights(scene, lights))
    return scene


def pose_scene(
    scene: Scene, time: float | None, animation: int | None, variant: str | None
) -> None:
    """--variant, --time and --animation applied to a loaded scene (ValueError: exit 2)."""
    if variant is not None:
        scene.select_variant(variant)
    if time is not None or animation is not None:
        if not scene.animations:
            raise ValueError(f"{scene.name or 'the scene'} has no animations (--time, --animation)")
        scene.set_time(time or 0.0, animation or 0)


def size_lights(scene: Scene, radius: float | None, angle: float | None) -> None:
    """--light-radius (metres, point and spot lights) and --light-angle (degrees, directional
    lights' angular radius): the source sizes of soft shadows (ValueError: exit 2)."""
    if radius is not None and not (math.isfinite(radius) and radius >= 0.0):
        raise ValueError(f"--light-radius must be a distance >= 0, not {radius}")
    if angle is not None and not (math.isfinite(angle) and 0.0 <= angle <= 20.0):
        raise ValueError(f"--light-angle must be in 0..20 degrees, not {angle}")
    for light in scene.lights:
        if light.type == LightType.DIRECTIONAL:
            if angle is not None:
                light.source_radius = math.radians(angle)
        elif radius is not None:
            light.source_radius = radius
