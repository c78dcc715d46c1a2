"""shaders/brdf.wgsl against the float64 twins of tests/reference/brdf.py, term by term and model by
model, on edge grids, plus the properties the models must have (NDF normalisation, white
furnace of gltf-ms, the recorded energy loss of seed and gltf).

Tolerance. Every input is rounded to float32 first and the twin is evaluated at exactly those
values, so the difference is the shader's own float32 evaluation error. Each term is a few
operations of relative error 2^-24 ~ 6e-8 plus GPU sqrt / pow (Vulkan allows a few ulp), i.e.
a few 1e-7 when the formula has no cancellation; rtol = 2e-5 leaves a margin of ~100x for that and
fails on a catastrophic cancellation (which costs 1e-3 or more at the grid's edges, e.g. GGX at
NoH -> 1 and minimum roughness, see docs/shading.md). Composite models sum lobes of different
sign-free terms, so they get the same bound.
"""

from __future__ import annotations

import itertools
import math
import re
from pathlib import Path

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.gpu.shaders import SHADER_DIR
from froxel.render.passes.options import BRDF_MODELS, DIFFUSE_MODELS
from froxel.render.scene_gpu import GpuScene
from froxel.scene.types import Scene
from tests.harness import SHADING_LIBRARY, map_rows
from tests.reference import brdf as ref

RTOL = 2e-5
ATOL = 1e-30  # results span 1e-9..1e5: compare relatively everywhere

DOC = Path(__file__).resolve().parents[1] / "docs" / "shading.md"

TERMS: tuple[str, str] = (
    "test_brdf_terms.wgsl",
    """\
// a: NoV, NoL, NoH, VoH; b: LoH, perceptual roughness, alpha, k; c.xyz: F0
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(D_GGX(x.a.z, x.b.z), G_SchlickGGX(x.a.x, x.b.w), G_Smith(x.a.x, x.a.y, x.b.y),
                V_SmithGGXCorrelated(x.a.x, x.a.y, x.b.z));
    r.b = vec4f(F_Schlick(x.a.w, x.c.xyz), Fd_Lambert());
    r.c = vec4f(Fd_Burley(x.a.x, x.a.y, x.b.x, x.b.y), 0.0, 0.0, 0.0);
    return r;
}
""",
)

MODELS: tuple[str, str] = (
    "test_brdf_models.wgsl",
    """\
// a: NoV, NoL, NoH, VoH; b: LoH, perceptual roughness, metallic, E_ss; c.xyz: base colour,
// c.w: dielectric F90; d.xyz: dielectric F0; d.w: diffuse weight
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(brdf(x.c.xyz, x.b.z, x.b.y, x.a.x, x.a.y, x.a.z, x.a.w, x.b.x, x.b.w,
                     x.d.xyz, x.c.w, x.d.w), 0.0);
    r.b = vec4f(brdf_seed(x.c.xyz, x.b.z, x.b.y, x.a.x, x.a.y, x.a.z, x.a.w, x.b.x,
                          x.d.xyz, x.c.w, x.d.w), 0.0);
    r.c = vec4f(brdf_gltf(x.c.xyz, x.b.z, x.b.y, x.a.x, x.a.y, x.a.z, x.a.w, x.b.x, x.b.w,
                          x.d.xyz, x.c.w, x.d.w), 0.0);
    r.d = vec4f(energy_compensation(x.c.xyz, x.b.w), diffuse(x.a.x, x.a.y, x.b.x, x.b.y));
    return r;
}
""",
)

ROUGHNESS = (ref.MIN_PERCEPTUAL_ROUGHNESS, 0.1, 0.3, 0.5, 0.8, 1.0)
METALLIC = (0.0, 0.5, 1.0)
BASE_COLORS = ((1.0, 1.0, 1.0), (0.9, 0.5, 0.1), (0.02, 0.3, 0.9), (0.0, 0.0, 0.0))
# Cosines from grazing to normal; azimuths 0 (V = L possible), 90 and 180 degrees (mirror: H = N).
COSINES = (1e-3, 0.01, 0.1, 0.5, 0.9, 0.999, 1.0)
AZIMUTHS = (0.0, math.pi / 2, math.pi)


def f32(x: np.ndarray) -> np.ndarray:
    """Round to float32 and back: the values the GPU actually sees."""
    return np.asarray(x, np.float64).astype(np.float32).astype(np.float64)


