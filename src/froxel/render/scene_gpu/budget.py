"""What a scene needs of the GPU before anything is uploaded: bytes per resource, checked
against the adapter's limits (a vertex stream or index buffer is one storage binding) and an
optional memory budget, so a scene that does not fit fails with one clear error instead of an
allocation failure half-way through the upload."""

from __future__ import annotations

import math
from dataclasses import dataclass

from froxel.errors import GpuError
from froxel.gpu.layouts import (
    CONSTANTS,
    DRAW_GROUP,
    INSTANCE,
    LIGHT,
    VERTEX_ATTRIBUTES,
    VERTEX_POSITION,
)
from froxel.render.scene_gpu.geometry import array_identity, deformed_plan
from froxel.render.scene_gpu.materials import SRGB_TEXTURES, used_textures
from froxel.scene.animation import deformed_nodes
from froxel.scene.flat import flatten
from froxel.scene.types import DEFAULT_MATERIAL, Scene

BUCKETS = CONSTANTS["TEXTURE_BUCKETS"]
_UNITS = {"": 1, "b": 1, "k": 1e3, "kb": 1e3, "kib": 2**10, "m": 1e6, "mb": 1e6, "mib": 2**20,
          "g": 1e9, "gb": 1e9, "gib": 2**30, "t": 1e12, "tb": 1e12, "tib": 2**40,
          "p": 1e15, "pb": 1e15, "pib": 2**50}  # fmt: skip


def parse_bytes(text: str) -> int:
    """``"512MiB"``, ``"4GB"``, ``"1.5g"``, ``"1000000"`` as a byte count."""
    value = text.strip().lower().replace(" ", "")
    number = value.rstrip("abcdefghijklmnopqrstuvwxyz")
    unit = value[len(number) :]
    try:
        amount = float(number) * _UNITS[unit]
    except (KeyError, ValueError):
        raise ValueError(f"a memory size looks like 512MiB or 4GB, not {text!r}") from None
    if not (math.isfinite(amount) and amount > 0):
        raise ValueError(f"a memory size must be positive, not {text!r}")
    return int(amount)


def mib(n: int) -> str:
    return f"{n / 2**20:.1f} MiB"


@dataclass(frozen=True)
class SceneBytes:
    """GPU memory a scene's upload takes (the frame's render targets come on top)."""

    vertex_positions: int
    vertex_attributes: int
    indices: int
    textures: int
    instances: int
    draw_groups: int
    lights: int
    images: int  # texture images the materials use

    @property
    def geometry(self) -> int:
        return self.vertex_positions + self.vertex_attributes + self.indices

    @property
    def total(self) -> int:
        return self.geometry + self.textures + self.instances + self.draw_groups + self.lights

    def as_dict(self) -> dict[str, int]:
        return {
            "geometry": self.geometry,
            "textures": self.textures,
            "instances": self.instances + self.draw_groups,
            "lights": self.lights,
            "total": self.total,
        }


def scene_bytes(scene: Scene) -> SceneBytes:
    """The upload's size, counted the way GpuScene allocates (primitives that share arrays
    stored once, a copy of the vertices per deformed node; every texture with its mip
    chain)."""
    vertices = indices = 0
    deformed = deformed_nodes(scene)
    drawn, only_deformed = deformed_plan(scene, deformed)
    seen: set[tuple[int, ...]] = set()
    stored: set[tuple[int, ...]] = set()
    instances = 0
    per_mesh = [len(m.primitives) for m in scene.meshes]
    for m, mesh in enumerate(scene.meshes):
        for prim in mesh.primitives:
            key = array_identity(prim)
            if key not in seen:
                seen.add(key)
                indices += prim.indices.size
            if m not in only_deformed and key not in stored:
                stored.add(key)
                vertices += prim.vertex_count
    # Each deformed node draws its own copy of its mesh's vertices (geometry.py).
    vertices += sum(p.vertex_count for n in deformed for p in scene.meshes[drawn[n]].primitives)
    flat = flatten(scene)
    for k in flat.meshes:
        instances += per_mesh[scene.nodes[int(flat.nodes[k])].mesh]  # type: ignore[index]
    texels = 0
    images = {(ref.texture, name in SRGB_TEXTURES) for name, ref in used_textures(
        [*scene.materials, DEFAULT_MATERIAL])}  # fmt: skip
    for texture, _ in images:
        h, w = scene.images[scene.textures[texture].image].pixels.shape[:2]
        texels += w * h * 4 // 3
    lights = len(flat.lights) + 2  # and the default light, the sky's sun
    return SceneBytes(
        vertex_positions=VERTEX_POSITION.size * vertices,
        vertex_attributes=VERTEX_ATTRIBUTES.size * vertices,
        indices=4 * indices,
        textures=4 * texels,
        instances=INSTANCE.size * instances,
        draw_groups=DRAW_GROUP.size * instances,
        lights=LIGHT.size * lights,
        images=len(images),
    )


def check_fits(
    scene: Scene, limits: dict[str, int], budget: int | None, what: str = ""
) -> SceneBytes:
    """The scene's bytes, or GpuError naming what does not fit: one binding beyond the
    adapter's largest storage binding or buffer, or the whole beyond ``budget``."""
    need = scene_bytes(scene)
    name = what or scene.name or "the scene"
    binding = limits.get("max-storage-buffer-binding-size", 2**27)
    largest = limits.get("max-buffer-size", 2**28)
    for label, n in (
        ("vertex attributes", need.vertex_attributes),
        ("vertex positions", need.vertex_positions),
        ("indices", need.indices),
        ("instance table", need.instances),
    ):
        if n > min(binding, largest):
            raise GpuError(
                f"{name} does not fit the GPU: its {label} take {mib(n)} in one storage buffer, "
                f"the adapter binds at most {mib(min(binding, largest))} "
                "(max-storage-buffer-binding-size; froxel info lists the limits)"
            )
    layers = limits.get("max-texture-array-layers", 256) * BUCKETS
    if need.images > layers:
        raise GpuError(
            f"{name} does not fit the GPU: its {need.images} textures need more than the "
            f"{BUCKETS} texture arrays of {layers // BUCKETS} layers the adapter has "
            "(max-texture-array-layers)"
        )
    if budget is not None and need.total > budget:
        parts = ", ".join(f"{k} {mib(v)}" for k, v in need.as_dict().items() if k != "total")
        raise GpuError(
            f"{name} does not fit the GPU memory budget: it needs {mib(need.total)} ({parts}), "
            f"the budget is {mib(budget)} (Renderer(memory_budget=...), --memory-budget)"
        )
    return need
