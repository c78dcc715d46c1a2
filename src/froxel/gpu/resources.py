"""Buffers, textures, uploads, readback and GPU mipmap generation."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import wgpu

from froxel.errors import GpuError
from froxel.gpu.bindings import Binding, bind_group, create_layout, wgsl_declarations
from froxel.gpu.shaders import ShaderCache

BufferUsage = wgpu.BufferUsage
TextureUsage = wgpu.TextureUsage
ShaderStage = wgpu.ShaderStage

# Bytes per texel and numpy element type of the formats froxel reads back.
_FORMAT_INFO: dict[str, tuple[int, int, Any]] = {
    # format: (channels, bytes per texel, numpy dtype)
    "rgba8unorm": (4, 4, np.uint8),
    "rgba8unorm-srgb": (4, 4, np.uint8),
    "bgra8unorm": (4, 4, np.uint8),
    "rgba16float": (4, 8, np.float16),
    "rgba32float": (4, 16, np.float32),
    "rg32float": (2, 8, np.float32),
    "rg16float": (2, 4, np.float16),
    "r32float": (1, 4, np.float32),
    "r16float": (1, 2, np.float16),
    "r32uint": (1, 4, np.uint32),
    "rg32uint": (2, 8, np.uint32),
    "rgba32uint": (4, 16, np.uint32),
    "depth32float": (1, 4, np.float32),
}


def texel_bytes(fmt: str) -> int:
    return _FORMAT_INFO[fmt][1]


def _allocation_error(what: str, nbytes: int, exc: Exception) -> GpuError:
    return GpuError(f"could not allocate {what} ({nbytes / 2**20:.1f} MiB): {exc}")


def create_buffer(
    device: Any,
    label: str,
    usage: int,
    *,
    size: int | None = None,
    data: np.ndarray | bytes | None = None,
) -> Any:
    """A buffer of ``size`` bytes, or holding ``data`` (padded to a multiple of 4 bytes)."""
    if data is not None:
        raw = data.tobytes() if isinstance(data, np.ndarray) else bytes(data)
        nbytes = max(16, (len(raw) + 3) // 4 * 4)
        try:
            buf = device.create_buffer(label=label, size=nbytes, usage=usage | BufferUsage.COPY_DST)
        except Exception as exc:
            raise _allocation_error(f"buffer {label!r}", nbytes, exc) from exc
        if raw:
            device.queue.write_buffer(buf, 0, raw + b"\0" * ((-len(raw)) % 4))
        return buf
    nbytes = max(16, ((size or 0) + 3) // 4 * 4)
    try:
        return device.create_buffer(label=label, size=nbytes, usage=usage)
    except Exception as exc:
        raise _allocation_error(f"buffer {label!r}", nbytes, exc) from exc


class GrowableBuffer:
    """A storage buffer that is reallocated (doubling) when its contents outgrow it.

    ``generation`` changes on every reallocation so bind groups that hold it know to rebuild;
    pipelines never depend on its size.
    """

    def __init__(self, device: Any, label: str, usage: int, initial_bytes: int = 256) -> None:
        self.device, self.label = device, label
        self.usage = usage | BufferUsage.COPY_DST
        self.buffer = create_buffer(device, label, self.usage, size=initial_bytes)
        self.generation = 0

    def ensure(self, nbytes: int) -> bool:
        if nbytes <= self.buffer.size:
            return False
        self.buffer.destroy()
        self.buffer = create_buffer(
            self.device, self.label, self.usage, size=1 << max(8, math.ceil(math.log2(nbytes)))
        )
        self.generation += 1
        return True

    def write(self, data: np.ndarray) -> bool:
        grew = self.ensure(max(16, data.nbytes))
        if data.nbytes:
            self.device.queue.write_buffer(self.buffer, 0, np.ascontiguousarray(data).tobytes())
        return grew


def create_texture(
    device: Any,
    label: str,
    size: tuple[int, int],
    fmt: str,
    usage: int,
    *,
    mip_levels: int = 1,
    layers: int = 1,
    samples: int = 1,
    dimension: str = "2d",
) -> Any:
    """A texture of ``layers`` array layers (or, with ``dimension="3d"``, that depth) and
    ``samples`` samples per texel (multisampled render targets)."""
    w, h = size
    try:
        return device.create_texture(
            label=label,
            size=(w, h, layers),
            format=fmt,
            usage=usage,
            mip_level_count=mip_levels,
            sample_count=samples,
            dimension=dimension,
        )
    except Exception as exc:
        nbytes = w * h * layers * samples * _FORMAT_INFO.get(fmt, (4, 4, None))[1]
        raise _allocation_error(f"texture {label!r} {w}x{h} {fmt}", nbytes, exc) from exc


def mip_count(width: int, height: int) -> int:
    return math.floor(math.log2(max(width, height))) + 1


def read_texture(device: Any, texture: Any, *, mip_level: int = 0, layer: int = 0) -> np.ndarray:
    """Copy a 2D texture (or one layer / mip of it) back as an HxWxC numpy array."""
    fmt = str(texture.format)
    channels, bpp, dtype = _FORMAT_INFO[fmt]
    w = max(1, texture.width >> mip_level)
    h = max(1, texture.height >> mip_level)
    source = {"texture": texture, "mip_level": mip_level, "origin": (0, 0, layer)}
    if fmt.startswith("depth"):
        source["aspect"] = "depth-only"
    data = device.queue.read_texture(source, {"offset": 0, "bytes_per_row": w * bpp}, (w, h, 1))
    arr = np.frombuffer(data, dtype=dtype).reshape(h, w, channels)
    return arr.copy()


def read_buffer(device: Any, buffer: Any, dtype: Any, count: int | None = None) -> np.ndarray:
    data = np.frombuffer(device.queue.read_buffer(buffer), dtype=dtype)
    return (data if count is None else data[:count]).copy()


MIPMAP_TABLE = (Binding("source", "texture"), Binding("source_sampler", "sampler"))


@dataclass
class MipGenerator:
    """Fills mip levels 1..n of a 2D texture by repeated linear 2x downsampling on the GPU.

    A render pass per level (sRGB formats cannot be storage textures); sampling an sRGB view and
    writing an sRGB target keeps the filtering in linear space.
    """

    device: Any
    shaders: ShaderCache

    def __post_init__(self) -> None:
        self._pipelines: dict[str, Any] = {}
        self._layout = create_layout(self.device, "mipmap", MIPMAP_TABLE)
        self._sampler = self.device.create_sampler(
            min_filter="linear",
            mag_filter="linear",
            address_mode_u="clamp-to-edge",
            address_mode_v="clamp-to-edge",
        )

    def _pipeline(self, fmt: str) -> Any:
        if fmt not in self._pipelines:
            declarations = ("<mipmap bindings>", wgsl_declarations(0, MIPMAP_TABLE, "mip source"))
            module = self.shaders.module(["fullscreen.wgsl", "mipmap.wgsl", declarations])
            self._pipelines[fmt] = self.device.create_render_pipeline(
                label=f"mipmap {fmt}",
                layout=self.device.create_pipeline_layout(bind_group_layouts=[self._layout]),
                vertex={"module": module, "entry_point": "vs_fullscreen"},
                fragment={
                    "module": module,
                    "entry_point": "fs_downsample",
                    "targets": [{"format": fmt}],
                },
                primitive={"topology": "triangle-list"},
            )
        return self._pipelines[fmt]

    def generate(self, encoder: Any, texture: Any, layer: int = 0) -> None:
        """Mips 1.. of one array layer of ``texture`` from its mip 0."""
        fmt = str(texture.format)
        pipeline = self._pipeline(fmt)

        def level_view(level: int) -> Any:
            return texture.create_view(
                dimension="2d",
                base_mip_level=level,
                mip_level_count=1,
                base_array_layer=layer,
                array_layer_count=1,
            )

        for level in range(1, texture.mip_level_count):
            src, dst = level_view(level - 1), level_view(level)
            bind = bind_group(self.device, self._layout, "mipmap", [src, self._sampler])
            rp = encoder.begin_render_pass(
                color_attachments=[
                    {
                        "view": dst,
                        "load_op": "clear",
                        "store_op": "store",
                        "clear_value": (0, 0, 0, 0),
                    }
                ]
            )
            rp.set_pipeline(pipeline)
            rp.set_bind_group(0, bind)
            rp.draw(3)
            rp.end()


@dataclass
class PendingRead:
    """A texture or buffer copied into mappable memory by a submitted command buffer; the map
    request is in flight. :meth:`result` waits for that copy only (not for work submitted
    after it) and returns the data."""

    buffer: Any
    promise: Any
    dtype: Any
    shape: tuple[int, ...]
    row_bytes: int  # bytes of one row of data; rows are padded to ``padded_row`` in the buffer
    padded_row: int

    def result(self) -> np.ndarray:
        self.promise.sync_wait()
        rows = self.buffer.size // self.padded_row
        raw = np.frombuffer(self.buffer.read_mapped(copy=False), np.uint8)
        data = raw[: rows * self.padded_row].reshape(rows, self.padded_row)[:, : self.row_bytes]
        # A copy: the mapped memory goes away with unmap().
        out = np.array(data, copy=True).view(self.dtype).reshape(self.shape)
        self.buffer.unmap()
        self.buffer.destroy()
        return out


def read_async(device: Any, sources: list[Any]) -> list[PendingRead]:
    """Start reading 2D textures (mip 0, layer 0) and buffers back without waiting: one command
    buffer copies them all into mappable buffers, so a later frame may be submitted before
    the results are collected (they hold the contents as of this call)."""
    encoder = device.create_command_encoder(label="readback")
    staged: list[tuple[Any, Any, tuple[int, ...], int, int]] = []
    for source in sources:
        if isinstance(source, wgpu.GPUTexture):
            channels, bpp, dtype = _FORMAT_INFO[str(source.format)]
            w, h = source.width, source.height
            row, padded = w * bpp, (w * bpp + 255) // 256 * 256
            buf = create_buffer(device, "readback", _READBACK, size=padded * h)
            encoder.copy_texture_to_buffer(
                {"texture": source, "mip_level": 0, "origin": (0, 0, 0)},
                {"buffer": buf, "offset": 0, "bytes_per_row": padded, "rows_per_image": h},
                (w, h, 1),
            )
            staged.append((buf, dtype, (h, w, channels), row, padded))
        else:
            buf = create_buffer(device, "readback", _READBACK, size=source.size)
            encoder.copy_buffer_to_buffer(source, 0, buf, 0, source.size)
            staged.append((buf, np.uint8, (source.size,), source.size, source.size))
    device.queue.submit([encoder.finish()])
    return [
        PendingRead(buf, buf.map_async(wgpu.MapMode.READ), dtype, shape, row, padded)
        for buf, dtype, shape, row, padded in staged
    ]


_READBACK = BufferUsage.MAP_READ | BufferUsage.COPY_DST
