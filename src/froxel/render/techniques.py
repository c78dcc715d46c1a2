"""Techniques: each is a short graph wired from the same passes.

Every raster graph starts with the shadow maps and produces the outputs ``radiance``
(pre-exposed HDR, with the background where no surface is) and ``ldr`` (tonemapped sRGB);
culled techniques add ``cull_stats`` and their light lists; ``with_aovs`` adds the
full-precision surface outputs, the velocity and the ``shadow`` visibility, ``with_debug`` the
decoded G-buffer and the light-count heat map; both add the shadow cascades in colour. Scenes
with transparent surfaces get the same transparent passes after the opaque frame in every
technique (``_transparent``); in deferred techniques, surfaces whose material extensions the
G-buffer cannot hold are shaded again forward (``_layered``). With ``culling`` a raster graph
starts with instance culling (render/passes/instance_cull.py), whose draw list every raster
pass of the frame then draws, and adds ``instance_stats``. The camera pipeline
(``CameraOptions``, docs/camera.md) adds ambient occlusion before lighting, aerial
perspective, temporal antialiasing or supersampling, bloom, auto-exposure and post-filter
antialiasing around the tone mapper.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

from froxel.render.graph import RenderGraph
from froxel.render.passes.accumulate import AccumulatePass
from froxel.render.passes.aerial_perspective import AerialPerspectivePass
from froxel.render.passes.background import BackgroundPass
from froxel.render.passes.bloom import BloomCompositePass, BloomDownPass, BloomUpPass
from froxel.render.passes.cluster_bounds import ClusterBoundsPass, ClusterOptions
from froxel.render.passes.deferred_lighting import DeferredLightingPass
from froxel.render.passes.denoise import DenoisePass
from froxel.render.passes.depth_copy import DepthCopyPass
from froxel.render.passes.depth_prepass import DepthPrepass
from froxel.render.passes.depth_resolve import DepthResolvePass
from froxel.render.passes.exposure import ExposurePass, HistogramPass
from froxel.render.passes.forward import ForwardPass
from froxel.render.passes.fxaa import FxaaPass
from froxel.render.passes.gbuffer import GBufferPass
from froxel.render.passes.gbuffer_debug import GBUFFER_LAYERS, GBufferDebugPass, LightCountPass
from froxel.render.passes.gtao import GtaoDenoisePass, GtaoPass
from froxel.render.passes.instance_cull import InstanceCullPass
from froxel.render.passes.light_cull import LightCullPass
from froxel.render.passes.light_setup import LightSetupPass
from froxel.render.passes.light_volumes import LightVolumesPass
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.path_trace import PathTracePass
from froxel.render.passes.rt_effects import EFFECTS, RtEffectsPass
from froxel.render.passes.shadow_aov import ShadowAovPass
from froxel.render.passes.shadow_maps import ShadowMapPass
from froxel.render.passes.smaa import SmaaBlendPass, SmaaEdgesPass, SmaaWeightsPass
from froxel.render.passes.surface_aov import SurfaceAovPass
from froxel.render.passes.taa import TaaPass
from froxel.render.passes.tile_bounds import TileBoundsPass
from froxel.render.passes.tonemap import LUT_IMPORT, LUT_PARAMS_IMPORT, TonemapPass
from froxel.render.passes.transmission_source import TransmissionCopyPass, TransmissionMipsPass
from froxel.render.passes.transparent import TransparencyOptions, TransparentPass
from froxel.render.passes.transparent_composite import TransparentCompositePass
from froxel.render.passes.velocity import CameraVelocityPass, ObjectVelocityPass
from froxel.render.passes.visibility_resolve import VisibilityResolvePass

# The surface AOV pass's outputs.
SURFACE_AOVS = ("position_depth", "normal", "base_color", "material", "ids", "uv")
# What ``with_aovs`` adds: the surface outputs, the velocity passes' (drawn through the
# unjittered view), the visibility of the strongest light and the shadow cascades in colour
# (render/passes/shadow_aov.py).
AOV_OUTPUTS = (*SURFACE_AOVS, "velocity", "shadow", "shadow_cascades")
CULLING = ("off", "frustum", "occlusion")
AA_MODES = ("none", "fxaa", "smaa", "taa", "msaa")
SCREEN_AO_MODES = ("off", "gtao")
# Techniques whose surfaces are shaded in a raster pass: MSAA needs one.
FORWARD_TECHNIQUES = ("forward", "forward-plus", "clustered-forward")
# Techniques that shade opaque surfaces from the G-buffer: only their graphs have a layered
# forward pass (GraphSettings.layered), the others shade every material forward already.
DEFERRED_TECHNIQUES = frozenset({"deferred", "deferred-volumes", "tiled", "clustered"})


@dataclass(frozen=True)
class CameraOptions:
    """What the camera pipeline adds to a graph (docs/camera.md); values that change per frame
    (bloom strength, exposure compensation, AO radius) are uniforms (frame.CameraFrame)."""

    aa: Literal["none", "fxaa", "smaa", "taa", "msaa"] = "none"
    msaa_samples: int = 4  # with aa "msaa": 2, 4 or 8
    accumulate: bool = False  # supersampling: the mean of jittered frames
    bloom_levels: int = 0  # 0: no bloom
    auto_exposure: bool = False
    look: Literal["base", "punchy", "golden"] = "base"  # AgX's look
    grading: bool = False  # a colour-grading LUT is imported (LUT_IMPORT, LUT_PARAMS_IMPORT)
    ao: Literal["off", "gtao"] = "off"
    aerial_perspective: bool = False  # the sky's haze over distant surfaces
    # The device filters float32 textures: TAA's history can keep a float32 radiance's range.
    float32_filterable: bool = False

    def __post_init__(self) -> None:
        if self.aa not in AA_MODES:
            raise ValueError(f"aa must be one of {', '.join(AA_MODES)}, not {self.aa!r}")
        if self.msaa_samples not in (2, 4, 8):
            raise ValueError(f"msaa samples must be 2, 4 or 8, not {self.msaa_samples}")
        if self.ao not in SCREEN_AO_MODES:
            raise ValueError(f"ao must be one of {', '.join(SCREEN_AO_MODES)}, not {self.ao!r}")

    @property
    def samples(self) -> int:
        """Samples per pixel of the raster targets."""
        return self.msaa_samples if self.aa == "msaa" else 1

    @property
    def velocity(self) -> bool:
        return self.aa == "taa"


@dataclass(frozen=True)
class GraphSettings:
    shading: ShadingOptions
    tonemap: str = "aces"
    with_aovs: bool = False
    # G-buffer layers decoded to float, and the light-count heat map of culled techniques.
    with_debug: bool = False
    clusters: ClusterOptions = field(default_factory=ClusterOptions)
    # Instance culling on the GPU: off (every instance drawn), frustum, or frustum and
    # two-phase occlusion against depth pyramids.
    culling: str = "off"
    # How the visibility techniques rasterise: hardware, or the compute rasteriser (hybrid:
    # with large triangles by hardware).
    raster: str = "hardware"

    # Transparent surfaces: None when the scene has none (the graph then has no such pass);
    # ``transmission`` when some refract the opaque frame.
    transparency: TransparencyOptions | None = None
    transmission: bool = False
    accum_format: str = "rgba32float"  # weighted blended targets (without float32-blendable: 16f)
    max_bounces: int = 8  # the path tracer's
    denoise: bool = True  # temporal + a-trous filtering of the ray-traced effects
    camera: CameraOptions = field(default_factory=CameraOptions)
    # Opaque surfaces with lobes the G-buffer does not hold (GpuScene.has_layered): deferred
    # techniques shade them again in a forward pass (``_layered``).
    layered: bool = False


def _graph(s: GraphSettings, *, ids: bool = False) -> RenderGraph:
    """A graph that starts with the camera view's instance culling (which with ``ids``
    rasterises the visibility buffer, culling or not) when there is any, then the shadow maps:
    added first and needing nothing of this frame, they run before every pass that draws."""
    g = RenderGraph()
    if s.culling != "off" or ids:
        options = {
            "frustum": s.culling != "off",
            "occlusion": s.culling == "occlusion",
            "ids": ids,
            "raster": s.raster,
        }
        g.add("instance_cull", InstanceCullPass(options), hiz_prev="instance_cull.hiz@prev")
        g.output("instance_stats", "instance_cull.instance_stats")
    # The frame's shadow maps: every shading pass after them reads them through bind group 0
    # (render/passes/shadow_maps.py), so they come before any.
    g.add("shadow_maps", ShadowMapPass())
    return g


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


ATROUS_STEPS = (1, 2)


def _effects(g: RenderGraph, s: GraphSettings) -> dict[str, str]:
    """The ray-traced effects of a raster technique, denoised, as input edges of its shading
    pass (none without effects). Forward and visibility techniques get the G-buffer they need
    for them."""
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


def _resolved_depth(g: RenderGraph, s: GraphSettings, depth: str) -> str:
    """A single-sample copy of a multisampled depth (MSAA), else ``depth`` itself."""
    if s.camera.samples == 1:
        return depth
    name = f"{depth.partition('.')[0]}_resolve"
    g.add(name, DepthResolvePass({"samples": s.camera.samples}), depth=depth)
    return f"{name}.depth"


def _forward_prepass(g: RenderGraph, s: GraphSettings) -> tuple[dict[str, str], str]:
    """The depth pre-pass forward techniques add for screen-space AO (forward+ always has one):
    the forward pass's edges and its single-sample depth (``""`` without a pre-pass)."""
    g.add("depth_prepass", DepthPrepass({"samples": s.camera.samples}))
    depth = _resolved_depth(g, s, "depth_prepass.depth")
    edges = {"depth": "depth_prepass.depth"}
    ao = _ambient_occlusion(g, s, depth)
    if ao:
        edges["ao"] = ao
    return edges, depth


