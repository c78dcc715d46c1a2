"""Float64 twins of shaders/lights.wgsl and shading.wgsl: KHR_lights_punctual lights and the
direct-lighting sum of a surface (names and argument order as the WGSL).

A light here is built from the scene's Light and its node's world matrix directly (cone angles,
not the packed scale/offset), so the twin also checks froxel's light packing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from froxel.scene.types import Light, LightType
from tests.reference import brdf as ref_brdf


@dataclass(frozen=True)
class PunctualLight:
    """A light in world space with KHR_lights_punctual parameters."""

    kind: LightType
    position: np.ndarray  # world space
    direction: np.ndarray  # unit vector the light travels along (its node's -Z)
    color: np.ndarray
    intensity: float  # candela (point, spot) or lux (directional)
    range: float | None
    inner_cone_angle: float
    outer_cone_angle: float
    cutoff_lux: float  # froxel's cut-off for lights without range

    @staticmethod
    def from_scene(light: Light, world: np.ndarray, cutoff_lux: float = 1e-4) -> PunctualLight:
        # KHR_lights_punctual: "the light's direction is defined as the 3-vector (0.0, 0.0, -1.0)"
        # in the node's frame, its position the node's translation.
        d = np.asarray(world, np.float64)[:3, :3] @ np.array([0.0, 0.0, -1.0])
        return PunctualLight(
            light.type,
            np.asarray(world, np.float64)[:3, 3].copy(),
            d / np.linalg.norm(d),
            np.asarray(light.color, np.float64),
            float(light.intensity),
            light.range if light.range and light.range > 0 else None,
            float(light.inner_cone_angle),
            float(light.outer_cone_angle),
            cutoff_lux,
        )

    @property
    def influence_radius(self) -> float:
        """docs/shading.md "Lights without range": where the brightest channel's illuminance of
        the inverse-square law equals the cut-off."""
        if self.kind == LightType.DIRECTIONAL:
            return math.inf
        if self.range is not None:
            return self.range
        if self.cutoff_lux <= 0.0:
            return math.inf
        return math.sqrt(self.intensity * float(np.max(self.color)) / self.cutoff_lux)


def distance_attenuation(
    distance2: np.ndarray, range: float | None, influence_radius: float
) -> np.ndarray:
    """KHR_lights_punctual "Range Property": the recommended window
    clamp(1 - (d / range)^4, 0, 1) / d^2. Without a range, froxel's inverse square minus the
    cut-off, 1 / d^2 - 1 / influence_radius^2, clamped at 0 (docs/shading.md)."""
    d = np.sqrt(np.asarray(distance2, np.float64))
    if range is not None:
        return np.clip(1.0 - (d / range) ** 4, 0.0, 1.0) / d**2
    return np.maximum(1.0 / d**2 - 1.0 / influence_radius**2, 0.0)


def spot_attenuation(light: PunctualLight, L: np.ndarray) -> np.ndarray:
    """KHR_lights_punctual "Inner and Outer Cone Angles": with cd the cosine between the spot's
    direction and the light-to-surface vector,
    t = saturate((cd - cos(outer)) / max(cos(inner) - cos(outer), 0.001)); attenuation t^2."""
    cd = -np.asarray(L, np.float64) @ light.direction
    cos_outer, cos_inner = math.cos(light.outer_cone_angle), math.cos(light.inner_cone_angle)
    t = np.clip((cd - cos_outer) / max(cos_inner - cos_outer, 0.001), 0.0, 1.0)
    return t * t


def sample_light(light: PunctualLight, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(L, illuminance) at world points P (..., 3): the unit vector towards the light and the
    illuminance in lux on a surface facing it (before the NoL cosine)."""
    P = np.asarray(P, np.float64)
    if light.kind == LightType.DIRECTIONAL:
        L = np.broadcast_to(-light.direction, P.shape).copy()
        E = np.broadcast_to(light.color * light.intensity, P.shape).copy()
        return L, E
    to_light = light.position - P
    d2 = np.einsum("...i,...i->...", to_light, to_light)
    L = to_light / np.sqrt(d2)[..., None]
    attenuation = distance_attenuation(d2, light.range, light.influence_radius)
    if light.kind == LightType.SPOT:
        attenuation = attenuation * spot_attenuation(light, L)
    return L, light.color * (light.intensity * attenuation)[..., None]


@dataclass
class SurfacePoints:
    """Shading inputs per point, arrays of shape (..., 3) or (...)."""

    P: np.ndarray
    N: np.ndarray
    V: np.ndarray
    base_color: np.ndarray
    metallic: np.ndarray
    perceptual_roughness: np.ndarray
    emissive: np.ndarray


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


def _normalize(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def shade(
    s: SurfacePoints,
    lights: Sequence[PunctualLight],
    *,
    model: str,
    diffuse_model: str,
    lut: np.ndarray,
) -> np.ndarray:
    """Exitant radiance: emission + sum over lights of f(V, L) E_light cos(theta_L), the
    rendering equation for delta lights. ``lut`` is the split-sum LUT (gltf-ms E_ss)."""
    N, V = _normalize(np.asarray(s.N, np.float64)), _normalize(np.asarray(s.V, np.float64))
    pr = np.clip(s.perceptual_roughness, ref_brdf.MIN_PERCEPTUAL_ROUGHNESS, 1.0)
    NoV = np.maximum(_dot(N, V), 1e-4)
    E_ss = ref_brdf.E_ss_from_lut(lut, NoV, pr)
    radiance = np.broadcast_to(np.asarray(s.emissive, np.float64), np.shape(s.P)).copy()
    for light in lights:
        L, E = sample_light(light, s.P)
        NoL = _dot(N, L)
        H = _normalize(V + L)
        NoH, VoH = np.clip(_dot(N, H), 0, 1), np.clip(_dot(V, H), 0, 1)
        f = ref_brdf.brdf(
            model,
            s.base_color,
            s.metallic,
            pr,
            NoV,
            np.maximum(NoL, 1e-6),
            NoH,
            VoH,
            VoH,
            E_ss,
            diffuse_model=diffuse_model,
        )
        lit = (NoL > 0.0)[..., None]
        radiance += np.where(lit, f * E * NoL[..., None], 0.0)
    return radiance
