"""The physically based sky of Hillaire 2020 (compute), as passes of the environment's
precomputation graph (render/ibl/precompute.py; see shaders/sky*.wgsl and docs/camera.md):

1. ``SkyTransmittancePass``: the transmittance LUT (altitude x view zenith);
2. ``SkyMultipleScatteringPass``: the multiple-scattering LUT (altitude x sun zenith);
3. ``SkyViewPass``: the sky-view LUT, the radiance the observer sees in every direction;
4. ``SkyAerialPass``: the aerial-perspective LUT (direction x distance), which frames apply to
   distant surfaces (passes/aerial_perspective.py);
5. ``SkyPass``: mip 0 of the source cube from the sky-view LUT (then filtered like any map).

The LUTs are imported textures written through in-out slots, like the cubes.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from froxel.gpu.layouts import ATMOSPHERE
from froxel.render.compute import ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.passes.equirect_to_cube import (
    CUBE_LIBRARY,
    CubePassOptions,
    cube_face_slots,
    dispatch_faces,
)
from froxel.scene import environment as env

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

LUT_FORMAT = "rgba16float"
TRANSMITTANCE_SIZE = (256, 64)
MULTIPLE_SCATTERING_SIZE = (32, 32)
SKY_VIEW_SIZE = (192, 108)
AERIAL_SIZE = (32, 32)
AERIAL_SLICES = 32
AERIAL_MAX_KM = 32.0
_LIBRARY = [*CUBE_LIBRARY, "sky.wgsl", "sky_directions.wgsl"]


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
    out["multiple_scattering"] = sky.multiple_scattering
    out["aerial_max_km"] = AERIAL_MAX_KM
    return out


ATMOSPHERE_SLOT = Slot(
    "atmosphere", SlotKind.UNIFORM, "AtmosphereParams of the sky", wgsl_type="AtmosphereParams"
)
SAMPLER_SLOT = Slot("sky_sampler", SlotKind.SAMPLER, "bilinear, clamped")


def lut_slot(name: str, description: str, *, layers: int = 1) -> Slot:
    """A LUT's row: read (sampled) by the passes after the one that writes it."""
    return Slot(
        name,
        SlotKind.SAMPLED,
        description,
        format=LUT_FORMAT,
        var=f"{name}_lut",
        layers=layers,
        dimension="2d-array" if layers > 1 else "2d",
    )


def lut_output(name: str, description: str, *, layers: int = 1) -> tuple[Slot, Slot]:
    """The in-out rows of the pass that writes an imported LUT."""
    row = Slot(
        name,
        SlotKind.STORAGE,
        description,
        format=LUT_FORMAT,
        var=f"{name}_out",
        layers=layers,
        dimension="2d-array" if layers > 1 else "2d",
    )
    return row, dataclasses.replace(row, inout=True)


@dataclass(frozen=True)
class SkyStepOptions(PassOptions):
    steps: int = 32  # samples along each ray

    def __post_init__(self) -> None:
        if self.steps < 1:
            raise ValueError("sky step counts must be positive")


class _SkyLutPass(Pass):
    uses_scene = False
    uses_view = False
    Options = SkyStepOptions
    options: SkyStepOptions
    source = ""
    entry = ""
    output = ""
    steps_override = "STEPS"  # the shader's override the step count sets

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, self.entry, [*_LIBRARY, self.source], self.entry,
            {self.steps_override: self.options.steps},
        )  # fmt: skip

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        tex = res.texture(self.output)
        self.kernel.run(ctx, res, (tex.width + 7) // 8, (tex.height + 7) // 8)


class SkyTransmittancePass(_SkyLutPass):
    source, entry, output = "sky_transmittance.wgsl", "cs_sky_transmittance", "transmittance"

    def __init__(self, options: SkyStepOptions | dict | None = None) -> None:
        super().__init__(options)
        lut_in, lut_out = lut_output("transmittance", "transmittance to the top")
        self.inputs = (ATMOSPHERE_SLOT, lut_in)
        self.outputs = (lut_out,)


class SkyMultipleScatteringPass(_SkyLutPass):
    source, entry = "sky_multiple_scattering.wgsl", "cs_sky_multiple_scattering"
    output = "multiple_scattering"

    def __init__(self, options: SkyStepOptions | dict | None = None) -> None:
        super().__init__(options)
        lut_in, lut_out = lut_output("multiple_scattering", "Psi_ms per unit sun illuminance")
        self.inputs = (
            ATMOSPHERE_SLOT,
            lut_slot("transmittance", "the transmittance LUT"),
            SAMPLER_SLOT,
            lut_in,
        )
        self.outputs = (lut_out,)

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        tex = res.texture("multiple_scattering")
        self.kernel.run(ctx, res, tex.width, tex.height)  # a workgroup of 256 per texel


class SkyViewPass(_SkyLutPass):
    source, entry, output = "sky_view.wgsl", "cs_sky_view", "sky_view"

    def __init__(self, options: SkyStepOptions | dict | None = None) -> None:
        super().__init__(options)
        lut_in, lut_out = lut_output("sky_view", "sky radiance per direction")
        self.inputs = (
            ATMOSPHERE_SLOT,
            lut_slot("transmittance", "the transmittance LUT"),
            lut_slot("multiple_scattering", "the multiple-scattering LUT"),
            SAMPLER_SLOT,
            lut_in,
        )
        self.outputs = (lut_out,)


class SkyAerialPass(_SkyLutPass):
    source, entry, output = "sky_aerial.wgsl", "cs_sky_aerial", "aerial"
    steps_override = "SUBSTEPS"  # per slice

    def __init__(self, options: SkyStepOptions | dict | None = None) -> None:
        super().__init__(options)
        lut_in, lut_out = lut_output("aerial", "in-scattering and transmittance by distance",
                                     layers=AERIAL_SLICES)  # fmt: skip
        self.inputs = (
            ATMOSPHERE_SLOT,
            lut_slot("transmittance", "the transmittance LUT"),
            lut_slot("multiple_scattering", "the multiple-scattering LUT"),
            SAMPLER_SLOT,
            lut_in,
        )
        self.outputs = (lut_out,)


class SkyPass(Pass):
    """Mip 0 of the source cube: the sky-view LUT along each texel's direction."""

    uses_scene = False
    uses_view = False

    Options = CubePassOptions
    options: CubePassOptions

    def __init__(self, options: CubePassOptions | dict | None = None) -> None:
        super().__init__(options)
        cube_in, cube_out = cube_face_slots(
            "cube", "mip 0 of the source cube (sky radiance)", self.options.cube_format
        )
        self.inputs = (
            ATMOSPHERE_SLOT,
            lut_slot("sky_view", "the sky-view LUT"),
            SAMPLER_SLOT,
            cube_in,
        )
        self.outputs = (cube_out,)

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, "sky cube", [*_LIBRARY, "sky_cube.wgsl"], "cs_sky"
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        dispatch_faces(self.kernel, ctx, res, res.texture("cube").width)
