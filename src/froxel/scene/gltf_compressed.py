"""Compressed glTF data through maintained libraries, each an optional extra of froxel:

| extension | library (pip) | extra |
| --- | --- | --- |
| KHR_draco_mesh_compression | DracoPy | ``froxel[draco]`` |
| EXT_meshopt_compression | meshopt (meshoptimizer's decoders) | ``froxel[meshopt]`` |
| KHR_texture_basisu (KTX2) | alktx2 (Basis Universal) | ``froxel[ktx2]`` |
| EXT_texture_webp | Pillow with WebP | (a dependency already) |

``check_libraries`` runs before anything is read: a *required* extension whose library is
missing is an UnsupportedError naming the pip package; an optional one is a warning, and the
file's uncompressed fallback is read instead. EXT_mesh_gpu_instancing needs no library: its
instances become child nodes (``expand_instancing``) until the renderer draws instanced.

Decoded sizes are checked before decoding where the format declares them (meshopt: count x
byteStride; KTX2 and WebP: the image header), and Draco's decoded counts must equal the
accessors' (which passed the limits first). Bad data is a one-line AssetError.
"""

from __future__ import annotations

import importlib.util
from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np

from froxel.errors import UnsupportedError
from froxel.scene.accessors import COMPONENT_DTYPES, dequantize
from froxel.scene.transforms import trs
from froxel.scene.types import Node, Scene

if TYPE_CHECKING:
    from froxel.scene.gltf import AccessorReader, BufferStore, JsonNode, ViewSpan

DRACO = "KHR_draco_mesh_compression"
MESHOPT = "EXT_meshopt_compression"
BASISU = "KHR_texture_basisu"
WEBP = "EXT_texture_webp"
INSTANCING = "EXT_mesh_gpu_instancing"

# extension -> (module that decodes it, pip requirement to name, froxel extra)
LIBRARIES: dict[str, tuple[str, str, str]] = {
    DRACO: ("DracoPy", "DracoPy", "draco"),
    MESHOPT: ("meshopt", "meshopt", "meshopt"),
    BASISU: ("alktx2", "alktx2", "ktx2"),
    WEBP: ("PIL.WebPImagePlugin", "Pillow built with WebP", ""),
}
COMPRESSION_EXTENSIONS = frozenset({*LIBRARIES, INSTANCING})


@cache
def available(extension: str) -> bool:
    """Whether the library that decodes ``extension`` can be imported here."""
    if extension == WEBP:
        from PIL import features

        return bool(features.check("webp"))
    module = LIBRARIES[extension][0]
    return importlib.util.find_spec(module) is not None


def install_hint(extension: str) -> str:
    _, package, extra = LIBRARIES[extension]
    if not extra:
        return f"it needs {package}"
    return f"it needs the {package} package: pip install {package} (or froxel[{extra}])"


def check_libraries(root: JsonNode, required: list[str], used: list[str]) -> set[str]:
    """The compression extensions this load decodes. Required ones without their library are
    an UnsupportedError; optional ones warn once and are left to the file's fallback."""
    active = set()
    for name in dict.fromkeys([*required, *used]):
        if name not in LIBRARIES:
            if name == INSTANCING:
                active.add(name)
            continue
        if available(name):
            active.add(name)
        elif name in required:
            raise UnsupportedError(
                f"required extension {name} cannot be read: {install_hint(name)}",
                root.ctx.path,
                "/extensionsRequired",
            )
        else:
            root.ctx.warn(
                f"optional extension {name} is ignored ({install_hint(name)}); the "
                "uncompressed fallback is read",
                "/extensionsUsed",
                once=name,
            )
    return active


# --- textures ------------------------------------------------------------------------------
def texture_source(node: JsonNode, images: int, active: set[str]) -> int | None:
    """The image a texture samples: a KHR_texture_basisu or EXT_texture_webp source when this
    load decodes it, else the core ``source`` (None if there is none)."""
    for name in (BASISU, WEBP):
        ext = node.extension(name)
        if ext is not None and name in active:
            return ext.index("source", images, "images", required=True)
    return node.index("source", images, "images")


# --- meshopt -------------------------------------------------------------------------------
MESHOPT_MODES = ("ATTRIBUTES", "TRIANGLES", "INDICES")
MESHOPT_FILTERS = ("NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL")


def meshopt_view(view: JsonNode, active: set[str]) -> JsonNode | None:
    """The bufferView's EXT_meshopt_compression object when this load decodes it."""
    return view.extension(MESHOPT) if MESHOPT in active else None


def is_meshopt_fallback(buffer: JsonNode) -> bool:
    ext = buffer.extension(MESHOPT)
    return ext is not None and ext.boolean("fallback", False)


