"""glTF 2.0 loader (.gltf with external or data: resources, and .glb), hardened for untrusted
files.

The parser is ours rather than a library's because every byte is untrusted: each JSON field is
type-checked where it is read (through ``JsonNode``, which knows its JSON pointer), every size a
file declares is checked against ``Limits`` before anything is allocated, every accessor is
bounds-checked before it is read, and URIs resolve only inside the asset's folder (or a folder
the caller allows). Anything wrong raises ``AssetError`` naming the file and the JSON pointer
(or the byte offset in a .glb container); repairs are announced with ``AssetWarning``.
docs/gltf.md lists what is supported, what is rejected and what is repaired.

Structure: ``_read_container`` splits .glb chunks; ``JsonNode`` reads the document;
``UriResolver`` and ``BufferStore`` fetch bytes; ``AccessorReader`` turns accessors into numpy
arrays; ``MaterialReader`` reads materials, textures, samplers and images; ``MeshReader`` builds
primitives; ``NodeReader`` reads and checks the hierarchy; ``load_gltf`` ties them together.
"""

from __future__ import annotations

import base64
import binascii
import json
import math
import os
import re
import stat
import struct
import urllib.parse
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from froxel.errors import AssetError, AssetWarning, UnsupportedError
from froxel.scene.accessors import COMPONENT_DTYPES, dequantize
from froxel.scene.geometry import flat_normals, split_tangents
from froxel.scene.gltf_animation import (
    check_deformed_copies,
    check_mesh_targets,
    check_skinned_nodes,
    read_animations,
    read_node_weights,
    read_skin_sets,
    read_skins,
    read_targets,
)
from froxel.scene.gltf_compressed import (
    COMPRESSION_EXTENSIONS,
    DRACO,
    DracoPrimitive,
    check_libraries,
    expand_instancing,
    is_meshopt_fallback,
    meshopt_decode,
    meshopt_view,
    texture_source,
)
from froxel.scene.gltf_materials import (
    MATERIAL_EXTENSIONS,
    read_material_extensions,
    read_variant_mappings,
    read_variants,
    warn_unrendered,
)
from froxel.scene.images import MIME_TYPES, decode_image
from froxel.scene.limits import DEFAULT_LIMITS, Limits
from froxel.scene.semantics import SEMANTIC_KEY, parse_class
from froxel.scene.transforms import trs
from froxel.scene.types import (
    TRS,
    AlphaMode,
    Camera,
    Image,
    Light,
    LightType,
    Material,
    Mesh,
    Node,
    Primitive,
    Sampler,
    Scene,
    Texture,
    TextureRef,
)

SUPPORTED_EXTENSIONS = frozenset(
    {
        "KHR_lights_punctual",
        "KHR_materials_emissive_strength",
        "KHR_mesh_quantization",
        "KHR_texture_transform",
    }
    | MATERIAL_EXTENSIONS
    | COMPRESSION_EXTENSIONS
)

GLB_MAGIC = b"glTF"
GLB_HEADER_BYTES = 12
GLB_CHUNK_HEADER_BYTES = 8
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942

FLOAT32_MAX = float(np.finfo(np.float32).max)

# glTF 3.6.2.2 accessor component types, little endian.
INDEX_COMPONENT_TYPES = frozenset({5121, 5123, 5125})
ACCESSOR_COMPONENTS = {
    "SCALAR": 1,
    "VEC2": 2,
    "VEC3": 3,
    "VEC4": 4,
    "MAT2": 4,
    "MAT3": 9,
    "MAT4": 16,
}

MODE_TRIANGLES, MODE_TRIANGLE_STRIP, MODE_TRIANGLE_FAN = 4, 5, 6

# glTF 3.8.3 sampler enums -> WebGPU names.
MAG_FILTERS = {9728: "nearest", 9729: "linear"}
# minFilter -> (min_filter, mipmap_filter, use_mipmaps)
MIN_FILTERS = {
    9728: ("nearest", "nearest", False),
    9729: ("linear", "nearest", False),
    9984: ("nearest", "nearest", True),
    9985: ("linear", "nearest", True),
    9986: ("nearest", "linear", True),
    9987: ("linear", "linear", True),
}
WRAP_MODES = {33071: "clamp-to-edge", 33648: "mirror-repeat", 10497: "repeat"}

_URI_SCHEME = re.compile(r"^([A-Za-z][A-Za-z0-9+.\-]*):")


# --- errors and warnings ---------------------------------------------------------------------
@dataclass
class LoadContext:
    """What every reader shares: the file (for messages), the limits, warnings given once."""

    path: Path
    limits: Limits
    _warned_once: set[str] = field(default_factory=set)
    # Compression extensions this load decodes (froxel.scene.gltf_compressed).
    decoders: set[str] = field(default_factory=set)
    files: list[Path] = field(default_factory=list)  # every file read (outputs must spare them)
    input_bytes: int = 0  # bytes of those files (the geometry budget is relative to them)
    zero_filled: int = 0  # elements of accessors without a bufferView so far

    def error(
        self, message: str, pointer: str | None = None, offset: int | None = None
    ) -> AssetError:
        return AssetError(message, path=self.path, pointer=pointer, offset=offset)

    def warn(self, message: str, pointer: str | None = None, *, once: str | None = None) -> None:
        """One AssetWarning; with ``once``, only the first warning of that kind per file."""
        if once is not None:
            if once in self._warned_once:
                return
            self._warned_once.add(once)
        where = str(self.path) + (f" at {pointer}" if pointer else "")
        warnings.warn(AssetWarning(f"{where}: {message}"), stacklevel=3)


def _escape(token: str | int) -> str:
    """RFC 6901 JSON pointer token."""
    return str(token).replace("~", "~0").replace("/", "~1")


