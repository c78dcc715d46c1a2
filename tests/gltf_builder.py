"""Writes glTF 2.0 files from numpy arrays, so the tests need no binary fixtures.

The builder keeps the JSON document as a dict (tests may edit it freely before writing, which is
how the hostile corpus is made) and one binary buffer. ``write_gltf`` writes an external .bin
(or data: URIs), ``write_glb`` a binary container; ``pack_glb`` assembles arbitrary, possibly
broken, containers.
"""

from __future__ import annotations

import base64
import io
import json
import struct
from pathlib import Path
from typing import Any

import numpy as np

DTYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}
GLB_JSON, GLB_BIN = 0x4E4F534A, 0x004E4942


def png_bytes(pixels: np.ndarray) -> bytes:
    """PNG file bytes of (H, W, 4|3) uint8 or (H, W) uint8/uint16 pixels."""
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels)).save(out, format="PNG")
    return out.getvalue()


def jpeg_bytes(pixels: np.ndarray, quality: int = 95) -> bytes:
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels[..., :3])).save(out, format="JPEG", quality=quality)
    return out.getvalue()


def pack_glb(
    document: dict[str, Any] | bytes,
    bin_chunk: bytes | None,
    *,
    magic: bytes = b"glTF",
    version: int = 2,
    length: int | None = None,
    extra_chunks: tuple[tuple[int, bytes], ...] = (),
) -> bytes:
    """A GLB container; JSON padded with spaces and BIN with zeros to 4 bytes, as glTF requires.
    ``length`` overrides the header's total length."""
    text = document if isinstance(document, bytes) else json.dumps(document).encode()
    chunks = [(GLB_JSON, text + b" " * (-len(text) % 4))]
    if bin_chunk is not None:
        chunks.append((GLB_BIN, bin_chunk + b"\0" * (-len(bin_chunk) % 4)))
    chunks += list(extra_chunks)
    body = b"".join(struct.pack("<II", len(data), kind) + data for kind, data in chunks)
    total = 12 + len(body) if length is None else length
    return struct.pack("<4sII", magic, version, total) + body


