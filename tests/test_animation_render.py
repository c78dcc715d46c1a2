"""Animation and variants end to end: ``froxel render --time/--animation/--variant`` and the
viewer's player draw the posed scene (node animations move through the transform upload)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from froxel.app.cli import main
from froxel.errors import AssetWarning
from froxel.scene.gltf import load_gltf
from tests.gltf_builder import QUAD_INDICES, QUAD_NORMALS, QUAD_POSITIONS, QUAD_UVS, GltfBuilder

pytestmark = pytest.mark.gpu
SIZE = (48, 32)


def moving_quad(tmp_path, *, variants: bool = False):
    """A 2x2 quad facing a camera 5 units away, moved 1 along +x over one second (second
    animation: along -y); with ``variants``, variant "green" swaps its white material."""
    b = GltfBuilder()
    white = b.material(pbrMetallicRoughness={"baseColorFactor": [1, 1, 1, 1]})
    prim = b.primitive(
        QUAD_POSITIONS,
        normals=QUAD_NORMALS,
        texcoords=(QUAD_UVS,),
        indices=QUAD_INDICES,
        material=white,
    )
    if variants:
        green = b.material(pbrMetallicRoughness={"baseColorFactor": [0, 1, 0, 1]})
        b.doc["extensions"] = {"KHR_materials_variants": {"variants": [{"name": "green"}]}}
        b.use_extension("KHR_materials_variants")
        prim["extensions"] = {
            "KHR_materials_variants": {"mappings": [{"material": green, "variants": [0]}]}
        }
    quad = b.node(mesh=b.mesh(prim))
    cam = b.camera(type="perspective", perspective={"yfov": math.radians(60), "znear": 0.1})
    eye = b.node(camera=cam, translation=[0, 0, 5])
    b.scene([quad, eye])
    b.animation((quad, "translation", [0, 1], [[0, 0, 0], [1, 0, 0]], "LINEAR"), name="right")
    b.animation((quad, "translation", [0, 2], [[0, 0, 0], [0, -1, 0]], "LINEAR"), name="down")
    return b.write_gltf(tmp_path / "moving.gltf")


def _render(tmp_path, path, *args: str) -> dict[str, np.ndarray]:
    out, aovs = tmp_path / "out.png", tmp_path / "aovs"
    size = f"{SIZE[0]}x{SIZE[1]}"
    code = main(
        ["render", str(path), "-o", str(out), "--size", size, "--aov-dir", str(aovs), *args]
    )
    assert code == 0
    return {name: np.load(aovs / f"{name}.npy") for name in ("depth", "position", "base_color")}


def _covered_x(aovs: dict[str, np.ndarray]) -> tuple[float, float]:
    p = aovs["position"][np.isfinite(aovs["depth"])]
    return float(p[:, 0].min()), float(p[:, 0].max())


def test_render_time_and_animation(tmp_path, gpu):
    path = moving_quad(tmp_path)
    lo0, hi0 = _covered_x(_render(tmp_path, path))
    lo1, hi1 = _covered_x(_render(tmp_path, path, "--time", "1"))
    half = _covered_x(_render(tmp_path, path, "--time", "0.5"))
    # Pixel centres sample the quad's x range, whose edges move with the node.
    assert lo1 - lo0 == pytest.approx(1.0, abs=0.15) and hi1 - hi0 == pytest.approx(1.0, abs=0.15)
    assert half[0] - lo0 == pytest.approx(0.5, abs=0.15)
    down = _render(tmp_path, path, "--time", "2", "--animation", "1")
    p = down["position"][np.isfinite(down["depth"])]
    assert float(p[:, 1].max()) == pytest.approx(0.0, abs=0.15)  # the top edge moved to y = 0


def test_render_variant(tmp_path, gpu):
    path = moving_quad(tmp_path, variants=True)
    for args, colour in (((), [1, 1, 1]), (("--variant", "green"), [0, 1, 0])):
        aovs = _render(tmp_path, path, *args)
        covered = aovs["base_color"][np.isfinite(aovs["depth"])]
        np.testing.assert_allclose(covered, np.broadcast_to(colour, covered.shape), atol=1e-3)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--animation", "2"), "2 animation"),
        (("--variant", "blue"), "no material variant 'blue'"),
    ],
)
def test_render_rejects_unknown_animation_and_variant(tmp_path, capsys, args, message):
    path = moving_quad(tmp_path, variants=True)
    code = main(["render", str(path), "-o", str(tmp_path / "x.png"), "--size", "8x8", *args])
    assert code == 2
    assert message in capsys.readouterr().err


def test_render_time_without_animations(tmp_path, capsys):
    code = main(["render", "builtin:spheres", "-o", str(tmp_path / "x.png"), "--time", "1"])
    assert code == 2 and "has no animations" in capsys.readouterr().err


def skinned_quad(tmp_path):
    """moving_quad's quad, camera and animations, but moved by the one joint it is skinned to
    (identity inverse bind matrix); the mesh node's own transform, 5 up, is ignored by
    skinning (glTF 2.0 sec. 3.7.3), so the quad stays in view."""
    b = GltfBuilder()
    prim = b.primitive(QUAD_POSITIONS, normals=QUAD_NORMALS, indices=QUAD_INDICES)
    prim["attributes"]["JOINTS_0"] = b.accessor(np.zeros((4, 4)), component_type=5121)
    prim["attributes"]["WEIGHTS_0"] = b.accessor(np.tile([1, 0, 0, 0], (4, 1)).astype(np.float32))
    joint = b.node()
    body = b.node(mesh=b.mesh(prim), skin=b.skin([joint]), translation=[0, 5, 0])
    cam = b.camera(type="perspective", perspective={"yfov": math.radians(60), "znear": 0.1})
    b.scene([joint, body, b.node(camera=cam, translation=[0, 0, 5])])
    b.animation((joint, "translation", [0, 1], [[0, 0, 0], [1, 0, 0]], "LINEAR"))
    b.animation((joint, "translation", [0, 2], [[0, 0, 0], [0, -1, 0]], "LINEAR"))
    return b.write_gltf(tmp_path / "skinned.gltf")


def test_render_time_draws_skinned_meshes_posed(tmp_path):
    """Skinned meshes load without a warning and ``--time`` draws them posed by their joints."""
    path = skinned_quad(tmp_path)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        load_gltf(path)
    assert not [r for r in record if issubclass(r.category, AssetWarning)]
    lo0, hi0 = _covered_x(_render(tmp_path, path, "--time", "0"))
    lo1, hi1 = _covered_x(_render(tmp_path, path, "--time", "1"))
    assert lo1 - lo0 == pytest.approx(1.0, abs=0.15) and hi1 - hi0 == pytest.approx(1.0, abs=0.15)


@pytest.mark.parametrize("make", [moving_quad, skinned_quad], ids=["node", "skin"])
def test_viewer_player_poses_the_drawn_scene(gpu, tmp_path, make):
    """The player's seek moves the quad (by its node, or by its skin's joint) on screen exactly
    as a fresh render at that time."""
    from rendercanvas.offscreen import RenderCanvas

    from froxel.app.viewer import Viewer, ViewerOptions
    from froxel.render.renderer import Renderer

    path = make(tmp_path)
    canvas = RenderCanvas(size=SIZE)
    v = Viewer(canvas, load_gltf(path), Renderer(size=SIZE), ViewerOptions(overlay=False))
    try:
        start = np.asarray(canvas.draw())[..., :3]
        v.player.seek(0.75)
        moved = np.asarray(canvas.draw())[..., :3]
        posed = load_gltf(path)
        posed.set_time(0.75)
        expected = Renderer(size=SIZE).render(posed).image[..., :3]
        assert np.abs(moved.astype(int) - expected.astype(int)).max() <= 1
        assert np.abs(moved.astype(int) - start.astype(int)).max() > 50
        # Playing advances and loops over the animation's duration.
        v.player.playing = True
        v.player.advance(0.5)
        assert v.player.time == pytest.approx(0.25)
        v.player.select(1)
        assert v.player.time == 0.0 and v.player.duration == 2.0
    finally:
        v.close()


def test_viewer_overlay_shows_the_player_and_variants(gpu, tmp_path):
    """The overlay's animation and variant controls draw (imgui calls run every frame)."""
    from rendercanvas.offscreen import RenderCanvas

    from froxel.app.viewer import Viewer, ViewerOptions
    from froxel.render.renderer import Renderer

    canvas = RenderCanvas(size=(160, 120))
    scene = load_gltf(moving_quad(tmp_path, variants=True))
    options = ViewerOptions(animation=1, time=0.5, variant="green")
    v = Viewer(canvas, scene, Renderer(size=(160, 120)), options)
    try:
        assert v.overlay is not None
        calls = []
        controls = v.overlay._animation
        v.overlay._animation = lambda: (calls.append(1), controls())[1]
        for _ in range(2):
            np.asarray(canvas.draw())
        assert len(calls) == 2  # its section is open by default
        assert v.player.index == 1 and v.player.time == 0.5
        assert scene.active_variant == "green" and v.error is None
    finally:
        v.close()
