"""Float64 twins of shaders/brdf_ext.wgsl (same names and argument order), and the whole
layered material of the glTF extensions for one light (``shade_layered``), which the render
core's wiring of these lobes is to be tested against.

Where a paper gives another form than the shader's, the twin keeps the paper's: the Charlie
NDF from sin(theta_h) itself, anisotropic GGX in Heitz's (ToH/at, BoH/ab, NoH) form and its
visibility from the anisotropic Lambda. The sheen visibility (a fit), the specular and clearcoat
Fresnel mixes and the thin-film Fresnel (an algorithm, Belcour & Barla 2017 as the
KHR_materials_iridescence extension lists it) are transcriptions evaluated in float64; their
tests add properties (ranges, limits, normalisation) on top.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tests.reference.brdf import (
    D_GGX,
    MIN_PERCEPTUAL_ROUGHNESS,
    F_Schlick_F90,
    V_SmithGGXCorrelated,
    energy_compensation,
    sample_bilinear,
)


def _f(x: np.ndarray | float) -> np.ndarray:
    return np.asarray(x, np.float64)


def _max3(c: np.ndarray) -> np.ndarray:
    return np.max(c, axis=-1)


# --- KHR_materials_ior, KHR_materials_specular -------------------------------------------------
def F0_from_ior(ior: np.ndarray, outside_ior: np.ndarray | float) -> np.ndarray:
    return ((_f(ior) - outside_ior) / (_f(ior) + outside_ior)) ** 2


def dielectric_specular_F0(
    ior: np.ndarray, specular_color: np.ndarray, specular: np.ndarray
) -> np.ndarray:
    f0 = F0_from_ior(ior, 1.0)[..., None] * _f(specular_color)
    return np.minimum(f0, 1.0) * _f(specular)[..., None]


def fresnel_mix_specular(
    VoH: np.ndarray,
    ior: np.ndarray,
    specular_color: np.ndarray,
    weight: np.ndarray,
    base: np.ndarray,
    layer: np.ndarray,
) -> np.ndarray:
    f0 = np.minimum(F0_from_ior(ior, 1.0)[..., None] * _f(specular_color), 1.0)
    fr = F_Schlick_F90(np.abs(_f(VoH)), f0, np.ones_like(_f(VoH)))
    w = _f(weight)[..., None]
    return (1.0 - w * _max3(fr)[..., None]) * _f(base) + w * fr * _f(layer)


# --- KHR_materials_sheen -----------------------------------------------------------------------
def D_Charlie(NoH: np.ndarray, sheen_roughness: np.ndarray) -> np.ndarray:
    """Estevez & Kulla 2017, eq. 2: (2 + 1/a) sin(theta_h)^(1/a) / (2 pi)."""
    inv = 1.0 / _f(sheen_roughness) ** 2
    sin_h = np.sqrt(np.maximum(1.0 - _f(NoH) ** 2, 0.0))
    return (2.0 + inv) * sin_h**inv / (2.0 * np.pi)


def l_sheen(x: np.ndarray, alpha_g: np.ndarray) -> np.ndarray:
    t = (1.0 - _f(alpha_g)) ** 2
    a = 21.5473 + (25.3245 - 21.5473) * t
    b = 3.82987 + (3.32435 - 3.82987) * t
    c = 0.19823 + (0.16801 - 0.19823) * t
    d = -1.97760 + (-1.27393 + 1.97760) * t
    e = -4.32054 + (-4.85967 + 4.32054) * t
    return a / (1.0 + b * _f(x) ** c) + d * _f(x) + e


def lambda_sheen(cos_theta: np.ndarray, alpha_g: np.ndarray) -> np.ndarray:
    c = _f(cos_theta)
    low = np.exp(l_sheen(np.minimum(np.abs(c), 0.5), alpha_g))
    high = np.exp(2.0 * l_sheen(0.5, alpha_g) - l_sheen(np.clip(1.0 - c, 0.0, 1.0), alpha_g))
    return np.where(np.abs(c) < 0.5, low, high)


def V_Charlie(NoV: np.ndarray, NoL: np.ndarray, sheen_roughness: np.ndarray) -> np.ndarray:
    alpha_g = _f(sheen_roughness) ** 2
    G = 1.0 / (1.0 + lambda_sheen(NoV, alpha_g) + lambda_sheen(NoL, alpha_g))
    return G / (4.0 * _f(NoV) * _f(NoL))


def brdf_sheen(
    sheen_color: np.ndarray,
    sheen_roughness: np.ndarray,
    NoV: np.ndarray,
    NoL: np.ndarray,
    NoH: np.ndarray,
) -> np.ndarray:
    s = D_Charlie(NoH, sheen_roughness) * V_Charlie(NoV, NoL, sheen_roughness)
    return _f(sheen_color) * s[..., None]


def sheen_albedo_scaling(sheen_color: np.ndarray, E_V: np.ndarray, E_L: np.ndarray) -> np.ndarray:
    c = _max3(_f(sheen_color))
    return np.minimum(1.0 - c * _f(E_V), 1.0 - c * _f(E_L))


def sheen_directional_albedo(NoV: float, sheen_roughness: float, n: int) -> float:
    """int D V NoL dL by the midpoint rule on an n x n (cos theta_L, phi) grid."""
    mu = (np.arange(n) + 0.5) / n
    phi = 2.0 * np.pi * (np.arange(n) + 0.5) / n
    NoL, PHI = np.meshgrid(mu, phi, indexing="ij")
    s = np.sqrt(1.0 - NoL**2)
    L = np.stack([s * np.cos(PHI), s * np.sin(PHI), NoL], -1)
    V = np.array([np.sqrt(max(1.0 - NoV * NoV, 0.0)), 0.0, NoV])
    H = L + V
    NoH = H[..., 2] / np.linalg.norm(H, axis=-1)
    f = D_Charlie(NoH, sheen_roughness) * V_Charlie(NoV, NoL, sheen_roughness)
    return float(np.sum(f * NoL) * 2.0 * np.pi / (n * n))


# --- KHR_materials_clearcoat -------------------------------------------------------------------
def clearcoat_fresnel(NoV: np.ndarray) -> np.ndarray:
    f0 = F0_from_ior(1.5, 1.0)
    return f0 + (1.0 - f0) * (1.0 - np.abs(_f(NoV))) ** 5


def brdf_clearcoat(
    NoV: np.ndarray, NoL: np.ndarray, NoH: np.ndarray, clearcoat_roughness: np.ndarray
) -> np.ndarray:
    a = _f(clearcoat_roughness) ** 2
    return D_GGX(NoH, a) * V_SmithGGXCorrelated(NoV, NoL, a)


def fresnel_coat(
    NoV: np.ndarray, clearcoat: np.ndarray, base: np.ndarray, layer: np.ndarray
) -> np.ndarray:
    t = (_f(clearcoat) * clearcoat_fresnel(NoV))[..., None]
    return _f(base) * (1.0 - t) + _f(layer)[..., None] * t


# --- KHR_materials_anisotropy -----------------------------------------------------------------
def anisotropic_alphas(a: np.ndarray, strength: np.ndarray) -> np.ndarray:
    a = _f(a)
    return np.stack([a + (1.0 - a) * _f(strength) ** 2, a], -1)


def anisotropic_direction(
    T: np.ndarray, B: np.ndarray, rotation: np.ndarray, texel_rg: np.ndarray
) -> np.ndarray:
    d = _f(texel_rg) * 2.0 - 1.0
    c, s = np.cos(_f(rotation)), np.sin(_f(rotation))
    rot = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # (..., 2, 2)
    r = np.einsum("...ij,...j->...i", rot, d)
    v = _f(T) * r[..., 0:1] + _f(B) * r[..., 1:2]
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def D_GGX_anisotropic(
    NoH: np.ndarray, ToH: np.ndarray, BoH: np.ndarray, at: np.ndarray, ab: np.ndarray
) -> np.ndarray:
    """Heitz 2014, eq. 85: 1 / (pi at ab (ToH^2/at^2 + BoH^2/ab^2 + NoH^2)^2)."""
    at, ab = _f(at), _f(ab)
    k = (_f(ToH) / at) ** 2 + (_f(BoH) / ab) ** 2 + _f(NoH) ** 2
    return 1.0 / (np.pi * at * ab * k * k)


def smith_lambda_anisotropic(
    NoX: np.ndarray, ToX: np.ndarray, BoX: np.ndarray, at: np.ndarray, ab: np.ndarray
) -> np.ndarray:
    """Heitz 2014, eq. 86: Lambda = (-1 + sqrt(1 + (at^2 cos^2 phi + ab^2 sin^2 phi) tan^2)) / 2,
    written with the projections on T and B: alpha^2 tan^2 = (at^2 ToX^2 + ab^2 BoX^2) / NoX^2."""
    a2tan2 = (_f(at) ** 2 * _f(ToX) ** 2 + _f(ab) ** 2 * _f(BoX) ** 2) / _f(NoX) ** 2
    return (-1.0 + np.sqrt(1.0 + a2tan2)) / 2.0


def V_GGX_anisotropic(
    NoV: np.ndarray,
    NoL: np.ndarray,
    ToV: np.ndarray,
    BoV: np.ndarray,
    ToL: np.ndarray,
    BoL: np.ndarray,
    at: np.ndarray,
    ab: np.ndarray,
) -> np.ndarray:
    lv = smith_lambda_anisotropic(NoV, ToV, BoV, at, ab)
    ll = smith_lambda_anisotropic(NoL, ToL, BoL, at, ab)
    return 1.0 / (1.0 + lv + ll) / (4.0 * _f(NoV) * _f(NoL))


def anisotropic_bent_normal(
    N: np.ndarray, V: np.ndarray, T: np.ndarray, anisotropy: float, perceptual_roughness: float
) -> np.ndarray:
    """The Sample Renderer's bent normal, with N_a written as V less its component along
    B = N x T (what cross(cross(B, V), B) is for a unit B), mixed with N by
    (1 - strength (1 - r))^4 and normalised."""
    N, V, T = _f(N), _f(V), _f(T)
    B = np.cross(N, T)
    n_a = V - B * np.sum(B * V, axis=-1, keepdims=True)
    w = (1.0 - anisotropy * (1.0 - perceptual_roughness)) ** 4
    bent = n_a * (1.0 - w) + N * w
    return bent / np.linalg.norm(bent, axis=-1, keepdims=True)


# --- KHR_materials_iridescence -----------------------------------------------------------------
XYZ_TO_REC709 = np.array(
    [
        [3.2404542, -1.5371385, -0.4985314],
        [-0.9692660, 1.8760108, 0.0415560],
        [0.0556434, -0.2040259, 1.0572252],
    ]
)


def ior_to_fresnel0(transmitted_ior: np.ndarray, incident_ior: np.ndarray) -> np.ndarray:
    i = _f(incident_ior)[..., None]
    return ((_f(transmitted_ior) - i) / (_f(transmitted_ior) + i)) ** 2


def fresnel0_to_ior(fresnel0: np.ndarray) -> np.ndarray:
    s = np.sqrt(_f(fresnel0))
    return (1.0 + s) / (1.0 - s)


def eval_sensitivity(OPD: np.ndarray, shift: np.ndarray) -> np.ndarray:
    phase = (2.0 * np.pi * _f(OPD) * 1e-9)[..., None]
    val = np.array([5.4856e-13, 4.4201e-13, 5.2481e-13])
    pos = np.array([1.6810e06, 1.7953e06, 2.2084e06])
    var = np.array([4.3278e09, 9.3046e09, 6.6121e09])
    xyz = (
        val
        * np.sqrt(2.0 * np.pi * var)
        * np.cos(pos * phase + _f(shift))
        * np.exp(-(phase**2) * var)
    )
    p = phase[..., 0]
    extra = 9.7470e-14 * np.sqrt(2.0 * np.pi * 4.5282e09)
    xyz[..., 0] += extra * np.cos(2.2399e06 * p + _f(shift)[..., 0]) * np.exp(-4.5282e09 * p**2)
    xyz /= 1.0685e-7
    return np.einsum("ij,...j->...i", XYZ_TO_REC709, xyz)


def _smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((_f(x) - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def eval_iridescence(
    outside_ior: np.ndarray,
    eta2: np.ndarray,
    cos_theta1: np.ndarray,
    thickness: np.ndarray,
    base_F0: np.ndarray,
) -> np.ndarray:
    n1 = _f(outside_ior)
    film = n1 + (_f(eta2) - n1) * _smoothstep(0.0, 0.03, thickness)
    c1 = _f(cos_theta1)
    cos2_t2 = 1.0 - (n1 / film) ** 2 * (1.0 - c1 * c1)
    tir = cos2_t2 < 0.0
    c2 = np.sqrt(np.maximum(cos2_t2, 0.0))
    R0 = F0_from_ior(film, n1)
    R12 = R0 + (1.0 - R0) * (1.0 - c1) ** 5
    T121 = 1.0 - R12
    phi21 = np.pi - np.where(film < n1, np.pi, 0.0)
    base_ior = fresnel0_to_ior(np.clip(_f(base_F0), 0.0, 0.9999))
    R1 = ior_to_fresnel0(base_ior, film)
    R23 = R1 + (1.0 - R1) * ((1.0 - c2) ** 5)[..., None]
    phi23 = np.where(base_ior < film[..., None], np.pi, 0.0)
    OPD = 2.0 * film * _f(thickness) * c2
    phi = phi21[..., None] + phi23
    R123 = np.clip(R12[..., None] * R23, 1e-5, 0.9999)
    r123 = np.sqrt(R123)
    Rs = (T121**2)[..., None] * R23 / (1.0 - R123)
    out = R12[..., None] + Rs
    Cm = Rs - T121[..., None]
    for m in (1, 2):
        Cm = Cm * r123
        out = out + Cm * 2.0 * eval_sensitivity(m * OPD, m * phi)
    return np.where(tir[..., None], 1.0, np.maximum(out, 0.0))


# --- the layered material ----------------------------------------------------------------------
@dataclass
class LayeredMaterial:
    """The parameters of one shaded point, after textures (a None lobe is absent)."""

    base_color: np.ndarray  # (3,) linear
    metallic: float
    roughness: float  # perceptual, after the MIN_PERCEPTUAL_ROUGHNESS clamp
    ior: float = 1.5
    specular: float = 1.0
    specular_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    sheen_color: tuple[float, float, float] | None = None
    sheen_roughness: float = 0.0
    clearcoat: float = 0.0
    clearcoat_roughness: float = 0.0
    anisotropy: float = 0.0  # strength; its direction is the T given to shade_layered
    iridescence: float = 0.0
    iridescence_ior: float = 1.3
    iridescence_thickness: float = 400.0  # nm
    transmission: float = 0.0  # the diffuse lobe keeps 1 - transmission

    @property
    def f0(self) -> np.ndarray:
        """The WGSL struct's f0: min(F0(ior) specular_color, 1), before the specular weight."""
        color = np.asarray(self.specular_color, np.float64)
        return np.minimum(F0_from_ior(np.array(self.ior), 1.0) * color, 1.0)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=-1)


