"""Adapter choice, device creation and feature negotiation."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import wgpu

from froxel.errors import GpuError

# Features froxel uses when the adapter has them; none is required. The last five serve
# GPU-driven drawing (docs/scale.md): indirect draws with a first instance and a GPU-written
# count, the triangle index of visibility-buffer raster, and 64-bit atomics for the compute
# rasteriser.
OPTIONAL_FEATURES = (
    "timestamp-query",
    "float32-filterable",
    "float32-blendable",
    "indirect-first-instance",
    "multi-draw-indirect-count",
    "primitive-index",
    "shader-int64",
    "shader-int64-atomic-min-max",
)

# Limits raised to the adapter's maximum: many-light buffers and G-buffer passes need them.
RAISED_LIMITS = (
    "max-buffer-size",
    "max-storage-buffer-binding-size",
    "max-storage-buffers-per-shader-stage",
    "max-storage-textures-per-shader-stage",
    "max-sampled-textures-per-shader-stage",
    "max-compute-workgroup-storage-size",
    "max-compute-invocations-per-workgroup",
    "max-color-attachment-bytes-per-sample",
    "max-texture-dimension-2d",
    "max-bind-groups",
)

_ADAPTER_RANK = {"DiscreteGPU": 0, "IntegratedGPU": 1, "VirtualGPU": 2, "CPU": 3, "Unknown": 4}

# Backends froxel renders with. wgpu's OpenGL backend lacks compute features froxel needs
# (textureLoad of depth textures, cube copies), so its adapters are never chosen implicitly.
SUPPORTED_BACKENDS = ("Vulkan", "Metal", "D3D12")
NO_ADAPTER_HELP = (
    "wgpu needs a Vulkan, Metal or D3D12 driver. On Debian/Ubuntu without a GPU install Mesa's "
    "software Vulkan driver: `sudo apt-get install mesa-vulkan-drivers libvulkan1`."
)


def usable_adapters() -> list[Any]:
    """The adapters of a backend froxel supports, in wgpu's order."""
    return [
        a
        for a in wgpu.gpu.enumerate_adapters_sync()
        if a.info.get("backend_type") in SUPPORTED_BACKENDS
    ]


@dataclass
class GpuContext:
    """The adapter and device froxel renders with, and what they can do."""

    adapter: Any
    device: Any
    features: frozenset[str]
    info: dict[str, Any]
    limits: dict[str, int] = field(default_factory=dict)
    lost: bool = False  # set once the device is lost; get_context() then makes a new one

    @property
    def has_timestamps(self) -> bool:
        return "timestamp-query" in self.features

    @property
    def name(self) -> str:
        return str(self.info.get("device") or self.info.get("description") or "unknown adapter")

    def describe(self) -> dict[str, Any]:
        return {
            "adapter": self.name,
            "vendor": self.info.get("vendor", ""),
            "backend": self.info.get("backend_type", ""),
            "adapter_type": self.info.get("adapter_type", ""),
            "driver": self.info.get("description", ""),
            "features": sorted(self.features),
            "limits": dict(sorted(self.limits.items())),
        }


def _choose_adapter() -> Any:
    adapters = usable_adapters()
    if not adapters:
        others = [str(a.info.get("backend_type")) for a in wgpu.gpu.enumerate_adapters_sync()]
        found = f" (found only: {', '.join(others)})" if others else ""
        raise GpuError(f"no usable GPU adapter{found}: {NO_ADAPTER_HELP}")
    wanted = os.environ.get("FROXEL_ADAPTER", "").strip()
    if wanted:
        if wanted.isdigit() and int(wanted) < len(adapters):
            return adapters[int(wanted)]
        for a in adapters:
            text = " ".join(str(v) for v in a.info.values()).lower()
            if wanted.lower() in text:
                return a
        names = ", ".join(f"{i}: {a.info.get('device')}" for i, a in enumerate(adapters))
        raise GpuError(f"FROXEL_ADAPTER={wanted!r} matches no adapter (have {names})")
    return min(adapters, key=lambda a: _ADAPTER_RANK.get(a.info.get("adapter_type", ""), 5))


def create_context() -> GpuContext:
    """A fresh adapter and device (use :func:`get_context` for the shared one)."""
    adapter = _choose_adapter()
    features = [f for f in OPTIONAL_FEATURES if f in adapter.features]
    limits = {k: adapter.limits[k] for k in RAISED_LIMITS if k in adapter.limits}
    try:
        device = adapter.request_device_sync(
            label="froxel", required_features=features, required_limits=limits
        )
    except Exception as exc:  # wgpu raises plain RuntimeError here
        raise GpuError(f"could not create a device on {adapter.info.get('device')}: {exc}") from exc
    return GpuContext(
        adapter=adapter,
        device=device,
        features=frozenset(features),
        info=dict(adapter.info),
        limits={k: int(v) for k, v in device.limits.items() if isinstance(v, int)},
    )


_shared: GpuContext | None = None


def get_context(*, fresh: bool = False) -> GpuContext:
    """The process-wide context, created on first use, and again after its device was lost
    (or when ``fresh``)."""
    global _shared
    if _shared is None or fresh or _shared.lost:
        _shared = create_context()
    return _shared


@contextmanager
def gpu_operation(ctx: GpuContext, what: str) -> Iterator[None]:
    """Turn wgpu's errors during ``what`` into GpuError; a lost device marks the context lost,
    so the next Renderer (through get_context) starts on a new device."""
    try:
        yield
    except wgpu.GPUError as exc:
        message = str(exc)
        if "lost" in message.lower():
            ctx.lost = True
            raise GpuError(
                f"the GPU device ({ctx.name}) was lost while {what}; create a new Renderer to "
                f"continue (it gets a new device)"
            ) from exc
        first = next((line.strip() for line in message.splitlines()[::-1] if line.strip()), "")
        raise GpuError(f"the GPU refused {what}: {first}") from exc
