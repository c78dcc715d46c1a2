"""A drop-in for the parts of pyrender's API that scripts use, rendered by froxel.

``import froxel.compat.pyrender as pyrender`` and keep the script: Scene, Node, Mesh
(``from_trimesh``), Primitive, MetallicRoughnessMaterial, Texture, the cameras and lights, and
``OffscreenRenderer.render(scene, flags)`` returning colour and depth in pyrender's conventions
(OpenGL camera looking down -z, y up; depth = camera-space z, 0 where nothing was drawn).
Light intensities keep their units (lux, candela) and images their look: no tone mapping, no
exposure, gamma-encoded output, ambient light as a uniform environment. docs/pyrender.md says
what differs and what is not covered. Mesh.from_trimesh follows pyrender 0.1.45 (MIT licence).

trimesh is not needed to import this module: from_trimesh reads the attributes of what it gets.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Iterable, Sequence
from enum import IntFlag
from typing import Any

import numpy as np

from froxel.render.renderer import Renderer
from froxel.scene import types as fx
from froxel.scene.camera import IntrinsicsCamera as _Intrinsics
from froxel.scene.transforms import quaternion_matrix, trs

# The pyrender release whose API this follows (scripts print pyrender.__version__).
__version__ = "0.1.45+froxel"

__all__ = [
    "GLTF",
    "Camera",
    "DirectionalLight",
    "IntrinsicsCamera",
    "Light",
    "Material",
    "Mesh",
    "MetallicRoughnessMaterial",
    "Node",
    "OffscreenRenderer",
    "OrthographicCamera",
    "PerspectiveCamera",
    "PointLight",
    "Primitive",
    "RenderFlags",
    "Scene",
    "SpotLight",
    "Texture",
]


class RenderFlags(IntFlag):
    """pyrender's flags, with its values."""

    NONE = 0
    DEPTH_ONLY = 1
    OFFSCREEN = 2
    FLIP_WIREFRAME = 4
    ALL_WIREFRAME = 8
    ALL_SOLID = 16
    SHADOWS_DIRECTIONAL = 32
    SHADOWS_POINT = 64
    SHADOWS_SPOT = 128
    SHADOWS_ALL = 32 | 64 | 128
    VERTEX_NORMALS = 256
    FACE_NORMALS = 512
    SKIP_CULL_FACES = 1024
    RGBA = 2048
    FLAT = 4096
    SEG = 8192


class GLTF:
    """Primitive modes (glTF numbering)."""

    POINTS = 0
    LINES = 1
    LINE_LOOP = 2
    LINE_STRIP = 3
    TRIANGLES = 4
    TRIANGLE_STRIP = 5
    TRIANGLE_FAN = 6


_UNSUPPORTED_FLAGS = {
    RenderFlags.FLIP_WIREFRAME: "wireframes",
    RenderFlags.ALL_WIREFRAME: "wireframes",
    RenderFlags.VERTEX_NORMALS: "normal visualisation",
    RenderFlags.FACE_NORMALS: "normal visualisation",
    RenderFlags.FLAT: "flat shading",
}
# pyrender's shadow flags: which light types cast shadow maps (froxel's --shadows maps).
_SHADOW_FLAGS = {
    fx.LightType.DIRECTIONAL: RenderFlags.SHADOWS_DIRECTIONAL,
    fx.LightType.POINT: RenderFlags.SHADOWS_POINT,
    fx.LightType.SPOT: RenderFlags.SHADOWS_SPOT,
}


def format_color(value: Any, length: int) -> np.ndarray:
    """pyrender's format_color_vector: integers are 0..255, floats 0..1, padded with ones."""
    if isinstance(value, int | np.integer):
        value = value / 255.0
    if isinstance(value, float):
        value = np.repeat(value, length)
    v = np.asarray(value).squeeze()
    if np.issubdtype(v.dtype, np.integer):
        v = v / 255.0
    if v.ndim != 1:
        raise ValueError("a colour must be a 1-D vector")
    if v.shape[0] < length:
        v = np.concatenate([v, np.ones(length - v.shape[0])])
    return v[:length].astype(np.float64)


# --- materials and meshes ---------------------------------------------------------------------
class Texture:
    """An image: ``source`` is an (H, W[, C]) array (uint8 0..255 or float 0..1) or a PIL image."""

    def __init__(
        self,
        name: str | None = None,
        sampler: Any = None,
        source: Any = None,
        source_channels: str | None = None,
        width: int | None = None,
        height: int | None = None,
        tex_type: Any = None,
        data_format: Any = None,
    ) -> None:
        if source is None:
            raise NotImplementedError("froxel's pyrender Texture needs a source image")
        self.name, self.sampler, self.source = name, sampler, source

    def rgba8(self) -> np.ndarray:
        a = np.asarray(self.source)
        if a.dtype != np.uint8:
            a = np.clip(np.round(a.astype(np.float64) * 255.0), 0, 255).astype(np.uint8)
        if a.ndim == 2:
            a = a[..., None]
        if a.shape[2] == 1:
            a = np.repeat(a, 3, axis=2)
        if a.shape[2] == 2:  # grey + alpha
            a = np.concatenate([np.repeat(a[..., :1], 3, axis=2), a[..., 1:]], axis=2)
        if a.shape[2] == 3:
            a = np.concatenate([a, np.full((*a.shape[:2], 1), 255, np.uint8)], axis=2)
        return np.ascontiguousarray(a[..., :4])


