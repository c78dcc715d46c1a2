"""Forward shading: meshes rasterised and lit per fragment, by every light or by the light
lists of a tile/cluster grid (forward+, clustered forward)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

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


class ForwardPass(Pass):
    Options = ForwardOptions
    options: ForwardOptions

    def __init__(self, options: ForwardOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        radiance = Slot(
            "radiance", SlotKind.COLOR, "pre-exposed linear radiance", format=o.hdr_format
        )
        depth_out = Slot(
            "depth", SlotKind.DEPTH, "reversed-Z depth", format=DEPTH, inout=o.depth_prepass
        )
        inputs: tuple[Slot, ...] = list_inputs() if o.lights == "culled" else ()
        if o.depth_prepass:
            inputs += (Slot("depth", SlotKind.DEPTH, "pre-pass depth", format=DEPTH),)
        if o.has_effects:
            inputs += effect_inputs()
        self.inputs = inputs
        self.outputs = (radiance, depth_out)

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        culled = o.lights == "culled"
        depth = dict(REVERSED_Z_DEPTH)
        if o.depth_prepass:
            depth.update(depth_write_enabled=False, depth_compare="greater-equal")
        lights = ["light_grid.wgsl", "lights_culled.wgsl"] if culled else ["lights_all.wgsl"]
        self.pipelines = MeshPipelines(
            shared,
            self,
            f"forward ({o.lights})",
            [*lights, "indirect_rt.wgsl" if o.has_effects else "indirect_ibl.wgsl", "forward.wgsl"],
            "fs_forward",
            targets=[{"format": o.hdr_format}],
            depth_stencil=depth,
            constants={**o.constants, **(o.effect_constants if o.has_effects else {})},
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        depth = depth_attachment(res.view("depth"), clear=not self.options.depth_prepass)
        rp = ctx.render_pass(
            color_attachments=[
                {
                    "view": res.view("radiance"),
                    "load_op": "clear",
                    "store_op": "store",
                    "clear_value": (0, 0, 0, 0),
                }
            ],
            depth_stencil_attachment=depth,
        )
        draw_meshes(rp, ctx, self, res, self.pipelines)
        rp.end()