def _forward_options(s: GraphSettings, lights: str, prepass: bool) -> dict[str, object]:
    return {
        **_shading(s),
        "lights": lights,
        "depth_prepass": prepass,
        "samples": s.camera.samples,
        "ambient_occlusion": s.camera.ao != "off",
    }


def forward(s: GraphSettings) -> RenderGraph:
    g = _graph(s)
    prepass = s.camera.ao != "off"
    edges, _ = _forward_prepass(g, s) if prepass else ({}, "")
    g.add("forward", ForwardPass(_forward_options(s, "all", prepass)), **edges, **_effects(g, s))
    return _finish(g, s, "forward.radiance", _resolved_depth(g, s, "forward.depth"))


def forward_plus(s: GraphSettings) -> RenderGraph:
    g = _graph(s)
    edges, depth = _forward_prepass(g, s)
    _tiles(g, depth)
    g.add(
        "forward",
        ForwardPass(_forward_options(s, "culled", True)),
        **edges,
        **_lists("tile_bounds"),
        **_effects(g, s),
    )
    return _finish(
        g, s, "forward.radiance", _resolved_depth(g, s, "forward.depth"), lists="tile_bounds"
    )


def clustered_forward(s: GraphSettings) -> RenderGraph:
    g = _graph(s)
    _clusters(g, s)
    prepass = s.camera.ao != "off"
    edges, _ = _forward_prepass(g, s) if prepass else ({}, "")
    g.add(
        "forward",
        ForwardPass(_forward_options(s, "culled", prepass)),
        **edges,
        **_lists("cluster_bounds"),
        **_effects(g, s),
    )
    return _finish(
        g, s, "forward.radiance", _resolved_depth(g, s, "forward.depth"), lists="cluster_bounds"
    )


