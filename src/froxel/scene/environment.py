"""The light that surrounds a scene: an equirectangular HDR map, a procedural sky, a constant
radiance, or nothing; and what is drawn behind the scene (docs/ibl.md).

Pure data and CPU code, no GPU. Conventions (glTF: +Y up, right handed):

- Equirectangular maps: ``u = 0.5`` looks down -Z (where a default glTF camera looks), ``u``
  grows towards +X (to the right of that view), ``u = 0 = 1`` is +Z; ``v = 0`` is +Y (up),
  ``v = 0.5`` the horizon, ``v = 1`` is -Y. See :func:`equirect_direction`.
- Compass for the sky: north is -Z, east is +X; azimuths are degrees clockwise from north.
- Radiance is in the same units as light output (a directional light's lux): ``uniform:1,1,1``
  is radiance 1 from every direction, so irradiance is pi.
"""

from __future__ import annotations

import hashlib
import math
import os
import re
import stat
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np

from froxel.errors import AssetError, AssetWarning, UnsupportedError

EnvironmentKind = Literal["file", "image", "sky", "uniform", "none"]
BackgroundMode = Literal["env", "color", "transparent"]

# Largest finite float16 (cube maps on adapters that cannot filter float32, LUTs).
HALF_MAX = 65504.0
# The brightest radiance froxel keeps: far above any physical source (the sun's disk is about
# 2e9 cd/m^2), and low enough that float32 sums of a map's texels cannot overflow.
MAX_RADIANCE = 1.0e20


