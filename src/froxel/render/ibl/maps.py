"""An environment's precomputed maps on the GPU, and the per-frame environment uniforms."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from froxel.gpu.layouts import CONSTANTS, ENVIRONMENT, write_matrix
from froxel.gpu.resources import TextureUsage, create_texture, read_texture
from froxel.render.passes.equirect_to_cube import CUBE_FORMAT
from froxel.scene.environment import SUN_ANGULAR_RADIUS, Background, Environment, rotation_y

_BACKGROUND_MODE = {
    "env": CONSTANTS["BACKGROUND_ENVIRONMENT"],
    "color": CONSTANTS["BACKGROUND_COLOR"],
    "transparent": CONSTANTS["BACKGROUND_TRANSPARENT"],
}


@dataclass
class GpuEnvironment:
    """The precomputed maps of one environment on the GPU."""

    irradiance: Any  # cube texture, E(n) in lux
    prefiltered: Any  # cube texture with the roughness mip chain; mip 0 = source radiance
    key: str
    source_mean: np.ndarray | None = None  # mean radiance of an equirect source (cache check)

    def __post_init__(self) -> None:
        self.irradiance_view = self.irradiance.create_view(dimension="cube")
        self.prefiltered_view = self.prefiltered.create_view(dimension="cube")

    @property
    def levels(self) -> int:
        return int(self.prefiltered.mip_level_count)

    @classmethod
    def black(cls, device: Any) -> GpuEnvironment:
        """No environment: 1x1 cubes of zero radiance."""
        usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST
        return cls(
            create_texture(device, "no irradiance", (1, 1), CUBE_FORMAT, usage, layers=6),
            create_texture(device, "no environment", (1, 1), CUBE_FORMAT, usage, layers=6),
            key="none",
        )

    def read(self, device: Any) -> dict[str, np.ndarray]:
        """Every map as float32 (6, size, size, 4) arrays: irradiance, prefiltered_<mip>."""
        out = {"irradiance": read_cube(device, self.irradiance)}
        for level in range(self.levels):
            out[f"prefiltered_{level}"] = read_cube(device, self.prefiltered, level)
        return out


def read_cube(device: Any, texture: Any, level: int = 0) -> np.ndarray:
    """One mip of a cube texture as float32 (6, size, size, 4), faces in WebGPU order."""
    faces = [read_texture(device, texture, mip_level=level, layer=f) for f in range(6)]
    return np.stack(faces).astype(np.float32)


def write_cube(device: Any, texture: Any, level: int, data: np.ndarray) -> None:
    size = data.shape[1]
    device.queue.write_texture(
        {"texture": texture, "mip_level": level, "origin": (0, 0, 0)},
        np.ascontiguousarray(data, dtype=np.float16),
        {"offset": 0, "bytes_per_row": size * 8, "rows_per_image": size},
        (size, size, 6),
    )


def environment_uniforms(
    environment: Environment,
    maps: GpuEnvironment,
    *,
    intensity: float,
    rotation: float,
    background: Background,
) -> np.ndarray:
    """The ``EnvironmentUniforms`` of a frame: the map's rotation about +Y (degrees), its
    intensity, the background, and the sky's sun disk."""
    u = ENVIRONMENT.zeros()
    to_env = np.eye(4)
    to_env[:3, :3] = rotation_y(-rotation)
    u["rotation"] = write_matrix(to_env)
    u["intensity"] = intensity
    u["max_lod"] = maps.levels - 1
    u["enabled"] = int(environment.lights_scene)
    u["background"] = _BACKGROUND_MODE[background.mode]
    u["background_color"] = background.color
    u["sun_cos_radius"] = 2.0  # no disk
    sun = environment.sky_model
    if sun is not None:
        u["sun_cos_radius"] = math.cos(SUN_ANGULAR_RADIUS)
        u["sun_direction"] = rotation_y(rotation) @ sun.sun_direction
        u["sun_radiance"] = sun.sun_disk_radiance() * intensity
    return u
