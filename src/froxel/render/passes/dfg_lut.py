"""The split-sum BRDF integration LUT (compute): see shaders/dfg_lut.wgsl."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.render.passes.lut import LUT_FORMAT, TableOptions, TablePass, compute_table

if TYPE_CHECKING:
    from froxel.gpu.timers import GpuTimer
    from froxel.render.shared import SharedResources

# The shader files of the LUT, in composition order (their text keys the LUT's disk cache).
SOURCES = ("common.wgsl", "brdf.wgsl", "sampling.wgsl", "dfg_lut.wgsl")
__all__ = ["LUT_FORMAT", "SOURCES", "DfgLutOptions", "DfgLutPass", "compute_dfg_lut"]


@dataclass(frozen=True)
class DfgLutOptions(TableOptions):
    sample_count: int = 1024


class DfgLutPass(TablePass):
    """Integrates the specular BRDF over the hemisphere for every (NoV, roughness) texel."""

    Options = DfgLutOptions
    options: DfgLutOptions
    SOURCES = SOURCES
    ENTRY = "cs_dfg_lut"
    DESCRIPTION = "rg: glTF scale/bias, ba: seed scale/bias"

    def constants(self) -> dict[str, float | int | bool]:
        return {"SAMPLE_COUNT": self.options.sample_count}


def compute_dfg_lut(
    shared: SharedResources, size: int, sample_count: int = 1024, timer: GpuTimer | None = None
) -> Any:
    """Run the LUT pass once and return its texture."""
    lut = DfgLutPass({"sample_count": sample_count, "size": size})
    return compute_table(shared, "dfg_lut", lut, timer)