class GltfBuilder:
    """Accumulates a glTF document and its binary buffer."""

    def __init__(self) -> None:
        self.doc: dict[str, Any] = {"asset": {"version": "2.0", "generator": "froxel tests"}}
        self.bin = bytearray()
        self.files: dict[str, bytes] = {}  # extra files written next to the .gltf
        self.extra_buffers: list[dict[str, Any]] = []  # buffers 1.. (e.g. meshopt fallbacks)

    # --- generic -------------------------------------------------------------------------
    def add(self, section: str, item: dict[str, Any]) -> int:
        items = self.doc.setdefault(section, [])
        items.append(item)
        return len(items) - 1

    def use_extension(self, name: str, *, required: bool = False) -> None:
        used = self.doc.setdefault("extensionsUsed", [])
        if name not in used:
            used.append(name)
        if required and name not in self.doc.setdefault("extensionsRequired", []):
            self.doc["extensionsRequired"].append(name)

    # --- data ----------------------------------------------------------------------------
    def buffer_view(self, data: bytes, *, stride: int | None = None) -> int:
        self.bin += b"\0" * (-len(self.bin) % 4)
        view: dict[str, Any] = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride is not None:
            view["byteStride"] = stride
        self.bin += data
        return self.add("bufferViews", view)

    def accessor(
        self,
        values: Any,
        *,
        component_type: int = 5126,
        type: str | None = None,
        normalized: bool = False,
        stride: int | None = None,
        min_max: bool = False,
    ) -> int:
        """An accessor holding ``values`` ((N,) or (N, k)) as ``component_type``; with
        ``stride`` the elements are spaced that many bytes apart (padding zeroed)."""
        arr = np.asarray(values)
        arr2 = arr.reshape(len(arr), -1)
        raw = arr2.astype(DTYPES[component_type])
        view = self.buffer_view(_strided_bytes(raw, stride), stride=stride)
        acc: dict[str, Any] = {
            "bufferView": view,
            "componentType": component_type,
            "count": len(arr2),
            "type": type or TYPES[arr2.shape[1]],
        }
        if normalized:
            acc["normalized"] = True
        if min_max:
            acc["min"] = raw.min(axis=0).tolist()
            acc["max"] = raw.max(axis=0).tolist()
        return self.add("accessors", acc)

    def interleaved(self, arrays: list[np.ndarray], stride: int) -> list[int]:
        """float32 arrays of one vertex count interleaved in a single strided bufferView."""
        count = len(arrays[0])
        block = np.zeros((count, stride), np.uint8)
        offsets, pos = [], 0
        for a in arrays:
            raw = np.ascontiguousarray(a, dtype="<f4").reshape(count, -1)
            block[:, pos : pos + raw.shape[1] * 4] = raw.view(np.uint8).reshape(count, -1)
            offsets.append(pos)
            pos += raw.shape[1] * 4
        view = self.buffer_view(block.tobytes(), stride=stride)
        return [
            self.add(
                "accessors",
                {
                    "bufferView": view,
                    "byteOffset": off,
                    "componentType": 5126,
                    "count": count,
                    "type": TYPES[np.asarray(a).reshape(count, -1).shape[1]],
                },
            )
            for a, off in zip(arrays, offsets, strict=True)
        ]

    def sparse_accessor(
        self,
        count: int,
        indices: Any,
        values: Any,
        *,
        base: Any = None,
        component_type: int = 5126,
        index_type: int = 5123,
        type: str | None = None,
    ) -> int:
        """A sparse accessor of ``count`` elements: ``base`` (or zeros without a bufferView)
        with ``values`` substituted at ``indices``."""
        vals = np.asarray(values).reshape(len(indices), -1).astype(DTYPES[component_type])
        acc: dict[str, Any] = {
            "componentType": component_type,
            "count": count,
            "type": type or TYPES[vals.shape[1]],
            "sparse": {
                "count": len(indices),
                "indices": {
                    "bufferView": self.buffer_view(
                        np.asarray(indices).astype(DTYPES[index_type]).tobytes()
                    ),
                    "componentType": index_type,
                },
                "values": {"bufferView": self.buffer_view(vals.tobytes())},
            },
        }
        if base is not None:
            raw = np.asarray(base).reshape(count, -1).astype(DTYPES[component_type])
            acc["bufferView"] = self.buffer_view(raw.tobytes())
        return self.add("accessors", acc)

    # --- images, textures, materials -------------------------------------------------------
    def image(
        self, data: bytes, *, mime: str = "image/png", embed: str = "view", name: str = ""
    ) -> int:
        """An image from encoded bytes: in a bufferView, as a data: URI, or as a file next to
        the .gltf (``embed="file"``, named after the image index)."""
        index = len(self.doc.get("images", []))
        item: dict[str, Any] = {"name": name} if name else {}
        if embed == "view":
            item |= {"bufferView": self.buffer_view(data), "mimeType": mime}
        elif embed == "data":
            item["uri"] = f"data:{mime};base64," + base64.b64encode(data).decode()
        else:
            filename = f"image{index}.{'png' if mime == 'image/png' else 'jpg'}"
            self.files[filename] = data
            item["uri"] = filename
        return self.add("images", item)

    def texture(
        self, pixels: np.ndarray, *, sampler: dict[str, Any] | None = None, **image: Any
    ) -> int:
        tex: dict[str, Any] = {"source": self.image(png_bytes(pixels), **image)}
        if sampler is not None:
            tex["sampler"] = self.add("samplers", sampler)
        return self.add("textures", tex)

    def material(self, **fields: Any) -> int:
        return self.add("materials", fields)

    # --- geometry and hierarchy -----------------------------------------------------------
    def primitive(
        self,
        positions: Any,
        *,
        normals: Any = None,
        tangents: Any = None,
        texcoords: tuple[Any, ...] = (),
        colors: Any = None,
        indices: Any = None,
        index_type: int = 5125,
        mode: int | None = None,
        material: int | None = None,
    ) -> dict[str, Any]:
        attributes = {"POSITION": self.accessor(np.asarray(positions, np.float32), min_max=True)}
        for name, values in (("NORMAL", normals), ("TANGENT", tangents), ("COLOR_0", colors)):
            if values is not None:
                attributes[name] = self.accessor(np.asarray(values, np.float32))
        for i, uv in enumerate(texcoords):
            attributes[f"TEXCOORD_{i}"] = self.accessor(np.asarray(uv, np.float32))
        prim: dict[str, Any] = {"attributes": attributes}
        if indices is not None:
            prim["indices"] = self.accessor(np.asarray(indices).ravel(), component_type=index_type)
        if mode is not None:
            prim["mode"] = mode
        if material is not None:
            prim["material"] = material
        return prim

    def mesh(self, *primitives: dict[str, Any], name: str = "") -> int:
        mesh: dict[str, Any] = {"primitives": list(primitives)}
        if name:
            mesh["name"] = name
        return self.add("meshes", mesh)

    def node(self, **fields: Any) -> int:
        return self.add("nodes", fields)

    def scene(self, nodes: list[int], *, name: str = "", default: bool = False) -> int:
        item: dict[str, Any] = {"nodes": nodes}
        if name:
            item["name"] = name
        index = self.add("scenes", item)
        if default:
            self.doc["scene"] = index
        return index

    def camera(self, **fields: Any) -> int:
        return self.add("cameras", fields)

    def light(self, **fields: Any) -> int:
        self.use_extension("KHR_lights_punctual")
        lights = self.doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {})
        items = lights.setdefault("lights", [])
        items.append(fields)
        return len(items) - 1

    # --- animation -----------------------------------------------------------------------
    def skin(self, joints: list[int], inverse_bind_matrices: Any = None, **fields: Any) -> int:
        """A skin; ``inverse_bind_matrices`` (J, 4, 4) row-major, written column-major."""
        item: dict[str, Any] = {"joints": joints} | fields
        if inverse_bind_matrices is not None:
            m = np.asarray(inverse_bind_matrices, np.float32).transpose(0, 2, 1).reshape(-1, 16)
            item["inverseBindMatrices"] = self.accessor(m, type="MAT4")
        return self.add("skins", item)

    def animation(self, *channels: tuple[int, str, Any, Any, str], name: str = "") -> int:
        """An animation of (node, path, times, values, interpolation) channels, one sampler
        each; ``values`` (K, C) or, for CUBICSPLINE, (3K, C) tangent/value/tangent triples."""
        samplers, items = [], []
        for node, path, times, values, interpolation in channels:
            sampler = {
                "input": self.accessor(np.asarray(times, np.float32), min_max=True),
                "output": self.accessor(np.asarray(values, np.float32)),
                "interpolation": interpolation,
            }
            samplers.append(sampler)
            items.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})
        anim: dict[str, Any] = {"samplers": samplers, "channels": items}
        if name:
            anim["name"] = name
        return self.add("animations", anim)

    # --- output ------------------------------------------------------------------------------
    def document(self, buffer_uri: str | None) -> dict[str, Any]:
        """The JSON with the buffer declared (``buffer_uri`` None: the GLB BIN chunk)."""
        doc = json.loads(json.dumps(self.doc))
        if self.bin:
            buffer: dict[str, Any] = {"byteLength": len(self.bin)}
            if buffer_uri is not None:
                buffer["uri"] = buffer_uri
            doc["buffers"] = [buffer, *self.extra_buffers]
        return doc

    def write_gltf(self, path: str | Path, *, embed: bool = False) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if embed:
            uri = "data:application/octet-stream;base64," + base64.b64encode(self.bin).decode()
        else:
            uri = path.with_suffix(".bin").name
            path.with_suffix(".bin").write_bytes(bytes(self.bin))
        for name, data in self.files.items():
            (path.parent / name).write_bytes(data)
        path.write_text(json.dumps(self.document(uri), indent=1))
        return path

    def glb_bytes(self) -> bytes:
        return pack_glb(self.document(None), bytes(self.bin) if self.bin else None)

    def write_glb(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        for name, data in self.files.items():
            (path.parent / name).write_bytes(data)
        path.write_bytes(self.glb_bytes())
        return path


def _strided_bytes(raw: np.ndarray, stride: int | None) -> bytes:
    if stride is None:
        return raw.tobytes()
    count, element = len(raw), raw.shape[1] * raw.itemsize
    block = np.zeros((count, stride), np.uint8)
    block[:, :element] = np.ascontiguousarray(raw).view(np.uint8).reshape(count, element)
    return block.tobytes()


# A unit quad in the XY plane facing +Z, UV (0, 0) at its top-left (-x, +y) corner.
QUAD_POSITIONS = np.array([[-1, 1, 0], [1, 1, 0], [1, -1, 0], [-1, -1, 0]], np.float32)
QUAD_NORMALS = np.tile(np.array([0, 0, 1], np.float32), (4, 1))
QUAD_UVS = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
QUAD_INDICES = np.array([0, 3, 2, 0, 2, 1], np.uint32)


def quad_scene(material: dict[str, Any] | None = None, **primitive: Any) -> GltfBuilder:
    """A builder holding one node with the quad above (``primitive`` overrides its arrays)."""
    b = GltfBuilder()
    fields: dict[str, Any] = {
        "normals": QUAD_NORMALS,
        "texcoords": (QUAD_UVS,),
        "indices": QUAD_INDICES,
    } | primitive
    if material is not None:
        fields["material"] = b.material(**material)
    mesh = b.mesh(b.primitive(QUAD_POSITIONS, **fields))
    b.scene([b.node(mesh=mesh)], default=True)
    return b
