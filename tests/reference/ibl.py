"""Float64 numpy twins of the image-based lighting shaders (cubemap.wgsl, equirect_to_cube.wgsl,
irradiance.wgsl, prefilter.wgsl, dfg_lut.wgsl, ibl.wgsl, sky.wgsl), with the WGSL names and
argument order, plus independent integrals the GPU results are checked against."""

from __future__ import annotations

import math

import numpy as np

PI = math.pi

# --- cubemap.wgsl ---------------------------------------------------------------------------


def cube_face_direction(face: int, s: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Vulkan / OpenGL cube-map selection table, inverted: the direction through (s, t)."""
    s, t = np.broadcast_arrays(np.asarray(s, float), np.asarray(t, float))
    one = np.ones_like(s)
    table = {
        0: (one, -t, -s),
        1: (-one, -t, s),
        2: (s, one, t),
        3: (s, -one, -t),
        4: (s, -t, one),
        5: (-s, -t, -one),
    }
    return np.stack(table[face], axis=-1)


def cube_texel_direction(face: int, size: int) -> np.ndarray:
    """Unit directions (size, size, 3) of the texel centres of a face, row 0 at the top."""
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    t, s = np.meshgrid(c, c, indexing="ij")
    d = cube_face_direction(face, s, t)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def cube_directions(size: int) -> np.ndarray:
    """(6, size, size, 3) texel directions of a cube."""
    return np.stack([cube_texel_direction(f, size) for f in range(6)])


def cube_texel_solid_angle(size: int) -> np.ndarray:
    """(size, size) solid angles of a face's texels (the same on every face)."""

    def area(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.arctan2(x * y, np.sqrt(x * x + y * y + 1.0))

    e = np.arange(size + 1) / size * 2.0 - 1.0
    y, x = np.meshgrid(e, e, indexing="ij")
    a = area(x, y)
    return a[:-1, :-1] - a[1:, :-1] - a[:-1, 1:] + a[1:, 1:]


def direction_to_cube_texel(d: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Face, row and column of the texel a direction (N, 3) falls in (the hardware's choice)."""
    d = np.asarray(d, float)
    axis = np.argmax(np.abs(d), axis=-1)
    face = 2 * axis + (np.take_along_axis(d, axis[:, None], 1)[:, 0] < 0)
    ma = np.abs(np.take_along_axis(d, axis[:, None], 1)[:, 0])
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    sc = np.select(
        [face == 0, face == 1, face == 2, face == 3, face == 4], [-z, z, x, x, x], default=-x
    )
    tc = np.select([face == 2, face == 3], [z, -z], default=-y)
    col = np.clip(((sc / ma + 1) / 2 * size).astype(int), 0, size - 1)
    row = np.clip(((tc / ma + 1) / 2 * size).astype(int), 0, size - 1)
    return face, row, col


def equirect_uv(d: np.ndarray) -> np.ndarray:
    """(u, v) of unit directions: u = 0.5 at -Z growing towards +X, v = 0 at +Y."""
    d = np.asarray(d, float)
    u = 0.5 + np.arctan2(d[..., 0], -d[..., 2]) / (2 * PI)
    v = np.arccos(np.clip(d[..., 1], -1.0, 1.0)) / PI
    return np.stack([u, v], axis=-1)


# --- equirect_to_cube.wgsl ------------------------------------------------------------------


def equirect_bilinear(image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear lookup between texel centres, wrapping u and clamping v."""
    h, w = image.shape[:2]
    p = uv * np.array([w, h]) - 0.5
    p0 = np.floor(p).astype(int)
    f = p - p0
    x0, x1 = p0[..., 0] % w, (p0[..., 0] + 1) % w
    y0, y1 = np.clip(p0[..., 1], 0, h - 1), np.clip(p0[..., 1] + 1, 0, h - 1)
    fx, fy = f[..., 0:1], f[..., 1:2]
    a = image[y0, x0] * (1 - fx) + image[y0, x1] * fx
    b = image[y1, x0] * (1 - fx) + image[y1, x1] * fx
    return a * (1 - fy) + b * fy


def equalize_rows(image: np.ndarray) -> np.ndarray:
    """Rows beyond 60 degrees of latitude averaged along u over 1 / cos(latitude) pixels: each
    texel is the exact mean of the piecewise-constant row over that window (overlap weights)."""
    h, w = image.shape[:2]
    out = image.astype(np.float64)
    for y in range(h):
        cos_lat = math.cos((0.5 - (y + 0.5) / h) * PI)
        if cos_lat >= 0.5:
            continue
        width = min(1.0 / max(cos_lat, 1.0 / w), float(w))
        for x in range(w):
            lo, hi = x + 0.5 - width / 2, x + 0.5 + width / 2
            ks = np.arange(math.floor(lo), math.ceil(hi))
            overlap = np.minimum(hi, ks + 1) - np.maximum(lo, ks)
            out[y, x] = overlap @ image[y, ks % w].astype(np.float64) / width
    return out


def equirect_to_cube(image: np.ndarray, size: int, supersample: int = 1) -> np.ndarray:
    """Mip 0 of the source cube (6, size, size, 3): the mean of supersample^2 evenly spaced
    taps per texel (a cube supersample times finer, box-reduced), from the map with its polar
    rows equalised."""
    s = supersample
    fine = equirect_bilinear(equalize_rows(image), equirect_uv(cube_directions(size * s)))
    return fine.reshape(6, size, s, size, s, -1).mean(axis=(2, 4))


# --- irradiance.wgsl / prefilter.wgsl: independent integrals over a cube ---------------------


def irradiance_integral(cube: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """E(n) = sum over texels of L max(0, n.l) dOmega (plain quadrature, not normalised)."""
    size = cube.shape[1]
    dirs = cube_directions(size).reshape(-1, 3)
    weight = np.tile(cube_texel_solid_angle(size).ravel(), 6)
    L = cube[..., :3].reshape(-1, 3)
    cos = np.maximum(normals.reshape(-1, 3) @ dirs.T, 0.0) * weight
    return (cos @ L).reshape(*normals.shape[:-1], 3)


def D_GGX(NoH: np.ndarray, a: float) -> np.ndarray:
    a2 = a * a
    f = (NoH * a2 - NoH) * NoH + 1.0
    return a2 / (PI * f * f)


def prefilter_integral(
    cube: np.ndarray, normals: np.ndarray, perceptual_roughness: float
) -> np.ndarray:
    """The prefiltered radiance with N = V = R as an integral over the sphere:
    int L(l) D(h) NoL dl / int D(h) NoL dl over NoL > 0, h = normalize(n + l)
    (the density of reflect(-n, h) for h ~ D NoH is D / 4 there)."""
    size = cube.shape[1]
    a = perceptual_roughness**2
    dirs = cube_directions(size).reshape(-1, 3)
    omega = np.tile(cube_texel_solid_angle(size).ravel(), 6)
    L = cube[..., :3].reshape(-1, 3)
    n = normals.reshape(-1, 3)
    NoL = n @ dirs.T
    h = n[:, None, :] + dirs[None, :, :]
    NoH = np.einsum("ik,ijk->ij", n, h) / np.maximum(np.linalg.norm(h, axis=-1), 1e-12)
    w = np.where(NoL > 0, D_GGX(np.clip(NoH, 0, 1), a) * NoL, 0.0) * omega
    out = (w @ L) / w.sum(axis=1, keepdims=True)
    return out.reshape(*normals.shape[:-1], 3)


# --- dfg_lut.wgsl: the split-sum LUT by quadrature in float64 --------------------------------


def V_SmithGGXCorrelated(NoV: np.ndarray, NoL: np.ndarray, a: float) -> np.ndarray:
    a2 = a * a
    GGXV = NoL * np.sqrt(NoV * NoV * (1.0 - a2) + a2)
    GGXL = NoV * np.sqrt(NoL * NoL * (1.0 - a2) + a2)
    return 0.5 / (GGXV + GGXL)


def G_SchlickGGX(NoX: np.ndarray, k: float) -> np.ndarray:
    return NoX / (NoX * (1.0 - k) + k)


def dfg_integrate(
    NoV: float, perceptual_roughness: float, n: int = 1024, m: int = 48
) -> np.ndarray:
    """(A, B) of the glTF lobe (height-correlated Smith) and of the seed lobe (separable Smith,
    k = a / 2): int f_spec NoL dl = F0 A + B for Schlick's F.

    Integrated over the GGX importance-sampling parameters (integrand / pdf): the polar one
    xi = 1 - u^2 by an n-point midpoint rule in u (the integrand / pdf grows like 1 / NoH as
    xi -> 1; the substitution cancels that), the azimuth by m-point Gauss-Legendre over exactly
    the arc where L = reflect(-V, H) is above the horizon, so what is sampled is smooth."""
    a = perceptual_roughness**2
    u = (np.arange(n) + 0.5) / n
    xi, dxi = 1.0 - u * u, 2.0 * u
    cos_h = np.sqrt((1.0 - xi) / (1.0 + (a * a - 1.0) * xi))
    sin_h = np.sqrt(np.maximum(1.0 - cos_h * cos_h, 0.0))
    sin_v = math.sqrt(1.0 - NoV * NoV)
    # NoL = 2 VoH NoH - NoV > 0  <=>  cos(phi) > c0.
    with np.errstate(divide="ignore", invalid="ignore"):
        c0 = (NoV / (2.0 * cos_h) - NoV * cos_h) / (sin_v * sin_h)
    c0 = np.where(sin_h * sin_v > 0, c0, np.where(cos_h > NoV / (2.0 * cos_h), -2.0, 2.0))
    phi0 = np.arccos(np.clip(c0, -1.0, 1.0))
    x, w = np.polynomial.legendre.leggauss(m)
    phi = phi0[:, None] * x[None, :]
    wphi = phi0[:, None] * w[None, :] / (2.0 * PI) * dxi[:, None]
    VoH = sin_v * sin_h[:, None] * np.cos(phi) + NoV * cos_h[:, None]
    NoH = np.broadcast_to(cos_h[:, None], phi.shape)
    NoL = np.maximum(2.0 * VoH * NoH - NoV, 0.0)
    Fc = (1.0 - VoH) ** 5
    gltf = V_SmithGGXCorrelated(NoV, NoL, a) * 4.0 * NoL * VoH / NoH
    k = a / 2.0
    seed = G_SchlickGGX(NoV, k) * G_SchlickGGX(NoL, k) * VoH / (NoH * NoV)
    out = []
    for g in (gltf, seed):
        out += [np.sum((1.0 - Fc) * g * wphi) / n, np.sum(Fc * g * wphi) / n]
    return np.array(out)


# --- ibl.wgsl -------------------------------------------------------------------------------


def F_SchlickRoughness(
    NoV: float, F0: np.ndarray, F90: float, perceptual_roughness: float
) -> np.ndarray:
    F0 = np.asarray(F0, float)
    return F0 + (np.maximum(F90 * (1.0 - perceptual_roughness), F0) - F0) * (1.0 - NoV) ** 5


def specular_albedo_ms(
    F0: np.ndarray, F90: float, A: float, B: float
) -> tuple[np.ndarray, np.ndarray]:
    F0 = np.asarray(F0, float)
    FssEss = F0 * A + F90 * B
    Ems = 1.0 - (A + B)
    Favg = F0 + (F90 - F0) / 21.0
    Fms = FssEss * Favg / (1.0 - Ems * Favg)
    return FssEss, Fms * Ems


def ibl_radiance_uniform(
    model: str, base_color: np.ndarray, metallic: float, NoV: float, roughness: float, L: float
) -> np.ndarray:
    """ibl_radiance of a surface in a constant environment of radiance L (prefiltered = L,
    irradiance = pi L), with the LUT from :func:`dfg_integrate`."""
    base = np.asarray(base_color, float)
    A, B, As, Bs = dfg_integrate(NoV, roughness)
    if model == "seed":
        F0 = 0.04 * (1 - metallic) + base * metallic
        F = F_SchlickRoughness(NoV, F0, 1.0, roughness)
        kD = (1.0 - F) * (1.0 - metallic)
        return L * (kD * base + F * As + Bs)
    if model == "gltf":
        da = 0.04 * A + B
        dielectric = base * (1 - da) + da
        metal = base * A + B
        return L * (dielectric * (1 - metallic) + metal * metallic)
    d_single, d_multiple = specular_albedo_ms(np.full(3, 0.04), 1.0, A, B)
    m_single, m_multiple = specular_albedo_ms(base, 1.0, A, B)
    dielectric = d_single + d_multiple + (1.0 - d_single - d_multiple) * base
    metal = m_single + m_multiple
    return L * (dielectric * (1 - metallic) + metal * metallic)


# --- sky.wgsl: single scattering by brute force in float64 -----------------------------------


def sky_radiance(
    d: np.ndarray, p: dict, view_steps: int = 1500, light_steps: int = 300
) -> np.ndarray:
    """Single-scattered radiance towards the observer from unit directions d (N, 3), marched in
    plain 3D geometry (midpoint rule, planet centre at the origin, observer on +Y), plus the
    Lambertian ground, for AtmosphereParams ``p`` (a dict of its fields)."""
    R, top = p["ground_radius"], p["top_radius"]
    o = np.array([0.0, R + p["observer_altitude"], 0.0])
    s = np.asarray(p["sun_direction"], float)

    def medium(P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        h = np.maximum(np.linalg.norm(P, axis=-1) - R, 0.0)[..., None]
        rd = np.exp(-h / p["rayleigh_scale_height"])
        md = np.exp(-h / p["mie_scale_height"])
        oz = np.maximum(0.0, 1.0 - np.abs(h - p["ozone_center"]) / p["ozone_half_width"])
        ray = np.asarray(p["rayleigh_scattering"]) * rd
        mie = np.asarray(p["mie_scattering"]) * md
        ext = (
            ray
            + mie
            + np.asarray(p["mie_absorption"]) * md
            + np.asarray(p["ozone_absorption"]) * oz
        )
        return ray, mie, ext

    def hit(P: np.ndarray, d: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
        b = np.sum(P * d, axis=-1)
        c = np.sum(P * P, axis=-1) - r * r
        disc = b * b - c
        return disc, -b - np.sqrt(np.maximum(disc, 0)), -b + np.sqrt(np.maximum(disc, 0))

    def sun_transmittance(P: np.ndarray) -> np.ndarray:
        disc, t_near, _ = hit(P, s, R)
        shadow = (disc >= 0) & (t_near > 0)
        _, _, t_top = hit(P, s, top)
        u = (np.arange(light_steps) + 0.5) / light_steps
        Q = P[..., None, :] + (t_top[..., None, None] * u[:, None]) * s
        depth = medium(Q)[2].sum(axis=-2) * (t_top / light_steps)[..., None]
        return np.where(shadow[..., None], 0.0, np.exp(-depth))

    out = []
    g = p["mie_g"]
    for dv in np.asarray(d, float):
        disc, t_near, _ = hit(o, dv, R)
        ground = disc >= 0 and t_near > 0
        t_max = t_near if ground else hit(o, dv, top)[2]
        dt = t_max / view_steps
        t = (np.arange(view_steps) + 0.5) * dt
        P = o + t[:, None] * dv
        ray, mie, ext = medium(P)
        nu = float(dv @ s)
        phase_r = 3.0 / (16 * PI) * (1 + nu * nu)
        phase_m = (
            3.0
            / (8 * PI)
            * (1 - g * g)
            / (2 + g * g)
            * (1 + nu * nu)
            / (1 + g * g - 2 * g * nu) ** 1.5
        )
        T_view = np.exp(-np.cumsum(ext * dt, axis=0) + ext * dt / 2)
        S = (ray * phase_r + mie * phase_m) * sun_transmittance(P) * p["sun_illuminance"]
        L = np.sum(T_view * S * dt, axis=0)
        if ground:
            Pg = o + t_max * dv
            mu_s = float(Pg @ s) / np.linalg.norm(Pg)
            T_all = np.exp(-np.sum(ext * dt, axis=0))
            E = p["sun_illuminance"] * sun_transmittance(Pg[None])[0] * max(mu_s, 0.0)
            L = L + T_all * np.asarray(p["ground_albedo"]) / PI * E
        out.append(L)
    return np.array(out)
