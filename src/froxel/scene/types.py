"""Scene data: plain CPU arrays and dataclasses, no GPU. glTF 2.0 semantics and units."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from froxel.scene.animation import Animation, Skin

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


# --- material extensions: pure data, read by scene/gltf_materials.py -----------------------
# Each texture's channels are the extension's: the comment names the ones it uses. Colour
# textures (sheen and specular colour) hold sRGB; every other one is linear.


@dataclass
class Specular:
    """KHR_materials_specular: the dielectric F0 scale (A channel of ``texture``) and its
    colour (RGB of ``color_texture``)."""

    factor: float = 1.0
    texture: TextureRef | None = None  # A
    color_factor: tuple[float, float, float] = (1.0, 1.0, 1.0)
    color_texture: TextureRef | None = None  # RGB, sRGB


@dataclass
class Clearcoat:
    """KHR_materials_clearcoat: a GGX layer of IOR 1.5 over the base, with its own normal."""

    factor: float = 0.0
    texture: TextureRef | None = None  # R
    roughness_factor: float = 0.0
    roughness_texture: TextureRef | None = None  # G
    normal_texture: TextureRef | None = None  # RGB, with scale


@dataclass
class Sheen:
    """KHR_materials_sheen: a Charlie-distributed retro-reflective layer (cloth, dust)."""

    color_factor: tuple[float, float, float] = (0.0, 0.0, 0.0)
    color_texture: TextureRef | None = None  # RGB, sRGB
    roughness_factor: float = 0.0
    roughness_texture: TextureRef | None = None  # A


@dataclass
class Iridescence:
    """KHR_materials_iridescence: a thin film (thickness in nanometres) over the base."""

    factor: float = 0.0
    texture: TextureRef | None = None  # R
    ior: float = 1.3
    thickness_minimum: float = 100.0
    thickness_maximum: float = 400.0
    thickness_texture: TextureRef | None = None  # G: mix(minimum, maximum, g)


@dataclass
class Anisotropy:
    """KHR_materials_anisotropy: GGX stretched along a tangent-space direction."""

    strength: float = 0.0
    rotation: float = 0.0  # radians, counter-clockwise from the tangent
    texture: TextureRef | None = None  # RG: direction in [-1, 1]^2, B: strength


@dataclass
class Transmission:
    """KHR_materials_transmission: the fraction of light the dielectric base lets through
    (refracting the opaque frame behind it: docs/transparency.md)."""

    factor: float = 0.0
    texture: TextureRef | None = None  # R


@dataclass
class Volume:
    """KHR_materials_volume: the thickness (object-space units; 0 = thin-walled) light travels
    through a transmissive material, and its Beer-Lambert attenuation."""

    thickness_factor: float = 0.0
    thickness_texture: TextureRef | None = None  # G
    attenuation_distance: float = float("inf")
    attenuation_color: tuple[float, float, float] = (1.0, 1.0, 1.0)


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
    # Extensions; None where the material does not use one.
    ior: float = 1.5  # KHR_materials_ior (0 is allowed: F0 = 1)
    specular: Specular | None = None
    clearcoat: Clearcoat | None = None
    sheen: Sheen | None = None
    iridescence: Iridescence | None = None
    anisotropy: Anisotropy | None = None
    transmission: Transmission | None = None
    volume: Volume | None = None
    dispersion: float = 0.0  # KHR_materials_dispersion: Abbe-number form, 0 = none
    unlit: bool = False  # KHR_materials_unlit


DEFAULT_MATERIAL = Material(name="default")


@dataclass
class MorphTarget:
    """One morph target of a primitive: per-vertex displacements (N, 3) float32, or None."""

    positions: np.ndarray | None = None
    normals: np.ndarray | None = None
    tangents: np.ndarray | None = None  # xyz only: glTF morphs no handedness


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
    # Skinning: JOINTS_n (N, 4) uint16 indices into the skin's joints, WEIGHTS_n (N, 4) float32;
    # one entry per set (4 influences each, 8 with JOINTS_1/WEIGHTS_1).
    joints: list[np.ndarray] = field(default_factory=list)
    joint_weights: list[np.ndarray] = field(default_factory=list)
    targets: list[MorphTarget] = field(default_factory=list)
    # KHR_materials_variants: variant index -> material; ``material`` is the one in use, and
    # ``default_material`` the one without a variant selected.
    variant_materials: dict[int, int] = field(default_factory=dict)
    default_material: int | None = None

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
    weights: np.ndarray | None = None  # default morph weights, one per target


@dataclass
class Light:
    """KHR_lights_punctual: intensity in candela (point, spot) or lux (directional).

    The light shines down its node's -Z axis; ``range`` None means no range was given.
    ``casts_shadows`` and ``source_radius`` are froxel's (glTF says nothing of shadows: every
    light casts, within the renderer's shadow budget). ``source_radius`` sizes the emitter for
    soft shadows (contact-hardening PCSS with maps, sampled over frames with ``rt``): a sphere's
    radius in metres for point and spot lights, the angular radius in radians for directional
    ones; 0 keeps the punctual light's hard shadows.
    """

    type: LightType
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    range: float | None = None
    inner_cone_angle: float = 0.0
    outer_cone_angle: float = np.pi / 4
    name: str = ""
    casts_shadows: bool = True
    source_radius: float = 0.0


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
    # The TRS the matrix was made of (None for a node given by ``matrix``); animations change
    # its parts and rebuild ``matrix``.
    trs: TRS | None = None
    skin: int | None = None
    weights: np.ndarray | None = None  # morph weights of this node's mesh (None: the mesh's)
    # Shadows of the mesh this node places (froxel's, not glTF's): whether it occludes lights,
    # and whether shadows fall on it.
    casts_shadows: bool = True
    receives_shadows: bool = True
    # Semantic class (glTF node extras "class", or scene.semantics.label_nodes): a name looked
    # up in a class table, or the semantic id itself; None inherits the parent's.
    semantic_class: str | int | None = None


@dataclass
class TRS:
    """A node's translation, rotation (unit quaternion x, y, z, w) and scale."""

    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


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
    # glTF animations and skins (froxel.scene.animation), KHR_materials_variants names.
    animations: list[Animation] = field(default_factory=list)
    skins: list[Skin] = field(default_factory=list)
    variants: list[str] = field(default_factory=list)
    active_variant: str | None = None
    # Changes whenever node matrices or morph weights change (set_time), so a renderer knows
    # to re-read transforms (GpuScene.update_transforms) without a full upload.
    transforms_version: int = 0

    def set_time(self, t: float, animation: int = 0) -> None:
        """Pose the scene at time ``t`` (seconds) of glTF animation ``animation``: node TRS and
        morph weights as the animation's channels give them (froxel.scene.animation)."""
        if not 0 <= animation < len(self.animations):
            raise ValueError(
                f"the scene has {len(self.animations)} animation(s); {animation} is not one"
            )
        self.animations[animation].apply(self, t)
        self.transforms_version += 1

    def select_variant(self, name: str | None) -> None:
        """Switch every primitive to its KHR_materials_variants material for ``name`` (None:
        the default materials). Bumps ``version``: draws keep their material per upload."""
        if name is not None and name not in self.variants:
            known = ", ".join(repr(v) for v in self.variants) or "none"
            raise ValueError(f"no material variant {name!r} (the scene has: {known})")
        index = None if name is None else self.variants.index(name)
        for mesh in self.meshes:
            for prim in mesh.primitives:
                if prim.variant_materials:
                    chosen = None if index is None else prim.variant_materials.get(index)
                    prim.material = prim.default_material if chosen is None else chosen
        self.active_variant = name
        self.version += 1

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
