"""The GPU BVH (render/scene_gpu/bvh.py, shaders/bvh_build.wgsl, ray_tracing.wgsl): every ray
of a random set gets the closest hit that brute force over all triangles finds (float64), and
that Embree finds (trimesh's ray caster, an independent implementation); moved vertices and
moved instances still match after a refit and a top-level rebuild; alpha-MASK cut-outs let rays
through; the tree's SAH cost stays near a CPU binned-SAH build's."""

from __future__ import annotations

import numpy as np
import pytest

from froxel.gpu.layouts import CONSTANTS
from froxel.render.scene_gpu import GpuScene
from froxel.scene.geometry import box, uv_sphere
from froxel.scene.transforms import trs
from froxel.scene.types import AlphaMode, Material, Primitive, Scene
from tests.harness import SHADING_LIBRARY, add_mesh, map_rows
from tests.reference import rays as ref

TRACE = (
    "test_trace.wgsl",
    """\
// a.xyz: origin, b.xyz: direction, b.w: 1 for an any-hit query
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    if (x.b.w > 0.5) {
        r.a = vec4f(select(0.0, 1.0, trace_occluded(x.a.xyz, x.b.xyz, RAY_FAR)));
        return r;
    }
    let h = trace_closest(x.a.xyz, x.b.xyz, RAY_FAR);
    r.a = vec4f(h.t, bitcast<f32>(h.instance), bitcast<f32>(h.triangle), 0.0);
    r.b = vec4f(h.bary, 0.0);
    return r;
}
""",
)


def random_scene(rng: np.random.Generator) -> Scene:
    """Triangle soups, spheres and boxes; shared meshes, rotations, non-uniform and mirroring
    scales (their normal matrices take rays into object space)."""
    scene = Scene()
    for k in range(6):
        n = int(rng.integers(20, 200))
        centers = rng.uniform(-2, 2, (n, 1, 3))
        pos = (centers + rng.normal(0, 0.3, (n, 3, 3))).reshape(-1, 3).astype(np.float32)
        prim = Primitive(pos, np.arange(3 * n, dtype=np.uint32))
        add_mesh(scene, prim, Material(), trs(t=rng.uniform(-3, 3, 3)))
        if k % 2:
            add_mesh(
                scene,
                uv_sphere(0.5 + 0.3 * k, 16, 8),
                Material(),
                trs(t=rng.uniform(-4, 4, 3), s=(1.0, 0.5 + k * 0.2, -1.0 if k == 3 else 1.0)),
            )
    shared_box = box((1.0, 0.6, 1.4))
    for q in ((0.0, 0.38, 0.0, 0.925), (0.2, 0.0, 0.1, 0.97)):
        add_mesh(scene, shared_box, Material(), trs(t=rng.uniform(-3, 3, 3), r=q))
    return scene