def shade_layered(
    m: LayeredMaterial,
    N: np.ndarray,
    V: np.ndarray,
    L: np.ndarray,
    T: np.ndarray | None = None,
    Nc: np.ndarray | None = None,
    E_ss: float = 1.0,
    E_sheen_V: float = 0.0,
    E_sheen_L: float = 0.0,
) -> np.ndarray:
    """Outgoing radiance per unit illuminance, f(V, L) NoL, for L (..., 3) and unit vectors N,
    V (the base's normal), T (the anisotropy direction, perpendicular to N) and Nc (the
    clearcoat normal, default N). ``E_ss`` is the base lobe's directional albedo at NoV (for
    gltf-ms energy compensation; 1 gives single scattering) and ``E_sheen_V``, ``E_sheen_L`` the
    sheen albedo at NoV and NoL (a sheen LUT's values). The arguments are the WGSL's, with None
    for an absent T (no anisotropy) or Nc (the base normal).

    The composition, as the extensions specify (each in the order they layer):
      specular lobe      GGX, anisotropic with alpha_t, alpha_b along T and cross(N, T)
      dielectric         fresnel_mix_specular(VoH, ior, specular colour, specular, diffuse x
                         (1 - transmission), specular lobe x energy compensation), Fresnel
                         replaced by mix(Schlick, eval_iridescence over f0, iridescence)
                         when iridescent
      metal              specular lobe x Schlick(base colour) (or the iridescent mix)
      base               mix(dielectric, metal, metallic)
      sheen              brdf_sheen + base x sheen_albedo_scaling
      clearcoat          mix(sheen-ed base NoL, coat lobe NcoL, clearcoat x clearcoat_fresnel(NcoV))
    """
    N, V, L = (np.asarray(x, np.float64) for x in (N, V, L))
    Nc = N if Nc is None else np.asarray(Nc, np.float64)
    H = L + V
    H = H / np.linalg.norm(H, axis=-1, keepdims=True)
    NoV = np.clip(_dot(N, V), 1e-4, 1.0)
    NoL = np.clip(_dot(N, L), 0.0, 1.0)
    safe_NoL = np.maximum(NoL, 1e-6)
    NoH = np.clip(_dot(N, H), 0.0, 1.0)
    VoH = np.clip(_dot(V, H), 0.0, 1.0)
    a = m.roughness**2
    if m.anisotropy > 0.0 and T is not None:
        T = np.asarray(T, np.float64)
        B = np.cross(N, T)
        at, ab = anisotropic_alphas(np.array(a), np.array(m.anisotropy))
        lobe = D_GGX_anisotropic(NoH, _dot(T, H), _dot(B, H), at, ab) * V_GGX_anisotropic(
            NoV, safe_NoL, _dot(T, V), _dot(B, V), _dot(T, L), _dot(B, L), at, ab
        )
    else:
        lobe = D_GGX(NoH, a) * V_SmithGGXCorrelated(NoV, safe_NoL, a)
    c = np.asarray(m.base_color, np.float64)
    spec_color = np.asarray(m.specular_color, np.float64)
    F0_d = dielectric_specular_F0(np.array(m.ior), spec_color, np.array(m.specular))
    diffuse = np.broadcast_to(c / np.pi * (1.0 - m.transmission), (*NoL.shape, 3))
    spec_d = lobe[..., None] * energy_compensation(F0_d, np.array(E_ss))
    spec_m = lobe[..., None] * energy_compensation(c, np.array(E_ss))
    if m.iridescence > 0.0:
        # The film lies over the dielectric's own F0 (the specular weight scales its result).
        f0 = m.f0
        I_d = eval_iridescence(1.0, m.iridescence_ior, VoH, m.iridescence_thickness, f0)
        I_m = eval_iridescence(1.0, m.iridescence_ior, VoH, m.iridescence_thickness, c)
        fr = F_Schlick_F90(VoH, f0, np.ones_like(VoH))
        fr = fr + (I_d - fr) * m.iridescence
        w = m.specular
        dielectric = (1.0 - w * _max3(fr)[..., None]) * diffuse + w * fr * spec_d
        F_m = F_Schlick_F90(VoH, c, np.ones_like(VoH))
        metal = spec_m * (F_m + (I_m - F_m) * m.iridescence)
    else:
        ones = np.ones_like(VoH)
        dielectric = fresnel_mix_specular(
            VoH, ones * m.ior, spec_color, ones * m.specular, diffuse, spec_d
        )
        metal = spec_m * F_Schlick_F90(VoH, c, ones)
    f = dielectric * (1.0 - m.metallic) + metal * m.metallic
    if m.sheen_color is not None:
        sheen_color = np.asarray(m.sheen_color, np.float64)
        sheen = brdf_sheen(sheen_color, np.array(m.sheen_roughness), NoV, safe_NoL, NoH)
        scale = sheen_albedo_scaling(sheen_color, np.array(E_sheen_V), np.array(E_sheen_L))
        f = sheen + f * np.asarray(scale)[..., None]
    radiance = f * NoL[..., None]
    if m.clearcoat > 0.0:
        NcoV = np.clip(_dot(Nc, V), 1e-4, 1.0)
        NcoL = np.clip(_dot(Nc, L), 0.0, 1.0)
        NcoH = np.clip(_dot(Nc, H), 0.0, 1.0)
        coat = brdf_clearcoat(NcoV, np.maximum(NcoL, 1e-6), NcoH, m.clearcoat_roughness) * NcoL
        radiance = fresnel_coat(NcoV, np.array(m.clearcoat), radiance, coat)
    return np.where((NoL > 0.0)[..., None] | (m.clearcoat > 0.0), radiance, 0.0)