def _texture(value: Any) -> Texture | None:
    if value is None or isinstance(value, Texture):
        return value
    return Texture(source=value)  # a numpy array or PIL image, as trimesh materials hold


class Material:
    """pyrender's Material base: the fields shared by its material models."""

    def __init__(
        self,
        name: str | None = None,
        normalTexture: Any = None,
        occlusionTexture: Any = None,
        emissiveTexture: Any = None,
        emissiveFactor: Any = None,
        alphaMode: str | None = None,
        alphaCutoff: float | None = None,
        doubleSided: bool = False,
        smooth: bool = True,
        wireframe: bool = False,
    ) -> None:
        self.name = name
        self.normalTexture = _texture(normalTexture)
        self.occlusionTexture = _texture(occlusionTexture)
        self.emissiveTexture = _texture(emissiveTexture)
        self.emissiveFactor = (
            np.zeros(3) if emissiveFactor is None else format_color(emissiveFactor, 3)
        )
        self.alphaMode = alphaMode or "OPAQUE"
        self.alphaCutoff = 0.5 if alphaCutoff is None else float(alphaCutoff)
        self.doubleSided, self.smooth, self.wireframe = doubleSided, smooth, wireframe


class MetallicRoughnessMaterial(Material):
    def __init__(
        self,
        name: str | None = None,
        normalTexture: Any = None,
        occlusionTexture: Any = None,
        emissiveTexture: Any = None,
        emissiveFactor: Any = None,
        alphaMode: str | None = None,
        alphaCutoff: float | None = None,
        doubleSided: bool = False,
        smooth: bool = True,
        wireframe: bool = False,
        baseColorFactor: Any = None,
        baseColorTexture: Any = None,
        metallicFactor: float = 1.0,
        roughnessFactor: float = 1.0,
        metallicRoughnessTexture: Any = None,
    ) -> None:
        super().__init__(
            name,
            normalTexture,
            occlusionTexture,
            emissiveTexture,
            emissiveFactor,
            alphaMode,
            alphaCutoff,
            doubleSided,
            smooth,
            wireframe,
        )
        self.baseColorFactor = (
            np.ones(4) if baseColorFactor is None else format_color(baseColorFactor, 4)
        )
        self.baseColorTexture = _texture(baseColorTexture)
        self.metallicFactor = float(metallicFactor)
        self.roughnessFactor = float(roughnessFactor)
        self.metallicRoughnessTexture = _texture(metallicRoughnessTexture)


def _default_material(base: float) -> MetallicRoughnessMaterial:
    return MetallicRoughnessMaterial(
        alphaMode="BLEND",
        baseColorFactor=[base, base, base, 1.0],
        metallicFactor=0.2,
        roughnessFactor=0.8,
    )