def cosines(NoV: np.ndarray, NoL: np.ndarray, phi: np.ndarray) -> dict[str, np.ndarray]:
    """NoV, NoL, NoH, VoH of V and L at the given cosines to N = +Z and relative azimuth phi."""
    sv, sl = np.sqrt(1 - NoV**2), np.sqrt(1 - NoL**2)
    V = np.stack([sv, np.zeros_like(sv), NoV], -1)
    L = np.stack([sl * np.cos(phi), sl * np.sin(phi), NoL], -1)
    H = V + L
    H /= np.linalg.norm(H, axis=-1, keepdims=True)
    return {"NoV": NoV, "NoL": NoL, "NoH": np.minimum(H[..., 2], 1.0), "VoH": np.sum(V * H, -1)}


def geometry_grid() -> dict[str, np.ndarray]:
    NoV, NoL, phi = (
        np.array(v) for v in zip(*itertools.product(COSINES, COSINES, AZIMUTHS), strict=True)
    )
    g = cosines(NoV, NoL, phi)
    # NoH -> 1 from below in float32 steps, at a grazing and a normal view.
    noh = 1.0 - np.array([0.0, 2**-24, 2**-23, 2**-20, 1e-5, 1e-4, 1e-3])
    for key, value in (("NoV", 0.5), ("NoL", 0.5), ("VoH", 0.9)):
        g[key] = np.concatenate([g[key], np.full(noh.size, value)])
    g["NoH"] = np.concatenate([g["NoH"], noh])
    return {k: f32(v) for k, v in g.items()}


@pytest.fixture(scope="module")
def lut(shared) -> np.ndarray:
    return read_texture(shared.device, shared.dfg_lut).astype(np.float64)


def material_rows(lut: np.ndarray) -> dict[str, np.ndarray]:
    """The geometry grid crossed with every roughness, metallic and base colour."""
    g = geometry_grid()
    n = g["NoV"].size
    combos = list(itertools.product(range(n), ROUGHNESS, METALLIC, BASE_COLORS))
    idx = np.array([c[0] for c in combos])
    rows = {k: v[idx] for k, v in g.items()}
    rows["roughness"] = f32([c[1] for c in combos])
    rows["metallic"] = f32([c[2] for c in combos])
    rows["base_color"] = f32([c[3] for c in combos])
    rows["E_ss"] = f32(ref.E_ss_from_lut(lut, rows["NoV"], rows["roughness"]))
    # KHR_materials_ior's dielectric F0 (0.04 is IOR 1.5, 0 IOR 1, 1 IOR 0; a colour with
    # KHR_materials_specular) times its F90 (specularFactor) and the diffuse weight of
    # KHR_materials_transmission, cycled over the rows with co-prime periods.
    f0 = [(0.04,) * 3, (0.0,) * 3, (0.25,) * 3, (1.0,) * 3, (0.12, 0.04, 0.02)]
    rows["F90"] = f32(np.resize([1.0, 0.6], len(combos)))
    rows["F0"] = f32(np.resize(np.array(f0), (len(combos), 3)) * rows["F90"][:, None])
    rows["diffuse_weight"] = f32(np.resize([1.0, 0.5, 0.0], len(combos)))
    return rows


def test_terms_match_twins(shared) -> None:
    g = geometry_grid()
    n = g["NoV"].size
    combos = list(itertools.product(range(n), ROUGHNESS, BASE_COLORS))
    idx = np.array([c[0] for c in combos])
    NoV, NoL, NoH, VoH = (g[k][idx] for k in ("NoV", "NoL", "NoH", "VoH"))
    pr = f32([c[1] for c in combos])
    alpha = f32(pr * pr)
    k = f32((pr + 1) ** 2 / 8)
    F0 = f32([c[2] for c in combos])
    args = np.column_stack([NoV, NoL, NoH, VoH, VoH, pr, alpha, k, F0])
    out = map_rows(shared, SHADING_LIBRARY, TERMS, args).astype(np.float64)
    expected = {
        "D_GGX": (out[:, 0], ref.D_GGX(NoH, alpha)),
        "G_SchlickGGX": (out[:, 1], ref.G_SchlickGGX(NoV, k)),
        "G_Smith": (out[:, 2], ref.G_Smith(NoV, NoL, pr)),
        "V_SmithGGXCorrelated": (out[:, 3], ref.V_SmithGGXCorrelated(NoV, NoL, alpha)),
        "F_Schlick": (out[:, 4:7], ref.F_Schlick(VoH, F0)),
        "Fd_Lambert": (out[:, 7], np.full(NoV.shape, ref.Fd_Lambert())),
        "Fd_Burley": (out[:, 8], ref.Fd_Burley(NoV, NoL, VoH, pr)),
    }
    for name, (gpu, twin) in expected.items():
        np.testing.assert_allclose(gpu, twin, rtol=RTOL, atol=ATOL, err_msg=name)


