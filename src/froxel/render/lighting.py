"""Which lights a frame has, and how they are packed for the GPU: the one owner of light policy.

A frame's lights are the scene's KHR_lights_punctual lights, the sky's sun when the environment
is a sky with its sun above the horizon, and the default light (a directional light of pi lux
over the camera's shoulder) when asked for, or, with ``auto``, when nothing else lights the
scene. They are packed in the order the GPU relies on (gpu/layouts.py, LIGHT_DIRECTIONAL):
directional, then point, then spot lights.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np

from froxel.gpu.layouts import CONSTANTS, LIGHT
from froxel.scene.camera import directional_light_matrix
from froxel.scene.environment import SUN_ANGULAR_RADIUS, Environment, rotation_y
from froxel.scene.flat import flatten, parent_worlds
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
    lights, worlds = frame_light_arrays(
        SceneLights().gather(scene),
        camera,
        environment,
        default=default,
        env_rotation=env_rotation,
        env_intensity=env_intensity,
    )
    return list(zip(lights, worlds, strict=True))


def frame_light_arrays(
    scene_lights: tuple[list[Light], np.ndarray],
    camera: CameraView,
    environment: Environment,
    *,
    default: DefaultLight = "auto",
    env_rotation: float = 0.0,
    env_intensity: float = 1.0,
) -> tuple[list[Light], np.ndarray]:
    """:func:`frame_lights` from the scene's lights and world matrices (SceneLights.gather)."""
    lights, worlds = scene_lights
    extra: list[LightInstance] = []
    if default == "on" or (default == "auto" and not lights and not environment.lights_scene):
        extra.append(default_light(camera))
    sun = sun_light(environment, env_rotation, env_intensity)
    if sun is not None:
        extra.append(sun)
    if not extra:
        return lights, worlds
    return [*lights, *(lt for lt, _ in extra)], np.concatenate(
        [worlds.reshape(-1, 4, 4), np.stack([w for _, w in extra])]
    )


class SceneLights:
    """A scene's light nodes, found once per change of its structure (``version``, node count)
    or transforms (``transforms_version``); every :meth:`gather` re-reads only those nodes'
    lights and local matrices, so moving or switching lights needs no version change, and a
    frame costs nothing per mesh node."""

    def __init__(self) -> None:
        self._scene: Scene | None = None
        self._key: tuple[int, int, int] = (-1, -1, -1)
        self._nodes: list[int] = []
        self._parents = np.zeros((0, 4, 4))

    def gather(self, scene: Scene) -> tuple[list[Light], np.ndarray]:
        """The scene's lights and their world matrices (L, 4, 4), in walk order."""
        key = (scene.version, scene.transforms_version, len(scene.nodes))
        if scene is not self._scene or key != self._key:
            flat = flatten(scene)
            self._nodes = flat.nodes[flat.lights].tolist()
            self._parents = parent_worlds(flat, flat.lights)
            self._scene, self._key = scene, key
        nodes = scene.nodes
        which = [nodes[i].light for i in self._nodes]
        keep = [k for k, light in enumerate(which) if light is not None]
        if not keep:
            return [], np.zeros((0, 4, 4))
        local = np.stack([nodes[self._nodes[k]].matrix for k in keep]).astype(np.float64)
        lights = [scene.lights[which[k]] for k in keep]  # type: ignore[index]
        return lights, self._parents[keep] @ local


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
    """Lights in world space as the GPU ``Light`` array, in LIGHT_ORDER."""
    worlds = np.stack([w for _, w in lights]) if lights else np.zeros((0, 4, 4))
    return pack_light_arrays([lt for lt, _ in lights], worlds, cutoff_lux)


def pack_light_arrays(lights: Sequence[Light], worlds: np.ndarray, cutoff_lux: float) -> np.ndarray:
    """:func:`pack_lights` of lights and their world matrices (L, 4, 4), with one pass of
    Python over the lights and numpy for the rest: tens of thousands are packed every frame
    when they move."""
    out = LIGHT.zeros(len(lights))
    if not lights:
        return out
    # kind code, range (0: none), r, g, b, intensity, inner and outer cone angles, source radius
    rows = np.array(
        [
            (LIGHT_KIND[lt.type], lt.range or 0.0, *lt.color, lt.intensity,
             lt.inner_cone_angle, lt.outer_cone_angle, lt.source_radius)
            for lt in lights
        ],
        np.float64,
    )  # fmt: skip
    kind = rows[:, 0].astype(np.uint32)
    order = packed_order(lights)
    rows, worlds = rows[order], np.asarray(worlds, np.float64)[order]
    kind = kind[order]
    direction = -worlds[:, :3, 2]
    norm = np.linalg.norm(direction, axis=1, keepdims=True)
    direction = np.where(norm > 0, direction / np.where(norm > 0, norm, 1.0), [0.0, 0.0, -1.0])
    cos_inner, cos_outer = np.cos(rows[:, 6]), np.cos(rows[:, 7])
    scale = 1.0 / np.maximum(cos_inner - cos_outer, 0.001)
    light_range = np.maximum(rows[:, 1], 0.0)
    out["position"] = worlds[:, :3, 3]
    out["range"] = light_range
    out["direction"] = direction
    out["kind"] = kind
    out["color"] = rows[:, 2:5]
    out["intensity"] = rows[:, 5]
    out["spot_scale"] = scale
    out["spot_offset"] = -cos_outer * scale
    out["source_radius"] = np.maximum(rows[:, 8], 0.0)
    out["influence_radius"] = np.minimum(
        influence_radii(kind, light_range, rows[:, 2:5].max(axis=1) * rows[:, 5], cutoff_lux),
        3.0e38,
    )
    out["shadow"] = CONSTANTS["SHADOW_NONE"]  # render/shadows.py gives maps to some
    return out


def packed_order(lights: Sequence[Light]) -> np.ndarray:
    """The index in ``lights`` of each packed light: stably by kind, in LIGHT_ORDER (whose
    codes ascend in that order)."""
    kinds = np.fromiter((LIGHT_KIND[lt.type] for lt in lights), np.int64, len(lights))
    return np.argsort(kinds, kind="stable")


def influence_radii(
    kind: np.ndarray, light_range: np.ndarray, peak: np.ndarray, cutoff_lux: float
) -> np.ndarray:
    """:func:`light_influence_radius` of many lights: kind codes, ranges (0: none) and peak
    intensities (brightest channel times intensity)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        falloff = np.sqrt(peak / cutoff_lux) if cutoff_lux > 0 else np.full(peak.shape, np.inf)
    falloff = np.where(peak > 0, falloff, 0.0)
    radius = np.where(light_range > 0, light_range, falloff)
    return np.where(kind == LIGHT_KIND[LightType.DIRECTIONAL], np.inf, radius)


def kind_counts(packed: np.ndarray) -> tuple[int, int, int]:
    """(directional, point, spot) counts of a packed light array."""
    kinds = packed["kind"]
    return (
        int(np.sum(kinds == CONSTANTS["LIGHT_DIRECTIONAL"])),
        int(np.sum(kinds == CONSTANTS["LIGHT_POINT"])),
        int(np.sum(kinds == CONSTANTS["LIGHT_SPOT"])),
    )
