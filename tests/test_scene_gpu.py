"""The GPU-resident scene from compute (render/scene_gpu, shaders/surface.wgsl,
scene_geometry.wgsl): a compute pass of the test's own reads the vertex and index stores, the
instance table and the material table and textures, ray-casts every pixel by brute force and
evaluates the material with surface_at() and ray-differential UV gradients; it reproduces what
the raster pass writes (base colour and shading normal) on textured glTF scenes. Also: texture
sampling takes the right mip level on every pixel (no implicit derivatives after storage
loads), and every texture reaches the texture arrays."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.render.compute import GEOMETRY_LIBRARY, ComputeKernel
from froxel.render.frame import FrameContext
from froxel.render.graph import Pass, RenderGraph, Resources, Slot, SlotKind
from froxel.render.passes.surface_aov import SurfaceAovPass
from froxel.render.renderer import Renderer
from froxel.render.scene_gpu import GpuScene
from froxel.render.scene_gpu.textures import LAYER_RANGE
from froxel.scene.camera import look_at
from froxel.scene.gltf import load_gltf
from froxel.scene.types import Camera, CameraView
from tests.gltf_builder import GltfBuilder
from tests.harness import run_graph

ASSETS = Path(__file__).resolve().parents[2] / "shared" / "assets" / "models"
F32 = "rgba32float"

RAY_CAST_WGSL = (
    "test_ray_cast_surface.wgsl",
    """\
// Brute force: every triangle of every instance against the pixel's ray (Moller & Trumbore
// 1997), the closest one that raster would draw (front faces, or either side when double
// sided), then surface_at() at the hit.
const NO_HIT: u32 = 0xffffffffu;

@compute @workgroup_size(8, 8)
fn cs_ray_cast_surface(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(base_color);
    if (any(id.xy >= size)) {
        return;
    }
    let pixel = vec2f(id.xy) + 0.5;
    let ray = pixel_ray(pixel);
    var best = 3.0e38;
    var hit = NO_HIT;
    var hit_triangle = 0u;
    var hit_bary = vec3f(0.0);
    for (var i = 0u; i < frame.instance_count; i++) {
        let double_sided = (instances[i].flags & INSTANCE_DOUBLE_SIDED) != 0u;
        for (var k = 0u; k < instances[i].index_count / 3u; k++) {
            let t = instance_triangle(i, k);
            let e1 = t.p1 - t.p0;
            let e2 = t.p2 - t.p0;
            let p = cross(ray.direction, e2);
            let det = dot(e1, p);
            if (abs(det) < 1e-12) {
                continue;
            }
            let s = ray.origin - t.p0;
            let u = dot(s, p) / det;
            let q = cross(s, e1);
            let v = dot(ray.direction, q) / det;
            let d = dot(e2, q) / det;
            if (u < 0.0 || v < 0.0 || u + v > 1.0 || d <= 0.0 || d >= best) {
                continue;
            }
            if (!double_sided && !faces_viewer(i, t, ray.direction)) {
                continue;
            }
            best = d;
            hit = i;
            hit_triangle = k;
            hit_bary = vec3f(1.0 - u - v, u, v);
        }
    }
    if (hit == NO_HIT) {
        textureStore(base_color, id.xy, vec4f(0.0));
        textureStore(normal, id.xy, vec4f(0.0));
        return;
    }
    let t = instance_triangle(hit, hit_triangle);
    let a = triangle_attributes(hit, t, hit_bary, faces_viewer(hit, t, ray.direction));
    let s = surface_at(instances[hit].material, a, pixel_uv_gradients(t, pixel));
    textureStore(base_color, id.xy, vec4f(s.base_color, s.alpha));
    textureStore(normal, id.xy, vec4f(s.N, 1.0));
}
""",
)


class RayCastSurfacePass(Pass):
    """The test's compute pass: material evaluation from the GPU scene alone."""

    outputs = (
        Slot("base_color", SlotKind.STORAGE, "linear base colour, alpha", format=F32),
        Slot("normal", SlotKind.STORAGE, "world shading normal, w = coverage", format=F32),
    )

    def setup(self, shared: Any) -> None:
        self.kernel = ComputeKernel(
            shared, self, "ray-cast surface", [*GEOMETRY_LIBRARY, RAY_CAST_WGSL],
            "cs_ray_cast_surface",
        )  # fmt: skip

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        self.kernel.run_per_pixel(ctx, res)


