"""shaders/brdf_ext.wgsl against the float64 twins of tests/reference/brdf_ext.py on edge grids
(grazing angles, roughness extremes), through tests/harness.py's map_rows; plus the
properties the lobes must have: the Charlie and anisotropic GGX NDFs are normalised, the
anisotropic terms reduce to the isotropic ones, the sheen albedo stays within [0, 1], and the
layered material of reference.brdf_ext.shade_layered never reflects more than it receives
(white furnace).

Tolerances. Inputs are float32 and the twins are evaluated at those exact values, so a
difference is the shader's own float32 error: rtol 2e-5 for rational terms (a few roundings);
1e-4 where a power or exponential amplifies the input's rounding (Charlie's sin^(1/a) with
1/a up to 500, Lambda = exp(l) with |l| up to 20); iridescence sums cosines of phases of tens
of radians, so atol 2e-4 on reflectances of order 1.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tests.harness import map_rows
from tests.reference import brdf as ref_brdf
from tests.reference import brdf_ext as ref

LIBRARY = ("common.wgsl", "brdf.wgsl", "brdf_ext.wgsl")
RTOL = 2e-5


def f32(x) -> np.ndarray:
    return np.asarray(x, np.float64).astype(np.float32).astype(np.float64)


COSINES = (1e-3, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.999, 1.0)


# --- specular and IOR ---------------------------------------------------------------------------
SPECULAR = (
    "test_specular.wgsl",
    """\
// a: VoH, ior, specular, F90; b.xyz: specular colour; c.xyz: base; d.xyz: layer
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(dielectric_specular_F0(x.a.y, x.b.xyz, x.a.z), F0_from_ior(x.a.y, 1.0));
    r.b = vec4f(F_Schlick_F90(x.a.x, x.b.xyz, x.a.w), 0.0);
    r.c = vec4f(fresnel_mix_specular(x.a.x, x.a.y, x.b.xyz, x.a.z, x.c.xyz, x.d.xyz), 0.0);
    return r;
}
""",
)


def test_specular_and_ior_match_twins(shared):
    rows = list(
        itertools.product(
            COSINES,
            (1.0, 1.33, 1.5, 2.4, 0.0),
            (0.0, 0.5, 1.0),
            ((1, 1, 1), (3.0, 0.5, 0.1), (0, 0, 0)),
        )
    )
    VoH = f32([r[0] for r in rows])
    ior = f32([r[1] for r in rows])
    spec = f32([r[2] for r in rows])
    color = f32([r[3] for r in rows])
    F90 = spec
    base = f32(np.tile([0.2, 0.5, 0.9], (len(rows), 1)))
    layer = f32(np.tile([4.0, 0.1, 1.0], (len(rows), 1)))
    args = np.column_stack(
        [VoH, ior, spec, F90, color, np.zeros(len(rows)), base, np.zeros(len(rows)), layer]
    )
    out = map_rows(shared, LIBRARY, SPECULAR, args).astype(np.float64)
    np.testing.assert_allclose(
        out[:, 0:3], ref.dielectric_specular_F0(ior, color, spec), rtol=RTOL, atol=1e-12
    )
    np.testing.assert_allclose(out[:, 3], ref.F0_from_ior(ior, 1.0), rtol=RTOL)
    np.testing.assert_allclose(
        out[:, 4:7], ref.F_Schlick_F90(VoH, color, F90), rtol=RTOL, atol=1e-12
    )
    mix = ref.fresnel_mix_specular(VoH, ior, color, spec, base, layer)
    np.testing.assert_allclose(out[:, 8:11], mix, rtol=RTOL, atol=1e-7)
    # Glass of IOR 1.5 is glTF's 0.04; IOR 0 (allowed by KHR_materials_ior) gives F0 = 1.
    assert ref.F0_from_ior(1.5, 1.0) == pytest.approx(0.04)
    assert ref.F0_from_ior(0.0, 1.0) == 1.0


def test_fresnel_mix_conserves_energy():
    """With a layer and a base that each reflect at most everything, the mix does too: its
    weights (1 - w max(fr)) and w fr sum to at most 1 per channel, at any angle."""
    VoH = np.linspace(0, 1, 101)
    for ior, color, w in itertools.product((1.0, 1.5, 3.0), ((1, 1, 1), (5, 0.2, 1)), (0.3, 1.0)):
        ones = np.ones((VoH.size, 3))
        total = ref.fresnel_mix_specular(
            VoH, np.full(VoH.size, ior), np.array(color, float), np.full(VoH.size, w), ones, ones
        )
        assert np.all(total <= 1.0 + 1e-12) and np.all(total >= 0.0)


# --- sheen ----------------------------------------------------------------------------------------
SHEEN = (
    "test_sheen.wgsl",
    """\
