"""A Scene uploaded to the GPU, in a form raster and compute passes both read (bind group 0):
frame constants, lights, the instance table, the material table and texture arrays, the vertex
and index stores, the environment's maps, and the shadow records and maps.

Uploading happens once per scene version; per frame only the frame constants change, and
lights or transforms when asked (they never rebuild pipelines). Skinned and morphed meshes are
deformed on the GPU (deform.py) into the vertex store when the pose changed: ``deform`` encodes
it, and the renderer calls it before every frame's graph.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.bindings import bind_group
from froxel.gpu.layouts import (
    CONSTANTS,
    DRAW_GROUP,
    EMISSIVE_TRIANGLE,
    ENVIRONMENT,
    FRAME,
    INSTANCE,
    LIGHT,
    SHADOW,
    SHADOW_VIEW,
    VERTEX_POSITION,
)
from froxel.gpu.resources import BufferUsage, GrowableBuffer, create_buffer
from froxel.render.draw_list import StaticDraws
from froxel.render.lighting import LightInstance, kind_counts, pack_lights, packed_order
from froxel.render.scene_gpu.budget import check_fits
from froxel.render.scene_gpu.bvh import SceneBvh
from froxel.render.scene_gpu.deform import Deformer, PrimitivePose
from froxel.render.scene_gpu.geometry import GeometryStore
from froxel.render.scene_gpu.instances import DrawGroups, DrawItem, InstanceTable, build_instances
from froxel.render.scene_gpu.materials import (
    SRGB_TEXTURES,
    pack_material,
    used_textures,
)
from froxel.render.scene_gpu.textures import MaterialTextures, TextureRequest
from froxel.scene.animation import deformed_nodes
from froxel.scene.flat import FlatScene, flatten
from froxel.scene.semantics import class_table, node_semantic_ids
from froxel.scene.types import DEFAULT_MATERIAL, Light, Scene, TextureRef

SHADOW_NONE = CONSTANTS["SHADOW_NONE"]
DEFORMED_MOTION = CONSTANTS["INSTANCE_DEFORMED_MOTION"]

if TYPE_CHECKING:
    from froxel.gpu.timers import GpuTimer
    from froxel.render.ibl.maps import GpuEnvironment
    from froxel.render.scene_gpu.shadow_maps import ShadowMaps
    from froxel.render.shadows import ShadowLayer
    from froxel.render.shared import SharedResources


class GpuScene:
    """The GPU copy of a Scene. Build with ``GpuScene(shared, scene)``."""

    def __init__(
        self,
        shared: SharedResources,
        scene: Scene,
        *,
        light_cutoff: float = 1e-4,
        memory_budget: int | None = None,
        semantic_classes: Mapping[str, int] | None = None,
    ) -> None:
        # Checked before anything is allocated: a scene too large fails whole (budget.py).
        self.needed = check_fits(scene, shared.gpu.limits, memory_budget)
        self.shared = shared
        self.scene = scene
        self.version = scene.version
        self.light_cutoff = light_cutoff
        # Class name -> semantic id; names it does not cover are numbered after it.
        self.semantic_classes = dict(semantic_classes or {})
        device = shared.device
        self.frame_buffer = create_buffer(
            device, "frame uniforms", BufferUsage.STORAGE | BufferUsage.COPY_DST, size=FRAME.size
        )
        self.environment_buffer = create_buffer(
            device,
            "environment uniforms",
            BufferUsage.STORAGE | BufferUsage.COPY_DST,
            data=ENVIRONMENT.zeros(),
        )
        self.environment: GpuEnvironment = shared.black_environment
        self._environment_generation = 0
        storage = BufferUsage.STORAGE | BufferUsage.COPY_DST
        self.light_buffer = GrowableBuffer(device, "lights", storage, LIGHT.size * 16)
        self.instance_buffer = GrowableBuffer(device, "instances", storage, INSTANCE.size * 16)
        self.shadow_buffer = GrowableBuffer(device, "shadows", storage, SHADOW.size * 4)
        self.shadow_view_buffer = GrowableBuffer(
            device, "shadow views", storage, SHADOW_VIEW.size * 8
        )
        self.shadow_maps: ShadowMaps = shared.no_shadow_maps
        # The tiles the shadow-map pass draws this frame (render/shadows.py).
        self.shadow_layers: list[ShadowLayer] = []
        self.shadow_aov_light = SHADOW_NONE  # whose visibility the shadow AOV shows
        self.group_buffer = GrowableBuffer(device, "draw groups", storage, DRAW_GROUP.size * 16)
        self.geometry = GeometryStore(device, scene, deformed_nodes(scene))
        self.deformer = Deformer(shared, scene, self.geometry) if self.geometry.deformed else None
        self._upload_materials()
        self.light_count = self.directional_count = self.point_count = self.spot_count = 0
        self.lights_array = LIGHT.zeros(0)
        self._lights_dirty = False
        self.packed_lights: list[Light] = []  # the lights in GPU order
        self.update_lights()
        self._previous_models: np.ndarray | None = None
        self._static_draws: StaticDraws | None = None
        # The deformed nodes' primitive poses (bounds, handedness), counted up at each upload.
        self.poses: dict[int, list[PrimitivePose]] = {}
        self.pose_generation = 0
        self._moved_meshes: dict[int, int] = {}  # mesh -> update_positions calls
        self._posed: dict[tuple[int, int], np.ndarray] = {}  # read back for this pose
        self.emissive_buffer = GrowableBuffer(
            device, "emissive triangles", storage, EMISSIVE_TRIANGLE.size * 16
        )
        self.emissive_count = 0
        self.environment_uniforms = ENVIRONMENT.zeros()
        self._bvh: SceneBvh | None = None
        # Bound where a table is absent: no BVH yet, no deformed vertices.
        self.empty_storage = create_buffer(device, "empty storage", storage, size=256)
        self.update_transforms()
        self._bind_generation: tuple[int, ...] = ()
        self.bind_group: Any = None
        self.caster_bind_group: Any = None  # the same, with empty shadow maps
        self._rebind()

    # --- upload ------------------------------------------------------------------------------
    def _upload_materials(self) -> None:
        scene = self.scene
        self.materials = [*list(scene.materials), DEFAULT_MATERIAL]
        self.default_material = len(self.materials) - 1

        def request(name: str, ref: TextureRef) -> TextureRequest:
            tex = scene.textures[ref.texture]
            return TextureRequest.of(tex.image, name in SRGB_TEXTURES, tex.sampler)

        self.textures = MaterialTextures(
            self.shared, scene, [request(n, r) for n, r in used_textures(self.materials)]
        )
        self.material_buffer = create_buffer(
            self.shared.device,
            "materials",
            BufferUsage.STORAGE | BufferUsage.COPY_SRC,
            data=np.concatenate(
                [
                    pack_material(m, lambda n, r: self.textures.location[request(n, r)])[None]
                    for m in self.materials
                ]
            ),
        )

    @property
    def textures_bytes(self) -> int:
        return self.textures.bytes

    @property
    def vertex_count(self) -> int:
        return self.geometry.vertex_count

    @property
    def index_count(self) -> int:
        return self.geometry.index_count

    # --- dynamic data ------------------------------------------------------------------------
    def update_lights(self) -> None:
        """Re-read the scene's lights (positions, colours, count); never rebuilds pipelines."""
        self.set_lights(self.scene.light_instances())

    def set_lights(self, lights: list[LightInstance]) -> None:
        self.set_packed_lights(pack_lights(lights, self.light_cutoff), [lt for lt, _ in lights])

    def set_packed_lights(self, packed: np.ndarray, lights: Sequence[Light]) -> None:
        """A packed ``Light`` array (render/lighting.py pack_light_arrays) of ``lights``, in
        their order before packing; uploaded with the frame (or the shadows)."""
        self._lights_dirty = True
        self.light_count = len(packed)
        self.directional_count, self.point_count, self.spot_count = kind_counts(packed)
        self.lights_array = packed
        self.light_order = packed_order(lights).tolist()  # packed index -> index in ``lights``
        self.packed_lights = [lights[i] for i in self.light_order]

    def set_shadows(
        self,
        maps: ShadowMaps,
        light_shadow: np.ndarray,
        params: np.ndarray,
        views: np.ndarray,
        layers: list[ShadowLayer],
        aov_light: int = SHADOW_NONE,
    ) -> None:
        """The frame's shadows (render/shadows.py): which record each light reads
        (``Light.shadow``), the records and views, the maps, the tiles to draw, and the
        packed light the shadow AOV shows (SHADOW_NONE: the strongest at each pixel)."""
        if not np.array_equal(self.lights_array["shadow"], light_shadow):
            self.lights_array["shadow"] = light_shadow
            self._lights_dirty = True
        self.shadow_buffer.write(params if len(params) else SHADOW.zeros(1))
        self.shadow_view_buffer.write(views if len(views) else SHADOW_VIEW.zeros(1))
        self.shadow_maps = maps
        self.shadow_layers = layers
        self.shadow_aov_light = aov_light

    @property
    def local_light_count(self) -> int:
        return self.light_count - self.directional_count

    def update_transforms(self) -> None:
        """Re-read node transforms into the instance table and rebuild the draw groups; the
        previous transforms become each instance's ``previous_model``. A new pose of skins and
        morph targets is uploaded too, and applied by the next :meth:`deform`."""
        self.flat: FlatScene = flatten(self.scene)
        self.transforms_version = self.scene.transforms_version
        if self.deformer is not None:
            self.poses = self.deformer.pose()
            self.pose_generation += 1
            self._posed = {}
        table = build_instances(
            self.scene,
            self.flat,
            self.geometry,
            self.materials,
            self.default_material,
            node_semantic_ids(
                self.scene, class_table(self.scene, self.semantic_classes), self.flat
            ),
            self.poses,
        )
        records = table.records
        if self._previous_models is not None and len(self._previous_models) == len(records):
            records["previous_model"] = self._previous_models
        self._previous_models = records["model"].copy()
        self.table: InstanceTable = table
        self.instances = records
        # Instances whose transform changed: the velocity pass draws only their groups; with
        # them the deformed nodes once a pose is in the vertex store (the next deform keeps it
        # as their previous vertices).
        self.moving = np.any(records["model"] != records["previous_model"], axis=(1, 2))
        if self.deformer is not None and self.deformer.deformed_once:
            posed = np.isin(records["node"], self.deformer.nodes)
            records["flags"][posed] |= DEFORMED_MOTION
            self.moving |= posed
        self.instance_buffer.write(records if len(records) else INSTANCE.zeros(1))
        self._transforms_updated = True
        self.group_buffer.write(table.groups.records())
        self.bounds = _union(records, self.table.columns["index_count"] > 0)
        self._items: list[DrawItem] | None = None
        triangles = table.columns["index_count"] // 3
        # Triangles drawn (every instance's): the visibility ids; and the compute rasteriser's
        # workgroups (64 triangles each) when every instance is drawn.
        self.triangle_count = int(triangles.sum())
        self.raster_chunks = int((-(-triangles // 64)).sum())
        # A pose change rarely changes the groups (only a transform that starts or stops
        # mirroring does): keep the static draw lists then, instead of new buffers per frame.
        old = self._static_draws
        if old is not None and old.direct.groups.same_as(table.groups):
            table.groups = old.direct.groups
        else:
            if old is not None:
                old.release()
            self._static_draws = StaticDraws(
                self.shared.device, self.shared.draw_layout, table.groups
            )
        self.transparent_draws: list[DrawItem] = table.transparent_items()
        self._update_emissive()

    def deform(self, encoder: Any, timer: GpuTimer | None = None, again: bool = False) -> bool:
        """Encode the deformation of skinned and morphed meshes into the vertex store when the
        pose changed since the last one, or ``again`` (timed as node ``deform``); returns
        whether it did. The BVH then refits to the new pose on its next update."""
        deformed = self.deformer is not None and self.deformer.encode(encoder, timer, again)
        if deformed and self._bvh is not None:
            self._bvh.mark_moved_vertices()
        return deformed

    def vertex_positions(self, node: int, mesh: int, primitive: int) -> np.ndarray:
        """Object-space positions of the vertices ``node`` draws for a primitive of ``mesh``:
        the mesh's own, or a deformed node's current pose, read back from the vertex store
        once per pose. For CPU work on the posed surface: the emissive-triangle table and the
        per-triangle sort of transparency."""
        if node not in self.geometry.deformed:
            return self.scene.meshes[mesh].primitives[primitive].positions
        if (node, primitive) not in self._posed:
            device = self.shared.device
            if not self._posed:
                # The first read of this pose: deform now, as a frame being encoded holds its
                # deformation until it is submitted (it then writes the same vertices again).
                encoder = device.create_command_encoder(label="deform for read-back")
                self.deform(encoder, again=True)
                device.queue.submit([encoder.finish()])
            r = self.geometry.deformed[node][primitive]
            raw = device.queue.read_buffer(
                self.geometry.position_buffer,
                r.base_vertex * VERTEX_POSITION.size,
                max(r.vertex_count, 1) * VERTEX_POSITION.size,
            )
            positions = np.frombuffer(raw, VERTEX_POSITION.dtype)[: r.vertex_count]["position"]
            self._posed[node, primitive] = positions.copy()
        return self._posed[node, primitive]

    @property
    def moving_groups(self) -> np.ndarray:
        """(G,) bool: the draw groups with an instance whose transform changed."""
        out = np.zeros(len(self.groups), bool)
        out[self.groups.group_of[self.moving]] = True
        return out

    @property
    def groups(self) -> DrawGroups:
        """The draw groups: instances of one primitive, material and pipeline state."""
        return self.table.groups

    @property
    def draws(self) -> list[DrawItem]:
        """One item per instance, sorted by pipeline state, then material."""
        if self._items is None:
            self._items = self.table.items()
        return self._items

    @property
    def static_draws(self) -> StaticDraws:
        assert self._static_draws is not None
        return self._static_draws

    @property
    def has_transparency(self) -> bool:
        """Whether any draw needs the transparent pass (alpha BLEND or transmission)."""
        return bool(self.transparent_draws)

    @property
    def has_transmission(self) -> bool:
        return any(d.transmissive for d in self.transparent_draws)

    @property
    def has_layered(self) -> bool:
        """Whether an opaque draw group has lobes the G-buffer does not hold (deferred
        techniques then shade those again in a forward pass)."""
        return any(d.layered and not d.transparent for d in self.groups.items)

    def _update_emissive(self) -> None:
        """The emissive-triangle table for light sampling: every triangle of an instance with
        an emissive material, chosen in proportion to its world area (a skinned or morphed
        instance's in its current pose) times the luminance of the material's emissive factor
        (textures are not weighed in)."""
        entries, weights = [], []
        glow = np.array(
            [
                float(np.asarray(m.emissive_factor, float) @ (0.2126, 0.7152, 0.0722))
                * m.emissive_strength
                for m in self.materials
            ]
        )
        records = self.instances
        emissive = (
            np.nonzero((glow[records["material"]] > 0.0) & (records["index_count"] >= 3))[0]
            if len(records)
            else np.zeros(0, np.int64)
        )
        for index in emissive:
            rec = records[index]
            luminance = glow[int(rec["material"])]
            mesh, primitive = int(rec["mesh"]), int(rec["primitive"])
            prim = self.scene.meshes[mesh].primitives[primitive]
            world = rec["model"].astype(np.float64).T  # stored column-major
            local = self.vertex_positions(int(rec["node"]), mesh, primitive)
            p = local.astype(np.float64) @ world[:3, :3].T + world[:3, 3]
            tri = prim.indices.reshape(-1, 3)
            area = 0.5 * np.linalg.norm(
                np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]), axis=1
            )
            entries.append(np.stack([np.full(len(tri), index), np.arange(len(tri))], 1))
            weights.append(area * luminance)
        table = EMISSIVE_TRIANGLE.zeros(0)
        if entries:
            w = np.concatenate(weights)
            ids = np.concatenate(entries)
            keep = w > 0.0
            w, ids = w[keep], ids[keep]
            if len(w):
                table = EMISSIVE_TRIANGLE.zeros(len(w))
                table["instance"] = ids[:, 0]
                table["triangle"] = ids[:, 1]
                table["pdf"] = w / w.sum()
                cdf = np.cumsum(w) / w.sum()
                cdf[-1] = 1.0
                table["cdf"] = cdf
        self.emissive_count = len(table)
        # Light sampling picks a triangle with probability area * luminance / emissive_total.
        self.emissive_total = float(np.sum(np.concatenate(weights))) if entries else 0.0
        self.emissive_table = table
        self.emissive_buffer.write(table if len(table) else EMISSIVE_TRIANGLE.zeros(1))

    # --- ray tracing ------------------------------------------------------------------------
    @property
    def bvh(self) -> SceneBvh:
        """The scene's BVH (made on first use; built on the GPU by :meth:`update_bvh`)."""
        if self._bvh is None:
            self._bvh = SceneBvh(self)
        return self._bvh

    def update_bvh(self, encoder: Any, timer: Any = None) -> None:
        """Encode the BVH work of a frame that traces rays (bottom levels once, refit after
        moved vertices, the top level every frame) and bind the result in group 0."""
        self.bvh.update(encoder, timer)
        self._rebind()

    def update_positions(self, mesh: int, primitive: int, positions: np.ndarray) -> None:
        """Move the vertices of one primitive in place (same count, same triangles): the
        vertex store is rewritten and the BVH refits on its next update. Primitives stored
        once for sharing its arrays (geometry.py array_identity) move with it."""
        drawn_by = [n for n in self.geometry.deformed if self.scene.nodes[n].mesh == mesh]
        if drawn_by:
            raise ValueError(
                f"mesh {mesh} is skinned or morphed (node {drawn_by[0]}): its vertices follow "
                "the pose"
            )
        r = self.geometry.ranges[mesh][primitive]
        prim = self.scene.meshes[mesh].primitives[primitive]
        positions = np.asarray(positions, np.float32)
        if positions.shape != (prim.vertex_count, 3):
            raise ValueError(f"positions must be ({prim.vertex_count}, 3), not {positions.shape}")
        self.shared.device.queue.write_buffer(
            self.geometry.position_buffer, r.base_vertex * 12, positions.tobytes()
        )
        if self._bvh is not None:
            self._bvh.mark_moved_vertices()
        self._moved_meshes[mesh] = self._moved_meshes.get(mesh, 0) + 1

    def vertex_versions(self) -> np.ndarray:
        """Per instance, a number that changes whenever its vertices do: the pose generation
        of skinned and morphed nodes, else how often its mesh's vertices were moved (cached
        shadow maps are redrawn when their casters' versions change)."""
        records = self.instances
        versions = np.zeros(len(records), np.uint32)
        for mesh, count in self._moved_meshes.items():
            versions[records["mesh"] == mesh] = count
        if self.geometry.deformed:
            posed = np.isin(records["node"], list(self.geometry.deformed))
            versions[posed] = self.pose_generation
        return versions

    def release(self) -> None:
        """Free this upload's buffers and textures now, not when it is collected (a renderer
        does before uploading another scene, so two large scenes never coexist)."""
        g = self.geometry
        owned = [
            self.frame_buffer,
            self.environment_buffer,
            self.light_buffer.buffer,
            self.instance_buffer.buffer,
            self.group_buffer.buffer,
            self.material_buffer,
            g.position_buffer,
            g.attribute_buffer,
            g.index_buffer,
            *self.textures.arrays,
            self.emissive_buffer.buffer,
            self.empty_storage,
        ]
        if self._bvh is not None:
            self._bvh.release()
        if self.deformer is not None:
            self.deformer.release()
        for obj in owned:
            obj.destroy()
        self.static_draws.release()

    def begin_frame(self, *, at_rest: bool = False) -> None:
        """Before drawing a frame: transforms not updated since the last frame (every one, with
        ``at_rest``) are at rest, so their previous_model becomes their model (a motion is
        reported for one frame)."""
        if (at_rest or not self._transforms_updated) and self.moving.any():
            self.instances["previous_model"] = self.instances["model"]
            self.instance_buffer.write(self.instances)
            self.moving = np.zeros(len(self.instances), bool)

    def end_frame(self) -> None:
        """A frame was drawn with the transforms as they are."""
        self._transforms_updated = False

    def set_environment(self, environment: GpuEnvironment, uniforms: np.ndarray) -> None:
        """Light the scene with precomputed environment maps (render/environment_maps.py);
        ``uniforms`` is the frame's EnvironmentUniforms record."""
        if environment is not self.environment:
            self.environment = environment
            self._environment_generation += 1
        self.environment_uniforms = uniforms.copy()
        self.shared.device.queue.write_buffer(self.environment_buffer, 0, uniforms.tobytes())

    def _rebind(self) -> None:
        if self._lights_dirty:
            self.light_buffer.write(self.lights_array)
            self._lights_dirty = False
        bvh = self._bvh
        generation = (
            self.light_buffer.generation,
            self.instance_buffer.generation,
            self.group_buffer.generation,
            self._environment_generation,
            self.shadow_buffer.generation,
            self.shadow_view_buffer.generation,
            self.shadow_maps.generation,
            self.emissive_buffer.generation,
            -1 if bvh is None else bvh.generation,
        )
        if generation == self._bind_generation:
            return
        self._bind_generation = generation
        self.bind_group = self._bind(self.shadow_maps)
        self.caster_bind_group = self._bind(self.shared.no_shadow_maps)

    def _bind(self, maps: ShadowMaps) -> Any:
        shared, g = self.shared, self.geometry
        resources = [
            self.frame_buffer,
            self.light_buffer.buffer,
            self.instance_buffer.buffer,
            self.group_buffer.buffer,
            self.material_buffer,
            g.position_buffer,
            g.attribute_buffer,
            g.index_buffer,
            self.empty_storage if self.deformer is None else self.deformer.previous_positions,
            shared.dfg_lut.create_view(),
            shared.sheen_lut.create_view(),
            shared.clamp_sampler,
            self.environment_buffer,
            self.environment.irradiance_view,
            self.environment.prefiltered_view,
            self.environment.aerial_view or shared.black_environment.aerial_view,
            *self.textures.views,
            *self.textures.samplers,
            self.shadow_buffer.buffer,
            self.shadow_view_buffer.buffer,
            maps.views["cascades"],
            maps.views["atlas"],
            shared.shadow_sampler,
            *self.bvh_bindings(),
            self.emissive_buffer.buffer,
        ]
        return bind_group(shared.device, shared.scene_layout, "scene (group 0)", resources)

    def bvh_bindings(self) -> list[Any]:
        bvh = self._bvh
        if bvh is None:
            return [self.empty_storage] * 4
        return [bvh.blas_nodes, bvh.triangles, bvh.instance_blas, bvh.tlas_nodes]

    def write_frame(
        self, *, exposure: float, frame_index: int = 0, time: float = 0.0
    ) -> np.ndarray:
        """Upload the frame constants; returns them (numpy record) for reference and tests."""
        self._rebind()
        u = FRAME.zeros()
        u["exposure"] = exposure
        u["frame_index"] = frame_index
        u["time"] = time
        u["light_cutoff"] = self.light_cutoff
        u["light_count"] = self.light_count
        u["directional_count"] = self.directional_count
        u["point_count"] = self.point_count
        u["spot_count"] = self.spot_count
        u["instance_count"] = len(self.instances)
        self.shared.device.queue.write_buffer(self.frame_buffer, 0, u.tobytes())
        return u


def _union(records: np.ndarray, drawn: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """World AABB of the drawn instances' boxes (None when nothing is drawn)."""
    if not drawn.any():
        return None
    lo = records["bounds_min"][drawn].min(axis=0).astype(np.float64)
    hi = records["bounds_max"][drawn].max(axis=0).astype(np.float64)
    return lo, hi
