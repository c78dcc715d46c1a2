"""The sheen albedo LUT of KHR_materials_sheen (compute): see shaders/sheen_lut.wgsl.

The layered material scales the base under a sheen by 1 - max(sheen colour) E, with E the
sheen lobe's directional albedo at (NoV, sheen roughness); this pass tabulates E once, as the
split-sum LUT pass (dfg_lut.py) tabulates the GGX lobe.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.render.passes.lut import TableOptions, TablePass, compute_table

if TYPE_CHECKING:
    from froxel.render.shared import SharedResources

# The shader files of the LUT, in composition order.
SOURCES = ("common.wgsl", "brdf.wgsl", "brdf_ext.wgsl", "sheen_lut.wgsl")


@dataclass(frozen=True)
class SheenLutOptions(TableOptions):
    sample_grid: int = 64  # the quadrature's (cos theta_L, phi) grid is sample_grid^2
    size: int = 32


class SheenLutPass(TablePass):
    """Integrates the Charlie sheen lobe over the hemisphere for every (NoV, roughness) texel."""

    Options = SheenLutOptions
    options: SheenLutOptions
    SOURCES = SOURCES
    ENTRY = "cs_sheen_lut"
    DESCRIPTION = "r: directional albedo of a white sheen"

    def constants(self) -> dict[str, float | int | bool]:
        return {"SAMPLE_GRID": self.options.sample_grid}


def compute_sheen_lut(shared: SharedResources, size: int, sample_grid: int = 64) -> Any:
    """Run the LUT pass once and return its texture (size x size)."""
    return compute_table(
        shared, "sheen_lut", SheenLutPass({"sample_grid": sample_grid, "size": size})
    )