def sheen_albedo_from_lut(
    lut: np.ndarray, NoX: np.ndarray, sheen_roughness: np.ndarray
) -> np.ndarray:
    """The sheen LUT's r at (NoX, roughness), filtered as shading.wgsl's sheen_albedo does."""
    return sample_bilinear(lut, NoX, sheen_roughness)[..., 0]


def _split_sum_albedo(
    F0: np.ndarray, F90: np.ndarray, A: float, B: float, multiple_scattering: bool
) -> tuple[np.ndarray, np.ndarray]:
    """(single, multiple) directional albedo of a GGX lobe of Fresnel Schlick(F0, F90):
    Fdez-Aguera 2019 (Favg = F0 + (F90 - F0) / 21) for gltf-ms, single scattering for gltf."""
    single = F0 * A + F90 * B
    if not multiple_scattering:
        return single, np.zeros_like(single)
    e_ms = 1.0 - (A + B)
    f_avg = F0 + (F90 - F0) / 21.0
    return single, single * f_avg * e_ms / (1.0 - e_ms * f_avg)


def ibl_layered_uniform(
    m: LayeredMaterial, NoV: float, radiance: float = 1.0, *, model: str = "gltf-ms"
) -> np.ndarray:
    """ibl.wgsl's layered image-based light (ibl_weights, then indirect_reflected) of a surface
    in a constant environment of ``radiance`` (every prefiltered lookup sees it, the irradiance
    is pi times it), seen at NoV (the clearcoat normal is the base's): the split sums from a
    float64 quadrature (dfg_integrate), the sheen albedo from its own (sheen_directional_albedo)
    at the roughness the shader clamps it to."""
    from tests.reference.ibl import dfg_integrate

    ms = model == "gltf-ms"
    c = np.asarray(m.base_color, np.float64)
    A, B = dfg_integrate(NoV, m.roughness)[:2]
    d = _split_sum_albedo(m.f0 * m.specular, np.full(3, m.specular), A, B, ms)
    mt = _split_sum_albedo(c, np.ones(3), A, B, ms)
    if m.iridescence > 0.0:
        t = m.iridescence
        film = (m.iridescence_ior, NoV, m.iridescence_thickness)
        I_d = m.specular * eval_iridescence(1.0, *film, m.f0)
        I_m = eval_iridescence(1.0, *film, c)
        di = _split_sum_albedo(I_d, I_d, A, B, ms)
        mi = _split_sum_albedo(I_m, I_m, A, B, ms)
        d = (d[0] + (di[0] - d[0]) * t, d[1] + (di[1] - d[1]) * t)
        mt = (mt[0] + (mi[0] - mt[0]) * t, mt[1] + (mi[1] - mt[1]) * t)
    metal = m.metallic
    specular = d[0] * (1 - metal) + mt[0] * metal
    white_diffuse = d[1] * (1 - metal) + mt[1] * metal
    base = (1.0 - np.max(d[0] + d[1])) * (1.0 - metal)
    out = specular + white_diffuse + base * c * (1.0 - m.transmission)
    if m.sheen_color is not None:
        sheen = np.asarray(m.sheen_color, np.float64)
        r = max(m.sheen_roughness, MIN_PERCEPTUAL_ROUGHNESS)
        E = min(sheen_directional_albedo(NoV, r, 256), 1.0)  # as the LUT clamps it
        out = sheen * E + out * (1.0 - sheen.max() * E)
    if m.clearcoat > 0.0:
        Ac, Bc = dfg_integrate(NoV, m.clearcoat_roughness)[:2]
        w = m.clearcoat * float(clearcoat_fresnel(NoV))
        out = out * (1.0 - w) + (Ac + Bc) * w
    return radiance * out


