"""The velocity buffer: each pixel's screen-space motion since the last frame, in pixels and
without the projection's jitter (see shaders/velocity.wgsl, docs/camera.md).

``CameraVelocityPass`` (compute) reprojects every pixel's depth with last frame's
view-projection: the camera's motion, exact for static surfaces. ``ObjectVelocityPass``
(raster) then draws the draw groups with an instance whose transform changed
(``Instance.previous_model``), depth-tested against the frame's depth, over it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from froxel.render.compute import SCENE_LIBRARY, ComputeKernel
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.mesh_draw import MeshPipelines, draw_meshes

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

VELOCITY_FORMAT = "rg32float"


@dataclass(frozen=True)
class VelocityOptions(PassOptions):
    # Through the unjittered copy of the main view: the velocity AOV, at pixel centres (its
    # depth must be drawn through that view too).
    unjittered: bool = False


class CameraVelocityPass(Pass):
    Options = VelocityOptions
    options: VelocityOptions
    inputs = (
        Slot(
            "depth",
            SlotKind.SAMPLED,
            "reversed-Z depth (jittered)",
            format="depth32float",
            var="depth_texture",
        ),
    )
    outputs = (
        Slot(
            "velocity",
            SlotKind.STORAGE,
            "pixels moved since the last frame (x right, y down)",
            format=VELOCITY_FORMAT,
        ),
    )

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared,
            self,
            "camera velocity",
            [*SCENE_LIBRARY, "velocity.wgsl", "velocity_camera.wgsl"],
            "cs_camera_velocity",
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        view = ctx.unjittered_view if self.options.unjittered else 0
        self.kernel.run_per_pixel(ctx, res, view=view)


class ObjectVelocityPass(Pass):
    Options = VelocityOptions
    options: VelocityOptions
    inputs = (
        Slot(
            "depth_test",
            SlotKind.DEPTH,
            "the frame's depth, as a read-only attachment",
            format="depth32float",
        ),
        Slot("velocity", SlotKind.COLOR, "the camera's velocity", format=VELOCITY_FORMAT),
    )
    outputs = (
        Slot(
            "velocity",
            SlotKind.COLOR,
            "with the moving objects' own motion",
            format=VELOCITY_FORMAT,
            inout=True,
        ),
    )

    def setup(self, shared: SharedResources) -> None:
        self.pipelines = MeshPipelines(
            shared,
            self,
            "object velocity",
            ["velocity.wgsl", "velocity_objects.wgsl"],
            "fs_object_velocity",
            targets=[{"format": VELOCITY_FORMAT}],
            depth_stencil={
                "format": "depth32float",
                "depth_write_enabled": False,
                "depth_compare": "greater-equal",
                # The compute rasteriser's depth (copied by depth_copy.py) can be a few ulps
                # farther than this raster's: a small bias keeps those pixels' motion.
                "depth_bias": 4,
                "depth_bias_slope_scale": 1.0,
            },
            constants={},
            vertex_entry="vs_object_velocity",
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        scene = ctx.require_scene()
        moving = scene.moving_groups
        if not moving.any():
            return  # nothing moved: the camera's velocity is the whole answer
        rp = ctx.render_pass(
            color_attachments=[
                {"view": res.view("velocity"), "load_op": "load", "store_op": "store"}
            ],
            depth_stencil_attachment={"view": res.view("depth_test"), "depth_read_only": True},
        )
        view = ctx.unjittered_view if self.options.unjittered else 0
        draw_meshes(
            rp,
            ctx,
            self,
            res,
            self.pipelines,
            view=view,
            # A draw group's first item names its group: groups with a moving member are
            # drawn whole (a member at rest draws the camera's motion it already has).
            include=lambda d: bool(moving[scene.groups.group_of[d.instance]]),
        )
        rp.end()
