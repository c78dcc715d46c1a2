"""Resource limits for loading untrusted assets.

Every size a file declares is checked against these before anything is allocated or decoded, so
a hostile or broken file fails with an AssetError instead of exhausting memory or time. The
defaults are generous for real scenes on a workstation (docs/gltf.md lists them); pass your own
``Limits(...)`` to ``load_gltf`` to tighten or loosen them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

KIB = 1024
MIB = 1024 * KIB
GIB = 1024 * MIB


@dataclass(frozen=True)
class Limits:
    """Resource limits of the glTF loader; every field is an inclusive maximum.

    Attributes:
        max_file_bytes: size of the .gltf/.glb file itself (1 GiB).
        max_json_bytes: size of the JSON document (64 MiB; data: URIs make it large).
        max_json_depth: nesting of JSON arrays and objects (64; glTF needs about 10).
        max_buffer_bytes: declared ``byteLength`` of one buffer, and size of one external file
            (1 GiB).
        max_total_buffer_bytes: sum over all buffers read (2 GiB).
        max_accessor_count: ``count`` of one accessor, in elements (2^25 = 33.5 M).
        max_total_vertices: vertices over all primitives, morph targets and the copies that
            skinned or morphed nodes draw (2^25).
        max_total_indices: triangle-list indices over all primitives (2^27, 44.7 M triangles).
        max_primitives: primitives over all meshes (65,536).
        max_nodes: entries of ``nodes`` (100,000).
        max_node_depth: depth of the node hierarchy, roots at depth 1 (256).
        max_textures: entries of ``textures``, and of ``images`` (1,024).
        max_image_pixels: width * height of one image (2^26 = 8192 * 8192); checked on the
            header before decoding, so a decompression bomb is refused unread.
        max_image_dimension: width or height of one image (8192, the WebGPU default limit
            on 2D textures).
        max_total_image_pixels: pixels over all decoded images (2^28: 1 GiB as RGBA8).
        max_array_items: entries of any other array (materials, meshes, accessors, ...)
            (100,000); JSON objects cost Python far more memory than their text.
        max_json_containers: JSON arrays and objects in the document (2^20), and
        max_json_values: values in it (2^22), counted before parsing: an empty list costs
            Python 56 bytes for its 2 bytes of text, a float 32 for 2 to 4.
        max_zero_filled_elements: elements of accessors without a bufferView (all zeros but
            their sparse values), over the file (2^20): memory the file does not pay for.
        max_geometry_ratio: decoded vertex and index arrays, over all primitives, may take this
            many times the bytes of the files read (16; float32 geometry decodes to about 1x,
            quantized to 4.5x, a uint8 triangle strip to 12x; an accessor shared by many
            primitives is decoded for each), plus
        max_geometry_base_bytes: bytes any file may decode to regardless (128 MiB).
    """

    max_file_bytes: int = 1 * GIB
    max_json_bytes: int = 64 * MIB
    max_json_depth: int = 64
    max_buffer_bytes: int = 1 * GIB
    max_total_buffer_bytes: int = 2 * GIB
    max_accessor_count: int = 2**25
    max_total_vertices: int = 2**25
    max_total_indices: int = 2**27
    max_primitives: int = 65_536
    max_nodes: int = 100_000
    max_node_depth: int = 256
    max_textures: int = 1_024
    max_image_pixels: int = 2**26
    max_image_dimension: int = 8_192
    max_total_image_pixels: int = 2**28
    max_array_items: int = 100_000
    max_json_containers: int = 2**20
    max_json_values: int = 2**22
    max_zero_filled_elements: int = 2**20
    max_geometry_ratio: int = 16
    max_geometry_base_bytes: int = 128 * MIB

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"Limits.{f.name} must be a positive integer, not {value!r}")


DEFAULT_LIMITS = Limits()
