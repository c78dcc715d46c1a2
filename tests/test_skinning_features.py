"""Skins and morph targets with the rest of the renderer: ray-traced shadows and the path
tracer see the posed mesh (the BVH refits after a pose change and its boxes contain the posed
triangles; emissive triangles are weighed by their posed areas), path-tracer accumulation
starts over on a new pose, transparency's per-triangle sort orders the posed triangles, batch
frames are posed at their time, and untrusted files cannot multiply the deformed copies.

References: the float64 posed vertices of tests/reference/skinning.py, drawn as a static mesh
(tests/test_skinning.py ``cpu_deformed``)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from froxel.errors import AssetError
from froxel.gpu.layouts import CONSTANTS
from froxel.render.renderer import Renderer
from froxel.scene.camera import look_at
from froxel.scene.geometry import quad_xy
from froxel.scene.gltf import load_gltf
from froxel.scene.limits import Limits
from froxel.scene.transforms import trs
from froxel.scene.types import Camera, CameraView, Light, LightType, Material, Scene
from tests.gltf_builder import GltfBuilder
from tests.harness import add_light, add_mesh, light_matrix
from tests.test_skinning import (
    SIZE,
    Rig,
    animated_weights,
    chain_rig,
    cpu_deformed,
    expected,
    ribbon,
)
from tests.test_techniques import psnr

pytestmark = pytest.mark.gpu

BVH_NONE = CONSTANTS["BVH_NONE"]
# Before and after: the BVH is built at the first pose and refit to the second.
FIRST, SECOND = 0.4, 1.4
VIEW = CameraView(
    Camera(yfov=math.radians(45), znear=0.1),
    look_at(np.array([0.0, 1.0, 6.0]), np.array([0.0, 0.9, 0.0])),
)


def lit_rig(tmp_path: Path) -> tuple[Scene, Rig]:
    """The morphed, skinned ribbon glowing orange in front of a grey backdrop, under a sun
    that casts its shadow on the backdrop."""
    rig = chain_rig(tmp_path, morph=True)
    scene = load_gltf(rig.path)
    scene.materials[0].emissive_factor = (0.5, 0.3, 0.1)
    backdrop = Material(base_color_factor=(0.7, 0.7, 0.7, 1.0), roughness_factor=0.8)
    add_mesh(scene, quad_xy(10.0, 7.0), backdrop, trs(t=(0.0, 0.9, -1.5)))
    sun = Light(LightType.DIRECTIONAL, intensity=3.0)
    add_light(scene, sun, light_matrix((0.0, 0.0, 5.0), (0.25, -0.2, -1.0)))
    return scene, rig


def root_box(nodes: np.ndarray, root: int) -> tuple[np.ndarray, np.ndarray]:
    n = nodes[root]
    if n["child_b"] == BVH_NONE:
        return n["lo_a"], n["hi_a"]
    return np.minimum(n["lo_a"], n["lo_b"]), np.maximum(n["hi_a"], n["hi_b"])


@pytest.mark.parametrize(
    ("technique", "options"),
    [("forward", {"shadows": "rt"}), ("pathtrace", {"spp": 8, "max_bounces": 2})],
)
def test_ray_tracing_sees_the_posed_mesh(tmp_path, gpu, technique, options):
    """Posed at FIRST, then at SECOND (a refit), the skinned scene renders as the reference's
    vertices drawn static: PSNR >= 60 dB in linear HDR (about 120 dB measured on lavapipe;
    without the refit 33 dB with rt shadows and 25 dB path traced). The bottom level holds the
    posed triangles, the top level's root box contains them in world space, and the emissive
    table weighs the posed triangle areas (the rest pose's total is 5% lower)."""
    scene, rig = lit_rig(tmp_path)
    kw = dict(size=SIZE, env=None, default_light="off", technique=technique,
              hdr_format="rgba32float", **options)  # fmt: skip
    r = Renderer(**kw)
    scene.set_time(FIRST)
    r.render(scene, camera=VIEW, hdr=True)
    scene.set_time(SECOND)
    posed = r.render(scene, camera=VIEW, hdr=True).hdr
    static = cpu_deformed(scene, rig, animated_weights(SECOND))
    reference_renderer = Renderer(**kw)
    reference = reference_renderer.render(static, camera=VIEW, hdr=True).hdr
    assert posed is not None and reference is not None
    assert psnr(posed, reference) >= 60.0

    g, g_static = r.gpu_scene(scene), reference_renderer.gpu_scene(static)
    assert g.emissive_count == g_static.emissive_count > 0
    assert g.emissive_total == pytest.approx(g_static.emissive_total, rel=1e-5)

    local = expected(scene, rig.body, animated_weights(SECOND))[0]
    index = list(g.instances["node"]).index(rig.body)
    record = g.instances[index]
    blas = g.bvh.read_level()
    segment = next(
        s
        for s in blas["segments"]
        if (s["first_index"], s["base_vertex"]) == (record["first_index"], record["base_vertex"])
    )
    span = slice(int(segment["leaf_offset"]), int(segment["leaf_offset"] + segment["leaf_count"]))
    leaves = blas["triangles"][span]
    corners = local[scene.meshes[0].primitives[0].indices.reshape(-1, 3)[leaves["triangle"]]]
    for k, name in enumerate(("p0", "p1", "p2")):
        np.testing.assert_allclose(leaves[name], corners[:, k], atol=2e-5)
    lo, hi = root_box(blas["nodes"], int(g.bvh.instance_roots[index]))
    assert np.all(local >= lo - 1e-5) and np.all(local <= hi + 1e-5)
    world = np.asarray(record["model"], np.float64).T  # stored column-major
    p = local @ world[:3, :3].T + world[:3, 3]
    lo, hi = root_box(g.bvh.read_level(top=True)["nodes"], 0)
    assert np.all(p >= lo - 1e-4) and np.all(p <= hi + 1e-4)


def test_shadow_maps_follow_the_pose(tmp_path, gpu):
    """Shadow maps (the default) of the posed mesh: drawn at FIRST, then at SECOND by the same
    renderer (its cached tiles of the first pose among them), the frame equals the reference's
    vertices drawn static at SECOND (PSNR >= 60 dB in linear HDR); a tile kept from the first
    pose would leave the shadow where the ribbon was."""
    scene, rig = lit_rig(tmp_path)
    kw = dict(size=SIZE, env=None, default_light="off", hdr_format="rgba32float")
    r = Renderer(**kw)
    scene.set_time(FIRST)
    first = r.render(scene, camera=VIEW, hdr=True).hdr
    scene.set_time(SECOND)
    posed = r.render(scene, camera=VIEW, hdr=True).hdr
    static = cpu_deformed(scene, rig, animated_weights(SECOND))
    reference = Renderer(**kw).render(static, camera=VIEW, hdr=True).hdr
    assert first is not None and posed is not None and reference is not None
    assert psnr(posed, reference) >= 60.0
    assert psnr(first, reference) < 40.0


def test_path_tracer_accumulation_restarts_on_a_new_pose(tmp_path, gpu):
    """A pose change that leaves every node transform of the instances as it was (only joints
    move) still starts the viewer's progressive sum over."""
    scene, _ = lit_rig(tmp_path)
    r = Renderer(size=(8, 8), technique="pathtrace", env=None, gpu=gpu)
    scene.set_time(FIRST)
    for _ in range(3):
        r.draw(scene, camera=VIEW)
    path = r.graph().passes["path_trace"]
    assert path.accumulated == 3  # type: ignore[attr-defined]
    models = r.gpu_scene(scene).instances["model"].copy()
    scene.set_time(SECOND)
    r.draw(scene, camera=VIEW)
    np.testing.assert_array_equal(r.gpu_scene(scene).instances["model"], models)
    assert path.accumulated == 1  # type: ignore[attr-defined]


def folding_strip(tmp_path: Path) -> Path:
    """The ribbon as a translucent strip, red on its left half and blue on its right, skinned
    to two joints: by 1 s the right half's joint has moved it 2 to the left and 1 back, behind
    the left half, still facing +z. Seen from +z the halves overlap; the rest pose is flat, so
    its triangle centroids all lie at one depth (and sort in index order, left before right in
    every row, which is front first)."""
    b = GltfBuilder()
    r = ribbon()
    x = r["positions"][:, 0]
    right = x > 1e-6
    colors = np.where(right[:, None], [0.1, 0.2, 1.0, 1.0], [1.0, 0.2, 0.1, 1.0])
    material = b.material(
        pbrMetallicRoughness={"baseColorFactor": [1, 1, 1, 0.5], "metallicFactor": 0.0},
        alphaMode="BLEND",
    )
    prim = b.primitive(r["positions"], normals=r["normals"], tangents=r["tangents"],
                       colors=colors, indices=r["indices"], material=material)  # fmt: skip
    n = len(x)
    joints = np.zeros((n, 4)) + np.where(right, 1, 0)[:, None] * [1, 0, 0, 0]
    prim["attributes"]["JOINTS_0"] = b.accessor(joints, component_type=5121)
    prim["attributes"]["WEIGHTS_0"] = b.accessor(np.tile(np.float32([1, 0, 0, 0]), (n, 1)))
    slide = b.node()
    root = b.node(children=[slide])
    body = b.node(mesh=b.mesh(prim), skin=b.skin([root, slide]))
    b.scene([root, body])
    b.animation((slide, "translation", [0, 1], [[0, 0, 0], [-2.0, 0, -1.0]], "LINEAR"))
    return b.write_gltf(tmp_path / "fold.gltf")


def test_sorted_triangles_of_a_skinned_mesh_follow_its_pose(tmp_path, gpu):
    """--sort-triangles on the folded strip equals the reference's vertices drawn static and
    sorted (PSNR >= 60 dB); index order (what the rest pose's centroids give) composites the
    front half under the back one, visibly (below 40 dB)."""
    scene = load_gltf(folding_strip(tmp_path))
    scene.set_time(1.0)
    view = CameraView(Camera(yfov=math.radians(40), znear=0.1),
                      look_at(np.array([-0.6, 0.2, 5.0]), np.array([-0.6, 0.0, 0.0])))  # fmt: skip
    kw = dict(size=SIZE, env="uniform:0.4,0.4,0.4", default_light="on", technique="forward",
              hdr_format="rgba32float")  # fmt: skip
    sorted_posed = Renderer(sort_triangles=True, **kw).render(scene, camera=view, hdr=True).hdr
    index_order = Renderer(**kw).render(scene, camera=view, hdr=True).hdr
    rig = Rig(Path(), 2, [2])
    static = cpu_deformed(scene, rig, np.zeros(0))
    reference = Renderer(sort_triangles=True, **kw).render(static, camera=view, hdr=True).hdr
    assert sorted_posed is not None and index_order is not None and reference is not None
    assert psnr(sorted_posed, reference) >= 60.0
    assert psnr(index_order, reference) < 40.0


def test_batch_frames_are_posed_at_their_time(tmp_path, gpu):
    """A batch job's time axis plays the glTF animation: each frame equals Renderer.render of
    the scene posed at that time, and the two times differ."""
    from froxel.batch import frames, load_job, make_plan

    rig = chain_rig(tmp_path, morph=True)
    job = {
        "output": "out",
        "size": list(SIZE),
        "scenes": [str(rig.path)],
        "cameras": [{"type": "look_at", "eye": [0.0, 1.0, 6.0], "target": [0.0, 0.9, 0.0]}],
        "environments": ["none"],
        "lights": ["scene"],
        "times": [0.0, SECOND],
        "outputs": ["hdr"],
    }
    path = tmp_path / "job.json"
    path.write_text(json.dumps(job))
    view = make_plan(load_job(path)).views[0][0].view
    got = {f.spec.time: f.arrays["hdr"] for f in frames(load_job(path))}
    scene = load_gltf(rig.path)
    for index, t in enumerate(job["times"]):
        scene.set_time(t)
        want = Renderer(size=SIZE, env=None).render(scene, camera=view, hdr=True, time_s=t).hdr
        assert want is not None
        np.testing.assert_allclose(got[index], want[..., :3], rtol=1e-5, atol=1e-6)
    assert np.abs(got[0] - got[1]).max() > 0.1


def test_moving_a_deformed_meshs_vertices_is_refused(tmp_path, gpu):
    """GpuScene.update_positions writes a mesh's shared copy; a skinned mesh's vertices come
    from its rest data and pose, so it says so instead of writing a copy the pose overwrites."""
    rig = chain_rig(tmp_path)
    scene = load_gltf(rig.path)
    g = Renderer(size=SIZE, env=None).gpu_scene(scene)
    with pytest.raises(ValueError, match="mesh 0 is skinned or morphed"):
        g.update_positions(0, 0, scene.meshes[0].primitives[0].positions)


def test_deformed_copies_count_towards_the_vertex_limit(tmp_path):
    """One small skinned mesh on many nodes: each node's copy counts, so the file is refused
    at the node that passes Limits.max_total_vertices, naming it."""
    rig = chain_rig(tmp_path, skins=3)
    vertices = load_gltf(rig.path).meshes[0].primitives[0].vertex_count
    load_gltf(rig.path, limits=Limits(max_total_vertices=4 * vertices))  # mesh + 3 copies
    with pytest.raises(AssetError, match=r"copy of mesh 0 .*max_total_vertices") as info:
        load_gltf(rig.path, limits=Limits(max_total_vertices=3 * vertices))
    assert f"/nodes/{rig.nodes[2]}/mesh" in str(info.value)
