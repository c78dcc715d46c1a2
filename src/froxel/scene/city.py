"""``builtin:city``: a reproducible benchmark scene for scale (docs/scale.md). A grid of city
blocks with streets between them: buildings (a few tessellated box meshes and materials, each
placed many times: instanced draws), one unique sculpture per block (its own vertices: a draw
of its own), trees and street lamps (instanced), and point lights above the lamps. About
``objects`` mesh instances in all; the default 10,000 draws about 5 million triangles. The
camera stands in an avenue at street level, so most of the city hides behind the first
buildings (what occlusion culling is for).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from froxel.scene.camera import look_at
from froxel.scene.geometry import cylinder, plane, uv_sphere
from froxel.scene.transforms import translation
from froxel.scene.types import Camera, Light, LightType, Material, Mesh, Node, Primitive, Scene

BLOCK = 24.0  # metres from street centre to street centre
STREET = 8.0
# Per block: buildings, trees, lamps, one sculpture and the pavement tile.
PER_BLOCK = {"buildings": 4, "trees": 4, "lamps": 2}
OBJECTS_PER_BLOCK = sum(PER_BLOCK.values()) + 2
# builtin:city's size: at least one block; 2^20 objects take about 1 GB of scene nodes.
MIN_OBJECTS = OBJECTS_PER_BLOCK
MAX_OBJECTS = 1 << 20
BUILDING_DIVISIONS = 10  # quads per building face edge: 1,200 triangles a building


def tessellated_box(divisions: int) -> Primitive:
    """A unit box from y=0 to 1 (x, z in [-0.5, 0.5]) whose faces are ``divisions`` x
    ``divisions`` quads each (as a facade's window grid would be)."""
    t = np.linspace(-0.5, 0.5, divisions + 1)
    u, v = np.meshgrid(t, t)
    n = divisions + 1
    k = np.arange(divisions)
    a = (k[:, None] * n + k[None, :]).ravel()  # top-left vertex of each quad
    quads = np.stack([a, a + n, a + n + 1, a, a + n + 1, a + 1], axis=1).reshape(-1, 3)
    positions: list[np.ndarray] = []
    normals: list[np.ndarray] = []
    uvs: list[np.ndarray] = []
    indices: list[np.ndarray] = []
    for axis in range(3):
        for sign in (1.0, -1.0):
            normal = np.zeros(3)
            normal[axis] = sign
            ua, va = (axis + 1) % 3, (axis + 2) % 3
            p = np.zeros((n * n, 3))
            p[:, axis] = 0.5 * sign
            p[:, ua] = (u * sign).ravel()
            p[:, va] = v.ravel()
            indices.append(quads + len(positions) * n * n)
            positions.append(p)
            normals.append(np.tile(normal, (n * n, 1)))
            uvs.append(np.stack([u.ravel() + 0.5, 0.5 - v.ravel()], axis=1))
    p = np.concatenate(positions)
    p[:, 1] += 0.5
    prim = Primitive(
        positions=p.astype(np.float32),
        indices=np.concatenate(indices).astype(np.uint32).ravel(),
        normals=np.concatenate(normals).astype(np.float32),
        texcoords=[np.concatenate(uvs).astype(np.float32)],
    )
    # Every face wound counter-clockwise seen from outside.
    corners = prim.indices.reshape(-1, 3)
    tri = prim.positions[corners]
    face_n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    outward = np.concatenate(normals)[corners[:, 0]]
    flip = np.einsum("ij,ij->i", face_n, outward) < 0
    order = prim.indices.reshape(-1, 3).copy()
    order[flip] = order[flip][:, [0, 2, 1]]
    prim.indices = order.ravel()
    return prim


def _vertex_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    tri = indices.reshape(-1, 3).astype(np.int64)
    p = positions.astype(np.float64)
    face = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    out = np.zeros_like(p)
    for corner in range(3):
        np.add.at(out, tri[:, corner], face)
    length = np.linalg.norm(out, axis=1, keepdims=True)
    return (out / np.maximum(length, 1e-12)).astype(np.float32)


def _sculpture(base: Primitive, rng: np.random.Generator) -> Primitive:
    """The sphere ``base`` with a lumpy surface of its own: unique vertices, shared indices."""
    assert base.normals is not None
    n = base.normals.astype(np.float64)
    phase = rng.uniform(0, 2 * np.pi, 3)
    freq = rng.integers(2, 6, 3)
    bump = 1.0 + 0.25 * np.sin(freq[0] * n[:, 0] * 3 + phase[0]) * np.sin(
        freq[1] * n[:, 1] * 3 + phase[1]
    ) * np.cos(freq[2] * n[:, 2] * 3 + phase[2])
    positions = (base.positions * bump[:, None]).astype(np.float32)
    return dataclasses.replace(
        base,
        positions=positions,
        normals=_vertex_normals(positions, base.indices),
        tangents=None,
        texcoords=list(base.texcoords),
    )


def city(objects: int = 10_000, lights: int = 1024, seed: int = 7) -> Scene:
    """About ``objects`` mesh instances on a square grid of blocks, ``lights`` point lights
    above the street lamps (reused round-robin when there are more lights than lamps)."""
    if not MIN_OBJECTS <= objects <= MAX_OBJECTS:
        raise ValueError(f"builtin:city takes {MIN_OBJECTS}..{MAX_OBJECTS} objects, not {objects}")
    rng = np.random.default_rng(seed)
    scene = Scene(name="city")
    side = max(1, round(math.sqrt(objects / OBJECTS_PER_BLOCK)))
    facades = [
        Material(f"facade {i}", base_color_factor=(*c, 1.0), metallic_factor=m,
                 roughness_factor=r)
        for i, (c, m, r) in enumerate([
            ((0.62, 0.6, 0.56), 0.0, 0.8), ((0.45, 0.5, 0.58), 0.6, 0.35),
            ((0.7, 0.45, 0.35), 0.0, 0.7), ((0.3, 0.32, 0.35), 0.9, 0.25),
        ])
    ]  # fmt: skip
    pavement = Material("pavement", base_color_factor=(0.35, 0.35, 0.34, 1.0),
                        metallic_factor=0.0, roughness_factor=0.9)  # fmt: skip
    asphalt = Material("asphalt", base_color_factor=(0.08, 0.08, 0.09, 1.0),
                       metallic_factor=0.0, roughness_factor=0.7)  # fmt: skip
    leaves = Material("leaves", base_color_factor=(0.12, 0.35, 0.1, 1.0), metallic_factor=0.0,
                      roughness_factor=0.8)  # fmt: skip
    metal = Material("lamp post", base_color_factor=(0.2, 0.2, 0.22, 1.0), metallic_factor=1.0,
                     roughness_factor=0.4)  # fmt: skip
    stone = Material("sculpture", base_color_factor=(0.8, 0.78, 0.7, 1.0), metallic_factor=0.0,
                     roughness_factor=0.5)  # fmt: skip
    scene.materials = [*facades, pavement, asphalt, leaves, metal, stone]
    m_pavement, m_asphalt, m_leaves, m_metal, m_stone = range(len(facades), len(facades) + 5)

    def mesh(prim: Primitive, material: int, name: str) -> int:
        scene.meshes.append(Mesh([dataclasses.replace(prim, material=material)], name=name))
        return len(scene.meshes) - 1

    # Shared meshes: one Primitive's arrays per kind, placed by many nodes (instanced draws).
    body = tessellated_box(BUILDING_DIVISIONS)
    buildings = [mesh(body, f, f"building {f}") for f in range(len(facades))]
    tile = mesh(plane(BLOCK - STREET, BLOCK - STREET), m_pavement, "pavement")
    extent = side * BLOCK
    road = mesh(plane(extent + BLOCK, extent + BLOCK, uv_scale=side), m_asphalt, "road")
    crown = mesh(uv_sphere(1.0, 12, 6), m_leaves, "tree")
    post = mesh(cylinder(0.08, 4.0, 8), m_metal, "lamp post")
    sphere = uv_sphere(1.0, 40, 20)

    scene.add_node(Node(name="road", mesh=road, matrix=translation((0.0, -0.01, 0.0))))
    lamp_tops: list[np.ndarray] = []
    origin = -extent / 2 + BLOCK / 2
    inner = (BLOCK - STREET) / 2
    for bx in range(side):
        for bz in range(side):
            cx, cz = origin + bx * BLOCK, origin + bz * BLOCK
            scene.add_node(Node(name=f"block {bx} {bz}", mesh=tile,
                                matrix=translation((cx, 0.0, cz))))  # fmt: skip
            # Four buildings on the corners of the block, of random size and height.
            for k in range(PER_BLOCK["buildings"]):
                sx, sz = rng.uniform(3.0, inner - 0.5, 2)
                height = float(rng.choice([6.0, 12.0, 20.0, 35.0], p=[0.35, 0.35, 0.2, 0.1]))
                px = cx + (inner - sx / 2 - 0.2) * (1 if k % 2 else -1)
                pz = cz + (inner - sz / 2 - 0.2) * (1 if k // 2 else -1)
                m = np.diag([sx, height * rng.uniform(0.8, 1.2), sz, 1.0])
                m[:3, 3] = (px, 0.0, pz)
                scene.add_node(Node(name=f"building {bx} {bz} {k}",
                                    mesh=buildings[int(rng.integers(len(buildings)))],
                                    matrix=m))  # fmt: skip
            # A unique sculpture in the middle of the block.
            s = mesh(_sculpture(sphere, rng), m_stone, f"sculpture {bx} {bz}")
            m = np.diag([1.2, 1.2, 1.2, 1.0])
            m[:3, 3] = (cx, 1.3, cz)
            scene.add_node(Node(name=f"sculpture {bx} {bz}", mesh=s, matrix=m))
            for k in range(PER_BLOCK["trees"]):
                a = 2 * math.pi * (k + 0.5) / PER_BLOCK["trees"]
                m = np.diag([1.0, 1.4, 1.0, 1.0])
                m[:3, 3] = (cx + 3.5 * math.cos(a), 2.5, cz + 3.5 * math.sin(a))
                scene.add_node(Node(name=f"tree {bx} {bz} {k}", mesh=crown, matrix=m))
            for k in range(PER_BLOCK["lamps"]):
                x = cx + (inner + 0.8) * (1 if k else -1)
                scene.add_node(Node(name=f"lamp {bx} {bz} {k}", mesh=post,
                                    matrix=translation((x, 0.0, cz))))  # fmt: skip
                lamp_tops.append(np.array([x, 4.2, cz]))
    hues = rng.random(max(lights, 1))
    for i in range(lights):
        top = lamp_tops[i % len(lamp_tops)] + np.array([0.0, 0.3 * (i // len(lamp_tops)), 0.0])
        warm = (1.0, 0.75 + 0.2 * float(hues[i]), 0.45 + 0.3 * float(hues[i]))
        light = Light(LightType.POINT, color=warm, intensity=60.0, range=14.0, name=f"lamp {i}")
        scene.lights.append(light)
        scene.add_node(Node(name=light.name, matrix=translation(top.tolist()),
                            light=len(scene.lights) - 1))  # fmt: skip
    scene.lights.append(Light(LightType.DIRECTIONAL, color=(0.55, 0.65, 1.0), intensity=0.5,
                              name="moon"))  # fmt: skip
    moon = look_at(np.zeros(3), np.array([-0.3, -1.0, -0.4]))
    scene.add_node(Node(name="moon", matrix=moon, light=len(scene.lights) - 1))
    # Street level in the avenue between the first two rows of blocks, looking along it.
    eye = np.array([origin + BLOCK / 2, 1.7, extent / 2])
    scene.cameras.append(Camera(yfov=math.radians(60.0), znear=0.1, name="avenue"))
    scene.add_node(Node(name="avenue", matrix=look_at(eye, eye + np.array([0.15, 0.02, -1.0])),
                        camera=0))  # fmt: skip
    return scene
