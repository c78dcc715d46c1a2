"""Per-device resources every renderer shares: the bind group layouts of the scene (group 0)
and the view (group 1), samplers, the split-sum and sheen LUTs (cached on disk,
render/ibl/cache.py) and the black "no environment" maps."""

from __future__ import annotations

from dataclasses import astuple
from typing import Any

import numpy as np

from froxel.gpu.bindings import create_layout
from froxel.gpu.context import GpuContext
from froxel.gpu.pipelines import create_bind_group_layout
from froxel.gpu.resources import MipGenerator, TextureUsage, create_texture
from froxel.gpu.shaders import ShaderCache
from froxel.render.draw_list import draw_layout
from froxel.render.ibl.cache import load_or_compute_dfg_lut, load_or_compute_sheen_lut
from froxel.render.ibl.maps import GpuEnvironment
from froxel.render.scene_gpu.bindings import SCENE_TABLE
from froxel.render.scene_gpu.shadow_maps import ShadowMaps
from froxel.render.view import view_layout
from froxel.scene.types import Sampler

DFG_LUT_SIZE = 128
SHEEN_LUT_SIZE = 32  # the sheen albedo varies slowly: 32^2 texels of 64^2 samples each


class SharedResources:
    """Built once per GPU context and reused by every renderer and pass on it."""

    def __init__(self, gpu: GpuContext) -> None:
        self.gpu = gpu
        self.device = gpu.device
        self.shaders = ShaderCache(self.device)
        self.mips = MipGenerator(self.device, self.shaders)
        self.scene_layout = create_layout(self.device, "scene (group 0)", SCENE_TABLE)
        self.view_layout = view_layout(self.device)
        self.draw_layout = draw_layout(self.device)
        self.empty_layout = create_bind_group_layout(self.device, "empty", [])
        self.empty_bind_group = self.device.create_bind_group(layout=self.empty_layout, entries=[])
        self._samplers: dict[tuple[Any, ...], Any] = {}
        self._msaa: dict[int, bool] = {1: True, 4: True}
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
        self.white_texture_array = self._white_array()
        self.dfg_lut = load_or_compute_dfg_lut(self, DFG_LUT_SIZE)
        self.sheen_lut = load_or_compute_sheen_lut(self, SHEEN_LUT_SIZE)
        self.black_environment = GpuEnvironment.black(self.device)
        # Bound where a scene has no shadow maps, and while its maps are being drawn.
        self.no_shadow_maps = ShadowMaps.empty(self.device)
        # Hardware 2x2 PCF: bilinear weights of four reversed-Z depth comparisons.
        self.shadow_sampler = self.device.create_sampler(
            label="shadow comparison",
            min_filter="linear",
            mag_filter="linear",
            compare="greater-equal",
            address_mode_u="clamp-to-edge",
            address_mode_v="clamp-to-edge",
        )

    def msaa_supported(self, samples: int) -> bool:
        """Whether the device multisamples depth32float and rgba16float targets (what MSAA
        forward rendering uses) at ``samples`` per pixel: WebGPU guarantees 1 and 4."""
        if samples not in self._msaa:
            usage = TextureUsage.RENDER_ATTACHMENT
            try:
                for fmt in ("depth32float", "rgba16float"):
                    self.device.create_texture(
                        size=(1, 1, 1), format=fmt, usage=usage, sample_count=samples
                    ).destroy()
                self._msaa[samples] = True
            except Exception:  # wgpu raises a validation error for unsupported counts
                self._msaa[samples] = False
        return self._msaa[samples]

    def named_sampler(self, name: str) -> Any:
        """Samplers passes bind by name in their I/O tables (graph.SlotKind.SAMPLER)."""
        if name != "clamp":
            raise KeyError(f"no shared sampler {name!r} (have: clamp)")
        return self.clamp_sampler

    def _white_array(self) -> Any:
        """A 1x1, one-layer white texture array for unused material texture bindings."""
        usage = TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST
        tex = create_texture(self.device, "white", (1, 1), "rgba8unorm", usage, layers=1)
        self.device.queue.write_texture(
            {"texture": tex, "mip_level": 0, "origin": (0, 0, 0)},
            np.full(4, 255, np.uint8),
            {"offset": 0, "bytes_per_row": 4, "rows_per_image": 1},
            (1, 1, 1),
        )
        return tex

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


_shared: dict[int, SharedResources] = {}


def shared_resources(gpu: GpuContext) -> SharedResources:
    key = id(gpu.device)
    if key not in _shared:
        _shared.clear()  # a new device replaces the old one (e.g. after device loss)
        _shared[key] = SharedResources(gpu)
    return _shared[key]