def test_ggx_at_normal_incidence_and_minimum_roughness(shared) -> None:
    """The sharpest highlight froxel draws: NoH = 1 and just below it at roughness 0.045."""
    alpha = f32(ref.MIN_PERCEPTUAL_ROUGHNESS**2)
    NoH = f32(1.0 - np.array([0.0, 2**-24, 2**-22, 2**-20, 2**-18]))
    args = np.column_stack([np.zeros_like(NoH), np.zeros_like(NoH), NoH, np.zeros_like(NoH)])
    args = np.column_stack([args, np.zeros_like(NoH), np.zeros_like(NoH), np.full_like(NoH, alpha)])
    out = map_rows(shared, SHADING_LIBRARY, TERMS, args)[:, 0].astype(np.float64)
    np.testing.assert_allclose(out, ref.D_GGX(NoH, alpha), rtol=RTOL)
    # The peak value itself: 1 / (pi alpha^2).
    np.testing.assert_allclose(out[0], 1.0 / (math.pi * alpha**2), rtol=RTOL)


@pytest.mark.parametrize(
    ("model", "diffuse_model"), list(itertools.product(BRDF_MODELS, DIFFUSE_MODELS))
)
def test_models_match_twins(shared, lut, model: str, diffuse_model: str) -> None:
    r = material_rows(lut)
    args = np.column_stack(
        [
            r["NoV"],
            r["NoL"],
            r["NoH"],
            r["VoH"],
            r["VoH"],
            r["roughness"],
            r["metallic"],
            r["E_ss"],
            r["base_color"],
            r["F90"],
            r["F0"],
            r["diffuse_weight"],
        ]
    )
    constants = {"BRDF_MODEL": BRDF_MODELS[model], "DIFFUSE_MODEL": DIFFUSE_MODELS[diffuse_model]}
    out = map_rows(shared, SHADING_LIBRARY, MODELS, args, constants=constants).astype(np.float64)
    geometry = (r["NoV"], r["NoL"], r["NoH"], r["VoH"], r["VoH"])
    material = (r["base_color"], r["metallic"], r["roughness"])
    kw = {"diffuse_model": diffuse_model}
    layers = (r["F0"], r["F90"], r["diffuse_weight"])
    seed = ref.brdf_seed(*material, *geometry, *layers, **kw)
    gltf_model = "gltf-ms" if model == "gltf-ms" else "gltf"
    gltf = ref.brdf_gltf(*material, *geometry, r["E_ss"], *layers, model=gltf_model, **kw)
    selected = ref.brdf(model, *material, *geometry, r["E_ss"], *layers, **kw)
    np.testing.assert_allclose(out[:, 0:3], selected, rtol=RTOL, atol=ATOL, err_msg="brdf")
    np.testing.assert_allclose(out[:, 4:7], seed, rtol=RTOL, atol=ATOL, err_msg="brdf_seed")
    np.testing.assert_allclose(out[:, 8:11], gltf, rtol=RTOL, atol=ATOL, err_msg="brdf_gltf")
    ec = ref.energy_compensation(r["base_color"], r["E_ss"])
    if model != "gltf-ms":
        ec = np.ones_like(ec)
    np.testing.assert_allclose(out[:, 12:15], ec, rtol=RTOL, err_msg="energy_compensation")
    fd = ref.diffuse(r["NoV"], r["NoL"], r["VoH"], r["roughness"], **kw)
    np.testing.assert_allclose(out[:, 15], fd, rtol=RTOL, err_msg="diffuse")
    assert np.all(np.isfinite(out)), "NaN or Inf from the shader"


