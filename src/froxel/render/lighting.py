"""Which lights a frame has, and how they are packed for the GPU: the one owner of light policy.

A frame's lights are the scene's KHR_lights_punctual lights, the sky's sun when the environment
is a sky with its sun above the horizon, and the default light (a directional light of pi lux
over the camera's shoulder) when asked for, or, with ``auto``, when nothing else lights the
scene. They are packed in the order the GPU relies on (gpu/layouts.py, LIGHT_DIRECTIONAL):
directional, then point, then spot lights.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from froxel.gpu.layouts import CONSTANTS, LIGHT
from froxel.scene.camera import directional_light_matrix
from froxel.scene.environment import SUN_ANGULAR_RADIUS, Environment, rotation_y
from froxel.scene.types import CameraView, Light, LightType, Scene

DefaultLight = Literal["auto", "on", "off"]
LightInstance = tuple[Light, np.ndarray]  # a light and its node's world matrix

# The default light: a directional light of pi lux, so that a white Lambertian surface facing
# it has radiance 1, arriving from above and behind the camera's right shoulder.
DEFAULT_LIGHT_LUX = math.pi
DEFAULT_LIGHT_FROM_CAMERA = np.array([0.4, 0.7, 0.6])  # camera space: right, up, back

# GPU order of the kinds, and their codes.
LIGHT_ORDER = (LightType.DIRECTIONAL, LightType.POINT, LightType.SPOT)
LIGHT_KIND = {
    LightType.DIRECTIONAL: CONSTANTS["LIGHT_DIRECTIONAL"],
    LightType.POINT: CONSTANTS["LIGHT_POINT"],
    LightType.SPOT: CONSTANTS["LIGHT_SPOT"],
}


def default_light(camera: CameraView) -> LightInstance:
    towards = camera.world[:3, :3] @ DEFAULT_LIGHT_FROM_CAMERA
    towards = towards / np.linalg.norm(towards)
    return (
        Light(LightType.DIRECTIONAL, intensity=DEFAULT_LIGHT_LUX, name="default light"),
        directional_light_matrix(towards),
    )


def sun_light_direction(environment: Environment, rotation: float) -> np.ndarray | None:
    """World-space direction towards the sky's sun, when it lights the scene."""
    sky = environment.sky_model
    if environment.kind != "sky" or sky is None or not sky.sun:
        return None
    return rotation_y(rotation) @ sky.sun_direction


def sun_light(environment: Environment, rotation: float, intensity: float) -> LightInstance | None:
    """The sky's sun as a directional light, or None (no sky, no sun, below the horizon); its
    shadows are as soft as the real sun's disk (angular radius 0.27 degrees)."""
    towards = sun_light_direction(environment, rotation)
    sky = environment.sky_model
    if towards is None or sky is None:
        return None
    color, lux = sky.sun_light()
    if max(color) <= 0.0 or lux <= 0.0:
        return None
    light = Light(
        LightType.DIRECTIONAL,
        color,
        lux * intensity,
        name="sky sun",
        source_radius=SUN_ANGULAR_RADIUS,
    )
    return light, directional_light_matrix(towards)


def frame_lights(
    scene: Scene,
    camera: CameraView,
    environment: Environment,
    *,
    default: DefaultLight = "auto",
    env_rotation: float = 0.0,
    env_intensity: float = 1.0,
) -> list[LightInstance]:
    """Every light of a frame (see the module docstring)."""
    lights = scene.light_instances()
    if default == "on" or (default == "auto" and not lights and not environment.lights_scene):
        lights = [*lights, default_light(camera)]
    sun = sun_light(environment, env_rotation, env_intensity)
    return lights if sun is None else [*lights, sun]


def light_influence_radius(light: Light, cutoff_lux: float) -> float:
    """The distance beyond which a point or spot light adds nothing: its glTF range, or where
    its illuminance (brightest channel) falls to ``cutoff_lux`` (docs/shading.md)."""
    if light.type == LightType.DIRECTIONAL:
        return math.inf
    if light.range is not None and light.range > 0:
        return float(light.range)
    peak = light.intensity * max(light.color)
    if cutoff_lux <= 0 or peak <= 0:
        return math.inf if peak > 0 else 0.0
    return math.sqrt(peak / cutoff_lux)


def pack_lights(lights: list[LightInstance], cutoff_lux: float) -> np.ndarray:
    """Lights in world space as the GPU ``Light`` array, in LIGHT_ORDER. Vectorised: tens of
    thousands of lights are packed every frame when they move."""
    ordered = [lights[i] for i in packed_order(lights)]
    out = LIGHT.zeros(len(ordered))
    if not ordered:
        return out
    worlds = np.stack([w for _, w in ordered])
    direction = -worlds[:, :3, 2]
    norm = np.linalg.norm(direction, axis=1, keepdims=True)
    direction = np.where(norm > 0, direction / np.where(norm > 0, norm, 1.0), [0.0, 0.0, -1.0])
    cos_outer = np.cos([lt.outer_cone_angle for lt, _ in ordered])
    cos_inner = np.cos([lt.inner_cone_angle for lt, _ in ordered])
    scale = 1.0 / np.maximum(cos_inner - cos_outer, 0.001)
    out["position"] = worlds[:, :3, 3]
    out["range"] = [lt.range if lt.range and lt.range > 0 else 0.0 for lt, _ in ordered]
    out["direction"] = direction
    out["kind"] = [LIGHT_KIND[lt.type] for lt, _ in ordered]
    out["color"] = [lt.color for lt, _ in ordered]
    out["intensity"] = [lt.intensity for lt, _ in ordered]
    out["spot_scale"] = scale
    out["spot_offset"] = -cos_outer * scale
    out["source_radius"] = [max(lt.source_radius, 0.0) for lt, _ in ordered]
    out["influence_radius"] = np.minimum(
        [light_influence_radius(lt, cutoff_lux) for lt, _ in ordered], 3.0e38
    )
    out["shadow"] = CONSTANTS["SHADOW_NONE"]  # render/shadows.py gives maps to some
    return out


def packed_order(lights: list[LightInstance]) -> list[int]:
    """The index in ``lights`` of each packed light (pack_lights sorts stably by kind)."""
    order = {kind: i for i, kind in enumerate(LIGHT_ORDER)}
    return sorted(range(len(lights)), key=lambda i: order[lights[i][0].type])


def kind_counts(packed: np.ndarray) -> tuple[int, int, int]:
    """(directional, point, spot) counts of a packed light array."""
    kinds = packed["kind"]
    return (
        int(np.sum(kinds == CONSTANTS["LIGHT_DIRECTIONAL"])),
        int(np.sum(kinds == CONSTANTS["LIGHT_POINT"])),
        int(np.sum(kinds == CONSTANTS["LIGHT_SPOT"])),
    )