// a: NoV, NoL, NoH, sheen roughness; b.xyz: sheen colour, b.w: E_V; c.x: E_L
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    let alpha_g = x.a.w * x.a.w;
    r.a = vec4f(D_Charlie(x.a.z, x.a.w), V_Charlie(x.a.x, x.a.y, x.a.w),
                lambda_sheen(x.a.x, alpha_g), l_sheen(x.a.x, alpha_g));
    r.b = vec4f(brdf_sheen(x.b.xyz, x.a.w, x.a.x, x.a.y, x.a.z),
                sheen_albedo_scaling(x.b.xyz, x.b.w, x.c.x));
    return r;
}
""",
)
SHEEN_ROUGHNESS = (0.045, 0.1, 0.3, 0.5, 0.8, 1.0)


def test_sheen_terms_match_twins(shared):
    rows = list(itertools.product(COSINES, COSINES, (0.0, 0.2, 0.6, 0.95, 1.0), SHEEN_ROUGHNESS))
    NoV, NoL, NoH, r = (f32([row[k] for row in rows]) for k in range(4))
    color = f32(np.tile([0.9, 0.4, 0.1], (len(rows), 1)))
    E_V, E_L = f32(np.full(len(rows), 0.3)), f32(np.full(len(rows), 0.7))
    args = np.column_stack([NoV, NoL, NoH, r, color, E_V, E_L])
    out = map_rows(shared, LIBRARY, SHEEN, args).astype(np.float64)
    np.testing.assert_allclose(out[:, 0], ref.D_Charlie(NoH, r), rtol=1e-4, atol=1e-30)
    np.testing.assert_allclose(out[:, 1], ref.V_Charlie(NoV, NoL, r), rtol=1e-4)
    np.testing.assert_allclose(out[:, 2], ref.lambda_sheen(NoV, r * r), rtol=1e-4)
    np.testing.assert_allclose(out[:, 3], ref.l_sheen(NoV, r * r), rtol=1e-4, atol=2e-6)
    np.testing.assert_allclose(
        out[:, 4:7], ref.brdf_sheen(color, r, NoV, NoL, NoH), rtol=2e-4, atol=1e-30
    )
    np.testing.assert_allclose(out[:, 7], ref.sheen_albedo_scaling(color, E_V, E_L), rtol=RTOL)
    assert np.all(np.isfinite(out[:, :8]))


@pytest.mark.parametrize("r", (0.1, 0.3, 0.6, 1.0))
def test_charlie_ndf_is_normalised(shared, r):
    """int D(h) (n.h) dw_h = 2 pi int_0^1 D(c) c dc = 1 (Estevez & Kulla 2017, eq. 2): the
    twin on a fine float64 grid, the shader's D on the same float32 nodes."""
    c = np.linspace(0.0, 1.0, 20001)
    w = np.full(c.size, c[1] - c[0])
    w[[0, -1]] /= 2
    assert abs(float(np.sum(ref.D_Charlie(c, r) * c * w)) * 2 * math.pi - 1.0) < 1e-4
    c32 = f32(c)
    args = np.zeros((c.size, 4), np.float32)
    args[:, 0] = args[:, 1] = 0.5
    args[:, 2], args[:, 3] = c32, r
    d = map_rows(shared, LIBRARY, SHEEN, args)[:, 0].astype(np.float64)
    assert abs(float(np.sum(d * c32 * w)) * 2 * math.pi - 1.0) < 3e-4


ALBEDO = (
    "test_sheen_albedo.wgsl",
    """\
// a.x: NoV, a.y: sheen roughness
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(sheen_directional_albedo(x.a.x, x.a.y, 32u), 0.0, 0.0, 0.0);
    return r;
}
""",
)


def test_sheen_directional_albedo(shared):
    """What a sheen LUT holds: the GPU quadrature matches the twin's on the same 32 x 32 grid,
    that grid is within 2 % of a 256 x 256 one, and a white sheen reflects at most all."""
    grid = list(itertools.product((0.05, 0.25, 0.5, 0.75, 1.0), SHEEN_ROUGHNESS[1:]))
    args = f32(np.array(grid))
    gpu = map_rows(shared, LIBRARY, ALBEDO, args)[:, 0].astype(np.float64)
    for (NoV, r), e in zip(args, gpu, strict=True):
        twin = ref.sheen_directional_albedo(NoV, r, 32)
        assert e == pytest.approx(twin, rel=2e-4, abs=1e-6), (NoV, r)
        fine = ref.sheen_directional_albedo(NoV, r, 256)
        assert twin == pytest.approx(fine, rel=0.02, abs=2e-3), (NoV, r)
        # Estevez & Kulla's fitted Lambda lets a white sheen reflect up to 3.3 % more than it
        # receives at grazing views of low roughness (1.033 at NoV 0.05, roughness 0.1).
        assert 0.0 <= fine <= (1.035 if (NoV < 0.1 and r < 0.11) else 1.0)


