"""PNG and JPEG decoding for untrusted assets, with Pillow, inside resource limits.

The image's declared size is read from its header (Pillow opens lazily) and checked against the
limits before any pixel is decoded, so a decompression bomb (a small file claiming a huge image)
is refused unread. Pillow's own global bomb check (``Image.MAX_IMAGE_PIXELS``) is left alone;
ours replaces it for these calls.

A size is also checked against what the file can hold: deflate expands at most 1032-fold, so a
PNG's scanlines are at most 1032 times its bytes; a JPEG codes each 8x8 block of each component
in at least one bit, so it holds at most 512 pixels per byte (1024 is allowed). A header that
claims more is refused: its pixels are not in the file (decoders would make up grey padding).
"""

from __future__ import annotations

import io
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from froxel.errors import AssetError
from froxel.scene.limits import DEFAULT_LIMITS, Limits

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
DEFLATE_MAX_RATIO = 1032
JPEG_MAX_PIXELS_PER_BYTE = 1024
# PNG colour type -> channels (ISO/IEC 15948, 11.2.2).
PNG_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}
JPEG_SIGNATURE = b"\xff\xd8\xff"
KTX2_SIGNATURE = b"\xabKTX 20\xbb\r\n\x1a\n"
MIME_TYPES = {"image/png": "PNG", "image/jpeg": "JPEG", "image/webp": "WEBP", "image/ktx2": "KTX2"}


def sniff_format(data: bytes | memoryview) -> str | None:
    """``"PNG"``, ``"JPEG"``, ``"WEBP"`` or ``"KTX2"`` from the file's signature, else None."""
    head = bytes(data[:12])
    if head.startswith(PNG_SIGNATURE):
        return "PNG"
    if head.startswith(JPEG_SIGNATURE):
        return "JPEG"
    if head[:4] == b"RIFF" and head[8:12] == b"WEBP":
        return "WEBP"
    if head.startswith(KTX2_SIGNATURE):
        return "KTX2"
    return None


def decode_image(
    data: bytes | memoryview,
    *,
    limits: Limits = DEFAULT_LIMITS,
    pixels_left: int | None = None,
    path: str | Path | None = None,
    pointer: str | None = None,
) -> np.ndarray:
    """Decodes a PNG, JPEG, WebP (Pillow) or KTX2 (Basis Universal, through alktx2) image to
    (H, W, 4) uint8 RGBA, row 0 at the top.

    Colour-space data (ICC profiles, gamma chunks) is ignored, as glTF requires; 16-bit
    channels keep their high byte; a KTX2 texture gives its level 0. ``pixels_left`` is what
    remains of a caller's total pixel budget. Raises AssetError naming ``path`` and ``pointer``
    when the data is none of these formats, claims a size beyond ``limits`` or the budget
    (read from the header, before decoding), or does not decode.
    """
    from PIL import Image

    def fail(message: str) -> AssetError:
        return AssetError(message, path=path, pointer=pointer)

    def check_size(width: int, height: int) -> None:
        if width < 1 or height < 1:
            raise fail(f"image has no pixels ({width}x{height})")
        if max(width, height) > limits.max_image_dimension:
            raise fail(
                f"image is {width}x{height}; the limit is {limits.max_image_dimension} "
                "pixels a side (Limits.max_image_dimension)"
            )
        if width * height > limits.max_image_pixels:
            raise fail(
                f"image is {width}x{height} = {width * height} pixels; the limit is "
                f"{limits.max_image_pixels} (Limits.max_image_pixels)"
            )
        held = _what_it_can_hold(kind, data, width, height)
        if held is not None:
            raise fail(held)
        if pixels_left is not None and width * height > pixels_left:
            raise fail(
                f"image is {width}x{height}; the images before it leave {pixels_left} of "
                f"Limits.max_total_image_pixels = {limits.max_total_image_pixels}"
            )

    sniffed = sniff_format(data)
    if sniffed is None:
        raise fail("image is neither PNG, JPEG, WebP nor KTX2 (bad signature)")
    kind: str = sniffed  # check_size reads it: PNG once a KTX2 is transcoded
    if kind == "KTX2":
        data, kind = _ktx2_to_png(data, check_size, fail), "PNG"
    try:
        with warnings.catch_warnings():
            # Our limits below replace Pillow's global decompression-bomb warning.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            img = Image.open(io.BytesIO(bytes(data)), formats=[kind])
    except Image.DecompressionBombError as exc:
        raise fail(f"image declares too many pixels: {exc}") from None
    except Exception as exc:  # Pillow raises assorted types on malformed headers
        raise fail(f"unreadable {kind} header: {exc}") from None
    with img:
        width, height = img.size
        check_size(width, height)
        try:
            img.load()
            pixels = _rgba8(img)
        except Exception as exc:  # truncated or corrupt data: OSError, ValueError, SyntaxError...
            raise fail(f"corrupt {kind} data: {exc}") from None
    if pixels.shape != (height, width, 4):
        raise fail(f"decoded image has shape {pixels.shape}, expected ({height}, {width}, 4)")
    return pixels