# --- JSON document ---------------------------------------------------------------------------
def _json_type(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "an object"
    return "null"


class JsonNode:
    """A value of the glTF JSON document and the JSON pointer that leads to it.

    The typed getters read a member of an object node and raise AssetError naming the member's
    pointer when it is missing (for required members), null, of the wrong JSON type or out of
    range.
    """

    __slots__ = ("ctx", "pointer", "value")

    def __init__(self, ctx: LoadContext, value: Any, pointer: str) -> None:
        self.ctx = ctx
        self.value = value
        self.pointer = pointer

    def at(self, key: str | int) -> str:
        return f"{self.pointer}/{_escape(key)}"

    def error(self, message: str, key: str | int | None = None) -> AssetError:
        return self.ctx.error(message, self.pointer if key is None else self.at(key))

    def warn(self, message: str, key: str | int | None = None, *, once: str | None = None) -> None:
        self.ctx.warn(message, self.pointer if key is None else self.at(key), once=once)

    def require_object(self) -> JsonNode:
        if not isinstance(self.value, dict):
            raise self.error(f"expected an object, found {_json_type(self.value)}")
        return self

    def has(self, key: str) -> bool:
        return key in self.value

    def _member(self, key: str, required: bool) -> Any:
        """The member's value, None when absent; a JSON null is an error, not absence."""
        if key not in self.value:
            if required:
                raise self.error(f"required member {key!r} is missing")
            return None
        value = self.value[key]
        if value is None:
            raise self.error("null is not allowed here", key)
        return value

    def _typed(self, key: str, required: bool, kind: type, name: str) -> Any:
        value = self._member(key, required)
        if value is not None and not isinstance(value, kind):
            raise self.error(f"expected {name}, found {_json_type(value)}", key)
        return value

    def child(self, key: str, *, required: bool = False) -> JsonNode | None:
        value = self._typed(key, required, dict, "an object")
        return None if value is None else JsonNode(self.ctx, value, self.at(key))

    def children(self, key: str, *, max_items: int, required: bool = False) -> list[JsonNode]:
        """The elements of an array member, each as a node (of any JSON type). The length is
        checked before any node is made."""
        items = self._typed(key, required, list, "an array")
        if items is None:
            return []
        if len(items) > max_items:
            raise self.error(f"has {len(items)} entries; the limit is {max_items}", key)
        base = self.at(key)
        return [JsonNode(self.ctx, v, f"{base}/{i}") for i, v in enumerate(items)]

    def objects(self, key: str, *, max_items: int, required: bool = False) -> list[JsonNode]:
        items = self.children(key, max_items=max_items, required=required)
        return [n.require_object() for n in items]

    def integer(
        self, key: str, default: int | None = None, *, lo: int = 0, hi: int | None = None
    ) -> int:
        """An integer member; required when ``default`` is None; ``lo <= value <= hi``."""
        value = self.maybe_integer(key, lo=lo, hi=hi)
        if value is None:
            if default is None:
                raise self.error(f"required member {key!r} is missing")
            return default
        return value

    def maybe_integer(self, key: str, *, lo: int = 0, hi: int | None = None) -> int | None:
        value = self._member(key, False)
        if value is None:
            return None
        number = _integral(value)
        if number is None:
            raise self.error(f"expected an integer, found {_describe(value)}", key)
        if number < lo or (hi is not None and number > hi):
            bound = f"[{lo}, {hi}]" if hi is not None else f">= {lo}"
            raise self.error(f"{number} is out of range (must be {bound})", key)
        return number

    def index(self, key: str, count: int, what: str, *, required: bool = False) -> int | None:
        """An index into the top-level array ``what`` of ``count`` entries."""
        value = self._member(key, required)
        if value is None:
            return None
        return _index_in(value, count, what, self.ctx, self.at(key))

    def indices(self, key: str, count: int, what: str) -> list[int]:
        """An array of indices into ``what`` (no node is made per element)."""
        items = self._typed(key, False, list, "an array of indices")
        if items is None:
            return []
        if len(items) > count:
            raise self.error(f"lists {len(items)} {what} but there are only {count}", key)
        base = self.at(key)
        return [_index_in(v, count, what, self.ctx, f"{base}/{k}") for k, v in enumerate(items)]

    def number(
        self,
        key: str,
        default: float | None = None,
        *,
        lo: float = -math.inf,
        hi: float = math.inf,
        lo_exclusive: bool = False,
    ) -> float:
        """A finite number member; required when ``default`` is None; inside [lo, hi]."""
        value = self.maybe_number(key, lo=lo, hi=hi, lo_exclusive=lo_exclusive)
        if value is None:
            if default is None:
                raise self.error(f"required member {key!r} is missing")
            return default
        return value

    def maybe_number(
        self, key: str, *, lo: float = -math.inf, hi: float = math.inf, lo_exclusive: bool = False
    ) -> float | None:
        value = self._member(key, False)
        if value is None:
            return None
        x = _finite_number(value)
        if x is None:
            raise self.error(
                f"expected a number within float32 range, found {_describe(value)}", key
            )
        if x < lo or x > hi or (lo_exclusive and x == lo):
            low = f"({lo}" if lo_exclusive else f"[{lo}"
            raise self.error(f"{x} is outside {low}, {hi}]", key)
        return x

    def numbers(self, key: str, length: int, default: Sequence[float]) -> tuple[float, ...]:
        """An array of exactly ``length`` finite numbers, or ``default``."""
        items = self._typed(key, False, list, f"an array of {length} numbers")
        if items is None:
            return tuple(float(v) for v in default)
        if len(items) != length:
            raise self.error(f"expected {length} numbers, found {len(items)}", key)
        out = []
        for k, v in enumerate(items):
            x = _finite_number(v)
            if x is None:
                raise self.ctx.error(
                    f"expected a number within float32 range, found {_describe(v)}",
                    f"{self.at(key)}/{k}",
                )
            out.append(x)
        return tuple(out)

    def string(self, key: str, default: str | None = None) -> str:
        value = self._typed(key, default is None, str, "a string")
        if value is None:
            assert default is not None
            return default
        return str(value)

    def choice(self, key: str, options: Iterable[str], default: str | None = None) -> str:
        allowed = tuple(options)
        value = self.string(key, default)
        if value not in allowed:
            raise self.error(f"{value!r} is not one of {', '.join(allowed)}", key)
        return value

    def boolean(self, key: str, default: bool) -> bool:
        value = self._typed(key, False, bool, "a boolean")
        return default if value is None else bool(value)

    def strings(self, key: str, max_items: int) -> list[str]:
        items = self._typed(key, False, list, "an array of strings")
        if items is None:
            return []
        if len(items) > max_items:
            raise self.error(f"has {len(items)} entries; the limit is {max_items}", key)
        for k, v in enumerate(items):
            if not isinstance(v, str):
                raise self.ctx.error(
                    f"expected a string, found {_json_type(v)}", f"{self.at(key)}/{k}"
                )
        return list(items)

    def extension(self, name: str) -> JsonNode | None:
        extensions = self.child("extensions")
        return None if extensions is None else extensions.child(name)


def _integral(value: Any) -> int | None:
    """A JSON integer (an integral float such as 2.0 too) as int, else None."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return value
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)
    return None


def _finite_number(value: Any) -> float | None:
    """A JSON number as float when it is finite in float32, the precision the GPU gets."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        x = float(value)
    except OverflowError:  # an integer literal beyond float range
        return None
    return x if abs(x) <= FLOAT32_MAX else None


def _describe(value: Any) -> str:
    if isinstance(value, int | float) and not isinstance(value, bool):
        text = str(value)
        return text if len(text) <= 24 else text[:21] + "..."
    return _json_type(value)


def _index_in(value: Any, count: int, what: str, ctx: LoadContext, pointer: str) -> int:
    index = _integral(value)
    if index is None:
        raise ctx.error(f"expected an index into {what}, found {_describe(value)}", pointer)
    if not 0 <= index < count:
        raise ctx.error(f"{what} index {index} is out of range ({count} {what})", pointer)
    return index


def _reject_constant(name: str) -> None:
    raise ValueError(f"{name} is not valid JSON")


def _parse_json(ctx: LoadContext, data: bytes | memoryview, offset: int = 0) -> JsonNode:
    """The document root; strict JSON (no NaN/Infinity), UTF-8, bounded size and nesting."""
    if len(data) > ctx.limits.max_json_bytes:
        raise ctx.error(
            f"JSON is {len(data)} bytes; the limit is {ctx.limits.max_json_bytes} "
            "(Limits.max_json_bytes)",
            offset=offset if offset else None,
        )
    raw = bytes(data)
    if raw.startswith(b"\xef\xbb\xbf"):  # tolerated though glTF forbids a BOM
        raw, offset = raw[3:], offset + 3
    _check_json_size(ctx, raw, offset)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ctx.error(f"JSON is not UTF-8: {exc.reason}", offset=offset + exc.start) from None
    try:
        root = json.loads(text, parse_constant=_reject_constant)
    except RecursionError:
        raise ctx.error("JSON nesting is too deep", offset=offset if offset else None) from None
    except json.JSONDecodeError as exc:
        raise ctx.error(
            f"invalid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})",
            offset=offset + len(text[: exc.pos].encode("utf-8")),
        ) from None
    except ValueError as exc:  # e.g. an integer with more digits than Python converts
        raise ctx.error(f"invalid JSON: {exc}", offset=offset if offset else None) from None
    _check_depth(ctx, root)
    if not isinstance(root, dict):
        raise ctx.error(f"the glTF document must be a JSON object, not {_json_type(root)}")
    return JsonNode(ctx, root, "")


# A JSON string, escapes included (the unrolled form: linear time, no backtracking).
_JSON_STRING = re.compile(rb'"[^"\\]*(?:\\.[^"\\]*)*"', re.S)


def _check_json_size(ctx: LoadContext, raw: bytes, offset: int) -> None:
    """Containers and values of the document, counted on its text before parsing: brackets
    and commas, which bound them from above (strings are removed first only when the quick
    count of the raw text is over a limit)."""
    lim = ctx.limits

    def counts(text: bytes) -> tuple[int, int]:
        containers = text.count(b"[") + text.count(b"{")
        return containers, containers + text.count(b",") + 1

    containers, values = counts(raw)
    if containers > lim.max_json_containers or values > lim.max_json_values:
        containers, values = counts(_JSON_STRING.sub(b'""', raw))
    where = offset if offset else None
    if containers > lim.max_json_containers:
        raise ctx.error(
            f"JSON has {containers} arrays and objects; the limit is {lim.max_json_containers} "
            "(Limits.max_json_containers)",
            offset=where,
        )
    if values > lim.max_json_values:
        raise ctx.error(
            f"JSON has about {values} values; the limit is {lim.max_json_values} "
            "(Limits.max_json_values)",
            offset=where,
        )


def _check_depth(ctx: LoadContext, root: Any) -> None:
    """Nesting depth without recursion (the document is trusted by nothing yet)."""
    stack: list[tuple[Any, int]] = [(root, 1)]
    limit = ctx.limits.max_json_depth
    while stack:
        value, depth = stack.pop()
        if depth > limit:
            raise ctx.error(f"JSON nesting exceeds {limit} levels (Limits.max_json_depth)")
        if isinstance(value, dict):
            stack.extend((v, depth + 1) for v in value.values() if isinstance(v, dict | list))
        elif isinstance(value, list):
            stack.extend((v, depth + 1) for v in value if isinstance(v, dict | list))


# --- files, URIs, buffers -------------------------------------------------------------------
def read_regular_file(
    ctx: LoadContext,
    path: Path,
    max_bytes: int,
    pointer: str | None,
    *,
    prefix: bool = False,
    follow_symlinks: bool = True,
) -> bytes:
    """The bytes of a regular file of at most ``max_bytes`` (with ``prefix``, a longer file
    gives its first ``max_bytes``). Opened non-blocking and checked with fstat, so a FIFO or a
    device named by a hostile URI can neither hang the loader nor stream forever. Without
    ``follow_symlinks`` a link swapped in after the path was resolved is not followed."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    if not follow_symlinks:
        flags |= getattr(os, "O_NOFOLLOW", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise ctx.error(f"cannot open {path}: {exc.strerror}", pointer) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ctx.error(f"{path} is not a regular file", pointer)
        ctx.files.append(path)
        if info.st_size > max_bytes and not prefix:
            raise ctx.error(f"{path} is {info.st_size} bytes; the limit is {max_bytes}", pointer)
        # One byte more than allowed tells a file that grew while being read.
        chunks, remaining = [], max_bytes + (0 if prefix else 1)
        while remaining > 0:
            chunk = os.read(fd, min(remaining, 1 << 24))
            if not chunk:
                break
            chunks.append(chunk)
            remaining -= len(chunk)
    except OSError as exc:
        raise ctx.error(f"cannot read {path}: {exc.strerror}", pointer) from None
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > max_bytes:
        raise ctx.error(f"{path} grew beyond {max_bytes} bytes while being read", pointer)
    ctx.input_bytes += len(data)
    return data


class UriResolver:
    """Turns a glTF URI into bytes: base64 data: URIs, and local files inside the asset's
    folder or an allowed root. Other schemes (http:, https:, ...) are always refused: froxel
    never fetches."""

    def __init__(self, ctx: LoadContext, base_dir: Path, allow_paths: Iterable[str | Path]) -> None:
        self.ctx = ctx
        self.base_dir = base_dir.resolve()
        self.allowed = [Path(p).resolve() for p in allow_paths]

    def read(self, uri: str, pointer: str, max_bytes: int, *, prefix: bool = False) -> bytes:
        """At most ``max_bytes`` from ``uri``; with ``prefix`` longer data is cut to that size
        (a buffer needs only its declared byteLength), else it is an error."""
        if uri[:5].lower() == "data:":  # URI schemes are case-insensitive
            return self._data_uri(uri, pointer, max_bytes, prefix)
        path = self.local_path(uri, pointer)  # symlinks already resolved and checked
        return read_regular_file(
            self.ctx, path, max_bytes, pointer, prefix=prefix, follow_symlinks=False
        )

    def _data_uri(self, uri: str, pointer: str, max_bytes: int, prefix: bool) -> bytes:
        header, sep, payload = uri[5:].partition(",")
        if not sep or not header.endswith(";base64"):
            raise self.ctx.error("only base64 data: URIs are supported", pointer)
        if prefix:  # decode only the quads that cover the first max_bytes bytes
            payload = payload[: (max_bytes + 2) // 3 * 4]
        size = len(payload) * 3 // 4 - payload[-2:].count("=")
        if size > max_bytes:
            raise self.ctx.error(
                f"data: URI decodes to {size} bytes; the limit is {max_bytes}", pointer
            )
        try:
            return base64.b64decode(payload, validate=True)[:max_bytes]
        except (binascii.Error, ValueError) as exc:
            raise self.ctx.error(f"invalid base64 in data: URI: {exc}", pointer) from None

    def local_path(self, uri: str, pointer: str) -> Path:
        """The resolved file a URI names, checked to lie inside the asset's folder or an
        allowed root (symlinks resolved first, so a link cannot lead out)."""
        scheme_match = _URI_SCHEME.match(uri)
        if scheme_match and len(scheme_match.group(1)) > 1:
            scheme = scheme_match.group(1).lower()
            if scheme != "file":
                raise self.ctx.error(
                    f"{scheme}: URIs are refused (froxel never fetches remote resources)", pointer
                )
            parts = urllib.parse.urlsplit(uri)
            if parts.netloc not in ("", "localhost"):
                raise self.ctx.error("file: URIs naming another host are refused", pointer)
            target = Path(self._unquote(parts.path, pointer))
            return self._inside_allowed(target, pointer, uri, relative=False)
        # Backslashes, which Windows exporters write, separate folders too ("..\\x" is refused).
        path_text = self._unquote(urllib.parse.urlsplit(uri).path, pointer).replace("\\", "/")
        if not path_text:
            raise self.ctx.error("empty URI", pointer)
        candidate = Path(path_text)
        absolute = candidate.is_absolute() or bool(re.match(r"^[A-Za-z]:[\\/]", path_text))
        if absolute:
            return self._inside_allowed(candidate, pointer, uri, relative=False)
        return self._inside_allowed(self.base_dir / candidate, pointer, uri, relative=True)

    def _unquote(self, text: str, pointer: str) -> str:
        try:
            decoded = urllib.parse.unquote_to_bytes(text).decode("utf-8")
        except UnicodeDecodeError:
            raise self.ctx.error("URI is not UTF-8 after percent-decoding", pointer) from None
        if "\x00" in decoded:
            raise self.ctx.error("URI contains a NUL character", pointer)
        return decoded

    def _inside_allowed(self, target: Path, pointer: str, uri: str, *, relative: bool) -> Path:
        try:
            resolved = target.resolve()
        except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop
            raise self.ctx.error(f"cannot resolve URI {uri!r}: {exc}", pointer) from None
        roots = ([self.base_dir] if relative else []) + self.allowed
        if any(resolved.is_relative_to(root) for root in roots):
            return resolved
        where = "escapes the asset's folder" if relative else "is an absolute path"
        raise self.ctx.error(
            f"URI {uri!r} {where} ({resolved}); refused unless an allowed path contains it "
            "(load_gltf(allow_paths=...) or --allow-path)",
            pointer,
        )


@dataclass(frozen=True)
class ViewSpan:
    """A validated bufferView: ``length`` bytes at ``offset`` in ``buffer``; ``meshopt`` is
    its EXT_meshopt_compression object when its bytes come from decoding that instead."""

    buffer: int
    offset: int
    length: int
    stride: int | None
    meshopt: JsonNode | None = field(default=None, compare=False)


class BufferStore:
    """The buffers' bytes, read on first use. Declared sizes are checked up front, before
    anything is read or allocated."""

    def __init__(
        self,
        ctx: LoadContext,
        buffers: list[JsonNode],
        glb_bin: memoryview | None,
        resolver: UriResolver,
    ) -> None:
        self.ctx = ctx
        self.nodes = buffers
        self.glb_bin = glb_bin
        self.resolver = resolver
        self._data: dict[int, memoryview] = {}
        self._decoded: dict[str, memoryview] = {}  # meshopt views, by JSON pointer
        self.lengths: list[int] = []
        self.loaded_bytes = 0  # of buffers read from URIs (files and data: URIs)
        total = 0
        for i, b in enumerate(buffers):
            length = b.integer("byteLength", lo=1)
            if length > ctx.limits.max_buffer_bytes:
                raise b.error(
                    f"declares {length} bytes; the limit is {ctx.limits.max_buffer_bytes} "
                    "(Limits.max_buffer_bytes)",
                    "byteLength",
                )
            total += length
            if total > ctx.limits.max_total_buffer_bytes:
                raise b.error(
                    f"buffers declare {total} bytes in all; the limit is "
                    f"{ctx.limits.max_total_buffer_bytes} (Limits.max_total_buffer_bytes)",
                    "byteLength",
                )
            if b.has("uri"):
                b.string("uri")
            elif is_meshopt_fallback(b):
                pass  # EXT_meshopt_compression: declared, never read
            elif i != 0 or glb_bin is None:
                raise b.error("buffer has no uri (only a .glb's first buffer may omit it)")
            self.lengths.append(length)

    def span(self, view: JsonNode) -> ViewSpan:
        """A bufferView's byte range, checked to lie inside its buffer."""
        buffer = view.index("buffer", len(self.nodes), "buffers", required=True)
        assert buffer is not None
        offset = view.integer("byteOffset", 0)
        length = view.integer("byteLength", lo=1)
        if offset + length > self.lengths[buffer]:
            raise view.error(
                f"bytes {offset}..{offset + length} lie outside buffer {buffer} "
                f"({self.lengths[buffer]} bytes)",
                "byteLength",
            )
        stride = view.maybe_integer("byteStride", lo=4, hi=252)
        if stride is not None and stride % 4:
            raise view.error(f"byteStride {stride} is not a multiple of 4", "byteStride")
        return ViewSpan(buffer, offset, length, stride, meshopt_view(view, self.ctx.decoders))

    def view_bytes(self, span: ViewSpan) -> memoryview:
        if span.meshopt is not None:
            key = span.meshopt.pointer
            if key not in self._decoded:
                self._decoded[key] = meshopt_decode(span.meshopt, span, self)
            return self._decoded[key]
        return self.get(span.buffer)[span.offset : span.offset + span.length]

    def get(self, index: int) -> memoryview:
        if index not in self._data:
            self._data[index] = self._load(index)
        return self._data[index]

    def _load(self, index: int) -> memoryview:
        node, length = self.nodes[index], self.lengths[index]
        if not node.has("uri") and is_meshopt_fallback(node):
            raise node.error("this EXT_meshopt_compression fallback buffer holds no data")
        if node.has("uri"):
            uri = node.string("uri")
            data = memoryview(self.resolver.read(uri, node.at("uri"), length, prefix=True))
            source = "its uri"
        else:
            assert self.glb_bin is not None
            data, source = self.glb_bin, "the GLB BIN chunk"
        if len(data) < length:
            raise node.error(
                f"byteLength declares {length} bytes but {source} holds only {len(data)}",
                "byteLength",
            )
        if node.has("uri"):  # a GLB's BIN chunk is already in ctx.input_bytes
            self.loaded_bytes += length
        return data[:length]


# --- GLB container ---------------------------------------------------------------------------
def _read_container(ctx: LoadContext, data: bytes) -> tuple[memoryview, memoryview | None, int]:
    """(JSON bytes, BIN chunk or None, byte offset of the JSON). A .gltf is all JSON; a .glb is
    a 12-byte header and 4-byte aligned chunks, JSON first, then at most one BIN (glTF 4.4)."""
    view = memoryview(data)
    if not data.startswith(GLB_MAGIC):
        if ctx.path.suffix.lower() == ".glb":
            raise ctx.error(f"not a GLB file (magic is {bytes(view[:4])!r}, not b'glTF')", offset=0)
        return view, None, 0
    if len(data) < GLB_HEADER_BYTES:
        raise ctx.error(f"GLB header is truncated ({len(data)} of 12 bytes)", offset=len(data))
    _, version, length = struct.unpack_from("<4sII", data, 0)
    if version != 2:
        raise UnsupportedError(f"GLB version {version}; only 2 is supported", ctx.path, offset=4)
    if length != len(data):
        raise ctx.error(
            f"GLB header declares {length} bytes but the file has {len(data)}", offset=8
        )
    chunks: list[tuple[int, int, int]] = []  # (type, start of data, length)
    pos = GLB_HEADER_BYTES
    while pos < length:
        if length - pos < GLB_CHUNK_HEADER_BYTES:
            raise ctx.error("truncated GLB chunk header", offset=pos)
        chunk_length, chunk_type = struct.unpack_from("<II", data, pos)
        start = pos + GLB_CHUNK_HEADER_BYTES
        if chunk_length > length - start:
            raise ctx.error(
                f"GLB chunk declares {chunk_length} bytes but only {length - start} remain",
                offset=pos,
            )
        if chunk_length % 4:
            raise ctx.error(f"GLB chunk length {chunk_length} is not a multiple of 4", offset=pos)
        chunks.append((chunk_type, start, chunk_length))
        pos = start + chunk_length
    if not chunks or chunks[0][0] != CHUNK_JSON:
        raise ctx.error("the first GLB chunk must be JSON", offset=GLB_HEADER_BYTES)
    _, json_start, json_length = chunks[0]
    bin_chunk = None
    for i, (chunk_type, start, chunk_length) in enumerate(chunks[1:], start=1):
        offset = start - GLB_CHUNK_HEADER_BYTES
        if chunk_type == CHUNK_JSON:
            raise ctx.error("a GLB file may hold only one JSON chunk", offset=offset)
        if chunk_type == CHUNK_BIN:
            if i != 1:
                raise ctx.error("the BIN chunk must directly follow the JSON chunk", offset=offset)
            bin_chunk = view[start : start + chunk_length]
        # Chunks of unknown types are skipped, as glTF 4.4.3.1 requires.
    return view[json_start : json_start + json_length], bin_chunk, json_start


# --- accessors -------------------------------------------------------------------------------
@dataclass(frozen=True)
class AccessorInfo:
    """An accessor's validated header."""

    pointer: str
    component_type: int
    type: str
    count: int
    normalized: bool

    @property
    def components(self) -> int:
        return ACCESSOR_COMPONENTS[self.type]


class AccessorReader:
    """Reads accessors into numpy arrays after checking every byte they touch lies inside
    their bufferView and buffer (glTF 3.6.2.4). min/max are never trusted or used."""

    def __init__(
        self,
        ctx: LoadContext,
        accessors: list[JsonNode],
        views: list[JsonNode],
        buffers: BufferStore,
    ) -> None:
        self.ctx = ctx
        self.accessors = accessors
        self.views = views
        self.buffers = buffers
        self._raw: dict[int, np.ndarray] = {}

    def info(self, index: int, types: Sequence[str]) -> AccessorInfo:
        node = self.accessors[index]
        component_type = node.integer("componentType", lo=0)
        if component_type not in COMPONENT_DTYPES:
            raise node.error(f"unknown componentType {component_type}", "componentType")
        kind = node.choice("type", ACCESSOR_COMPONENTS)
        if kind not in types:
            raise node.error(
                f"accessor type {kind} is not allowed here (expected {'/'.join(types)})", "type"
            )
        count = node.integer("count", lo=1)
        if count > self.ctx.limits.max_accessor_count:
            raise node.error(
                f"count {count} exceeds the limit {self.ctx.limits.max_accessor_count} "
                "(Limits.max_accessor_count)",
                "count",
            )
        normalized = node.boolean("normalized", False)
        if normalized and component_type in (5125, 5126):
            raise node.error("normalized must not be true for UNSIGNED_INT or FLOAT", "normalized")
        return AccessorInfo(node.pointer, component_type, kind, count, normalized)

    def floats(self, index: int, types: Sequence[str]) -> np.ndarray:
        """(count, components) float32, normalized integers mapped per glTF 3.11."""
        info = self.info(index, types)
        return dequantize(self._raw_array(index, info), info.component_type, info.normalized)

    def indices(self, index: int) -> np.ndarray:
        info = self.info(index, ("SCALAR",))
        if info.component_type not in INDEX_COMPONENT_TYPES or info.normalized:
            raise self.ctx.error(
                "indices must be unnormalized UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT",
                f"{info.pointer}/componentType",
            )
        return self._raw_array(index, info).reshape(-1).astype(np.uint32)

    def _raw_array(self, index: int, info: AccessorInfo) -> np.ndarray:
        if index not in self._raw:
            self._raw[index] = self._read(self.accessors[index], info)
        return self._raw[index]

    def _read(self, node: JsonNode, info: AccessorInfo) -> np.ndarray:
        dtype = COMPONENT_DTYPES[info.component_type]
        shape = (info.count, info.components)
        offset = node.integer("byteOffset", 0)
        view = node.index("bufferView", len(self.views), "bufferViews")
        if view is None:
            if offset:
                raise node.error("byteOffset needs a bufferView", "byteOffset")
            self.ctx.zero_filled += info.count
            limit = self.ctx.limits.max_zero_filled_elements
            if self.ctx.zero_filled > limit:
                raise node.error(
                    f"accessors without a bufferView (all zeros but their sparse values) reach "
                    f"{self.ctx.zero_filled} elements; the limit is {limit} "
                    "(Limits.max_zero_filled_elements)",
                    "count",
                )
            data = np.zeros(shape, dtype)  # glTF 3.6.2.3: no bufferView means zeros
        else:
            data = self._view_slice(view, offset, shape, dtype, node.pointer, strided=True)
        sparse = node.child("sparse")
        if sparse is not None:
            data = self._apply_sparse(sparse, data, info)
        return data

    def _view_slice(
        self,
        view_index: int,
        offset: int,
        shape: tuple[int, int],
        dtype: np.dtype[Any],
        reader: str,
        *,
        strided: bool,
    ) -> np.ndarray:
        """``shape`` elements read from a bufferView at ``offset``, bounds-checked first."""
        view = self.views[view_index]
        span = self.buffers.span(view)
        count, components = shape
        element = components * dtype.itemsize
        stride = element
        if span.stride is not None:
            if not strided:
                raise view.error("byteStride is not allowed on this bufferView", "byteStride")
            if span.stride < element:
                raise view.error(
                    f"byteStride {span.stride} is smaller than the element size {element}",
                    "byteStride",
                )
            stride = span.stride
        end = offset + stride * (count - 1) + element
        if end > span.length:
            raise self.ctx.error(
                f"reads bytes {offset}..{end} of bufferView {view_index}, which has {span.length}",
                reader,
            )
        data = self.buffers.view_bytes(span)
        array = np.ndarray(
            shape,
            dtype=dtype,
            buffer=data,
            offset=offset,
            strides=(stride, dtype.itemsize),
        )
        return array.copy()

    def _apply_sparse(self, sparse: JsonNode, base: np.ndarray, info: AccessorInfo) -> np.ndarray:
        """glTF 3.6.2.3: ``count`` strictly increasing indices and their replacement values."""
        count = sparse.integer("count", lo=1, hi=info.count)
        idx_node = sparse.child("indices", required=True)
        val_node = sparse.child("values", required=True)
        assert idx_node is not None and val_node is not None
        idx_type = idx_node.integer("componentType", lo=0)
        if idx_type not in INDEX_COMPONENT_TYPES:
            raise idx_node.error(
                f"sparse index componentType {idx_type} is not unsigned", "componentType"
            )
        idx_view = idx_node.index("bufferView", len(self.views), "bufferViews", required=True)
        val_view = val_node.index("bufferView", len(self.views), "bufferViews", required=True)
        assert idx_view is not None and val_view is not None
        indices = (
            self._view_slice(
                idx_view,
                idx_node.integer("byteOffset", 0),
                (count, 1),
                COMPONENT_DTYPES[idx_type],
                idx_node.pointer,
                strided=False,
            )
            .reshape(-1)
            .astype(np.int64)
        )
        values = self._view_slice(
            val_view,
            val_node.integer("byteOffset", 0),
            (count, info.components),
            base.dtype,
            val_node.pointer,
            strided=False,
        )
        if indices.size > 1 and not np.all(np.diff(indices) > 0):
            raise idx_node.error("sparse indices are not strictly increasing")
        if int(indices.max()) >= info.count:
            raise idx_node.error(
                f"sparse index {int(indices.max())} is out of range (accessor count {info.count})"
            )
        base[indices] = values  # base is this accessor's own fresh array
        return base


# --- materials, textures, images ------------------------------------------------------------
class MaterialReader:
    """Materials, and the textures, samplers and images they use. Textures and images enter the
    Scene on first use (in that order), so unused or unusable images are never decoded."""

    def __init__(
        self,
        ctx: LoadContext,
        root: JsonNode,
        scene: Scene,
        buffers: BufferStore,
        views: list[JsonNode],
        resolver: UriResolver,
    ) -> None:
        limits = ctx.limits
        self.ctx = ctx
        self.scene = scene
        self.buffers = buffers
        self.views = views
        self.resolver = resolver
        self.textures = root.objects("textures", max_items=limits.max_textures)
        self.images = root.objects("images", max_items=limits.max_textures)
        self.samplers = root.objects("samplers", max_items=limits.max_array_items)
        self.materials = root.objects("materials", max_items=limits.max_array_items)
        self._texture_index: dict[int, int] = {}
        self._image_index: dict[int, int] = {}
        self._pixels_left = limits.max_total_image_pixels

    def read_all(self) -> list[Material]:
        return [self.material(m) for m in self.materials]

    def material(self, node: JsonNode) -> Material:
        m = Material(name=node.string("name", ""))
        pbr = node.child("pbrMetallicRoughness")
        if pbr is not None:
            m.base_color_factor = _clamped(pbr, "baseColorFactor", (1.0, 1.0, 1.0, 1.0))  # type: ignore[assignment]
            m.base_color_texture = self.texture_ref(pbr, "baseColorTexture")
            m.metallic_factor = _clamped(pbr, "metallicFactor", (1.0,))[0]
            m.roughness_factor = _clamped(pbr, "roughnessFactor", (1.0,))[0]
            m.metallic_roughness_texture = self.texture_ref(pbr, "metallicRoughnessTexture")
        m.normal_texture = self.texture_ref(node, "normalTexture", scale_key="scale")
        m.occlusion_texture = self.texture_ref(node, "occlusionTexture", scale_key="strength")
        m.emissive_factor = _clamped(node, "emissiveFactor", (0.0, 0.0, 0.0), hi=math.inf)  # type: ignore[assignment]
        m.emissive_texture = self.texture_ref(node, "emissiveTexture")
        strength = node.extension("KHR_materials_emissive_strength")
        if strength is not None:
            m.emissive_strength = strength.number("emissiveStrength", 1.0, lo=0.0)
        m.alpha_mode = AlphaMode(node.choice("alphaMode", [a.value for a in AlphaMode], "OPAQUE"))
        m.alpha_cutoff = _clamped(node, "alphaCutoff", (0.5,))[0]
        m.double_sided = node.boolean("doubleSided", False)
        read_material_extensions(node, m, self)
        return m

    def texture_ref(
        self, owner: JsonNode, key: str, scale_key: str | None = None
    ) -> TextureRef | None:
        info = owner.child(key)
        if info is None:
            return None
        texture = info.index("index", len(self.textures), "textures", required=True)
        assert texture is not None
        texcoord = info.integer("texCoord", 0)
        transform = np.eye(3)
        ext = info.extension("KHR_texture_transform")
        if ext is not None:
            transform = texture_transform_matrix(
                ext.numbers("offset", 2, (0.0, 0.0)),
                ext.number("rotation", 0.0),
                ext.numbers("scale", 2, (1.0, 1.0)),
            )
            texcoord = ext.integer("texCoord", texcoord)
        if texcoord > 1:
            info.warn(f"TEXCOORD_{texcoord} is not supported (only 0 and 1); using 0", "texCoord")
            texcoord = 0
        scale = 1.0
        if scale_key == "scale":
            scale = info.number("scale", 1.0)
        elif scale_key == "strength":
            scale = _clamped(info, "strength", (1.0,))[0]
        return TextureRef(self.texture(texture), texcoord, transform, scale)

    def texture(self, index: int) -> int:
        if index not in self._texture_index:
            node = self.textures[index]
            source = texture_source(node, len(self.images), self.ctx.decoders)
            if source is None:
                raise node.error("texture has no source image froxel can use")
            sampler_index = node.index("sampler", len(self.samplers), "samplers")
            sampler = (
                Sampler() if sampler_index is None else self.sampler(self.samplers[sampler_index])
            )
            image = self.image(source)
            self.scene.textures.append(Texture(image, sampler, node.string("name", "")))
            self._texture_index[index] = len(self.scene.textures) - 1
        return self._texture_index[index]

    def sampler(self, node: JsonNode) -> Sampler:
        s = Sampler()
        mag = node.maybe_integer("magFilter")
        if mag is not None:
            if mag not in MAG_FILTERS:
                raise node.error(f"unknown magFilter {mag}", "magFilter")
            s.mag_filter = MAG_FILTERS[mag]
        minify = node.maybe_integer("minFilter")
        if minify is not None:
            if minify not in MIN_FILTERS:
                raise node.error(f"unknown minFilter {minify}", "minFilter")
            s.min_filter, s.mipmap_filter, s.use_mipmaps = MIN_FILTERS[minify]
        for key, attr in (("wrapS", "wrap_s"), ("wrapT", "wrap_t")):
            wrap = node.integer(key, 10497)
            if wrap not in WRAP_MODES:
                raise node.error(f"unknown {key} {wrap}", key)
            setattr(s, attr, WRAP_MODES[wrap])
        return s

    def image(self, index: int) -> int:
        if index not in self._image_index:
            node = self.images[index]
            data = self._image_bytes(node)
            pixels = decode_image(
                data,
                limits=self.ctx.limits,
                pixels_left=self._pixels_left,
                path=self.ctx.path,
                pointer=node.pointer,
            )
            self._pixels_left -= pixels.shape[0] * pixels.shape[1]
            self.scene.images.append(Image(pixels, node.string("name", "")))
            self._image_index[index] = len(self.scene.images) - 1
        return self._image_index[index]

    def _image_bytes(self, node: JsonNode) -> bytes | memoryview:
        has_uri, has_view = node.has("uri"), node.has("bufferView")
        if has_uri == has_view:
            raise node.error("an image needs exactly one of uri and bufferView")
        if has_uri:
            return self.resolver.read(
                node.string("uri"), node.at("uri"), self.ctx.limits.max_buffer_bytes
            )
        view_index = node.index("bufferView", len(self.views), "bufferViews")
        assert view_index is not None
        node.choice("mimeType", MIME_TYPES)
        return self.buffers.view_bytes(self.buffers.span(self.views[view_index]))


def texture_transform_matrix(
    offset: Sequence[float], rotation: float, scale: Sequence[float]
) -> np.ndarray:
    """KHR_texture_transform as the row-major 3x3 M with uv' = M (u, v, 1): M = T R S.

    R turns the UVs counter-clockwise as seen in the image (u right, v down), as the extension's
    text, the sample model TextureTransformTest and the common implementations (three.js,
    Babylon.js, Cesium, Blender) do: u' = u cos + v sin, v' = v cos - u sin. The extension's
    GLSL listing has the opposite sign (KhronosGroup/glTF issue #1563).
    """
    c, s = math.cos(rotation), math.sin(rotation)
    t = np.array([[1.0, 0.0, offset[0]], [0.0, 1.0, offset[1]], [0.0, 0.0, 1.0]])
    r = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    sc = np.diag([scale[0], scale[1], 1.0])
    return t @ r @ sc


def _clamped(
    node: JsonNode, key: str, default: tuple[float, ...], lo: float = 0.0, hi: float = 1.0
) -> tuple[float, ...]:
    """A factor (number or array); non-finite is an error, out of [lo, hi] is clamped with a
    warning."""
    if len(default) == 1:
        values: tuple[float, ...] = (node.number(key, default[0]),)
    else:
        values = node.numbers(key, len(default), default)
    clamped = tuple(min(max(v, lo), hi) for v in values)
    if clamped != values:
        node.warn(f"{list(values)} is outside [{lo}, {hi}]; clamped", key)
    return clamped


# --- meshes ----------------------------------------------------------------------------------
@dataclass
class GeometryBudget:
    """Running totals checked against the limits before each accessor is read."""

    limits: Limits
    primitives: int = 0
    vertices: int = 0
    indices: int = 0
    decoded_bytes: int = 0

    def add(self, node: JsonNode, vertices: int, indices: int, primitives: int = 1) -> None:
        """Counts a primitive (``primitives`` 0: only more vertices, e.g. morph targets)."""
        self.primitives += primitives
        self.vertices += vertices
        self.indices += indices
        for total, limit, name in (
            (self.primitives, self.limits.max_primitives, "max_primitives"),
            (self.vertices, self.limits.max_total_vertices, "max_total_vertices"),
            (self.indices, self.limits.max_total_indices, "max_total_indices"),
        ):
            if total > limit:
                raise node.error(f"the scene exceeds Limits.{name} = {limit}")

    def decoded(self, node: JsonNode, prim: Primitive, input_bytes: int) -> None:
        """Charge a decoded primitive's arrays against the geometry budget: at most
        max_geometry_ratio times the bytes read, plus max_geometry_base_bytes."""
        arrays = [prim.positions, prim.indices, prim.normals, prim.tangents, prim.colors]
        self.decoded_bytes += sum(a.nbytes for a in [*arrays, *prim.texcoords] if a is not None)
        allowed = self.limits.max_geometry_ratio * input_bytes + self.limits.max_geometry_base_bytes
        if self.decoded_bytes > allowed:
            raise node.error(
                f"decoded geometry reaches {self.decoded_bytes} bytes from {input_bytes} bytes "
                f"of files; the budget is {allowed} (Limits.max_geometry_ratio x input + "
                "Limits.max_geometry_base_bytes)"
            )


class MeshReader:
    """glTF meshes -> Mesh/Primitive: triangle lists with validated indices, normals and
    tangents generated where glTF says a client must, non-finite attributes repaired."""

    def __init__(
        self,
        ctx: LoadContext,
        accessors: AccessorReader,
        materials: list[Material],
        variants: int = 0,
    ) -> None:
        self.ctx = ctx
        self.accessors = accessors
        self.materials = materials
        self.variants = variants
        self.budget = GeometryBudget(ctx.limits)

    def mesh(self, node: JsonNode) -> Mesh:
        primitives = node.objects(
            "primitives", max_items=self.ctx.limits.max_primitives, required=True
        )
        if not primitives:
            raise node.error("a mesh needs at least one primitive", "primitives")
        out = [p for p in (self.primitive(p) for p in primitives) if p is not None]
        weights = check_mesh_targets(node, out)
        return Mesh(out, name=node.string("name", ""), weights=weights)

    def _draco(self, node: JsonNode, attributes: JsonNode) -> DracoPrimitive | None:
        ext = node.extension(DRACO)
        if ext is None or DRACO not in self.ctx.decoders:
            return None
        if not node.has("indices"):
            raise node.error("a Draco-compressed primitive needs an indices accessor")
        a = self.accessors
        return DracoPrimitive(ext, attributes, a, a.buffers, a.views)

    def _attribute(self, attributes: JsonNode, name: str) -> int | None:
        return attributes.index(name, len(self.accessors.accessors), "accessors")

    def primitive(self, node: JsonNode) -> Primitive | None:
        mode = node.integer("mode", MODE_TRIANGLES, lo=0, hi=6)
        attributes = node.child("attributes", required=True)
        assert attributes is not None
        material_index = node.index("material", len(self.materials), "materials")
        if mode < MODE_TRIANGLES:
            node.warn("points and lines are not drawn; primitive skipped", "mode", once="lines")
            return None
        pos_index = self._attribute(attributes, "POSITION")
        if pos_index is None:
            node.warn("primitive without POSITION skipped", "attributes")
            return None
        vertex_count = self.accessors.info(pos_index, ("VEC3",)).count
        index_accessor = node.index("indices", len(self.accessors.accessors), "accessors")
        index_count = (
            vertex_count
            if index_accessor is None
            else self.accessors.info(index_accessor, ("SCALAR",)).count
        )
        triangle_indices = index_count if mode == MODE_TRIANGLES else 3 * max(index_count - 2, 0)
        self.budget.add(node, vertex_count, triangle_indices)
        draco = self._draco(node, attributes)

        if draco is not None and draco.has("POSITION"):
            positions = draco.attribute("POSITION", pos_index, ("VEC3",))
        else:
            positions = self.accessors.floats(pos_index, ("VEC3",))
        if not np.all(np.isfinite(positions)):
            raise self.ctx.error(
                f"POSITION ({attributes.at('POSITION')}) has NaN or infinite values",
                self.accessors.accessors[pos_index].pointer,
            )
        if index_accessor is None:
            indices = np.arange(vertex_count, dtype=np.uint32)
        elif draco is not None:
            indices = draco.indices(index_count)
        else:
            indices = self.accessors.indices(index_accessor)
            if indices.size and int(indices.max()) >= vertex_count:
                raise self.ctx.error(
                    f"index {int(indices.max())} is out of range ({vertex_count} vertices)",
                    self.accessors.accessors[index_accessor].pointer,
                )
        if mode == MODE_TRIANGLES and indices.size % 3:
            raise node.error(
                f"{indices.size} triangle-list vertices is not a multiple of 3",
                "indices" if index_accessor is not None else None,
            )
        indices = triangle_list(indices, mode)
        if indices.size == 0:
            node.warn("primitive has no triangles; skipped")
            return None

        def vertex_attribute(name: str, types: Sequence[str]) -> np.ndarray | None:
            index = self._attribute(attributes, name)
            if index is None:
                return None
            count = self.accessors.info(index, types).count
            if count != vertex_count:
                raise attributes.error(
                    f"{name} has {count} elements but POSITION has {vertex_count}", name
                )
            if draco is not None and draco.has(name):
                return draco.attribute(name, index, tuple(types))
            return self.accessors.floats(index, types)

        normals = vertex_attribute("NORMAL", ("VEC3",))
        tangents = vertex_attribute("TANGENT", ("VEC4",))
        texcoords = [vertex_attribute(f"TEXCOORD_{i}", ("VEC2",)) for i in range(2)]
        colors = vertex_attribute("COLOR_0", ("VEC3", "VEC4"))

        normals = _valid_normals(normals, attributes)
        uvs = [_finite_or(uv, 0.0, attributes, f"TEXCOORD_{i}") for i, uv in enumerate(texcoords)]
        if uvs[1] is not None and uvs[0] is None:
            uvs[0] = np.zeros_like(uvs[1])
        if colors is not None:
            colors = _finite_or(colors, 1.0, attributes, "COLOR_0")
            assert colors is not None
            if colors.shape[1] == 3:
                colors = np.concatenate([colors, np.ones((vertex_count, 1), np.float32)], axis=1)

        joints, joint_weights = read_skin_sets(attributes, self.accessors, vertex_attribute)
        if node.has("targets"):
            targets = len(node.children("targets", max_items=self.ctx.limits.max_array_items))
            self.budget.add(node, vertex_count * targets, 0, primitives=0)
        variant_materials = read_variant_mappings(node, self.variants, len(self.materials))
        prim = Primitive(
            positions=positions,
            indices=indices,
            normals=normals,
            tangents=tangents,
            texcoords=[uv for uv in uvs if uv is not None],
            colors=colors,
            material=material_index,
            joints=joints,
            joint_weights=joint_weights,
            targets=read_targets(node, self.accessors, vertex_count),
            variant_materials=variant_materials,
            default_material=material_index,
        )
        if prim.normals is None:
            prim = flat_normals(prim)  # glTF 3.7.2.1: flat normals when NORMAL is absent
        assert prim.normals is not None
        if prim.tangents is not None:
            prim.tangents = _valid_tangents(prim.tangents, prim.normals, attributes)
        material = None if material_index is None else self.materials[material_index]
        uv_set = None if material is None else tangent_uv_set(material)
        if prim.tangents is None and uv_set is not None:
            if uv_set < len(prim.texcoords):
                prim = split_tangents(prim, uv_set)
            else:
                node.warn(f"the material's tangent space uses TEXCOORD_{uv_set}, which the "
                          "primitive lacks")  # fmt: skip
        self.budget.decoded(node, prim, self.ctx.input_bytes + self.accessors.buffers.loaded_bytes)
        return prim


def tangent_uv_set(m: Material) -> int | None:
    """The TEXCOORD set whose tangent frame a material needs (glTF 3.7.2.1: a client makes
    tangents when a normal texture needs them; KHR_materials_clearcoat's normal texture and
    KHR_materials_anisotropy's direction are given in the same frame), or None."""
    if m.normal_texture is not None:
        return m.normal_texture.texcoord
    if m.clearcoat is not None and m.clearcoat.normal_texture is not None:
        return m.clearcoat.normal_texture.texcoord
    if m.anisotropy is not None and m.anisotropy.strength > 0.0:
        t = m.anisotropy.texture
        return 0 if t is None else t.texcoord
    return None


def triangle_list(indices: np.ndarray, mode: int) -> np.ndarray:
    """Strip and fan indices as a triangle list, with glTF 3.7.2.1's winding:
    strip p_i = (v_i, v_{i+1+i%2}, v_{i+2-i%2}); fan p_i = (v_{i+1}, v_{i+2}, v_0)."""
    if mode == MODE_TRIANGLES:
        return indices
    n = indices.size - 2
    if n <= 0:
        return np.zeros(0, np.uint32)
    i = np.arange(n)
    if mode == MODE_TRIANGLE_STRIP:
        tris = np.stack([indices[i], indices[i + 1 + i % 2], indices[i + 2 - i % 2]], axis=1)
    else:
        tris = np.stack([indices[i + 1], indices[i + 2], np.full(n, indices[0])], axis=1)
    return tris.reshape(-1).astype(np.uint32)


def _valid_normals(normals: np.ndarray | None, attributes: JsonNode) -> np.ndarray | None:
    """Unit normals, or None (flat normals follow) when any is non-finite or zero."""
    if normals is None:
        return None
    length = np.linalg.norm(normals.astype(np.float64), axis=1)
    if not np.all(np.isfinite(length) & (length > 1e-12)):
        attributes.warn("NORMAL has NaN, infinite or zero vectors; flat normals used", "NORMAL")
        return None
    return (normals / length[:, None]).astype(np.float32)


def _valid_tangents(
    tangents: np.ndarray, normals: np.ndarray, attributes: JsonNode
) -> np.ndarray | None:
    """Tangents with w = +-1, or None (regenerated or dropped) when any is non-finite, zero or
    parallel to its normal, which would make the shader's Gram-Schmidt step divide by zero."""
    t = tangents.astype(np.float64)
    n = normals.astype(np.float64)
    ortho = t[:, :3] - n * np.einsum("ij,ij->i", n, t[:, :3])[:, None]
    ok = np.all(np.isfinite(t), axis=1) & (np.linalg.norm(ortho, axis=1) > 1e-6)
    if not np.all(ok):
        attributes.warn(
            "TANGENT has NaN, infinite, zero or normal-parallel vectors; tangents regenerated "
            "(or dropped where the material needs none)",
            "TANGENT",
        )
        return None
    out = tangents.copy()
    out[:, 3] = np.where(tangents[:, 3] < 0.0, -1.0, 1.0)
    return out


def _finite_or(
    values: np.ndarray | None, fill: float, attributes: JsonNode, name: str
) -> np.ndarray | None:
    if values is None or np.all(np.isfinite(values)):
        return values
    attributes.warn(f"{name} has NaN or infinite values; they are set to {fill}", name)
    return np.where(np.isfinite(values), values, np.float32(fill)).astype(np.float32)


# --- cameras and lights ----------------------------------------------------------------------
def read_camera(node: JsonNode) -> Camera:
    kind = node.choice("type", ("perspective", "orthographic"))
    cam = Camera(type=kind, name=node.string("name", ""))
    params = node.child(kind, required=True)
    assert params is not None
    if kind == "perspective":
        cam.yfov = params.number("yfov", lo=0.0, hi=math.pi, lo_exclusive=True)
        cam.aspect_ratio = params.maybe_number("aspectRatio", lo=0.0, lo_exclusive=True)
        cam.znear = params.number("znear", lo=0.0, lo_exclusive=True)
        cam.zfar = params.maybe_number("zfar", lo=cam.znear, lo_exclusive=True)
    else:
        cam.xmag = params.number("xmag")
        cam.ymag = params.number("ymag")
        for key in ("xmag", "ymag"):
            if getattr(cam, key) == 0.0:
                raise params.error(f"{key} must not be zero", key)
        cam.znear = params.number("znear", lo=0.0)
        cam.zfar = params.number("zfar", lo=cam.znear, lo_exclusive=True)
    return cam


def read_light(node: JsonNode) -> Light:
    """KHR_lights_punctual light; color clamped to [0, 1] like material factors."""
    kind = LightType(node.choice("type", [t.value for t in LightType]))
    light = Light(
        type=kind,
        color=_clamped(node, "color", (1.0, 1.0, 1.0)),  # type: ignore[arg-type]
        intensity=node.number("intensity", 1.0, lo=0.0),
        range=node.maybe_number("range", lo=0.0, lo_exclusive=True),
        name=node.string("name", ""),
    )
    if kind == LightType.SPOT:
        spot = node.child("spot", required=True)
        assert spot is not None
        light.outer_cone_angle = spot.number(
            "outerConeAngle", math.pi / 4, lo=0.0, hi=math.pi / 2, lo_exclusive=True
        )
        light.inner_cone_angle = spot.number(
            "innerConeAngle", 0.0, lo=0.0, hi=light.outer_cone_angle
        )
        if light.inner_cone_angle >= light.outer_cone_angle:
            raise spot.error("innerConeAngle must be smaller than outerConeAngle", "innerConeAngle")
    return light


# --- nodes and scenes ------------------------------------------------------------------------
class NodeReader:
    """Nodes with local matrices, and the checks that make the hierarchy a forest: every index in
    range, at most one parent each, no cycles, depth within the limit (all iterative)."""

    def __init__(
        self,
        ctx: LoadContext,
        nodes: list[JsonNode],
        counts: dict[str, int],
        meshes: list[Mesh] | None = None,
    ) -> None:
        self.ctx = ctx
        self.json = nodes
        self.counts = counts
        self.meshes = meshes or []

    def read(self) -> list[Node]:
        # The structure first: a hostile hierarchy fails before any matrix is built.
        children = [n.indices("children", len(self.json), "nodes") for n in self.json]
        self._check_forest(children)
        return [self._node(n, c) for n, c in zip(self.json, children, strict=True)]

    def _node(self, node: JsonNode, children: list[int]) -> Node:
        out = Node(name=node.string("name", ""), matrix=node_matrix(node), children=children)
        out.trs = node_trs(node)
        out.mesh = node.index("mesh", self.counts["meshes"], "meshes")
        out.camera = node.index("camera", self.counts["cameras"], "cameras")
        out.skin = node.index("skin", self.counts["skins"], "skins")
        if out.mesh is not None:
            prims = self.meshes[out.mesh].primitives if self.meshes else []
            out.weights = read_node_weights(node, max((len(p.targets) for p in prims), default=0))
        lights = node.extension("KHR_lights_punctual")
        if lights is not None:
            out.light = lights.index("light", self.counts["lights"], "lights", required=True)
        extras = node.value.get("extras")
        if isinstance(extras, dict) and SEMANTIC_KEY in extras:
            try:
                out.semantic_class = parse_class(extras[SEMANTIC_KEY])
            except ValueError as exc:
                node.warn(f"{exc}; the node gets no semantic class", "extras")
        return out

    def _check_forest(self, children: list[list[int]]) -> None:
        parent = [-1] * len(children)
        for p, kids in enumerate(children):
            for k, child in enumerate(kids):
                where = self.json[p].at("children") + f"/{k}"
                if child == p:
                    raise self.ctx.error(f"node {p} is its own child", where)
                if parent[child] == p:
                    raise self.ctx.error(f"node {p} lists child {child} twice", where)
                if parent[child] != -1:
                    raise self.ctx.error(
                        f"node {child} has two parents (nodes {parent[child]} and {p})", where
                    )
                parent[child] = p
        depth = [0] * len(children)
        stack = [i for i in range(len(children)) if parent[i] == -1]
        for i in stack:
            depth[i] = 1
        while stack:
            p = stack.pop()
            for child in children[p]:
                depth[child] = depth[p] + 1
                if depth[child] > self.ctx.limits.max_node_depth:
                    raise self.ctx.error(
                        f"node hierarchy deeper than {self.ctx.limits.max_node_depth} "
                        "(Limits.max_node_depth)",
                        self.json[child].pointer,
                    )
                stack.append(child)
        unreached = [i for i in range(len(children)) if depth[i] == 0]
        if unreached:  # every node of a forest is reached from a root: these hang off a cycle
            seen, i = set(), unreached[0]
            while i not in seen:
                seen.add(i)
                i = parent[i]
            raise self.ctx.error(
                f"the node hierarchy has a cycle through node {i}", self.json[i].pointer
            )

    def check_world_matrices(self, scene: Scene) -> None:
        """Finite local matrices can still multiply to an overflow; the GPU gets float32. A
        camera's frame must have three independent axes (a scale of 0 collapses it), since
        its view matrix is the inverse."""
        for inst in scene.walk():
            if not np.all(np.abs(inst.world) <= FLOAT32_MAX):
                raise self.ctx.error(
                    "the world matrix overflows float32 (its ancestors' transforms multiply to "
                    "a value beyond 3.4e38)",
                    self.json[inst.node].pointer,
                )
            if scene.nodes[inst.node].camera is not None and not _has_frame(inst.world):
                raise self.ctx.error(
                    "the camera's world matrix is singular (a scale of 0 on it or an ancestor): "
                    "it has no view direction",
                    self.json[inst.node].pointer,
                )

    def roots(self, root: JsonNode, nodes: list[Node]) -> tuple[list[int], str]:
        """The nodes of the default scene (else scene 0, else every parentless node)."""
        scenes = root.objects("scenes", max_items=self.ctx.limits.max_array_items)
        chosen = root.index("scene", len(scenes), "scenes")
        if chosen is None and not scenes:
            has_parent = {c for n in nodes for c in n.children}
            return [i for i in range(len(nodes)) if i not in has_parent], ""
        scene = scenes[0 if chosen is None else chosen]
        roots = scene.indices("nodes", len(nodes), "nodes")
        children = {c for n in nodes for c in n.children}
        for k, r in enumerate(roots):
            if r in children:
                raise self.ctx.error(
                    f"node {r} is a child of another node, so it cannot be a root",
                    f"{scene.at('nodes')}/{k}",
                )
        if len(set(roots)) != len(roots):
            raise scene.error("a node is listed twice", "nodes")
        return roots, scene.string("name", "")


def node_trs(node: JsonNode) -> TRS | None:
    """The node's TRS (None when it has a matrix): what animations change."""
    if node.has("matrix"):
        return None
    t = node.numbers("translation", 3, (0.0, 0.0, 0.0))
    r = node.numbers("rotation", 4, (0.0, 0.0, 0.0, 1.0))
    s = node.numbers("scale", 3, (1.0, 1.0, 1.0))
    return TRS((t[0], t[1], t[2]), (r[0], r[1], r[2], r[3]), (s[0], s[1], s[2]))


def _has_frame(world: np.ndarray) -> bool:
    """Whether the 3x3 part of ``world`` has three independent axes once each is normalised
    (a camera ignores scale, so only its directions must survive)."""
    axes = world[:3, :3].astype(np.float64)
    norms = np.linalg.norm(axes, axis=0)
    if not np.all(norms > 0.0):
        return False
    return bool(abs(np.linalg.det(axes / norms)) > 1e-6)


def node_matrix(node: JsonNode) -> np.ndarray:
    """The local matrix (row-major 4x4) from ``matrix`` (column-major in the file) or TRS."""
    if node.has("matrix"):
        if any(node.has(k) for k in ("translation", "rotation", "scale")):
            node.warn("node has both matrix and TRS; the matrix is used", "matrix")
        m = np.array(node.numbers("matrix", 16, ()), dtype=float).reshape(4, 4).T
        if not np.allclose(m[3], (0.0, 0.0, 0.0, 1.0), atol=1e-6):
            raise node.error("matrix is not affine (its last row is not 0, 0, 0, 1)", "matrix")
        m[3] = (0.0, 0.0, 0.0, 1.0)
        return m
    if not any(node.has(k) for k in ("translation", "rotation", "scale")):
        return np.eye(4)
    t = node.numbers("translation", 3, (0.0, 0.0, 0.0))
    r = node.numbers("rotation", 4, (0.0, 0.0, 0.0, 1.0))
    s = node.numbers("scale", 3, (1.0, 1.0, 1.0))
    matrix = trs(t, r, s)
    if not np.all(np.isfinite(matrix)):
        raise node.error("TRS overflows to a non-finite matrix")
    return matrix


# --- document level ----------------------------------------------------------------------------
def _check_asset(root: JsonNode) -> None:
    asset = root.child("asset", required=True)
    assert asset is not None
    asset.string("version")
    for key in ("version", "minVersion"):
        if not asset.has(key):
            continue
        version = asset.string(key)
        match = re.fullmatch(r"(\d+)\.(\d+)", version)
        if match is None:
            raise asset.error(f"{version!r} is not a version like 2.0", key)
        major, minor = int(match.group(1)), int(match.group(2))
        if major != 2 or (key == "minVersion" and minor > 0):
            raise UnsupportedError(
                f"glTF {version} is not supported (2.0 is)", root.ctx.path, asset.at(key)
            )


def _check_extensions(root: JsonNode) -> set[str]:
    """Required extensions froxel lacks are an error; optional ones a warning each. Returns
    the compression extensions this load decodes."""
    limit = root.ctx.limits.max_array_items
    required = root.strings("extensionsRequired", limit)
    missing = sorted(set(required) - SUPPORTED_EXTENSIONS)
    if missing:
        raise UnsupportedError(
            f"required extension(s) not supported: {', '.join(missing)}",
            root.ctx.path,
            "/extensionsRequired",
        )
    seen: set[str] = set()
    used = root.strings("extensionsUsed", limit)
    for i, name in enumerate(used):
        if name not in SUPPORTED_EXTENSIONS and name not in seen:
            seen.add(name)
            root.ctx.warn(
                f"optional extension {name} is not supported and is ignored",
                f"/extensionsUsed/{i}",
            )
    return check_libraries(root, required, used)


def load_gltf(
    path: str | Path,
    *,
    limits: Limits | None = None,
    allow_paths: Iterable[str | Path] = (),
) -> Scene:
    """Loads a glTF 2.0 file (.gltf or .glb) into a Scene.

    Args:
        path: the .gltf or .glb file.
        limits: resource limits (``froxel.scene.limits.Limits``); defaults in docs/gltf.md.
        allow_paths: folders outside the asset's own that its URIs may read from (absolute
            paths and file: URIs included). Remote URIs are always refused.

    Raises:
        AssetError: the file is malformed, hostile or exceeds a limit; the message names the
            file and the JSON pointer or byte offset.
        UnsupportedError: the file needs a feature froxel lacks (a required extension).

    Repairs (non-finite normals, clamped factors, ...) and ignored features give AssetWarning.
    """
    file = Path(path)
    ctx = LoadContext(file, limits or DEFAULT_LIMITS)
    data = read_regular_file(ctx, file, ctx.limits.max_file_bytes, None)
    json_bytes, glb_bin, json_offset = _read_container(ctx, data)
    root = _parse_json(ctx, json_bytes, json_offset)
    _check_asset(root)
    ctx.decoders = _check_extensions(root)

    lim = ctx.limits
    resolver = UriResolver(ctx, file.resolve().parent, allow_paths)
    buffers = BufferStore(
        ctx, root.objects("buffers", max_items=lim.max_array_items), glb_bin, resolver
    )
    views = root.objects("bufferViews", max_items=lim.max_array_items)
    accessors = AccessorReader(
        ctx, root.objects("accessors", max_items=lim.max_array_items), views, buffers
    )

    scene = Scene(source=file, name=file.stem)
    scene.materials = MaterialReader(ctx, root, scene, buffers, views, resolver).read_all()
    warn_unrendered(root)
    scene.variants = read_variants(root)
    mesh_reader = MeshReader(ctx, accessors, scene.materials, len(scene.variants))
    scene.meshes = [
        mesh_reader.mesh(m) for m in root.objects("meshes", max_items=lim.max_array_items)
    ]
    scene.cameras = [read_camera(c) for c in root.objects("cameras", max_items=lim.max_array_items)]
    light_ext = root.extension("KHR_lights_punctual")
    if light_ext is not None:
        scene.lights = [
            read_light(n) for n in light_ext.objects("lights", max_items=lim.max_array_items)
        ]
    node_json = root.objects("nodes", max_items=lim.max_nodes)
    scene.skins = read_skins(root, accessors, len(node_json))
    counts = {
        "meshes": len(scene.meshes),
        "cameras": len(scene.cameras),
        "lights": len(scene.lights),
        "skins": len(scene.skins),
    }
    reader = NodeReader(ctx, node_json, counts, scene.meshes)
    scene.nodes = reader.read()
    scene.roots, scene_name = reader.roots(root, scene.nodes)
    scene.name = scene_name or scene.name
    if "EXT_mesh_gpu_instancing" in ctx.decoders:
        expand_instancing(node_json, scene, accessors, lim.max_nodes)
    reader.check_world_matrices(scene)
    check_skinned_nodes(node_json, scene)
    check_deformed_copies(node_json, scene, lim)
    scene.animations = read_animations(root, accessors, node_json, scene)
    scene.inputs = list(ctx.files)
    return scene
