"""From a drawn frame to a window: debug views of graph outputs, and the blit to the surface.

A window's surface texture is ``bgra8unorm-srgb``, ``rgba8unorm-srgb`` or a plain unorm format;
froxel's display images (``ldr``, debug views) are rgba8unorm textures holding sRGB-encoded
values. :class:`Presenter` draws one onto the surface so that the bytes on screen equal the
rendered bytes whichever the surface format is (see shaders/present.wgsl).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from froxel.gpu.bindings import Binding, bind_group, create_layout, wgsl_declarations
from froxel.gpu.pipelines import create_render_pipeline
from froxel.render.frame import FrameContext
from froxel.render.graph import RenderGraph, Slot, SlotKind
from froxel.render.passes.debug_view import DebugViewOptions, DebugViewPass

if TYPE_CHECKING:
    from froxel.render.shared import SharedResources


PRESENT_TABLE = (Binding("image", "texture", format="rgba8unorm"),)
PRESENT_SOURCE = ("<present bindings>", wgsl_declarations(0, PRESENT_TABLE, "the display image"))


@dataclass(frozen=True)
class DebugView:
    """How to show one graph output. ``scale`` None means "the scene's radius" (depth)."""

    output: str  # a render-graph output name (techniques.AOV_OUTPUTS, G-buffer, counters...)
    mapping: str
    channel: int = 0
    scale: float | None = 1.0

    def options(self, scene_radius: float, source_format: str) -> DebugViewOptions:
        scale = scene_radius if self.scale is None else self.scale
        return DebugViewOptions.from_dict(
            {
                "mapping": self.mapping,
                "channel": self.channel,
                "scale": max(scale, 1e-6),
                "source_format": source_format,
            }
        )


# The viewer lists the views whose output the current graph has. Techniques that add
# outputs (G-buffer targets, per-pixel light counts) add their views here.
DEBUG_VIEWS: dict[str, DebugView] = {
    "radiance (linear, no tonemap)": DebugView("radiance", "color"),
    "base colour": DebugView("base_color", "color"),
    "normal": DebugView("normal", "signed"),
    "depth": DebugView("position_depth", "depth", channel=3, scale=None),
    "metallic": DebugView("material", "scalar", channel=0),
    "roughness": DebugView("material", "scalar", channel=1),
    "occlusion": DebugView("material", "scalar", channel=2),
    "shadow (strongest light)": DebugView("shadow", "scalar"),
    "shadow cascades": DebugView("shadow_cascades", "color"),
}


class DebugViewRunner:
    """Runs a :class:`DebugViewPass` on a texture owned by someone else (a graph output).

    It is a one-pass render graph whose input is imported; it is rebuilt when the source
    texture or the view changes (a resize replaces the renderer's textures), so its own output
    follows the view size and the old one is released with the old graph.
    """

    def __init__(self, shared: SharedResources) -> None:
        self.shared = shared
        self._key: tuple[Any, ...] | None = None
        self._graph: RenderGraph | None = None

    def encode(
        self,
        ctx: FrameContext,
        source: Any,
        view: DebugView,
        scene_radius: float,
    ) -> Any:
        """Encode the pass on ``ctx.encoder``; returns the rgba8unorm display texture."""
        fmt = str(source.format)
        options = view.options(scene_radius, fmt)
        key = (id(source), options)
        if self._graph is None or key != self._key:
            graph = RenderGraph()
            graph.import_resource(
                "source", Slot("value", SlotKind.SAMPLED, "debug view source", format=fmt), source
            )
            graph.add("debug_view", DebugViewPass(options), source="source.value")
            graph.output("display", "debug_view.display")
            self._graph, self._key = graph, key
        compiled = self._graph.compile(ctx.device, ctx.sizes, self.shared)
        self._graph.execute(ctx, compiled)
        return compiled.output("display")


class Presenter:
    """Draws an rgba8unorm display image (sRGB-encoded values) onto a surface texture."""

    def __init__(self, shared: SharedResources, surface_format: str) -> None:
        self.shared = shared
        self.surface_format = surface_format
        module = shared.shaders.module(
            ["common.wgsl", "fullscreen.wgsl", "present.wgsl", PRESENT_SOURCE]
        )
        self.layout = create_layout(shared.device, "present", PRESENT_TABLE)
        self.pipeline = create_render_pipeline(
            shared.device,
            f"present to {surface_format}",
            layout=shared.device.create_pipeline_layout(bind_group_layouts=[self.layout]),
            vertex={"module": module, "entry_point": "vs_fullscreen"},
            fragment={
                "module": module,
                "entry_point": "fs_present",
                "targets": [{"format": surface_format}],
                "constants": {"DECODE_SRGB": surface_format.endswith("-srgb")},
            },
            primitive={"topology": "triangle-list"},
        )
        self._bind: tuple[int, Any] | None = None  # (id of the image, bind group)

    def encode(self, ctx: FrameContext, image: Any, surface: Any) -> None:
        if self._bind is None or self._bind[0] != id(image):
            group = bind_group(ctx.device, self.layout, "present", [image.create_view()])
            self._bind = (id(image), group)
        ctx.node = "present"
        rp = ctx.render_pass(
            color_attachments=[
                {
                    "view": surface.create_view(),
                    "load_op": "clear",
                    "store_op": "store",
                    "clear_value": (0, 0, 0, 1),
                }
            ]
        )
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self._bind[1])
        rp.draw(3)
        rp.end()
