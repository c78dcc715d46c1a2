"""A physically based sky rendered into mip 0 of a cube map (compute): see shaders/sky.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from froxel.gpu.layouts import ATMOSPHERE
from froxel.gpu.pipelines import create_compute_pipeline
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.equirect_to_cube import CUBE_FORMAT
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
    inputs = (Slot("atmosphere", SlotKind.UNIFORM, "AtmosphereParams of the sky", binding=0),)
    outputs = (
        Slot(
            "cube",
            SlotKind.STORAGE,
            "mip 0 of the source cube (sky radiance), 2d-array view of its faces",
            format=CUBE_FORMAT,
            binding=1,
            layers=6,
        ),
    )
    Options = SkyOptions
    options: SkyOptions

    def setup(self, shared: SharedResources) -> None:
        module = shared.shaders.module(
            ["generated/layouts.wgsl", "common.wgsl", "cubemap.wgsl", "sky.wgsl"], "sky.wgsl"
        )
        self.pipeline = create_compute_pipeline(
            shared.device,
            "sky",
            layout="auto",
            compute={
                "module": module,
                "entry_point": "cs_sky",
                "constants": {
                    "VIEW_STEPS": self.options.view_steps,
                    "LIGHT_STEPS": self.options.light_steps,
                },
            },
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        size = res.texture("cube").width
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.io_bind_group(ctx, res, self.pipeline.get_bind_group_layout(0)))
        cp.dispatch_workgroups((size + 7) // 8, (size + 7) // 8, 6)
        cp.end()
