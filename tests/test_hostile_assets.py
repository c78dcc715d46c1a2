"""A corpus of malformed and hostile glTF assets, generated here: each must fail with an
AssetError naming the file and, where there is one, the JSON pointer or byte offset, within a
time bound and without large allocations."""

from __future__ import annotations

import json
import os
import resource
import struct
import subprocess
import sys
import tracemalloc
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import froxel
from froxel.app.cli import build_parser, main
from froxel.errors import AssetError, UnsupportedError
from froxel.scene.gltf import load_gltf
from froxel.scene.limits import Limits
from tests.gltf_builder import (
    QUAD_INDICES,
    QUAD_NORMALS,
    QUAD_POSITIONS,
    QUAD_UVS,
    GltfBuilder,
    jpeg_bytes,
    pack_glb,
    png_bytes,
)

# Python heap (numpy included) a failing load may use, and growth of the process's peak RSS
# (which also sees Pillow's and zlib's C allocations).
MAX_TRACED_BYTES = 64 * 2**20
MAX_RSS_GROWTH_KIB = 256 * 1024


def base() -> GltfBuilder:
    """A valid textured quad. Image 0 is bufferView 0; accessors 0-3 are POSITION, NORMAL,
    TEXCOORD_0 and indices (bufferViews 1-4)."""
    b = GltfBuilder()
    tex = b.texture(np.full((2, 2, 4), 200, np.uint8))
    mat = b.material(pbrMetallicRoughness={"baseColorTexture": {"index": tex}})
    prim = b.primitive(
        QUAD_POSITIONS,
        normals=QUAD_NORMALS,
        texcoords=(QUAD_UVS,),
        indices=QUAD_INDICES,
        material=mat,
    )
    b.scene([b.node(mesh=b.mesh(prim))], default=True)
    return b


@dataclass(frozen=True)
class Hostile:
    build: Callable[[Path], Path]
    where: str | None  # expected in the message: a JSON pointer or "(byte N)"
    limits: Limits | None = None
    error: type[AssetError] = AssetError
    allow_paths: tuple[str, ...] = ()


CASES: dict[str, Hostile] = {}


def hostile(
    where: str | None = None, *, limits: Limits | None = None, error: type[AssetError] = AssetError
) -> Callable[[Callable[[Path], Path]], Callable[[Path], Path]]:
    def register(build: Callable[[Path], Path]) -> Callable[[Path], Path]:
        CASES[build.__name__] = Hostile(build, where, limits, error)
        return build

    return register


def mutated(tmp: Path, mutate: Callable[[dict], object]) -> Path:
    """The base asset as .gltf + .bin, its JSON edited by ``mutate``."""
    path = base().write_gltf(tmp / "asset.gltf")
    doc = json.loads(path.read_text())
    mutate(doc)
    path.write_text(json.dumps(doc))
    return path


def raw_json(tmp: Path, text: str | bytes, name: str = "asset.gltf") -> Path:
    path = tmp / name
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    return path


def glb_file(tmp: Path, data: bytes) -> Path:
    return raw_json(tmp, data, "asset.glb")


def bin_chunk_offset(data: bytes) -> int:
    """Where a GLB's BIN chunk header starts: after the header and the JSON chunk."""
    return 20 + struct.unpack_from("<I", data, 12)[0]


def with_length(data: bytes) -> bytes:
    """``data`` with the GLB header's total length made to match its size."""
    return data[:8] + struct.pack("<I", len(data)) + data[12:]


def set_in(doc: dict, path: str, value: object) -> None:
    """Sets doc at a slash-separated path (array indices as numbers)."""
    *parents, last = path.split("/")
    node: object = doc
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]  # type: ignore[index]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value  # type: ignore[index]


def setter(path: str, value: object) -> Callable[[Path], Path]:
    return lambda tmp: mutated(tmp, lambda d: set_in(d, path, value))


def deleter(path: str) -> Callable[[Path], Path]:
    def mutate(doc: dict) -> None:
        *parents, last = path.split("/")
        node: object = doc
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node[key]  # type: ignore[index]
        del node[last]  # type: ignore[index,arg-type]

    return lambda tmp: mutated(tmp, mutate)


