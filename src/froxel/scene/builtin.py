"""Procedural scenes shipped with froxel, addressed as ``builtin:NAME`` on the command line."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from froxel.errors import AssetError
from froxel.scene.camera import look_at
from froxel.scene.geometry import box, plane, uv_sphere
from froxel.scene.transforms import translation, trs
from froxel.scene.types import Camera, Light, LightType, Material, Mesh, Node, Primitive, Scene


def _add_mesh(
    scene: Scene, prim: Primitive, material: Material, matrix: np.ndarray, name: str = ""
) -> int:
    scene.materials.append(material)
    prim.material = len(scene.materials) - 1
    scene.meshes.append(Mesh([prim], name=name))
    return scene.add_node(Node(name=name, matrix=matrix, mesh=len(scene.meshes) - 1))


def _add_light(scene: Scene, light: Light, matrix: np.ndarray) -> int:
    scene.lights.append(light)
    return scene.add_node(Node(name=light.name, matrix=matrix, light=len(scene.lights) - 1))


def _add_camera(scene: Scene, camera: Camera, world: np.ndarray) -> int:
    scene.cameras.append(camera)
    return scene.add_node(Node(name=camera.name, matrix=world, camera=len(scene.cameras) - 1))


def directional_light_matrix(towards_light: np.ndarray) -> np.ndarray:
    """Node matrix of a directional light whose light arrives from ``towards_light``."""
    d = np.asarray(towards_light, float)
    return look_at(
        d, np.zeros(3), np.array([0.0, 0.0, 1.0]) if abs(d[1]) > 0.99 * np.linalg.norm(d) else None
    )


def spheres() -> Scene:
    """6x6 red spheres: metallic 0..1 along +X, roughness 0..1 along +Y, in steps of 0.2, over
    an 18 % grey ground, lit by one directional light of pi lux (so a white Lambertian surface
    facing it has radiance 1)."""
    scene = Scene(name="spheres")
    sphere = uv_sphere(0.4, 48, 24)
    for i in range(6):
        for j in range(6):
            metallic, roughness = 0.2 * i, 0.2 * j
            mat = Material(
                name=f"red m{metallic:.1f} r{roughness:.1f}",
                base_color_factor=(1.0, 0.0, 0.0, 1.0),
                metallic_factor=metallic,
                roughness_factor=roughness,
            )
            prim = Primitive(
                sphere.positions,
                sphere.indices,
                sphere.normals,
                sphere.tangents,
                list(sphere.texcoords),
            )
            _add_mesh(
                scene,
                prim,
                mat,
                translation(((i - 2.5) * 1.0, 0.6 + j * 1.0, 0.0)),
                name=f"sphere m{i} r{j}",
            )
    ground = Material(
        name="ground",
        base_color_factor=(0.18, 0.18, 0.18, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.8,
    )
    _add_mesh(scene, plane(40.0, 40.0), ground, translation((0.0, 0.0, -10.0)), name="ground")
    _add_light(
        scene,
        Light(LightType.DIRECTIONAL, intensity=math.pi, name="sun"),
        directional_light_matrix(np.array([-0.45, 0.75, 0.65])),
    )
    _add_camera(
        scene,
        Camera(yfov=math.radians(40.0), znear=0.1, name="front"),
        look_at(np.array([0.0, 3.1, 11.5]), np.array([0.0, 3.1, 0.0])),
    )
    return scene


def cornell() -> Scene:
    """A closed Cornell-style room (2 m wide and high, 4 m deep; red left wall, green right
    wall) with two white blocks, a point light of 10 cd under the ceiling and an emissive
    ceiling panel; the camera stands inside, at the front wall."""
    scene = Scene(name="cornell")

    def diffuse(name: str, rgb: tuple[float, float, float]) -> Material:
        return Material(
            name=name, base_color_factor=(*rgb, 1.0), metallic_factor=0.0, roughness_factor=0.9
        )

    white = (0.73, 0.73, 0.73)
    red, green = (0.63, 0.065, 0.05), (0.14, 0.45, 0.091)
    # Room: x in [-1, 1], y in [0, 2], z in [-1, 3].
    walls = [
        ("floor", white, plane(2.0, 4.0), trs(t=(0, 0, 1))),
        ("ceiling", white, plane(2.0, 4.0), trs(t=(0, 2, 1), r=_quat_x(math.pi))),
        ("back", white, plane(2.0, 2.0), trs(t=(0, 1, -1), r=_quat_x(math.pi / 2))),
        ("front", white, plane(2.0, 2.0), trs(t=(0, 1, 3), r=_quat_x(-math.pi / 2))),
        ("left", red, plane(2.0, 4.0), trs(t=(-1, 1, 1), r=_quat_z(-math.pi / 2))),
        ("right", green, plane(2.0, 4.0), trs(t=(1, 1, 1), r=_quat_z(math.pi / 2))),
    ]
    for name, rgb, prim, m in walls:
        _add_mesh(scene, prim, diffuse(name, rgb), m, name=name)
    blocks = [
        ("tall block", (0.6, 1.2, 0.6), (-0.35, 0.6, -0.3), 20.0),
        ("short block", (0.6, 0.6, 0.6), (0.4, 0.3, 0.35), -18.0),
    ]
    for name, size, pos, angle in blocks:
        _add_mesh(
            scene,
            box(size),
            diffuse(name, white),
            trs(t=pos, r=_quat_y(math.radians(angle))),
            name=name,
        )
    lamp = Material(
        name="lamp",
        base_color_factor=(1, 1, 1, 1),
        metallic_factor=0.0,
        roughness_factor=1.0,
        emissive_factor=(1.0, 0.9, 0.75),
        emissive_strength=4.0,
    )
    _add_mesh(scene, plane(0.5, 0.4), lamp, trs(t=(0, 1.999, 0), r=_quat_x(math.pi)), name="lamp")
    light = Light(
        LightType.POINT, color=(1.0, 0.9, 0.75), intensity=10.0, range=6.0, name="ceiling light"
    )
    _add_light(scene, light, translation((0.0, 1.85, 0.0)))
    _add_camera(
        scene,
        Camera(yfov=math.radians(45.0), znear=0.02, name="inside"),
        look_at(np.array([0.0, 1.0, 2.9]), np.array([0.0, 1.0, -1.0])),
    )
    return scene


def _quat_x(angle: float) -> tuple[float, float, float, float]:
    return (math.sin(angle / 2), 0.0, 0.0, math.cos(angle / 2))


def _quat_y(angle: float) -> tuple[float, float, float, float]:
    return (0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2))


def _quat_z(angle: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2))


BUILTIN_SCENES: dict[str, Callable[[], Scene]] = {
    "spheres": spheres,
    "cornell": cornell,
}


def load_builtin(name: str) -> Scene:
    if name not in BUILTIN_SCENES:
        known = ", ".join(sorted(BUILTIN_SCENES))
        raise AssetError(f"no built-in scene {name!r} (have: {known})", path=f"builtin:{name}")
    return BUILTIN_SCENES[name]()