def test_gltf_dielectric_white_furnace_is_fresnel_weighted() -> None:
    """glTF's fresnel_mix: a white dielectric reflects (1 - F) of what reaches its diffuse
    lobe and F into its specular lobe, so at VoH = 1 (F = 0.04) and any geometry the BRDF is
    0.96 / pi + 0.04 D V (an analytic check of the twin itself)."""
    NoV = NoL = NoH = VoH = np.array([1.0])
    pr = np.array([0.5])
    f = ref.brdf_gltf(np.ones((1, 3)), np.zeros(1), pr, NoV, NoL, NoH, VoH, VoH, np.ones(1))
    a = 0.25
    expected = 0.96 / math.pi + 0.04 * ref.D_GGX(1.0, a) * ref.V_SmithGGXCorrelated(1.0, 1.0, a)
    np.testing.assert_allclose(f, expected, rtol=1e-12)
    # V_SmithGGXCorrelated at normal incidence is 1/4 (G2 = 1) for every roughness.
    np.testing.assert_allclose(ref.V_SmithGGXCorrelated(1.0, 1.0, np.array(ROUGHNESS)), 0.25)


E_SS: tuple[str, str] = (
    "test_brdf_e_ss.wgsl",
    """\
// a.x: NoV, a.y: perceptual roughness
fn under_test(x: HarnessArgs) -> HarnessResult {
    var s: Surface;
    s.N = vec3f(0.0, 0.0, 1.0);
    s.V = normalize(vec3f(sqrt(max(1.0 - x.a.x * x.a.x, 0.0)), 0.0, x.a.x));
    s.perceptual_roughness = x.a.y;
    let c = shading_context(s);
    var r: HarnessResult;
    r.a = vec4f(c.NoV, c.E_ss, dfg_lookup(x.a.x, x.a.y).xy);
    return r;
}
""",
)


def test_e_ss_lookup_matches_bilinear_twin(shared, lut) -> None:
    """shading_context's E_ss is the LUT's A + B, filtered bilinearly at (NoV, roughness) with
    texel centres at (i + 0.5) / size and clamped at the edges, as E_ss_from_lut assumes (the
    gltf-ms twins of every other test rely on it). 2e-4 allows GPUs that quantise filter
    weights to 8 bits; lavapipe filters in float."""
    NoV = f32(np.concatenate([np.linspace(0.0, 1.0, 67), [1e-4, 1e-3, 0.5 / 128, 127.5 / 128]]))
    pr = f32(np.linspace(ref.MIN_PERCEPTUAL_ROUGHNESS, 1.0, 13))
    NoV, pr = (g.ravel() for g in np.meshgrid(NoV, pr))
    out = map_rows(
        shared, SHADING_LIBRARY, E_SS, np.column_stack([NoV, pr]), scene=GpuScene(shared, Scene())
    ).astype(np.float64)
    np.testing.assert_allclose(out[:, 0], np.maximum(NoV, 1e-4), atol=1e-6)
    dfg = ref.sample_bilinear(lut, NoV, pr)
    np.testing.assert_allclose(out[:, 2:4], dfg[:, :2], atol=2e-4)
    np.testing.assert_allclose(out[:, 1], ref.E_ss_from_lut(lut, out[:, 0], pr), atol=2e-4)


# --- Properties -----------------------------------------------------------------------------


def projected_ndf_nodes(*, float32_nodes: bool) -> tuple[np.ndarray, np.ndarray]:
    """Cosines and trapezoid weights for 2 pi int_0^1 f(c) c dc, dense near c = 1 where a GGX
    lobe of small roughness lives. ``float32_nodes`` rounds the cosines to float32 (the GPU's
    inputs), which leaves nodes 2^-24 apart near c = 1."""
    s = np.concatenate([[0.0], np.geomspace(1e-12, 1.0, 40000)])
    c = np.unique(f32(1.0 - s) if float32_nodes else 1.0 - s)
    w = np.zeros_like(c)
    dc = np.diff(c)
    w[:-1] += dc / 2
    w[1:] += dc / 2
    return c, 2 * math.pi * w * c


