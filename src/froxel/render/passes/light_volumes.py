"""Deferred light volumes: a sphere proxy per point light, a cone proxy per spot light, drawn
as back faces depth-tested against the scene, each adding its light's radiance to the pixels
it covers (shaders/light_volumes.wgsl). Directional light comes from the pass before."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from froxel.gpu.layouts import vertex_buffer_layouts
from froxel.gpu.pipelines import create_render_pipeline
from froxel.gpu.resources import BufferUsage, create_buffer
from froxel.render.compute import SHADING_LIBRARY
from froxel.render.graph import Pass, Resources, Slot, SlotKind
from froxel.render.passes.gbuffer import GBUFFER_FORMAT
from froxel.render.passes.options import ShadingOptions
from froxel.scene.geometry import circumscribe, cone, icosphere

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

ADDITIVE = {
    "color": {"operation": "add", "src_factor": "one", "dst_factor": "one"},
    "alpha": {"operation": "add", "src_factor": "zero", "dst_factor": "one"},
}


class LightVolumesPass(Pass):
    Options = ShadingOptions
    options: ShadingOptions

    def __init__(self, options: ShadingOptions | dict | None = None) -> None:
        super().__init__(options)
        fmt = self.options.hdr_format
        self.inputs = (
            Slot(
                "depth",
                SlotKind.SAMPLED,
                "reversed-Z depth",
                format="depth32float",
                var="depth_texture",
            ),
            Slot(
                "depth_test",
                SlotKind.DEPTH,
                "the same depth, as a read-only attachment",
                format="depth32float",
            ),
            Slot("gbuffer", SlotKind.SAMPLED, "packed surface", format=GBUFFER_FORMAT),
            Slot("radiance", SlotKind.COLOR, "radiance so far", format=fmt),
        )
        self.outputs = (
            Slot("radiance", SlotKind.COLOR, "plus every local light", format=fmt, inout=True),
        )

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        if o.hdr_format == "rgba32float" and "float32-blendable" not in shared.gpu.features:
            raise ValueError("deferred-volumes with rgba32float needs float32-blendable")
        module = shared.shaders.module(
            [
                *SHADING_LIBRARY,
                "packing.wgsl",
                "gbuffer_codec.wgsl",
                "light_volumes.wgsl",
                self.io_source(),
            ],
            "light_volumes.wgsl",
        )
        layout = self.pipeline_layout(shared)
        self.pipeline = create_render_pipeline(
            shared.device,
            "light volumes",
            layout=layout,
            vertex={
                "module": module,
                "entry_point": "vs_light_volume",
                # The proxies have positions only: the scene's position stream layout.
                "buffers": vertex_buffer_layouts()[:1],
            },
            fragment={
                "module": module,
                "entry_point": "fs_light_volume",
                "constants": o.constants,
                "targets": [{"format": o.hdr_format, "blend": ADDITIVE}],
            },
            # Back faces: a pixel is shaded when its surface lies in front of the far side of
            # the volume, which also holds with the camera inside the volume.
            primitive={"topology": "triangle-list", "cull_mode": "front", "front_face": "ccw"},
            depth_stencil={
                "format": "depth32float",
                "depth_write_enabled": False,
                "depth_compare": "less-equal",
            },
        )
        sphere_v, sphere_f = icosphere(1)
        cone_v, cone_f = cone(16)
        self.proxies = {}
        for name, (v, f) in {
            "sphere": (circumscribe(sphere_v, sphere_f), sphere_f),
            "cone": (cone_v, cone_f),
        }.items():
            self.proxies[name] = (
                create_buffer(
                    shared.device, f"{name} proxy", BufferUsage.VERTEX, data=v.astype(np.float32)
                ),
                create_buffer(
                    shared.device,
                    f"{name} proxy indices",
                    BufferUsage.INDEX,
                    data=f.astype(np.uint32).ravel(),
                ),
                f.size,
            )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        rp = ctx.render_pass(
            color_attachments=[
                {"view": res.view("radiance"), "load_op": "load", "store_op": "store"}
            ],
            depth_stencil_attachment={"view": res.view("depth_test"), "depth_read_only": True},
        )
        rp.set_pipeline(self.pipeline)
        self.bind(rp, ctx, res)
        scene = ctx.require_scene()
        first = scene.directional_count
        for name, count in (("sphere", scene.point_count), ("cone", scene.spot_count)):
            if count:
                vertices, indices, index_count = self.proxies[name]
                rp.set_vertex_buffer(0, vertices)
                rp.set_index_buffer(indices, "uint32")
                rp.draw_indexed(index_count, count, 0, 0, first)
            first += count
        rp.end()
