"""Bind-group tables: one list of bindings is the single source of a bind group layout and of
the WGSL declarations of that group.

Binding numbers are positions in the table, and a texture's WGSL type follows from its format
and dimension, so neither a number nor a format is ever written twice (STYLE.md sec. 4). A
shader composes the declarations as one more source, before the files that use them::

    table = (Binding("source", "texture", format="rgba16float"),
             Binding("target", "storage_texture", format="rgba16float"))
    sources = [*library, ("io", wgsl_declarations(2, table)), "pass.wgsl"]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import wgpu

from froxel.gpu.pipelines import create_bind_group_layout

ShaderStage = wgpu.ShaderStage
ALL_STAGES = ShaderStage.VERTEX | ShaderStage.FRAGMENT | ShaderStage.COMPUTE

# The bind groups of every froxel pipeline: the GPU scene, the view, and the pass's own I/O.
SCENE_GROUP, VIEW_GROUP, IO_GROUP = 0, 1, 2

ResourceKind = Literal["uniform", "storage", "texture", "storage_texture", "sampler"]
Access = Literal["read", "write", "read_write"]


@dataclass(frozen=True)
class Binding:
    """One entry of a bind group: what the layout needs and what WGSL declares."""

    var: str  # the WGSL identifier
    kind: ResourceKind
    wgsl_type: str = ""  # buffers: the struct or array type (textures: derived)
    format: str | None = None  # textures
    dimension: str = "2d"  # 2d, 2d-array, cube, 3d
    access: Access = "read"  # storage buffers and storage textures
    sampler: Literal["filtering", "non-filtering", "comparison"] = "filtering"
    filterable: bool = False  # float32 textures sampled through a filtering sampler
    multisampled: bool = False  # a multisampled texture (read per sample with textureLoad)
    dynamic_offset: bool = False  # uniform buffers holding several records (views)
    visibility: int | None = None  # default: every stage that may use it

    def stages(self) -> int:
        if self.visibility is not None:
            return self.visibility
        # Vertex shaders may not write storage buffers or storage textures.
        writes = self.access != "read" and self.kind in ("storage", "storage_texture")
        return ShaderStage.FRAGMENT | ShaderStage.COMPUTE if writes else ALL_STAGES

    def layout_entry(self, binding: int) -> dict[str, Any]:
        entry: dict[str, Any] = {"binding": binding, "visibility": self.stages()}
        if self.kind == "uniform":
            entry["buffer"] = {"type": "uniform", "has_dynamic_offset": self.dynamic_offset}
        elif self.kind == "storage":
            kind = "read-only-storage" if self.access == "read" else "storage"
            entry["buffer"] = {"type": kind, "has_dynamic_offset": self.dynamic_offset}
        elif self.kind == "texture":
            kind = sample_type(self.format, filterable=self.filterable)
            if self.multisampled and kind == "float":
                kind = "unfilterable-float"  # multisampled textures are never filtered
            entry["texture"] = {
                "sample_type": kind,
                "view_dimension": self.dimension,
                "multisampled": self.multisampled,
            }
        elif self.kind == "storage_texture":
            entry["storage_texture"] = {
                "access": _STORAGE_ACCESS[self.access],
                "format": self.format,
                "view_dimension": self.dimension,
            }
        else:
            entry["sampler"] = {"type": self.sampler}
        return entry

    def declaration(self, group: int, binding: int) -> str:
        head = f"@group({group}) @binding({binding})"
        if self.kind == "uniform":
            return f"{head} var<uniform> {self.var}: {self.wgsl_type};"
        if self.kind == "storage":
            access = "read" if self.access == "read" else "read_write"
            return f"{head} var<storage, {access}> {self.var}: {self.wgsl_type};"
        if self.kind == "sampler":
            kind = "sampler_comparison" if self.sampler == "comparison" else "sampler"
            return f"{head} var {self.var}: {kind};"
        return f"{head} var {self.var}: {self.texture_type()};"

    def texture_type(self) -> str:
        dim = _DIMENSION[self.dimension]
        if self.kind == "storage_texture":
            access = {"read": "read", "write": "write", "read_write": "read_write"}[self.access]
            return f"texture_storage_{dim}<{self.format}, {access}>"
        kind = sample_type(self.format)
        ms = "multisampled_" if self.multisampled else ""
        if kind == "depth":
            return f"texture_depth_{ms}{dim}"
        scalar = {"uint": "u32", "sint": "i32"}.get(kind, "f32")
        return f"texture_{ms}{dim}<{scalar}>"


_DIMENSION = {
    "2d": "2d",
    "2d-array": "2d_array",
    "cube": "cube",
    "cube-array": "cube_array",
    "3d": "3d",
}
_STORAGE_ACCESS = {"read": "read-only", "write": "write-only", "read_write": "read-write"}


def sample_type(fmt: str | None, *, filterable: bool = False) -> str:
    """WebGPU's texture sample type of a format (float32 formats are unfilterable unless the
    device has float32-filterable and the binding asks for it)."""
    if fmt is None:
        return "float"
    if fmt.startswith("depth"):
        return "depth"
    if fmt.endswith("uint"):
        return "uint"
    if fmt.endswith("sint"):
        return "sint"
    if "32float" in fmt and not filterable:
        return "unfilterable-float"
    return "float"


def layout_entries(table: Sequence[Binding]) -> list[dict[str, Any]]:
    return [b.layout_entry(i) for i, b in enumerate(table)]


def wgsl_declarations(group: int, table: Sequence[Binding], title: str = "") -> str:
    """The WGSL declarations of a bind group table (generated, never written by hand)."""
    head = [f"// Bind group {group}{': ' + title if title else ''} (generated from its table)."]
    return "\n".join(head + [b.declaration(group, i) for i, b in enumerate(table)]) + "\n"


def create_layout(device: Any, label: str, table: Sequence[Binding]) -> Any:
    return create_bind_group_layout(device, label, layout_entries(table))


def bind_group(device: Any, layout: Any, label: str, resources: Sequence[Any]) -> Any:
    """A bind group of ``resources`` in table order (buffers as a buffer or a binding dict)."""
    entries = []
    for i, r in enumerate(resources):
        resource = r if isinstance(r, dict) or not _is_buffer(r) else {"buffer": r}
        entries.append({"binding": i, "resource": resource})
    return device.create_bind_group(label=label, layout=layout, entries=entries)


def _is_buffer(obj: Any) -> bool:
    return isinstance(obj, wgpu.GPUBuffer)
