"""An environment's precomputed maps on the GPU, and the per-frame environment uniforms."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from froxel.gpu.layouts import CONSTANTS, ENVIRONMENT, write_matrix
from froxel.gpu.resources import TextureUsage, create_texture, read_texture
from froxel.render.passes.equirect_to_cube import CUBE_FORMATS
from froxel.render.passes.sky import AERIAL_MAX_KM, LUT_FORMAT
from froxel.scene.environment import SUN_ANGULAR_RADIUS, Background, Environment, rotation_y

KM_PER_UNIT = 1e-3  # scene units are glTF metres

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
    # A sky's aerial-perspective LUT (passes/sky.py), a 2D array; None for other maps.
    aerial: Any = field(default=None)

    def __post_init__(self) -> None:
        self.irradiance_view = self.irradiance.create_view(dimension="cube")
        self.prefiltered_view = self.prefiltered.create_view(dimension="cube")
        self.aerial_view = (
            None if self.aerial is None else self.aerial.create_view(dimension="2d-array")
        )

    @property
    def cube_format(self) -> str:
        return str(self.prefiltered.format)

    @property
    def levels(self) -> int:
        return int(self.prefiltered.mip_level_count)

    @classmethod
    def black(cls, device: Any) -> GpuEnvironment:
        """No environment: 1x1 cubes of zero radiance."""
        usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST
        return cls(
            create_texture(device, "no irradiance", (1, 1), CUBE_FORMATS[-1], usage, layers=6),
            create_texture(device, "no environment", (1, 1), CUBE_FORMATS[-1], usage, layers=6),
            key="none",
            aerial=create_texture(device, "no aerial perspective", (1, 1), LUT_FORMAT, usage),
        )

    def read(self, device: Any) -> dict[str, np.ndarray]:
        """Every map as float32 (6, size, size, 4) arrays: irradiance, prefiltered_<mip>."""
        out = {"irradiance": read_cube(device, self.irradiance)}
        for level in range(self.levels):
            out[f"prefiltered_{level}"] = read_cube(device, self.prefiltered, level)
        if self.aerial is not None:
            layers = range(self.aerial.depth_or_array_layers)
            out["aerial"] = np.stack([read_texture(device, self.aerial, layer=k) for k in layers])
        return out


def read_cube(device: Any, texture: Any, level: int = 0) -> np.ndarray:
    """One mip of a cube texture as float32 (6, size, size, 4), faces in WebGPU order."""
    faces = [read_texture(device, texture, mip_level=level, layer=f) for f in range(6)]
    return np.stack(faces).astype(np.float32)


CUBE_DTYPES = {"rgba32float": np.float32, "rgba16float": np.float16}


def write_layers(device: Any, texture: Any, level: int, data: np.ndarray) -> None:
    """One mip of a layered texture (cube faces, LUT slices) from (layers, h, w, 4) values."""
    layers, h, w = data.shape[:3]
    dtype = np.dtype(CUBE_DTYPES[str(texture.format)])
    device.queue.write_texture(
        {"texture": texture, "mip_level": level, "origin": (0, 0, 0)},
        np.ascontiguousarray(data, dtype=dtype),
        {"offset": 0, "bytes_per_row": w * 4 * dtype.itemsize, "rows_per_image": h},
        (w, h, layers),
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
    u["km_per_unit"] = KM_PER_UNIT
    u["aerial_max_km"] = AERIAL_MAX_KM
    sun = environment.sky_model
    if sun is not None:
        u["sun_cos_radius"] = math.cos(SUN_ANGULAR_RADIUS)
        u["sun_sin_radius"] = math.sin(SUN_ANGULAR_RADIUS)
        u["sun_direction"] = rotation_y(rotation) @ sun.sun_direction
        u["sun_radiance"] = sun.sun_disk_radiance() * intensity
        u["aerial_perspective"] = int(maps.aerial_view is not None)
    return u
