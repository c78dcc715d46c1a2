"""Techniques: each is a short graph wired from the same passes.

Every raster graph starts with the shadow maps and produces the outputs ``radiance``
(pre-exposed HDR, with the background where no surface is) and ``ldr`` (tonemapped sRGB);
culled techniques add ``cull_stats`` and their light lists; ``with_aovs`` adds the
full-precision surface outputs and the ``shadow`` visibility, ``with_debug`` the decoded
G-buffer and the light-count heat map; both add the shadow cascades in colour. Scenes with
transparent surfaces get the same transparent passes after the opaque frame in every technique
(``_transparent``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from froxel.render.graph import RenderGraph
from froxel.render.passes.background import BackgroundPass
from froxel.render.passes.cluster_bounds import ClusterBoundsPass, ClusterOptions
from froxel.render.passes.deferred_lighting import DeferredLightingPass
from froxel.render.passes.denoise import DenoisePass
from froxel.render.passes.depth_prepass import DepthPrepass
from froxel.render.passes.forward import ForwardPass
from froxel.render.passes.gbuffer import GBufferPass
from froxel.render.passes.gbuffer_debug import GBUFFER_LAYERS, GBufferDebugPass, LightCountPass
from froxel.render.passes.light_cull import LightCullPass
from froxel.render.passes.light_setup import LightSetupPass
from froxel.render.passes.light_volumes import LightVolumesPass
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.path_trace import PathTracePass
from froxel.render.passes.rt_effects import EFFECTS, RtEffectsPass
from froxel.render.passes.shadow_aov import ShadowAovPass
from froxel.render.passes.shadow_maps import ShadowMapPass
from froxel.render.passes.surface_aov import SurfaceAovPass
from froxel.render.passes.tile_bounds import TileBoundsPass
from froxel.render.passes.tonemap import TonemapPass
from froxel.render.passes.transmission_source import TransmissionCopyPass, TransmissionMipsPass
from froxel.render.passes.transparent import TransparencyOptions, TransparentPass
from froxel.render.passes.transparent_composite import TransparentCompositePass

SURFACE_AOVS = ("position_depth", "normal", "base_color", "material", "ids", "uv")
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
    # Transparent surfaces: None when the scene has none (the graph then has no such pass);
    # ``transmission`` when some refract the opaque frame.
    transparency: TransparencyOptions | None = None
    transmission: bool = False
    accum_format: str = "rgba32float"  # weighted blended targets (without float32-blendable: 16f)
    max_bounces: int = 8  # the path tracer's
    denoise: bool = True  # temporal + a-trous filtering of the ray-traced effects


def _shading(s: GraphSettings) -> dict[str, str]:
    return {
        "brdf": s.shading.brdf,
        "diffuse": s.shading.diffuse,
        "hdr_format": s.shading.hdr_format,
        "shadows": s.shading.shadows,
        "ao": s.shading.ao,
        "reflections": s.shading.reflections,
        "gi": s.shading.gi,
    }


def _graph() -> RenderGraph:
    """A technique's graph, starting with the frame's shadow maps: every shading pass after it
    reads them through bind group 0 (render/passes/shadow_maps.py), so it comes first."""
    g = RenderGraph()
    g.add("shadow_maps", ShadowMapPass())
    return g


ATROUS_STEPS = (1, 2)


def _effects(g: RenderGraph, s: GraphSettings) -> dict[str, str]:
    """The ray-traced effects of a raster technique, denoised, as input edges of its shading
    pass (none without effects). Forward techniques get the G-buffer they need for them."""
    if not s.shading.has_effects:
        return {}
    if "gbuffer" not in g.passes:
        g.add("gbuffer", GBufferPass())
    surface = {"depth": "gbuffer.depth", "gbuffer": "gbuffer.gbuffer"}
    g.add("rt_effects", RtEffectsPass(_shading(s)), **surface)
    edges = {}
    for name in EFFECTS:
        edge = f"rt_effects.{name}"
        if s.denoise and getattr(s.shading, name) == "rt":
            node = f"{name}_temporal"
            g.add(node, DenoisePass({"step": 0}), noisy=edge, previous=f"{node}.value@prev",
                  previous_guide=f"{node}.guide@prev", **surface)  # fmt: skip
            edge = f"{node}.value"
            for step in ATROUS_STEPS:
                node = f"{name}_atrous{step}"
                g.add(node, DenoisePass({"step": step}), source=edge, **surface)
                edge = f"{node}.filtered"
        edges[name] = edge
    return edges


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
    g.add("forward", ForwardPass(_shading(s)), **_effects(g, s))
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
        **_effects(g, s),
    )
    return _finish(g, s, "forward.radiance", "forward.depth", lists="tile_bounds")


def clustered_forward(s: GraphSettings) -> RenderGraph:
    g = _graph()
    _clusters(g, s)
    g.add(
        "forward",
        ForwardPass({**_shading(s), "lights": "culled"}),
        **_lists("cluster_bounds"),
        **_effects(g, s),
    )
    return _finish(g, s, "forward.radiance", "forward.depth", lists="cluster_bounds")


def _gbuffer(g: RenderGraph) -> dict[str, str]:
    g.add("gbuffer", GBufferPass())
    return {"depth": "gbuffer.depth", "gbuffer": "gbuffer.gbuffer"}


def deferred(s: GraphSettings) -> RenderGraph:
    g = _graph()
    surface = _gbuffer(g)
    g.add(
        "deferred_lighting",
        DeferredLightingPass({**_shading(s), "lights": "all"}),
        **surface,
        **_effects(g, s),
    )
    return _finish(g, s, "deferred_lighting.radiance", "gbuffer.depth", gbuffer=surface)


def deferred_volumes(s: GraphSettings) -> RenderGraph:
    g = _graph()
    surface = _gbuffer(g)
    g.add(
        "directional_lighting",
        DeferredLightingPass({**_shading(s), "lights": "directional"}),
        **surface,
        **_effects(g, s),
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
        **_effects(g, s),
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
        **_effects(g, s),
    )
    return _finish(
        g,
        s,
        "deferred_lighting.radiance",
        "gbuffer.depth",
        gbuffer=surface,
        lists="cluster_bounds",
    )


def pathtrace(s: GraphSettings) -> RenderGraph:
    """The path tracer: its camera rays see the background themselves."""
    g = RenderGraph()
    g.add(
        "path_trace",
        PathTracePass({**_shading(s), "max_bounces": s.max_bounces}),
        previous="path_trace.accumulation@prev",
    )
    g.output("path_stats", "path_trace.stats")
    return _finish(g, s, "path_trace.radiance", None)


def _finish(
    g: RenderGraph,
    s: GraphSettings,
    radiance: str,
    depth: str | None,
    gbuffer: dict[str, str] | None = None,
    lists: str | None = None,
) -> RenderGraph:
    """Background, tonemapping and the optional outputs, after the lit ``radiance``; ``depth``
    tells where no surface was drawn (None: ``radiance`` has its background already)."""
    if depth is not None:
        g.add("background", BackgroundPass(s.shading), radiance=radiance, depth=depth)
        radiance = "background.radiance"
    if s.transparency is not None and depth is not None:
        radiance = _transparent(g, s, s.transparency, radiance, depth, lists)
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
            ids="surface_aov.ids",
        )
        g.output("shadow_cascades", "shadow_aov.cascades")
    if s.with_aovs:
        for name in SURFACE_AOVS:
            g.output(name, f"surface_aov.{name}")
        g.output("shadow", "shadow_aov.shadow")
    if s.with_debug:
        if gbuffer is not None:
            g.add("gbuffer_debug", GBufferDebugPass(), **gbuffer)
            for layer in GBUFFER_LAYERS:
                g.output(f"gbuffer.{layer}", f"gbuffer_debug.{layer}")
        if lists is not None and depth is not None:
            g.add(
                "light_count",
                LightCountPass(),
                depth=depth,
                grid=f"{lists}.grid",
                cell_ranges="light_cull.cell_ranges",
            )
            g.output("light_count", "light_count.light_count")
    return g


def _transparent(
    g: RenderGraph,
    s: GraphSettings,
    t: TransparencyOptions,
    radiance: str,
    depth: str,
    lists: str | None,
) -> str:
    """Transparent surfaces over the opaque ``radiance`` (docs/transparency.md); returns the
    composited radiance. They are lit through froxel-cluster light lists, which do not depend
    on the opaque depth: the technique's own when it has clusters, else a grid of their own."""
    if lists == "cluster_bounds":
        grid, cull = "cluster_bounds", "light_cull"
    else:
        if "light_setup" not in g.passes:
            g.add("light_setup", LightSetupPass())
        grid, cull = "transparent_clusters", "transparent_light_cull"
        g.add(grid, ClusterBoundsPass(s.clusters))
        g.add(
            cull,
            LightCullPass({"clusters": s.clusters}),
            grid=f"{grid}.grid",
            cell_bounds=f"{grid}.cell_bounds",
            column_planes=f"{grid}.column_planes",
            light_bounds="light_setup.light_bounds",
        )
        g.output("transparent_cull_stats", f"{cull}.cull_stats")
    edges = {
        "grid": f"{grid}.grid",
        "cell_ranges": f"{cull}.cell_ranges",
        "cell_lights": f"{cull}.cell_lights",
        "depth": depth,
    }
    if s.transmission:
        g.add("transmission_copy", TransmissionCopyPass(_shading(s)), radiance=radiance)
        g.add("transmission_mips", TransmissionMipsPass(), source="transmission_copy.source")
        edges["transmission"] = "transmission_mips.source"
    options = {
        **_shading(s),
        "transparency": t,
        "transmission": s.transmission,
        "accum_format": s.accum_format,
    }
    if t.mode == "sorted":
        g.add("transparent", TransparentPass(options), radiance=radiance, **edges)
        return "transparent.radiance"
    g.add("transparent", TransparentPass(options), **edges)
    layers = {"accum": "transparent.accum", "revealage": "transparent.revealage"}
    if t.mode == "exact":
        layers |= {name: f"transparent.{name}" for name in ("heads", "nodes", "stats")}
        g.output("transparency_stats", "transparent.stats")
        g.output("transparency_nodes", "transparent.nodes")
    composite = {**_shading(s), "mode": t.mode, "accum_format": s.accum_format}
    g.add(
        "transparent_composite",
        TransparentCompositePass(composite),
        radiance=radiance,
        **layers,
    )
    return "transparent_composite.radiance"


TECHNIQUES: dict[str, Callable[[GraphSettings], RenderGraph]] = {
    "forward": forward,
    "deferred": deferred,
    "deferred-volumes": deferred_volumes,
    "tiled": tiled,
    "clustered": clustered,
    "forward-plus": forward_plus,
    "clustered-forward": clustered_forward,
    "pathtrace": pathtrace,
}

# Techniques that trace rays whatever their settings; the others rasterise the first surface
# and must all give the same image (tests/test_techniques.py).
RAY_TRACED_TECHNIQUES = frozenset({"pathtrace"})
RASTER_TECHNIQUES = tuple(t for t in TECHNIQUES if t not in RAY_TRACED_TECHNIQUES)


def needs_bvh(technique: str, settings: GraphSettings) -> bool:
    """Whether a frame of this graph traces rays (the renderer then builds the scene's BVH)."""
    return (
        technique in RAY_TRACED_TECHNIQUES
        or settings.shading.shadows == "rt"
        or settings.shading.has_effects
    )


def build_graph(technique: str, settings: GraphSettings) -> RenderGraph:
    if technique not in TECHNIQUES:
        raise ValueError(f"unknown technique {technique!r}; have {', '.join(TECHNIQUES)}")
    return TECHNIQUES[technique](settings)
