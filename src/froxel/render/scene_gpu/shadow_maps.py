"""The depth textures shadow maps are rendered into and read from (docs/shadows.md).

Two depth32float texture arrays: the directional lights' cascades (one layer per cascade) and
the atlas of local lights (pages of square tiles, one tile per spot map or cube face). A
renderer owns one ``ShadowMaps`` for all its graphs, so cached maps survive a technique switch
and are allocated once; the GPU scene binds them in group 0 for shading, and binds the empty
maps instead while the maps themselves are drawn (a texture may not be sampled in the render
pass that writes it).

Each tile remembers the signature of what was drawn into it (render/shadows.py): a tile whose
light, view and casters are unchanged is not drawn again.
"""

from __future__ import annotations

import itertools
from typing import Any

from froxel.gpu.resources import TextureUsage, create_texture

DEPTH_FORMAT = "depth32float"
TileKey = tuple[str, int, int, int, int]  # texture, layer, x, y, size
_GENERATIONS = itertools.count()


class ShadowMaps:
    def __init__(
        self, device: Any, cascade_size: int, cascade_layers: int, page_size: int, pages: int
    ) -> None:
        self.device = device
        self.generation = next(_GENERATIONS)  # tells bind groups which maps they hold
        self.cascade_size, self.cascade_layers = cascade_size, cascade_layers
        self.page_size, self.pages = page_size, pages
        usage = (
            TextureUsage.RENDER_ATTACHMENT | TextureUsage.TEXTURE_BINDING | TextureUsage.COPY_SRC
        )
        self.textures = {
            "cascades": create_texture(
                device,
                "shadow cascades",
                (cascade_size, cascade_size),
                DEPTH_FORMAT,
                usage,
                layers=cascade_layers,
            ),
            "atlas": create_texture(
                device, "shadow atlas", (page_size, page_size), DEPTH_FORMAT, usage, layers=pages
            ),
        }
        self.views = {
            name: tex.create_view(dimension="2d-array") for name, tex in self.textures.items()
        }
        self._layer_views: dict[tuple[str, int], Any] = {}
        self.signatures: dict[TileKey, bytes] = {}

    @classmethod
    def empty(cls, device: Any) -> ShadowMaps:
        """1x1 maps with one layer: what scenes without shadows bind."""
        return cls(device, 1, 1, 1, 1)

    def fits(self, cascade_size: int, cascade_layers: int, page_size: int, pages: int) -> bool:
        return (
            self.cascade_size == cascade_size
            and self.cascade_layers >= cascade_layers
            and self.page_size == page_size
            and self.pages >= pages
        )

    @property
    def nbytes(self) -> int:
        return 4 * (self.cascade_size**2 * self.cascade_layers + self.page_size**2 * self.pages)

    def layer_view(self, texture: str, layer: int) -> Any:
        """One layer as a 2d depth attachment."""
        key = (texture, layer)
        if key not in self._layer_views:
            self._layer_views[key] = self.textures[texture].create_view(
                dimension="2d", base_array_layer=layer, array_layer_count=1
            )
        return self._layer_views[key]

    def destroy(self) -> None:
        for tex in self.textures.values():
            tex.destroy()
        self._layer_views.clear()
        self.signatures.clear()
