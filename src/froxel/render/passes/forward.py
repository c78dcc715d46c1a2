"""Forward shading: meshes rasterised and lit per fragment, by every light or by the light
lists of a tile/cluster grid (forward+, clustered forward). With ``layered``, deferred
techniques shade again, over their radiance and against the G-buffer's depth, the surfaces
whose material has lobes the G-buffer does not hold (docs/deferred.md, "Material
extensions")."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.mesh_draw import (
    REVERSED_Z_DEPTH,
    MeshPipelines,
    depth_attachment,
    draw_meshes,
)
from froxel.render.passes.light_lists import list_inputs
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.rt_effects import effect_inputs

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

DEPTH = "depth32float"


@dataclass(frozen=True)
class ForwardOptions(ShadingOptions):
    lights: Literal["all", "culled"] = "all"
    # Depth comes from a pre-pass: test against it (greater-equal), never write it.
    depth_prepass: bool = False
    # Draw only the scene's layered draws over a loaded radiance, depth as with a pre-pass
    # (the G-buffer's, from the same vertex stage: equal where the surface is the nearest).
    layered: bool = False


class ForwardPass(Pass):
    Options = ForwardOptions
    options: ForwardOptions

    def __init__(self, options: ForwardOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        radiance = Slot(
            "radiance",
            SlotKind.COLOR,
            "pre-exposed linear radiance",
            format=o.hdr_format,
            inout=o.layered,
        )
        depth_out = Slot(
            "depth", SlotKind.DEPTH, "reversed-Z depth", format=DEPTH, inout=self.tests_depth
        )
        inputs: tuple[Slot, ...] = list_inputs() if o.lights == "culled" else ()
        if self.tests_depth:
            inputs += (Slot("depth", SlotKind.DEPTH, "pre-pass depth", format=DEPTH),)
        if o.layered:
            inputs += (
                Slot("radiance", SlotKind.COLOR, "the deferred radiance", format=o.hdr_format),
            )
        if o.has_effects:
            inputs += effect_inputs()
        self.inputs = inputs
        self.outputs = (radiance, depth_out)

    @property
    def tests_depth(self) -> bool:
        """Whether depth comes from an earlier pass (a pre-pass or the G-buffer)."""
        return self.options.depth_prepass or self.options.layered

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        culled = o.lights == "culled"
        depth = dict(REVERSED_Z_DEPTH)
        if self.tests_depth:
            depth.update(depth_write_enabled=False, depth_compare="greater-equal")
        lights = ["light_grid.wgsl", "lights_culled.wgsl"] if culled else ["lights_all.wgsl"]
        self.pipelines = MeshPipelines(
            shared,
            self,
            f"forward ({o.lights}{', layered' if o.layered else ''})",
            [*lights, "indirect_rt.wgsl" if o.has_effects else "indirect_ibl.wgsl", "forward.wgsl"],
            "fs_forward",
            targets=[{"format": o.hdr_format}],
            depth_stencil=depth,
            constants={**o.constants, **(o.effect_constants if o.has_effects else {})},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        layered = self.options.layered
        depth = depth_attachment(res.view("depth"), clear=not self.tests_depth)
        color: dict[str, Any] = {"view": res.view("radiance"), "store_op": "store"}
        if layered:
            color["load_op"] = "load"
        else:
            color.update(load_op="clear", clear_value=(0, 0, 0, 0))
        rp = ctx.render_pass(color_attachments=[color], depth_stencil_attachment=depth)
        items = ctx.require_scene().layered_draws if layered else None
        draw_meshes(rp, ctx, self, res, self.pipelines, items=items)
        rp.end()
