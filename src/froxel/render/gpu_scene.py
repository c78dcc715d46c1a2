"""A Scene uploaded to the GPU: geometry in shared vertex/index buffers, materials, textures,
objects and lights in storage buffers, and the group-0 bind group every pass uses.

Uploading happens once per scene version; per frame only the view uniforms change, and lights or
transforms when asked (they never rebuild pipelines).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from froxel.gpu.layouts import CONSTANTS, ENVIRONMENT, FRAME, LIGHT, MATERIAL, OBJECT, write_matrix
from froxel.gpu.resources import BufferUsage, GrowableBuffer, create_buffer, upload_rgba8
from froxel.render.ibl import GpuEnvironment
from froxel.render.mesh_draw import MaterialState
from froxel.render.shared import ATTRIBUTE_FLOATS, MATERIAL_TEXTURES, SRGB_TEXTURES, SharedResources
from froxel.scene.camera import orthonormalize, projection
from froxel.scene.transforms import normal_matrix
from froxel.scene.types import (
    DEFAULT_MATERIAL,
    AlphaMode,
    CameraView,
    Light,
    LightType,
    Material,
    Primitive,
    Scene,
    TextureRef,
)

_LIGHT_KIND = {
    LightType.DIRECTIONAL: CONSTANTS["LIGHT_DIRECTIONAL"],
    LightType.POINT: CONSTANTS["LIGHT_POINT"],
    LightType.SPOT: CONSTANTS["LIGHT_SPOT"],
}
_ALPHA_MODE = {
    AlphaMode.OPAQUE: CONSTANTS["ALPHA_OPAQUE"],
    AlphaMode.MASK: CONSTANTS["ALPHA_MASK"],
    AlphaMode.BLEND: CONSTANTS["ALPHA_BLEND"],
}


@dataclass(frozen=True)
class DrawItem:
    first_index: int
    index_count: int
    base_vertex: int
    object: int
    material: int
    state: MaterialState
    blend: bool  # alpha mode BLEND (drawn as opaque until transparency lands)


def light_influence_radius(light: Light, cutoff_lux: float) -> float:
    """The distance beyond which a point or spot light adds nothing: its glTF range, or where
    its illuminance (brightest channel) falls to ``cutoff_lux`` (docs/shading.md)."""
    if light.type == LightType.DIRECTIONAL:
        return math.inf
    if light.range is not None and light.range > 0:
        return float(light.range)
    peak = light.intensity * max(light.color)
    if cutoff_lux <= 0 or peak <= 0:
        return math.inf if peak > 0 else 0.0
    return math.sqrt(peak / cutoff_lux)


def pack_lights(lights: list[tuple[Light, np.ndarray]], cutoff_lux: float) -> np.ndarray:
    """Lights in world space as the GPU ``Light`` array: directional, then point, then spot
    lights (culling skips the directional ones; light volumes draw one proxy per kind).
    Vectorised: tens of thousands of lights are packed every frame when they move."""
    order = {LightType.DIRECTIONAL: 0, LightType.POINT: 1, LightType.SPOT: 2}
    ordered = sorted(lights, key=lambda lw: order[lw[0].type])
    out = LIGHT.zeros(len(ordered))
    if not ordered:
        return out
    worlds = np.stack([w for _, w in ordered])
    direction = -worlds[:, :3, 2]
    norm = np.linalg.norm(direction, axis=1, keepdims=True)
    direction = np.where(norm > 0, direction / np.where(norm > 0, norm, 1.0), [0.0, 0.0, -1.0])
    cos_outer = np.cos([lt.outer_cone_angle for lt, _ in ordered])
    cos_inner = np.cos([lt.inner_cone_angle for lt, _ in ordered])
    scale = 1.0 / np.maximum(cos_inner - cos_outer, 0.001)
    out["position"] = worlds[:, :3, 3]
    out["range"] = [lt.range if lt.range and lt.range > 0 else 0.0 for lt, _ in ordered]
    out["direction"] = direction
    out["kind"] = [_LIGHT_KIND[lt.type] for lt, _ in ordered]
    out["color"] = [lt.color for lt, _ in ordered]
    out["intensity"] = [lt.intensity for lt, _ in ordered]
    out["spot_scale"] = scale
    out["spot_offset"] = -cos_outer * scale
    out["influence_radius"] = np.minimum(
        [light_influence_radius(lt, cutoff_lux) for lt, _ in ordered], 3.0e38
    )
    return out


def pack_material(m: Material) -> np.ndarray:
    out = MATERIAL.zeros()
    out["base_color_factor"] = m.base_color_factor
    out["emissive"] = np.asarray(m.emissive_factor, float) * m.emissive_strength
    out["metallic"] = m.metallic_factor
    out["roughness"] = m.roughness_factor
    out["normal_scale"] = m.normal_texture.scale if m.normal_texture else 1.0
    out["occlusion_strength"] = m.occlusion_texture.scale if m.occlusion_texture else 1.0
    out["alpha_cutoff"] = m.alpha_cutoff
    out["alpha_mode"] = _ALPHA_MODE[m.alpha_mode]
    mask = 0
    for slot, name in enumerate(MATERIAL_TEXTURES):
        ref = _texture_ref(m, name)
        if ref is None:
            out["uv"][slot]["row0"] = (1.0, 0.0, 0.0)
            out["uv"][slot]["row1"] = (0.0, 1.0, 0.0)
            continue
        mask |= 1 << slot
        out["uv"][slot]["row0"] = ref.transform[0]
        out["uv"][slot]["row1"] = ref.transform[1]
        out["uv"][slot]["texcoord"] = ref.texcoord
    out["texture_mask"] = mask
    return out


def _texture_ref(m: Material, name: str) -> TextureRef | None:
    ref: TextureRef | None = getattr(m, f"{name}_texture")
    return ref


def vertex_attributes(prim: Primitive) -> np.ndarray:
    """The interleaved attribute stream (normal, tangent, uv0, uv1, colour) of a primitive."""
    n = prim.vertex_count
    out = np.zeros((n, ATTRIBUTE_FLOATS), dtype=np.float32)
    if prim.normals is not None:
        out[:, 0:3] = prim.normals
    if prim.tangents is not None:
        out[:, 3:7] = prim.tangents
    for i, uv in enumerate(prim.texcoords[:2]):
        out[:, 7 + 2 * i : 9 + 2 * i] = uv
    out[:, 11:15] = prim.colors if prim.colors is not None else 1.0
    return out


class GpuScene:
    """The GPU copy of a Scene. Build with ``GpuScene(shared, scene)``."""

    def __init__(
        self, shared: SharedResources, scene: Scene, *, light_cutoff: float = 1e-4
    ) -> None:
        self.shared = shared
        self.scene = scene
        self.version = scene.version
        self.light_cutoff = light_cutoff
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
        self.object_buffer = GrowableBuffer(device, "objects", storage, OBJECT.size * 16)
        self._upload_geometry_and_materials()
        self.light_count = 0
        self.directional_count = 0
        self.update_lights()
        self.update_transforms()
        self._bind_generation: tuple[int, int, int] = (-1, -1, -1)
        self.bind_group: Any = None
        self._rebind()

    # --- upload ------------------------------------------------------------------------------
    def _upload_geometry_and_materials(self) -> None:
        scene, device = self.scene, self.shared.device
        materials = [*list(scene.materials), DEFAULT_MATERIAL]
        self.default_material = len(materials) - 1
        positions, attributes, indices = [], [], []
        self._ranges: list[list[tuple[int, int, int, int]]] = []  # per mesh, per primitive
        vertex_base = index_base = 0
        for mesh in scene.meshes:
            ranges = []
            for prim in mesh.primitives:
                positions.append(prim.positions.astype(np.float32))
                attributes.append(vertex_attributes(prim))
                indices.append(prim.indices.astype(np.uint32))
                material = self.default_material if prim.material is None else prim.material
                ranges.append((index_base, prim.indices.size, vertex_base, material))
                vertex_base += prim.vertex_count
                index_base += prim.indices.size
            self._ranges.append(ranges)
        self.vertex_count, self.index_count = vertex_base, index_base

        def concat(parts: list[np.ndarray], width: int, dtype: Any) -> np.ndarray:
            return np.concatenate(parts) if parts else np.zeros((0, width), dtype)

        vb = BufferUsage.VERTEX
        self.position_buffer = create_buffer(
            device, "positions", vb, data=concat(positions, 3, np.float32)
        )
        self.attribute_buffer = create_buffer(
            device, "vertex attributes", vb, data=concat(attributes, ATTRIBUTE_FLOATS, np.float32)
        )
        self.index_buffer = create_buffer(
            device, "indices", BufferUsage.INDEX, data=concat(indices, 1, np.uint32).ravel()
        )
        self.materials = materials
        self.material_buffer = create_buffer(
            device,
            "materials",
            BufferUsage.STORAGE,
            data=np.concatenate([pack_material(m)[None] for m in materials]),
        )
        self._upload_textures()

    def _upload_textures(self) -> None:
        scene, shared = self.scene, self.shared
        cache: dict[tuple[int, bool], Any] = {}
        self.textures_bytes = 0
        self.material_bind_groups = []
        for m in self.materials:
            entries = []
            for slot, name in enumerate(MATERIAL_TEXTURES):
                ref = _texture_ref(m, name)
                if ref is None:
                    view = shared.default_textures[name].create_view()
                    sampler = shared.clamp_sampler
                else:
                    tex = scene.textures[ref.texture]
                    key = (tex.image, name in SRGB_TEXTURES)
                    if key not in cache:
                        image = scene.images[tex.image]
                        cache[key] = upload_rgba8(
                            shared.device,
                            shared.mips,
                            image.pixels,
                            srgb=key[1],
                            label=image.name or f"image {key}",
                        )
                        self.textures_bytes += int(image.pixels.nbytes * 4 / 3)
                    view = cache[key].create_view()
                    sampler = shared.sampler(tex.sampler)
                entries += [
                    {"binding": 2 * slot, "resource": view},
                    {"binding": 2 * slot + 1, "resource": sampler},
                ]
            self.material_bind_groups.append(
                shared.device.create_bind_group(layout=shared.material_layout, entries=entries)
            )
        self._gpu_textures = cache

    # --- dynamic data ------------------------------------------------------------------------
    def update_lights(self) -> None:
        """Re-read the scene's lights (positions, colours, count); never rebuilds pipelines."""
        lights = self.scene.light_instances()
        self.set_lights(lights)

    def set_lights(self, lights: list[tuple[Light, np.ndarray]]) -> None:
        packed = pack_lights(lights, self.light_cutoff)
        self.light_buffer.write(packed)
        self.light_count = len(packed)
        self.directional_count = int(np.sum(packed["kind"] == CONSTANTS["LIGHT_DIRECTIONAL"]))
        self.point_count = int(np.sum(packed["kind"] == CONSTANTS["LIGHT_POINT"]))
        self.spot_count = int(np.sum(packed["kind"] == CONSTANTS["LIGHT_SPOT"]))
        self.lights_array = packed

    def update_transforms(self) -> None:
        """Re-read node transforms into the object buffer and rebuild the draw list."""
        draws: list[DrawItem] = []
        objects = []
        for inst in self.scene.mesh_instances():
            mesh_index = self.scene.nodes[inst.node].mesh
            assert mesh_index is not None
            mirrored = bool(np.linalg.det(inst.world[:3, :3]) < 0)
            for first, count, base, material in self._ranges[mesh_index]:
                obj = OBJECT.zeros()
                obj["model"] = write_matrix(inst.world)
                obj["normal_matrix"] = write_matrix(normal_matrix(inst.world))
                obj["material"] = material
                obj["mirrored"] = int(mirrored)
                objects.append(obj)
                m = self.materials[material]
                state = MaterialState(m.double_sided, mirrored, m.alpha_mode == AlphaMode.MASK)
                draws.append(
                    DrawItem(
                        first,
                        count,
                        base,
                        len(objects) - 1,
                        material,
                        state,
                        m.alpha_mode == AlphaMode.BLEND,
                    )
                )
        data = np.stack(objects) if objects else OBJECT.zeros(1)
        self.object_buffer.write(data)
        self.bounds = self.scene.bounds()
        draws.sort(
            key=lambda d: (d.state.double_sided, d.state.mirrored, d.state.masked, d.material)
        )
        self.draws = draws

    def set_environment(self, environment: GpuEnvironment, uniforms: np.ndarray) -> None:
        """Light the scene with precomputed environment maps (render/ibl.py); ``uniforms`` is
        the frame's EnvironmentUniforms record."""
        if environment is not self.environment:
            self.environment = environment
            self._environment_generation += 1
        self.shared.device.queue.write_buffer(self.environment_buffer, 0, uniforms.tobytes())

    def _rebind(self) -> None:
        generation = (
            self.light_buffer.generation,
            self.object_buffer.generation,
            self._environment_generation,
        )
        if generation == self._bind_generation:
            return
        self._bind_generation = generation
        self.bind_group = self.shared.device.create_bind_group(
            layout=self.shared.scene_layout,
            entries=[
                {"binding": 0, "resource": {"buffer": self.frame_buffer}},
                {"binding": 1, "resource": {"buffer": self.light_buffer.buffer}},
                {"binding": 2, "resource": {"buffer": self.object_buffer.buffer}},
                {"binding": 3, "resource": {"buffer": self.material_buffer}},
                {"binding": 4, "resource": self.shared.dfg_lut.create_view()},
                {"binding": 5, "resource": self.shared.clamp_sampler},
                {"binding": 6, "resource": {"buffer": self.environment_buffer}},
                {"binding": 7, "resource": self.environment.irradiance_view},
                {"binding": 8, "resource": self.environment.prefiltered_view},
            ],
        )

    def write_frame(
        self,
        camera: CameraView,
        size: tuple[int, int],
        *,
        exposure: float,
        frame_index: int = 0,
        time: float = 0.0,
    ) -> np.ndarray:
        """Upload the per-view uniforms; returns them (numpy record) for reference and tests."""
        self._rebind()
        w, h = size
        world = orthonormalize(camera.world)
        view = np.linalg.inv(world)
        proj = projection(camera.camera, w / h)
        view_proj = proj @ view
        u = FRAME.zeros()
        u["view"] = write_matrix(view)
        u["proj"] = write_matrix(proj)
        u["view_proj"] = write_matrix(view_proj)
        u["inv_view"] = write_matrix(world)
        u["inv_proj"] = write_matrix(np.linalg.inv(proj))
        u["inv_view_proj"] = write_matrix(np.linalg.inv(view_proj))
        u["camera_position"] = world[:3, 3]
        u["exposure"] = exposure
        u["viewport"] = (w, h, 1.0 / w, 1.0 / h)
        u["near"] = camera.camera.znear
        far = camera.camera.zfar
        u["far"] = 0.0 if far is None else far
        u["orthographic"] = int(camera.camera.type == "orthographic")
        u["frame_index"] = frame_index
        u["light_count"] = self.light_count
        u["directional_count"] = self.directional_count
        u["time"] = time
        u["light_cutoff"] = self.light_cutoff
        self.shared.device.queue.write_buffer(self.frame_buffer, 0, u.tobytes())
        return u