def meshopt_decode(ext: JsonNode, span: ViewSpan, buffers: BufferStore) -> memoryview:
    """A meshopt-compressed bufferView decoded to ``span.length`` bytes (count x byteStride,
    checked against the view's length before decoding)."""
    import meshopt

    source = ext.index("buffer", len(buffers.nodes), "buffers", required=True)
    assert source is not None
    offset = ext.integer("byteOffset", 0)
    length = ext.integer("byteLength", lo=1)
    stride = ext.integer("byteStride", lo=1, hi=256)
    count = ext.integer("count", lo=1)
    mode = ext.choice("mode", MESHOPT_MODES)
    filter_name = ext.choice("filter", MESHOPT_FILTERS, "NONE")
    if mode == "ATTRIBUTES" and stride % 4:
        raise ext.error(f"byteStride {stride} is not a multiple of 4", "byteStride")
    if mode != "ATTRIBUTES" and stride not in (2, 4):
        raise ext.error(f"index byteStride must be 2 or 4, not {stride}", "byteStride")
    if mode != "ATTRIBUTES" and filter_name != "NONE":
        raise ext.error("filters apply to ATTRIBUTES only", "filter")
    if count * stride != span.length:
        raise ext.error(
            f"decodes to {count} x {stride} bytes but the bufferView has {span.length}", "count"
        )
    data = buffers.get(source)
    if offset + length > len(data):
        raise ext.error(
            f"bytes {offset}..{offset + length} lie outside buffer {source} ({len(data)} bytes)",
            "byteLength",
        )
    try:
        decoded = meshopt.decode_gltf_buffer(
            bytes(data[offset : offset + length]), count, stride, mode, filter_name
        )
    except (ValueError, RuntimeError) as exc:
        raise ext.error(f"meshopt data does not decode: {exc}") from None
    raw = np.ascontiguousarray(decoded).tobytes()
    if len(raw) != span.length:
        raise ext.error(f"decoded {len(raw)} bytes, expected {span.length}")
    return memoryview(raw)


# --- Draco ---------------------------------------------------------------------------------
class DracoPrimitive:
    """A KHR_draco_mesh_compression primitive, decoded once: its indices and the attributes
    the extension maps (by Draco unique id), shaped and typed as their accessors declare."""

    def __init__(
        self,
        ext: JsonNode,
        attributes: JsonNode,
        accessors: AccessorReader,
        buffers: BufferStore,
        views: list[JsonNode],
    ) -> None:
        import DracoPy

        self.ext = ext
        self.attributes = attributes
        self.accessors = accessors
        view = ext.index("bufferView", len(views), "bufferViews", required=True)
        assert view is not None
        data = bytes(buffers.view_bytes(buffers.span(views[view])))
        ids = ext.child("attributes", required=True)
        assert ids is not None
        self.ids = ids
        try:
            self.mesh: Any = DracoPy.decode(data)
        except Exception as exc:  # DracoPy raises its own types (and ValueError) on bad data
            raise ext.error(f"Draco data does not decode: {exc}") from None
        if not hasattr(self.mesh, "faces"):
            raise ext.error("Draco data holds a point cloud, not a triangle mesh")

    def indices(self, declared: int) -> np.ndarray:
        faces = np.asarray(self.mesh.faces, dtype=np.int64).reshape(-1)
        if faces.size != declared:
            raise self.ext.error(
                f"Draco decodes {faces.size} indices but the indices accessor declares {declared}"
            )
        return faces.astype(np.uint32)

    def has(self, name: str) -> bool:
        return self.ids.has(name)

    def attribute(self, name: str, index: int, types: tuple[str, ...]) -> np.ndarray:
        """The decoded values of attribute ``name`` as float32 (normalized integers mapped)."""
        unique_id = self.ids.integer(name)
        info = self.accessors.info(index, types)
        found = self.mesh.get_attribute_by_unique_id(unique_id)
        if found is None:
            raise self.ids.error(f"Draco data has no attribute with unique id {unique_id}", name)
        values = np.asarray(found["data"])
        values = values.reshape(values.shape[0], -1)
        if values.shape != (info.count, info.components):
            raise self.ids.error(
                f"Draco attribute {unique_id} decodes to {values.shape[0]}x{values.shape[1]} "
                f"values; the accessor declares {info.count}x{info.components}",
                name,
            )
        raw = values.astype(COMPONENT_DTYPES[info.component_type])
        return dequantize(raw, info.component_type, info.normalized)


# --- EXT_mesh_gpu_instancing ----------------------------------------------------------------
def expand_instancing(
    nodes: list[JsonNode], scene: Scene, accessors: AccessorReader, max_nodes: int
) -> None:
    """Each instanced node's instances as child nodes carrying its mesh (instance matrix
    T R S in the node's space, glTF's EXT_mesh_gpu_instancing); the node itself keeps no mesh.
    The nodes added count against ``max_nodes``."""
    for index, node_json in enumerate(nodes):
        ext = node_json.extension(INSTANCING)
        node = scene.nodes[index]
        if ext is None or node.mesh is None:
            continue
        attributes = ext.child("attributes", required=True)
        assert attributes is not None
        arrays: dict[str, np.ndarray] = {}
        counts = set()
        for name, kind in (("TRANSLATION", "VEC3"), ("ROTATION", "VEC4"), ("SCALE", "VEC3")):
            accessor = attributes.index(name, len(accessors.accessors), "accessors")
            if accessor is None:
                continue
            values = accessors.floats(accessor, (kind,)).astype(np.float64)
            if not np.all(np.isfinite(values)):
                raise attributes.error(f"{name} has NaN or infinite values", name)
            arrays[name] = values
            counts.add(len(values))
        if len(counts) != 1:
            raise attributes.error("needs TRANSLATION, ROTATION or SCALE, all of one count")
        count = counts.pop()
        if len(scene.nodes) + count > max_nodes:
            raise ext.error(f"{count} instances exceed Limits.max_nodes = {max_nodes}")
        t = arrays.get("TRANSLATION", np.zeros((count, 3)))
        r = arrays.get("ROTATION", np.tile([0.0, 0.0, 0.0, 1.0], (count, 1)))
        s = arrays.get("SCALE", np.ones((count, 3)))
        for i in range(count):
            child = Node(
                name=f"{node.name} instance {i}",
                matrix=trs(t[i], r[i], s[i]),
                mesh=node.mesh,
                skin=node.skin,
                weights=node.weights,
            )
            node.children.append(scene.add_node(child, root=False))
        node.mesh = None