def rays(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    origins = rng.uniform(-6, 6, (n, 3))
    targets = rng.uniform(-3, 3, (n, 3))
    d = targets - origins
    return origins, d / np.linalg.norm(d, axis=1, keepdims=True)


def build(shared, scene: Scene) -> GpuScene:
    gscene = GpuScene(shared, scene)
    encoder = shared.device.create_command_encoder()
    gscene.update_bvh(encoder)
    shared.device.queue.submit([encoder.finish()])
    return gscene


def gpu_trace(shared, gscene, origins, directions, any_hit=False) -> np.ndarray:
    args = np.column_stack([origins, np.zeros(len(origins)), directions,
                            np.full(len(origins), float(any_hit))])  # fmt: skip
    return map_rows(shared, SHADING_LIBRARY, TRACE, args, scene=gscene)


def check_against_brute_force(out: np.ndarray, scene: Scene, origins, directions) -> None:
    """Same triangle, or (on an edge shared by two triangles, or coplanar ties) the same
    distance within float32 precision of the scene's size."""
    tris, ids = ref.world_triangles(scene)
    t_ref, i_ref = ref.closest_hits(origins, directions, tris)
    hit_ref = i_ref >= 0
    t_gpu = out[:, 0].astype(np.float64)
    inst = out[:, 1].view(np.uint32)
    tri = out[:, 2].view(np.uint32)
    hit_gpu = inst != CONSTANTS["BVH_NONE"]
    assert hit_ref.mean() > 0.3  # the set exercises hits and misses
    # A ray grazing an edge may hit in one and miss in the other; none here does by chance.
    np.testing.assert_array_equal(hit_gpu, hit_ref)
    same = (inst[hit_ref] == ids[i_ref[hit_ref], 0]) & (tri[hit_ref] == ids[i_ref[hit_ref], 1])
    np.testing.assert_allclose(t_gpu[hit_ref], t_ref[hit_ref], rtol=1e-4, atol=1e-4)
    assert same.mean() > 0.995, f"{(~same).sum()} rays hit another triangle at the same t"
    # The barycentrics put the hit on the ray.
    b = out[hit_ref, 4:7].astype(np.float64)
    corners = tris[i_ref[hit_ref]]
    P = np.einsum("nk,nkc->nc", b, corners)
    expect = origins[hit_ref] + t_ref[hit_ref, None] * directions[hit_ref]
    np.testing.assert_allclose(P[same], expect[same], atol=2e-3)


def test_closest_hits_match_brute_force(shared) -> None:
    rng = np.random.default_rng(12)
    scene = random_scene(rng)
    gscene = build(shared, scene)
    origins, directions = rays(rng, 3000)
    out = gpu_trace(shared, gscene, origins, directions)
    check_against_brute_force(out, scene, origins, directions)
    # Any-hit queries agree with closest-hit ones about whether something is there.
    occluded = gpu_trace(shared, gscene, origins, directions, any_hit=True)[:, 0] > 0.5
    np.testing.assert_array_equal(occluded, out[:, 1].view(np.uint32) != CONSTANTS["BVH_NONE"])


def test_closest_hits_match_embree(shared) -> None:
    trimesh = pytest.importorskip("trimesh")
    pytest.importorskip("embreex")
    from trimesh.ray.ray_pyembree import RayMeshIntersector

    rng = np.random.default_rng(3)
    scene = random_scene(rng)
    gscene = build(shared, scene)
    origins, directions = rays(rng, 3000)
    out = gpu_trace(shared, gscene, origins, directions)
    tris, ids = ref.world_triangles(scene)
    mesh = trimesh.Trimesh(tris.reshape(-1, 3), np.arange(3 * len(tris)).reshape(-1, 3),
                           process=False)  # fmt: skip
    caster = RayMeshIntersector(mesh)
    index = caster.intersects_first(origins, directions)
    hit = index >= 0
    np.testing.assert_array_equal(out[:, 1].view(np.uint32) != CONSTANTS["BVH_NONE"], hit)
    inst = out[hit, 1].view(np.uint32)
    tri = out[hit, 2].view(np.uint32)
    same = (inst == ids[index[hit], 0]) & (tri == ids[index[hit], 1])
    assert same.mean() > 0.995


def test_refit_after_moving_vertices_and_instances(shared) -> None:
    rng = np.random.default_rng(8)
    scene = random_scene(rng)
    gscene = build(shared, scene)
    before = gscene.bvh.read_level()["nodes"]["child_a"].copy()
    # Move every vertex of the first mesh, and one node.
    prim = scene.meshes[0].primitives[0]
    prim.positions = (prim.positions * 1.3 + rng.normal(0, 0.4, prim.positions.shape)).astype(
        np.float32
    )
    gscene.update_positions(0, 0, prim.positions)
    scene.nodes[2].matrix = trs(t=(0.5, -1.0, 0.3), r=(0.3, 0.1, 0.0, 0.95))
    gscene.update_transforms()
    encoder = shared.device.create_command_encoder()
    gscene.update_bvh(encoder)
    shared.device.queue.submit([encoder.finish()])
    # A refit keeps the topology.
    np.testing.assert_array_equal(gscene.bvh.read_level()["nodes"]["child_a"], before)
    origins, directions = rays(rng, 2000)
    check_against_brute_force(gpu_trace(shared, gscene, origins, directions), scene, origins,
                              directions)  # fmt: skip


def test_alpha_mask_cut_outs_let_rays_through(shared) -> None:
    """A quad whose material is alpha MASK with base-colour alpha below the cutoff is
    invisible to rays; with alpha above it, it is hit."""
    from froxel.scene.geometry import plane

    scene = Scene()
    for alpha, x in ((0.2, -2.0), (0.9, 2.0)):
        add_mesh(scene, plane(2.0, 2.0),
                 Material(base_color_factor=(1, 1, 1, alpha), alpha_mode=AlphaMode.MASK),
                 trs(t=(x, 0.0, 0.0)))  # fmt: skip
    gscene = build(shared, scene)
    origins = np.array([[-2.0, 3.0, 0.1], [2.0, 3.0, 0.1]])
    down = np.tile([0.0, -1.0, 0.0], (2, 1))
    out = gpu_trace(shared, gscene, origins, down)
    inst = out[:, 1].view(np.uint32)
    assert inst[0] == CONSTANTS["BVH_NONE"]
    assert inst[1] == 1 and abs(out[1, 0] - 3.0) < 1e-5


def test_lbvh_sah_cost_is_near_a_cpu_sah_build(shared) -> None:
    """The LBVH of a tessellated sphere and of a triangle soup costs at most 1.6x the SAH of a
    binned-SAH CPU build over the same triangles (docs/raytracing.md states the measured
    ratios)."""
    rng = np.random.default_rng(4)
    soup = (rng.uniform(-3, 3, (400, 1, 3)) + rng.normal(0, 0.2, (400, 3, 3))).reshape(-1, 3)
    for prim in (
        uv_sphere(1.0, 32, 16),
        Primitive(soup.astype(np.float32), np.arange(1200, dtype=np.uint32)),
    ):
        scene = Scene()
        add_mesh(scene, prim, Material(), np.eye(4))
        gscene = build(shared, scene)
        level = gscene.bvh.read_level()
        lbvh = ref.sah_cost_of_nodes(level["nodes"], 0, CONSTANTS["BVH_LEAF"])
        tris = prim.positions[prim.indices.reshape(-1, 3)].astype(np.float64)
        cpu = ref.sah_build_cost(tris.min(1), tris.max(1))
        assert lbvh < 1.6 * cpu, (lbvh, cpu)
        # Every triangle is a leaf exactly once.
        order = np.sort(level["triangles"]["triangle"])
        np.testing.assert_array_equal(order, np.arange(prim.triangle_count))


def test_files_and_functions_named_in_the_ray_tracing_doc_exist() -> None:
    """docs/raytracing.md names code (never pastes it): its shader and module files exist,
    and every WGSL function it names in backticks is defined."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    doc = (root / "docs" / "raytracing.md").read_text()
    src = root / "src" / "froxel"
    for path in set(re.findall(r"((?:shaders|render|tests)/[\w/]+\.(?:wgsl|py))", doc)):
        assert (src / path).exists() or (root / path).exists(), path
    shaders = "\n".join(p.read_text() for p in (src / "shaders").glob("*.wgsl"))
    named = set(re.findall(r"`((?:cs|trace|shadow|indirect|shade)_\w+)[`(]", doc))
    assert len(named) >= 8
    for name in named:
        assert re.search(rf"fn {name}\(", shaders), name
