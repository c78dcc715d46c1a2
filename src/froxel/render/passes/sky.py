"""A physically based sky rendered into mip 0 of a cube map (compute): see shaders/sky.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from froxel.gpu.layouts import ATMOSPHERE
from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.equirect_to_cube import CUBE_LIBRARY, cube_face_slots, dispatch_faces
from froxel.scene import environment as env

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources


@dataclass(frozen=True)
class SkyOptions(PassOptions):
    view_steps: int = 32  # samples along each view ray
    light_steps: int = 16  # samples along each ray towards the sun

    def __post_init__(self) -> None:
        if self.view_steps < 1 or self.light_steps < 1:
            raise ValueError("sky step counts must be positive")


def pack_atmosphere(sky: env.Sky) -> np.ndarray:
    """The sky's atmosphere as the GPU ``AtmosphereParams``."""
    out = ATMOSPHERE.zeros()
    aerosol = sky.aerosol_density
    out["sun_direction"] = sky.sun_direction
    out["sun_illuminance"] = sky.sun_illuminance
    out["rayleigh_scattering"] = env.RAYLEIGH_SCATTERING
    out["rayleigh_scale_height"] = env.RAYLEIGH_SCALE_HEIGHT_KM
    out["mie_scattering"] = (env.MIE_SCATTERING * aerosol,) * 3
    out["mie_scale_height"] = env.MIE_SCALE_HEIGHT_KM
    out["mie_absorption"] = (env.MIE_ABSORPTION * aerosol,) * 3
    out["mie_g"] = env.MIE_ASYMMETRY
    out["ozone_absorption"] = env.OZONE_ABSORPTION
    out["ozone_center"] = env.OZONE_CENTER_KM
    out["ground_albedo"] = (sky.ground_albedo,) * 3
    out["ozone_half_width"] = env.OZONE_HALF_WIDTH_KM
    out["ground_radius"] = env.EARTH_RADIUS_KM
    out["top_radius"] = env.ATMOSPHERE_TOP_KM
    out["observer_altitude"] = sky.observer_altitude_km
    return out


class SkyPass(Pass):
    uses_scene = False
    uses_view = False
    Options = SkyOptions
    options: SkyOptions

    def __init__(self, options: SkyOptions | dict | None = None) -> None:
        super().__init__(options)
        cube_in, cube_out = cube_face_slots("cube", "mip 0 of the source cube (sky radiance)")
        self.inputs = (
            Slot(
                "atmosphere",
                SlotKind.UNIFORM,
                "AtmosphereParams of the sky",
                wgsl_type="AtmosphereParams",
            ),
            cube_in,
        )
        self.outputs = (cube_out,)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "sky",
            [*CUBE_LIBRARY, "sky.wgsl"],
            "cs_sky",
            {"VIEW_STEPS": self.options.view_steps, "LIGHT_STEPS": self.options.light_steps},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        dispatch_faces(self.kernel, ctx, res, res.texture("cube").width)