def _gbuffer(g: RenderGraph) -> dict[str, str]:
    g.add("gbuffer", GBufferPass())
    return {"depth": "gbuffer.depth", "gbuffer": "gbuffer.gbuffer"}


def _deferred_options(s: GraphSettings, lights: str) -> dict[str, object]:
    return {**_shading(s), "lights": lights, "ambient_occlusion": s.camera.ao != "off"}


def _lighting_inputs(g: RenderGraph, s: GraphSettings, surface: dict[str, str]) -> dict[str, str]:
    """The G-buffer edges of a lighting pass, with the AO of its depth when asked for."""
    ao = _ambient_occlusion(g, s, surface["depth"])
    return {**surface, "ao": ao} if ao else surface


def _layered(
    g: RenderGraph,
    s: GraphSettings,
    radiance: str,
    lighting: dict[str, str],
    effects: dict[str, str],
    lists: str | None = None,
) -> str:
    """Deferred techniques: the surfaces whose material has lobes the G-buffer does not hold
    (MATERIAL_LOBES_LAYERED) shaded again by a forward pass over ``radiance``, against the
    G-buffer's depth, with the technique's light lists (or every light), its screen-space AO
    (from ``lighting``, the lighting pass's edges) and effects; returns the radiance edge
    (unchanged when the scene has no such surface)."""
    if not s.layered:
        return radiance
    options = {
        **_shading(s),
        "lights": "all" if lists is None else "culled",
        "layered": True,
        "ambient_occlusion": "ao" in lighting,
    }
    ao = {"ao": lighting["ao"]} if "ao" in lighting else {}
    g.add(
        "layered",
        ForwardPass(options),
        depth=lighting["depth"],
        radiance=radiance,
        **ao,
        **({} if lists is None else _lists(lists)),
        **effects,
    )
    return "layered.radiance"


