"""Material textures in texture arrays that raster and compute passes both reach.

WebGPU has no bindless textures, and the binding arrays of wgpu-native are missing on some
adapters (lavapipe), so every material image lives in one of TEXTURE_BUCKETS texture arrays:
a bucket holds the images of one size, colour space (sRGB or linear) and sampler, one per
array layer, each with its full mip chain. A material names a texture as ``bucket *
TEXTURE_LAYER_RANGE + layer`` and shaders sample it with explicit gradients
(shaders/surface.wgsl). The fallback when a scene has more distinct (size, colour space,
sampler) combinations than buckets: the rarest images are resized (Pillow, Lanczos) into the
bucket of the same colour space nearest in size, with one warning; the bucket's sampler then
applies to them.
"""

from __future__ import annotations

import warnings
from dataclasses import astuple, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from PIL import Image as PILImage

from froxel.gpu.layouts import CONSTANTS
from froxel.gpu.resources import TextureUsage, create_texture, mip_count
from froxel.scene.types import Sampler, Scene

if TYPE_CHECKING:
    from froxel.render.shared import SharedResources

BUCKETS = CONSTANTS["TEXTURE_BUCKETS"]
LAYER_RANGE = CONSTANTS["TEXTURE_LAYER_RANGE"]


@dataclass(frozen=True)
class BucketKey:
    width: int
    height: int
    srgb: bool
    sampler: tuple[Any, ...]  # astuple(Sampler)


@dataclass(frozen=True)
class TextureRequest:
    """One image as a material uses it: which image, in which colour space, with which
    sampler."""

    image: int
    srgb: bool
    sampler: tuple[Any, ...]  # astuple(Sampler): samplers are mutable, so unhashable

    @classmethod
    def of(cls, image: int, srgb: bool, sampler: Sampler) -> TextureRequest:
        return cls(image, srgb, astuple(sampler))


class MaterialTextures:
    """The texture arrays of one scene, and where each requested image went."""

    def __init__(self, shared: SharedResources, scene: Scene, requests: list[TextureRequest]):
        self.shared = shared
        unique = list(dict.fromkeys(requests))
        keys = {r: self._natural_key(scene, r) for r in unique}
        kept = self._choose_buckets(list(keys.values()))
        resized = [r for r in unique if keys[r] not in kept]
        if resized:
            warnings.warn(
                f"froxel: {len(resized)} texture(s) resized to fit the {BUCKETS} material "
                "texture arrays (docs/architecture.md)",
                stacklevel=3,
            )
        placement: dict[TextureRequest, BucketKey] = {
            r: keys[r] if keys[r] in kept else _nearest(kept, keys[r]) for r in unique
        }
        self.buckets: list[BucketKey] = kept
        self.location: dict[TextureRequest, int] = {}
        self.arrays: list[Any] = []
        self.bytes = 0
        for b, key in enumerate(kept):
            members = [r for r in unique if placement[r] == key]
            self.arrays.append(self._upload(scene, key, members))
            for layer, r in enumerate(members):
                self.location[r] = b * LAYER_RANGE + layer
        self.views = [a.create_view(dimension="2d-array") for a in self.arrays]
        self.samplers = [shared.sampler(Sampler(*key.sampler)) for key in kept]
        # Unused bindings get a 1x1 white array.
        while len(self.views) < BUCKETS:
            self.views.append(shared.white_texture_array.create_view(dimension="2d-array"))
            self.samplers.append(shared.clamp_sampler)

    @staticmethod
    def _natural_key(scene: Scene, r: TextureRequest) -> BucketKey:
        h, w = scene.images[r.image].pixels.shape[:2]
        return BucketKey(w, h, r.srgb, r.sampler)

    @staticmethod
    def _choose_buckets(keys: list[BucketKey]) -> list[BucketKey]:
        """The BUCKETS most used keys (at least one of each colour space present)."""
        counts: dict[BucketKey, int] = {}
        for k in keys:
            counts[k] = counts.get(k, 0) + 1
        ranked = sorted(counts, key=lambda k: (-counts[k], -k.width * k.height))
        chosen = ranked[:BUCKETS]
        for srgb in {k.srgb for k in ranked}:
            if not any(k.srgb == srgb for k in chosen):
                chosen[-1] = next(k for k in ranked if k.srgb == srgb)
        return chosen

    def _upload(self, scene: Scene, key: BucketKey, members: list[TextureRequest]) -> Any:
        device = self.shared.device
        fmt = "rgba8unorm-srgb" if key.srgb else "rgba8unorm"
        levels = mip_count(key.width, key.height)
        usage = (
            TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_DST | TextureUsage.RENDER_ATTACHMENT
        )
        tex = create_texture(
            device,
            f"material textures {key.width}x{key.height} {'sRGB' if key.srgb else 'linear'}",
            (key.width, key.height),
            fmt,
            usage,
            mip_levels=levels,
            layers=len(members),
        )
        encoder = device.create_command_encoder(label="material texture mips")
        for layer, r in enumerate(members):
            pixels = _fit(scene.images[r.image].pixels, key.width, key.height)
            device.queue.write_texture(
                {"texture": tex, "mip_level": 0, "origin": (0, 0, layer)},
                np.ascontiguousarray(pixels, dtype=np.uint8),
                {"offset": 0, "bytes_per_row": key.width * 4, "rows_per_image": key.height},
                (key.width, key.height, 1),
            )
            if levels > 1:
                self.shared.mips.generate(encoder, tex, layer=layer)
        device.queue.submit([encoder.finish()])
        self.bytes += int(key.width * key.height * 4 * len(members) * 4 / 3)
        return tex


def _nearest(kept: list[BucketKey], key: BucketKey) -> BucketKey:
    same = [k for k in kept if k.srgb == key.srgb] or kept
    return min(
        same,
        key=lambda k: (abs(np.log2(k.width * k.height / (key.width * key.height))), k != key),
    )


def _fit(pixels: np.ndarray, width: int, height: int) -> np.ndarray:
    h, w = pixels.shape[:2]
    if (w, h) == (width, height):
        return pixels
    image = PILImage.fromarray(np.ascontiguousarray(pixels, dtype=np.uint8), "RGBA")
    return np.asarray(image.resize((width, height), PILImage.Resampling.LANCZOS))