def raster_and_compute(
    shared, scene, camera: CameraView, size: tuple[int, int]
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    g = RenderGraph()
    g.add("surface_aov", SurfaceAovPass())
    g.add("ray_cast", RayCastSurfacePass())
    for name in ("base_color", "normal"):
        g.output(f"raster.{name}", f"surface_aov.{name}")
        g.output(f"compute.{name}", f"ray_cast.{name}")
    compiled = run_graph(shared, g, GpuScene(shared, scene), camera, size)

    def read(prefix: str) -> dict[str, np.ndarray]:
        return {
            n: read_texture(shared.device, compiled.output(f"{prefix}.{n}"))
            for n in ("base_color", "normal")
        }

    return read("raster"), read("compute")


def assert_same_surface(raster, compute, *, max_bad: float) -> None:
    """Where both see a surface: base colour within 1e-3 and normals within 0.1 degree on all
    but ``max_bad`` of the pixels (on a shared edge a ray and the rasteriser's coverage rule may
    pick different triangles). Both derive UV gradients from the pixel's 2x2 quad, so the same
    texels are filtered with the same weights."""
    both = (raster["normal"][..., 3] > 0.5) & (compute["normal"][..., 3] > 0.5)
    either = (raster["normal"][..., 3] > 0.5) | (compute["normal"][..., 3] > 0.5)
    assert both.sum() > 0.2 * both.size
    assert (either & ~both).mean() < 0.01  # coverage agrees
    color_err = np.abs(raster["base_color"] - compute["base_color"])[both].max(axis=-1)
    cos = np.sum(raster["normal"][..., :3] * compute["normal"][..., :3], axis=-1)[both]
    bad = (color_err > 1e-3) | (cos < np.cos(np.radians(0.1)))
    assert bad.mean() <= max_bad, f"{bad.mean():.4f} of the pixels differ"


def textured_scene(tmp_path: Path) -> Any:
    """A curved, tessellated sheet with a detailed base-colour texture through a
    KHR_texture_transform, a normal map, an occlusion map on TEXCOORD_1 and vertex colours;
    drawn twice: as is, and mirrored (negative scale), double-sided so the back shows too."""
    rng = np.random.default_rng(5)
    n = 12
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    pos = np.stack([u * 2 - 1, v * 2 - 1, 0.3 * np.sin(3 * u) * np.cos(2 * v)], -1)
    du = np.stack([np.full_like(u, 2.0), 0 * u, 0.9 * np.cos(3 * u) * np.cos(2 * v)], -1)
    dv = np.stack([0 * u, np.full_like(u, 2.0), -0.6 * np.sin(3 * u) * np.sin(2 * v)], -1)
    normals = np.cross(du, dv)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    tangents = du / np.linalg.norm(du, axis=-1, keepdims=True)
    tangents = np.concatenate([tangents, np.ones((*u.shape, 1))], -1)
    uv0 = np.stack([u, 1 - v], -1) * 2.0
    uv1 = np.stack([v, u], -1)
    colors = np.concatenate([0.6 + 0.4 * rng.random((*u.shape, 3)), np.ones((*u.shape, 1))], -1)
    quads = [(j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i)
             for j in range(n - 1) for i in range(n - 1)]  # fmt: skip
    indices = np.array([(a, b, c, a, c, d) for a, b, c, d in quads], np.uint32).ravel()
    b = GltfBuilder()
    base = (rng.random((64, 64, 4)) * 255).astype(np.uint8)
    base[..., 3] = 255
    normal_map = np.zeros((32, 32, 4), np.uint8)
    normal_map[..., :3] = (128 + 100 * (rng.random((32, 32, 3)) - 0.5)).astype(np.uint8)
    normal_map[..., 2] = 230
    normal_map[..., 3] = 255
    occlusion = (rng.random((16, 16, 4)) * 255).astype(np.uint8)
    b.use_extension("KHR_texture_transform")
    material = b.material(
        pbrMetallicRoughness={
            "baseColorTexture": {
                "index": b.texture(base),
                "extensions": {
                    "KHR_texture_transform": {
                        "offset": [0.1, 0.2],
                        "rotation": 0.4,
                        "scale": [1.5, 0.8],
                    }
                },
            },
            "metallicFactor": 0.2,
        },
        normalTexture={"index": b.texture(normal_map), "scale": 0.8},
        occlusionTexture={"index": b.texture(occlusion), "texCoord": 1},
        doubleSided=True,
    )
    prim = b.primitive(
        pos.reshape(-1, 3),
        normals=normals.reshape(-1, 3),
        tangents=tangents.reshape(-1, 4),
        texcoords=(uv0.reshape(-1, 2), uv1.reshape(-1, 2)),
        colors=colors.reshape(-1, 4),
        indices=indices,
        material=material,
    )
    mesh = b.mesh(prim)
    nodes = [
        b.node(mesh=mesh, translation=[-1.1, 0, 0], rotation=[0.2, 0.3, 0.0, 0.93]),
        b.node(mesh=mesh, translation=[1.1, 0, 0], scale=[-1, 1, 1]),
    ]
    b.scene(nodes, default=True)
    return load_gltf(b.write_glb(tmp_path / "sheet.glb"))


def test_compute_reproduces_raster_materials_on_a_generated_scene(shared, tmp_path) -> None:
    scene = textured_scene(tmp_path)
    camera = CameraView(Camera(yfov=0.9, znear=0.1), look_at([0.4, -1.2, 3.2], [0, 0, 0]))
    raster, compute = raster_and_compute(shared, scene, camera, (96, 64))
    assert_same_surface(raster, compute, max_bad=0.01)


@pytest.mark.skipif(not (ASSETS / "DamagedHelmet").is_dir(), reason="../shared/assets absent")
def test_compute_reproduces_raster_materials_on_damaged_helmet(shared) -> None:
    """All five textures of a real model (46k triangles, brute force at 40x40)."""
    scene = load_gltf(ASSETS / "DamagedHelmet" / "glTF-Binary" / "DamagedHelmet.glb")
    camera = CameraView(Camera(yfov=0.8, znear=0.1), look_at([0.4, 0.3, 2.6], [0, 0, 0]))
    raster, compute = raster_and_compute(shared, scene, camera, (40, 40))
    assert_same_surface(raster, compute, max_bad=0.01)


def test_every_pixel_samples_the_expected_mip(gpu, tmp_path) -> None:
    """A 1-texel checker seen at exactly one texel per pixel (orthographic, texel centres on
    pixel centres) must sample mip 0 everywhere: black or white, never the grey of a coarser
    mip. The quad is cut into 32x32 cells (many triangle edges, where lavapipe's helper
    invocations return garbage for storage loads and broke implicit derivatives)."""
    size = 64
    y, x = np.mgrid[0:size, 0:size]
    checker = np.where((x + y) % 2 == 0, 255, 0).astype(np.uint8)
    pixels = np.stack([checker] * 3 + [np.full_like(checker, 255)], -1)
    n = 33
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    pos = np.stack([u * 2 - 1, 1 - v * 2, 0 * u], -1).reshape(-1, 3)
    uv = np.stack([u, v], -1).reshape(-1, 2)
    quads = [(j * n + i, (j + 1) * n + i, (j + 1) * n + i + 1, j * n + i + 1)
             for j in range(n - 1) for i in range(n - 1)]  # fmt: skip
    indices = np.array([(a, b, c, a, c, d) for a, b, c, d in quads], np.uint32).ravel()
    b = GltfBuilder()
    material = b.material(
        pbrMetallicRoughness={"baseColorTexture": {"index": b.texture(pixels)}},
    )
    mesh = b.mesh(
        b.primitive(pos, normals=np.tile([0, 0, 1], (n * n, 1)), texcoords=(uv,),
                    indices=indices, material=material)
    )  # fmt: skip
    b.scene([b.node(mesh=mesh)], default=True)
    scene = load_gltf(b.write_glb(tmp_path / "checker.glb"))
    camera = CameraView(
        Camera(type="orthographic", xmag=1.0, ymag=1.0, znear=0.1, zfar=10.0),
        look_at([0, 0, 2], [0, 0, 0]),
    )
    renderer = Renderer(size=(size, size), gpu=gpu, env=None)
    frame = renderer.render(scene, camera=camera, aovs=True)
    base = frame.aovs["base_color"][..., 0]
    expected = checker / 255.0
    wrong = np.abs(base - expected) > 0.02
    assert not wrong.any(), f"{wrong.mean():.1%} of the pixels sampled a coarser mip"


def test_material_textures_reach_their_array_layers(shared, tmp_path) -> None:
    """Each texture slot of each material names a bucket and layer holding its image."""
    scene = textured_scene(tmp_path)
    gscene = GpuScene(shared, scene)
    materials = np.frombuffer(shared.device.queue.read_buffer(gscene.material_buffer), np.uint8)
    from froxel.gpu.layouts import MATERIAL

    records = materials[: MATERIAL.size * len(gscene.materials)].view(MATERIAL.dtype)
    sheet = records[0]
    assert sheet["texture_mask"] == 0b01101  # base colour, normal, occlusion
    for slot, image_size in ((0, 64), (2, 32), (3, 16)):
        where = int(sheet["uv"][slot]["texture"])
        bucket, layer = divmod(where, LAYER_RANGE)
        array = gscene.textures.arrays[bucket]
        assert (array.width, array.height) == (image_size, image_size)
        assert layer < array.depth_or_array_layers
    # sRGB base colour and linear data textures live in different arrays.
    assert str(gscene.textures.arrays[int(sheet["uv"][0]["texture"]) // LAYER_RANGE].format) == (
        "rgba8unorm-srgb"
    )
