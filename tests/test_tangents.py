"""Generated tangents split vertices at mirrored-UV seams, as MikkTSpace does: checked against
MikkTSpace's rules (unit, orthogonal to the normal, handedness +-1 and the same on every corner
of a triangle, along the face's dP/du, a vertex split only where its faces' UV orientations
disagree) and by hand on a mirrored strip. No sample model here ships reference tangents."""

from __future__ import annotations

import numpy as np

from froxel.scene.geometry import split_tangents, uv_sphere
from froxel.scene.gltf import load_gltf
from froxel.scene.types import MorphTarget, Primitive
from tests.gltf_builder import GltfBuilder

# Two quads sharing the edge x = 0; the right one's UVs mirror the left's (u = 1 on the seam).
STRIP_P = np.array([[-1, 1, 0], [0, 1, 0], [1, 1, 0], [-1, -1, 0], [0, -1, 0], [1, -1, 0]], float)
STRIP_UV = np.array([[0, 0], [1, 0], [0, 0], [0, 1], [1, 1], [0, 1]], float)
STRIP_I = np.array([0, 3, 4, 0, 4, 1, 1, 4, 5, 1, 5, 2], np.uint32)


def _strip() -> Primitive:
    return Primitive(
        positions=STRIP_P.astype(np.float32),
        indices=STRIP_I,
        normals=np.tile(np.array([0, 0, 1], np.float32), (6, 1)),
        texcoords=[STRIP_UV.astype(np.float32)],
        joints=[np.arange(24, dtype=np.uint16).reshape(6, 4)],
        joint_weights=[np.tile(np.array([1, 0, 0, 0], np.float32), (6, 1))],
        targets=[MorphTarget(positions=np.arange(18, dtype=np.float32).reshape(6, 3))],
    )


def check_mikktspace_rules(prim: Primitive, uv_set: int = 0) -> None:
    t = prim.tangents.astype(np.float64)
    n = prim.normals.astype(np.float64)
    np.testing.assert_allclose(np.linalg.norm(t[:, :3], axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(np.einsum("ij,ij->i", t[:, :3], n), 0.0, atol=1e-5)
    assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}
    tri = prim.indices.astype(np.int64).reshape(-1, 3)
    # One handedness per triangle: its corners were never averaged with mirrored faces.
    assert np.all(t[tri, 3] == t[tri[:, :1], 3])
    # Each corner's tangent follows its face's dP/du (v flipped to MikkTSpace's frame).
    p, uv = prim.positions.astype(np.float64), prim.texcoords[uv_set].astype(np.float64)
    uv = np.stack([uv[:, 0], 1 - uv[:, 1]], 1)
    e1, e2 = p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]
    d1, d2 = uv[tri[:, 1]] - uv[tri[:, 0]], uv[tri[:, 2]] - uv[tri[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > 1e-12
    dpdu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) / np.where(ok, det, 1.0)[:, None]
    dpdv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) / np.where(ok, det, 1.0)[:, None]
    for c in range(3):
        v = tri[ok, c]
        assert np.all(np.einsum("ij,ij->i", t[v, :3], dpdu[ok]) > 0.0)
        # Handedness: cross(N, T) w along the face's dP/dv (v flipped: image up).
        bitangent = np.cross(n[v], t[v, :3]) * t[v, 3:4]
        assert np.all(np.einsum("ij,ij->i", bitangent, dpdv[ok]) > 0.0)


def test_mirrored_seam_is_split_by_hand():
    prim = split_tangents(_strip(), 0)
    assert prim.vertex_count == 8  # the two seam vertices, once per side
    check_mikktspace_rules(prim)
    tri = prim.indices.astype(np.int64).reshape(-1, 3)
    left, right = np.unique(tri[:2]), np.unique(tri[2:])
    assert not set(left) & set(right)
    np.testing.assert_allclose(prim.tangents[left], np.tile([1, 0, 0, 1], (4, 1)), atol=1e-6)
    np.testing.assert_allclose(prim.tangents[right], np.tile([-1, 0, 0, -1], (4, 1)), atol=1e-6)
    # Every per-vertex array follows its vertex through the split.
    original = [int(np.flatnonzero(np.all(p == STRIP_P, axis=1))[0]) for p in prim.positions]
    np.testing.assert_array_equal(prim.joints[0], _strip().joints[0][original])
    np.testing.assert_array_equal(
        prim.targets[0].positions, _strip().targets[0].positions[original]
    )
    np.testing.assert_array_equal(prim.texcoords[0], STRIP_UV[original])


def test_no_seam_no_split():
    sphere = uv_sphere(segments=12, rings=6)
    sphere.tangents = None
    prim = split_tangents(sphere, 0)
    assert prim.vertex_count == sphere.vertex_count
    np.testing.assert_array_equal(prim.indices, sphere.indices)
    check_mikktspace_rules(prim)


def test_random_mirrored_sphere_follows_the_rules():
    """A sphere whose left half has its u mirrored: every vertex on the mirror line splits."""
    sphere = uv_sphere(segments=16, rings=8)
    uv = sphere.texcoords[0].copy()
    mirrored = uv[:, 0] > 0.5
    uv[mirrored, 0] = 1.0 - uv[mirrored, 0]
    sphere.texcoords = [uv]
    prim = split_tangents(sphere, 0)
    assert prim.vertex_count > sphere.vertex_count
    check_mikktspace_rules(prim)


def test_loader_splits_seams_of_normal_mapped_primitives(tmp_path):
    b = GltfBuilder()
    tex = b.texture(np.full((2, 2, 4), 128, np.uint8))
    mat = b.material(normalTexture={"index": tex})
    normals = np.tile([0, 0, 1], (6, 1))
    prim = b.primitive(
        STRIP_P, normals=normals, texcoords=(STRIP_UV,), indices=STRIP_I, material=mat
    )
    b.scene([b.node(mesh=b.mesh(prim))])
    loaded = load_gltf(b.write_gltf(tmp_path / "s.gltf")).meshes[0].primitives[0]
    assert loaded.vertex_count == 8
    check_mikktspace_rules(loaded)