def _ktx2_to_png(
    data: bytes | memoryview,
    check_size: Callable[[int, int], None],
    fail: Callable[[str], AssetError],
) -> bytes:
    """A KTX2 texture's level 0 transcoded to lossless PNG bytes (alktx2, Basis Universal);
    its size is checked from the header first."""
    try:
        import alktx2
    except ImportError:
        raise fail(
            "KTX2 images need the alktx2 package: pip install alktx2 (or froxel[ktx2])"
        ) from None
    raw = bytes(data)
    try:
        info = alktx2.inspect_ktx2(raw)
    except Exception as exc:  # the binding raises RuntimeError / ValueError on bad headers
        raise fail(f"unreadable KTX2 header: {exc}") from None
    if info.get("faces", 1) != 1 or info.get("layers", 0) > 1:
        raise fail("KTX2 cube maps and texture arrays are not glTF textures")
    check_size(int(info["width"]), int(info["height"]))
    try:
        png, _ = alktx2.decode_ktx2_to_bytes(raw, format="png", lossless=True)
    except Exception as exc:
        raise fail(f"corrupt KTX2 data: {exc}") from None
    return bytes(png)


def _what_it_can_hold(kind: str, data: bytes | memoryview, width: int, height: int) -> str | None:
    """Why a ``width`` x ``height`` claim cannot be real for this many bytes, or None."""
    size = len(data)
    if kind == "JPEG" and width * height > JPEG_MAX_PIXELS_PER_BYTE * size:
        return (
            f"image claims {width}x{height} pixels in {size} bytes; a JPEG holds at most "
            f"{JPEG_MAX_PIXELS_PER_BYTE} pixels per byte, so its data is missing"
        )
    if kind == "PNG" and size >= 29:
        head = bytes(data[24:26])  # IHDR: bit depth, colour type
        bits = head[0] * PNG_CHANNELS.get(head[1], 4)
        scanlines = height * (1 + (width * bits + 7) // 8)
        if scanlines > DEFLATE_MAX_RATIO * size:
            return (
                f"image claims {width}x{height} pixels ({scanlines} bytes of scanlines) in "
                f"{size} bytes; deflate expands at most {DEFLATE_MAX_RATIO}-fold, so its data "
                "is missing"
            )
    return None


def _rgba8(img: object) -> np.ndarray:
    """Pillow image -> contiguous (H, W, 4) uint8. 16-bit grey (modes "I;16*", "I") keeps its
    high byte, since Pillow's RGBA conversion would clip it; every other mode goes through
    Pillow's own conversion."""
    from PIL import Image

    assert isinstance(img, Image.Image)
    if img.mode.startswith("I"):
        grey = (np.clip(np.asarray(img).astype(np.int64), 0, 65535) >> 8).astype(np.uint8)
        alpha = np.full_like(grey, 255)
        return np.ascontiguousarray(np.stack([grey, grey, grey, alpha], axis=-1))
    return np.ascontiguousarray(np.asarray(img.convert("RGBA"), dtype=np.uint8))
