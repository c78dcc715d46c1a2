"""Transparent surfaces (alpha BLEND and KHR_materials_transmission) over the opaque frame:
forward shaded with the opaque surfaces' surface_at, BRDF, image-based lighting and clustered
light lists (which, unlike tiles, do not depend on the opaque depth), depth-tested against the
opaque depth without writing it (shaders/transparent.wgsl, docs/transparency.md).

Modes (``TransparencyOptions.mode``):

- ``sorted``: objects back to front by the view depth of their bounds' centre, blended
  premultiplied "over" straight into the radiance; double-sided ones draw their back faces,
  then their front faces; ``sort_triangles`` also orders each mesh's triangles back to front.
- ``oit``: weighted blended order-independent transparency (McGuire & Bavoil 2013) into an
  accumulation and a revealage target; ``TransparentCompositePass`` resolves them.
- ``exact``: every fragment into a per-pixel linked list (a node pool of ``nodes_per_pixel``
  nodes a pixel, atomics); ``TransparentCompositePass`` sorts each list. Fragments the pool
  cannot hold fall back to the weighted blended targets.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from froxel.gpu.layouts import CONSTANTS, FRAGMENT_NODE
from froxel.gpu.resources import BufferUsage, GrowableBuffer
from froxel.render.graph import Pass, PassOptions, Resources, Slot, SlotKind
from froxel.render.mesh_draw import DrawCall, MeshPipelines, draw_meshes
from froxel.render.passes.light_lists import list_inputs
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.transmission_source import SOURCE_FORMAT

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.graph import Sizes
    from froxel.render.scene_gpu import DrawItem, GpuScene
    from froxel.render.shared import SharedResources

TRANSPARENCY_MODES = ("sorted", "oit", "exact")
DEPTH = "depth32float"
REVEALAGE_FORMAT = "r16float"
STAT_COUNT = CONSTANTS["TRANSPARENCY_STAT_COUNT"]
# The node pool's ceiling: 2^23 nodes of 16 bytes are 128 MiB, the smallest storage-binding
# limit froxel meets (lavapipe's).
MAX_NODES = 1 << 23

# Premultiplied "over": dst = src + (1 - src.a) dst, for colour and coverage alike.
OVER = {
    "color": {"operation": "add", "src_factor": "one", "dst_factor": "one-minus-src-alpha"},
    "alpha": {"operation": "add", "src_factor": "one", "dst_factor": "one-minus-src-alpha"},
}
# Weighted blended OIT: accumulation sums, revealage multiplies by (1 - alpha).
SUM = {
    "color": {"operation": "add", "src_factor": "one", "dst_factor": "one"},
    "alpha": {"operation": "add", "src_factor": "one", "dst_factor": "one"},
}
REVEAL = {
    "color": {"operation": "add", "src_factor": "zero", "dst_factor": "one-minus-src"},
    "alpha": {"operation": "add", "src_factor": "zero", "dst_factor": "one-minus-src"},
}


@dataclass(frozen=True)
class TransparencyOptions(PassOptions):
    """How transparent surfaces are composited (docs/transparency.md)."""

    mode: Literal["sorted", "oit", "exact"] = "sorted"
    sort_triangles: bool = False  # sorted: each mesh's triangles back to front too
    nodes_per_pixel: int = 4  # exact: the node pool's budget per pixel of the frame

    def __post_init__(self) -> None:
        if self.mode not in TRANSPARENCY_MODES:
            raise ValueError(
                f"transparency must be one of {', '.join(TRANSPARENCY_MODES)}, not {self.mode!r}"
            )
        if not 1 <= self.nodes_per_pixel <= 64:
            raise ValueError(f"nodes_per_pixel must be 1..64, not {self.nodes_per_pixel}")

    def node_capacity(self, sizes: Sizes) -> int:
        return min(sizes.width * sizes.height * self.nodes_per_pixel, MAX_NODES)


@dataclass(frozen=True)
class TransparentOptions(ShadingOptions):
    transparency: TransparencyOptions = field(default_factory=TransparencyOptions)
    # The scene has transmissive surfaces: bind the opaque frame's mip chain and refract it.
    transmission: bool = False
    # Weighted blended accumulation (oit, and exact's fallback): rgba32float needs the
    # float32-blendable feature, rgba16float may overflow for bright layers (docs).
    accum_format: Literal["rgba32float", "rgba16float"] = "rgba32float"


def weighted_outputs(accum_format: str) -> tuple[Slot, Slot]:
    return (
        Slot("accum", SlotKind.COLOR, "sum of w x premultiplied RGBA", format=accum_format),
        Slot("revealage", SlotKind.COLOR, "product of (1 - alpha)", format=REVEALAGE_FORMAT),
    )


def list_buffers(transparency: TransparencyOptions) -> tuple[Slot, Slot, Slot]:
    """The linked lists of exact mode: head pointers, node pool, statistics."""
    return (
        Slot(
            "heads",
            SlotKind.BUFFER,
            "per pixel: index + 1 of its first fragment (0: none)",
            wgsl_type="array<atomic<u32>>",
            buffer_size=lambda s: 4 * s.width * s.height,
        ),
        Slot(
            "nodes",
            SlotKind.BUFFER,
            "the fragment pool",
            wgsl_type="array<FragmentNode>",
            buffer_size=lambda s: FRAGMENT_NODE.size * transparency.node_capacity(s),
        ),
        Slot(
            "stats",
            SlotKind.BUFFER,
            "fragments, pixels and fragments past TRANSPARENCY_LAYERS",
            wgsl_type="array<atomic<u32>, TRANSPARENCY_STAT_COUNT>",
            buffer_size=lambda s: 4 * STAT_COUNT,
        ),
    )


class TransparentPass(Pass):
    Options = TransparentOptions
    options: TransparentOptions

    def __init__(self, options: TransparentOptions | dict | None = None) -> None:
        super().__init__(options)
        o = self.options
        mode = o.transparency.mode
        inputs: list[Slot] = list(list_inputs())
        if o.transmission:
            inputs.append(
                Slot(
                    "transmission",
                    SlotKind.SAMPLED,
                    "the opaque frame's mip chain",
                    format=SOURCE_FORMAT,
                    var="transmission_source",
                )
            )
        if mode == "exact":
            # Tested in the shader, before a fragment takes a node.
            inputs.append(
                Slot("depth", SlotKind.SAMPLED, "opaque depth", format=DEPTH, var="opaque_depth")
            )
        else:
            inputs.append(Slot("depth", SlotKind.DEPTH, "opaque depth (read only)", format=DEPTH))
        if mode == "sorted":
            radiance = Slot("radiance", SlotKind.COLOR, "the opaque frame", format=o.hdr_format)
            inputs.append(radiance)
            self.outputs = (
                Slot(
                    "radiance",
                    SlotKind.COLOR,
                    "with the transparent surfaces over it",
                    format=o.hdr_format,
                    inout=True,
                ),
            )
        elif mode == "oit":
            self.outputs = weighted_outputs(o.accum_format)
        else:
            self.outputs = (*weighted_outputs(o.accum_format), *list_buffers(o.transparency))
        self.inputs = tuple(inputs)
        self._sorted_indices: GrowableBuffer | None = None
        self._centroids: dict[tuple[int, int, int], np.ndarray] = {}
        self._centroid_scene: GpuScene | None = None

    def setup(self, shared: SharedResources) -> None:
        o = self.options
        mode = o.transparency.mode
        if "float32-blendable" not in shared.gpu.features and (
            (mode == "sorted" and o.hdr_format == "rgba32float")
            or (mode != "sorted" and o.accum_format == "rgba32float")
        ):
            raise ValueError(f"transparency {mode} with rgba32float needs float32-blendable")
        refraction = "refraction.wgsl" if o.transmission else "refraction_off.wgsl"
        sources = [
            "light_grid.wgsl",
            "lights_culled.wgsl",
            # Ray-traced indirect effects are screen-space targets of the opaque surface:
            # transparent surfaces take the environment's.
            "indirect_ibl.wgsl",
            "transparency.wgsl",
            refraction,
            "transparent.wgsl",
            *(["transparent_lists.wgsl"] if mode == "exact" else []),
        ]
        read_only = {"format": DEPTH, "depth_write_enabled": False, "depth_compare": "greater"}
        targets: list[dict[str, Any]]
        if mode == "sorted":
            entry, targets = "fs_sorted", [{"format": o.hdr_format, "blend": OVER}]
        else:
            entry = "fs_weighted" if mode == "oit" else "fs_exact"
            targets = [
                {"format": o.accum_format, "blend": SUM},
                {"format": REVEALAGE_FORMAT, "blend": REVEAL},
            ]
        self.pipelines = MeshPipelines(
            shared,
            self,
            f"transparent ({mode})",
            sources,
            entry,
            targets=targets,
            depth_stencil=read_only if mode != "exact" else {},
            constants=o.constants,
        )
        if o.transparency.sort_triangles:
            usage = BufferUsage.INDEX | BufferUsage.COPY_DST
            self._sorted_indices = GrowableBuffer(
                shared.device, "sorted transparent indices", usage
            )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        scene = ctx.require_scene()
        mode = self.options.transparency.mode
        if mode == "sorted":
            colors = [{"view": res.view("radiance"), "load_op": "load", "store_op": "store"}]
            calls: Sequence[DrawItem | DrawCall] = self._back_to_front(ctx, scene)
        else:
            colors = [
                {
                    "view": res.view(name),
                    "load_op": "clear",
                    "store_op": "store",
                    "clear_value": clear,
                }
                for name, clear in (("accum", (0, 0, 0, 0)), ("revealage", (1, 1, 1, 1)))
            ]
            calls = scene.transparent_draws  # any order: every face in one draw
        depth: dict[str, Any] | None = None
        if mode == "exact":
            # Counters are reset from the host's encoder before the pass, never in a shader.
            for name in ("heads", "stats"):
                ctx.encoder.clear_buffer(res.buffer(name))
        else:
            depth = {"view": res.view("depth"), "depth_read_only": True}
        rp = ctx.render_pass(color_attachments=colors, depth_stencil_attachment=depth)
        draw_meshes(rp, ctx, self, res, self.pipelines, items=calls)
        rp.end()

    # --- sorted mode ---------------------------------------------------------------------
    def _back_to_front(self, ctx: FrameContext, scene: GpuScene) -> list[DrawCall]:
        """Draws of the transparent items, farthest first (by the view depth of their world
        bounds' centre; ties keep the scene's order). A double-sided item draws its back faces
        (front faces culled), then its front faces; with sort_triangles, each item's triangles
        go back to front through one index buffer written for this frame instead."""
        items = scene.transparent_draws
        view = ctx.view.view_matrix
        records = scene.instances[[d.instance for d in items]]
        centres = (records["bounds_min"] + records["bounds_max"]) / 2.0
        depth = -(centres @ view[2, :3] + view[2, 3])
        order = np.argsort(-depth, kind="stable")
        if self.options.transparency.sort_triangles:
            return self._sorted_triangles(scene, [items[i] for i in order], view)
        calls: list[DrawCall] = []
        for i in order:
            item = items[i]
            if item.state.double_sided:
                calls += [DrawCall(item, cull="front"), DrawCall(item, cull="back")]
            else:
                calls.append(DrawCall(item))
        return calls

    def _sorted_triangles(
        self, scene: GpuScene, items: list[DrawItem], view: np.ndarray
    ) -> list[DrawCall]:
        assert self._sorted_indices is not None
        if self._centroid_scene is not scene:
            self._centroids, self._centroid_scene = {}, scene
        parts, calls, offset = [], [], 0
        for item in items:
            record = scene.instances[item.instance]
            node, mesh, primitive = (int(record[k]) for k in ("node", "mesh", "primitive"))
            prim = scene.scene.meshes[mesh].primitives[primitive]
            triangles = prim.indices.reshape(-1, 3).astype(np.uint32)
            # A deformed node sorts its own copy, in its current pose.
            deformed = node in scene.geometry.deformed
            key = (node, primitive, scene.pose_generation) if deformed else (-1, mesh, primitive)
            if key not in self._centroids:
                if deformed:  # forget the node's previous poses
                    self._centroids = {k: v for k, v in self._centroids.items() if k[:2] != key[:2]}
                p = scene.vertex_positions(node, mesh, primitive).astype(np.float64)
                self._centroids[key] = p[triangles].mean(axis=1)
            model = np.asarray(record["model"], np.float64).T  # stored column-major
            to_view = view @ model
            depth = -(self._centroids[key] @ to_view[2, :3] + to_view[2, 3])
            parts.append(triangles[np.argsort(-depth, kind="stable")].ravel())
            calls.append(DrawCall(item, first_index=offset))
            offset += parts[-1].size
        self._sorted_indices.write(np.concatenate(parts) if parts else np.zeros(4, np.uint32))
        buffer = self._sorted_indices.buffer
        return [DrawCall(c.item, first_index=c.first_index, index_buffer=buffer) for c in calls]
