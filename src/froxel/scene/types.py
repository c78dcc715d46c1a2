"""Scene data: plain CPU arrays and dataclasses, no GPU. glTF 2.0 semantics and units."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import numpy as np

IDENTITY = np.eye(4)


class AlphaMode(StrEnum):
    OPAQUE = "OPAQUE"
    MASK = "MASK"
    BLEND = "BLEND"


class LightType(StrEnum):
    DIRECTIONAL = "directional"
    POINT = "point"
    SPOT = "spot"


@dataclass
class Sampler:
    """glTF sampler; filters and wraps use the WebGPU names."""

    mag_filter: str = "linear"
    min_filter: str = "linear"
    mipmap_filter: str = "linear"
    use_mipmaps: bool = True
    wrap_s: str = "repeat"
    wrap_t: str = "repeat"


@dataclass
class Image:
    """Decoded RGBA8 pixels, row 0 at the top (glTF UV (0,0) is the top-left corner)."""

    pixels: np.ndarray  # (H, W, 4) uint8
    name: str = ""


@dataclass
class Texture:
    image: int
    sampler: Sampler = field(default_factory=Sampler)
    name: str = ""


@dataclass
class TextureRef:
    """A material's use of a texture: which UV set, KHR_texture_transform, and the scale or
    strength of normal / occlusion textures."""

    texture: int
    texcoord: int = 0
    transform: np.ndarray = field(default_factory=lambda: np.eye(3))  # row-major 3x3 on (u, v, 1)
    scale: float = 1.0


@dataclass
class Material:
    name: str = ""
    base_color_factor: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    base_color_texture: TextureRef | None = None
    metallic_factor: float = 1.0
    roughness_factor: float = 1.0
    metallic_roughness_texture: TextureRef | None = None
    normal_texture: TextureRef | None = None
    occlusion_texture: TextureRef | None = None
    emissive_factor: tuple[float, float, float] = (0.0, 0.0, 0.0)
    emissive_texture: TextureRef | None = None
    emissive_strength: float = 1.0
    alpha_mode: AlphaMode = AlphaMode.OPAQUE
    alpha_cutoff: float = 0.5
    double_sided: bool = False


DEFAULT_MATERIAL = Material(name="default")


@dataclass
class Primitive:
    """A triangle list. Every per-vertex array has the same length N."""

    positions: np.ndarray  # (N, 3) float32
    indices: np.ndarray  # (3T,) uint32
    normals: np.ndarray | None = None  # (N, 3) float32
    tangents: np.ndarray | None = None  # (N, 4) float32, w = bitangent sign
    texcoords: list[np.ndarray] = field(default_factory=list)  # each (N, 2) float32
    colors: np.ndarray | None = None  # (N, 4) float32 linear
    material: int | None = None

    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0] // 3)


@dataclass
class Mesh:
    primitives: list[Primitive]
    name: str = ""


@dataclass
class Light:
    """KHR_lights_punctual: intensity in candela (point, spot) or lux (directional).

    The light shines down its node's -Z axis; ``range`` None means no range was given.
    """

    type: LightType
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    range: float | None = None
    inner_cone_angle: float = 0.0
    outer_cone_angle: float = np.pi / 4
    name: str = ""


@dataclass
class Camera:
    """A glTF camera; it looks down its node's -Z axis with +Y up."""

    type: str = "perspective"  # or "orthographic"
    yfov: float = np.radians(45.0)
    aspect_ratio: float | None = None
    znear: float = 0.05
    zfar: float | None = None  # None: infinite (perspective only)
    xmag: float = 1.0
    ymag: float = 1.0
    name: str = ""


@dataclass
class Node:
    name: str = ""
    matrix: np.ndarray = field(default_factory=lambda: IDENTITY.copy())  # local, row-major 4x4
    children: list[int] = field(default_factory=list)
    mesh: int | None = None
    camera: int | None = None
    light: int | None = None


@dataclass
class CameraView:
    """A camera placed in the world: ``world`` maps camera space to world space."""

    camera: Camera
    world: np.ndarray

    @property
    def position(self) -> np.ndarray:
        return np.asarray(self.world[:3, 3], dtype=np.float64)


@dataclass
class Instance:
    """A mesh or light placed in the world by a node."""

    node: int
    world: np.ndarray


@dataclass
class Scene:
    nodes: list[Node] = field(default_factory=list)
    roots: list[int] = field(default_factory=list)
    meshes: list[Mesh] = field(default_factory=list)
    materials: list[Material] = field(default_factory=list)
    textures: list[Texture] = field(default_factory=list)
    images: list[Image] = field(default_factory=list)
    cameras: list[Camera] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    name: str = ""
    source: Path | None = None
    inputs: list[Path] = field(default_factory=list)  # the files it was read from
    # Changes whenever geometry or materials change, so a GPU upload knows to redo itself.
    version: int = 0
    # Optional procedural animation: sets node transforms for a time in seconds.
    animate: Callable[[float], None] | None = None

    def add_node(self, node: Node, *, root: bool = True) -> int:
        self.nodes.append(node)
        index = len(self.nodes) - 1
        if root:
            self.roots.append(index)
        return index

    def walk(self) -> Iterator[Instance]:
        """Every node with its world matrix, depth first from the roots."""
        stack = [(r, IDENTITY) for r in reversed(self.roots)]
        while stack:
            index, parent = stack.pop()
            node = self.nodes[index]
            world = parent @ node.matrix
            yield Instance(index, world)
            stack.extend((c, world) for c in reversed(node.children))

    def mesh_instances(self) -> list[Instance]:
        return [i for i in self.walk() if self.nodes[i.node].mesh is not None]

    def light_instances(self) -> list[tuple[Light, np.ndarray]]:
        return [
            (self.lights[light], i.world)
            for i in self.walk()
            if (light := self.nodes[i.node].light) is not None
        ]

    def camera_views(self) -> list[CameraView]:
        return [
            CameraView(self.cameras[cam], i.world)
            for i in self.walk()
            if (cam := self.nodes[i.node].camera) is not None
        ]

    def bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        """World-space axis-aligned bounds of every drawn mesh, or None for an empty scene."""
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for inst in self.mesh_instances():
            mesh = self.meshes[self.nodes[inst.node].mesh]  # type: ignore[index]
            for prim in mesh.primitives:
                if prim.vertex_count == 0:
                    continue
                p = prim.positions.astype(np.float64)
                pmin, pmax = p.min(axis=0), p.max(axis=0)
                corners = np.array(
                    [
                        [x, y, z, 1.0]
                        for x in (pmin[0], pmax[0])
                        for y in (pmin[1], pmax[1])
                        for z in (pmin[2], pmax[2])
                    ]
                )
                w = corners @ inst.world.T
                lo = np.minimum(lo, w[:, :3].min(axis=0))
                hi = np.maximum(hi, w[:, :3].max(axis=0))
        if not np.all(np.isfinite(lo)):
            return None
        return lo, hi