# --- equirectangular mapping ----------------------------------------------------------------
def equirect_direction(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit directions (..., 3) of equirect coordinates (u right, v down, both in [0, 1])."""
    phi = (np.asarray(u, float) - 0.5) * 2.0 * np.pi
    theta = np.asarray(v, float) * np.pi
    s = np.sin(theta)
    return np.stack([s * np.sin(phi), np.cos(theta), -s * np.cos(phi)], axis=-1)


def direction_equirect(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of :func:`equirect_direction`: (u, v) of unit directions (..., 3)."""
    d = np.asarray(d, float)
    u = 0.5 + np.arctan2(d[..., 0], -d[..., 2]) / (2.0 * np.pi)
    v = np.arccos(np.clip(d[..., 1], -1.0, 1.0)) / np.pi
    return u, v


def rotation_y(degrees: float) -> np.ndarray:
    """3x3 rotation by ``degrees`` about +Y (right-hand rule: +X turns towards -Z)."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def compass_direction(elevation_deg: float, azimuth_deg: float) -> np.ndarray:
    """Unit vector towards a point ``elevation`` above the horizon, ``azimuth`` clockwise from
    north (-Z) towards east (+X)."""
    el, az = math.radians(elevation_deg), math.radians(azimuth_deg)
    return np.array([math.cos(el) * math.sin(az), math.sin(el), -math.cos(el) * math.cos(az)])


# --- HDR image files ------------------------------------------------------------------------
# Largest map read, in pixels (16384 x 8192: 1.5 GiB as float32 RGB at full size; with a
# ``max_width`` the decoders reduce while reading, so a GPU's 8192 limit needs a quarter of it).
MAX_ENV_PIXELS = 1 << 27
MAX_ENV_FILE_BYTES = 1 << 30
_CHUNK_ROWS = 256  # rows checked and clipped at a time: no full-size temporaries
_BAND_SCANLINES = 64  # RGBE scanlines decoded before converting them to float32


def load_equirect(path: str | Path, max_width: int | None = None) -> np.ndarray:
    """An equirectangular HDR map as float32 linear RGB (H, W, 3), row 0 at the top.

    Radiance ``.hdr`` (RGBE) and OpenEXR ``.exr``. With ``max_width``, a wider map is reduced
    by 2x2 box filtering (while decoding, for .hdr) until it fits. Negative values (lossy EXR
    codecs make them) become 0 and values beyond MAX_RADIANCE are clipped to it, with a
    warning; a broken, truncated, oversized or non-2:1 file raises :class:`AssetError`
    naming it. Peak memory is about the result plus a few scanlines (.hdr), or the file's
    pixels as the OpenEXR library reads them (.exr).
    """
    p = Path(path)
    if not p.is_file():
        raise AssetError("not a regular file" if p.exists() else "no such environment file", path=p)
    suffix = p.suffix.lower()
    if suffix == ".hdr":
        rgb = read_rgbe(p, max_width)
    elif suffix == ".exr":
        rgb = read_exr(p, max_width)
    else:
        raise UnsupportedError("environment maps must be .hdr (Radiance RGBE) or .exr", path=p)
    h, w = rgb.shape[:2]
    if h < 1 or abs(w / h - 2.0) > 0.02:
        raise UnsupportedError(f"expected an equirectangular (2:1) panorama, got {w}x{h}", path=p)
    _sanitize(rgb, p)
    return rgb


def _sanitize(rgb: np.ndarray, path: Path) -> None:
    """Refuse NaN, set negative values to 0 and clip to MAX_RADIANCE, in place."""
    clipped = 0
    for y in range(0, rgb.shape[0], _CHUNK_ROWS):
        rows = rgb[y : y + _CHUNK_ROWS]
        if np.isnan(rows).any():
            raise AssetError("image holds NaN values", path=path)
        clipped += int(np.count_nonzero(rows > MAX_RADIANCE))
        np.clip(rows, 0.0, MAX_RADIANCE, out=rows)
    if clipped:
        warnings.warn(
            AssetWarning(f"{path}: {clipped} values brighter than {MAX_RADIANCE:g} were clipped"),
            stacklevel=3,
        )


def reduction(width: int, max_width: int | None) -> int:
    """The power of two a map ``width`` wide is divided by to fit ``max_width``."""
    factor = 1
    while max_width is not None and width // factor > max_width:
        factor *= 2
    return factor


def halve_to_width(pixels: np.ndarray, max_width: int | None) -> np.ndarray:
    """Box-filter (H, W, 3) float32 down by powers of two until it is at most ``max_width``
    wide; odd rows and columns at the edge are dropped."""
    out = np.asarray(pixels, dtype=np.float32)
    f = reduction(out.shape[1], max_width)
    if f == 1:
        return out
    h, w = out.shape[0] // f, out.shape[1] // f
    reduced = np.empty((h, w, 3), np.float32)
    step = max(1, _CHUNK_ROWS // f)
    for y in range(0, h, step):
        n = min(step, h - y)
        block = out[y * f : (y + n) * f, : w * f]
        reduced[y : y + n] = block.reshape(n, f, w, f, 3).mean(axis=(1, 3))
    return reduced


def read_asset_file(path: Path, max_bytes: int = MAX_ENV_FILE_BYTES) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``, opened non-blocking (a FIFO named
    like a map or LUT must not hang)."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise AssetError(f"cannot open: {exc.strerror}", path=path) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise AssetError("not a regular file", path=path)
        if info.st_size > max_bytes:
            raise AssetError(f"file is {info.st_size} bytes; the limit is {max_bytes}", path=path)
        with os.fdopen(os.dup(fd), "rb") as f:
            # One byte more than it said tells a file that grew (read(n) allocates n bytes).
            data = f.read(info.st_size + 1)
    except OSError as exc:
        raise AssetError(f"cannot read: {exc.strerror}", path=path) from None
    finally:
        os.close(fd)
    if len(data) > info.st_size:
        raise AssetError("file grew while it was read", path=path)
    return data


def _check_pixels(width: int, height: int, path: Path, offset: int | None = None) -> None:
    if width * height > MAX_ENV_PIXELS:
        raise AssetError(
            f"map is {width}x{height} = {width * height} pixels; the limit is {MAX_ENV_PIXELS}",
            path=path,
            offset=offset,
        )


def read_exr(path: Path, max_width: int | None = None) -> np.ndarray:
    """RGB of an OpenEXR file (channels RGB, RGBA, R/G/B or luminance Y) via OpenEXR 3; the
    size in the header is checked before any pixel is read."""
    import OpenEXR

    try:
        with OpenEXR.File(str(path), header_only=True) as f:
            lo, hi = f.header()["dataWindow"]
        _check_pixels(int(hi[0]) - int(lo[0]) + 1, int(hi[1]) - int(lo[1]) + 1, path)
        with OpenEXR.File(str(path)) as f:
            channels = f.channels()
            if "RGB" in channels or "RGBA" in channels:
                pixels = np.asarray(channels.get("RGB", channels.get("RGBA")).pixels)[..., :3]
            elif all(c in channels for c in "RGB"):
                pixels = np.stack([np.asarray(channels[c].pixels) for c in "RGB"], axis=-1)
            elif "Y" in channels:
                pixels = np.repeat(np.asarray(channels["Y"].pixels)[..., None], 3, axis=-1)
            else:
                names = ", ".join(sorted(channels)) or "none"
                raise UnsupportedError(f"no RGB or Y channels (has {names})", path=path)
            rgb = np.asarray(pixels, dtype=np.float32)
    except (RuntimeError, ValueError, OSError, KeyError, TypeError) as exc:
        raise AssetError(f"cannot read OpenEXR image: {exc}", path=path) from exc
    if rgb.ndim != 3:
        raise AssetError(f"unexpected OpenEXR pixel array of shape {rgb.shape}", path=path)
    return halve_to_width(rgb, max_width)


_RESOLUTION = re.compile(rb"^([-+])([XY]) (\d+) ([-+])([XY]) (\d+)$")


def read_rgbe(path: Path, max_width: int | None = None) -> np.ndarray:
    """Decode a Radiance RGBE (.hdr) file: header, then flat, old-RLE or new-RLE scanlines.

    Written here rather than taken from a library: Pillow has no Radiance reader, imageio's
    needs FreeImage (a binary downloaded at run time), and OpenCV or imagecodecs would add tens
    of MB for one small format. Being ours, it is strict and reports the byte where a file
    goes wrong (Ward, "Real Pixels", Graphics Gems II, and Radiance's color.c). Scanlines are
    decoded a few at a time straight into the float32 result (reduced to ``max_width``).
    """
    data = read_asset_file(path)
    if not data.startswith(b"#?"):
        raise AssetError("not a Radiance HDR file (no '#?' signature)", path=path, offset=0)
    pos, exposure = 0, 1.0
    while True:
        end = data.find(b"\n", pos)
        if end < 0:
            raise AssetError("truncated header (no resolution line)", path=path, offset=pos)
        line = data[pos:end].strip()
        at, pos = pos, end + 1
        if not line:
            break
        if line.startswith(b"FORMAT="):
            fmt = line[7:].decode("latin-1")
            if fmt != "32-bit_rle_rgbe":
                raise UnsupportedError(f"pixel format {fmt!r} (only RGBE)", path=path)
        elif line.startswith(b"EXPOSURE="):
            try:
                value = float(line[9:])
            except ValueError:
                value = math.nan
            if not (math.isfinite(value) and value > 0.0):
                raise AssetError(
                    f"EXPOSURE must be a positive number, not {line[9:].decode('latin-1')!r}",
                    path=path,
                    offset=at,
                )
            exposure *= value
    if not (math.isfinite(exposure) and exposure > 0.0):
        raise AssetError("the EXPOSURE lines multiply to 0 or infinity", path=path)
    end = data.find(b"\n", pos)
    m = _RESOLUTION.match(data[pos : end if end >= 0 else len(data)].strip())
    if m is None or m.group(2) == m.group(5):
        raise AssetError("bad resolution line", path=path, offset=pos)
    resolution_at, pos = pos, end + 1
    lines, length = int(m.group(3)), int(m.group(6))
    if not (0 < lines <= 65536 and 0 < length <= 65536):
        raise AssetError(f"implausible size {length}x{lines}", path=path, offset=resolution_at)
    rows_major = m.group(2) == b"Y"  # scanlines are rows (else columns: the transpose)
    width, height = (length, lines) if rows_major else (lines, length)
    _check_pixels(width, height, path, resolution_at)
    # "-Y H +X W" is top-to-bottom, left-to-right; "+Y" flips the rows, "-X" the columns.
    y_sign, x_sign = (m.group(1), m.group(4)) if rows_major else (m.group(4), m.group(1))
    along_flip, across_flip = (x_sign == b"-", y_sign == b"+")
    if not rows_major:
        along_flip, across_flip = across_flip, along_flip
    f = reduction(width, max_width)
    out = np.empty((height // f, width // f, 3), np.float32)
    kept = lines // f  # output lines; a last partial group is read (checked), not kept
    raw = np.frombuffer(data, dtype=np.uint8)
    band = max(1, _BAND_SCANLINES // f)  # output lines decoded and converted together
    block = np.empty((band * f, length, 4), dtype=np.uint8)
    scale = np.float32(1.0 / exposure)
    for first in range(0, (lines + f - 1) // f, band):
        count = min(band, kept - first) if first < kept else 0
        for k in range(min(band * f, lines - first * f)):
            pos = _read_scanline(raw, pos, block[k], path, first * f + k, data)
        if count <= 0:
            continue
        decoded = _decode_block(block[: count * f], f) * scale  # (count, length // f, 3)
        if along_flip:
            decoded = decoded[:, ::-1]
        if across_flip:
            # Output line g of the stored order is kept - 1 - g of the image.
            decoded = decoded[::-1]
            start = kept - first - count
        else:
            start = first
        if rows_major:
            out[start : start + count] = decoded
        else:
            out[:, start : start + count] = decoded.transpose(1, 0, 2)
    return out


# Radiance's decoding, (m + 0.5) 2^(e - 136), as two 256-entry tables (e = 0 is black).
_RGBE_MANTISSA = np.arange(256, dtype=np.float32) + np.float32(0.5)
_RGBE_EXPONENT = np.where(
    np.arange(256) > 0, np.ldexp(np.float32(1.0), np.arange(256, dtype=np.int32) - 136), 0.0
).astype(np.float32)


def _decode_block(block: np.ndarray, f: int) -> np.ndarray:
    """RGBE scanlines (k f, L, 4) -> float32 lines (k, L // f, 3), each f x f box filtered."""
    rgb = _RGBE_MANTISSA[block[..., :3]]
    rgb *= _RGBE_EXPONENT[block[..., 3]][..., None]
    if f == 1:
        return rgb
    k, n = rgb.shape[0] // f, rgb.shape[1] // f
    # Sum the f scanlines of each group, then f neighbours along them.
    lines = rgb.reshape(k, f, rgb.shape[1], 3).sum(axis=1)
    return lines[:, : n * f].reshape(k, n, f, 3).sum(axis=2) * np.float32(1.0 / (f * f))


def _read_scanline(
    raw: np.ndarray, pos: int, out: np.ndarray, path: Path, y: int, data: bytes
) -> int:
    """Decode scanline ``y`` at ``pos`` into ``out`` (W, 4); returns the position after it.
    ``data`` is ``raw``'s bytes: indexing bytes is much faster than indexing numpy."""
    width = out.shape[0]
    n = len(data)

    def fail(why: str, at: int) -> AssetError:
        return AssetError(f"scanline {y}: {why}", path=path, offset=at)

    if pos + 4 > n:
        raise fail("truncated (file ends)", pos)
    if 8 <= width < 0x8000 and data[pos] == 2 and data[pos + 1] == 2 and data[pos + 2] < 0x80:
        # New run-length encoding: each of the four channels coded separately.
        if (data[pos + 2] << 8 | data[pos + 3]) != width:
            raise fail("run-length scanline width does not match the image", pos)
        pos += 4
        for c in range(4):
            channel, x = bytearray(), 0
            while x < width:
                if pos >= n:
                    raise fail("truncated (file ends inside a run)", pos)
                count = data[pos]
                if count > 128:
                    count -= 128
                    if x + count > width or pos + 1 >= n:
                        raise fail("run overflows the scanline or the file", pos)
                    channel += data[pos + 1 : pos + 2] * count
                    pos += 2
                else:
                    if count == 0 or x + count > width or pos + 1 + count > n:
                        raise fail("literal run is empty or overflows", pos)
                    channel += data[pos + 1 : pos + 1 + count]
                    pos += 1 + count
                x += count
            out[:, c] = np.frombuffer(channel, dtype=np.uint8)
        return pos
    # Flat pixels, where (1, 1, 1, n) repeats the previous pixel (old run-length encoding):
    # pixels up to the next marker are copied at once.
    x, shift = 0, 0
    while x < width:
        avail = min(width - x, (n - pos) // 4)
        if avail <= 0:
            raise fail("truncated (file ends)", pos)
        px = raw[pos : pos + 4 * avail].reshape(-1, 4)
        marks = np.flatnonzero((px[:, 0] == 1) & (px[:, 1] == 1) & (px[:, 2] == 1))
        take = avail if marks.size == 0 else int(marks[0])
        if take:
            out[x : x + take] = px[:take]
            x, pos, shift = x + take, pos + 4 * take, 0
            continue
        if x == 0:
            raise fail("repeat marker with no pixel before it", pos)
        count = int(px[0, 3]) << shift
        if x + count > width:
            raise fail("repeat overflows the scanline", pos)
        out[x : x + count] = out[x - 1]
        x, pos, shift = x + count, pos + 4, shift + 8
    return pos


# --- procedural sky -------------------------------------------------------------------------
# Earth's atmosphere as Bruneton 2017 and Hillaire 2020 model it (lengths in km, coefficients
# per km at sea level, linear sRGB primaries).
EARTH_RADIUS_KM = 6360.0
ATMOSPHERE_TOP_KM = 6460.0
RAYLEIGH_SCATTERING = (5.802e-3, 13.558e-3, 33.1e-3)
RAYLEIGH_SCALE_HEIGHT_KM = 8.0
MIE_SCATTERING = 3.996e-3
MIE_ABSORPTION = 4.40e-3
MIE_SCALE_HEIGHT_KM = 1.2
MIE_ASYMMETRY = 0.8
OZONE_ABSORPTION = (0.650e-3, 1.881e-3, 0.085e-3)
OZONE_CENTER_KM = 25.0  # tent-shaped layer: density 1 at 25 km, 0 at 10 and 40 km
OZONE_HALF_WIDTH_KM = 15.0
# Sun: illuminance at the top of the atmosphere (solar constant 1361 W/m^2 at ~94 lm/W) and
# its angular radius.
SOLAR_ILLUMINANCE_LUX = 128000.0
SUN_ANGULAR_RADIUS = math.radians(0.2667)
# Limb darkening of the sun's disk: I(mu) / I(1) = mu^alpha per channel (mu the cosine on the
# sun's surface), the power-law fit at 680, 550 and 440 nm that Hillaire 2016, "Physically
# Based Sky, Atmosphere and Cloud Rendering in Frostbite", sec. 5.2, uses.
SUN_LIMB_DARKENING = (0.397, 0.503, 0.652)
# The default sky is the physical one scaled by 2^-14, so that EV 0 shows it as a camera at
# EV100 14 would show real daylight (one stop over the "sunny 16" exposure, EV100 15).
# Sky(sun_illuminance=SOLAR_ILLUMINANCE_LUX) with --exposure 14 gives the same image in physical
# units (lux, cd/m^2).
DEFAULT_SKY_SCALE = 2.0**-14


# Each Sky field's accepted range (inclusive; the altitude stays below the atmosphere's top).
# Illuminance: up to about eight times the sun's at the top of the atmosphere; the maps are
# float16 sky-view LUT, so the sky around such a sun clips at 65504.
SKY_RANGES: dict[str, tuple[float, float, str]] = {
    "sun_elevation": (-90.0, 90.0, " degrees"),
    "sun_azimuth": (-360.0, 360.0, " degrees"),
    "turbidity": (1.0, 10.0, ""),
    "ground_albedo": (0.0, 1.0, ""),
    "sun_illuminance": (0.0, 1.0e6, " lux"),
    "observer_altitude_km": (0.0, ATMOSPHERE_TOP_KM - EARTH_RADIUS_KM, " km"),
    "multiple_scattering": (0.0, 1.0, ""),
}


@dataclass(frozen=True)
class Sky:
    """A clear-sky atmosphere (Rayleigh and Mie scattering of every order, ozone absorption;
    Hillaire 2020) around an observer near the ground, lit by the sun; the sun itself becomes
    a directional light. ``multiple_scattering`` scales the light scattered more than once (0
    gives the single-scattering sky).

    ``turbidity`` is Linke's: (Rayleigh + aerosol) / Rayleigh vertical optical depth at 550 nm;
    1 is an aerosol-free sky, 2 a clear day, 4-6 haze.
    """

    sun_elevation: float = 40.0  # degrees above the horizon
    sun_azimuth: float = 215.0  # degrees clockwise from north (-Z) towards east (+X)
    turbidity: float = 2.5
    ground_albedo: float = 0.3
    sun_illuminance: float = SOLAR_ILLUMINANCE_LUX * DEFAULT_SKY_SCALE  # lux, top of atmosphere
    observer_altitude_km: float = 0.2
    sun: bool = True  # add the sun as a directional light
    multiple_scattering: float = 1.0

    def __post_init__(self) -> None:
        for name, (lo, hi, unit) in SKY_RANGES.items():
            value = getattr(self, name)
            # Comparisons are False for NaN, so it fails too.
            if not (lo <= value <= hi and (name != "observer_altitude_km" or value < hi)):
                raise ValueError(f"{name} must be in {lo:g}..{hi:g}{unit}, not {value}")

    @classmethod
    def at_time(
        cls, hour: float, *, latitude: float = 45.0, day_of_year: int = 172, **kwargs: Any
    ) -> Sky:
        """The sky at a local solar time (hours 0..24, 12 = noon) on a day of the year (1..366)
        and latitude (degrees north, -90..90)."""
        for name, value, lo, hi in (
            ("hour", hour, 0.0, 24.0),
            ("latitude", latitude, -90.0, 90.0),
            ("day_of_year", day_of_year, 1, 366),
        ):
            if not lo <= value <= hi:
                raise ValueError(f"{name} must be in {lo:g}..{hi:g}, not {value}")
        elevation, azimuth = solar_position(hour, latitude, day_of_year)
        return cls(sun_elevation=elevation, sun_azimuth=azimuth, **kwargs)

    @property
    def sun_direction(self) -> np.ndarray:
        """Unit vector towards the sun in environment space."""
        return compass_direction(self.sun_elevation, self.sun_azimuth)

    @property
    def aerosol_density(self) -> float:
        """Mie density relative to the reference atmosphere, from the turbidity."""
        tau_rayleigh = RAYLEIGH_SCATTERING[1] * RAYLEIGH_SCALE_HEIGHT_KM
        tau_mie = (MIE_SCATTERING + MIE_ABSORPTION) * MIE_SCALE_HEIGHT_KM
        return (self.turbidity - 1.0) * tau_rayleigh / tau_mie

    def sun_transmittance(self, steps: int = 256) -> np.ndarray:
        """RGB transmittance of the atmosphere from the observer towards the sun's centre."""
        r0 = EARTH_RADIUS_KM + self.observer_altitude_km
        mu = float(self.sun_direction[1])
        # The sun is hidden when its ray meets the ground.
        if mu < 0.0 and r0 * r0 * (mu * mu - 1.0) + EARTH_RADIUS_KM**2 >= 0.0:
            return np.zeros(3)
        length = -r0 * mu + math.sqrt(r0 * r0 * (mu * mu - 1.0) + ATMOSPHERE_TOP_KM**2)
        t = (np.arange(steps) + 0.5) / steps * length
        altitude = np.sqrt(r0 * r0 + t * t + 2.0 * r0 * mu * t) - EARTH_RADIUS_KM
        extinction = self.extinction(altitude)
        return np.exp(-extinction.sum(axis=0) * (length / steps))

    def extinction(self, altitude_km: np.ndarray) -> np.ndarray:
        """Extinction coefficients (N, 3) per km at the given altitudes."""
        h = np.asarray(altitude_km, float)[:, None]
        rayleigh = np.exp(-h / RAYLEIGH_SCALE_HEIGHT_KM) * np.asarray(RAYLEIGH_SCATTERING)
        mie = (
            np.exp(-h / MIE_SCALE_HEIGHT_KM)
            * self.aerosol_density
            * (MIE_SCATTERING + MIE_ABSORPTION)
        )
        ozone = np.maximum(0.0, 1.0 - np.abs(h - OZONE_CENTER_KM) / OZONE_HALF_WIDTH_KM)
        return rayleigh + mie + ozone * np.asarray(OZONE_ABSORPTION)

    def sun_light(self) -> tuple[tuple[float, float, float], float]:
        """Colour (the transmittance) and illuminance (lux) of the sun at the observer."""
        t = self.sun_transmittance()
        return (float(t[0]), float(t[1]), float(t[2])), self.sun_illuminance

    def sun_disk_radiance(self) -> np.ndarray:
        """Radiance at the centre of the sun's disk: the sun's illuminance spread over its solid
        angle with the limb darkening mu^alpha, whose mean over the disk is 2 / (alpha + 2)."""
        solid_angle = 2.0 * math.pi * (1.0 - math.cos(SUN_ANGULAR_RADIUS))
        mean_darkening = 2.0 / (np.asarray(SUN_LIMB_DARKENING) + 2.0)
        return self.sun_transmittance() * self.sun_illuminance / (solid_angle * mean_darkening)


def solar_position(hour: float, latitude: float, day_of_year: int) -> tuple[float, float]:
    """Sun elevation and azimuth (degrees, azimuth clockwise from north) at a local solar time.

    Declination after Cooper 1969, "The absorption of radiation in solar stills"; the hour angle
    is 15 degrees per hour from solar noon.
    """
    decl = math.radians(23.44) * math.sin(2.0 * math.pi * (284 + day_of_year) / 365.0)
    h = math.radians(15.0 * (hour - 12.0))
    lat = math.radians(latitude)
    east = -math.cos(decl) * math.sin(h)
    north = math.cos(lat) * math.sin(decl) - math.sin(lat) * math.cos(decl) * math.cos(h)
    up = math.sin(lat) * math.sin(decl) + math.cos(lat) * math.cos(decl) * math.cos(h)
    elevation = math.degrees(math.asin(max(-1.0, min(1.0, up))))
    azimuth = math.degrees(math.atan2(east, north)) % 360.0
    return elevation, azimuth


# --- the environment ------------------------------------------------------------------------
@dataclass(frozen=True)
class Environment:
    """Where the light that no lamp emits comes from. Build with the class methods, or
    :meth:`parse` a command-line spec.

    ``intensity`` and ``rotation`` are not part of it: they are renderer settings applied when
    the precomputed maps are sampled, so changing them costs no precomputation.
    """

    kind: EnvironmentKind
    path: Path | None = None
    image: np.ndarray | None = field(default=None, compare=False, repr=False)
    radiance: tuple[float, float, float] = (0.0, 0.0, 0.0)
    sky_model: Sky | None = None
    name: str = ""
    _digest: str = field(default="", compare=True, repr=False)

    SPEC_HELP: ClassVar[str] = (
        "FILE.hdr | FILE.exr | sky[:elevation=DEG,azimuth=DEG,turbidity=T,albedo=A,"
        "illuminance=LUX,multiple_scattering=0..1,sun=on|off] | "
        "sky:time=HOURS[,latitude=DEG,day=N] | uniform:R,G,B | none"
    )

    @classmethod
    def from_file(cls, path: str | Path) -> Environment:
        p = Path(path)
        if not p.is_file():
            raise AssetError(
                "not a regular file" if p.exists() else "no such environment file", path=p
            )
        return cls("file", path=p, name=p.name)

    @classmethod
    def from_image(cls, pixels: np.ndarray, name: str = "image") -> Environment:
        """An in-memory equirectangular map (H, W, 3) of linear radiance."""
        rgb = np.ascontiguousarray(np.asarray(pixels, dtype=np.float32)[..., :3])
        if rgb.ndim != 3 or rgb.shape[1] != 2 * rgb.shape[0]:
            raise ValueError(f"an equirect image must be (H, 2H, 3), not {rgb.shape}")
        digest = hashlib.sha256(rgb.tobytes() + repr(rgb.shape).encode()).hexdigest()
        return cls("image", image=rgb, name=name, _digest=digest)

    @classmethod
    def uniform(cls, r: float, g: float, b: float) -> Environment:
        check_radiance("uniform radiance", (r, g, b))
        return cls("uniform", radiance=(float(r), float(g), float(b)), name=f"uniform:{r},{g},{b}")

    @classmethod
    def sky(cls, sky: Sky | None = None, **params: Any) -> Environment:
        """A procedural sky: ``Environment.sky(sun_elevation=20)`` or ``sky(Sky.at_time(17))``."""
        model = sky if sky is not None else Sky(**params)
        if sky is not None and params:
            model = replace(sky, **params)
        return cls("sky", sky_model=model, name="sky")

    @classmethod
    def none(cls) -> Environment:
        return cls("none", name="none")

    @classmethod
    def coerce(cls, value: Environment | str | None) -> Environment:
        if isinstance(value, Environment):
            return value
        return cls.none() if value is None else cls.parse(value)

    @classmethod
    def parse(cls, spec: str) -> Environment:
        """``FILE.hdr``, ``FILE.exr``, ``sky``, ``sky:elevation=20,azimuth=90``,
        ``sky:time=17.5,latitude=48``, ``uniform:R,G,B`` or ``none``."""
        text = spec.strip()
        if text == "none":
            return cls.none()
        if text.startswith("uniform:"):
            values = _floats(text[8:], 3, "uniform:R,G,B")
            return cls.uniform(*values)
        if text == "sky" or text.startswith("sky:"):
            return cls.sky(_parse_sky(text[4:]))
        if Path(text).suffix.lower() in (".hdr", ".exr"):
            return cls.from_file(text)
        raise ValueError(f"environment must be {cls.SPEC_HELP}; not {spec!r}")

    @property
    def lights_scene(self) -> bool:
        """Whether it lights the scene (then no default light is added)."""
        return self.kind != "none"

    def source_key(self) -> str:
        """Identifies the radiance this environment holds: the content hash of a file or
        image, the sky's parameters, or the constant."""
        if self.kind == "file":
            assert self.path is not None
            return "file:" + _file_digest(self.path)
        if self.kind == "image":
            return "image:" + self._digest
        if self.kind == "sky":
            assert self.sky_model is not None
            # The sun light is not part of the sky map.
            return "sky:" + repr(replace(self.sky_model, sun=True))
        if self.kind == "uniform":
            return "uniform:" + repr(self.radiance)
        return "none"

    def equirect(self, max_width: int | None = None) -> np.ndarray:
        """The equirectangular radiance map of a file or image environment, reduced by
        powers of two to at most ``max_width`` pixels wide."""
        if self.kind == "file":
            assert self.path is not None
            return load_equirect(self.path, max_width)
        if self.kind == "image":
            assert self.image is not None
            return halve_to_width(self.image, max_width)
        if self.kind == "uniform":
            return np.broadcast_to(np.asarray(self.radiance, np.float32), (2, 4, 3)).copy()
        raise ValueError(f"a {self.kind} environment has no equirect image")


_SKY_KEYS = {
    "elevation": "sun_elevation",
    "azimuth": "sun_azimuth",
    "turbidity": "turbidity",
    "albedo": "ground_albedo",
    "illuminance": "sun_illuminance",
    "altitude": "observer_altitude_km",
    "multiple_scattering": "multiple_scattering",
}
_TIME_KEYS = {"time", "latitude", "day"}
_SPEC_RANGES: dict[str, tuple[float, float, str]] = {
    **{key: SKY_RANGES[field] for key, field in _SKY_KEYS.items()},
    "time": (0.0, 24.0, " hours"),
    "latitude": (-90.0, 90.0, " degrees"),
    "day": (1.0, 366.0, ""),
}


def check_radiance(what: str, rgb: tuple[float, ...]) -> None:
    """User-given radiance: finite and within 0..MAX_RADIANCE."""
    if not all(0.0 <= v <= MAX_RADIANCE for v in rgb):  # NaN fails the comparison
        values = ",".join(f"{v:g}" for v in rgb)
        raise ValueError(f"{what} must be in 0..{MAX_RADIANCE:g} per channel, not {values}")


def _parse_sky(text: str) -> Sky:
    params: dict[str, Any] = {}
    time_params: dict[str, float] = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"sky parameter {item!r} must look like key=value")
        if key == "sun":
            if value not in ("on", "off"):
                raise ValueError("sky parameter sun must be on or off")
            params["sun"] = value == "on"
            continue
        if key not in _SKY_KEYS and key not in _TIME_KEYS:
            known = ", ".join([*_SKY_KEYS, *sorted(_TIME_KEYS), "sun"])
            raise ValueError(f"unknown sky parameter {key!r} (known: {known})")
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f"sky parameter {key} must be a number, not {value!r}") from None
        lo, hi, unit = _SPEC_RANGES[key]
        if not lo <= number <= hi:
            raise ValueError(f"sky parameter {key} must be in {lo:g}..{hi:g}{unit}, not {value}")
        if key == "day" and not number.is_integer():
            raise ValueError(f"sky parameter day must be a whole day of the year, not {value}")
        if key in _TIME_KEYS:
            time_params[key] = number
        else:
            params[_SKY_KEYS[key]] = number
    if time_params:
        if "time" not in time_params:
            raise ValueError("sky latitude/day need time=HOURS")
        if "sun_elevation" in params or "sun_azimuth" in params:
            raise ValueError("give either time= or elevation=/azimuth=, not both")
        return Sky.at_time(
            time_params["time"],
            latitude=time_params.get("latitude", 45.0),
            day_of_year=int(time_params.get("day", 172)),
            **params,
        )
    return Sky(**params)


def _floats(text: str, count: int, form: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != count:
        raise ValueError(f"expected {form}, not {text!r}")
    return values


def _file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


@dataclass(frozen=True)
class Background:
    """What covers pixels no surface covers: the environment, a colour (linear radiance), or
    nothing (alpha 0, for compositing)."""

    mode: BackgroundMode = "env"
    color: tuple[float, float, float] = (0.0, 0.0, 0.0)

    SPEC_HELP: ClassVar[str] = "env | color:R,G,B | transparent"

    def __post_init__(self) -> None:
        if self.mode not in ("env", "color", "transparent"):
            raise ValueError(f"background must be {self.SPEC_HELP}; not {self.mode!r}")
        check_radiance("background color", self.color)

    @classmethod
    def parse(cls, spec: str) -> Background:
        text = spec.strip()
        if text in ("env", "transparent"):
            return cls(text)  # type: ignore[arg-type]
        if text.startswith("color:"):
            r, g, b = _floats(text[6:], 3, "color:R,G,B")
            return cls("color", (r, g, b))
        raise ValueError(f"background must be {cls.SPEC_HELP}; not {spec!r}")

    @classmethod
    def coerce(cls, value: Background | str) -> Background:
        return value if isinstance(value, Background) else cls.parse(value)
