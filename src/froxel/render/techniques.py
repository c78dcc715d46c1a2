"""Techniques: each is a short graph wired from the same passes.

Every graph starts with the shadow maps and produces the outputs ``radiance`` (pre-exposed
HDR, with the background where no surface is) and ``ldr`` (tonemapped sRGB); culled
techniques add ``cull_stats`` and their light lists; ``with_aovs`` adds the full-precision
surface outputs and the ``shadow`` visibility, ``with_debug`` the decoded G-buffer and the
light-count heat map; both add the shadow cascades in colour.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from froxel.render.graph import RenderGraph
from froxel.render.passes.background import BackgroundPass
from froxel.render.passes.cluster_bounds import ClusterBoundsPass, ClusterOptions
from froxel.render.passes.deferred_lighting import DeferredLightingPass
from froxel.render.passes.depth_prepass import DepthPrepass
from froxel.render.passes.forward import ForwardPass
from froxel.render.passes.gbuffer import GBufferPass
from froxel.render.passes.gbuffer_debug import GBUFFER_LAYERS, GBufferDebugPass, LightCountPass
from froxel.render.passes.light_cull import LightCullPass
from froxel.render.passes.light_setup import LightSetupPass
from froxel.render.passes.light_volumes import LightVolumesPass
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.shadow_aov import ShadowAovPass
from froxel.render.passes.shadow_maps import ShadowMapPass
from froxel.render.passes.surface_aov import SurfaceAovPass
from froxel.render.passes.tile_bounds import TileBoundsPass
from froxel.render.passes.tonemap import TonemapPass

SURFACE_AOVS = ("position_depth", "normal", "base_color", "material")
# What ``with_aovs`` adds: the surface outputs, the visibility of the strongest light and the
# shadow cascades in colour (render/passes/shadow_aov.py).
AOV_OUTPUTS = (*SURFACE_AOVS, "shadow", "shadow_cascades")


@dataclass(frozen=True)
class GraphSettings:
    shading: ShadingOptions
    tonemap: str = "aces"
    with_aovs: bool = False
    # G-buffer layers decoded to float, and the light-count heat map of culled techniques.
    with_debug: bool = False
    clusters: ClusterOptions = field(default_factory=ClusterOptions)


def _shading(s: GraphSettings) -> dict[str, str]:
    return {
        "brdf": s.shading.brdf,
        "diffuse": s.shading.diffuse,
        "hdr_format": s.shading.hdr_format,
        "shadows": s.shading.shadows,
    }


def _graph() -> RenderGraph:
    """A technique's graph, starting with the frame's shadow maps: every shading pass after it
    reads them through bind group 0 (render/passes/shadow_maps.py), so it comes first."""
    g = RenderGraph()
    g.add("shadow_maps", ShadowMapPass())
    return g


def _lists(bounds: str) -> dict[str, str]:
    return {
        "grid": f"{bounds}.grid",
        "cell_ranges": "light_cull.cell_ranges",
        "cell_lights": "light_cull.cell_lights",
    }


def _cull(g: RenderGraph, bounds: str, clusters: ClusterOptions | None) -> None:
    g.add("light_setup", LightSetupPass())
    g.add(
        "light_cull",
        LightCullPass({"clusters": clusters}),
        grid=f"{bounds}.grid",
        cell_bounds=f"{bounds}.cell_bounds",
        column_planes=f"{bounds}.column_planes",
        light_bounds="light_setup.light_bounds",
    )
    g.output("cull_stats", "light_cull.cull_stats")
    g.output("light_grid", f"{bounds}.grid")
    g.output("cell_ranges", "light_cull.cell_ranges")
    g.output("cell_lights", "light_cull.cell_lights")


def _tiles(g: RenderGraph, depth: str) -> None:
    g.add("tile_bounds", TileBoundsPass(), depth=depth)
    _cull(g, "tile_bounds", None)


def _clusters(g: RenderGraph, s: GraphSettings) -> None:
    g.add("cluster_bounds", ClusterBoundsPass(s.clusters))
    _cull(g, "cluster_bounds", s.clusters)


def forward(s: GraphSettings) -> RenderGraph:
    g = _graph()
    g.add("forward", ForwardPass(_shading(s)))
    return _finish(g, s, "forward.radiance", "forward.depth")


def forward_plus(s: GraphSettings) -> RenderGraph:
    g = _graph()
    g.add("depth_prepass", DepthPrepass())
    _tiles(g, "depth_prepass.depth")
    g.add(
        "forward",
        ForwardPass({**_shading(s), "lights": "culled", "depth_prepass": True}),
        depth="depth_prepass.depth",
        **_lists("tile_bounds"),
    )
    return _finish(g, s, "forward.radiance", "forward.depth", lists="tile_bounds")


def clustered_forward(s: GraphSettings) -> RenderGraph:
    g = _graph()
    _clusters(g, s)
    g.add(
        "forward",
        ForwardPass({**_shading(s), "lights": "culled"}),
        **_lists("cluster_bounds"),
    )
    return _finish(g, s, "forward.radiance", "forward.depth", lists="cluster_bounds")


def _gbuffer(g: RenderGraph) -> dict[str, str]:
    g.add("gbuffer", GBufferPass())
    return {"depth": "gbuffer.depth", "gbuffer": "gbuffer.gbuffer"}


def deferred(s: GraphSettings) -> RenderGraph:
    g = _graph()
    surface = _gbuffer(g)
    g.add("deferred_lighting", DeferredLightingPass({**_shading(s), "lights": "all"}), **surface)
    return _finish(g, s, "deferred_lighting.radiance", "gbuffer.depth", gbuffer=surface)


def deferred_volumes(s: GraphSettings) -> RenderGraph:
    g = _graph()
    surface = _gbuffer(g)
    g.add(
        "directional_lighting",
        DeferredLightingPass({**_shading(s), "lights": "directional"}),
        **surface,
    )
    g.add(
        "light_volumes",
        LightVolumesPass(_shading(s)),
        depth_test="gbuffer.depth",
        radiance="directional_lighting.radiance",
        **surface,
    )
    return _finish(g, s, "light_volumes.radiance", "gbuffer.depth", gbuffer=surface)


def tiled(s: GraphSettings) -> RenderGraph:
    g = _graph()
    surface = _gbuffer(g)
    _tiles(g, "gbuffer.depth")
    g.add(
        "deferred_lighting",
        DeferredLightingPass({**_shading(s), "lights": "culled"}),
        **surface,
        **_lists("tile_bounds"),
    )
    return _finish(
        g, s, "deferred_lighting.radiance", "gbuffer.depth", gbuffer=surface, lists="tile_bounds"
    )


def clustered(s: GraphSettings) -> RenderGraph:
    g = _graph()
    surface = _gbuffer(g)
    _clusters(g, s)
    g.add(
        "deferred_lighting",
        DeferredLightingPass({**_shading(s), "lights": "culled"}),
        **surface,
        **_lists("cluster_bounds"),
    )
    return _finish(
        g,
        s,
        "deferred_lighting.radiance",
        "gbuffer.depth",
        gbuffer=surface,
        lists="cluster_bounds",
    )


def _finish(
    g: RenderGraph,
    s: GraphSettings,
    radiance: str,
    depth: str,
    gbuffer: dict[str, str] | None = None,
    lists: str | None = None,
) -> RenderGraph:
    """Background, tonemapping and the optional outputs, after the lit ``radiance``; ``depth``
    tells where no surface was drawn."""
    g.add("background", BackgroundPass(s.shading), radiance=radiance, depth=depth)
    radiance = "background.radiance"
    g.add("tonemap", TonemapPass({"tonemap": s.tonemap}), hdr=radiance)
    g.output("radiance", radiance)
    g.output("ldr", "tonemap.ldr")
    if s.with_aovs or s.with_debug:
        g.add("surface_aov", SurfaceAovPass())
        g.add(
            "shadow_aov",
            ShadowAovPass(_shading(s)),
            position_depth="surface_aov.position_depth",
            normal="surface_aov.normal",
            material="surface_aov.material",
        )
        g.output("shadow_cascades", "shadow_aov.cascades")
    if s.with_aovs:
        for name in SURFACE_AOVS:
            g.output(name, f"surface_aov.{name}")
        g.output("shadow", "shadow_aov.shadow")
        if gbuffer is not None:
            g.add("gbuffer_debug", GBufferDebugPass(), **gbuffer)
            for layer in GBUFFER_LAYERS:
                g.output(f"gbuffer.{layer}", f"gbuffer_debug.{layer}")
        if lists is not None:
            g.add(
                "light_count",
                LightCountPass(),
                depth=depth,
                grid=f"{lists}.grid",
                cell_ranges="light_cull.cell_ranges",
            )
            g.output("light_count", "light_count.light_count")
    return g


TECHNIQUES: dict[str, Callable[[GraphSettings], RenderGraph]] = {
    "forward": forward,
    "deferred": deferred,
    "deferred-volumes": deferred_volumes,
    "tiled": tiled,
    "clustered": clustered,
    "forward-plus": forward_plus,
    "clustered-forward": clustered_forward,
}


def build_graph(technique: str, settings: GraphSettings) -> RenderGraph:
    if technique not in TECHNIQUES:
        raise ValueError(f"unknown technique {technique!r}; have {', '.join(TECHNIQUES)}")
    return TECHNIQUES[technique](settings)