# --- clearcoat ----------------------------------------------------------------------------------
CLEARCOAT = (
    "test_clearcoat.wgsl",
    """\
// a: NoV, NoL, NoH, clearcoat roughness; b.x: clearcoat; c.xyz: base
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    let coat = brdf_clearcoat(x.a.x, x.a.y, x.a.z, x.a.w);
    r.a = vec4f(clearcoat_fresnel(x.a.x), coat, 0.0, 0.0);
    r.b = vec4f(fresnel_coat(x.a.x, x.b.x, x.c.xyz, coat), 0.0);
    return r;
}
""",
)


def test_clearcoat_matches_twins(shared):
    rows = list(
        itertools.product(
            COSINES, COSINES, (0.5, 0.9, 0.999, 1.0), (0.045, 0.3, 1.0), (0.0, 0.5, 1.0)
        )
    )
    NoV, NoL, NoH, r, cc = (f32([row[k] for row in rows]) for k in range(5))
    base = f32(np.tile([0.3, 0.6, 0.9], (len(rows), 1)))
    z = np.zeros(len(rows))
    args = np.column_stack([NoV, NoL, NoH, r, cc, z, z, z, base])
    out = map_rows(shared, LIBRARY, CLEARCOAT, args).astype(np.float64)
    coat = ref.brdf_clearcoat(NoV, NoL, NoH, r)
    np.testing.assert_allclose(out[:, 0], ref.clearcoat_fresnel(NoV), rtol=RTOL)
    np.testing.assert_allclose(out[:, 1], coat, rtol=RTOL, atol=1e-30)
    np.testing.assert_allclose(
        out[:, 4:7], ref.fresnel_coat(NoV, cc, base, coat), rtol=RTOL, atol=1e-30
    )
    # At normal incidence the coat reflects glass's 4 %, at grazing all of it.
    assert ref.clearcoat_fresnel(1.0) == pytest.approx(0.04)
    assert ref.clearcoat_fresnel(0.0) == pytest.approx(1.0)


# --- anisotropy ---------------------------------------------------------------------------------
ANISO = (
    "test_anisotropy.wgsl",
    """\
// a: NoH, ToH, BoH, at; b: ab, NoV, NoL, ToV; c: BoV, ToL, BoL, alpha;
// d: strength, rotation, texel rg
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(D_GGX_anisotropic(x.a.x, x.a.y, x.a.z, x.a.w, x.b.x),
                V_GGX_anisotropic(x.b.y, x.b.z, x.b.w, x.c.x, x.c.y, x.c.z, x.a.w, x.b.x),
                anisotropic_alphas(x.c.w, x.d.x));
    r.b = vec4f(anisotropic_direction(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), x.d.y, x.d.zw),
                0.0);
    return r;
}
""",
)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _frames(n: int, seed: int = 5) -> dict[str, np.ndarray]:
    """Random V and L in the upper hemisphere of N = +Z, T = +X, B = +Y, with grazing ones."""
    rng = np.random.default_rng(seed)
    V = _unit(rng.normal(size=(n, 3)) * [1, 1, 0.3] + [0, 0, 0.05])
    L = _unit(rng.normal(size=(n, 3)) * [1, 1, 0.3] + [0, 0, 0.05])
    V[:, 2], L[:, 2] = np.abs(V[:, 2]) + 1e-3, np.abs(L[:, 2]) + 1e-3
    V, L = _unit(V), _unit(L)
    H = _unit(V + L)
    return {"V": V, "L": L, "H": H}


def test_anisotropy_matches_twins(shared):
    g = _frames(300)
    alphas = list(itertools.product((0.045**2, 0.1, 0.5, 1.0), (0.0, 0.3, 0.8, 1.0)))
    rows = []
    for (a, s), k in itertools.product(alphas, range(0, 300, 7)):
        at, ab = ref.anisotropic_alphas(np.array(a), np.array(s))
        H, V, L = g["H"][k], g["V"][k], g["L"][k]
        rows.append(
            [H[2], H[0], H[1], at, ab, V[2], L[2], V[0], V[1], L[0], L[1], a, s, 0.7, 0.9, 0.3]
        )
    x = f32(np.array(rows))
    out = map_rows(shared, LIBRARY, ANISO, x).astype(np.float64)
    D = ref.D_GGX_anisotropic(x[:, 0], x[:, 1], x[:, 2], x[:, 3], x[:, 4])
    V = ref.V_GGX_anisotropic(
        x[:, 5], x[:, 6], x[:, 7], x[:, 8], x[:, 9], x[:, 10], x[:, 3], x[:, 4]
    )
    np.testing.assert_allclose(out[:, 0], D, rtol=1e-4)
    np.testing.assert_allclose(out[:, 1], V, rtol=1e-4)
    np.testing.assert_allclose(out[:, 2:4], ref.anisotropic_alphas(x[:, 11], x[:, 12]), rtol=RTOL)
    T, B = np.tile([1.0, 0, 0], (len(x), 1)), np.tile([0, 1.0, 0], (len(x), 1))
    np.testing.assert_allclose(
        out[:, 4:7], ref.anisotropic_direction(T, B, x[:, 13], x[:, 14:16]), atol=1e-6
    )
    # Texel (1, 0.5) is +T; a rotation of 90 degrees turns it to +B.
    np.testing.assert_allclose(
        ref.anisotropic_direction(T[:1], B[:1], np.array([math.pi / 2]), np.array([[1.0, 0.5]])),
        [[0, 1, 0]],
        atol=1e-12,
    )


