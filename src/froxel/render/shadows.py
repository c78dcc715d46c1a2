"""Shadow policy: which lights get shadow maps, the views that cover them, where their maps go
in the atlas, and which maps must be drawn this frame (docs/shadows.md).

This module owns the policy as render/lighting.py owns the lights'. Per frame it turns the
packed lights, the instance table and the camera into a :class:`ShadowPlan`:

- **Directional lights** get cascades: the camera's depth range is split by the practical
  scheme (a ``split_lambda`` mix of logarithmic and uniform splits); each slice is covered by
  an orthographic view of its bounding sphere (whose size does not change as the camera turns)
  with its centre snapped to whole texels, so that static shadows do not shimmer.
- **Spot lights** get one perspective view (wide ones, like point lights, six), **point
  lights** six 90-degree cube faces; each view is one square tile in the atlas, its size chosen
  by the light's size on screen. At most ``budget`` local lights get maps, the most important
  by estimated screen contribution; the rest stay unshadowed.
- Each tile carries a signature of its light, view and the casters whose bounds meet the
  view (their transforms, flags and vertex versions: a new pose of a skinned or morphed mesh,
  or moved vertices): a tile drawn earlier with the same signature is kept. The views are
  culled again on the GPU when their tiles are drawn (render/passes/shadow_maps.py).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from froxel.gpu.layouts import CONSTANTS, SHADOW, SHADOW_VIEW
from froxel.render.scene_gpu.shadow_maps import ShadowMaps, TileKey
from froxel.render.view import View
from froxel.scene.camera import orthographic, perspective
from froxel.scene.types import Light, LightType

MAX_CASCADES = CONSTANTS["SHADOW_MAX_CASCADES"]
MAX_FILTER = CONSTANTS["SHADOW_MAX_FILTER_TEXELS"]
NONE = CONSTANTS["SHADOW_NONE"]
# Directional lights with cascades; any more stay unshadowed (with the budget's warning).
MAX_DIRECTIONAL = 4
# Spot cones wider than this are covered by six faces, like a point light.
WIDE_SPOT = math.radians(60.0)
# Cube faces in CUBE_FACE order (+X, -X, +Y, -Y, +Z, -Z): the axis each looks along, and its
# up vector (any perpendicular works: shading picks a face by the major axis and uses its
# matrix).
CUBE_FACES = (
    ((1, 0, 0), (0, 1, 0)),
    ((-1, 0, 0), (0, 1, 0)),
    ((0, 1, 0), (0, 0, 1)),
    ((0, -1, 0), (0, 0, -1)),
    ((0, 0, 1), (0, 1, 0)),
    ((0, 0, -1), (0, 1, 0)),
)
DEFAULT_CASCADE_RESOLUTION = 2048


def _pow2_ceil(n: float) -> int:
    return 1 << max(0, math.ceil(math.log2(max(n, 1.0))))


@dataclass(frozen=True)
class ShadowSettings:
    """How shadow maps are made and filtered (docs/shadows.md has the defaults' reasons)."""

    budget: int = 64  # point and spot lights with maps
    cascades: int = 4  # per directional light
    split_lambda: float = 0.75  # 0: uniform splits, 1: logarithmic
    # Texels across a cascade; None: twice the frame's larger side as a power of two, at most
    # 2048 (2048 from 1024 pixels up).
    cascade_resolution: int | None = None
    # Texels across the largest atlas tile (a spot map or a cube face); None: the cascade
    # resolution, at most 1024. Lights small on screen get tiles down to a sixteenth of it.
    local_resolution: int | None = None
    # The atlas holds at most this many MiB (depth32float); when the budget's lights want more,
    # every tile is halved until they fit.
    atlas_memory: int = 128
    max_distance: float | None = None  # where cascades end; None: the farthest scene point
    blend: float = 0.1  # fraction of each cascade's depth range blended into the next
    pcf: int = 3  # PCF grid width in taps (odd; 1 = one bilinear comparison)
    normal_bias: float = 1.0  # texels, along the receiver's normal
    depth_bias: float = 1.0  # texels, towards the light
    cache: bool = True  # keep maps whose light, view and casters did not change
    stabilize: bool = True  # snap cascades to whole texels (off only to study shimmer)

    def __post_init__(self) -> None:
        if not 0 <= self.budget <= 4096:
            raise ValueError(f"shadow budget must be in 0..4096, not {self.budget}")
        if not 1 <= self.cascades <= MAX_CASCADES:
            raise ValueError(f"cascades must be in 1..{MAX_CASCADES}, not {self.cascades}")
        if not 0.0 <= self.split_lambda <= 1.0:
            raise ValueError(f"split lambda must be in 0..1, not {self.split_lambda}")
        for name, value, top in (
            ("cascade resolution", self.cascade_resolution, 8192),
            ("local resolution", self.local_resolution, 2048),
        ):
            if value is not None and not (32 <= value <= top and value & (value - 1) == 0):
                raise ValueError(f"{name} must be a power of two in 32..{top}, not {value}")
        if not 1 <= self.atlas_memory <= 16384:
            raise ValueError(f"atlas memory must be 1..16384 MiB, not {self.atlas_memory}")
        if self.max_distance is not None and not (
            math.isfinite(self.max_distance) and self.max_distance > 0
        ):
            raise ValueError(f"max distance must be positive, not {self.max_distance}")
        if not 0.0 <= self.blend <= 0.5:
            raise ValueError(f"cascade blend must be in 0..0.5, not {self.blend}")
        if not (1 <= self.pcf <= 9 and self.pcf % 2 == 1):
            raise ValueError(f"PCF kernel must be odd, 1..9 taps wide, not {self.pcf}")
        for name, bias in (("normal bias", self.normal_bias), ("depth bias", self.depth_bias)):
            if not (math.isfinite(bias) and 0.0 <= bias <= 16.0):
                raise ValueError(f"{name} must be in 0..16 texels, not {bias}")

    def cascade_size(self, frame: tuple[int, int]) -> int:
        if self.cascade_resolution is not None:
            return self.cascade_resolution
        return min(DEFAULT_CASCADE_RESOLUTION, max(256, 2 * _pow2_ceil(max(frame))))

    def tile_size(self, frame: tuple[int, int]) -> int:
        """The largest atlas tile."""
        if self.local_resolution is not None:
            return self.local_resolution
        return min(1024, self.cascade_size(frame))

    @property
    def atlas_texels(self) -> int:
        return self.atlas_memory * (1 << 20) // 4


@dataclass
class ShadowTile:
    """One shadow view drawn into one square of a texture layer."""

    texture: str  # "cascades" or "atlas"
    layer: int
    x: int
    y: int
    size: int
    view: int  # index in ShadowPlan.views (the frame's view set holds it at 1 + view)
    signature: bytes

    @property
    def key(self) -> TileKey:
        return (self.texture, self.layer, self.x, self.y, self.size)


@dataclass
class ShadowLayer:
    """The tiles of one texture layer to draw this frame; ``whole``: one tile covers the layer
    (cleared by the render pass, not tile by tile)."""

    texture: str
    layer: int
    whole: bool
    tiles: list[ShadowTile]


@dataclass
class ShadowPlan:
    params: np.ndarray  # ShadowParams records, indexed by Light.shadow
    records: np.ndarray  # ShadowView records
    light_shadow: np.ndarray  # per packed light: its ShadowParams index or SHADOW_NONE
    views: list[View]  # the raster views, in record order
    tiles: list[ShadowTile]
    dropped: int  # lights that would cast but got no maps (beyond the budget)
    # Texture sizes the plan needs (0 layers or pages: none).
    cascade_size: int = 1
    cascade_layers: int = 0
    page_size: int = 1
    pages: int = 0
    shadowed: list[int] = field(default_factory=list)  # packed indices with maps

    @classmethod
    def empty(cls, lights: int) -> ShadowPlan:
        return cls(
            SHADOW.zeros(0), SHADOW_VIEW.zeros(0), np.full(lights, NONE, np.uint32), [], [], 0
        )


# --- geometry helpers --------------------------------------------------------------------------


def frustum_planes(view_proj: np.ndarray) -> np.ndarray:
    """(..., 6, 4) planes a with a . (x, 1) >= 0 inside, from (..., 4, 4) reversed-Z clip
    transforms (Gribb and Hartmann 2001, "Fast Extraction of Viewing Frustum Planes");
    normalised."""
    m = np.asarray(view_proj, np.float64)
    r = [m[..., i, :] for i in range(4)]
    planes = np.stack([r[3] + r[0], r[3] - r[0], r[3] + r[1], r[3] - r[1], r[2], r[3] - r[2]], -2)
    norms = np.linalg.norm(planes[..., :3], axis=-1, keepdims=True)
    return planes / np.where(norms > 0, norms, 1.0)


def boxes_near_sphere(lo: np.ndarray, hi: np.ndarray, center: np.ndarray, r: float) -> np.ndarray:
    nearest = np.clip(center, lo, hi)
    return np.sum((nearest - center) ** 2, axis=1) <= r * r


def _basis(forward: np.ndarray, up_hint: np.ndarray | None = None) -> np.ndarray:
    """A 3x3 rotation whose -Z column is ``forward``."""
    z = -forward / np.linalg.norm(forward)
    up = np.array([0.0, 1.0, 0.0]) if up_hint is None else np.asarray(up_hint, float)
    if abs(float(np.dot(up, z))) > 0.99:
        up = np.array([0.0, 0.0, 1.0])
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


# The cube faces' rotations, made once.
CUBE_BASES = tuple(_basis(np.array(f, float), np.array(u, float)) for f, u in CUBE_FACES)


def _pose(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rotation, position
    return m


_CORNER_BITS = np.array([[(c >> k) & 1 for k in range(3)] for c in range(8)], bool)


def _corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The 8 corners of boxes: (..., 3) bounds give (..., 8, 3)."""
    return np.where(_CORNER_BITS, hi[..., None, :], lo[..., None, :])


def practical_splits(near: float, far: float, count: int, lam: float) -> np.ndarray:
    """Zhang et al. 2006, "Parallel-split shadow maps", eq. 5: the split depths C_i = lam C_log
    + (1 - lam) C_uni for i = 1..count (C_count = far)."""
    i = np.arange(1, count + 1) / count
    return lam * near * (far / near) ** i + (1.0 - lam) * (near + (far - near) * i)


def slice_sphere(view: View, z1: float, z2: float) -> tuple[float, float]:
    """(distance along the view axis of the centre, radius) of the sphere around the camera
    frustum between view depths z1 and z2: it depends only on the projection and the depths,
    so it keeps its size as the camera turns and moves."""
    if view.orthographic:
        xmag, ymag = 1.0 / view.proj[0, 0], 1.0 / view.proj[1, 1]
        return (z1 + z2) / 2.0, math.sqrt(((z2 - z1) / 2.0) ** 2 + xmag**2 + ymag**2)
    t2 = (1.0 / view.proj[0, 0]) ** 2 + (1.0 / view.proj[1, 1]) ** 2
    c = (z1 + z2) * (1.0 + t2) / 2.0
    if c >= z2:  # a wide slice: the far rectangle's circle holds the near corners too
        return z2, max(z2 * math.sqrt(t2), math.sqrt((z2 - z1) ** 2 + z1 * z1 * t2))
    return c, math.sqrt((z2 - c) ** 2 + z2 * z2 * t2)


def _filter_margin(settings: ShadowSettings, soft: bool, size: int) -> int:
    """Texels kept around a view's useful area so that filter taps stay inside its tile."""
    reach = MAX_FILTER if soft else settings.pcf // 2 + 1
    return min(reach + 1, size // 8)


# --- the plan --------------------------------------------------------------------------------


def local_importance(camera: View, packed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Estimated screen contribution of each local light (0 when its influence sphere misses
    the view) and its sphere's radius on screen in pixels (the frame's larger side when the
    camera is inside it): about the light's illuminance at half its radius times the screen
    area it covers."""
    pos = packed["position"].astype(np.float64)
    radius = packed["influence_radius"].astype(np.float64)
    planes = frustum_planes(camera.proj @ camera.view_matrix)
    inside = np.all(pos @ planes[:, :3].T + planes[:, 3] >= -radius[:, None], axis=1)
    full = float(max(camera.width, camera.height))
    if camera.orthographic:
        px = radius * camera.proj[1, 1] * camera.height / 2.0
    else:
        d2 = np.sum((pos - camera.world[:3, 3]) ** 2, axis=1)
        behind = np.maximum(d2 - radius**2, 1e-12)
        px = np.where(
            d2 <= radius**2, full, radius / np.sqrt(behind) * camera.proj[1, 1] * camera.height / 2
        )
    px = np.minimum(px, full)
    peak = packed["intensity"] * packed["color"].max(axis=1)
    # The cone's solid angle over the sphere's, 2 pi (1 - cos(outer)) / 4 pi; spot_offset is
    # -cos(outer) spot_scale (KHR_lights_punctual).
    cos_outer = -packed["spot_offset"] / packed["spot_scale"]
    cone = np.where(packed["kind"] == CONSTANTS["LIGHT_SPOT"], (1.0 - cos_outer) / 2.0, 1.0)
    importance = peak / np.maximum(radius, 1e-6) ** 2 * px**2 * cone
    return np.where(inside & (radius > 0), importance, 0.0), px


class _Planner:
    def __init__(
        self,
        settings: ShadowSettings,
        camera: View,
        instances: np.ndarray,
        vertex_versions: np.ndarray,
        casters: np.ndarray,
        bounds: tuple[np.ndarray, np.ndarray],
    ) -> None:
        self.s, self.camera, self.instances = settings, camera, instances
        self.vertex_versions = vertex_versions
        self.lo = instances["bounds_min"].astype(np.float64)
        self.hi = instances["bounds_max"].astype(np.float64)
        self.scene_lo, self.scene_hi = (np.asarray(b, np.float64) for b in bounds)
        self.scene_size = float(np.linalg.norm(self.scene_hi - self.scene_lo))
        # Transparent surfaces (BLEND, transmission) cast no shadow maps (docs/transparency.md):
        # a map holds one opaque depth, and most of their light goes through.
        self.casts = casters
        self.views: list[View] = []
        self.rows: list[tuple[object, ...]] = []  # per view: the ShadowView fields but matrices
        self.tiles: list[ShadowTile] = []

    def add_views(
        self,
        views: Sequence[View],
        tiles: Sequence[TileKey],
        page: int,
        mask: np.ndarray,
        texel: Sequence[float],
    ) -> int:
        """Views drawn into ``tiles`` (of textures ``page`` texels wide) with the casters of
        ``mask`` that meet each view's frustum; returns the first one's index."""
        view_proj = np.stack([v.view_proj for v in views])
        planes = frustum_planes(view_proj)  # (V, 6, 4)
        n = planes[..., :3]
        # Each box's corner furthest inside each plane (Greene 1994): a box is culled when
        # that corner is outside some plane.
        corner = np.where(n[:, None] > 0, self.hi[None, :, None], self.lo[None, :, None])
        inside = np.all(np.einsum("vnpk,vpk->vnp", corner, n) + planes[:, None, :, 3] >= 0, axis=2)
        first = len(self.views)
        for view, tile, meets, size_texel in zip(views, tiles, inside, texel, strict=True):
            casters = mask & meets & self.casts
            idx = np.flatnonzero(casters)
            h = hashlib.blake2b(repr(tile).encode(), digest_size=16)
            h.update(np.asarray(view.view_proj, np.float32).tobytes())
            h.update(idx.astype(np.uint32).tobytes())
            h.update(self.instances["model"][idx].tobytes())
            h.update(self.instances["flags"][idx].tobytes())
            h.update(self.vertex_versions[idx].tobytes())
            texture, layer, x, y, size = tile
            self.tiles.append(ShadowTile(texture, layer, x, y, size, len(self.views), h.digest()))
            self.views.append(view)
            self.rows.append(
                (
                    (x / page, y / page, size / page, size / page),
                    layer,
                    CONSTANTS["SHADOW_IN_CASCADES" if texture == "cascades" else "SHADOW_IN_ATLAS"],
                    size,
                    size_texel,
                    view.near,
                    0.0 if view.far is None else view.far,
                    int(view.orthographic),
                )
            )
        return first

    def records(self) -> np.ndarray:
        """The ShadowView records of every view added."""
        out = SHADOW_VIEW.zeros(len(self.views))
        if not self.views:
            return out
        view_proj = np.stack([v.view_proj for v in self.views])
        out["view_proj"] = np.swapaxes(view_proj, 1, 2).astype(np.float32)
        out["inv_view_proj"] = np.swapaxes(np.linalg.inv(view_proj), 1, 2).astype(np.float32)
        for name, column in zip(
            ("rect", "layer", "texture", "resolution", "texel", "near", "far", "orthographic"),
            zip(*self.rows, strict=True),
            strict=True,
        ):
            out[name] = column
        return out

    # --- directional ---------------------------------------------------------------------
    def cascade_range(self) -> tuple[float, float, bool] | None:
        """(near, far, cut) of the cascades: the camera's near plane to its farthest visible
        scene point; ``cut`` when max_distance ends them before the scene does."""
        cam = self.camera
        corners = _corners(self.scene_lo, self.scene_hi)
        depth = -(np.c_[corners, np.ones(8)] @ cam.view_matrix.T)[:, 2]
        near = max(cam.near, 1e-4)
        far = float(depth.max())
        if cam.far is not None:
            far = min(far, cam.far)
        cut = self.s.max_distance is not None and self.s.max_distance < far
        if self.s.max_distance is not None:
            far = min(far, self.s.max_distance)
        if far <= near * 1.001:
            return None
        # Quantised up (8 steps an octave): a moving camera keeps the same splits, and so the
        # same cascade sizes, until the scene's depth range changes by a step.
        far = 2.0 ** (math.ceil(8.0 * math.log2(far)) / 8.0)
        return near, far, cut

    def directional(
        self, direction: np.ndarray, soft: bool, first_layer: int, size: int
    ) -> tuple[int, np.ndarray, bool] | None:
        span = self.cascade_range()
        if span is None:
            return None
        near, far, cut = span
        splits = practical_splits(near, far, self.s.cascades, self.s.split_lambda)
        rot = _basis(direction)
        cam = self.camera
        ls_corners = _corners(self.scene_lo, self.scene_hi) @ rot
        pad = 0.01 * max(self.scene_size, 1e-3)
        top = float(ls_corners[:, 2].max()) + pad
        depth = top - float(ls_corners[:, 2].min()) + pad
        inst = _corners(self.lo, self.hi) @ rot  # (N, 8, 3) in light space
        margin = _filter_margin(self.s, soft, size)
        first = len(self.views)
        z1 = near
        for i, z2 in enumerate(splits):
            c, r = slice_sphere(cam, z1, float(z2))
            r *= size / (size - 2.0 * margin)
            texel = 2.0 * r / size
            center = rot.T @ (cam.world[:3, :3] @ np.array([0.0, 0.0, -c]) + cam.world[:3, 3])
            if self.s.stabilize:
                center[:2] = np.floor(center[:2] / texel) * texel
            eye = rot @ np.array([center[0], center[1], top])
            view = View(
                world=_pose(rot, eye),
                proj=orthographic(r, r, 0.0, depth),
                width=size,
                height=size,
                near=0.0,
                far=depth,
                orthographic=True,
            )
            # Casters over this slice's sphere: their light-space box meets it sideways and
            # reaches down to its bottom.
            mask = (
                np.all(inst[:, :, :2].max(axis=1) >= center[:2] - r, axis=1)
                & np.all(inst[:, :, :2].min(axis=1) <= center[:2] + r, axis=1)
                & (inst[:, :, 2].max(axis=1) >= center[2] - r)
            )
            self.add_views([view], [("cascades", first_layer + i, 0, 0, size)], size, mask, [texel])
            z1 = float(z2)
        return first, splits, cut

    # --- local -----------------------------------------------------------------------------
    def local(
        self,
        position: np.ndarray,
        bases: Sequence[np.ndarray],
        tan_half: float,
        radius: float,
        tiles: Sequence[tuple[int, int, int, int]],
        page: int,
    ) -> int:
        near = max(1e-4, 0.005 * min(radius, self.scene_size))
        mask = boxes_near_sphere(self.lo, self.hi, position, radius)
        proj = perspective(2.0 * math.atan(tan_half), 1.0, near, None)
        views = [
            View(world=_pose(b, position), proj=proj, width=t[3], height=t[3], near=near)
            for b, t in zip(bases, tiles, strict=True)
        ]
        keys = [("atlas", *t) for t in tiles]
        return self.add_views(views, keys, page, mask, [2.0 * tan_half / t[3] for t in tiles])


def atlas_tile_sizes(
    texels: Sequence[float], views: Sequence[int], smallest: int, largest: int, capacity: int
) -> list[int]:
    """Tile sizes of local lights: the texels across a view that give its receivers about one
    texel per pixel (``texels``: the light's diameter on screen times the tangent of the view's
    half angle), as powers of two between ``smallest`` and ``largest``; halved all together
    while the tiles (``views`` per light) need more than ``capacity`` texels."""
    sizes = [int(np.clip(_pow2_ceil(t), smallest, largest)) for t in texels]
    while sum(s * s * n for s, n in zip(sizes, views, strict=True)) > capacity and any(
        s > smallest for s in sizes
    ):
        sizes = [max(smallest, s // 2) for s in sizes]
    return sizes


def _morton_decode(code: int) -> tuple[int, int]:
    x = y = 0
    for bit in range(16):
        x |= ((code >> (2 * bit)) & 1) << bit
        y |= ((code >> (2 * bit + 1)) & 1) << bit
    return x, y


def pack_tiles(sizes: Sequence[int], page: int, unit: int) -> list[tuple[int, int, int]]:
    """(page, x, y) of square power-of-two tiles, largest first, placed along a Z-order curve
    of ``unit`` cells: an aligned square of k x k cells is k^2 consecutive codes, so tiles
    sorted by size never overlap and leave no gaps."""
    cells = (page // unit) ** 2
    out: list[tuple[int, int, int]] = [(0, 0, 0)] * len(sizes)
    layer, cursor = 0, 0
    for i in sorted(range(len(sizes)), key=lambda i: -sizes[i]):
        k2 = (sizes[i] // unit) ** 2
        cursor = -(-cursor // k2) * k2
        if cursor + k2 > cells:
            layer, cursor = layer + 1, 0
        x, y = _morton_decode(cursor)
        out[i] = (layer, x * unit, y * unit)
        cursor += k2
    return out


def plan_shadows(
    settings: ShadowSettings,
    camera: View,
    lights: Sequence[Light],
    packed: np.ndarray,
    instances: np.ndarray,
    vertex_versions: np.ndarray,
    casters: np.ndarray,
    bounds: tuple[np.ndarray, np.ndarray] | None,
) -> ShadowPlan:
    """Every shadow view of a frame (see the module docstring). ``lights`` and ``packed`` are
    in GPU order (render/lighting.py); ``vertex_versions`` (one integer per instance) changes
    when an instance's vertices do; ``casters`` says which instances the maps draw
    (InstanceTable.casters)."""
    plan = ShadowPlan.empty(len(packed))
    if bounds is None or not len(packed):
        return plan
    planner = _Planner(settings, camera, instances, vertex_versions, casters, bounds)
    frame = (camera.width, camera.height)
    cascade_size = settings.cascade_size(frame)
    kinds = packed["kind"]
    directional = [
        int(i)
        for i in np.flatnonzero(kinds == CONSTANTS["LIGHT_DIRECTIONAL"])
        if lights[int(i)].casts_shadows and packed["intensity"][i] > 0
    ]
    local = np.flatnonzero(kinds != CONSTANTS["LIGHT_DIRECTIONAL"])
    importance, px = local_importance(camera, packed[local])
    casts = np.array([lights[int(i)].casts_shadows for i in local], dtype=np.bool_)
    order = np.argsort(-importance, kind="stable")
    casting = order[(importance[order] > 0) & casts[order]]
    chosen = [int(k) for k in casting[: settings.budget]]
    plan.dropped = len(casting) - len(chosen) + max(0, len(directional) - MAX_DIRECTIONAL)
    directional = directional[:MAX_DIRECTIONAL]

    largest = settings.tile_size(frame)
    smallest = min(largest, max(32, largest // 16))
    page = 4 * largest
    spots, faces = [], []
    for k in chosen:
        light = lights[int(local[k])]
        spot = light.type == LightType.SPOT and light.outer_cone_angle <= WIDE_SPOT
        spots.append(2.0 * px[k] * (math.tan(light.outer_cone_angle) if spot else 1.0))
        faces.append(1 if spot else 6)
    spots = atlas_tile_sizes(spots, faces, smallest, largest, settings.atlas_texels)
    sizes = [s for s, n in zip(spots, faces, strict=True) for _ in range(n)]
    placed = pack_tiles(sizes, page, smallest)

    params: list[np.ndarray] = []

    def record(kind: str, first: int, count: int, light_index: int) -> None:
        light = lights[light_index]
        p = SHADOW.zeros()
        p["kind"] = CONSTANTS[kind]
        p["first_view"] = first
        p["view_count"] = count
        p["kernel"] = settings.pcf
        p["normal_bias"] = settings.normal_bias
        p["depth_bias"] = settings.depth_bias
        radius = light.source_radius if math.isfinite(light.source_radius) else 0.0
        if light.type == LightType.DIRECTIONAL:
            radius = math.tan(min(max(radius, 0.0), 0.5))
        p["source_radius"] = max(radius, 0.0)
        p["blend"] = settings.blend
        plan.light_shadow[light_index] = len(params)
        plan.shadowed.append(int(light_index))
        params.append(p)

    layers = 0
    for i in directional:
        soft = lights[i].source_radius > 0
        made = planner.directional(
            packed["direction"][i].astype(np.float64), soft, layers, cascade_size
        )
        if made is None:
            continue
        first, splits, cut = made
        record("SHADOW_CASCADES", first, settings.cascades, int(i))
        params[-1]["splits"][: len(splits)] = splits
        if not cut:
            # Every visible point is inside the last cascade: it does not fade out.
            params[-1]["splits"][len(splits) - 1] = 3.0e38
        layers += settings.cascades
    at = 0
    for k, size, n in zip(chosen, spots, faces, strict=True):
        i = int(local[k])
        light = lights[i]
        soft = light.source_radius > 0
        spot = n == 1
        margin = _filter_margin(settings, soft, size)
        shrink = 1.0 - 2.0 * margin / size
        tan_half = (math.tan(light.outer_cone_angle) if spot else 1.0) / shrink
        position = packed["position"][i].astype(np.float64)
        bases = [_basis(packed["direction"][i].astype(np.float64))] if spot else CUBE_BASES
        tiles = [(*placed[at + f], size) for f in range(n)]
        first = planner.local(
            position, bases, tan_half, float(packed["influence_radius"][i]), tiles, page
        )
        record("SHADOW_SPOT" if spot else "SHADOW_CUBE", first, n, int(i))
        at += n
    plan.params = np.stack(params) if params else SHADOW.zeros(0)
    plan.records = planner.records()
    plan.views = planner.views
    plan.tiles = planner.tiles
    plan.cascade_size = cascade_size
    plan.cascade_layers = layers
    plan.page_size = page
    plan.pages = (max(p for p, _, _ in placed) + 1) if placed else 0
    return plan


def _overlap(a: TileKey, b: TileKey) -> bool:
    (ta, la, xa, ya, sa), (tb, lb, xb, yb, sb) = a, b
    return ta == tb and la == lb and xa < xb + sb and xb < xa + sa and ya < yb + sb and yb < ya + sa


def layers_to_draw(plan: ShadowPlan, maps: ShadowMaps, cache: bool) -> list[ShadowLayer]:
    """The plan's tiles grouped by texture layer, without those whose signature matches what
    the tile already holds (with ``cache``); records the new signatures in ``maps``, and
    forgets those of the tiles a drawn one overwrites."""
    layers: dict[tuple[str, int], ShadowLayer] = {}
    for tile in plan.tiles:
        if cache and maps.signatures.get(tile.key) == tile.signature:
            continue
        for key in [k for k in maps.signatures if k != tile.key and _overlap(k, tile.key)]:
            del maps.signatures[key]
        maps.signatures[tile.key] = tile.signature
        size = maps.cascade_size if tile.texture == "cascades" else maps.page_size
        layer = layers.setdefault(
            (tile.texture, tile.layer),
            ShadowLayer(tile.texture, tile.layer, tile.size == size, []),
        )
        layer.tiles.append(tile)
    return list(layers.values())
