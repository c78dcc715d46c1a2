"""Procedural meshes and the vertex data glTF lets a file leave out (normals, tangents)."""

from __future__ import annotations

import dataclasses

import numpy as np

from froxel.scene.types import MorphTarget, Primitive


def take_vertices(prim: Primitive, vertices: np.ndarray, indices: np.ndarray) -> Primitive:
    """A copy of ``prim`` whose vertex k is ``prim``'s vertex ``vertices[k]`` (every per-vertex
    array, skin sets and morph targets included), with triangle list ``indices``."""

    def take(a: np.ndarray | None) -> np.ndarray | None:
        return None if a is None else a[vertices]

    return dataclasses.replace(
        prim,
        positions=prim.positions[vertices],
        indices=np.asarray(indices, np.uint32),
        normals=take(prim.normals),
        tangents=take(prim.tangents),
        texcoords=[t[vertices] for t in prim.texcoords],
        colors=take(prim.colors),
        joints=[j[vertices] for j in prim.joints],
        joint_weights=[w[vertices] for w in prim.joint_weights],
        targets=[
            MorphTarget(take(t.positions), take(t.normals), take(t.tangents)) for t in prim.targets
        ],
        variant_materials=dict(prim.variant_materials),
    )


def flat_normals(prim: Primitive) -> Primitive:
    """glTF 3.7.2.1: without NORMAL, a client must use flat normals. Vertices are un-indexed so
    each triangle gets its own; degenerate triangles get +Z rather than NaN. Morph targets
    keep no normal displacements (the flat normals are not the morphed shape's)."""
    idx = prim.indices.astype(np.int64)
    p = prim.positions[idx].astype(np.float64)
    tri = p.reshape(-1, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(length > 1e-30, n / np.maximum(length, 1e-30), np.array([0.0, 0.0, 1.0]))
    out = take_vertices(prim, idx, np.arange(idx.size, dtype=np.uint32))
    out.normals = np.repeat(n, 3, axis=0).astype(np.float32)
    for target in out.targets:
        target.normals = None
    return out


def generate_tangents(
    positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray, indices: np.ndarray
) -> np.ndarray:
    """Per-vertex tangents (xyz, w = handedness) in MikkTSpace's conventions, without splitting
    vertices (a vertex shared by mirrored faces gets one averaged tangent): what procedural
    meshes without mirrored UVs need. Files get :func:`split_tangents`."""
    return _tangents(positions, normals, uvs, indices)


def split_tangents(prim: Primitive, uv_set: int) -> Primitive:
    """The primitive with MikkTSpace-style tangents on UV set ``uv_set``: a vertex whose faces
    have opposite UV orientation (a mirrored-UV seam) is split into one vertex per orientation,
    each with the tangent and handedness of its own faces, as MikkTSpace does (its default
    angular threshold of 180 degrees splits by orientation only). Other vertices are kept."""
    assert prim.normals is not None
    idx = prim.indices.astype(np.int64).reshape(-1, 3)
    sign = _face_orientation(prim.positions, prim.texcoords[uv_set], idx)
    corner_vertex = idx.reshape(-1)
    corner_sign = np.repeat(sign, 3)
    # A degenerate face (sign 0) joins its vertex's first oriented face, else +1.
    first = np.zeros(prim.vertex_count, np.int8)
    oriented = corner_sign != 0
    first[corner_vertex[oriented][::-1]] = corner_sign[oriented][::-1]
    corner_sign = np.where(
        oriented, corner_sign, np.where(first[corner_vertex] != 0, first[corner_vertex], 1)
    )
    count = prim.vertex_count
    positive = np.zeros(count, bool)
    negative = np.zeros(count, bool)
    positive[corner_vertex[corner_sign > 0]] = True
    negative[corner_vertex[corner_sign < 0]] = True
    # Vertices on a seam get a copy (appended) for their mirrored faces; others keep their index.
    seam = np.flatnonzero(positive & negative)
    copy = np.full(count, -1, np.int64)
    copy[seam] = count + np.arange(seam.size)
    mirrored = (corner_sign < 0) & (copy[corner_vertex] >= 0)
    corners = np.where(mirrored, copy[corner_vertex], corner_vertex)
    vertices = np.concatenate([np.arange(count), seam])
    out = take_vertices(prim, vertices, corners.astype(np.uint32))
    assert out.normals is not None
    out.tangents = _tangents(out.positions, out.normals, out.texcoords[uv_set], out.indices)
    return out


def _uv_frame(uvs: np.ndarray) -> np.ndarray:
    # v flipped so the UV frame is right handed (OpenGL convention, which MikkTSpace assumes).
    return np.stack([uvs[:, 0], 1.0 - uvs[:, 1]], axis=1).astype(np.float64)


def _face_orientation(positions: np.ndarray, uvs: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """+1 / -1 per triangle: the sign of its UV area (0 where the UVs are degenerate)."""
    uv = _uv_frame(uvs)
    d1, d2 = uv[idx[:, 1]] - uv[idx[:, 0]], uv[idx[:, 2]] - uv[idx[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    return np.where(np.abs(det) > 1e-20, np.sign(det), 0.0).astype(np.int8)


def _tangents(
    positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray, indices: np.ndarray
) -> np.ndarray:
    """Triangle tangents from UV derivatives (Lengyel 2001), accumulated per corner into its
    vertex weighted by the corner angle as MikkTSpace does, then
    Gram-Schmidt orthogonalised against the normal. The bitangent ``cross(N, T) * w`` points
    towards decreasing glTF v, i.e. up in the image, matching glTF's +Y-up normal maps."""
    idx = indices.astype(np.int64).reshape(-1, 3)
    p = positions.astype(np.float64)
    n = normals.astype(np.float64)
    uv = _uv_frame(uvs)
    t_acc = np.zeros_like(p)
    b_acc = np.zeros_like(p)
    for corner in range(3):
        i0, i1, i2 = idx[:, corner], idx[:, (corner + 1) % 3], idx[:, (corner + 2) % 3]
        e1, e2 = p[i1] - p[i0], p[i2] - p[i0]
        d1, d2 = uv[i1] - uv[i0], uv[i2] - uv[i0]
        det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
        ok = np.abs(det) > 1e-20
        r = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)[:, None]
        t = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r
        b = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r
        l1, l2 = np.linalg.norm(e1, axis=1), np.linalg.norm(e2, axis=1)
        cos = np.einsum("ij,ij->i", e1, e2) / np.maximum(l1 * l2, 1e-30)
        angle = np.arccos(np.clip(cos, -1.0, 1.0))[:, None]
        np.add.at(t_acc, i0, _unit(t) * angle)
        np.add.at(b_acc, i0, _unit(b) * angle)
    t_ortho = t_acc - n * np.einsum("ij,ij->i", n, t_acc)[:, None]
    length = np.linalg.norm(t_ortho, axis=1)
    fallback = _any_perpendicular(n)
    tangent = np.where(
        (length > 1e-12)[:, None], t_ortho / np.maximum(length, 1e-30)[:, None], fallback
    )
    w = np.where(np.einsum("ij,ij->i", np.cross(n, tangent), b_acc) < 0.0, -1.0, 1.0)
    return np.concatenate([tangent, w[:, None]], axis=1).astype(np.float32)


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=1, keepdims=True)
    return np.where(length > 1e-30, v / np.maximum(length, 1e-30), 0.0)


def _any_perpendicular(n: np.ndarray) -> np.ndarray:
    helper = np.where(np.abs(n[:, 0:1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    t = np.cross(helper, n)
    return _unit(t)


def _primitive(p: np.ndarray, n: np.ndarray, uv: np.ndarray, idx: np.ndarray) -> Primitive:
    positions = p.astype(np.float32)
    normals = n.astype(np.float32)
    texcoords = uv.astype(np.float32)
    indices = idx.astype(np.uint32).ravel()
    return Primitive(
        positions=positions,
        indices=indices,
        normals=normals,
        tangents=generate_tangents(positions, normals, texcoords, indices),
        texcoords=[texcoords],
    )


def uv_sphere(radius: float = 1.0, segments: int = 48, rings: int = 24) -> Primitive:
    theta = np.linspace(0.0, np.pi, rings + 1)  # polar, from +Y
    phi = np.linspace(0.0, 2 * np.pi, segments + 1)
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    n = np.stack([np.sin(th) * np.sin(ph), np.cos(th), np.sin(th) * np.cos(ph)], axis=-1)
    uv = np.stack([ph / (2 * np.pi), th / np.pi], axis=-1)
    cols = segments + 1
    quads = []
    for r in range(rings):
        for s in range(segments):
            a, b = r * cols + s, r * cols + s + 1
            c, d = (r + 1) * cols + s, (r + 1) * cols + s + 1
            if r != 0:
                quads.append((a, c, b))
            if r != rings - 1:
                quads.append((b, c, d))
    return _primitive(
        n.reshape(-1, 3) * radius, n.reshape(-1, 3), uv.reshape(-1, 2), np.array(quads)
    )


def tube(
    radius: float = 0.1, height: float = 1.0, segments: int = 32, rings: int = 64
) -> Primitive:
    """An open tube along +Y from y=0 to y=height, ``rings`` bands high (so that it can bend
    smoothly under a skin)."""
    ang = np.linspace(0, 2 * np.pi, segments + 1)
    y = np.linspace(0.0, height, rings + 1)
    a, yy = np.meshgrid(ang, y)
    n = np.stack([np.sin(a), np.zeros_like(a), np.cos(a)], axis=-1).reshape(-1, 3)
    p = n * radius + np.stack([np.zeros_like(yy), yy, np.zeros_like(yy)], -1).reshape(-1, 3)
    uv = np.stack([a / (2 * np.pi), 1.0 - yy / height], axis=-1).reshape(-1, 2)
    cols = segments + 1
    quads = []
    for r in range(rings):
        for k in range(segments):
            v0, v1 = r * cols + k, r * cols + k + 1
            quads += [(v0, v1, v1 + cols), (v0, v1 + cols, v0 + cols)]
    return _primitive(p, n, uv, np.array(quads))


def plane(size_x: float = 1.0, size_z: float = 1.0, uv_scale: float = 1.0) -> Primitive:
    """A quad in the XZ plane facing +Y, centred on the origin."""
    hx, hz = size_x / 2, size_z / 2
    p = np.array([[-hx, 0, -hz], [hx, 0, -hz], [hx, 0, hz], [-hx, 0, hz]], float)
    n = np.tile([0.0, 1.0, 0.0], (4, 1))
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float) * uv_scale
    return _primitive(p, n, uv, np.array([[0, 2, 1], [0, 3, 2]]))


def quad_xy(size_x: float = 1.0, size_y: float = 1.0) -> Primitive:
    """A quad in the XY plane facing +Z; UV (0,0) at its top-left (-x, +y) corner."""
    hx, hy = size_x / 2, size_y / 2
    p = np.array([[-hx, hy, 0], [hx, hy, 0], [hx, -hy, 0], [-hx, -hy, 0]], float)
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    return _primitive(p, n, uv, np.array([[0, 3, 2], [0, 2, 1]]))


def box(size: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> Primitive:
    """An axis-aligned box centred on the origin, one flat-shaded quad per face."""
    h = np.asarray(size, float) / 2
    ps: list[np.ndarray] = []
    ns: list[np.ndarray] = []
    uvs: list[tuple[float, float]] = []
    idx: list[tuple[int, int, int]] = []
    for axis in range(3):
        for sign in (1.0, -1.0):
            normal = np.zeros(3)
            normal[axis] = sign
            u_axis = np.zeros(3)
            u_axis[(axis + 1) % 3] = 1.0
            v_axis = np.cross(normal, u_axis)
            base = len(ps)
            for du, dv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                ps.append(normal * h + u_axis * du * h + v_axis * dv * h)
                ns.append(normal)
                uvs.append(((du + 1) / 2, 1 - (dv + 1) / 2))
            idx += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return _primitive(np.array(ps), np.array(ns), np.array(uvs), np.array(idx))


def cylinder(radius: float = 0.5, height: float = 1.0, segments: int = 32) -> Primitive:
    """A capped cylinder along +Y from y=0 to y=height."""
    ang = np.linspace(0, 2 * np.pi, segments + 1)
    ring = np.stack([np.sin(ang), np.zeros_like(ang), np.cos(ang)], axis=1)
    ps = np.concatenate([ring * radius, ring * radius + [0, height, 0]])
    ns = np.concatenate([ring, ring])
    uvs = np.concatenate(
        [
            np.stack([ang / (2 * np.pi), np.ones_like(ang)], 1),
            np.stack([ang / (2 * np.pi), np.zeros_like(ang)], 1),
        ]
    )
    n1 = segments + 1
    idx = [(i, i + 1, n1 + i + 1) for i in range(segments)]
    idx += [(i, n1 + i + 1, n1 + i) for i in range(segments)]
    p_list, n_list, uv_list = [ps], [ns], [uvs]
    base = len(ps)
    for y, sign in ((height, 1.0), (0.0, -1.0)):
        center = base
        p_list.append(np.array([[0, y, 0]]))
        n_list.append(np.array([[0, sign, 0]]))
        uv_list.append(np.array([[0.5, 0.5]]))
        rim = ring * radius + [0, y, 0]
        p_list.append(rim)
        n_list.append(np.tile([0, sign, 0], (n1, 1)))
        uv_list.append(0.5 + 0.5 * ring[:, [0, 2]])
        for i in range(segments):
            a, b = center + 1 + i, center + 2 + i
            idx.append((center, a, b) if sign > 0 else (center, b, a))
        base += 1 + n1
    return _primitive(
        np.concatenate(p_list), np.concatenate(n_list), np.concatenate(uv_list), np.array(idx)
    )


def icosphere(subdivisions: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (on the unit sphere) and triangle indices of a subdivided icosahedron."""
    t = (1.0 + 5.0**0.5) / 2.0
    verts = [
        (-1, t, 0),
        (1, t, 0),
        (-1, -t, 0),
        (1, -t, 0),
        (0, -1, t),
        (0, 1, t),
        (0, -1, -t),
        (0, 1, -t),
        (t, 0, -1),
        (t, 0, 1),
        (-t, 0, -1),
        (-t, 0, 1),
    ]
    v = [np.array(p, float) / np.linalg.norm(p) for p in verts]
    faces = [
        (0, 11, 5),
        (0, 5, 1),
        (0, 1, 7),
        (0, 7, 10),
        (0, 10, 11),
        (1, 5, 9),
        (5, 11, 4),
        (11, 10, 2),
        (10, 7, 6),
        (7, 1, 8),
        (3, 9, 4),
        (3, 4, 2),
        (3, 2, 6),
        (3, 6, 8),
        (3, 8, 9),
        (4, 9, 5),
        (2, 4, 11),
        (6, 2, 10),
        (8, 6, 7),
        (9, 8, 1),
    ]
    for _ in range(subdivisions):
        cache: dict[tuple[int, int], int] = {}

        def midpoint(a: int, b: int, cache: dict[tuple[int, int], int] = cache) -> int:
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = v[a] + v[b]
                v.append(m / np.linalg.norm(m))
                cache[key] = len(v) - 1
            return cache[key]

        new_faces = []
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            new_faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new_faces
    return np.array(v), np.array(faces, dtype=np.uint32)


def circumscribe(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Scale a convex mesh around the origin so that it contains the unit sphere: every face
    plane ends up at distance >= 1 (a proxy drawn for a light must cover all it lights)."""
    tri = vertices[faces.astype(np.int64)]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    distance = np.abs(np.einsum("ij,ij->i", n, tri[:, 0]))
    return vertices / distance.min()


def cone(segments: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """A closed cone with its apex at the origin, opening along -Z, length 1 and a base
    polygon that circumscribes the unit circle (so the true cone fits inside)."""
    ang = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    r = 1.0 / np.cos(np.pi / segments)
    rim = np.stack([np.cos(ang) * r, np.sin(ang) * r, -np.ones_like(ang)], axis=1)
    verts = np.vstack([[0.0, 0.0, 0.0], rim, [0.0, 0.0, -1.0]])
    base = segments + 1
    faces = []
    for i in range(segments):
        a, b = 1 + i, 1 + (i + 1) % segments
        faces.append((0, a, b))
        faces.append((base, b, a))
    return verts, np.array(faces, dtype=np.uint32)
