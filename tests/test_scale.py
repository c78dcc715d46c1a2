"""Scale without the CPU in the loop (docs/scale.md): the frame's draw commands do not grow
with the object count, the camera and the light nodes are found once per scene change while
edits to lights still show, the node hierarchy flattens to the walk's matrices, glTF instancing
becomes instanced draws, a scene too large for the memory budget or the adapter's limits fails
with one clear error before anything is uploaded, and ``froxel info SCENE`` and ``froxel
bench`` report the scale figures."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from froxel.app.bench import format_table, run_bench
from froxel.app.cli import main
from froxel.errors import GpuError
from froxel.render.lighting import (
    SceneLights,
    influence_radii,
    light_influence_radius,
    pack_light_arrays,
)
from froxel.render.renderer import Renderer
from froxel.render.scene_gpu.budget import check_fits, parse_bytes, scene_bytes
from froxel.scene.builtin import load_builtin
from froxel.scene.flat import flatten
from froxel.scene.gltf import load_gltf
from froxel.scene.transforms import translation, trs
from froxel.scene.types import Light, LightType, Node
from tests.gltf_builder import quad_scene

SIZE = (64, 48)


def test_draw_commands_do_not_grow_with_the_objects(gpu) -> None:
    """Indirect drawing encodes one multi-draw per pipeline state whatever the city's size;
    direct drawing one draw per draw group. The shadow maps (GPU-culled views) add one
    multi-draw per view and pipeline state, whatever the size too."""
    calls = {}
    for objects in (60, 600):
        scene = load_builtin("city", objects=objects, lights=4)
        for drawing in ("indirect", "direct", "shadowed"):
            culling = "off" if drawing == "direct" else "frustum"
            r = Renderer(size=SIZE, technique="deferred", culling=culling,
                         drawing="direct" if drawing == "direct" else "indirect",
                         shadows="maps" if drawing == "shadowed" else "off")  # fmt: skip
            calls[(objects, drawing)] = r.draw(scene).draw_calls
            groups = len(r.gpu_scene(scene).groups)
    assert calls[(60, "indirect")] == calls[(600, "indirect")] == 1
    assert calls[(600, "direct")] == groups > calls[(60, "direct")]
    assert calls[(60, "shadowed")] == calls[(600, "shadowed")] > 1


def test_camera_is_resolved_once_per_scene_change(gpu, monkeypatch) -> None:
    scene = load_builtin("cornell")
    calls = []
    original = scene.camera_views
    monkeypatch.setattr(scene, "camera_views", lambda: calls.append(1) or original())
    r = Renderer(size=SIZE)
    first = [r.draw(scene).camera for _ in range(3)]
    assert len(calls) == 1 and first[0] is first[2]
    scene.transforms_version += 1
    moved = r.draw(scene).camera
    assert len(calls) == 2 and moved is not first[0]


def test_scene_lights_follow_edits_without_a_version_change() -> None:
    scene = load_builtin("cornell")
    gather = SceneLights()
    lights, worlds = gather.gather(scene)
    assert len(lights) == 1
    node = next(i for i, n in enumerate(scene.nodes) if n.light is not None)
    scene.nodes[node].matrix = translation((0.3, 1.2, 0.4))  # moved in place: no version bump
    _, worlds = gather.gather(scene)
    np.testing.assert_allclose(worlds[0][:3, 3], [0.3, 1.2, 0.4])
    scene.nodes[node].light = None  # switched off
    assert gather.gather(scene)[0] == []
    scene.nodes[node].light = 0
    scene.lights.append(Light(LightType.SPOT, intensity=5.0))
    parent = scene.add_node(Node(matrix=translation((1.0, 0.0, 0.0))))
    child = scene.add_node(Node(light=1, matrix=translation((0.0, 2.0, 0.0))), root=False)
    scene.nodes[parent].children.append(child)  # a new node: found again
    lights, worlds = gather.gather(scene)
    assert [lt.type for lt in lights] == [LightType.POINT, LightType.SPOT]
    np.testing.assert_allclose(worlds[1][:3, 3], [1.0, 2.0, 0.0])
    # The same lights and matrices as the scene's own walk.
    reference = scene.light_instances()
    assert [lt for lt, _ in reference] == lights
    np.testing.assert_allclose(np.stack([w for _, w in reference]), worlds)


def test_flatten_matches_the_walk() -> None:
    scene = load_builtin("spheres")
    a = scene.add_node(Node(matrix=trs(t=(1, 2, 3), r=(0.0, 0.38, 0.0, 0.92))))
    b = scene.add_node(Node(matrix=trs(t=(0, 1, 0), s=(2, 2, 2)), mesh=0), root=False)
    c = scene.add_node(Node(matrix=trs(t=(0.5, 0, 0)), light=0), root=False)
    scene.nodes[a].children.append(b)
    scene.nodes[b].children.append(c)
    flat = flatten(scene)
    walk = list(scene.walk())
    assert flat.nodes.tolist() == [i.node for i in walk]
    np.testing.assert_allclose(flat.worlds, np.stack([i.world for i in walk]), atol=1e-12)
    meshes = [k for k, i in enumerate(walk) if scene.nodes[i.node].mesh is not None]
    assert flat.meshes.tolist() == meshes
    assert flat.parents[flat.nodes.tolist().index(c)] == flat.nodes.tolist().index(b)


def test_vectorised_light_packing_matches_per_light_radii() -> None:
    rng = np.random.default_rng(2)
    lights = []
    for k in range(200):
        kind = [LightType.POINT, LightType.SPOT, LightType.DIRECTIONAL][k % 3]
        ranged = rng.random() < 0.5
        lights.append(
            Light(
                kind,
                color=tuple(rng.random(3)),  # type: ignore[arg-type]
                intensity=float(rng.choice([0.0, rng.uniform(0.1, 100)])),
                range=float(rng.uniform(1, 20)) if ranged else None,
            )
        )
    worlds = np.stack([translation(rng.normal(size=3)) for _ in lights])
    packed = pack_light_arrays(lights, worlds, 1e-3)
    kinds = [LightType.DIRECTIONAL, LightType.POINT, LightType.SPOT]
    order = sorted(range(len(lights)), key=lambda i: kinds.index(lights[i].type))
    expected = [min(light_influence_radius(lights[i], 1e-3), 3.0e38) for i in order]
    np.testing.assert_allclose(packed["influence_radius"], expected, rtol=1e-6)
    np.testing.assert_allclose(packed["position"], worlds[order][:, :3, 3], rtol=1e-6)
    assert math.isinf(influence_radii(np.array([0]), np.array([0.0]), np.array([1.0]), 0.1)[0])


def test_gpu_instancing_extension_draws_instanced(gpu, tmp_path) -> None:
    b = quad_scene()
    t = np.array([[x, 0.0, -z] for x in range(5) for z in range(8)], np.float32)
    b.doc["nodes"][0]["extensions"] = {
        "EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": b.accessor(t)}}
    }
    b.use_extension("EXT_mesh_gpu_instancing", required=True)
    scene = load_gltf(b.write_gltf(tmp_path / "instanced.gltf"))
    r = Renderer(size=SIZE, drawing="direct", culling="off", shadows="off")
    drawn = r.draw(scene)
    groups = r.gpu_scene(scene).groups
    assert len(r.gpu_scene(scene).instances) == 40
    assert len(groups) == 1 and groups.count.tolist() == [40]
    assert drawn.draw_calls == 1


def test_parse_bytes() -> None:
    assert parse_bytes("4GiB") == 4 * 2**30
    assert parse_bytes("512 MB") == 512_000_000
    assert parse_bytes("1.5k") == 1500
    assert parse_bytes("100") == 100
    for bad in ("", "-1GB", "lots", "4XB", "nanGB"):
        with pytest.raises(ValueError, match="memory size"):
            parse_bytes(bad)


def test_a_scene_over_the_budget_fails_before_uploading(gpu) -> None:
    scene = load_builtin("city", objects=60, lights=4)
    need = scene_bytes(scene)
    r = Renderer(size=SIZE, memory_budget=need.total // 2)
    with pytest.raises(GpuError, match="memory budget") as error:
        r.render(scene)
    assert "city" in str(error.value) and "geometry" in str(error.value)
    assert r._gpu_scene is None  # nothing was uploaded
    # It fits a budget just above its needs, and the upload is what was counted.
    r = Renderer(size=SIZE, memory_budget=need.total + 1)
    r.render(scene)
    assert r.gpu_scene(scene).geometry.bytes >= need.geometry


def test_a_binding_over_the_adapter_limit_fails_clearly() -> None:
    scene = load_builtin("city", objects=60, lights=4)
    need = scene_bytes(scene)
    limits = {"max-storage-buffer-binding-size": need.vertex_attributes - 1}
    with pytest.raises(GpuError, match=r"vertex attributes.*max-storage-buffer-binding-size"):
        check_fits(scene, limits, None)


def test_froxel_info_reports_a_scene(gpu, capsys) -> None:
    assert main(["info", "builtin:city", "--objects", "60", "--lights", "4"]) == 0
    out = capsys.readouterr().out
    for field in ("loaded in", "triangles", "draws", "materials", "textures", "GPU memory"):
        assert field in out
    assert main(["info", "builtin:city", "--objects", "60", "--lights", "4", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    scene = load_builtin("city", objects=60, lights=4)
    assert info["instances"] == sum(1 for n in scene.nodes if n.mesh is not None)
    assert info["triangles"] > info["stored_triangles"] > 0  # repeated meshes are stored once
    assert info["draw_groups"] < info["instances"] and info["pipeline_states"] == 1
    assert info["gpu_bytes"]["geometry"] > 0 and info["load_s"] >= 0
    assert main(["info", "builtin:city", "--objects", "60", "--memory-budget", "1kB"]) == 4
    assert "does not fit" in capsys.readouterr().err


def test_bench_reports_draws_culling_and_the_frame_split(gpu) -> None:
    results, meta = run_bench(
        "builtin:city",
        ["clustered", "visibility-clustered"],
        [4],
        (64, 48),
        frames=3,
        warmup=1,
        progress=False,
        objects=60,
        raster="compute",
    )
    by = {r.technique: r for r in results}
    assert by["clustered"].draw_calls >= 1
    assert (
        by["visibility-clustered"].instance_stats["instances"]
        == by["clustered"].instance_stats["instances"]
    )
    assert by["visibility-clustered"].split_ms["resolve"].median > 0
    assert by["clustered"].split_ms["raster"].median > 0
    assert by["clustered"].cpu_thread_ms.median > 0
    table = format_table(results, meta)
    assert "whole-frame GPU speed-up over clustered" in table and "culled" in table
