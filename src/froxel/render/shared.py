"""Per-device resources every renderer shares: bind group layouts of the scene (group 0) and
materials (group 2), the vertex layout, samplers, default textures, the split-sum LUT (cached on
disk, render/ibl.py) and the black "no environment" maps."""

from __future__ import annotations

from dataclasses import astuple
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.gpu.context import GpuContext
from froxel.gpu.pipelines import ALL_STAGES, ShaderStage, create_bind_group_layout
from froxel.gpu.resources import MipGenerator, upload_rgba8
from froxel.gpu.shaders import ShaderCache
from froxel.scene.types import Sampler

if TYPE_CHECKING:
    from froxel.render.ibl import GpuEnvironment

# Vertex buffers: 0 = positions, 1 = the other attributes, interleaved.
POSITION_STRIDE = 12
ATTRIBUTE_FLOATS = 15  # normal 3, tangent 4, uv0 2, uv1 2, color 4
MESH_VERTEX_BUFFERS = [
    {
        "array_stride": POSITION_STRIDE,
        "step_mode": "vertex",
        "attributes": [{"format": "float32x3", "offset": 0, "shader_location": 0}],
    },
    {
        "array_stride": ATTRIBUTE_FLOATS * 4,
        "step_mode": "vertex",
        "attributes": [
            {"format": "float32x3", "offset": 0, "shader_location": 1},
            {"format": "float32x4", "offset": 12, "shader_location": 2},
            {"format": "float32x2", "offset": 28, "shader_location": 3},
            {"format": "float32x2", "offset": 36, "shader_location": 4},
            {"format": "float32x4", "offset": 44, "shader_location": 5},
        ],
    },
]

MATERIAL_TEXTURES = ("base_color", "metallic_roughness", "normal", "occlusion", "emissive")
SRGB_TEXTURES = frozenset({"base_color", "emissive"})

DFG_LUT_SIZE = 128


def _storage(binding: int, read_only: bool = True) -> dict[str, Any]:
    # Vertex shaders may not write storage buffers.
    visibility = ALL_STAGES if read_only else ShaderStage.FRAGMENT | ShaderStage.COMPUTE
    kind = "read-only-storage" if read_only else "storage"
    return {"binding": binding, "visibility": visibility, "buffer": {"type": kind}}


def _texture(binding: int, sample_type: str = "float", dimension: str = "2d") -> dict[str, Any]:
    return {
        "binding": binding,
        "visibility": ShaderStage.FRAGMENT | ShaderStage.COMPUTE,
        "texture": {"sample_type": sample_type, "view_dimension": dimension},
    }


def _sampler(binding: int) -> dict[str, Any]:
    return {
        "binding": binding,
        "visibility": ShaderStage.FRAGMENT | ShaderStage.COMPUTE,
        "sampler": {"type": "filtering"},
    }


class SharedResources:
    """Built once per GPU context and reused by every renderer and pass on it."""

    def __init__(self, gpu: GpuContext) -> None:
        self.gpu = gpu
        self.device = gpu.device
        self.shaders = ShaderCache(self.device)
        self.mips = MipGenerator(self.device, self.shaders)
        self.scene_layout = create_bind_group_layout(
            self.device,
            "scene (group 0)",
            [
                # Constant blocks are read-only storage, never uniform buffers (see
                # render/graph.py SlotKind.UNIFORM: lavapipe leaks shaders that branch on those).
                _storage(0),
                _storage(1),
                _storage(2),
                _storage(3),
                _texture(4),
                _sampler(5),
                _storage(6),  # environment (image-based lighting, background)
                _texture(7, dimension="cube"),  # irradiance
                _texture(8, dimension="cube"),  # prefiltered radiance
            ],
        )
        self.material_layout = create_bind_group_layout(
            self.device,
            "material (group 2)",
            [
                e
                for i in range(len(MATERIAL_TEXTURES))
                for e in (_texture(2 * i), _sampler(2 * i + 1))
            ],
        )
        self.empty_layout = create_bind_group_layout(self.device, "empty", [])
        self.empty_bind_group = self.device.create_bind_group(layout=self.empty_layout, entries=[])
        self._samplers: dict[tuple[Any, ...], Any] = {}
        self._software = gpu.info.get("adapter_type") == "CPU"
        self.clamp_sampler = self.device.create_sampler(
            label="clamp linear",
            min_filter="linear",
            mag_filter="linear",
            mipmap_filter="linear",
            address_mode_u="clamp-to-edge",
            address_mode_v="clamp-to-edge",
            address_mode_w="clamp-to-edge",
        )
        self.default_textures = {
            "base_color": self._solid((255, 255, 255, 255), srgb=True),
            "metallic_roughness": self._solid((255, 255, 255, 255), srgb=False),
            "normal": self._solid((128, 128, 255, 255), srgb=False),
            "occlusion": self._solid((255, 255, 255, 255), srgb=False),
            "emissive": self._solid((255, 255, 255, 255), srgb=True),
        }
        self.dfg_lut = self._dfg_lut()
        self.black_environment = self._black_environment()

    def _solid(self, rgba: tuple[int, int, int, int], *, srgb: bool) -> Any:
        pixels = np.array(rgba, dtype=np.uint8).reshape(1, 1, 4)
        return upload_rgba8(
            self.device, self.mips, pixels, srgb=srgb, label=f"solid {rgba}", generate_mips=False
        )

    def sampler(self, spec: Sampler) -> Any:
        key = astuple(spec)
        if key not in self._samplers:
            mip = spec.use_mipmaps
            linear = spec.mag_filter == spec.min_filter == "linear" and (
                not mip or spec.mipmap_filter == "linear"
            )
            self._samplers[key] = self.device.create_sampler(
                mag_filter=spec.mag_filter,
                min_filter=spec.min_filter,
                mipmap_filter=spec.mipmap_filter,
                lod_max_clamp=32.0 if mip else 0.0,
                address_mode_u=spec.wrap_s,
                address_mode_v=spec.wrap_t,
                # Anisotropy needs all-linear filtering (WebGPU); software rasterisers (lavapipe)
                # take ~150x longer to sample with it, so they go without.
                max_anisotropy=16 if linear and mip and not self._software else 1,
            )
        return self._samplers[key]

    def _dfg_lut(self) -> Any:
        from froxel.render.ibl import load_or_compute_dfg_lut

        return load_or_compute_dfg_lut(self, DFG_LUT_SIZE)

    def _black_environment(self) -> GpuEnvironment:
        from froxel.render.ibl import GpuEnvironment

        return GpuEnvironment.black(self.device)


_shared: dict[int, SharedResources] = {}


def shared_resources(gpu: GpuContext) -> SharedResources:
    key = id(gpu.device)
    if key not in _shared:
        _shared.clear()  # a new device replaces the old one (e.g. after device loss)
        _shared[key] = SharedResources(gpu)
    return _shared[key]
