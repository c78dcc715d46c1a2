"""Every lighting technique renders the forward reference's image, its light lists are
conservative against a float64 per-pixel reference, and the G-buffer round-trips."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from froxel.gpu.layouts import LIGHT_GRID
from froxel.gpu.resources import read_buffer
from froxel.gpu.shaders import SHADER_DIR
from froxel.render.mesh_draw import MeshPipelines
from froxel.render.passes.cluster_bounds import ClusterOptions
from froxel.render.passes.light_cull import LightCullPass
from froxel.render.renderer import Renderer, read_aovs
from froxel.render.techniques import RASTER_TECHNIQUES
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import look_at, projection
from froxel.scene.geometry import box, plane, quad_xy, uv_sphere
from froxel.scene.transforms import translation, trs
from froxel.scene.types import (
    Camera,
    CameraView,
    Image,
    Light,
    LightType,
    Material,
    Scene,
    Texture,
    TextureRef,
)
from tests.harness import add_light, add_mesh, light_matrix
from tests.reference.culling import lights_reaching, missing_lights, pixel_cells

pytestmark = pytest.mark.image

CULLED = ("tiled", "clustered", "forward-plus", "clustered-forward")
SIZE = (96, 64)
# Equivalence tolerance (HDR, peak = the forward image's maximum). Deferred techniques store
# base colour as sRGB8 and roughness/normal as 16-bit values in the G-buffer; that
# quantisation is what separates them from forward (observed on lavapipe and an H100:
# PSNR > 75 dB, max 0.5 % of peak).
MIN_PSNR_DB = 65.0
MAX_DIFF_OF_PEAK = 0.0075
# And per pixel, relative to the pixel's own value (floored at 1 % of peak), so a light missing
# from dim regions cannot hide behind a bright peak.
MAX_RELATIVE = 0.02
# The many-light hall is lit by its own lights alone (so that a light missing from a list
# shows); the Cornell room also gets the default sky, so image-based lighting must agree too.
ENVIRONMENTS = {"lights": None, "cornell": "sky"}


def psnr(a: np.ndarray, reference: np.ndarray) -> float:
    mse = float(np.mean((a.astype(np.float64) - reference) ** 2))
    return math.inf if mse == 0 else 10 * math.log10(float(reference.max()) ** 2 / mse)


@pytest.fixture(scope="module")
def lights_scene() -> Scene:
    scene = load_builtin("lights", lights=40)
    kinds = {lt.type for lt, _ in scene.light_instances()}
    assert kinds == {LightType.DIRECTIONAL, LightType.POINT, LightType.SPOT}
    assert any(max(m.emissive_factor) * m.emissive_strength > 0 for m in scene.materials)
    return scene


@pytest.fixture(scope="module")
def references(gpu, lights_scene) -> dict[str, np.ndarray]:
    out = {}
    for name, scene in (("lights", lights_scene), ("cornell", load_builtin("cornell"))):
        renderer = Renderer(
            size=SIZE, hdr_format="rgba32float", technique="forward", env=ENVIRONMENTS[name]
        )
        frame = renderer.render(scene, hdr=True)
        assert frame.hdr is not None and frame.hdr.max() > 0
        out[name] = frame.hdr
    return out


@pytest.mark.parametrize("technique", [t for t in RASTER_TECHNIQUES if t != "forward"])
@pytest.mark.parametrize("scene_name", ["lights", "cornell"])
def test_technique_matches_forward(
    technique, scene_name, lights_scene, references, artifacts
) -> None:
    scene = lights_scene if scene_name == "lights" else load_builtin("cornell")
    renderer = Renderer(
        size=SIZE, hdr_format="rgba32float", technique=technique, env=ENVIRONMENTS[scene_name]
    )
    hdr = renderer.render(scene, hdr=True).hdr
    reference = references[scene_name]
    assert hdr is not None
    peak = float(reference.max())
    diff = np.abs(hdr - reference)
    relative = diff / (reference + 0.01 * peak)
    ok = (
        psnr(hdr, reference) >= MIN_PSNR_DB
        and diff.max() <= MAX_DIFF_OF_PEAK * peak
        and relative.max() <= MAX_RELATIVE
    )
    if not ok:
        from froxel.io import write_png

        write_png(artifacts / "diff.png", np.clip(diff / peak * 255 * 20, 0, 255).astype(np.uint8))
    assert psnr(hdr, reference) >= MIN_PSNR_DB
    assert diff.max() <= MAX_DIFF_OF_PEAK * peak
    assert relative.max() <= MAX_RELATIVE


SPECIAL_POSITIONS: dict[str, np.ndarray] = {}


def culling_scene(camera_type: str) -> tuple[Scene, CameraView]:
    """A far wall, a floor and a box close to the camera (depth discontinuities inside tiles),
    with lights at tile corners, straddling the near plane, behind the camera, spots aimed
    sideways, and a scatter of small ones."""
    scene = Scene(name="culling")
    grey = Material(
        base_color_factor=(0.7, 0.7, 0.7, 1.0),
        metallic_factor=0.0,
        roughness_factor=0.6,
        double_sided=True,
    )
    add_mesh(scene, quad_xy(20.0, 12.0), grey, translation((0.0, 3.0, -12.0)))
    add_mesh(scene, plane(20.0, 24.0), grey, translation((0.0, -2.0, -4.0)))
    add_mesh(scene, box((1.2, 1.2, 1.2)), grey, trs(t=(0.6, -0.4, -2.5), r=(0.0, 0.38, 0.0, 0.92)))
    add_mesh(scene, uv_sphere(0.7, 24, 12), grey, translation((-2.0, -1.0, -6.0)))
    eye, target = np.array([0.0, 0.0, 1.0]), np.array([0.0, -0.5, -8.0])
    if camera_type == "orthographic":
        camera = Camera(type="orthographic", xmag=6.0, ymag=4.0, znear=0.2, zfar=40.0)
    else:
        camera = Camera(yfov=math.radians(60.0), znear=0.2, zfar=None)
    view = CameraView(camera, look_at(eye, target))
    rng = np.random.default_rng(3)
    for _ in range(60):
        p = rng.uniform((-8, -1.9, -12), (8, 5, 0))
        add_light(
            scene,
            Light(
                LightType.POINT,
                color=(1, 0.8, 0.6),
                intensity=2.0,
                range=float(rng.uniform(0.8, 3.0)),
            ),
            translation(p),
        )
    for _ in range(15):
        p = rng.uniform((-8, -1.5, -11), (8, 4, -1))
        d = rng.normal(size=3)
        add_light(
            scene,
            Light(
                LightType.SPOT,
                intensity=6.0,
                range=float(rng.uniform(2, 6)),
                inner_cone_angle=0.2,
                outer_cone_angle=float(rng.uniform(0.3, 1.0)),
            ),
            light_matrix(p, d),
        )
    cam_world = view.world
    forward, right = -cam_world[:3, 2], cam_world[:3, 0]
    specials = [
        # Straddling the near plane, and behind the camera but reaching in front of it.
        (eye + forward * 0.1 + right * 0.3, 3.0),
        (eye - forward * 1.0, 5.0),
    ]
    # On rays through tile corners (16-pixel tiles of the 80x56 test view), half a metre in
    # front of the back wall (z = -12).
    inv_view_proj = np.linalg.inv(projection(camera, 80 / 56) @ np.linalg.inv(cam_world))
    for px, py in ((16, 16), (32, 32), (48, 16), (64, 32)):
        ndc = np.array([2 * px / 80 - 1, 1 - 2 * py / 56])
        a4 = inv_view_proj @ np.array([*ndc, 1.0, 1.0])
        b4 = inv_view_proj @ np.array([*ndc, 0.5, 1.0])
        a3, b3 = a4[:3] / a4[3], b4[:3] / b4[3]
        ray = (b3 - a3) / np.linalg.norm(b3 - a3)
        hit = a3 + ray * ((-12.0 - a3[2]) / ray[2])
        specials.append((hit - ray * 0.5, 1.5))
    for p, r in specials:
        add_light(scene, Light(LightType.POINT, intensity=1.0, range=r), translation(p))
    # No range: its influence radius comes from the cut-off illuminance.
    specials.append((np.array([3.0, 1.0, -7.0]), 0.0))
    add_light(scene, Light(LightType.POINT, intensity=0.05), translation(specials[-1][0]))
    SPECIAL_POSITIONS[camera_type] = np.array([p for p, _ in specials])
    add_light(
        scene,
        Light(LightType.DIRECTIONAL, intensity=0.5),
        light_matrix((0, 0, 0), (0.2, -1.0, -0.3)),
    )
    return scene, view


@pytest.mark.parametrize("camera_type", ["perspective", "orthographic"])
@pytest.mark.parametrize("technique", CULLED)
def test_light_lists_are_conservative(gpu, technique, camera_type) -> None:
    scene, view = culling_scene(camera_type)
    renderer = Renderer(size=(80, 56), technique=technique, env=None)
    drawn = renderer.draw(scene, camera=view, aovs=True)
    aovs = read_aovs(gpu.device, drawn.compiled)
    device = gpu.device
    grid = read_buffer(device, drawn.texture("light_grid"), LIGHT_GRID.dtype, 1)[0]
    cells = int(grid["dims"][3])
    ranges = read_buffer(device, drawn.texture("cell_ranges"), np.uint32).reshape(-1, 2)[:cells]
    listed = read_buffer(device, drawn.texture("cell_lights"), np.uint32)
    lights = renderer.gpu_scene(scene).lights_array
    first_local = int(grid["first_local"])
    assert first_local == 1  # the one directional light is never culled
    covered = aovs["coverage"].ravel()
    reaching = lights_reaching(lights, aovs["position"], aovs["normal"], first_local)
    reaching &= covered[:, None]
    assert reaching.sum() > 500, "the scene must exercise the lists"
    for p in SPECIAL_POSITIONS[camera_type]:
        special = int(np.argmin(np.linalg.norm(lights["position"][first_local:] - p, axis=1)))
        assert reaching[:, special].any(), f"special light at {p} reaches no pixel"
    depth = np.where(aovs["coverage"], aovs["depth"], 1.0)
    cell, other = pixel_cells(grid, depth)
    missing = missing_lights(reaching, cell, other, ranges, listed, first_local)
    assert not missing, f"{len(missing)} (pixel, light) pairs missing, e.g. {missing[:5]}"
    assert drawn.cull_stats["overflow"] == 0
    assert drawn.cull_stats["total"] == int(ranges[:, 1].sum())


def test_fine_cluster_grid_spans_many_scan_blocks(gpu) -> None:
    """4-pixel clusters x 32 slices: 8960 cells, nine blocks of the prefix sum."""
    scene, view = culling_scene("perspective")
    renderer = Renderer(
        size=(80, 56),
        technique="clustered",
        env=None,
        clusters=ClusterOptions(tile_size=4, slices=32),
    )
    drawn = renderer.draw(scene, camera=view, aovs=True)
    aovs = read_aovs(gpu.device, drawn.compiled)
    grid = read_buffer(gpu.device, drawn.texture("light_grid"), LIGHT_GRID.dtype, 1)[0]
    assert int(grid["dims"][3]) == 20 * 14 * 32
    ranges = read_buffer(gpu.device, drawn.texture("cell_ranges"), np.uint32).reshape(-1, 2)
    ranges = ranges[: int(grid["dims"][3])]
    listed = read_buffer(gpu.device, drawn.texture("cell_lights"), np.uint32)
    # Offsets are the exclusive prefix sum of the counts, across block boundaries.
    np.testing.assert_array_equal(ranges[1:, 0], np.cumsum(ranges[:, 1])[:-1])
    assert drawn.cull_stats["total"] == int(ranges[:, 1].sum()) > 1000
    lights = renderer.gpu_scene(scene).lights_array
    reaching = lights_reaching(lights, aovs["position"], aovs["normal"], 1)
    reaching &= aovs["coverage"].ravel()[:, None]
    cell, other = pixel_cells(grid, np.where(aovs["coverage"], aovs["depth"], 1.0))
    assert not missing_lights(reaching, cell, other, ranges, listed, 1)


def test_tile_lists_match_between_tiled_and_forward_plus(gpu) -> None:
    """Both build tiles from the same depth, so their lists hold the same lights."""
    scene, view = culling_scene("perspective")
    sets = []
    for technique in ("tiled", "forward-plus"):
        drawn = Renderer(size=(80, 56), technique=technique, env=None).draw(scene, camera=view)
        ranges = read_buffer(gpu.device, drawn.texture("cell_ranges"), np.uint32).reshape(-1, 2)
        listed = read_buffer(gpu.device, drawn.texture("cell_lights"), np.uint32)
        sets.append([set(listed[o : o + c].tolist()) for o, c in ranges[:35]])
    assert sets[0] == sets[1]


def test_light_count_heat_map(gpu, lights_scene) -> None:
    """The heat map shows each pixel's list length, and is at least the number of lights that
    reach the pixel."""
    renderer = Renderer(size=SIZE, technique="clustered", env=None)
    frame = renderer.render(lights_scene, debug=True, aovs=True)
    counts = frame.debug["light_count"][..., 0]
    covered = frame.aovs["coverage"]
    lights = renderer.gpu_scene(lights_scene).lights_array
    reaching = lights_reaching(lights, frame.aovs["position"], frame.aovs["normal"], 1)
    need = reaching.sum(axis=1).reshape(covered.shape)
    assert np.all(counts[~covered] == 0)
    assert np.all(counts[covered] >= need[covered])
    assert counts.max() > 0


def test_gbuffer_round_trip(gpu, lights_scene) -> None:
    """Position reconstructed from depth matches the rasterised position; the octahedral normal
    and the 8-bit sRGB base colour decode within their quantisation."""
    renderer = Renderer(size=SIZE, technique="deferred", env=None)
    frame = renderer.render(lights_scene, debug=True, aovs=True)
    covered = frame.aovs["coverage"]
    pos = frame.debug["gbuffer.position_depth"]
    distance = np.linalg.norm(frame.aovs["position"] - frame.camera.position, axis=-1)
    err = np.linalg.norm(pos[..., :3] - frame.aovs["position"], axis=-1)
    assert np.all(err[covered] <= 1e-5 * distance[covered] + 1e-5)
    np.testing.assert_allclose(pos[..., 3][covered], frame.aovs["depth"][covered], rtol=1e-5)
    n = frame.debug["gbuffer.normal_roughness"][..., :3].astype(np.float64)
    m = frame.aovs["normal"].astype(np.float64)
    sin = np.linalg.norm(np.cross(n, m), axis=-1) / (
        np.linalg.norm(n, axis=-1) * np.linalg.norm(m, axis=-1) + 1e-30
    )
    # 16-bit octahedral cells are about 3e-5 rad across; allow a little float32 noise on top.
    assert np.degrees(np.arcsin(np.clip(sin[covered], 0, 1))).max() < 0.01
    rough = frame.debug["gbuffer.normal_roughness"][..., 3]
    # 15 bits (the sixteenth is the receives-shadows flag): half a step of 1 / 32767.
    assert np.abs(rough - frame.aovs["roughness"])[covered].max() <= 0.5 / 32767 + 1e-6

    def srgb(c: np.ndarray) -> np.ndarray:
        return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1 / 2.4) - 0.055)

    albedo = frame.debug["gbuffer.albedo_metallic"][..., :3]
    step = np.abs(srgb(albedo) - srgb(np.clip(frame.aovs["base_color"], 0, 1)))
    assert step[covered].max() <= 0.5 / 255 + 1e-5


def test_light_lists_grow_when_too_short(gpu, lights_scene, references) -> None:
    renderer = Renderer(
        env=None, size=SIZE, hdr_format="rgba32float", technique="clustered", light_list_capacity=16
    )
    frame = renderer.render(lights_scene, hdr=True)
    assert frame.cull_stats["overflow"] == 0
    assert frame.cull_stats["total"] > 16
    assert renderer.light_list_capacity >= frame.cull_stats["total"]
    assert frame.hdr is not None
    assert psnr(frame.hdr, references["lights"]) >= MIN_PSNR_DB


def test_changing_lights_keeps_pipelines(gpu) -> None:
    """Adding, removing and moving lights changes buffer data only."""
    renderer = Renderer(size=SIZE, technique="tiled", env=None)
    few = load_builtin("lights", lights=8)
    renderer.render(few)
    graph = renderer.graph()
    pipelines = {name: _pipelines(p) for name, p in graph.passes.items()}
    many = load_builtin("lights", lights=300)
    frame = renderer.render(many)
    assert frame.cull_stats["total"] > 0
    many.animate(1.5)
    renderer.render(many)
    assert renderer.graph() is graph
    assert {name: _pipelines(p) for name, p in graph.passes.items()} == pipelines
    # The comparison saw the G-buffer's mesh pipelines, not only compute kernels.
    assert len(pipelines["gbuffer"]) >= 1


def _pipelines(pass_: object) -> tuple[int, ...]:
    """Every pipeline a pass holds: its own, its compute kernels', and the per-material-state
    pipelines of its mesh draws."""
    found = []
    for value in vars(pass_).values():
        candidates = [value, getattr(value, "pipeline", None)]
        if isinstance(value, MeshPipelines):
            candidates += value.built()
        for inner in candidates:
            if inner is not None and type(inner).__name__ in (
                "GPUComputePipeline",
                "GPURenderPipeline",
            ):
                found.append(id(inner))
    return tuple(found)


# --- light-list tightness ------------------------------------------------------------------
class TouchEveryCell(LightCullPass):
    """A mutant: light_touches_cell() always true (every cell of a light's screen block)."""

    def __init__(self, options: Any = None) -> None:
        super().__init__(options)
        text = (SHADER_DIR / "light_lists.wgsl").read_text()
        head = "fn light_touches_cell(b: LightBounds, cell: vec3u) -> bool {"
        assert head in text
        self.LIST_SOURCE = ("light_lists_mutant.wgsl", text.replace(head, head + " return true;"))


def listed_per_reaching(gpu, technique: str, mutant: bool) -> float:
    """Sum over covered pixels of the lights listed for the pixel's cell, over the sum of the
    lights whose range and cone contain the pixel's point (float64 reference)."""
    scene, view = culling_scene("perspective")
    clusters = ClusterOptions(tile_size=8, slices=32)
    renderer = Renderer(size=(80, 56), technique=technique, env=None, clusters=clusters)
    if mutant:
        graph = renderer.graph(aovs=True)
        graph.replace("light_cull", TouchEveryCell(graph.passes["light_cull"].options))
    drawn = renderer.draw(scene, camera=view, aovs=True)
    aovs = read_aovs(gpu.device, drawn.compiled)
    grid = read_buffer(gpu.device, drawn.texture("light_grid"), LIGHT_GRID.dtype, 1)[0]
    ranges = read_buffer(gpu.device, drawn.texture("cell_ranges"), np.uint32).reshape(-1, 2)
    lights = renderer.gpu_scene(scene).lights_array
    covered = aovs["coverage"].ravel()
    reaching = lights_reaching(lights, aovs["position"], aovs["normal"], 1, facing=False)
    reaching = reaching[covered]
    cell, _ = pixel_cells(grid, np.where(aovs["coverage"], aovs["depth"], 1.0))
    listed = ranges[cell[covered], 1].astype(np.float64)
    return float(listed.sum() / reaching.sum())


# Lists hold lights that reach no pixel of the cell (a cell's bounds are a box around all the
# depths it spans: a 16-pixel tile of this scene spans the near box and the far wall, an 8-pixel
# cluster far less), but at most this many times the lights that do. Measured on lavapipe:
# tiled 6.5, clustered 2.4; with a light test that passes every cell of the light's screen
# block, 15.9 and 6.1.
MAX_LISTED_PER_REACHING = {"tiled": 9.0, "clustered": 4.0}


@pytest.mark.parametrize("technique", ["tiled", "clustered"])
def test_light_lists_are_tight(gpu, technique) -> None:
    k = MAX_LISTED_PER_REACHING[technique]
    assert listed_per_reaching(gpu, technique, mutant=False) <= k
    # The bound is tight enough to notice a test that passes every light of the block.
    assert listed_per_reaching(gpu, technique, mutant=True) > k


# --- textures the G-buffer must carry ---------------------------------------------------------
def textured_room() -> Scene:
    """Occlusion and emissive textures (and a base-colour texture) on the Cornell room's walls:
    deferred techniques must carry occlusion (which scales image-based light) and emission
    through the G-buffer."""
    scene = load_builtin("cornell")
    rng = np.random.default_rng(2)
    for _ in range(3):
        pixels = (rng.random((16, 16, 4)) * 255).astype(np.uint8)
        pixels[..., 3] = 255
        scene.images.append(Image(pixels))
        scene.textures.append(Texture(len(scene.images) - 1))
    first = len(scene.textures) - 3
    for m in scene.materials:
        m.base_color_texture = TextureRef(first)
        m.occlusion_texture = TextureRef(first + 1, scale=1.0)
        m.emissive_texture = TextureRef(first + 2)
        m.emissive_factor = (0.3, 0.2, 0.1)
    scene.version += 1
    return scene


@pytest.mark.parametrize("technique", [t for t in RASTER_TECHNIQUES if t != "forward"])
def test_textured_occlusion_and_emission_match_forward(gpu, technique) -> None:
    scene = textured_room()
    images = {}
    for t in ("forward", technique):
        images[t] = (
            Renderer(size=SIZE, hdr_format="rgba32float", technique=t, env="sky")
            .render(scene, hdr=True)
            .hdr
        )
    reference = images["forward"]
    # The textures show: without occlusion and emission the image is different.
    plain = (
        Renderer(size=SIZE, hdr_format="rgba32float", env="sky")
        .render(load_builtin("cornell"), hdr=True)
        .hdr
    )
    assert psnr(plain, reference) < 30.0
    assert psnr(images[technique], reference) >= MIN_PSNR_DB