@pytest.mark.parametrize("perceptual_roughness", ROUGHNESS)
def test_ggx_projected_area_is_one(shared, perceptual_roughness: float) -> None:
    """int D(h) (n.h) dw_h = 1 (Walter 2007, sec. 3): the microfacets' projected area is the
    macro-surface's. The twin on a fine float64 grid; the GPU's D_GGX on float32 cosines, whose
    quadrature must equal the twin's on the same nodes, and 1 up to that grid's discretisation
    (nodes 6e-8 apart against a lobe 2e-6 wide at roughness 0.045: 1.4e-4)."""
    alpha = f32(perceptual_roughness**2)
    c, w = projected_ndf_nodes(float32_nodes=False)
    assert abs(float(np.sum(ref.D_GGX(c, alpha) * w)) - 1.0) < 1e-5
    c, w = projected_ndf_nodes(float32_nodes=True)
    args = np.zeros((c.size, 7), np.float32)
    args[:, 2], args[:, 6] = c, alpha
    gpu = map_rows(shared, SHADING_LIBRARY, TERMS, args)[:, 0].astype(np.float64)
    twin_f32_nodes = float(np.sum(ref.D_GGX(c, alpha) * w))
    assert abs(float(np.sum(gpu * w)) - twin_f32_nodes) < 2e-5
    assert abs(float(np.sum(gpu * w)) - 1.0) < 3e-4


FURNACE_NOV = (0.05, 0.2, 0.5, 0.8, 1.0)
FURNACE_ROUGHNESS = (ref.MIN_PERCEPTUAL_ROUGHNESS, 0.25, 0.5, 0.75, 1.0)


def directional_albedo(
    shared, lut: np.ndarray, model: str, NoV: float, pr: float, *, on_gpu: bool
) -> float:
    """int f(V, L) NoL dL of a white metal (F0 = 1), by GGX-importance quadrature, the BRDF
    evaluated by the shader (``on_gpu``) or the twin at the same float32 inputs."""
    a = pr * pr
    L, H, _ = ref.ggx_quadrature(NoV, a)
    V = np.array([math.sqrt(1 - NoV * NoV), 0.0, NoV])
    NoL, NoH, VoH = f32(np.clip(L[:, 2], 0, 1)), f32(H[:, 2]), f32(np.clip(H @ V, 0, 1))
    ok = (L[:, 2] > 0) & (VoH > 0)
    NoV32, pr32 = f32(NoV), f32(pr)
    E_ss = f32(ref.E_ss_from_lut(lut, np.array(NoV32), np.array(pr32)))
    # pdf(L) = D(H) NoH / (4 VoH), with D at the float32 NoH the BRDF sees, so that D cancels
    # exactly in f NoL / pdf (a 1-ulp NoH change moves D by % at roughness 0.045).
    pdf = ref.D_GGX(NoH, f32(a)) * NoH / (4 * np.maximum(VoH, 1e-30))
    weight = np.where(ok, 1.0 / (NoL.size * np.where(ok, pdf, 1.0)), 0.0)
    n = NoL.size
    if on_gpu:
        args = np.zeros((n, 16), np.float32)
        args[:, 0], args[:, 1], args[:, 2], args[:, 3], args[:, 4] = NoV32, NoL, NoH, VoH, VoH
        args[:, 5], args[:, 6], args[:, 7], args[:, 8:11] = pr32, 1.0, E_ss, 1.0
        # the core's IOR 1.5 (F0 0.04, F90 1), no transmission
        args[:, 11], args[:, 12:15], args[:, 15] = 1.0, 0.04, 1.0
        constants = {"BRDF_MODEL": BRDF_MODELS[model], "DIFFUSE_MODEL": 0}
        f = map_rows(shared, SHADING_LIBRARY, MODELS, args, constants=constants)[:, 0]
        f = f.astype(np.float64)
    else:
        f = ref.brdf(
            model,
            np.ones((n, 3)),
            np.ones(n),
            np.full(n, pr32),
            np.full(n, NoV32),
            np.maximum(NoL, 1e-30),
            NoH,
            VoH,
            VoH,
            np.full(n, E_ss),
        )[:, 0]
    return float(np.sum(np.where(ok, f, 0.0) * NoL * weight))


@pytest.mark.parametrize("pr", FURNACE_ROUGHNESS)
def test_gltf_ms_white_furnace(shared, lut, pr: float) -> None:
    """Turquin 2019's point: with E_ss from the split-sum LUT, a white metal reflects all the
    light at every roughness and view angle. 2.5 % covers the LUT's own error (1024 samples,
    128^2 texels, float16; 1.6 % seen here), which another engineer's test bounds."""
    for NoV in FURNACE_NOV:
        gpu = directional_albedo(shared, lut, "gltf-ms", NoV, pr, on_gpu=True)
        twin = directional_albedo(shared, lut, "gltf-ms", NoV, pr, on_gpu=False)
        assert abs(gpu - twin) < 1e-4 * twin
        assert abs(gpu - 1.0) < 0.025, f"gltf-ms albedo {gpu:.4f} at NoV {NoV}, roughness {pr}"


