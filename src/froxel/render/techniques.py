"""Techniques: each is a short graph wired from the same passes.

Every graph produces the outputs ``radiance`` (pre-exposed HDR, with the background where no
surface is) and ``ldr`` (tonemapped sRGB); ``with_aovs`` adds the full-precision surface outputs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from froxel.render.graph import RenderGraph
from froxel.render.passes.background import BackgroundPass
from froxel.render.passes.forward import ForwardPass
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.surface_aov import SurfaceAovPass
from froxel.render.passes.tonemap import TonemapPass

AOV_OUTPUTS = ("position_depth", "normal", "base_color", "material")


@dataclass(frozen=True)
class GraphSettings:
    shading: ShadingOptions
    tonemap: str = "aces"
    with_aovs: bool = False


def forward(s: GraphSettings) -> RenderGraph:
    g = RenderGraph()
    g.add("forward", ForwardPass(s.shading))
    return _finish(g, s, "forward.radiance")


def _finish(
    g: RenderGraph, s: GraphSettings, radiance: str, depth: str | None = None
) -> RenderGraph:
    """Background, tonemapping and outputs after the lit ``radiance``; ``depth`` (default: the
    ``depth`` slot of the pass that wrote the radiance) tells where no surface was drawn."""
    depth = depth or f"{radiance.partition('.')[0]}.depth"
    g.add("background", BackgroundPass(s.shading), radiance=radiance, depth=depth)
    radiance = "background.radiance"
    g.add("tonemap", TonemapPass({"tonemap": s.tonemap}), hdr=radiance)
    g.output("radiance", radiance)
    g.output("ldr", "tonemap.ldr")
    if s.with_aovs:
        g.add("surface_aov", SurfaceAovPass())
        for name in AOV_OUTPUTS:
            g.output(name, f"surface_aov.{name}")
    return g


TECHNIQUES: dict[str, Callable[[GraphSettings], RenderGraph]] = {
    "forward": forward,
}


def build_graph(technique: str, settings: GraphSettings) -> RenderGraph:
    if technique not in TECHNIQUES:
        raise ValueError(f"unknown technique {technique!r}; have {', '.join(TECHNIQUES)}")
    return TECHNIQUES[technique](settings)