BENT = (
    "test_bent_normal.wgsl",
    """\
// a.xyz: N, a.w: anisotropy; b.xyz: V, b.w: perceptual roughness; c.xyz: T; c.w: ior;
// d.x: dispersion
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(anisotropic_bent_normal(x.a.xyz, x.b.xyz, x.c.xyz, x.a.w, x.b.w),
                dispersion_ior_spread(x.c.w, x.d.x));
    return r;
}
""",
)


def test_bent_normal_and_dispersion_match_twins(shared):
    """anisotropic_bent_normal on random frames (tilted N, T perpendicular to it, grazing V),
    strengths 0..1 and roughness 0..1; dispersion_ior_spread over IORs and dispersions."""
    g = _frames(60, seed=3)
    rng = np.random.default_rng(4)
    N = _unit(np.array([0.0, 0.0, 1.0]) + 0.3 * rng.normal(size=(60, 3)))
    T = _unit(np.cross(N, rng.normal(size=(60, 3))))
    rows = []
    for k, (s, r) in itertools.product(
        range(60), itertools.product((0.0, 0.5, 1.0), (0.0, 0.4, 1.0))
    ):
        V = _unit(g["V"][k] + N[k] * 0.2)
        ior, d = (1.0, 1.33, 1.5, 2.4)[k % 4], (0.0, 0.3, 1.0, 5.0)[k % 4 - 1]
        rows.append([*N[k], s, *V, r, *T[k], ior, d])
    x = f32(np.array(rows))
    out = map_rows(shared, LIBRARY, BENT, x).astype(np.float64)
    want = ref.anisotropic_bent_normal(x[:, 0:3], x[:, 4:7], x[:, 8:11], x[:, 3:4], x[:, 7:8])
    # The twin's form assumes B = N x T of unit length: float32 N and T are unit to 1e-7.
    np.testing.assert_allclose(out[:, 0:3], want, atol=1e-5)
    # Strength 0 or roughness 1 leave N unbent.
    unbent = (x[:, 3] == 0.0) | (x[:, 7] == 1.0)
    np.testing.assert_allclose(out[unbent, 0:3], x[unbent, 0:3], atol=2e-6)
    np.testing.assert_allclose(out[:, 3], ref.dispersion_ior_spread(x[:, 11], x[:, 12]), rtol=RTOL)


def test_anisotropic_terms_reduce_to_isotropic(shared):
    """Strength 0 gives at = ab = a: D and V equal brdf.wgsl's isotropic D_GGX and V."""
    g = _frames(200, seed=9)
    for a in (0.045**2, 0.25, 1.0):
        H, V, L = g["H"], g["V"], g["L"]
        D = ref.D_GGX_anisotropic(H[:, 2], H[:, 0], H[:, 1], a, a)
        np.testing.assert_allclose(D, ref_brdf.D_GGX(H[:, 2], a), rtol=1e-10)
        Vis = ref.V_GGX_anisotropic(V[:, 2], L[:, 2], V[:, 0], V[:, 1], L[:, 0], L[:, 1], a, a)
        np.testing.assert_allclose(
            Vis, ref_brdf.V_SmithGGXCorrelated(V[:, 2], L[:, 2], a), rtol=1e-10
        )


@pytest.mark.parametrize(("at", "ab"), [(0.3, 0.3), (0.6, 0.1), (1.0, 0.2)])
def test_anisotropic_ndf_is_normalised(at, ab):
    """int D(h) (n.h) dw_h = 1 over the hemisphere (Heitz 2014, eq. 4), by quadrature in
    (theta_h, phi_h) with tan(theta_h) substituted to resolve the narrow lobe."""
    u = (np.arange(2000) + 0.5) / 2000  # theta = atan(k tan(pi/2 u)) spreads nodes near 0
    phi = 2 * math.pi * (np.arange(256) + 0.5) / 256
    theta = (u * math.pi / 2)[:, None]
    st, ct = np.sin(theta), np.cos(theta)
    H = np.stack([st * np.cos(phi), st * np.sin(phi), np.broadcast_to(ct, (u.size, phi.size))], -1)
    D = ref.D_GGX_anisotropic(H[..., 2], H[..., 0], H[..., 1], at, ab)
    integral = np.sum(D * H[..., 2] * st) * (math.pi / 2 / u.size) * (2 * math.pi / phi.size)
    assert integral == pytest.approx(1.0, abs=5e-3)