def png_chunk(kind: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(kind + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def crafted_png(width: int, height: int, idat: bytes, bit_depth: int = 8) -> bytes:
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, 0, 0, 0, 0)  # greyscale
    return (
        b"\x89PNG\r\n\x1a\n"
        + png_chunk(b"IHDR", ihdr)
        + png_chunk(b"IDAT", idat)
        + png_chunk(b"IEND", b"")
    )


@cache
def bomb_png(size: int) -> bytes:
    """A real decompression bomb: size x size 1-bit pixels (4 size^2 bytes as RGBA8) whose
    compressed zeros take a few kB."""
    row = b"\0" * (1 + size // 8)  # filter byte + packed bits
    z = zlib.compressobj(9)
    body = b"".join(z.compress(row * 1000) for _ in range(size // 1000)) + z.flush()
    return crafted_png(size, size, body, bit_depth=1)


def with_image(data: bytes, mime: str = "image/png") -> Callable[[Path], Path]:
    def build(tmp: Path) -> Path:
        b = base()
        b.doc["images"][0] = {"bufferView": b.buffer_view(data), "mimeType": mime}
        return b.write_gltf(tmp / "asset.gltf")

    return build


def with_buffer_uri(
    uri: str, tmp_setup: Callable[[Path], None] | None = None
) -> Callable[[Path], Path]:
    """The asset in tmp/model with buffer 0 at ``uri``; ``tmp_setup`` prepares tmp itself."""

    def build(tmp: Path) -> Path:
        model = tmp / "model"
        model.mkdir()
        if tmp_setup is not None:
            tmp_setup(tmp)
        return mutated(model, lambda d: set_in(d, "buffers/0/uri", uri))

    return build


def with_image_uri(uri: str) -> Callable[[Path], Path]:
    return setter("images/0", {"uri": uri})


def secret(tmp: Path) -> None:
    (tmp / "secret.bin").write_bytes(b"\0" * 4096)


# --- GLB container -----------------------------------------------------------------------
BASE_GLB = base().glb_bytes()
BASE_BIN_HEADER = bin_chunk_offset(BASE_GLB)
PADDED_JSON = json.dumps(base().document(None)).encode()
PADDED_JSON += b" " * (-len(PADDED_JSON) % 4)
PADDED_BIN = bytes(base().bin) + b"\0" * (-len(base().bin) % 4)

CASES["glb_wrong_magic"] = Hostile(
    lambda t: glb_file(t, b"glTX" + base().glb_bytes()[4:]), "(byte 0)"
)
CASES["glb_empty_file"] = Hostile(lambda t: glb_file(t, b""), "(byte 0)")
CASES["glb_version_1"] = Hostile(
    lambda t: glb_file(t, pack_glb(base().document(None), bytes(base().bin), version=1)),
    "(byte 4)",
    error=UnsupportedError,
)
CASES["glb_length_too_large"] = Hostile(
    lambda t: glb_file(t, pack_glb(base().document(None), bytes(base().bin), length=10**6)),
    "(byte 8)",
)
CASES["glb_length_4gb"] = Hostile(
    lambda t: glb_file(t, pack_glb(base().document(None), None, length=2**32 - 1)), "(byte 8)"
)
CASES["glb_truncated_header"] = Hostile(lambda t: glb_file(t, base().glb_bytes()[:10]), "(byte 10)")


@hostile("(byte 12)")
def glb_truncated_json_chunk(tmp: Path) -> Path:
    return glb_file(tmp, with_length(base().glb_bytes()[:40]))


CASES["glb_truncated_bin_chunk"] = Hostile(
    lambda t: glb_file(t, with_length(BASE_GLB[: BASE_BIN_HEADER + 8 + 20])),
    f"(byte {BASE_BIN_HEADER})",
)


@hostile("(byte 8)")
def glb_truncated_without_header_fix(tmp: Path) -> Path:
    return glb_file(tmp, base().glb_bytes()[:-7])


@hostile("(byte 12)")
def glb_unaligned_json_chunk(tmp: Path) -> Path:
    text = json.dumps(base().document(None)).encode() + b"   "
    text += b" " * ((-len(text) % 4) + 1)  # one past a multiple of 4
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    return glb_file(tmp, with_length(b"glTF" + struct.pack("<II", 2, 0) + body))


@hostile("(byte 12)")
def glb_first_chunk_is_bin(tmp: Path) -> Path:
    body = struct.pack("<II", 4, 0x004E4942) + b"\0" * 4
    return glb_file(tmp, with_length(b"glTF" + struct.pack("<II", 2, 0) + body))


CASES["glb_two_json_chunks"] = Hostile(
    lambda t: glb_file(t, pack_glb(PADDED_JSON, None, extra_chunks=((0x4E4F534A, PADDED_JSON),))),
    f"(byte {20 + len(PADDED_JSON)})",
)
CASES["glb_bin_not_second"] = Hostile(
    lambda t: glb_file(
        t,
        pack_glb(PADDED_JSON, None, extra_chunks=((0x12345678, b"junk"), (0x004E4942, PADDED_BIN))),
    ),
    f"(byte {20 + len(PADDED_JSON) + 12})",
)
CASES["glb_stray_bytes_after_chunks"] = Hostile(
    lambda t: glb_file(t, with_length(BASE_GLB + b"\0\0\0\0")), f"(byte {len(BASE_GLB)})"
)


@hostile("/buffers/0/byteLength")
def glb_buffer_longer_than_bin(tmp: Path) -> Path:
    b = base()
    doc = b.document(None)
    doc["buffers"][0]["byteLength"] += 64
    return glb_file(tmp, pack_glb(doc, bytes(b.bin)))


@hostile("/buffers/0")
def glb_buffer_without_uri_or_bin(tmp: Path) -> Path:
    return glb_file(tmp, pack_glb(base().document(None), None))


@hostile("/buffers/1")
def gltf_buffer_without_uri(tmp: Path) -> Path:
    return mutated(tmp, lambda d: d["buffers"].append({"byteLength": 4}))


# --- JSON ------------------------------------------------------------------------------
CASES["json_syntax_error"] = Hostile(
    lambda t: raw_json(t, '{"asset": {"version": "2.0"},'), "(byte 29)"
)
CASES["json_not_an_object"] = Hostile(lambda t: raw_json(t, "[1, 2]"), None)
CASES["json_not_utf8"] = Hostile(lambda t: raw_json(t, b'{"asset": "\xff\xfe"}'), "(byte 11)")
CASES["json_nan_literal"] = Hostile(
    lambda t: raw_json(t, '{"asset": {"version": "2.0"}, "x": NaN}'), None
)
CASES["json_nesting_bomb"] = Hostile(lambda t: raw_json(t, "[" * 200_000), None)
CASES["json_nesting_over_limit"] = Hostile(
    lambda t: raw_json(t, '{"asset": {"version": "2.0"}, "extras": ' + "[" * 80 + "]" * 80 + "}"),
    None,
)
CASES["json_integer_with_5000_digits"] = Hostile(
    lambda t: raw_json(t, '{"asset": {"version": "2.0"}, "scene": ' + "9" * 5000 + "}"), None
)
CASES["json_too_large"] = Hostile(
    lambda t: base().write_gltf(t / "asset.gltf", embed=True), None, Limits(max_json_bytes=256)
)
CASES["file_too_large"] = Hostile(
    lambda t: base().write_glb(t / "asset.glb"), None, Limits(max_file_bytes=100)
)
CASES["asset_missing"] = Hostile(deleter("asset"), "'asset'")
CASES["asset_version_3"] = Hostile(
    setter("asset/version", "3.0"), "/asset/version", error=UnsupportedError
)
CASES["asset_version_is_a_number"] = Hostile(setter("asset/version", 2.0), "/asset/version")
CASES["asset_min_version_2_1"] = Hostile(
    setter("asset/minVersion", "2.1"), "/asset/minVersion", error=UnsupportedError
)


@hostile(None)
def path_is_a_directory(tmp: Path) -> Path:
    (tmp / "dir.gltf").mkdir()
    return tmp / "dir.gltf"


# --- wrong JSON types --------------------------------------------------------------------
CASES["accessors_is_an_object"] = Hostile(setter("accessors", {}), "/accessors")
CASES["accessor_is_a_number"] = Hostile(setter("accessors/0", 7), "/accessors/0")
CASES["count_is_a_string"] = Hostile(setter("accessors/0/count", "4"), "/accessors/0/count")
CASES["count_is_a_boolean"] = Hostile(setter("accessors/0/count", True), "/accessors/0/count")
CASES["count_is_fractional"] = Hostile(setter("accessors/0/count", 3.5), "/accessors/0/count")
CASES["count_is_null"] = Hostile(setter("accessors/0/count", None), "/accessors/0/count")
CASES["component_type_unknown"] = Hostile(
    setter("accessors/0/componentType", 5124), "/accessors/0/componentType"
)
CASES["accessor_type_unknown"] = Hostile(setter("accessors/0/type", "VEC5"), "/accessors/0/type")
CASES["position_is_vec2"] = Hostile(setter("accessors/0/type", "VEC2"), "/accessors/0/type")
CASES["normalized_float"] = Hostile(
    setter("accessors/1/normalized", True), "/accessors/1/normalized"
)
CASES["matrix_has_15_numbers"] = Hostile(setter("nodes/0/matrix", [1.0] * 15), "/nodes/0/matrix")
CASES["rotation_is_a_string"] = Hostile(setter("nodes/0/rotation", "xyzw"), "/nodes/0/rotation")
CASES["translation_element_is_a_string"] = Hostile(
    setter("nodes/0/translation", [0, "a", 0]), "/nodes/0/translation/1"
)
CASES["children_is_a_string"] = Hostile(setter("nodes/0/children", "1"), "/nodes/0/children")
CASES["child_index_is_a_string"] = Hostile(
    lambda t: mutated(t, lambda d: (d["nodes"].append({}), set_in(d, "nodes/0/children", ["1"]))),
    "/nodes/0/children/0",
)
CASES["base_color_factor_is_a_string"] = Hostile(
    setter("materials/0/pbrMetallicRoughness/baseColorFactor", "red"),
    "/materials/0/pbrMetallicRoughness/baseColorFactor",
)
CASES["primitives_is_an_object"] = Hostile(
    setter("meshes/0/primitives", {}), "/meshes/0/primitives"
)
CASES["primitives_empty"] = Hostile(setter("meshes/0/primitives", []), "/meshes/0/primitives")
CASES["attributes_is_null"] = Hostile(
    setter("meshes/0/primitives/0/attributes", None), "/meshes/0/primitives/0/attributes"
)
CASES["attributes_missing"] = Hostile(
    deleter("meshes/0/primitives/0/attributes"), "/meshes/0/primitives/0"
)
CASES["attribute_index_is_a_string"] = Hostile(
    setter("meshes/0/primitives/0/attributes/NORMAL", "1"),
    "/meshes/0/primitives/0/attributes/NORMAL",
)
CASES["node_name_is_a_number"] = Hostile(setter("nodes/0/name", 5), "/nodes/0/name")
CASES["double_sided_is_an_int"] = Hostile(
    setter("materials/0/doubleSided", 1), "/materials/0/doubleSided"
)
CASES["alpha_mode_unknown"] = Hostile(
    setter("materials/0/alphaMode", "GLASS"), "/materials/0/alphaMode"
)
CASES["extensions_required_is_a_string"] = Hostile(
    setter("extensionsRequired", "KHR_x"), "/extensionsRequired"
)
CASES["extensions_used_holds_a_number"] = Hostile(
    setter("extensionsUsed", [3]), "/extensionsUsed/0"
)
CASES["extensions_is_an_array"] = Hostile(setter("nodes/0/extensions", []), "/nodes/0/extensions")
CASES["uri_is_a_number"] = Hostile(setter("buffers/0/uri", 12), "/buffers/0/uri")

# --- out-of-range numbers and indices ------------------------------------------------------
CASES["count_negative"] = Hostile(setter("accessors/0/count", -1), "/accessors/0/count")
CASES["count_zero"] = Hostile(setter("accessors/0/count", 0), "/accessors/0/count")
CASES["accessor_offset_past_view"] = Hostile(
    setter("accessors/0/byteOffset", 10**6), "/accessors/0"
)
CASES["accessor_count_past_view"] = Hostile(setter("accessors/0/count", 1000), "/accessors/0")
CASES["accessor_offset_negative"] = Hostile(
    setter("accessors/0/byteOffset", -12), "/accessors/0/byteOffset"
)
CASES["view_outside_buffer"] = Hostile(
    setter("bufferViews/1/byteLength", 10**6), "/bufferViews/1/byteLength"
)
CASES["view_offset_negative"] = Hostile(
    setter("bufferViews/1/byteOffset", -4), "/bufferViews/1/byteOffset"
)
CASES["view_index_out_of_range"] = Hostile(
    setter("accessors/0/bufferView", 99), "/accessors/0/bufferView"
)
CASES["buffer_index_out_of_range"] = Hostile(
    setter("bufferViews/1/buffer", 3), "/bufferViews/1/buffer"
)
CASES["stride_smaller_than_element"] = Hostile(
    setter("bufferViews/1/byteStride", 4), "/bufferViews/1/byteStride"
)
CASES["stride_not_multiple_of_4"] = Hostile(
    setter("bufferViews/1/byteStride", 13), "/bufferViews/1/byteStride"
)
CASES["stride_beyond_252"] = Hostile(
    setter("bufferViews/1/byteStride", 256), "/bufferViews/1/byteStride"
)
CASES["mesh_index_out_of_range"] = Hostile(setter("nodes/0/mesh", 5), "/nodes/0/mesh")
CASES["mesh_index_negative"] = Hostile(setter("nodes/0/mesh", -1), "/nodes/0/mesh")
CASES["material_index_out_of_range"] = Hostile(
    setter("meshes/0/primitives/0/material", 2), "/meshes/0/primitives/0/material"
)
CASES["texture_index_out_of_range"] = Hostile(
    setter("materials/0/pbrMetallicRoughness/baseColorTexture/index", 9),
    "/materials/0/pbrMetallicRoughness/baseColorTexture/index",
)
CASES["texcoord_negative"] = Hostile(
    setter("materials/0/pbrMetallicRoughness/baseColorTexture/texCoord", -1),
    "/materials/0/pbrMetallicRoughness/baseColorTexture/texCoord",
)
CASES["image_source_out_of_range"] = Hostile(setter("textures/0/source", 4), "/textures/0/source")
CASES["texture_without_source"] = Hostile(deleter("textures/0/source"), "/textures/0")
CASES["primitive_mode_9"] = Hostile(
    setter("meshes/0/primitives/0/mode", 9), "/meshes/0/primitives/0/mode"
)
CASES["indices_signed"] = Hostile(
    setter("accessors/3/componentType", 5122), "/accessors/3/componentType"
)
CASES["indices_float"] = Hostile(setter("accessors/3/componentType", 5126), "/accessors/3")
CASES["indices_not_multiple_of_3"] = Hostile(
    setter("accessors/3/count", 4), "/meshes/0/primitives/0/indices"
)
CASES["scene_index_out_of_range"] = Hostile(setter("scene", 5), "/scene")
CASES["scene_node_out_of_range"] = Hostile(setter("scenes/0/nodes", [3]), "/scenes/0/nodes/0")


@hostile("/accessors/4")  # the new index accessor
def index_beyond_vertex_count(tmp: Path) -> Path:
    b = base()
    b.doc["meshes"][0]["primitives"][0]["indices"] = b.accessor(
        np.array([0, 1, 99], np.uint32), component_type=5125
    )
    return b.write_gltf(tmp / "asset.gltf")


@hostile("/meshes/0/primitives/0/attributes/NORMAL")
def attribute_count_mismatch(tmp: Path) -> Path:
    b = base()
    normals = b.accessor(np.tile(QUAD_NORMALS, (2, 1)))
    b.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = normals
    return b.write_gltf(tmp / "asset.gltf")


# --- huge declared sizes ------------------------------------------------------------------
CASES["buffer_declares_4gb"] = Hostile(
    setter("buffers/0/byteLength", 4 * 2**30), "/buffers/0/byteLength"
)
CASES["buffer_declares_more_than_file"] = Hostile(
    lambda t: mutated(
        t, lambda d: set_in(d, "buffers/0/byteLength", d["buffers"][0]["byteLength"] + 100)
    ),
    "/buffers/0/byteLength",
)
CASES["accessor_count_2_40"] = Hostile(setter("accessors/0/count", 2**40), "/accessors/0/count")
CASES["view_length_2_62"] = Hostile(
    setter("bufferViews/1/byteLength", 2**62), "/bufferViews/1/byteLength"
)
CASES["buffers_total_over_limit"] = Hostile(
    lambda t: mutated(
        t, lambda d: d["buffers"].extend({"byteLength": 2**29, "uri": "x.bin"} for _ in range(4))
    ),
    "/buffers/4/byteLength",
)
CASES["too_many_nodes"] = Hostile(
    lambda t: mutated(t, lambda d: d["nodes"].extend({} for _ in range(20))),
    "/nodes",
    Limits(max_nodes=10),
)
CASES["too_many_textures"] = Hostile(
    lambda t: mutated(t, lambda d: d["textures"].extend({"source": 0} for _ in range(8))),
    "/textures",
    Limits(max_textures=4),
)
CASES["too_many_primitives"] = Hostile(
    lambda t: mutated(
        t, lambda d: d["meshes"][0]["primitives"].extend([d["meshes"][0]["primitives"][0]] * 3)
    ),
    "/meshes/0/primitives",
    Limits(max_primitives=2),
)
CASES["too_many_indices"] = Hostile(
    lambda t: base().write_gltf(t / "asset.gltf"),
    "/meshes/0/primitives/0",
    Limits(max_total_indices=5),
)
CASES["image_data_uri_over_limit"] = Hostile(
    lambda t: mutated(
        t, lambda d: set_in(d, "images/0", {"uri": "data:image/png;base64," + "A" * 4000})
    ),
    "/images/0/uri",
    Limits(max_buffer_bytes=1000),
)

# --- hierarchy --------------------------------------------------------------------------------
CASES["node_cycle"] = Hostile(
    lambda t: mutated(t, lambda d: d["nodes"].extend([{"children": [2]}, {"children": [1]}])),
    "cycle through node",
)
CASES["node_is_its_own_child"] = Hostile(setter("nodes/0/children", [0]), "/nodes/0/children/0")
CASES["node_with_two_parents"] = Hostile(
    lambda t: mutated(t, lambda d: d["nodes"].extend([{"children": [0]}, {"children": [0]}])),
    "/nodes/2/children/0",
)
CASES["node_child_listed_twice"] = Hostile(
    lambda t: mutated(t, lambda d: (d["nodes"].append({}), set_in(d, "nodes/0/children", [1, 1]))),
    "/nodes/0/children/1",
)
CASES["scene_root_has_a_parent"] = Hostile(
    lambda t: mutated(
        t, lambda d: (d["nodes"].append({"children": [0]}), set_in(d, "scenes/0/nodes", [1, 0]))
    ),
    "/scenes/0/nodes/1",
)
CASES["scene_lists_a_node_twice"] = Hostile(setter("scenes/0/nodes", [0, 0]), "/scenes/0/nodes")


@hostile("/nodes/256")
def deep_hierarchy(tmp: Path) -> Path:
    def chain(doc: dict) -> None:
        doc["nodes"] += [{"children": [i + 2]} for i in range(999)] + [{}]
        doc["nodes"][0]["children"] = [1]

    return mutated(tmp, chain)


CASES["deep_hierarchy_custom_limit"] = Hostile(
    deep_hierarchy, "/nodes/50", Limits(max_node_depth=50)
)


@hostile("cycle through node")
def long_cycle_of_nodes(tmp: Path) -> Path:
    n = 20_000

    def ring(doc: dict) -> None:
        doc["nodes"] += [{"children": [1 + (i + 1) % n]} for i in range(n)]

    return mutated(tmp, ring)


# --- URIs ------------------------------------------------------------------------------------
CASES["uri_parent_escape"] = Hostile(with_buffer_uri("../secret.bin", secret), "/buffers/0/uri")
CASES["uri_percent_encoded_escape"] = Hostile(
    with_buffer_uri("%2E%2E/secret.bin", secret), "/buffers/0/uri"
)
CASES["uri_deep_parent_escape"] = Hostile(
    with_buffer_uri("a/../../../../../../etc/passwd"), "/buffers/0/uri"
)
CASES["uri_backslash_escape"] = Hostile(with_buffer_uri("..\\secret.bin", secret), "/buffers/0/uri")
CASES["uri_absolute_path"] = Hostile(with_buffer_uri("/etc/passwd"), "/buffers/0/uri")
CASES["uri_windows_drive"] = Hostile(with_buffer_uri("C:/Windows/win.ini"), "/buffers/0/uri")
CASES["uri_file_scheme"] = Hostile(with_buffer_uri("file:///etc/passwd"), "/buffers/0/uri")
CASES["uri_file_scheme_other_host"] = Hostile(
    with_buffer_uri("file://server/share/x.bin"), "/buffers/0/uri"
)
CASES["uri_http"] = Hostile(with_buffer_uri("http://example.com/asset.bin"), "/buffers/0/uri")
CASES["uri_https_image"] = Hostile(with_image_uri("https://example.com/t.png"), "/images/0/uri")
CASES["uri_ftp"] = Hostile(with_buffer_uri("ftp://example.com/asset.bin"), "/buffers/0/uri")
CASES["uri_nul_byte"] = Hostile(with_buffer_uri("asset%00.bin"), "/buffers/0/uri")
CASES["uri_not_utf8"] = Hostile(with_buffer_uri("%FF%FE.bin"), "/buffers/0/uri")
CASES["uri_missing_file"] = Hostile(with_buffer_uri("missing.bin"), "/buffers/0/uri")
CASES["uri_empty"] = Hostile(with_buffer_uri(""), "/buffers/0/uri")
CASES["uri_is_a_directory"] = Hostile(with_buffer_uri("."), "/buffers/0/uri")
CASES["data_uri_not_base64"] = Hostile(
    with_buffer_uri("data:application/octet-stream,AAAA"), "/buffers/0/uri"
)
CASES["data_uri_bad_base64"] = Hostile(
    with_buffer_uri("data:application/octet-stream;base64,@@@@!!!!"), "/buffers/0/uri"
)
CASES["data_uri_without_comma"] = Hostile(with_image_uri("data:image/png;base64"), "/images/0/uri")


@hostile("/buffers/0/uri")
def uri_symlink_out_of_folder(tmp: Path) -> Path:
    model = tmp / "model"
    path = base().write_gltf(model / "asset.gltf")
    outside = tmp / "outside.bin"
    (model / "asset.bin").rename(outside)
    (model / "asset.bin").symlink_to(outside)
    return path


@hostile("/buffers/0/uri")
def uri_symlink_loop(tmp: Path) -> Path:
    path = base().write_gltf(tmp / "asset.gltf")
    (tmp / "asset.bin").unlink()
    (tmp / "asset.bin").symlink_to(tmp / "asset.bin")
    return path


@hostile("/buffers/0/uri")
def uri_names_a_fifo(tmp: Path) -> Path:
    path = base().write_gltf(tmp / "asset.gltf")
    (tmp / "asset.bin").unlink()
    os.mkfifo(tmp / "asset.bin")  # opening it for reading would block without O_NONBLOCK
    return path


def _device_link(tmp: Path) -> Path:
    path = base().write_gltf(tmp / "asset.gltf")
    (tmp / "asset.bin").unlink()
    (tmp / "asset.bin").symlink_to("/dev/zero")
    return path


CASES["uri_links_to_a_device"] = Hostile(_device_link, "/buffers/0/uri")  # outside the folder
CASES["uri_links_to_an_allowed_device"] = Hostile(
    _device_link, "not a regular file", allow_paths=("/dev",)
)


# --- images -------------------------------------------------------------------------------
CASES["image_bogus_signature"] = Hostile(with_image(b"hello, not an image at all"), "/images/0")
CASES["image_gif_signature"] = Hostile(with_image(b"GIF89a" + b"\0" * 32), "/images/0")
CASES["image_truncated_png"] = Hostile(
    with_image(png_bytes(np.random.default_rng(0).integers(0, 255, (64, 64, 4), np.uint8))[:300]),
    "/images/0",
)
CASES["image_truncated_jpeg"] = Hostile(
    with_image(
        jpeg_bytes(np.random.default_rng(0).integers(0, 255, (64, 64, 3), np.uint8))[:400],
        "image/jpeg",
    ),
    "/images/0",
)
CASES["image_png_header_only"] = Hostile(with_image(b"\x89PNG\r\n\x1a\n" + b"\0" * 8), "/images/0")
CASES["image_claims_100000_squared"] = Hostile(
    with_image(crafted_png(100_000, 100_000, zlib.compress(b"\0" * 1000))), "/images/0"
)
CASES["image_claims_zero_width"] = Hostile(
    with_image(crafted_png(0, 16, zlib.compress(b""))), "/images/0"
)
# 9000^2 = 81 M pixels passes Pillow's own bomb check; froxel's dimension and pixel limits stop
# it. 20000^2 trips Pillow's DecompressionBombError, which must become an AssetError too.
CASES["image_bomb_past_dimension_limit"] = Hostile(
    lambda t: with_image(bomb_png(9000))(t), "max_image_dimension"
)
CASES["image_bomb_past_pixel_limit"] = Hostile(
    lambda t: with_image(bomb_png(9000))(t), "max_image_pixels", Limits(max_image_dimension=30_000)
)
CASES["image_bomb_past_pillow_limit"] = Hostile(
    lambda t: with_image(bomb_png(20000))(t),
    "/images/0",
    Limits(max_image_dimension=30_000, max_image_pixels=10**9),
)
CASES["image_decompression_bomb"] = Hostile(lambda t: with_image(bomb_png(20000))(t), "/images/0")
CASES["image_pixels_over_custom_limit"] = Hostile(
    with_image(png_bytes(np.zeros((64, 64, 4), np.uint8))),
    "/images/0",
    Limits(max_image_pixels=1000),
)
CASES["images_over_total_pixel_budget"] = Hostile(
    lambda t: mutated(
        t,
        lambda d: (
            d["textures"].append({"source": 1}),
            d["images"].append(dict(d["images"][0])),  # the same pixels, a second image
            d["materials"].append({"emissiveTexture": {"index": 1}}),
        ),
    ),
    "/images/1",
    Limits(max_total_image_pixels=6),  # the 2x2 image fits, a second one does not
)
CASES["image_corrupt_idat"] = Hostile(
    with_image(crafted_png(16, 16, b"not zlib data")), "/images/0"
)
CASES["image_mime_type_gif"] = Hostile(
    setter("images/0/mimeType", "image/gif"), "/images/0/mimeType"
)
CASES["image_with_uri_and_view"] = Hostile(setter("images/0/uri", "x.png"), "/images/0")
CASES["image_with_neither"] = Hostile(setter("images/0", {}), "/images/0")

# --- numbers that are not finite or sane -----------------------------------------------------


@hostile("/accessors/0")
def nan_positions(tmp: Path) -> Path:
    b = base()
    positions = QUAD_POSITIONS.copy()
    positions[2, 1] = np.nan
    b.doc["accessors"][0] = b.doc["accessors"][b.accessor(positions)]
    return b.write_gltf(tmp / "asset.gltf")


@hostile("/accessors/0")
def infinite_positions(tmp: Path) -> Path:
    b = base()
    positions = QUAD_POSITIONS.copy()
    positions[0, 0] = np.inf
    b.doc["accessors"][0] = b.doc["accessors"][b.accessor(positions)]
    return b.write_gltf(tmp / "asset.gltf")


def _text_edit(old: str, new: str) -> Callable[[Path], Path]:
    def build(tmp: Path) -> Path:
        path = base().write_gltf(tmp / "asset.gltf")
        doc = json.loads(path.read_text())
        doc["nodes"][0]["matrix"] = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
        doc["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = 0.5
        text = json.dumps(doc)
        assert old in text
        path.write_text(text.replace(old, new, 1))
        return path

    return build


CASES["matrix_overflows_to_infinity"] = Hostile(
    _text_edit('"matrix": [1, 0', '"matrix": [1e999, 0'), "/nodes/0/matrix/0"
)
CASES["metallic_factor_infinite"] = Hostile(
    _text_edit('"metallicFactor": 0.5', '"metallicFactor": -1e999'),
    "/materials/0/pbrMetallicRoughness/metallicFactor",
)
CASES["matrix_not_affine"] = Hostile(
    setter("nodes/0/matrix", [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]), "/nodes/0/matrix"
)
CASES["rotation_overflows"] = Hostile(setter("nodes/0/rotation", [1e308, 1e308, 0, 1]), "/nodes/0")
CASES["translation_beyond_float32"] = Hostile(
    setter("nodes/0/translation", [1e39, 0, 0]), "/nodes/0/translation/0"
)
CASES["world_matrix_overflows"] = Hostile(
    lambda t: mutated(
        t,
        lambda d: (
            d["nodes"].append({"children": [0], "scale": [1e30, 1, 1]}),
            set_in(d, "nodes/0/scale", [1e30, 1, 1]),
            set_in(d, "scenes/0/nodes", [1]),
        ),
    ),
    "/nodes/0",
)
CAMERA = {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}


def _camera_node(**node: object) -> Callable[[Path], Path]:
    """A camera on node 1 (with ``node``'s fields), beside the quad's node 0."""

    def mutate(d: dict) -> None:
        d["cameras"] = [CAMERA]
        d["nodes"].append({"camera": 0, **node})
        d["scenes"][0]["nodes"].append(1)

    return lambda t: mutated(t, mutate)


CASES["camera_scale_zero"] = Hostile(_camera_node(scale=[0, 0, 0]), "/nodes/1")
CASES["camera_scale_flattens_it"] = Hostile(_camera_node(scale=[1, 0, 1]), "/nodes/1")
CASES["camera_parent_scale_zero"] = Hostile(
    lambda t: mutated(
        t,
        lambda d: (
            d.__setitem__("cameras", [CAMERA]),
            d["nodes"].append({"camera": 0}),
            d["nodes"].append({"children": [1], "scale": [0, 0, 0]}),
            d["scenes"][0]["nodes"].append(2),
        ),
    ),
    "/nodes/1",
)
CASES["emissive_strength_negative"] = Hostile(
    setter("materials/0/extensions", {"KHR_materials_emissive_strength": {"emissiveStrength": -2}}),
    "/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength",
)
CASES["texture_transform_rotation_string"] = Hostile(
    setter(
        "materials/0/pbrMetallicRoughness/baseColorTexture/extensions",
        {"KHR_texture_transform": {"rotation": "quarter"}},
    ),
    "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/rotation",
)

# --- sparse accessors -----------------------------------------------------------------------


def _sparse(edit: Callable[[dict, int], None]) -> Callable[[Path], Path]:
    def build(tmp: Path) -> Path:
        b = base()
        index = b.sparse_accessor(4, [1, 2], [[0, 0, 1], [0, 0, 1]], base=QUAD_NORMALS)
        b.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = index
        edit(b.doc, index)
        return b.write_gltf(tmp / "asset.gltf")

    return build


SPARSE = "/accessors/4/sparse"


@hostile(f"{SPARSE}/indices")
def sparse_index_out_of_range(tmp: Path) -> Path:
    b = base()
    index = b.sparse_accessor(4, [1, 7], [[0, 0, 1], [0, 0, 1]], base=QUAD_NORMALS)
    b.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = index
    return b.write_gltf(tmp / "asset.gltf")


@hostile(f"{SPARSE}/indices")
def sparse_indices_not_increasing(tmp: Path) -> Path:
    b = base()
    index = b.sparse_accessor(4, [2, 1], [[0, 0, 1], [0, 0, 1]], base=QUAD_NORMALS)
    b.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = index
    return b.write_gltf(tmp / "asset.gltf")


CASES["sparse_count_over_accessor_count"] = Hostile(
    _sparse(lambda d, i: set_in(d, f"accessors/{i}/sparse/count", 5)), f"{SPARSE}/count"
)
CASES["sparse_count_zero"] = Hostile(
    _sparse(lambda d, i: set_in(d, f"accessors/{i}/sparse/count", 0)), f"{SPARSE}/count"
)
CASES["sparse_index_type_float"] = Hostile(
    _sparse(lambda d, i: set_in(d, f"accessors/{i}/sparse/indices/componentType", 5126)),
    f"{SPARSE}/indices/componentType",
)
CASES["sparse_values_view_missing"] = Hostile(
    _sparse(lambda d, i: d["accessors"][i]["sparse"]["values"].pop("bufferView")),
    f"{SPARSE}/values",
)
CASES["sparse_values_past_view"] = Hostile(
    _sparse(lambda d, i: set_in(d, f"accessors/{i}/sparse/values/byteOffset", 64)),
    f"{SPARSE}/values",
)
CASES["sparse_is_an_array"] = Hostile(
    _sparse(lambda d, i: set_in(d, f"accessors/{i}/sparse", [])), f"{SPARSE}"
)

# --- samplers, cameras, lights ----------------------------------------------------------------


def _with_sampler(sampler: dict) -> Callable[[Path], Path]:
    def mutate(doc: dict) -> None:
        doc["samplers"] = [sampler]
        doc["textures"][0]["sampler"] = 0

    return lambda t: mutated(t, mutate)


CASES["sampler_mag_filter_unknown"] = Hostile(
    _with_sampler({"magFilter": 9984}), "/samplers/0/magFilter"
)
CASES["sampler_min_filter_unknown"] = Hostile(
    _with_sampler({"minFilter": 1}), "/samplers/0/minFilter"
)
CASES["sampler_wrap_unknown"] = Hostile(_with_sampler({"wrapS": 10498}), "/samplers/0/wrapS")
CASES["sampler_wrap_string"] = Hostile(_with_sampler({"wrapT": "REPEAT"}), "/samplers/0/wrapT")
CASES["sampler_index_out_of_range"] = Hostile(
    setter("textures/0/sampler", 3), "/textures/0/sampler"
)


def _with_camera(camera: dict) -> Callable[[Path], Path]:
    return lambda t: mutated(t, lambda d: d.setdefault("cameras", []).append(camera))


CASES["camera_type_unknown"] = Hostile(_with_camera({"type": "fisheye"}), "/cameras/0/type")
CASES["camera_params_missing"] = Hostile(_with_camera({"type": "perspective"}), "/cameras/0")
CASES["camera_yfov_negative"] = Hostile(
    _with_camera({"type": "perspective", "perspective": {"yfov": -1, "znear": 0.1}}),
    "/cameras/0/perspective/yfov",
)
CASES["camera_znear_zero"] = Hostile(
    _with_camera({"type": "perspective", "perspective": {"yfov": 1, "znear": 0}}),
    "/cameras/0/perspective/znear",
)
CASES["camera_zfar_before_znear"] = Hostile(
    _with_camera({"type": "perspective", "perspective": {"yfov": 1, "znear": 1, "zfar": 0.5}}),
    "/cameras/0/perspective/zfar",
)
CASES["camera_ortho_xmag_zero"] = Hostile(
    _with_camera(
        {"type": "orthographic", "orthographic": {"xmag": 0, "ymag": 1, "znear": 0, "zfar": 1}}
    ),
    "/cameras/0/orthographic/xmag",
)
CASES["camera_index_out_of_range"] = Hostile(setter("nodes/0/camera", 0), "/nodes/0/camera")


def _with_light(light: dict, node_light: object = 0) -> Callable[[Path], Path]:
    def mutate(doc: dict) -> None:
        doc["extensions"] = {"KHR_lights_punctual": {"lights": [light]}}
        doc["nodes"].append({"extensions": {"KHR_lights_punctual": {"light": node_light}}})

    return lambda t: mutated(t, mutate)


LIGHTS = "/extensions/KHR_lights_punctual/lights/0"
CASES["light_type_unknown"] = Hostile(_with_light({"type": "area"}), f"{LIGHTS}/type")
CASES["light_intensity_negative"] = Hostile(
    _with_light({"type": "point", "intensity": -5}), f"{LIGHTS}/intensity"
)
CASES["light_range_zero"] = Hostile(_with_light({"type": "point", "range": 0}), f"{LIGHTS}/range")
CASES["light_spot_inner_past_outer"] = Hostile(
    _with_light({"type": "spot", "spot": {"innerConeAngle": 0.8, "outerConeAngle": 0.5}}),
    f"{LIGHTS}/spot/innerConeAngle",
)
CASES["light_spot_outer_past_90_degrees"] = Hostile(
    _with_light({"type": "spot", "spot": {"outerConeAngle": 2.0}}), f"{LIGHTS}/spot/outerConeAngle"
)
CASES["light_index_out_of_range"] = Hostile(
    _with_light({"type": "point"}, node_light=3), "/nodes/1/extensions/KHR_lights_punctual/light"
)
CASES["light_index_is_a_string"] = Hostile(
    _with_light({"type": "point"}, node_light="0"), "/nodes/1/extensions/KHR_lights_punctual/light"
)
CASES["required_extension_unsupported"] = Hostile(
    setter("extensionsRequired", ["KHR_animation_pointer"]),
    "/extensionsRequired",
    error=UnsupportedError,
)


# --- the tests ---------------------------------------------------------------------------------
def test_base_asset_is_valid(tmp_path, recwarn):
    scene = load_gltf(base().write_gltf(tmp_path / "asset.gltf"))
    assert scene.meshes[0].primitives[0].triangle_count == 2 and len(scene.images) == 1
    assert len(load_gltf(base().write_glb(tmp_path / "asset.glb")).images) == 1
    assert not recwarn.list


def test_corpus_is_large():
    assert len(CASES) >= 60


@pytest.mark.timeout(30)
@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_asset_is_refused(tmp_path, name):
    case = CASES[name]
    path = case.build(tmp_path)
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    tracemalloc.start()
    try:
        with pytest.raises(AssetError) as err:
            load_gltf(path, limits=case.limits, allow_paths=case.allow_paths)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    rss_growth = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss_before
    assert isinstance(err.value, case.error), err.value
    assert err.value.path == str(path)
    message = str(err.value)
    assert message.startswith(str(path)), message
    if case.where is not None:
        assert case.where in message, message
    assert peak < MAX_TRACED_BYTES, f"{peak / 2**20:.1f} MiB traced"
    assert rss_growth < MAX_RSS_GROWTH_KIB, f"peak RSS grew {rss_growth / 1024:.0f} MiB"


def _bad_file(tmp_path: Path) -> Path:
    return CASES["accessor_count_past_view"].build(tmp_path)


def test_cli_reports_asset_error_in_two_lines(tmp_path, capsys):
    bad = _bad_file(tmp_path)
    out = tmp_path / "out.png"
    code = main(["render", str(bad), "-o", str(out), "--size", "8x8"])
    assert code == AssetError.exit_code == 3
    stderr = capsys.readouterr().err
    assert 1 <= len(stderr.strip().splitlines()) <= 2
    assert "Traceback" not in stderr
    assert str(bad) in stderr and "/accessors/0" in stderr
    assert not out.exists()


def test_cli_debug_shows_the_traceback(tmp_path):
    bad = _bad_file(tmp_path)
    src = str(Path(froxel.__file__).resolve().parents[1])
    env = dict(os.environ, PYTHONPATH=src + os.pathsep + os.environ.get("PYTHONPATH", ""))
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "froxel",
            "render",
            str(bad),
            "-o",
            str(tmp_path / "o.png"),
            "--debug",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )
    assert result.returncode != 0
    assert "Traceback" in result.stderr and "AssetError" in result.stderr


def test_cli_allow_path_is_repeatable_and_reaches_the_loader(tmp_path):
    args = build_parser().parse_args(
        ["render", "x.gltf", "-o", "o.png", "--allow-path", "/a", "--allow-path", "/b"]
    )
    assert args.allow_path == ["/a", "/b"]
    assert build_parser().parse_args(["render", "x.gltf", "-o", "o.png"]).allow_path == []

    from froxel.app.cli import load_scene

    shared = tmp_path / "shared"
    shared.mkdir()
    (shared / "t.png").write_bytes(png_bytes(np.zeros((1, 1, 4), np.uint8)))
    model = tmp_path / "model"
    model.mkdir()
    path = mutated(model, lambda d: set_in(d, "images/0", {"uri": "../shared/t.png"}))
    with pytest.raises(AssetError, match="allowed path"):
        load_scene(str(path))
    assert len(load_scene(str(path), allow_paths=[str(shared)]).images) == 1  # type: ignore[attr-defined]
