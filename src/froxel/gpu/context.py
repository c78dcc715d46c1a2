"""Adapter choice, device creation and feature negotiation."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import wgpu

from froxel.errors import GpuError

# Features froxel uses when the adapter has them; none is required. The adapter-specific
# format features allow MSAA at the sample counts the GPU has besides WebGPU's 4. The last
# five serve GPU-driven drawing (docs/scale.md): indirect draws with a first instance and a
# GPU-written count, the triangle index of visibility-buffer raster, and 64-bit atomics for
# the compute rasteriser.
OPTIONAL_FEATURES = (
    "timestamp-query",
    "float32-filterable",
    "float32-blendable",
    "texture-adapter-specific-format-features",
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
# --backend names and wgpu's backend_type of each.
BACKENDS = {"vulkan": "Vulkan", "metal": "Metal", "d3d12": "D3D12", "gl": "OpenGL"}
NO_ADAPTER_HELP = (
    "wgpu needs a Vulkan, Metal or D3D12 driver. On Debian/Ubuntu without a GPU install Mesa's "
    "software Vulkan driver: `sudo apt-get install mesa-vulkan-drivers libvulkan1`."
)
UNSUPPORTED_BACKEND_HELP = (
    "froxel cannot render through wgpu's OpenGL backend (it has no textureLoad of depth "
    "textures and no cube-map copies); use a Vulkan, Metal or D3D12 adapter (`froxel info` "
    "lists them; without a GPU on Debian/Ubuntu: `sudo apt-get install mesa-vulkan-drivers "
    "libvulkan1`)"
)


@dataclass(frozen=True)
class AdapterChoice:
    """Which adapter :func:`get_context` takes: a --backend name (``vulkan``, ``metal``,
    ``d3d12``, ``gl``) and an --adapter index (as ``froxel info`` numbers them) or name part;
    ``None`` leaves the choice to froxel (the adapter falls back to $FROXEL_ADAPTER)."""

    backend: str | None = None
    adapter: str | None = None

    def __post_init__(self) -> None:
        if self.backend is not None and self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, not {self.backend!r}")


_choice = AdapterChoice()


def choose_adapter(backend: str | None = None, adapter: str | None = None) -> None:
    """Set the adapter the next context is created on (the CLI's --backend and --adapter)."""
    global _choice
    _choice = AdapterChoice(backend, adapter)


def usable(adapter: Any) -> bool:
    return adapter.info.get("backend_type") in SUPPORTED_BACKENDS


def usable_adapters() -> list[Any]:
    """The adapters of a backend froxel supports, in wgpu's order."""
    return [a for a in wgpu.gpu.enumerate_adapters_sync() if usable(a)]


def adapter_label(adapter: Any) -> str:
    info = adapter.info
    name = info.get("device") or info.get("description") or "unknown adapter"
    return f"{name} ({info.get('backend_type', '?')}, {info.get('adapter_type', '?')})"


def describe_adapters() -> list[dict[str, Any]]:
    """Every adapter wgpu finds, in the order --adapter N counts them."""
    return [
        {
            "index": i,
            "adapter": str(a.info.get("device") or a.info.get("description") or ""),
            "backend": str(a.info.get("backend_type", "")),
            "adapter_type": str(a.info.get("adapter_type", "")),
            "driver": str(a.info.get("description", "")),
            "usable": usable(a),
        }
        for i, a in enumerate(wgpu.gpu.enumerate_adapters_sync())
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


def _choose_adapter(choice: AdapterChoice) -> Any:
    """The adapter ``choice`` names, else the best usable one (discrete GPUs first); an
    adapter of a backend froxel cannot render with is refused, even when named."""
    everything = list(wgpu.gpu.enumerate_adapters_sync())
    wanted = choice.adapter if choice.adapter is not None else os.environ.get("FROXEL_ADAPTER")
    wanted = (wanted or "").strip()
    source = "--adapter" if choice.adapter is not None else "FROXEL_ADAPTER"
    pool = everything
    if choice.backend is not None:
        backend = BACKENDS[choice.backend]
        pool = [a for a in everything if a.info.get("backend_type") == backend]
        if not pool:
            found = ", ".join(adapter_label(a) for a in everything) or "none"
            raise GpuError(f"--backend {choice.backend}: no {backend} adapter (found: {found})")
    if wanted:
        if wanted.isdigit():
            index = int(wanted)
            if index >= len(everything) or everything[index] not in pool:
                raise GpuError(
                    f"{source}={wanted}: no such adapter{_backend_note(choice)} "
                    f"(`froxel info` lists {_listing(everything)})"
                )
            named = [everything[index]]
        else:
            named = [
                a
                for a in pool
                if wanted.lower() in " ".join(str(v) for v in a.info.values()).lower()
            ]
            if not named:
                raise GpuError(
                    f"{source}={wanted!r} matches no adapter{_backend_note(choice)} "
                    f"(have {_listing(everything)})"
                )
        good = [a for a in named if usable(a)]
        if not good:
            raise GpuError(
                f"{source}={wanted}: {adapter_label(named[0])}: {UNSUPPORTED_BACKEND_HELP}"
            )
        return good[0]
    candidates = [a for a in pool if usable(a)]
    if not candidates:
        if choice.backend is not None:
            raise GpuError(f"--backend {choice.backend}: {UNSUPPORTED_BACKEND_HELP}")
        found = ", ".join(adapter_label(a) for a in everything)
        found = f" (found only: {found})" if found else ""
        raise GpuError(f"no usable GPU adapter{found}: {NO_ADAPTER_HELP}")
    return min(candidates, key=lambda a: _ADAPTER_RANK.get(a.info.get("adapter_type", ""), 5))


def _backend_note(choice: AdapterChoice) -> str:
    return "" if choice.backend is None else f" of --backend {choice.backend}"


def _listing(adapters: list[Any]) -> str:
    return ", ".join(f"{i}: {adapter_label(a)}" for i, a in enumerate(adapters)) or "none"


def create_context(choice: AdapterChoice | None = None) -> GpuContext:
    """A fresh adapter and device (use :func:`get_context` for the shared one), on the
    adapter ``choice`` names (default: the one :func:`choose_adapter` set)."""
    adapter = _choose_adapter(choice or _choice)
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
_shared_choice: AdapterChoice | None = None


def get_context(*, fresh: bool = False) -> GpuContext:
    """The process-wide context, created on first use, and again after its device was lost,
    when :func:`choose_adapter` named another adapter, or when ``fresh``."""
    global _shared, _shared_choice
    if _shared is None or fresh or _shared.lost or _shared_choice != _choice:
        _shared = create_context(_choice)
        _shared_choice = _choice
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