def dispersion_ior_spread(ior: np.ndarray, dispersion: np.ndarray) -> np.ndarray:
    """KHR_materials_dispersion as the Sample Renderer spreads it: (ior - 1) 0.025 dispersion."""
    return (_f(ior) - 1.0) * 0.025 * _f(dispersion)


# --- KHR_materials_transmission, KHR_materials_volume --------------------------------------------
# The Khronos Sample Renderer's lobes; refraction by Snell's law in Heckbert's vector form and
# attenuation as an extinction coefficient, rather than the shader's refract() and pow().
def transmission_roughness(roughness: np.ndarray, ior: np.ndarray) -> np.ndarray:
    return _f(roughness) * np.clip(2.0 * _f(ior) - 2.0, 0.0, 1.0)


def transmission_lod(
    perceptual_roughness: np.ndarray, ior: np.ndarray, width: np.ndarray | float
) -> np.ndarray:
    """The mip whose texels, ``width`` across the frame, are the fraction of it that the
    Sample Renderer's 1024-texel buffer blurs at LOD 10 r_t, less one texel at r_t = 0."""
    r_t = transmission_roughness(_f(perceptual_roughness), ior)
    blur = 1024.0**r_t  # texels of the renderer's buffer
    return np.log2(1.0 + (_f(width) - 1.0) * (blur - 1.0) / (1024.0 - 1.0))


