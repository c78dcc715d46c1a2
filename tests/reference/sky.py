"""Float64 twins of the sky's integrals (shaders/sky*.wgsl, Hillaire 2020), discretised
independently of the GPU's: fine midpoint rules, a finer sphere of directions for the
multiple-scattering integral, and tables only where the GPU has LUTs (interpolated the same
way, bilinearly). Lengths in km; ``p`` is an AtmosphereParams record as a dict."""

from __future__ import annotations

import numpy as np

PI = np.pi


def medium(p: dict, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rayleigh scattering, Mie scattering and extinction (..., 3) per km at altitudes h."""
    h = np.maximum(np.asarray(h, float), 0.0)[..., None]
    rd = np.exp(-h / p["rayleigh_scale_height"])
    md = np.exp(-h / p["mie_scale_height"])
    oz = np.maximum(0.0, 1.0 - np.abs(h - p["ozone_center"]) / p["ozone_half_width"])
    rayleigh = np.asarray(p["rayleigh_scattering"], float) * rd
    mie = np.asarray(p["mie_scattering"], float) * md
    extinction = (
        rayleigh
        + mie
        + np.asarray(p["mie_absorption"], float) * md
        + np.asarray(p["ozone_absorption"], float) * oz
    )
    return rayleigh, mie, extinction


def altitude(p: dict, h: np.ndarray, mu: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Altitude after distance t along a ray from altitude h at zenith cosine mu."""
    r = p["ground_radius"] + h
    return np.sqrt(r * r + t * t + 2.0 * r * mu * t) - p["ground_radius"]


def distance_to_top(p: dict, h: np.ndarray, mu: np.ndarray) -> np.ndarray:
    r = p["ground_radius"] + h
    return -r * mu + np.sqrt(np.maximum(r * r * (mu * mu - 1.0) + p["top_radius"] ** 2, 0.0))


def distance_to_ground(p: dict, h: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """Distance to the ground, or -1 where the ray misses it."""
    r = p["ground_radius"] + h
    disc = r * r * (mu * mu - 1.0) + p["ground_radius"] ** 2
    t = -r * mu - np.sqrt(np.maximum(disc, 0.0))
    return np.where((mu < 0.0) & (disc >= 0.0), t, -1.0)


def transmittance(p: dict, h: np.ndarray, mu: np.ndarray, steps: int = 2000) -> np.ndarray:
    """exp(-optical depth) from altitude h along mu to the top (..., 3); 0 through the ground."""
    h, mu = np.broadcast_arrays(np.asarray(h, float), np.asarray(mu, float))
    length = distance_to_top(p, h, mu)
    u = (np.arange(steps) + 0.5) / steps
    t = length[..., None] * u
    depth = medium(p, altitude(p, h[..., None], mu[..., None], t))[2].sum(axis=-2)
    depth = depth * (length / steps)[..., None]
    blocked = distance_to_ground(p, h, mu) >= 0.0
    return np.where(blocked[..., None], 0.0, np.exp(-depth))


class TransmittanceTable:
    """Transmittance on a fine grid of altitude and x = sqrt((mu - mu_h) / (1 - mu_h)), mu_h
    the horizon's zenith cosine at that altitude (rays nearer the horizon change fastest),
    interpolated bilinearly: the twin of the LUT lookups (0 through the ground, like
    transmittance_to_top)."""

    def __init__(self, p: dict, n_h: int = 64, n_x: int = 257, steps: int = 1000) -> None:
        self.p = p
        self.top = p["top_radius"] - p["ground_radius"]
        self.h = np.linspace(0.0, self.top, n_h)
        self.x = np.linspace(0.0, 1.0, n_x)
        hh, xx = np.meshgrid(self.h, self.x, indexing="ij")
        mm = self._mu(hh, xx)
        length = distance_to_top(p, hh, mm)
        u = (np.arange(steps) + 0.5) / steps
        depth = np.zeros((*hh.shape, 3))
        for k in range(0, steps, 50):
            t = length[..., None] * u[k : k + 50]
            depth += medium(p, altitude(p, hh[..., None], mm[..., None], t))[2].sum(axis=-2)
        self.table = np.exp(-depth * (length / steps)[..., None])

    def _horizon(self, h: np.ndarray) -> np.ndarray:
        R = self.p["ground_radius"]
        return -np.sqrt(np.maximum(1.0 - (R / (R + h)) ** 2, 0.0))

    def _mu(self, h: np.ndarray, x: np.ndarray) -> np.ndarray:
        mu_h = self._horizon(h)
        return mu_h + (1.0 - mu_h) * x * x

    def __call__(self, h: np.ndarray, mu: np.ndarray) -> np.ndarray:
        h, mu = np.broadcast_arrays(np.asarray(h, float), np.asarray(mu, float))
        mu_h = self._horizon(h)
        x = np.sqrt(np.clip((mu - mu_h) / (1.0 - mu_h), 0.0, 1.0))
        fh = np.clip(h / self.top, 0.0, 1.0) * (len(self.h) - 1)
        fx = x * (len(self.x) - 1)
        i = np.minimum(fh.astype(int), len(self.h) - 2)
        j = np.minimum(fx.astype(int), len(self.x) - 2)
        a, b = (fh - i)[..., None], (fx - j)[..., None]
        t = self.table
        out = (t[i, j] * (1 - b) + t[i, j + 1] * b) * (1 - a)
        out += (t[i + 1, j] * (1 - b) + t[i + 1, j + 1] * b) * a
        blocked = distance_to_ground(self.p, h, mu) >= 0.0
        return np.where(blocked[..., None], 0.0, out)


def _scatter_march(
    p: dict, T: TransmittanceTable, h0: float, d: np.ndarray, sun: np.ndarray, steps: int
) -> tuple[np.ndarray, ...]:
    """Along rays from altitude h0 in directions d (N, 3) to the ground or the top: per
    sample, its step, transmittance from the start (midpoint), the medium and the sun's
    transmittance; and the rays' ground hits."""
    mu = d[:, 1]
    nu = d @ sun
    t_ground = distance_to_ground(p, np.full_like(mu, h0), mu)
    ground = t_ground >= 0.0
    t_max = np.where(ground, t_ground, distance_to_top(p, np.full_like(mu, h0), mu))
    dt = t_max / steps
    t = (np.arange(steps) + 0.5)[None, :] * dt[:, None]
    h = altitude(p, h0, mu[:, None], t)
    r0 = p["ground_radius"] + h0
    mu_s = np.clip((r0 * sun[1] + t * nu[:, None]) / (p["ground_radius"] + h), -1.0, 1.0)
    rayleigh, mie, ext = medium(p, h)
    optical = np.cumsum(ext * dt[:, None, None], axis=1) - ext * dt[:, None, None] / 2
    view_t = np.exp(-optical)
    sun_t = T(h, mu_s)
    end_t = np.exp(-(ext * dt[:, None, None]).sum(axis=1))
    mu_g = np.clip((r0 * sun[1] + t_ground * nu) / p["ground_radius"], -1.0, 1.0)
    return dt, view_t, rayleigh, mie, sun_t, h, mu_s, ground, end_t, mu_g, nu


def _sphere(n: int) -> np.ndarray:
    """n x n directions of equal solid angle (uniform in cos theta and phi)."""
    c = (np.arange(n) + 0.5) / n
    z = 1.0 - 2.0 * c
    phi = 2.0 * PI * c
    zz, pp = np.meshgrid(z, phi, indexing="ij")
    rxy = np.sqrt(1.0 - zz * zz)
    return np.stack([rxy * np.cos(pp), zz, rxy * np.sin(pp)], axis=-1).reshape(-1, 3)


def multiple_scattering(
    p: dict, T: TransmittanceTable, h: float, mu_s: float, directions: int = 16, steps: int = 64
) -> np.ndarray:
    """Hillaire 2020, eq. 5-9: Psi_ms = L2 / (1 - f_ms) at altitude h, sun zenith cosine
    mu_s, per unit sun illuminance (isotropic phase, the ground's albedo)."""
    sun = np.array([np.sqrt(max(1.0 - mu_s * mu_s, 0.0)), mu_s, 0.0])
    d = _sphere(directions)
    dt, view_t, rayleigh, mie, sun_t, _, _, ground, end_t, mu_g, _ = _scatter_march(
        p, T, h, d, sun, steps
    )
    phase = 1.0 / (4.0 * PI)
    scattering = (rayleigh + mie) * view_t * dt[:, None, None]
    l2 = (scattering * sun_t * phase).sum(axis=1)
    f = scattering.sum(axis=1)
    sun_g = T(np.zeros_like(mu_g), mu_g)
    albedo = np.asarray(p["ground_albedo"], float)
    l2 += np.where(
        ground[:, None], end_t * sun_g * np.maximum(mu_g, 0.0)[:, None] * albedo / PI, 0.0
    )
    # Mean over the sphere (4 pi / n times the isotropic phase 1 / 4 pi).
    L2 = l2.mean(axis=0)
    f_ms = f.mean(axis=0)
    return L2 / (1.0 - f_ms) * p["multiple_scattering"]


class MultipleScatteringTable:
    """Psi_ms on a grid of sun zenith cosines and altitudes (denser near the ground, where
    it changes fastest), interpolated bilinearly."""

    def __init__(self, p: dict, T: TransmittanceTable, size: tuple[int, int] = (33, 24)) -> None:
        self.p = p
        self.top = p["top_radius"] - p["ground_radius"]
        nx, ny = size
        self.mu_s = np.linspace(-1.0, 1.0, nx)
        self.y = np.linspace(0.0, 1.0, ny)  # altitude = top y^2
        self.table = np.array(
            [[multiple_scattering(p, T, self.top * y * y, m) for m in self.mu_s] for y in self.y]
        )

    def __call__(self, h: np.ndarray, mu_s: np.ndarray) -> np.ndarray:
        nx, ny = len(self.mu_s), len(self.y)
        x = (np.clip(np.asarray(mu_s), -1.0, 1.0) * 0.5 + 0.5) * (nx - 1)
        y = np.sqrt(np.clip(np.asarray(h) / self.top, 0.0, 1.0)) * (ny - 1)
        i = np.minimum(x.astype(int), nx - 2)
        j = np.minimum(y.astype(int), ny - 2)
        fx, fy = (x - i)[..., None], (y - j)[..., None]
        t = self.table
        return ((t[j, i] * (1 - fx) + t[j, i + 1] * fx) * (1 - fy)) + (
            (t[j + 1, i] * (1 - fx) + t[j + 1, i + 1] * fx) * fy
        )


def phase_rayleigh(nu: np.ndarray) -> np.ndarray:
    return 3.0 / (16.0 * PI) * (1.0 + nu * nu)


def phase_cornette_shanks(nu: np.ndarray, g: float) -> np.ndarray:
    k = 3.0 / (8.0 * PI) * (1.0 - g * g) / (2.0 + g * g)
    return k * (1.0 + nu * nu) / (1.0 + g * g - 2.0 * g * nu) ** 1.5


def sky_radiance(
    p: dict, T: TransmittanceTable, M: MultipleScatteringTable, d: np.ndarray, steps: int = 3000
) -> np.ndarray:
    """Radiance towards the observer from unit directions d (N, 3): single scattering of the
    sun plus sigma_s Psi_ms, and the sunlit Lambertian ground where a ray meets it."""
    sun = np.asarray(p["sun_direction"], float)
    dt, view_t, rayleigh, mie, sun_t, h, mu_s, ground, end_t, mu_g, nu = _scatter_march(
        p, T, p["observer_altitude"], np.asarray(d, float), sun, steps
    )
    pr = phase_rayleigh(nu)[:, None, None]
    pm = phase_cornette_shanks(nu, p["mie_g"])[:, None, None]
    scattered = (rayleigh * pr + mie * pm) * sun_t + (rayleigh + mie) * M(h, mu_s)
    L = (scattered * view_t * dt[:, None, None]).sum(axis=1)
    sun_g = T(np.zeros_like(mu_g), mu_g)
    albedo = np.asarray(p["ground_albedo"], float)
    L += np.where(ground[:, None], end_t * sun_g * np.maximum(mu_g, 0.0)[:, None] * albedo / PI, 0)
    return L * p["sun_illuminance"]


def sky_view_direction(u: np.ndarray, v: np.ndarray, sun: np.ndarray) -> np.ndarray:
    """The twin of sky_directions.wgsl sky_view_direction: (u, v) in [0, 1] (v = 0 at the
    zenith) -> unit directions, azimuth measured from the sun's."""
    horizontal = np.array([sun[0], 0.0, sun[2]])
    n = np.linalg.norm(horizontal)
    towards = horizontal / n if n > 1e-4 else np.array([1.0, 0.0, 0.0])
    side = np.cross([0.0, 1.0, 0.0], towards)
    azimuth = np.asarray(u) * PI
    s = 2.0 * (1.0 - np.asarray(v)) - 1.0
    elevation = np.sign(s) * s * s * 0.5 * PI
    hz = np.cos(azimuth)[..., None] * towards + np.sin(azimuth)[..., None] * side
    return np.cos(elevation)[..., None] * hz + np.sin(elevation)[..., None] * np.array([0, 1, 0])


def air_between(
    p: dict,
    T: TransmittanceTable,
    M: MultipleScatteringTable,
    d: np.ndarray,
    distance: float,
    steps: int = 2000,
) -> tuple[np.ndarray, np.ndarray]:
    """Aerial perspective along unit direction d from the observer to ``distance`` km: the
    in-scattered radiance (the sky radiance's integrand, cut there; no ground) and the
    transmittance (3,)."""
    sun = np.asarray(p["sun_direction"], float)
    d = np.asarray(d, float)
    h0 = p["observer_altitude"]
    mu, nu = d[1], float(d @ sun)
    dt = distance / steps
    t = (np.arange(steps) + 0.5) * dt
    h = np.maximum(altitude(p, h0, mu, t), 0.0)
    r0 = p["ground_radius"] + h0
    mu_s = np.clip((r0 * sun[1] + t * nu) / (p["ground_radius"] + h), -1.0, 1.0)
    rayleigh, mie, ext = medium(p, h)
    view_t = np.exp(-(np.cumsum(ext * dt, axis=0) - ext * dt / 2))
    scattered = (rayleigh * phase_rayleigh(nu) + mie * phase_cornette_shanks(nu, p["mie_g"])) * T(
        h, mu_s
    ) + (rayleigh + mie) * M(h, mu_s)
    radiance = (scattered * view_t * dt).sum(axis=0) * p["sun_illuminance"]
    return radiance, np.exp(-(ext * dt).sum(axis=0))
