"""Procedural scenes shipped with froxel, addressed as ``builtin:NAME`` on the command line."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from froxel.errors import AssetError
from froxel.scene.animation import Animation, AnimationSampler, Channel, Path, Skin
from froxel.scene.camera import directional_light_matrix, look_at
from froxel.scene.city import city
from froxel.scene.geometry import box, cylinder, plane, quad_xy, tube, uv_sphere
from froxel.scene.transforms import translation, trs
from froxel.scene.types import (
    TRS,
    AlphaMode,
    Anisotropy,
    Camera,
    Clearcoat,
    Iridescence,
    Light,
    LightType,
    Material,
    Mesh,
    MorphTarget,
    Node,
    Primitive,
    Scene,
    Sheen,
    Specular,
    Transmission,
    Volume,
)


def _add_mesh(
    scene: Scene, prim: Primitive, material: Material, matrix: np.ndarray, name: str = ""
) -> int:
    """A node drawing ``prim`` (its arrays shared, not copied) with its own material."""
    scene.materials.append(material)
    prim = dataclasses.replace(
        prim, texcoords=list(prim.texcoords), material=len(scene.materials) - 1
    )
    scene.meshes.append(Mesh([prim], name=name))
    return scene.add_node(Node(name=name, matrix=matrix, mesh=len(scene.meshes) - 1))


def _add_light(scene: Scene, light: Light, matrix: np.ndarray) -> int:
    scene.lights.append(light)
    return scene.add_node(Node(name=light.name, matrix=matrix, light=len(scene.lights) - 1))


def _add_camera(scene: Scene, camera: Camera, world: np.ndarray) -> int:
    scene.cameras.append(camera)
    return scene.add_node(Node(name=camera.name, matrix=world, camera=len(scene.cameras) - 1))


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
            _add_mesh(
                scene,
                sphere,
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


# Lights of a many-light scene overlap so that about this many reach a typical point.
LIGHTS_PER_POINT = 24.0
MAX_LIGHT_RADIUS = 12.0


def scatter_lights(
    scene: Scene,
    n: int,
    *,
    seed: int = 7,
    region: tuple[np.ndarray, np.ndarray] | None = None,
    spot_fraction: float = 0.25,
) -> list[int]:
    """Add ``n`` coloured point and spot lights at random (deterministic from ``seed``) in
    ``region`` (default: the scene's bounds). Each has a range chosen so that about
    LIGHTS_PER_POINT lights overlap anywhere, and an intensity so that together they give
    roughly 4 pi lux. Returns the new light nodes."""
    if n <= 0:
        return []
    if region is None:
        bounds = scene.bounds()
        lo, hi = bounds if bounds is not None else (np.full(3, -5.0), np.full(3, 5.0))
        region = (np.asarray(lo, float), np.asarray(hi, float) + np.array([0.0, 1.0, 0.0]))
    lo, hi = (np.asarray(v, float) for v in region)
    rng = np.random.default_rng(seed)
    volume = float(np.prod(np.maximum(hi - lo, 1e-3)))
    radius = min(MAX_LIGHT_RADIUS, (LIGHTS_PER_POINT * volume / (n * 4.0 / 3.0 * np.pi)) ** (1 / 3))
    # Illuminance at half the range is I / (r/2)^2 * (1 - 1/16) (KHR window); LIGHTS_PER_POINT
    # such lights should add up to about 4 pi lux.
    intensity = 4 * np.pi / LIGHTS_PER_POINT * (radius / 2) ** 2 / (1 - 1 / 16)
    positions = lo + rng.random((n, 3)) * (hi - lo)
    hues = rng.random(n)
    spots = rng.random(n) < spot_fraction
    nodes = []
    for i in range(n):
        r, g, b = (float(c) for c in _hue(hues[i]))
        color = (r, g, b)
        if spots[i]:
            outer = float(rng.uniform(np.radians(25), np.radians(55)))
            light = Light(
                LightType.SPOT,
                color=color,
                intensity=intensity * 2.0,
                range=radius,
                inner_cone_angle=outer * 0.6,
                outer_cone_angle=outer,
                name=f"spot {i}",
            )
            down = np.array([rng.normal(0, 0.4), -1.0, rng.normal(0, 0.4)])
            matrix = look_at(positions[i], positions[i] + down)
        else:
            light = Light(
                LightType.POINT, color=color, intensity=intensity, range=radius, name=f"point {i}"
            )
            matrix = translation(positions[i])
        nodes.append(_add_light(scene, light, matrix))
    return nodes


def _hue(h: float) -> np.ndarray:
    """A saturated colour of hue h in [0, 1), with max component 1."""
    k = (np.array([5.0, 3.0, 1.0]) + h * 6.0) % 6.0
    return 1.0 - 0.8 * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)


def animate_lights(scene: Scene, nodes: list[int], seed: int = 7) -> None:
    """Make ``scene.animate(t)`` move the given light nodes on small horizontal circles."""
    rng = np.random.default_rng(seed + 1)
    base = {i: scene.nodes[i].matrix.copy() for i in nodes}
    phase = rng.random(len(nodes)) * 2 * np.pi
    speed = rng.uniform(0.3, 1.0, len(nodes))

    def animate(t: float) -> None:
        for k, i in enumerate(nodes):
            m = base[i].copy()
            a = phase[k] + speed[k] * t
            m[:3, 3] += (0.8 * np.cos(a), 0.0, 0.8 * np.sin(a))
            scene.nodes[i].matrix = m

    scene.animate = animate


def lights(n: int = 256, seed: int = 7, spot_fraction: float = 0.25) -> Scene:
    """A hall for many-light techniques: a 40 m floor, a grid of columns, spheres of varied
    materials, an emissive strip and a dim directional moonlight, with ``n`` animated coloured
    point and spot lights (see scatter_lights)."""
    scene = Scene(name="lights")
    rng = np.random.default_rng(seed)
    floor = Material(
        name="floor",
        base_color_factor=(0.6, 0.6, 0.6, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.6,
    )
    _add_mesh(scene, plane(40.0, 40.0, uv_scale=8.0), floor, np.eye(4), name="floor")
    column = cylinder(0.35, 4.0, 24)
    stone = Material(
        name="column",
        base_color_factor=(0.8, 0.78, 0.74, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.7,
    )
    sphere = uv_sphere(0.6, 32, 16)
    for i in range(6):
        for j in range(6):
            x, z = -15.0 + 6.0 * i, -15.0 + 6.0 * j
            _add_mesh(
                scene,
                column,
                stone,
                translation((x, 0.0, z)),
                name=f"column {i} {j}",
            )
            r, g, b = (float(c) for c in 0.3 + 0.7 * rng.random(3))
            mat = Material(
                name=f"sphere {i} {j}",
                base_color_factor=(r, g, b, 1.0),
                metallic_factor=float(rng.random() < 0.4),
                roughness_factor=float(rng.uniform(0.15, 0.9)),
            )
            _add_mesh(
                scene,
                sphere,
                mat,
                translation((x + 3.0, 0.6, z + 3.0)),
                name=f"sphere {i} {j}",
            )
    glow = Material(
        name="emissive strip",
        base_color_factor=(0.1, 0.1, 0.1, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.5,
        emissive_factor=(0.2, 0.6, 1.0),
        emissive_strength=3.0,
    )
    _add_mesh(
        scene, box((30.0, 0.08, 0.3)), glow, translation((0.0, 0.04, 0.0)), name="emissive strip"
    )
    _add_light(
        scene,
        Light(LightType.DIRECTIONAL, color=(0.6, 0.7, 1.0), intensity=0.15, name="moon"),
        directional_light_matrix(np.array([0.3, 1.0, 0.2])),
    )
    nodes = scatter_lights(
        scene,
        n,
        seed=seed,
        region=(np.array([-19.0, 0.3, -19.0]), np.array([19.0, 3.8, 19.0])),
        spot_fraction=spot_fraction,
    )
    animate_lights(scene, nodes, seed)
    _add_camera(
        scene,
        Camera(yfov=math.radians(55.0), znear=0.1, name="overview"),
        look_at(np.array([-21.0, 7.0, 21.0]), np.array([2.0, 0.0, -2.0])),
    )
    return scene


def skinned(grid: int = 8, joints: int = 16) -> Scene:
    """Skins and morph targets under load: a ``grid`` x ``grid`` field of tentacles, each a tube
    of 2,145 vertices (one mesh, drawn by every tentacle's node) skinned to its own chain of
    ``joints`` joints with 8 influences a vertex (JOINTS_0/1, WEIGHTS_0/1), swaying through a
    4 s loop of joint rotations; and a blob breathing through two morph targets with animated
    weights. 8 x 8 tentacles: 137,280 skinned vertices and 1,024 joints."""
    scene = Scene(name="skinned")
    height, period, keys = 3.0, 4.0, 9
    spacing = height / (joints - 1)
    body = tube(0.12, height, 32, 64)
    y = body.positions[:, 1:2].astype(np.float64)
    falloff = np.exp(-(((y - spacing * np.arange(joints)[None]) / (1.2 * spacing)) ** 2))
    nearest = np.argsort(-falloff, axis=1)[:, :8]
    weights = np.take_along_axis(falloff, nearest, axis=1)
    weights /= weights.sum(axis=1, keepdims=True)
    body.joints = [nearest[:, :4].astype(np.uint16), nearest[:, 4:].astype(np.uint16)]
    body.joint_weights = [weights[:, :4].astype(np.float32), weights[:, 4:].astype(np.float32)]
    skin_colour = Material(
        name="tentacle",
        base_color_factor=(0.85, 0.35, 0.3, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.5,
    )
    scene.materials.append(skin_colour)
    body.material = 0
    scene.meshes.append(Mesh([body], name="tentacle"))
    inverse_bind = np.stack([translation((0.0, -k * spacing, 0.0)) for k in range(joints)])
    times = np.linspace(0.0, period, keys)
    animation = Animation(name="sway")
    rng = np.random.default_rng(11)
    for i in range(grid * grid):
        base = ((i % grid - (grid - 1) / 2) * 1.0, 0.0, (i // grid - (grid - 1) / 2) * 1.0)
        chain = []
        for k in range(joints):
            offset = base if k == 0 else (0.0, spacing, 0.0)
            node = Node(
                name=f"tentacle {i} joint {k}",
                matrix=translation(offset),
                trs=TRS(translation=offset),
            )
            chain.append(scene.add_node(node, root=k == 0))
            if k:
                scene.nodes[chain[k - 1]].children.append(chain[k])
        scene.skins.append(Skin(chain, inverse_bind.copy(), skeleton=chain[0]))
        mesh_node = Node(name=f"tentacle {i}", matrix=translation(base), mesh=0, skin=i)
        scene.add_node(mesh_node)
        heading, phase = rng.uniform(0.0, 2 * np.pi, 2)
        axis = np.array([math.cos(heading), 0.0, math.sin(heading)])
        for k in range(1, joints):
            angles = 0.12 * np.sin(2 * np.pi * times / period + phase + 0.35 * k)
            quats = np.concatenate(
                [np.sin(angles / 2)[:, None] * axis, np.cos(angles / 2)[:, None]], axis=1
            )
            animation.samplers.append(AnimationSampler(times, quats))
            animation.channels.append(Channel(len(animation.samplers) - 1, chain[k], Path.ROTATION))
    blob = uv_sphere(0.8, 48, 24)
    n = blob.positions.astype(np.float64) / 0.8
    squash = np.stack([0.25 * n[:, 0], -0.35 * n[:, 1], 0.25 * n[:, 2]], axis=1) * 0.8
    ripple = 0.2 * n * np.sin(4.0 * np.arctan2(n[:, :1], n[:, 2:]))
    blob.targets = [MorphTarget(positions=d.astype(np.float32)) for d in (squash, ripple)]
    blob.material = 1
    scene.materials.append(
        Material(
            name="blob",
            base_color_factor=(0.3, 0.5, 0.9, 1.0),
            metallic_factor=0.2,
            roughness_factor=0.35,
        )
    )
    scene.meshes.append(Mesh([blob], name="blob", weights=np.zeros(2)))
    blob_node = scene.add_node(Node(name="blob", matrix=translation((0.0, 4.2, 0.0)), mesh=1))
    phases = 2 * np.pi * times / period
    values = np.stack([0.5 + 0.5 * np.sin(phases), 0.5 + 0.5 * np.cos(phases)], axis=1)
    animation.samplers.append(AnimationSampler(times, values))
    animation.channels.append(Channel(len(animation.samplers) - 1, blob_node, Path.WEIGHTS))
    scene.animations.append(animation)
    _add_mesh(
        scene,
        plane(12.0, 12.0, uv_scale=4.0),
        Material(name="ground", base_color_factor=(0.5, 0.5, 0.5, 1.0), metallic_factor=0.0),
        np.eye(4),
        name="ground",
    )
    _add_light(
        scene,
        Light(LightType.DIRECTIONAL, color=(1.0, 0.96, 0.9), intensity=3.0, name="sun"),
        directional_light_matrix(np.array([0.4, 1.0, 0.3])),
    )
    _add_camera(
        scene,
        Camera(yfov=math.radians(50.0), znear=0.1, name="overview"),
        look_at(np.array([7.0, 5.5, 9.0]), np.array([0.0, 1.8, 0.0])),
    )
    scene.set_time(0.0)
    return scene


def glass(n_lights: int = 48, seed: int = 7) -> Scene:
    """Transparency and transmission (docs/transparency.md): three overlapping tinted panes
    (alpha BLEND, double-sided), a glass sphere of IOR 1.5 with a faint green volume, a frosted
    glass pane (rough transmission) and a clear one, in front of opaque blocks, spheres and a
    striped wall, under the sky and ``n_lights`` small coloured point lights."""
    scene = Scene(name="glass")

    def opaque(
        name: str, rgb: tuple[float, float, float], roughness: float, metal: float = 0.0
    ) -> Material:
        return Material(
            name=name,
            base_color_factor=(*rgb, 1.0),
            metallic_factor=metal,
            roughness_factor=roughness,
        )

    _add_mesh(scene, plane(12.0, 12.0), opaque("floor", (0.3, 0.3, 0.28), 0.6), np.eye(4))
    for k in range(8):  # a striped back wall: what the glass refracts
        rgb = (0.8, 0.75, 0.65) if k % 2 else (0.12, 0.25, 0.55)
        _add_mesh(
            scene,
            box((0.5, 3.0, 0.2)),
            opaque(f"stripe {k}", rgb, 0.5),
            translation((-1.75 + 0.5 * k, 1.5, -2.2)),
            name=f"stripe {k}",
        )
    blocks = [
        ("red block", (0.75, 0.12, 0.08), (0.6, 0.6, 0.6), (1.5, 0.3, -1.0), 0.3, 0.0),
        ("gold sphere", (1.0, 0.78, 0.34), None, (-1.4, 0.45, -0.9), 0.25, 1.0),
        ("white block", (0.8, 0.8, 0.8), (0.5, 1.0, 0.5), (-0.2, 0.5, -1.4), 0.7, 0.0),
    ]
    for name, rgb, size, pos, roughness, metal in blocks:
        prim = uv_sphere(0.45, 48, 24) if size is None else box(size)
        _add_mesh(scene, prim, opaque(name, rgb, roughness, metal), translation(pos), name=name)
    for k, rgb in enumerate(((1.0, 0.15, 0.1), (0.1, 0.85, 0.25), (0.15, 0.35, 1.0))):
        pane = Material(
            name=f"pane {k}",
            base_color_factor=(*rgb, 0.5),
            metallic_factor=0.0,
            roughness_factor=0.1,
            alpha_mode=AlphaMode.BLEND,
            double_sided=True,
        )
        _add_mesh(
            scene,
            quad_xy(1.0, 1.3),
            pane,
            trs(t=(-1.9 + 0.45 * k, 0.75 + 0.12 * k, 0.3 + 0.35 * k), r=_quat_y(0.35)),
            name=f"pane {k}",
        )
    sphere = Material(
        name="glass sphere",
        base_color_factor=(1.0, 1.0, 1.0, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.0,
        ior=1.5,
        transmission=Transmission(1.0),
        # The diameter: the thickness the refracted ray travels through the sphere.
        volume=Volume(1.1, attenuation_distance=2.0, attenuation_color=(0.85, 0.97, 0.9)),
    )
    _add_mesh(scene, uv_sphere(0.55, 64, 32), sphere, translation((0.35, 0.55, 0.6)), name="sphere")
    for name, roughness, x in (("frosted pane", 0.45, 1.5), ("clear pane", 0.0, 2.3)):
        pane = Material(
            name=name,
            base_color_factor=(0.95, 0.97, 1.0, 1.0),
            metallic_factor=0.0,
            roughness_factor=roughness,
            ior=1.5,
            transmission=Transmission(1.0),
            double_sided=True,
        )
        _add_mesh(
            scene,
            quad_xy(0.8, 1.4),
            pane,
            trs(t=(x, 0.7, 0.4), r=_quat_y(-0.4)),
            name=name,
        )
    nodes = scatter_lights(
        scene,
        n_lights,
        seed=seed,
        region=(np.array([-3.0, 0.2, -2.0]), np.array([3.0, 2.5, 2.0])),
        spot_fraction=0.0,
    )
    animate_lights(scene, nodes, seed)
    _add_camera(
        scene,
        Camera(yfov=math.radians(45.0), znear=0.05, name="front"),
        look_at(np.array([0.2, 1.5, 5.2]), np.array([0.1, 0.7, 0.0])),
    )
    return scene


def material_spheres() -> list[tuple[str, Material]]:
    """The spheres of builtin:materials, one glTF material extension each (name, material)."""

    def base(rgb: tuple[float, float, float], metallic: float, roughness: float) -> Material:
        return Material(
            base_color_factor=(*rgb, 1.0), metallic_factor=metallic, roughness_factor=roughness
        )

    red = (0.7, 0.06, 0.04)
    replace = dataclasses.replace
    out = [
        ("core", base(red, 0.0, 0.5)),
        ("clearcoat", replace(base(red, 0.0, 0.5), clearcoat=Clearcoat(1.0, None, 0.05))),
        ("sheen", replace(base((0.05, 0.08, 0.35), 0.0, 0.8),
                          sheen=Sheen((0.9, 0.55, 0.75), None, 0.35))),
        ("iridescence", replace(base((0.05, 0.05, 0.06), 1.0, 0.2),
                                iridescence=Iridescence(1.0, None, 1.8, 100.0, 380.0))),
        ("anisotropy", replace(base((0.95, 0.93, 0.88), 1.0, 0.45),
                               anisotropy=Anisotropy(0.8, 0.0))),
        ("specular", replace(base((0.04, 0.04, 0.05), 0.0, 0.25),
                             specular=Specular(1.0, None, (6.0, 3.0, 0.5)))),
        ("unlit", replace(base((0.1, 0.6, 0.3), 0.0, 1.0), unlit=True)),
        ("dispersion", replace(base((1.0, 1.0, 1.0), 0.0, 0.0), ior=1.6, dispersion=1.0,
                               transmission=Transmission(1.0), volume=Volume(0.8))),
    ]  # fmt: skip
    for name, m in out:
        m.name = name
    return out


def materials() -> Scene:
    """The glTF material extensions side by side (docs/shading.md): two rows of spheres on a
    grey floor (behind: a plain red dielectric, clearcoat over it, sheen, an iridescent film
    over a dark metal; in front: brushed anisotropic metal, a coloured specular, unlit, and
    dispersive glass), under the sky and one directional light."""
    scene = Scene(name="materials")
    sphere = uv_sphere(0.4, 64, 32)
    for k, (name, material) in enumerate(material_spheres()):
        row, col = divmod(k, 4)
        at = translation(((col - 1.5) * 1.05, 0.4, 1.2 * row - 0.7))
        _add_mesh(scene, sphere, material, at, name=name)
    floor = Material(
        name="floor",
        base_color_factor=(0.18, 0.18, 0.18, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.7,
    )
    _add_mesh(scene, plane(12.0, 12.0), floor, np.eye(4), name="floor")
    _add_light(
        scene,
        Light(LightType.DIRECTIONAL, intensity=2.0, name="sun"),
        directional_light_matrix(np.array([-0.5, 0.8, 0.6])),
    )
    _add_camera(
        scene,
        Camera(yfov=math.radians(40.0), znear=0.05, name="front"),
        look_at(np.array([0.0, 3.0, 4.0]), np.array([0.0, 0.3, -0.1])),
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
    "lights": lights,
    "city": city,
    "skinned": skinned,
    "glass": glass,
    "materials": materials,
}


def load_builtin(
    name: str, *, lights: int | None = None, seed: int = 7, objects: int | None = None
) -> Scene:
    """A built-in scene; ``lights`` sets the light count of builtin:lights, builtin:city and
    builtin:glass, or scatters that many extra lights over any other scene; ``objects`` sets
    builtin:city's mesh instances (scene/city.py)."""
    if name not in BUILTIN_SCENES:
        known = ", ".join(sorted(BUILTIN_SCENES))
        raise AssetError(f"no built-in scene {name!r} (have: {known})", path=f"builtin:{name}")
    if objects is not None and name != "city":
        raise ValueError(f"objects sets builtin:city's size, not builtin:{name}'s")
    if name == "lights":
        return globals()["lights"](256 if lights is None else lights, seed)
    if name == "city":
        return city(10_000 if objects is None else objects, 1024 if lights is None else lights,
                    seed)  # fmt: skip
    if name == "glass":
        return glass(48 if lights is None else lights, seed)
    scene = BUILTIN_SCENES[name]()
    if lights:
        animate_lights(scene, scatter_lights(scene, lights, seed=seed), seed)
    return scene