def deferred(s: GraphSettings) -> RenderGraph:
    g = _graph(s)
    surface = _gbuffer(g)
    lighting, effects = _lighting_inputs(g, s, surface), _effects(g, s)
    g.add(
        "deferred_lighting",
        DeferredLightingPass(_deferred_options(s, "all")),
        **lighting,
        **effects,
    )
    radiance = _layered(g, s, "deferred_lighting.radiance", lighting, effects)
    return _finish(g, s, radiance, "gbuffer.depth", gbuffer=surface)


def deferred_volumes(s: GraphSettings) -> RenderGraph:
    g = _graph(s)
    surface = _gbuffer(g)
    lighting, effects = _lighting_inputs(g, s, surface), _effects(g, s)
    g.add(
        "directional_lighting",
        DeferredLightingPass(_deferred_options(s, "directional")),
        **lighting,
        **effects,
    )
    g.add(
        "light_volumes",
        LightVolumesPass(_shading(s)),
        depth_test="gbuffer.depth",
        radiance="directional_lighting.radiance",
        **surface,
    )
    radiance = _layered(g, s, "light_volumes.radiance", lighting, effects)
    return _finish(g, s, radiance, "gbuffer.depth", gbuffer=surface)


def tiled(s: GraphSettings) -> RenderGraph:
    g = _graph(s)
    surface = _gbuffer(g)
    _tiles(g, "gbuffer.depth")
    lighting, effects = _lighting_inputs(g, s, surface), _effects(g, s)
    g.add(
        "deferred_lighting",
        DeferredLightingPass(_deferred_options(s, "culled")),
        **lighting,
        **_lists("tile_bounds"),
        **effects,
    )
    radiance = _layered(g, s, "deferred_lighting.radiance", lighting, effects, "tile_bounds")
    return _finish(g, s, radiance, "gbuffer.depth", gbuffer=surface, lists="tile_bounds")


def clustered(s: GraphSettings) -> RenderGraph:
    g = _graph(s)
    surface = _gbuffer(g)
    _clusters(g, s)
    lighting, effects = _lighting_inputs(g, s, surface), _effects(g, s)
    g.add(
        "deferred_lighting",
        DeferredLightingPass(_deferred_options(s, "culled")),
        **lighting,
        **_lists("cluster_bounds"),
        **effects,
    )
    radiance = _layered(g, s, "deferred_lighting.radiance", lighting, effects, "cluster_bounds")
    return _finish(g, s, radiance, "gbuffer.depth", gbuffer=surface, lists="cluster_bounds")


def _needs_depth_texture(s: GraphSettings) -> bool:
    """Whether passes after the opaque frame read a depth32float depth: transparency
    depth-tests against it; GTAO, aerial perspective and TAA's velocity read it."""
    c = s.camera
    return s.transparency is not None or c.ao != "off" or c.aerial_perspective or c.velocity


def _visibility(g: RenderGraph, s: GraphSettings, lights: str) -> RenderGraph:
    """The resolve pass of the visibility buffer (instance culling drew it), then _finish; the
    ids are graph outputs too (``visibility``: an r32uint texture, or ``vis64``: the compute
    rasteriser's buffer). The passes that read a depth texture (transparency, GTAO before the
    resolve, aerial perspective, TAA) read the raster's, or a copy of the compute
    rasteriser's depth."""
    ao = s.camera.ao != "off"
    resolve = VisibilityResolvePass(
        {**_shading(s), "lights": lights, "raster": s.raster, "ambient_occlusion": ao}
    )
    if s.raster != "hardware":
        edges = {"vis64": "instance_cull.vis64"}
    else:
        edges = {"depth": "instance_cull.depth", "visibility": "instance_cull.visibility"}
    for slot, edge in edges.items():
        g.output(slot if slot != "depth" else "visibility_depth", edge)
    depth_texture = edges.get("depth")
    if depth_texture is None and _needs_depth_texture(s):
        g.add("depth_copy", DepthCopyPass(), vis64="instance_cull.vis64")
        depth_texture = "depth_copy.depth"
    if ao:
        assert depth_texture is not None
        edges["ao"] = _ambient_occlusion(g, s, depth_texture)
    if lights == "culled":
        edges |= _lists("cluster_bounds")
    g.add("visibility_resolve", resolve, **edges, **_effects(g, s))
    return _finish(
        g,
        s,
        "visibility_resolve.radiance",
        "visibility_resolve.depth",
        lists="cluster_bounds" if lights == "culled" else None,
        depth_format="r32float",
        depth_texture=depth_texture,
    )


