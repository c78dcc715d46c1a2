"""Float64 twins of shaders/brdf.wgsl, written from the papers (names and argument order as the
WGSL; the model overrides BRDF_MODEL / DIFFUSE_MODEL become keyword arguments).

Where a paper states an equation in a different but equivalent form than the shader, the twin
keeps the paper's form (e.g. Smith's Lambda with tan(theta) rather than glTF's algebraic V), so
that an algebra slip in the shader shows up as a difference.

All functions broadcast over numpy arrays; colours are (..., 3).
"""

from __future__ import annotations

import numpy as np

# Filament's MIN_PERCEPTUAL_ROUGHNESS (common.wgsl): GGX at a smaller roughness overflows f32
# for point lights.
MIN_PERCEPTUAL_ROUGHNESS = 0.045

BRDF_MODELS = ("seed", "gltf", "gltf-ms")
DIFFUSE_MODELS = ("lambert", "burley")


def _sin2(c: np.ndarray) -> np.ndarray:
    """sin^2 of the angle whose cosine is c, without cancellation near c = 1."""
    c = np.asarray(c, np.float64)
    return (1.0 - c) * (1.0 + c)


def D_GGX(NoH: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Walter et al. 2007, eq. 33: D(m) = a^2 / (pi cos^4(theta_m) (a^2 + tan^2(theta_m))^2).

    cos^4 (a^2 + tan^2)^2 = (a^2 cos^2 + sin^2)^2, which stays finite at theta_m = 90 degrees.
    """
    c = np.asarray(NoH, np.float64)
    a2 = np.asarray(a, np.float64) ** 2
    return a2 / (np.pi * (a2 * c * c + _sin2(c)) ** 2)


def G_SchlickGGX(NoX: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Schlick 1994, G1 = v / (v - k v + k), as Karis 2013 uses it for GGX."""
    v = np.asarray(NoX, np.float64)
    return v / (v * (1.0 - k) + k)


def G_Smith(NoV: np.ndarray, NoL: np.ndarray, perceptual_roughness: np.ndarray) -> np.ndarray:
    """Karis 2013, "Real Shading in Unreal Engine 4": separable Smith with Schlick's G1
    and k = alpha / 2 for the remapped alpha = ((roughness + 1) / 2)^2 (analytic lights)."""
    alpha = ((np.asarray(perceptual_roughness, np.float64) + 1.0) / 2.0) ** 2
    k = alpha / 2.0
    return G_SchlickGGX(NoV, k) * G_SchlickGGX(NoL, k)


def smith_lambda_ggx(NoX: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Heitz 2014, "Understanding the Masking-Shadowing Function", the GGX Lambda:
    Lambda(w) = (-1 + sqrt(1 + a^2 tan^2(theta))) / 2."""
    c = np.asarray(NoX, np.float64)
    tan2 = _sin2(c) / (c * c)
    return (-1.0 + np.sqrt(1.0 + np.asarray(a, np.float64) ** 2 * tan2)) / 2.0


def V_SmithGGXCorrelated(NoV: np.ndarray, NoL: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Heitz 2014, eq. 99, height-correlated G2 = 1 / (1 + Lambda(v) + Lambda(l)), as the
    visibility V = G2 / (4 NoV NoL) of glTF 2.0 Appendix B.3.2."""
    G2 = 1.0 / (1.0 + smith_lambda_ggx(NoV, a) + smith_lambda_ggx(NoL, a))
    return G2 / (4.0 * np.asarray(NoV, np.float64) * np.asarray(NoL, np.float64))


def F_Schlick(VoH: np.ndarray, F0: np.ndarray) -> np.ndarray:
    """Schlick 1994, eq. 15: F = F0 + (1 - F0) (1 - cos)^5. F0 (..., 3), VoH (...)."""
    F0 = np.asarray(F0, np.float64)
    w = (1.0 - np.asarray(VoH, np.float64)) ** 5
    return F0 + (1.0 - F0) * w[..., None]


def F_Schlick_F90(VoH: np.ndarray, F0: np.ndarray, F90: np.ndarray | float) -> np.ndarray:
    """Schlick 1994 with an explicit grazing reflectance: F0 + (F90 - F0)(1 - VoH)^5."""
    w = ((1.0 - np.asarray(VoH, np.float64)) ** 5)[..., None]
    F0 = np.asarray(F0, np.float64)
    return F0 + (np.asarray(F90, np.float64)[..., None] - F0) * w


def Fd_Lambert() -> float:
    """Lambert: a perfectly diffuse surface reflects albedo / pi (without the albedo)."""
    return 1.0 / np.pi


def Fd_Burley(
    NoV: np.ndarray, NoL: np.ndarray, LoH: np.ndarray, perceptual_roughness: np.ndarray
) -> np.ndarray:
    """Burley 2012, "Physically-Based Shading at Disney", sec. 5.3 (without the albedo):
    (1 + (F_D90 - 1)(1 - cos theta_l)^5)(1 + (F_D90 - 1)(1 - cos theta_v)^5) / pi with
    F_D90 = 0.5 + 2 roughness cos^2(theta_d); Disney's roughness is the perceptual one."""
    fd90 = 0.5 + 2.0 * np.asarray(perceptual_roughness, np.float64) * np.asarray(LoH) ** 2
    light = 1.0 + (fd90 - 1.0) * (1.0 - np.asarray(NoL, np.float64)) ** 5
    view = 1.0 + (fd90 - 1.0) * (1.0 - np.asarray(NoV, np.float64)) ** 5
    return light * view / np.pi


def diffuse(
    NoV: np.ndarray,
    NoL: np.ndarray,
    LoH: np.ndarray,
    perceptual_roughness: np.ndarray,
    *,
    diffuse_model: str = "lambert",
) -> np.ndarray:
    if diffuse_model == "burley":
        return Fd_Burley(NoV, NoL, LoH, perceptual_roughness)
    if diffuse_model != "lambert":
        raise ValueError(diffuse_model)
    return np.full(np.broadcast(NoV, NoL).shape, Fd_Lambert())


def _dielectric_fresnel_terms(
    base_color: np.ndarray, F0_dielectric: np.ndarray | float, F90_dielectric: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray]:
    """F0 (..., 3) and F90 (..., 1) of the dielectric lobe, broadcast to the base colour."""
    F0 = np.asarray(F0_dielectric, np.float64)
    if F0.shape[-1:] != (3,):
        F0 = F0[..., None]
    F0 = np.broadcast_to(F0, base_color.shape)
    F90 = np.asarray(F90_dielectric, np.float64)[..., None]
    return F0, F90


def fresnel_mix_metal(
    diffuse_brdf: np.ndarray,
    specular: np.ndarray,
    F_dielectric: np.ndarray,
    F_metal: np.ndarray,
    metallic: np.ndarray,
    ec_dielectric: np.ndarray,
    ec_metal: np.ndarray,
) -> np.ndarray:
    """glTF Appendix B.3.5 with KHR_materials_specular's fresnel_mix: the dielectric
    (1 - max(F_d)) diffuse + F_d specular, mixed by metallic with the metal F_m specular."""
    spec = np.asarray(specular, np.float64)[..., None]
    F_d = np.asarray(F_dielectric, np.float64)
    m = np.asarray(metallic, np.float64)[..., None]
    dielectric = (1.0 - F_d.max(axis=-1, keepdims=True)) * diffuse_brdf + F_d * spec * ec_dielectric
    metal = np.asarray(F_metal, np.float64) * spec * ec_metal
    return dielectric * (1.0 - m) + metal * m


def brdf_seed(
    base_color: np.ndarray,
    metallic: np.ndarray,
    perceptual_roughness: np.ndarray,
    NoV: np.ndarray,
    NoL: np.ndarray,
    NoH: np.ndarray,
    VoH: np.ndarray,
    LoH: np.ndarray,
    F0_dielectric: np.ndarray | float = 0.04,
    F90_dielectric: np.ndarray | float = 1.0,
    diffuse_weight: np.ndarray | float = 1.0,
    *,
    diffuse_model: str = "lambert",
) -> np.ndarray:
    """DESIGN.md "seed": kD c_diff f_d + D F G / max(4 NoV NoL, 0.001) with
    F0 = mix(0.04, albedo, metalness), kD = (1 - F)(1 - metalness), a = roughness^2; the
    dielectric 0.04 is ``F0_dielectric`` (KHR_materials_ior, _specular: grey or a colour) and
    its grazing 1 ``F90_dielectric`` (specularFactor), and kD is scaled by ``diffuse_weight``
    (1 - transmission)."""
    base_color = np.asarray(base_color, np.float64)
    m = np.asarray(metallic, np.float64)[..., None]
    pr = np.asarray(perceptual_roughness, np.float64)
    F0_d, F90_d = _dielectric_fresnel_terms(base_color, F0_dielectric, F90_dielectric)
    F = F_Schlick_F90(VoH, F0_d * (1.0 - m) + base_color * m, (F90_d * (1.0 - m) + m)[..., 0])
    D = D_GGX(NoH, pr * pr)
    G = G_Smith(NoV, NoL, pr)
    denominator = np.maximum(4.0 * np.asarray(NoV) * np.asarray(NoL), 0.001)
    specular = (D * G / denominator)[..., None] * F
    kD = (1.0 - F) * (1.0 - m) * np.asarray(diffuse_weight, np.float64)[..., None]
    fd = diffuse(NoV, NoL, LoH, pr, diffuse_model=diffuse_model)[..., None]
    return kD * base_color * fd + specular


def energy_compensation(F0: np.ndarray, E_ss: np.ndarray) -> np.ndarray:
    """Turquin 2019, "Practical multiple scattering compensation for microfacet models":
    f_ms = f_ss (1 + F0 (1 - E_ss) / E_ss), E_ss the single-scattering directional
    albedo for F = 1. (The shader returns 1 for models other than gltf-ms; see brdf_gltf.)"""
    E = np.asarray(E_ss, np.float64)[..., None]
    return 1.0 + np.asarray(F0, np.float64) * (1.0 - E) / E


def brdf_gltf(
    base_color: np.ndarray,
    metallic: np.ndarray,
    perceptual_roughness: np.ndarray,
    NoV: np.ndarray,
    NoL: np.ndarray,
    NoH: np.ndarray,
    VoH: np.ndarray,
    LoH: np.ndarray,
    E_ss: np.ndarray,
    F0_dielectric: np.ndarray | float = ((1.0 - 1.5) / (1.0 + 1.5)) ** 2,
    F90_dielectric: np.ndarray | float = 1.0,
    diffuse_weight: np.ndarray | float = 1.0,
    *,
    model: str = "gltf",
    diffuse_model: str = "lambert",
) -> np.ndarray:
    """glTF 2.0 Appendix B.3.5:
        metal_brdf = specular_brdf * conductor_fresnel(f0 = baseColor)
        dielectric_brdf = fresnel_mix(ior = 1.5, base = diffuse_brdf, layer = specular_brdf)
        material = mix(dielectric_brdf, metal_brdf, metallic)
    with specular_brdf = V D (B.3.2) and fresnel_mix's F0 = ((1 - ior) / (1 + ior))^2 = 0.04
    by default, or the given F0 (KHR_materials_ior); KHR_materials_specular's fresnel_mix,
    (1 - max(F)) base + F layer, with F = Schlick(F0_dielectric, F90_dielectric) (its weight s
    gives F0 = s min(F0(ior) colour, 1) and F90 = s); the diffuse lobe is scaled by
    ``diffuse_weight`` (1 - transmission). ``model = "gltf-ms"`` scales each specular lobe by
    its energy_compensation."""
    base_color = np.asarray(base_color, np.float64)
    m = np.asarray(metallic, np.float64)[..., None]
    pr = np.asarray(perceptual_roughness, np.float64)
    a = pr * pr
    specular = V_SmithGGXCorrelated(NoV, NoL, a) * D_GGX(NoH, a)
    weight = np.asarray(diffuse_weight, np.float64)[..., None]
    fd = diffuse(NoV, NoL, LoH, pr, diffuse_model=diffuse_model)[..., None]
    diffuse_brdf = base_color * fd * weight
    F0_d, F90_d = _dielectric_fresnel_terms(base_color, F0_dielectric, F90_dielectric)
    if model == "gltf-ms":
        ec_dielectric = energy_compensation(F0_d, E_ss)
        ec_metal = energy_compensation(base_color, E_ss)
    elif model == "gltf":
        ec_dielectric = ec_metal = np.ones_like(base_color)
    else:
        raise ValueError(model)
    F_dielectric = F_Schlick_F90(VoH, F0_d, F90_d[..., 0])
    F_metal = F_Schlick(VoH, base_color)
    return fresnel_mix_metal(
        diffuse_brdf, specular, F_dielectric, F_metal, m[..., 0], ec_dielectric, ec_metal
    )


def brdf(
    model: str,
    base_color: np.ndarray,
    metallic: np.ndarray,
    perceptual_roughness: np.ndarray,
    NoV: np.ndarray,
    NoL: np.ndarray,
    NoH: np.ndarray,
    VoH: np.ndarray,
    LoH: np.ndarray,
    E_ss: np.ndarray,
    F0_dielectric: np.ndarray | float = 0.04,
    F90_dielectric: np.ndarray | float = 1.0,
    diffuse_weight: np.ndarray | float = 1.0,
    *,
    diffuse_model: str = "lambert",
) -> np.ndarray:
    """The BRDF of ``model`` (seed, gltf, gltf-ms), without the NoL cosine."""
    if model == "seed":
        return brdf_seed(
            base_color,
            metallic,
            perceptual_roughness,
            NoV,
            NoL,
            NoH,
            VoH,
            LoH,
            F0_dielectric,
            F90_dielectric,
            diffuse_weight,
            diffuse_model=diffuse_model,
        )
    return brdf_gltf(
        base_color,
        metallic,
        perceptual_roughness,
        NoV,
        NoL,
        NoH,
        VoH,
        LoH,
        E_ss,
        F0_dielectric,
        F90_dielectric,
        diffuse_weight,
        model=model,
        diffuse_model=diffuse_model,
    )


# --- Split-sum LUT as the GPU samples it ----------------------------------------------------


def sample_bilinear(texture: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """WebGPU linear filtering of an (H, W, C) texture at normalised (u, v), clamp-to-edge:
    texel (i, j) has its centre at ((i + 0.5) / W, (j + 0.5) / H)."""
    h, w = texture.shape[:2]
    tex = np.asarray(texture, np.float64)
    x = np.asarray(u, np.float64) * w - 0.5
    y = np.asarray(v, np.float64) * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    i0 = np.clip(x0.astype(np.int64), 0, w - 1)
    i1 = np.clip(x0.astype(np.int64) + 1, 0, w - 1)
    j0 = np.clip(y0.astype(np.int64), 0, h - 1)
    j1 = np.clip(y0.astype(np.int64) + 1, 0, h - 1)
    top = tex[j0, i0] * (1.0 - fx) + tex[j0, i1] * fx
    bottom = tex[j1, i0] * (1.0 - fx) + tex[j1, i1] * fx
    return top * (1.0 - fy) + bottom * fy


def E_ss_from_lut(lut: np.ndarray, NoV: np.ndarray, perceptual_roughness: np.ndarray) -> np.ndarray:
    """Directional albedo of the glTF GGX lobe for F = 1: the split-sum scale + bias (LUT rg),
    sampled at (NoV, perceptual roughness) as scene_bindings.wgsl's dfg_lookup does."""
    dfg = sample_bilinear(lut, NoV, perceptual_roughness)
    return np.maximum(dfg[..., 0] + dfg[..., 1], 1e-4)


# --- Hemisphere quadrature ------------------------------------------------------------------


def ggx_quadrature(
    NoV: float, a: float, n_theta: int = 256, n_phi: int = 128
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Deterministic quadrature of the hemisphere of light directions, importance-transformed
    by the GGX distribution of half vectors (Walter 2007, eq. 35-36), midpoint rule in the two
    uniform variables. Returns (L (K, 3), H (K, 3), weight (K,)) such that
    sum(f(L) NoL * weight) approximates the integral of f cos over the hemisphere, with
    N = +Z and V in the XZ plane; directions below the horizon get weight 0.

    weight = 1 / (K pdf(L)), pdf(L) = D(H) NoH / (4 VoH).
    """
    xi1 = (np.arange(n_theta) + 0.5) / n_theta
    xi2 = (np.arange(n_phi) + 0.5) / n_phi
    u, w = np.meshgrid(xi1, xi2, indexing="ij")
    u, w = u.ravel(), w.ravel()
    a2 = a * a
    cos_h = np.sqrt((1.0 - u) / (1.0 + (a2 - 1.0) * u))
    sin_h = np.sqrt(np.maximum(1.0 - cos_h * cos_h, 0.0))
    phi = 2.0 * np.pi * w
    H = np.stack([sin_h * np.cos(phi), sin_h * np.sin(phi), cos_h], axis=-1)
    V = np.array([np.sqrt(1.0 - NoV * NoV), 0.0, NoV])
    VoH = H @ V
    L = 2.0 * VoH[:, None] * H - V
    pdf = D_GGX(cos_h, a) * cos_h / (4.0 * np.abs(VoH))
    ok = (L[:, 2] > 0.0) & (VoH > 0.0)
    weight = np.where(ok, 1.0 / (u.size * np.where(ok, pdf, 1.0)), 0.0)
    return L, H, weight