class Primitive:
    """Triangles (other modes are not covered); ``poses`` (N, 4, 4) instances it N times."""

    def __init__(
        self,
        positions: Any,
        normals: Any = None,
        tangents: Any = None,
        texcoord_0: Any = None,
        texcoord_1: Any = None,
        color_0: Any = None,
        joints_0: Any = None,
        weights_0: Any = None,
        indices: Any = None,
        material: Material | None = None,
        mode: int | None = None,
        targets: Any = None,
        poses: Any = None,
    ) -> None:
        mode = GLTF.TRIANGLES if mode is None else mode
        if mode != GLTF.TRIANGLES:
            raise NotImplementedError(
                "froxel's pyrender shim draws triangles only (no points or lines)"
            )
        if joints_0 is not None or weights_0 is not None or targets is not None:
            raise NotImplementedError("froxel's pyrender shim has no skins or morph targets")
        self.positions = np.asarray(positions, np.float32).reshape(-1, 3)
        self.normals = None if normals is None else np.asarray(normals, np.float32).reshape(-1, 3)
        self.tangents = (
            None if tangents is None else np.asarray(tangents, np.float32).reshape(-1, 4)
        )
        self.texcoord_0 = None if texcoord_0 is None else np.asarray(texcoord_0, np.float32)
        self.texcoord_1 = None if texcoord_1 is None else np.asarray(texcoord_1, np.float32)
        self.color_0 = None if color_0 is None else _colors(color_0)
        if indices is None:
            self.indices = np.arange(len(self.positions), dtype=np.uint32)
        else:
            self.indices = np.asarray(indices).astype(np.uint32).ravel()
        self.material = material if material is not None else _default_material(0.5)
        self.mode = mode
        self.poses = None if poses is None else np.asarray(poses, np.float64).reshape(-1, 4, 4)

    @property
    def bounds(self) -> np.ndarray:
        """Axis-aligned bounds, over every instance when there are poses."""
        lo, hi = self.positions.min(axis=0), self.positions.max(axis=0)
        if self.poses is None:
            return np.array([lo, hi])
        corners = np.array(
            [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        placed = np.einsum("pij,cj->pci", self.poses, corners)[..., :3].reshape(-1, 3)
        return np.array([placed.min(axis=0), placed.max(axis=0)])


def _colors(value: Any) -> np.ndarray:
    c = np.asarray(value)
    c = c / 255.0 if np.issubdtype(c.dtype, np.integer) else c.astype(np.float64)
    if c.shape[1] == 3:
        c = np.concatenate([c, np.ones((len(c), 1))], axis=1)
    return c[:, :4].astype(np.float32)


class Mesh:
    def __init__(
        self,
        primitives: Sequence[Primitive],
        name: str | None = None,
        weights: Any = None,
        is_visible: bool = True,
    ) -> None:
        self.primitives, self.name, self.weights, self.is_visible = (
            list(primitives),
            name,
            weights,
            is_visible,
        )

    @property
    def bounds(self) -> np.ndarray:
        b = np.array([p.bounds for p in self.primitives])
        return np.array([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])

    @staticmethod
    def from_points(*args: Any, **kwargs: Any) -> Mesh:
        raise NotImplementedError("froxel draws triangles only: Mesh.from_points is not covered")

    @staticmethod
    def from_trimesh(
        mesh: Any,
        material: Material | None = None,
        is_visible: bool = True,
        poses: Any = None,
        wireframe: bool = False,
        smooth: bool = True,
    ) -> Mesh:
        """As pyrender: smooth meshes share vertices (vertex normals); ``smooth=False`` splits
        them (face normals). Vertex and face colours, UVs and trimesh materials are kept."""
        if wireframe:
            raise NotImplementedError("froxel's pyrender shim draws no wireframes")
        meshes = list(mesh) if isinstance(mesh, list | tuple | set | np.ndarray) else [mesh]
        primitives = []
        for m in meshes:
            faces = np.asarray(m.faces)
            if smooth:
                positions = np.asarray(m.vertices)
                normals = np.asarray(m.vertex_normals)
                indices = faces
            else:
                positions = np.asarray(m.vertices)[faces].reshape(-1, 3)
                normals = np.repeat(np.asarray(m.face_normals), 3, axis=0)
                indices = None
            colors, uv, prim_material = _trimesh_props(m, smooth, material)
            if material is not None:
                prim_material = copy.deepcopy(material)
            if prim_material is None:
                prim_material = _default_material(0.3)
            primitives.append(
                Primitive(
                    positions=positions,
                    normals=normals,
                    texcoord_0=uv,
                    color_0=colors,
                    indices=indices,
                    material=prim_material,
                    poses=poses,
                )
            )
        return Mesh(primitives, is_visible=is_visible)


def _trimesh_props(
    m: Any, smooth: bool, material: Material | None
) -> tuple[np.ndarray | None, np.ndarray | None, Material | None]:
    """pyrender's _get_trimesh_props: vertex/face colours, UVs and the material of a trimesh."""
    visual = m.visual
    colors = uv = None
    if not getattr(visual, "defined", False):
        return colors, uv, material
    faces = np.asarray(m.faces)
    if material is None and visual.kind in ("vertex", "face"):
        if visual.kind == "vertex":
            vc = np.asarray(visual.vertex_colors)
            colors = vc if smooth else vc[faces].reshape(-1, vc.shape[1])
        elif smooth:
            raise ValueError("Cannot use face colors with a smooth mesh")
        else:
            colors = np.repeat(np.asarray(visual.face_colors), 3, axis=0)
        material = _default_material(1.0)
    if visual.kind == "texture":
        if getattr(visual, "uv", None) is not None:
            coords = np.asarray(visual.uv)
            uv = coords if smooth else coords[faces].reshape(-1, coords.shape[1])
        if material is None:
            mat = visual.material
            kind = type(mat).__name__
            if kind == "PBRMaterial":
                material = MetallicRoughnessMaterial(
                    normalTexture=mat.normalTexture,
                    occlusionTexture=mat.occlusionTexture,
                    emissiveTexture=mat.emissiveTexture,
                    emissiveFactor=mat.emissiveFactor,
                    alphaMode="BLEND",
                    baseColorFactor=mat.baseColorFactor,
                    baseColorTexture=mat.baseColorTexture,
                    metallicFactor=mat.metallicFactor,
                    roughnessFactor=mat.roughnessFactor,
                    metallicRoughnessTexture=mat.metallicRoughnessTexture,
                    doubleSided=mat.doubleSided,
                    alphaCutoff=mat.alphaCutoff,
                )
            elif kind == "SimpleMaterial":
                gloss = mat.kwargs.get("Ns", 1.0)
                gloss = float(gloss[0]) if isinstance(gloss, list) else float(gloss)
                material = MetallicRoughnessMaterial(
                    alphaMode="BLEND",
                    roughnessFactor=(2 / (gloss + 2)) ** 0.25,
                    baseColorFactor=mat.diffuse,
                    baseColorTexture=mat.image,
                )
            elif isinstance(mat, Material):
                material = mat
    return None if colors is None else _colors(colors), uv, material


# --- cameras and lights -----------------------------------------------------------------------
class Camera:
    def __init__(
        self, znear: float = 0.05, zfar: float | None = None, name: str | None = None
    ) -> None:
        self.znear, self.zfar, self.name = float(znear), zfar, name

    def get_projection_matrix(self, width: int, height: int) -> np.ndarray:
        raise NotImplementedError

    def _froxel(self, width: int, height: int) -> fx.Camera:
        raise NotImplementedError


class PerspectiveCamera(Camera):
    def __init__(
        self,
        yfov: float,
        znear: float = 0.05,
        zfar: float | None = None,
        aspectRatio: float | None = None,
        name: str | None = None,
    ) -> None:
        super().__init__(znear, zfar, name)
        self.yfov, self.aspectRatio = float(yfov), aspectRatio

    def get_projection_matrix(self, width: int, height: int) -> np.ndarray:
        a = self.aspectRatio or width / height
        t = math.tan(self.yfov / 2.0)
        n, f = self.znear, self.zfar
        P = np.zeros((4, 4))
        P[0, 0], P[1, 1], P[3, 2] = 1.0 / (a * t), 1.0 / t, -1.0
        P[2, 2:] = (-1.0, -2.0 * n) if f is None else ((f + n) / (n - f), 2 * f * n / (n - f))
        return P

    def _froxel(self, width: int, height: int) -> fx.Camera:
        # pyrender stretches to aspectRatio when one is given: intrinsics say exactly that.
        a = self.aspectRatio or width / height
        fy = height / (2.0 * math.tan(self.yfov / 2.0))
        fx_ = width / (2.0 * a * math.tan(self.yfov / 2.0))
        return _Intrinsics(
            fx=fx_,
            fy=fy,
            cx=width / 2 - 0.5,
            cy=height / 2 - 0.5,
            width=width,
            height=height,
            znear=self.znear,
            zfar=self.zfar,
        )


class IntrinsicsCamera(Camera):
    """pyrender's intrinsics: (cx, cy) measured from the image corner, so (W/2, H/2) is the
    centre; froxel's OpenCV K has cx - 0.5, cy - 0.5 (the centre of pixel 0 is 0)."""

    def __init__(
        self,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        znear: float = 0.05,
        zfar: float | None = 100.0,
        name: str | None = None,
    ) -> None:
        super().__init__(znear, zfar, name)
        self.fx, self.fy, self.cx, self.cy = float(fx), float(fy), float(cx), float(cy)

    def get_projection_matrix(self, width: int, height: int) -> np.ndarray:
        n, f = self.znear, self.zfar
        P = np.zeros((4, 4))
        P[0, 0], P[1, 1] = 2.0 * self.fx / width, 2.0 * self.fy / height
        P[0, 2], P[1, 2] = 1.0 - 2.0 * self.cx / width, 2.0 * self.cy / height - 1.0
        P[3, 2] = -1.0
        P[2, 2:] = (-1.0, -2.0 * n) if f is None else ((f + n) / (n - f), 2 * f * n / (n - f))
        return P

    def _froxel(self, width: int, height: int) -> fx.Camera:
        return _Intrinsics(
            fx=self.fx,
            fy=self.fy,
            cx=self.cx - 0.5,
            cy=self.cy - 0.5,
            width=width,
            height=height,
            znear=self.znear,
            zfar=self.zfar,
        )


class OrthographicCamera(Camera):
    """froxel keeps ``ymag`` and widens x to the viewport (pyrender uses ``xmag`` as given)."""

    def __init__(
        self,
        xmag: float,
        ymag: float,
        znear: float = 0.05,
        zfar: float = 100.0,
        name: str | None = None,
    ) -> None:
        super().__init__(znear, zfar, name)
        self.xmag, self.ymag = float(xmag), float(ymag)

    def get_projection_matrix(self, width: int, height: int) -> np.ndarray:
        n, f = self.znear, float(self.zfar or 100.0)
        P = np.eye(4)
        P[0, 0], P[1, 1] = 1.0 / self.xmag, 1.0 / self.ymag
        P[2, 2], P[2, 3] = 2.0 / (n - f), (f + n) / (n - f)
        return P

    def _froxel(self, width: int, height: int) -> fx.Camera:
        return fx.Camera(
            type="orthographic", xmag=self.xmag, ymag=self.ymag, znear=self.znear, zfar=self.zfar
        )


class Light:
    def __init__(self, color: Any = None, intensity: float = 1.0, name: str | None = None) -> None:
        self.color = np.ones(3) if color is None else format_color(color, 3)
        self.intensity, self.name = float(intensity), name

    def _froxel(self) -> fx.Light:
        raise NotImplementedError


class DirectionalLight(Light):
    """Illuminance in lux, as pyrender (and glTF)."""

    def _froxel(self) -> fx.Light:
        return fx.Light(fx.LightType.DIRECTIONAL, tuple(self.color), self.intensity)


class PointLight(Light):
    """Luminous intensity in candela; ``range`` applies glTF's smooth window (pyrender
    ignores it when shading)."""

    def __init__(
        self,
        color: Any = None,
        intensity: float = 1.0,
        name: str | None = None,
        range: float | None = None,
    ) -> None:
        super().__init__(color, intensity, name)
        self.range = range

    def _froxel(self) -> fx.Light:
        return fx.Light(fx.LightType.POINT, tuple(self.color), self.intensity, self.range)


class SpotLight(PointLight):
    def __init__(
        self,
        color: Any = None,
        intensity: float = 1.0,
        name: str | None = None,
        range: float | None = None,
        innerConeAngle: float = 0.0,
        outerConeAngle: float = math.pi / 4.0,
    ) -> None:
        super().__init__(color, intensity, name, range)
        self.innerConeAngle, self.outerConeAngle = float(innerConeAngle), float(outerConeAngle)

    def _froxel(self) -> fx.Light:
        return fx.Light(
            fx.LightType.SPOT,
            tuple(self.color),
            self.intensity,
            self.range,
            self.innerConeAngle,
            self.outerConeAngle,
        )


# --- nodes and scenes -------------------------------------------------------------------------
def _quaternion(m: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of the rotation part of ``m`` (scale divided out)."""
    r = m[:3, :3] / np.linalg.norm(m[:3, :3], axis=0)
    w = math.sqrt(max(0.0, 1.0 + r[0, 0] + r[1, 1] + r[2, 2])) / 2.0
    x = math.copysign(
        math.sqrt(max(0.0, 1.0 + r[0, 0] - r[1, 1] - r[2, 2])) / 2.0, r[2, 1] - r[1, 2]
    )
    y = math.copysign(
        math.sqrt(max(0.0, 1.0 - r[0, 0] + r[1, 1] - r[2, 2])) / 2.0, r[0, 2] - r[2, 0]
    )
    z = math.copysign(
        math.sqrt(max(0.0, 1.0 - r[0, 0] - r[1, 1] + r[2, 2])) / 2.0, r[1, 0] - r[0, 1]
    )
    return np.array([x, y, z, w])


class Node:
    def __init__(
        self,
        name: str | None = None,
        camera: Camera | None = None,
        children: Iterable[Node] | None = None,
        skin: Any = None,
        matrix: Any = None,
        mesh: Mesh | None = None,
        light: Light | None = None,
        rotation: Any = None,
        scale: Any = None,
        translation: Any = None,
        weights: Any = None,
    ) -> None:
        if skin is not None:
            raise NotImplementedError("froxel's pyrender shim has no skins")
        self.name, self.camera, self.mesh, self.light = name, camera, mesh, light
        self.children = list(children or [])
        self.weights = weights
        if matrix is not None:
            self.matrix = matrix
        else:
            self.matrix = trs(
                translation if translation is not None else (0.0, 0.0, 0.0),
                rotation if rotation is not None else (0.0, 0.0, 0.0, 1.0),
                scale if scale is not None else (1.0, 1.0, 1.0),
            )

    @property
    def matrix(self) -> np.ndarray:
        return self._matrix.copy()

    @matrix.setter
    def matrix(self, value: Any) -> None:
        m = np.asarray(value, dtype=np.float64)
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise ValueError("a node matrix must be a finite 4x4 matrix")
        self._matrix = m.copy()

    @property
    def translation(self) -> np.ndarray:
        return self._matrix[:3, 3].copy()

    @translation.setter
    def translation(self, value: Any) -> None:
        self._matrix[:3, 3] = np.asarray(value, float)

    @property
    def scale(self) -> np.ndarray:
        return np.linalg.norm(self._matrix[:3, :3], axis=0)

    @property
    def rotation(self) -> np.ndarray:
        return _quaternion(self._matrix)

    @rotation.setter
    def rotation(self, value: Any) -> None:
        self._matrix[:3, :3] = quaternion_matrix(value) * self.scale[None, :]


class Scene:
    """Nodes in a hierarchy; ``bg_color`` (RGBA, default white) fills empty pixels and
    ``ambient_light`` (RGB) lights every surface evenly."""

    def __init__(
        self,
        nodes: Iterable[Node] | None = None,
        bg_color: Any = None,
        ambient_light: Any = None,
        name: str | None = None,
    ) -> None:
        self.bg_color = np.ones(4) if bg_color is None else format_color(bg_color, 4)
        self.ambient_light = (
            np.zeros(3) if ambient_light is None else format_color(ambient_light, 3)
        )
        self.name = name
        self._parent: dict[Node, Node | None] = {}
        self._main_camera_node: Node | None = None
        self.version = 0  # bumped when the node set changes (froxel then rebuilds its scene)
        for node in nodes or []:
            self.add_node(node)

    # pyrender's read-only views
    @property
    def nodes(self) -> set[Node]:
        return set(self._parent)

    @property
    def mesh_nodes(self) -> set[Node]:
        return {n for n in self._parent if n.mesh is not None}

    @property
    def light_nodes(self) -> set[Node]:
        return {n for n in self._parent if n.light is not None}

    @property
    def camera_nodes(self) -> set[Node]:
        return {n for n in self._parent if n.camera is not None}

    @property
    def meshes(self) -> set[Mesh]:
        return {n.mesh for n in self._parent if n.mesh is not None}

    @property
    def lights(self) -> set[Light]:
        return {n.light for n in self._parent if n.light is not None}

    @property
    def cameras(self) -> set[Camera]:
        return {n.camera for n in self._parent if n.camera is not None}

    @property
    def main_camera_node(self) -> Node | None:
        return self._main_camera_node

    @main_camera_node.setter
    def main_camera_node(self, value: Node) -> None:
        if value not in self._parent:
            raise ValueError("New main camera node must already be in scene")
        self._main_camera_node = value

    def add(
        self,
        obj: Mesh | Light | Camera,
        name: str | None = None,
        pose: Any = None,
        parent_node: Node | None = None,
        parent_name: str | None = None,
    ) -> Node:
        node = Node(name=name, matrix=np.eye(4) if pose is None else pose)
        if isinstance(obj, Mesh):
            node.mesh = obj
        elif isinstance(obj, Light):
            node.light = obj
        elif isinstance(obj, Camera):
            node.camera = obj
        else:
            raise TypeError("Unrecognized object type")
        if parent_node is None and parent_name is not None:
            found = self.get_nodes(name=parent_name)
            if len(found) != 1:
                raise ValueError(f"{len(found)} nodes are named {parent_name!r}; need one")
            parent_node = found.pop()
        self.add_node(node, parent_node)
        return node

    def add_node(self, node: Node, parent_node: Node | None = None) -> None:
        if parent_node is not None and parent_node not in self._parent:
            raise ValueError("Parent node must already be in scene")
        if node in self._parent:
            raise ValueError("Node is already in the scene")
        self._parent[node] = parent_node
        if parent_node is not None and node not in parent_node.children:
            parent_node.children.append(node)
        if node.camera is not None and self._main_camera_node is None:
            self._main_camera_node = node
        for child in list(node.children):
            if child not in self._parent:
                self.add_node(child, node)
        self.version += 1

    def has_node(self, node: Node) -> bool:
        return node in self._parent

    def remove_node(self, node: Node) -> None:
        for child in list(node.children):
            self.remove_node(child)
        parent = self._parent.pop(node)
        if parent is not None and node in parent.children:
            parent.children.remove(node)
        if self._main_camera_node is node:
            self._main_camera_node = next(iter(self.camera_nodes), None)
        self.version += 1

    def get_nodes(
        self,
        node: Node | None = None,
        name: str | None = None,
        obj: Any = None,
        obj_name: str | None = None,
    ) -> set[Node]:
        out = set(self._parent) if node is None else ({node} & set(self._parent))
        if name is not None:
            out = {n for n in out if n.name == name}
        if obj is not None:
            out = {n for n in out if obj in (n.mesh, n.light, n.camera)}
        if obj_name is not None:
            out = {
                n
                for n in out
                if any(getattr(o, "name", None) == obj_name for o in (n.mesh, n.light, n.camera))
            }
        return out

    def get_pose(self, node: Node) -> np.ndarray:
        """World pose of ``node``."""
        pose = node.matrix
        parent = self._parent[node]
        while parent is not None:
            pose = parent.matrix @ pose
            parent = self._parent[parent]
        return pose

    def set_pose(self, node: Node, pose: Any) -> None:
        """Set ``node``'s pose relative to its parent."""
        if node not in self._parent:
            raise ValueError("Node must already be in scene")
        node.matrix = pose

    def clear(self) -> None:
        for node in [n for n, p in self._parent.items() if p is None]:
            self.remove_node(node)

    @property
    def bounds(self) -> np.ndarray:
        corners = []
        for node in self.mesh_nodes:
            assert node.mesh is not None
            lo, hi = node.mesh.bounds
            box = np.array(
                [
                    [x, y, z, 1.0]
                    for x in (lo[0], hi[0])
                    for y in (lo[1], hi[1])
                    for z in (lo[2], hi[2])
                ]
            )
            corners.append(box @ self.get_pose(node).T)
        if not corners:
            return np.zeros((2, 3))
        c = np.concatenate(corners)[:, :3]
        return np.array([c.min(axis=0), c.max(axis=0)])

    @property
    def centroid(self) -> np.ndarray:
        return np.mean(self.bounds, axis=0)

    @property
    def extents(self) -> np.ndarray:
        return self.bounds[1] - self.bounds[0]

    @property
    def scale(self) -> float:
        return float(np.linalg.norm(self.extents))

    @staticmethod
    def from_trimesh_scene(
        trimesh_scene: Any, bg_color: Any = None, ambient_light: Any = None
    ) -> Scene:
        scene = Scene(bg_color=bg_color, ambient_light=ambient_light)
        for name, geometry in trimesh_scene.geometry.items():
            mesh = Mesh.from_trimesh(geometry)
            for node_name in trimesh_scene.graph.geometry_nodes.get(name, []):
                pose, _ = trimesh_scene.graph.get(node_name)
                scene.add(mesh, name=node_name, pose=pose)
        return scene


# --- rendering --------------------------------------------------------------------------------
def _srgb_to_linear(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


class _Converted:
    """The froxel copy of a pyrender scene and which froxel node stands for each pyrender node."""

    def __init__(self, scene: Scene, double_sided: bool) -> None:
        self.version, self.double_sided = scene.version, double_sided
        self.scene = fx.Scene(name=scene.name or "pyrender scene")
        self.nodes: dict[Node, int] = {}
        self.owner: dict[int, Node] = {}  # froxel node -> the pyrender node it draws for
        self.images: dict[int, int] = {}
        self.materials: dict[int, int] = {}
        roots = [n for n, p in scene._parent.items() if p is None]
        for node in roots:
            self._add(node, None, double_sided)
        self.scene.version += 1

    def _add(self, node: Node, parent: int | None, double_sided: bool) -> None:
        s = self.scene
        index = s.add_node(fx.Node(name=node.name or "", matrix=node.matrix), root=parent is None)
        if parent is not None:
            s.nodes[parent].children.append(index)
        self.nodes[node] = index
        self.owner[index] = node
        if node.light is not None:
            s.lights.append(node.light._froxel())
            s.nodes[index].light = len(s.lights) - 1
        if node.mesh is not None and node.mesh.is_visible:
            plain = [p for p in node.mesh.primitives if p.poses is None]
            if plain:
                s.meshes.append(fx.Mesh([self._primitive(p, double_sided) for p in plain]))
                s.nodes[index].mesh = len(s.meshes) - 1
            for p in node.mesh.primitives:
                if p.poses is None:
                    continue
                s.meshes.append(fx.Mesh([self._primitive(p, double_sided)]))
                for pose in p.poses:
                    instance = s.add_node(fx.Node(matrix=pose, mesh=len(s.meshes) - 1), root=False)
                    s.nodes[index].children.append(instance)
                    self.owner[instance] = node
        for child in node.children:
            self._add(child, index, double_sided)

    def _primitive(self, p: Primitive, double_sided: bool) -> fx.Primitive:
        texcoords = [uv for uv in (p.texcoord_0, p.texcoord_1) if uv is not None]
        prim = fx.Primitive(
            positions=p.positions,
            indices=p.indices,
            normals=p.normals,
            tangents=p.tangents,
            texcoords=[np.asarray(uv, np.float32)[:, :2] for uv in texcoords],
            colors=p.color_0,
        )
        if prim.normals is None:
            from froxel.scene.geometry import flat_normals

            prim = flat_normals(prim)
        prim.material = self._material(p.material, double_sided)
        return prim

    def _image(self, texture: Texture | None) -> fx.TextureRef | None:
        if texture is None:
            return None
        key = id(texture)
        if key not in self.images:
            s = self.scene
            s.images.append(fx.Image(texture.rgba8(), name=texture.name or ""))
            s.textures.append(fx.Texture(len(s.images) - 1))
            self.images[key] = len(s.textures) - 1
        return fx.TextureRef(self.images[key])

    def _material(self, m: Material, double_sided: bool) -> int:
        key = id(m)
        if key in self.materials:
            return self.materials[key]
        base = getattr(m, "baseColorFactor", np.ones(4))
        # pyrender's default materials say BLEND even when opaque; froxel draws BLEND as
        # opaque with a warning, so opaque ones are simply OPAQUE.
        mode = fx.AlphaMode(m.alphaMode.upper())
        texture = getattr(m, "baseColorTexture", None)
        if mode == fx.AlphaMode.BLEND and base[3] >= 1.0 and texture is None:
            mode = fx.AlphaMode.OPAQUE
        material = fx.Material(
            name=m.name or "",
            base_color_factor=tuple(float(v) for v in base),  # type: ignore[arg-type]
            base_color_texture=self._image(texture),
            metallic_factor=float(getattr(m, "metallicFactor", 1.0)),
            roughness_factor=float(getattr(m, "roughnessFactor", 1.0)),
            metallic_roughness_texture=self._image(getattr(m, "metallicRoughnessTexture", None)),
            normal_texture=self._image(m.normalTexture),
            occlusion_texture=self._image(m.occlusionTexture),
            emissive_factor=tuple(float(v) for v in m.emissiveFactor),  # type: ignore[arg-type]
            emissive_texture=self._image(m.emissiveTexture),
            alpha_mode=mode,
            alpha_cutoff=m.alphaCutoff,
            double_sided=m.doubleSided or double_sided,
        )
        self.scene.materials.append(material)
        self.materials[key] = len(self.scene.materials) - 1
        return self.materials[key]

    def only(self, keep: set[int]) -> fx.Scene:
        """A copy drawing only the mesh nodes in ``keep`` (pyrender's SEG pass skips the
        others); geometry and materials are shared."""
        nodes = [
            dataclasses.replace(n, mesh=n.mesh if i in keep else None)
            for i, n in enumerate(self.scene.nodes)
        ]
        return dataclasses.replace(self.scene, nodes=nodes, version=self.scene.version + 1)

    def sync_poses(self, scene: Scene) -> bool:
        """Copy node matrices over; returns whether a mesh node moved."""
        moved = False
        for node, index in self.nodes.items():
            target = self.scene.nodes[index]
            m = node.matrix
            if not np.array_equal(target.matrix, m):
                target.matrix = m
                moved = moved or node.mesh is not None or bool(node.children)
        return moved


class OffscreenRenderer:
    """Renders pyrender scenes headless with froxel (any Vulkan/Metal/D3D12 adapter, or
    lavapipe on the CPU); no OpenGL context, so no PYOPENGL_PLATFORM is needed."""

    def __init__(self, viewport_width: int, viewport_height: int, point_size: float = 1.0) -> None:
        self.viewport_width, self.viewport_height = int(viewport_width), int(viewport_height)
        self.point_size = point_size
        self._renderer: Renderer | None = None
        self._converted: dict[int, _Converted] = {}

    def _froxel_renderer(self) -> Renderer:
        size = (self.viewport_width, self.viewport_height)
        if self._renderer is None:
            # No tone mapping and unit exposure: radiance 1 is white, as in pyrender.
            self._renderer = Renderer(
                size=size,
                tonemap="none",
                exposure=-math.log2(1.2),
                env=None,
                default_light="off",
            )
        self._renderer.size = size
        return self._renderer

    def render(self, scene: Scene, flags: int = RenderFlags.NONE, seg_node_map: Any = None) -> Any:
        """``(color, depth)``: (H, W, 3) uint8 (RGBA with RenderFlags.RGBA) and (H, W) float32
        camera-space depth, 0 where nothing was drawn; depth only with DEPTH_ONLY."""
        flags = RenderFlags(flags)
        for flag, what in _UNSUPPORTED_FLAGS.items():
            if flags & flag:
                raise NotImplementedError(f"froxel's pyrender shim has no {what} ({flag.name})")
        camera_node = scene.main_camera_node
        if camera_node is None or camera_node.camera is None:
            raise ValueError("Cannot render scene without a camera")
        double_sided = bool(flags & RenderFlags.SKIP_CULL_FACES)
        converted = self._converted.get(id(scene))
        r = self._froxel_renderer()
        if (
            converted is None
            or converted.version != scene.version
            or converted.double_sided != double_sided
        ):
            converted = _Converted(scene, double_sided)
            self._converted = {id(scene): converted}
        elif converted.sync_poses(scene):
            r.gpu_scene(converted.scene).update_transforms()
        # As in pyrender, no shadows unless a SHADOWS_* flag asks for those of a light type.
        r.shadows = "maps" if flags & RenderFlags.SHADOWS_ALL else "off"
        for light in converted.scene.lights:
            light.casts_shadows = bool(flags & _SHADOW_FLAGS[light.type])
        w, h = self.viewport_width, self.viewport_height
        camera = fx.CameraView(camera_node.camera._froxel(w, h), scene.get_pose(camera_node))
        ambient = scene.ambient_light
        r.env = (
            None if not np.any(ambient > 0) else f"uniform:{ambient[0]},{ambient[1]},{ambient[2]}"
        )
        bg = _srgb_to_linear(np.clip(scene.bg_color[:3], 0.0, 1.0))
        r.background = f"color:{bg[0]},{bg[1]},{bg[2]}"
        if flags & RenderFlags.SEG:
            return self._segmentation(converted, camera, seg_node_map or {})
        frame = r.render(converted.scene, camera=camera, aovs=True)
        covered = frame.aovs["coverage"]
        depth = np.where(covered, frame.aovs["depth"], 0.0).astype(np.float32)
        if flags & RenderFlags.DEPTH_ONLY:
            return depth
        if flags & RenderFlags.RGBA:
            color = frame.image.copy()
            color[..., 3] = np.where(covered, 255, round(float(scene.bg_color[3]) * 255))
        else:
            color = np.ascontiguousarray(frame.image[..., :3])
        return color, depth

    def _segmentation(
        self, converted: _Converted, camera: fx.CameraView, seg_node_map: dict[Node, Any]
    ) -> tuple[np.ndarray, np.ndarray]:
        """pyrender's SEG pass: only the nodes of ``seg_node_map`` are drawn, each in its
        colour (black elsewhere), read from froxel's exact instance ids at pixel centres."""
        keep = {i for i, owner in converted.owner.items() if owner in seg_node_map}
        seg_scene = converted.only(keep)
        r = self._froxel_renderer()
        frame = r.render(seg_scene, camera=camera, aovs=True)
        ids = frame.aovs["instance_id"]
        nodes = r.gpu_scene(seg_scene).instances["node"]
        palette = np.zeros((len(nodes) + 1, 3), np.uint8)
        for k, node in enumerate(nodes):
            owner = converted.owner[int(node)]
            palette[k + 1] = np.asarray(seg_node_map[owner], dtype=np.float64)[:3]
        color = palette[ids]
        depth = np.where(frame.aovs["coverage"], frame.aovs["depth"], 0.0).astype(np.float32)
        return color, depth

    def delete(self) -> None:
        self._renderer = None
        self._converted = {}