# --- iridescence --------------------------------------------------------------------------------
IRIDESCENCE = (
    "test_iridescence.wgsl",
    """\
// a: outside IOR, film IOR, cos theta1, thickness; b.xyz: base F0, b.w: OPD; c.xyz: shift
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(eval_iridescence(x.a.x, x.a.y, x.a.z, x.a.w, x.b.xyz), 0.0);
    r.b = vec4f(eval_sensitivity(x.b.w, x.c.xyz), 0.0);
    r.c = vec4f(fresnel0_to_ior(clamp(x.b.xyz, vec3f(0.0), vec3f(0.9999))), 0.0);
    r.d = vec4f(ior_to_fresnel0(vec3f(x.a.y), x.a.x), 0.0);
    return r;
}
""",
)


def test_iridescence_matches_twin(shared):
    rows = list(
        itertools.product(
            # Not 1.5 outside: a film of zero thickness there takes the outside IOR, equal to
            # the base's 1.5 (F0 0.04), where the phase of the second interface jumps by pi.
            (1.0, 1.33),
            (1.0, 1.3, 2.0),
            (0.01, 0.2, 0.5, 0.8, 1.0),
            (0.0, 0.01, 100.0, 400.0, 1200.0),
            ((0.04, 0.04, 0.04), (0.9, 0.6, 0.2)),
        )
    )
    x = np.array([[r[0], r[1], r[2], r[3], *r[4]] for r in rows])
    opd = np.linspace(0, 2000, len(rows))
    shift = np.tile([0.0, math.pi, 0.5], (len(rows), 1))
    args = f32(np.column_stack([x, opd, shift]))
    out = map_rows(shared, LIBRARY, IRIDESCENCE, args).astype(np.float64)
    twin = ref.eval_iridescence(args[:, 0], args[:, 1], args[:, 2], args[:, 3], args[:, 4:7])
    np.testing.assert_allclose(out[:, 0:3], twin, atol=2e-4)
    np.testing.assert_allclose(
        out[:, 4:7], ref.eval_sensitivity(args[:, 7], args[:, 8:11]), atol=2e-4
    )
    base = np.clip(args[:, 4:7], 0, 0.9999)
    np.testing.assert_allclose(out[:, 8:11], ref.fresnel0_to_ior(base), rtol=1e-5)
    np.testing.assert_allclose(
        out[:, 12:15],
        ref.ior_to_fresnel0(np.repeat(args[:, 1:2], 3, 1), args[:, 0]),
        rtol=1e-5,
        atol=1e-12,
    )
    assert np.all(np.isfinite(out[:, :3])) and np.all(out[:, :3] >= 0.0)
    # From water (1.33) into a film of 1.0 beyond the critical angle (cos 0.66): total internal
    # reflection.
    tir = (args[:, 0] == f32(1.33)) & (args[:, 1] == 1.0) & (args[:, 2] < 0.6) & (args[:, 3] > 0.03)
    assert tir.any()
    np.testing.assert_array_equal(out[tir, 0:3], 1.0)
    # fresnel0_to_ior inverts F0_from_ior.
    np.testing.assert_allclose(
        ref.fresnel0_to_ior(ref.F0_from_ior(np.array([1.3, 2.0]), 1.0)), [1.3, 2.0]
    )