def volume_transmission_ray(
    N: np.ndarray, V: np.ndarray, thickness: np.ndarray, ior: np.ndarray
) -> np.ndarray:
    """Heckbert 1989: T = eta I + (eta c - sqrt(1 - eta^2 (1 - c^2))) N, I = -V, c = N.V,
    eta = 1 / ior (an IOR below 1 passes straight), scaled by the thickness per axis."""
    N, V, ior = _f(N), _f(V), _f(ior)
    straight = ior < 1.0
    eta = np.where(straight, 1.0, 1.0 / np.where(straight, 1.0, ior))[..., None]
    c = np.sum(N * V, axis=-1)[..., None]
    T = -eta * V + (eta * c - np.sqrt(1.0 - eta**2 * (1.0 - c**2))) * N
    T = np.where(straight[..., None], -V, T)
    return T / np.linalg.norm(T, axis=-1, keepdims=True) * _f(thickness)


def volume_transmittance(
    distance: np.ndarray, attenuation_color: np.ndarray, attenuation_distance: np.ndarray
) -> np.ndarray:
    """Beer-Lambert with the extinction coefficient sigma = -ln(c) / d_att: exp(-sigma d)."""
    d_att = _f(attenuation_distance)[..., None]
    infinite = d_att <= 0.0
    sigma = -np.log(_f(attenuation_color)) / np.where(infinite, 1.0, d_att)
    return np.where(infinite, 1.0, np.exp(-sigma * _f(distance)[..., None]))


def btdf_transmission(
    N: np.ndarray,
    V: np.ndarray,
    L: np.ndarray,
    perceptual_roughness: np.ndarray,
    ior: np.ndarray,
    base_color: np.ndarray,
) -> np.ndarray:
    N, V, L = _f(N), _f(V), _f(L)
    a = np.maximum(
        transmission_roughness(_f(perceptual_roughness) ** 2, ior), MIN_PERCEPTUAL_ROUGHNESS**2
    )
    Lm = L - 2.0 * np.sum(N * L, axis=-1, keepdims=True) * N
    H = Lm + V
    H /= np.linalg.norm(H, axis=-1, keepdims=True)
    NoH = np.clip(np.sum(N * H, axis=-1), 0.0, 1.0)
    NoLm = np.maximum(np.clip(np.sum(N * Lm, axis=-1), 0.0, 1.0), 1e-4)
    NoV = np.maximum(np.clip(np.sum(N * V, axis=-1), 0.0, 1.0), 1e-4)
    return _f(base_color) * (D_GGX(NoH, a) * V_SmithGGXCorrelated(NoLm, NoV, a))[..., None]