# The directional albedo of a white metal without compensation (twin, 256x128 quadrature), as
# (roughness, NoV) -> albedo. These are the documented losses (docs/shading.md); the test holds
# the GPU to them within 0.01 so that a change in either model's energy shows up here.
RECORDED_ALBEDO = {
    "gltf": {
        (0.045, 0.05): 0.9986,
        (0.045, 0.5): 1.0,
        (0.25, 0.05): 0.885,
        (0.5, 0.5): 0.8574,
        (0.75, 0.5): 0.6632,
        (1.0, 0.05): 0.8513,
        (1.0, 0.2): 0.6416,
        (1.0, 0.5): 0.4507,
        (1.0, 1.0): 0.3069,
    },
    "seed": {
        (0.045, 0.05): 0.0778,
        (0.045, 0.5): 0.7742,
        (0.045, 1.0): 1.0,
        (0.5, 0.5): 0.5853,
        (1.0, 0.05): 0.5849,
        (1.0, 0.5): 0.4091,
        (1.0, 1.0): 0.3069,
    },
}


@pytest.mark.parametrize("model", ["gltf", "seed"])
def test_single_scattering_energy_loss_is_recorded(shared, lut, model: str) -> None:
    """seed and gltf lose the energy of multiple scattering: up to ~70 % for a white metal at
    roughness 1. seed also loses most of a grazing view at low roughness: Karis' analytic
    k = (r + 1)^2 / 8 never falls below 1/8, so its G1 darkens grazing angles of smooth surfaces."""
    for (pr, NoV), expected in RECORDED_ALBEDO[model].items():
        gpu = directional_albedo(shared, lut, model, NoV, pr, on_gpu=True)
        assert abs(gpu - expected) < 0.01, f"{model} albedo {gpu:.4f} at NoV {NoV}, rough {pr}"
        assert gpu <= 1.0 + 1e-3, "single scattering must not create energy"


# --- docs/shading.md --------------------------------------------------------------------------

_DOC_FUNCTION = re.compile(r"`([A-Za-z_][A-Za-z0-9_]*)\(\)`")


def doc_functions(section: str) -> set[str]:
    """Functions named in a column of docs/shading.md tables: `name()` in the 'WGSL' or 'twin'
    column (tables: | label | equation | WGSL | twin | source |)."""
    names: set[str] = set()
    for line in DOC.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 5 or not line.startswith("|"):
            continue
        column = cells[2] if section == "wgsl" else cells[3]
        names |= set(_DOC_FUNCTION.findall(column))
    return names


def test_doc_names_only_existing_functions() -> None:
    """docs/shading.md references code by name (never pastes it): every shader function and
    twin it names must exist, so the document cannot drift from the code."""
    wgsl = "\n".join(p.read_text() for p in SHADER_DIR.glob("*.wgsl"))
    defined = set(re.findall(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)\s*\(", wgsl))
    shader_names = doc_functions("wgsl")
    assert len(shader_names) >= 20, "docs/shading.md lost its tables"
    missing = sorted(shader_names - defined)
    assert not missing, f"docs/shading.md names shader functions that do not exist: {missing}"

    import tests.reference as reference

    twins: set[str] = set()
    for path in Path(reference.__file__).parent.glob("*.py"):
        twins |= set(re.findall(r"^def\s+([A-Za-z_][A-Za-z0-9_]*)\(", path.read_text(), re.M))
    twin_names = doc_functions("twin")
    missing = sorted(twin_names - twins)
    assert not missing, f"docs/shading.md names twins that do not exist: {missing}"


def test_doc_python_references_resolve() -> None:
    """Dotted froxel.* names in docs/shading.md import and exist."""
    import importlib

    names = set(re.findall(r"\bfroxel(?:\.[A-Za-z_]\w*)+", DOC.read_text()))
    assert names, "docs/shading.md names no froxel functions"
    for dotted in sorted(names):
        module_name, _, attr = dotted.rpartition(".")
        module = importlib.import_module(module_name)
        assert hasattr(module, attr), dotted
