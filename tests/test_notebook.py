"""Notebooks: a small notebook executed by a headless Jupyter kernel (nbclient + ipykernel)
shows a frame with froxel.show and runs the viewer on the Jupyter canvas (jupyter_rfb)."""

from __future__ import annotations

import base64
import io
import re

import numpy as np
import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("jupyter_rfb")

from froxel.notebook import id_colors, to_html  # noqa: E402
from froxel.render.renderer import Renderer  # noqa: E402
from froxel.scene.builtin import load_builtin  # noqa: E402

SHOW = """\
import froxel
frame = froxel.Renderer(size=(64, 48)).render(froxel.load_builtin("spheres"), aovs=True)
froxel.show(frame)
"""
VIEWER = """\
from froxel.notebook import viewer
v = viewer("builtin:spheres", size=(64, 48))
# No browser here: send the resize event its widget would, then draw and present now.
v.canvas.handle_event({"event_type": "resize", "width": 64, "height": 48, "pixel_ratio": 1.0})
for _ in range(3):
    v.canvas.force_draw()
snap = v.canvas.snapshot().data
print("frames", v.frames_drawn, "shape", snap.shape, "mean", float(snap[..., :3].mean()))
v.canvas
"""


def images(html_text: str) -> dict[str, np.ndarray]:
    from PIL import Image

    found = re.findall(r'src="data:image/png;base64,([^"]+)"[^>]*alt="([^"]+)"', html_text)
    return {
        name: np.asarray(Image.open(io.BytesIO(base64.b64decode(data)))) for data, name in found
    }


@pytest.mark.image
def test_notebook_show_and_viewer(tmp_path) -> None:
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(SHOW), nbformat.v4.new_code_cell(VIEWER)]
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3", resources={
        "metadata": {"path": str(tmp_path)}}).execute()  # fmt: skip
    show_out, viewer_out = nb.cells[0].outputs, nb.cells[1].outputs
    shown = images(show_out[0]["data"]["text/html"])
    assert list(shown)[:3] == ["image", "depth", "normal"]
    # The kernel's image is the frame this process renders (rendering is deterministic).
    frame = Renderer(size=(64, 48)).render(load_builtin("spheres"), aovs=True)
    np.testing.assert_array_equal(shown["image"], frame.image)
    assert shown["depth"].shape == (48, 64)
    text = "".join(o.get("text", "") for o in viewer_out if o["output_type"] == "stream")
    match = re.search(r"frames (\d+) shape \((\d+), (\d+), (\d+)\) mean ([\d.]+)", text)
    assert match, text
    frames, h, w, _, mean = (float(v) for v in match.groups())
    assert frames >= 3 and (h, w) == (48, 64) and 10 < mean < 250
    widget = [o for o in viewer_out if o["output_type"] == "execute_result"]
    assert "application/vnd.jupyter.widget-view+json" in widget[0]["data"]


def test_show_html_and_id_colours() -> None:
    ids = np.array([[0, 1, 2], [2, 1, 0]], np.uint32)
    html_text = to_html({"instance_id": ids, "color": np.zeros((2, 3, 3), np.uint8)}, width=90)
    pictures = images(html_text)
    assert set(pictures) == {"instance_id", "color"} and 'style="width:90px"' in html_text
    colors = id_colors(ids)
    assert np.all(colors[ids == 0] == 0) and np.all(colors[ids > 0].max(axis=-1) >= 96)
    np.testing.assert_array_equal(colors[0, 1], colors[1, 1])  # stable per id
    assert not np.array_equal(colors[0, 1], colors[0, 2])