# --- the layered material -----------------------------------------------------------------------
def hemisphere(n: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """Directions and solid-angle weights of a midpoint grid over the hemisphere of +Z, dense
    in cos theta near 1 where sharp lobes live."""
    u = (np.arange(n) + 0.5) / n
    mu = 1.0 - u**2  # d mu = 2u du
    phi = 2 * math.pi * (np.arange(n) + 0.5) / n
    MU, PHI = np.meshgrid(mu, phi, indexing="ij")
    s = np.sqrt(1 - MU**2)
    L = np.stack([s * np.cos(PHI), s * np.sin(PHI), MU], -1).reshape(-1, 3)
    w = np.repeat(2 * u / n, n) * (2 * math.pi / n)
    return L, w


WHITE_METAL = {"base_color": np.ones(3), "metallic": 1.0}


@pytest.mark.parametrize(
    "material",
    [
        ref.LayeredMaterial(**WHITE_METAL, roughness=0.5, clearcoat=1.0, clearcoat_roughness=0.3),
        ref.LayeredMaterial(
            **WHITE_METAL, roughness=0.5, sheen_color=(1, 1, 1), sheen_roughness=0.5
        ),
        ref.LayeredMaterial(np.zeros(3), 0.0, 0.4, specular=1.0, specular_color=(2.5, 2.5, 2.5)),
        ref.LayeredMaterial(**WHITE_METAL, roughness=0.4, anisotropy=0.9),
        ref.LayeredMaterial(
            **WHITE_METAL, roughness=0.4, iridescence=1.0, iridescence_thickness=500
        ),
    ],
    ids=["clearcoat", "sheen", "specular", "anisotropy", "iridescence"],
)
def test_layered_white_furnace_does_not_exceed_one(material):
    """Over a base that conserves energy (a white metal, or a black dielectric whose only lobe
    is its specular), each extension's layering reflects at most what it receives under a
    uniform white sky, at every view angle (single scattering, E_ss = 1: lobes lose energy but
    never create it). The sheen's albedo for its scaling comes from the twin's quadrature, as a
    LUT would give it. Roughness >= 0.3 keeps the lobes resolved by the 256 x 256 grid."""
    L, w = hemisphere()
    N = np.array([0.0, 0.0, 1.0])
    T = np.array([1.0, 0.0, 0.0])
    for NoV in (0.05, 0.3, 0.7, 1.0):
        V = np.array([math.sqrt(1 - NoV**2), 0.0, NoV])
        E_V = 0.0
        if material.sheen_color is not None:
            E_V = ref.sheen_directional_albedo(NoV, material.sheen_roughness, 128)
        # E_sheen_L = E_V: the scaling takes the min, so this bounds the reflection from above.
        radiance = ref.shade_layered(material, N, V, L, T, None, 1.0, E_V, E_V)
        albedo = np.sum(radiance * w[:, None], axis=0)
        assert np.all(albedo <= 1.0 + 2e-3), (NoV, albedo)
        assert np.all(albedo > 0.0)


def test_gltf_dielectric_exceeds_one_at_grazing_views_recorded():
    """glTF's fresnel_mix weights a white Lambertian base by 1 - F(VoH) light by light, not by
    the specular lobe's directional albedo, so a white dielectric reflects more than it
    receives at grazing views: recorded here (the core model and every extension over it
    inherit it; a directional-albedo scaling, as sheen uses, would remove it)."""
    L, w = hemisphere()
    m = ref.LayeredMaterial(np.ones(3), 0.0, 0.2)
    recorded = {0.05: 1.144, 0.3: 1.141, 0.7: 1.001, 1.0: 1.000}
    for NoV, expected in recorded.items():
        V = np.array([math.sqrt(1 - NoV**2), 0.0, NoV])
        albedo = np.sum(ref.shade_layered(m, np.array([0, 0, 1.0]), V, L) * w[:, None], axis=0)
        assert float(albedo.max()) == pytest.approx(expected, abs=0.01), NoV


def test_sheen_lut_texels_hold_the_albedo(shared):
    """render/passes/sheen_lut.py: texel (i, j) holds E at NoV = (i + 0.5) / 16 and sheen
    roughness (j + 0.5) / 16, clamped to 1 (float16 storage: rtol 2e-3); and the clamp
    bites: the fitted Lambda's albedo passes 1 at grazing views of smooth sheens."""
    from froxel.gpu.resources import read_texture
    from froxel.render.passes.sheen_lut import compute_sheen_lut

    lut = read_texture(shared.device, compute_sheen_lut(shared, 16, sample_grid=32))
    lut = np.asarray(lut, np.float64)
    assert lut.shape == (16, 16, 4)
    above = 0
    for j in range(0, 16, 3):
        for i in range(0, 16, 3):
            NoV, r = f32((i + 0.5) / 16), f32((j + 0.5) / 16)
            E = ref.sheen_directional_albedo(NoV, r, 32)
            above += E > 1.0
            assert lut[j, i, 0] == pytest.approx(min(E, 1.0), rel=2e-3, abs=1e-4), (i, j)
    assert above > 0
    np.testing.assert_array_equal(lut[..., 1:], 0.0)


LAYERED = (
    "test_layered.wgsl",
    """\
// a.x: material index (bits); b: V.xyz; c: L.xyz, c.w: E_ss; d: Nc.xyz, d.w: E_sheen at NoV
// Materials: 6 vec4f each, base_color metallic | roughness transmission specular - |
// f0 - | sheen_color sheen_roughness | clearcoat clearcoat_roughness anisotropy
// iridescence | iridescence_ior iridescence_thickness - -
@group(2) @binding(2) var<storage, read> materials: array<vec4f>;

fn under_test(x: HarnessArgs) -> HarnessResult {
    let k = bitcast<u32>(x.a.x) * 6u;
    var m: LayeredMaterial;
    m.base_color = materials[k].xyz;
    m.metallic = materials[k].w;
    m.roughness = materials[k + 1u].x;
    m.transmission = materials[k + 1u].y;
    m.specular = materials[k + 1u].z;
    m.f0 = materials[k + 2u].xyz;
    m.sheen_color = materials[k + 3u].xyz;
    m.sheen_roughness = materials[k + 3u].w;
    m.clearcoat = materials[k + 4u].x;
    m.clearcoat_roughness = materials[k + 4u].y;
    m.anisotropy = materials[k + 4u].z;
    m.iridescence = materials[k + 4u].w;
    m.iridescence_ior = materials[k + 5u].x;
    m.iridescence_thickness = materials[k + 5u].y;
    let N = vec3f(0.0, 0.0, 1.0);
    let T = vec3f(1.0, 0.0, 0.0);
    var r: HarnessResult;
    r.a = vec4f(shade_layered(m, N, x.b.xyz, x.c.xyz, T, x.d.xyz, x.c.w, x.d.w, 0.5), 0.0);
    return r;
}
""",
)


def _pack(m: ref.LayeredMaterial) -> np.ndarray:
    sheen = (0.0, 0.0, 0.0) if m.sheen_color is None else m.sheen_color
    return np.array(
        [
            [*m.base_color, m.metallic],
            [m.roughness, m.transmission, m.specular, 0.0],
            [*m.f0, 0.0],
            [*sheen, m.sheen_roughness],
            [m.clearcoat, m.clearcoat_roughness, m.anisotropy, m.iridescence],
            [m.iridescence_ior, m.iridescence_thickness, 0.0, 0.0],
        ],
        np.float32,
    )


LAYERED_MATERIALS = [
    ref.LayeredMaterial(np.array([0.8, 0.3, 0.1]), 0.0, 0.5),
    ref.LayeredMaterial(np.array([0.9, 0.9, 0.9]), 1.0, 0.045),
    ref.LayeredMaterial(
        np.array([0.2, 0.5, 0.8]), 0.3, 0.7, ior=2.0, specular=0.6, specular_color=(2.0, 0.5, 1.0)
    ),
    ref.LayeredMaterial(
        np.array([0.9, 0.8, 0.7]), 0.0, 0.3, transmission=0.6, clearcoat=0.5, specular=0.8
    ),
    ref.LayeredMaterial(
        np.array([0.1, 0.1, 0.6]), 0.0, 0.6, sheen_color=(0.9, 0.4, 0.7), sheen_roughness=0.4
    ),
    ref.LayeredMaterial(
        np.array([0.7, 0.1, 0.1]), 0.5, 0.4, clearcoat=0.8, clearcoat_roughness=0.1
    ),
    ref.LayeredMaterial(np.array([0.9, 0.7, 0.4]), 1.0, 0.3, anisotropy=0.8),
    ref.LayeredMaterial(
        np.array([0.5, 0.5, 0.5]),
        0.2,
        0.3,
        iridescence=0.9,
        iridescence_ior=1.6,
        iridescence_thickness=450,
    ),
    ref.LayeredMaterial(
        np.array([0.6, 0.6, 0.3]),
        0.4,
        0.35,
        specular=0.5,
        specular_color=(1.5, 1.0, 0.6),
        iridescence=0.7,
        iridescence_thickness=300,
        sheen_color=(0.3, 0.5, 0.2),
        sheen_roughness=0.6,
        clearcoat=0.4,
        clearcoat_roughness=0.2,
        anisotropy=0.5,
    ),
]


def test_shade_layered_matches_twin(shared):
    """The WGSL composition against reference.brdf_ext.shade_layered: every lobe alone over
    random V, L (grazing ones included) and a tilted clearcoat normal."""
    from tests.harness import as_f32_bits

    g = _frames(120, seed=11)
    Nc = _unit(np.array([0.2, -0.1, 1.0]))
    rows, expected = [], []
    for k, m in enumerate(LAYERED_MATERIALS):
        for V, L in zip(f32(g["V"]), f32(g["L"]), strict=True):
            E_ss, E_V = 0.8, 0.3
            rows.append([as_f32_bits(np.array([k]))[0], 0, 0, 0, *V, 0, *L, E_ss, *f32(Nc), E_V])
            twin = ref.shade_layered(
                m, np.array([0, 0, 1.0]), V, L, np.array([1.0, 0, 0]), f32(Nc), E_ss, E_V, 0.5
            )
            expected.append(twin)
    materials = np.concatenate([_pack(m) for m in LAYERED_MATERIALS])
    args = np.array(rows, np.float32)
    args[:, 0] = as_f32_bits(np.repeat(np.arange(len(LAYERED_MATERIALS)), 120))
    out = map_rows(shared, LIBRARY, LAYERED, args, inputs={2: materials}).astype(np.float64)
    # Sharp lobes (roughness 0.045) reach 1e3: relative 2e-4 there, absolute 2e-4 elsewhere.
    np.testing.assert_allclose(out[:, 0:3], np.array(expected), rtol=2e-4, atol=2e-4)


# --- transmission and volume ----------------------------------------------------------------------
TRANSMISSION = (
    "test_transmission.wgsl",
    """\
// a.xyz: N, a.w: perceptual roughness; b.xyz: V, b.w: ior; c.xyz: L, c.w: distance;
// d.xyz: thickness per axis (and attenuation colour), d.w: attenuation distance
fn under_test(x: HarnessArgs) -> HarnessResult {
    var r: HarnessResult;
    r.a = vec4f(volume_transmission_ray(x.a.xyz, x.b.xyz, x.d.xyz, x.b.w),
                transmission_lod(x.a.w, x.b.w, 1920.0));
    r.b = vec4f(btdf_transmission(x.a.xyz, x.b.xyz, x.c.xyz, x.a.w, x.b.w, vec3f(0.9, 0.5, 0.2)),
                transmission_roughness(x.a.w, x.b.w));
    r.c = vec4f(volume_transmittance(x.c.w, x.d.xyz, x.d.w), 0.0);
    return r;
}
""",
)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def test_transmission_lobes_match_twins(shared):
    """The KHR_materials_transmission / _volume lobes (Khronos Sample Renderer) against twins in
    other forms: Heckbert's refraction, Beer-Lambert by extinction coefficient, the BTDF from
    the reference GGX terms; on random geometry, grazing views and IORs 0 (straight), 1, 1.5."""
    rng = np.random.default_rng(11)
    n = 512
    N = _unit(rng.normal(size=(n, 3)))
    V = _unit(rng.normal(size=(n, 3)))
    V = np.where(np.sum(N * V, -1, keepdims=True) < 0.0, -V, V)  # the viewer's side
    V[:32] = _unit(V[:32] - 0.999 * np.sum(N[:32] * V[:32], -1, keepdims=True) * N[:32])
    L = _unit(rng.normal(size=(n, 3)))
    pr = rng.choice([0.0, ref_brdf.MIN_PERCEPTUAL_ROUGHNESS, 0.1, 0.5, 1.0], n)
    ior = rng.choice([0.0, 1.0, 1.2, 1.5, 2.4], n)
    thickness = rng.uniform(0.01, 3.0, (n, 3))
    distance = rng.uniform(0.0, 4.0, n)
    d_att = rng.choice([0.0, 0.3, 1.0, 10.0], n)
    N, V, L, pr, ior, thickness, distance, d_att = map(
        f32, (N, V, L, pr, ior, thickness, distance, d_att)
    )
    args = np.column_stack([N, pr, V, ior, L, distance, thickness, d_att])
    out = map_rows(shared, LIBRARY, TRANSMISSION, args).astype(np.float64)
    ray = ref.volume_transmission_ray(N, V, thickness, ior)
    np.testing.assert_allclose(out[:, 0:3], ray, rtol=1e-4, atol=2e-5 * np.abs(ray).max())
    lod = ref.transmission_lod(pr, ior, 1920.0)
    np.testing.assert_allclose(out[:, 3], lod, rtol=RTOL, atol=1e-6)
    btdf = ref.btdf_transmission(N, V, L, pr, ior, np.array([0.9, 0.5, 0.2]))
    np.testing.assert_allclose(out[:, 4:7], btdf, rtol=1e-4, atol=1e-6 * btdf.max())
    np.testing.assert_allclose(out[:, 7], ref.transmission_roughness(pr, ior), rtol=RTOL)
    T = ref.volume_transmittance(distance, thickness, d_att)  # thickness doubles as a colour
    np.testing.assert_allclose(out[:, 8:11], T, rtol=1e-4, atol=1e-30)
    # IOR 1 and IOR below 1 pass straight along the view ray; smooth or IOR-1 glass samples
    # mip 0 (no blur); IOR 1.5 rough glass the chain's top at roughness 1.
    straight = ior <= 1.0
    np.testing.assert_allclose(_unit(ray[straight] / thickness[straight]), -V[straight], atol=1e-12)
    assert ref.transmission_lod(0.0, 1.5, 1920.0) == 0.0
    assert ref.transmission_lod(1.0, 1.0, 1920.0) == 0.0
    assert ref.transmission_lod(1.0, 1.5, 1024.0) == pytest.approx(10.0)
    # At the Sample Renderer's width the LOD is its own, 10 r_t; elsewhere nearly the same
    # fraction of the frame: four times the width, two levels more (less the one-texel floor).
    r = 0.5
    assert ref.transmission_lod(r, 1.5, 1024.0) == pytest.approx(5.0)
    assert ref.transmission_lod(r, 1.5, 4096.0) == pytest.approx(7.0, abs=0.05)


def test_volume_transmittance_is_beer_lambert():
    """KHR_materials_volume: after exactly the attenuation distance the transmittance is the
    attenuation colour, after twice it the square, and it multiplies over consecutive spans."""
    c = np.array([0.8, 0.4, 0.1])
    for d_att in (0.5, 2.0):
        np.testing.assert_allclose(ref.volume_transmittance(d_att, c, d_att), c, rtol=1e-12)
        np.testing.assert_allclose(ref.volume_transmittance(2 * d_att, c, d_att), c**2, rtol=1e-12)
        a, b = ref.volume_transmittance(0.3, c, d_att), ref.volume_transmittance(0.9, c, d_att)
        np.testing.assert_allclose(a * b, ref.volume_transmittance(1.2, c, d_att), rtol=1e-12)
    np.testing.assert_array_equal(ref.volume_transmittance(5.0, c, 0.0), 1.0)  # infinite
