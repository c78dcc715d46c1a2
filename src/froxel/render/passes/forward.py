"""Forward shading: meshes rasterised and lit per fragment, by every light or by the light
lists of a tile/cluster grid (forward+, clustered forward). With ``layered``, deferred
techniques shade again, over their radiance and against the G-buffer's depth, the surfaces
whose material has lobes the G-buffer does not hold (docs/deferred.md, "Material
extensions")."""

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
from froxel.render.passes.gtao import AO_FORMAT
from froxel.render.passes.light_lists import list_inputs
from froxel.render.passes.options import ShadingOptions, indirect_source
from froxel.render.passes.rt_effects import effect_inputs

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.scene_gpu import DrawItem
    from froxel.render.shared import SharedResources

DEPTH = "depth32float"


@dataclass(frozen=True)
class ForwardOptions(ShadingOptions):
    lights: Literal["all", "culled"] = "all"
    # Depth comes from a pre-pass: test against it (greater-equal), never write it.
    depth_prepass: bool = False
    samples: int = 1  # > 1: MSAA; the radiance is resolved, the depth stays multisampled
    # Screen-space AO (input ``ao``) scales the indirect light (shaders/indirect_gtao.wgsl).
    ambient_occlusion: bool = False
    # Draw only the scene's layered draws over a loaded radiance, depth as with a pre-pass
    # (the G-buffer's, from the same vertex stage: equal where the surface is the nearest).
    layered: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.samples not in (1, 2, 4, 8):
            raise ValueError(f"samples must be 1, 2, 4 or 8, not {self.samples}")
        if self.layered and self.samples > 1:
            raise ValueError("the layered pass shades over a single-sample G-buffer")

    @property
    def tests_depth(self) -> bool:
        """Whether depth comes from an earlier pass (a pre-pass or the G-buffer)."""
        return self.depth_prepass or self.layered


class ForwardPass(Pass):
    Options = ForwardOptions
    options: ForwardOptions

    def __init__(self, options: ForwardOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        n = o.samples
        radiance = Slot(
            "radiance",
            SlotKind.COLOR,
            "pre-exposed linear radiance",
            format=o.hdr_format,
            inout=o.layered,
        )
        depth_out = Slot(
            "depth", SlotKind.DEPTH, "reversed-Z depth", format=DEPTH, inout=o.tests_depth,
            samples=n,
        )  # fmt: skip
        inputs: tuple[Slot, ...] = list_inputs() if o.lights == "culled" else ()
        if o.tests_depth:
            inputs += (Slot("depth", SlotKind.DEPTH, "pre-pass depth", format=DEPTH, samples=n),)
        if o.layered:
            inputs += (
                Slot("radiance", SlotKind.COLOR, "the deferred radiance", format=o.hdr_format),
            )
        if o.ambient_occlusion:
            inputs += (
                Slot("ao", SlotKind.SAMPLED, "visibility and bent normals", format=AO_FORMAT),
            )
        if o.has_effects:
            inputs += effect_inputs()
        self.inputs = inputs
        self.outputs = (radiance, depth_out)
        if n > 1:
            # Shaded per pixel, covered per sample; resolved into ``radiance`` as the pass ends.
            self.internals = (
                Slot("radiance_samples", SlotKind.COLOR, "multisampled radiance",
                     format=o.hdr_format, samples=n),
            )  # fmt: skip

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        culled = o.lights == "culled"
        depth = dict(REVERSED_Z_DEPTH)
        if o.tests_depth:
            depth.update(depth_write_enabled=False, depth_compare="greater-equal")
        lights = ["light_grid.wgsl", "lights_culled.wgsl"] if culled else ["lights_all.wgsl"]
        indirect = indirect_source(o, o.ambient_occlusion)
        self.pipelines = MeshPipelines(
            shared,
            self,
            f"forward ({o.lights}, {o.samples}x{', layered' if o.layered else ''})",
            [*lights, indirect, "forward.wgsl"],
            "fs_forward",
            targets=[{"format": o.hdr_format}],
            depth_stencil=depth,
            constants={**o.constants, **(o.effect_constants if o.has_effects else {})},
            samples=o.samples,
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        o = self.options
        depth = depth_attachment(res.view("depth"), clear=not o.tests_depth)
        color: dict[str, object] = {"view": res.view("radiance"), "store_op": "store"}
        if o.layered:
            color["load_op"] = "load"
        else:
            color |= {"load_op": "clear", "clear_value": (0, 0, 0, 0)}
        if o.samples > 1:
            # Samples are averaged into the radiance target (coverage in alpha) and dropped.
            color |= {
                "view": res.view("radiance_samples"),
                "resolve_target": res.view("radiance"),
                "store_op": "discard",
            }
        rp = ctx.render_pass(color_attachments=[color], depth_stencil_attachment=depth)
        # The layered pass draws the layered groups of the frame's draw list (culled or not).
        include = _is_layered if o.layered else None
        draw_meshes(rp, ctx, self, res, self.pipelines, include=include)
        rp.end()


def _is_layered(item: DrawItem) -> bool:
    return item.layered