def visibility(s: GraphSettings) -> RenderGraph:
    return _visibility(_graph(s, ids=True), s, "all")


def visibility_clustered(s: GraphSettings) -> RenderGraph:
    g = _graph(s, ids=True)
    _clusters(g, s)
    return _visibility(g, s, "culled")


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
    depth_format: str = "depth32float",
    depth_texture: str | None = None,
) -> RenderGraph:
    """Background, tonemapping and the optional outputs, after the lit ``radiance``; ``depth``
    (a ``depth_format`` texture) tells where no surface was drawn (None: ``radiance`` has its
    background already); transparency, aerial perspective and TAA read ``depth_texture`` (a
    depth32float texture of the same depth; default ``depth``)."""
    if depth is not None:
        texture = depth if depth_texture is None else depth_texture
        radiance = _aerial_perspective(g, s, radiance, texture)
        background = {
            **s.shading.to_dict(),
            "coverage": s.camera.samples > 1,
            "depth_format": depth_format,
        }
        g.add("background", BackgroundPass(background), radiance=radiance, depth=depth)
        radiance = "background.radiance"
        if s.transparency is not None:
            radiance = _transparent(g, s, s.transparency, radiance, texture, lists)
        radiance = _temporal(g, s, radiance, texture)
    g.output("radiance", radiance)
    g.output("ldr", _post_aa(g, s, _tonemap(g, s, _lens(g, s, radiance))))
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
        unjittered = {"unjittered": True}
        g.add("aov_velocity", CameraVelocityPass(unjittered), depth="surface_aov.depth")
        g.add(
            "aov_object_velocity",
            ObjectVelocityPass(unjittered),
            depth_test="surface_aov.depth",
            velocity="aov_velocity.velocity",
        )
        g.output("velocity", "aov_object_velocity.velocity")
    if s.with_debug:
        if gbuffer is not None:
            g.add("gbuffer_debug", GBufferDebugPass(), **gbuffer)
            for layer in GBUFFER_LAYERS:
                g.output(f"gbuffer.{layer}", f"gbuffer_debug.{layer}")
        if lists is not None and depth is not None:
            g.add(
                "light_count",
                LightCountPass({"depth_format": depth_format}),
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


# --- the camera pipeline (docs/camera.md) ------------------------------------------------------
def _ambient_occlusion(g: RenderGraph, s: GraphSettings, depth: str) -> str:
    """GTAO of ``depth`` (once per graph): the edge of its visibility and bent normals, or
    ``""`` without AO."""
    if s.camera.ao == "off":
        return ""
    if "gtao" not in g.passes:
        g.add("gtao", GtaoPass(), depth=depth)
        g.add("gtao_denoise", GtaoDenoisePass(), ao="gtao.ao", depth=depth)
        g.output("ao", "gtao_denoise.ao")
    return "gtao_denoise.ao"


def _aerial_perspective(g: RenderGraph, s: GraphSettings, radiance: str, depth: str) -> str:
    if not s.camera.aerial_perspective:
        return radiance
    g.add(
        "aerial_perspective",
        AerialPerspectivePass(_shading(s)),
        radiance=radiance,
        depth=depth,
    )
    return "aerial_perspective.radiance"


def _temporal(g: RenderGraph, s: GraphSettings, radiance: str, depth: str) -> str:
    """Supersampling's running mean or TAA's resolve of the jittered ``radiance``."""
    c = s.camera
    if c.accumulate:
        g.add("accumulate", AccumulatePass(), radiance=radiance, previous="accumulate.mean@prev")
        return "accumulate.mean"
    if not c.velocity:
        return radiance
    velocity = _velocity(g, depth)
    fmt = s.shading.hdr_format
    history = fmt if fmt == "rgba16float" or c.float32_filterable else "rgba16float"
    g.add(
        "taa",
        TaaPass({"hdr_format": history}),
        radiance=radiance,
        velocity=velocity,
        depth=depth,
        history="taa.resolved@prev",
        history_state="taa.state@prev",
    )
    g.output("velocity_buffer", velocity)
    return "taa.resolved"


def _velocity(g: RenderGraph, depth: str) -> str:
    """Screen-space motion: the camera's from depth, then moving objects drawn over it."""
    g.add("camera_velocity", CameraVelocityPass(), depth=depth)
    g.add(
        "object_velocity",
        ObjectVelocityPass(),
        depth_test=depth,
        velocity="camera_velocity.velocity",
    )
    return "object_velocity.velocity"


def _lens(g: RenderGraph, s: GraphSettings, radiance: str) -> str:
    """Bloom of the HDR image (the lens's veiling glare), when on."""
    levels = s.camera.bloom_levels
    if levels < 2:
        return radiance
    g.add("bloom_down/0", BloomDownPass({"level": 0, "levels": levels}), hdr=radiance)
    for level in range(1, levels):
        g.add(
            f"bloom_down/{level}",
            BloomDownPass({"level": level, "levels": levels}),
            chain=f"bloom_down/{level - 1}.chain",
        )
    chain = f"bloom_down/{levels - 1}.chain"
    coarse = chain
    for level in range(levels - 2, -1, -1):
        edges = {"chain": chain, "coarse": coarse}
        if level < levels - 2:
            edges["blur"] = coarse
        g.add(f"bloom_up/{level}", BloomUpPass({"level": level, "levels": levels}), **edges)
        coarse = f"bloom_up/{level}.blur"
    g.add(
        "bloom",
        BloomCompositePass({"levels": levels, "hdr_format": s.shading.hdr_format}),
        hdr=radiance,
        blur=coarse,
    )
    g.output("bloom", "bloom.radiance")
    return "bloom.radiance"


def _tonemap(g: RenderGraph, s: GraphSettings, hdr: str) -> str:
    c = s.camera
    edges = {"hdr": hdr}
    if c.auto_exposure:
        g.add("exposure_histogram", HistogramPass(), hdr=hdr)
        g.add("exposure", ExposurePass(), histogram="exposure_histogram.histogram")
        edges["exposure"] = "exposure.state"
        g.output("exposure_state", "exposure.state")
    if c.grading:
        edges |= {"lut": f"{LUT_IMPORT}.value", "lut_params": f"{LUT_PARAMS_IMPORT}.value"}
    options = {
        "tonemap": s.tonemap,
        "look": c.look,
        "grading": c.grading,
        "auto_exposure": c.auto_exposure,
    }
    g.add("tonemap", TonemapPass(options), **edges)
    return "tonemap.ldr"


def _post_aa(g: RenderGraph, s: GraphSettings, ldr: str) -> str:
    """FXAA or SMAA on the display image."""
    if s.camera.aa == "fxaa":
        g.add("fxaa", FxaaPass(), ldr=ldr)
        return "fxaa.ldr"
    if s.camera.aa == "smaa":
        g.add("smaa_edges", SmaaEdgesPass(), ldr=ldr)
        g.add("smaa_weights", SmaaWeightsPass(), edges="smaa_edges.edges")
        g.add("smaa_blend", SmaaBlendPass(), ldr=ldr, weights="smaa_weights.weights")
        return "smaa_blend.ldr"
    return ldr


TECHNIQUES: dict[str, Callable[[GraphSettings], RenderGraph]] = {
    "forward": forward,
    "deferred": deferred,
    "deferred-volumes": deferred_volumes,
    "tiled": tiled,
    "clustered": clustered,
    "forward-plus": forward_plus,
    "clustered-forward": clustered_forward,
    "visibility": visibility,
    "visibility-clustered": visibility_clustered,
    "pathtrace": pathtrace,
}
# Techniques that draw a visibility buffer (their raster is instance culling's: GPU-driven).
VISIBILITY_TECHNIQUES = ("visibility", "visibility-clustered")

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
    if settings.camera.aa == "msaa" and technique not in FORWARD_TECHNIQUES:
        raise ValueError(
            f"--aa msaa needs a forward technique ({', '.join(FORWARD_TECHNIQUES)}), not "
            f"{technique}: deferred and visibility techniques shade one sample per pixel"
        )
    return TECHNIQUES[technique](settings)
