"""Notebooks (the optional extra ``froxel[notebook]``): :func:`show` displays a frame and its
AOVs inline, :func:`viewer` runs the interactive viewer in a Jupyter widget (jupyter_rfb).

>>> frame = froxel.Renderer(size=(320, 240)).render(scene, aovs=True)
>>> froxel.show(frame)                       # the image, then depth, normal, ... side by side
>>> froxel.notebook.viewer("builtin:spheres").canvas   # a live, orbitable view
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from froxel.app.aov import preview
from froxel.errors import FroxelError

# AOVs shown after the image, in this order, when present.
SHOWN_AOVS = ("depth", "normal", "base_color", "position", "metallic", "roughness", "occlusion")


def _png(image: np.ndarray) -> str:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8)).save(buffer, format="PNG")
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def id_colors(ids: np.ndarray) -> np.ndarray:
    """Distinct, stable colours for integer ids (a hash of the id); 0 (background) is black."""
    x = ids.astype(np.uint64)
    h = (x * np.uint64(2654435761)) & np.uint64(0xFFFFFFFF)
    rgb = np.stack([(h >> np.uint64(s)) & np.uint64(0xFF) for s in (0, 8, 16)], -1)
    rgb = (rgb.astype(np.uint16) // 2 + 96).astype(np.uint8)  # mid to bright, never black
    return np.where((ids == 0)[..., None], np.uint8(0), rgb)


def picture(name: str, values: np.ndarray, coverage: np.ndarray | None = None) -> np.ndarray:
    """An 8-bit picture of one output: sRGB images as they are, integer ids as colours, float
    AOVs through the same previews as ``--aov-dir``."""
    a = np.asarray(values)
    if a.dtype == np.uint8:
        return a
    if np.issubdtype(a.dtype, np.integer):
        return id_colors(a[..., 0] if a.ndim == 3 else a)
    covered = np.isfinite(a) if coverage is None and name == "depth" else coverage
    if covered is None:
        covered = np.ones(a.shape[:2], bool)
    return preview(name, np.nan_to_num(a, posinf=0.0, neginf=0.0), covered)


def _panels(item: Any) -> list[tuple[str, np.ndarray]]:
    """(caption, picture) pairs of a Frame, a BatchFrame, a dict of arrays or one array."""
    from froxel.batch import BatchFrame
    from froxel.render.renderer import Frame

    if isinstance(item, Frame):
        coverage = item.aovs.get("coverage")
        panels = [("image", item.image)]
        panels += [(n, picture(n, item.aovs[n], coverage)) for n in SHOWN_AOVS if n in item.aovs]
        return panels
    if isinstance(item, BatchFrame):
        return [(n, picture(n, a)) for n, a in item.arrays.items() if n != "hdr"]
    if isinstance(item, Mapping):
        return [(str(n), picture(str(n), np.asarray(a))) for n, a in item.items()]
    return [("image", picture("image", np.asarray(item)))]


def to_html(item: Any, *, names: Sequence[str] | None = None, width: int | None = None) -> str:
    """The HTML :func:`show` displays: one captioned PNG per output."""
    panels = [(n, p) for n, p in _panels(item) if names is None or n in names]
    style = f' style="width:{int(width)}px"' if width else ""
    cells = "".join(
        f'<figure style="display:inline-block;margin:4px">'
        f'<img src="data:image/png;base64,{_png(p)}"{style} alt="{html.escape(n)}"/>'
        f'<figcaption style="text-align:center">{html.escape(n)}</figcaption></figure>'
        for n, p in panels
    )
    return f'<div class="froxel-show">{cells}</div>'


def show(item: Any, *, names: Sequence[str] | None = None, width: int | None = None) -> None:
    """Display a frame (``Renderer.render``'s Frame, a batch frame, a dict of arrays or an
    array) inline in IPython/Jupyter: the image and each AOV, captioned. ``names`` picks
    outputs; ``width`` scales every picture to that many pixels."""
    try:
        from IPython.display import HTML, display
    except ImportError:
        raise FroxelError("froxel.show needs IPython: pip install 'froxel[notebook]'") from None
    display(HTML(to_html(item, names=names, width=width)))


def viewer(scene: Any, *, size: tuple[int, int] = (640, 480), **settings: Any) -> Any:
    """The interactive viewer in a Jupyter widget; show ``viewer(...).canvas`` as a cell's
    result. ``scene``: a Scene or a spec (``builtin:spheres``, a glTF path); ``settings`` go
    to the Renderer (technique, env, ...)."""
    try:
        from rendercanvas.jupyter import RenderCanvas
    except ImportError:
        raise FroxelError(
            "the notebook viewer needs jupyter_rfb: pip install 'froxel[notebook]'"
        ) from None
    from froxel.app.viewer import view

    canvas = RenderCanvas(size=size, update_mode="continuous")
    return view(scene, canvas=canvas, size=size, **settings)
