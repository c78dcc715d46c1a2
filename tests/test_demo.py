"""End to end: ``froxel render builtin:spheres`` writes a PNG in which the 36 spheres visibly
differ the way their materials say (roughness along +Y, metallic along +X): located by
projecting the known sphere grid through the scene's camera, measured in linear luminance."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from froxel.app.cli import main
from froxel.scene.builtin import load_builtin
from tests.reference import camera as ref_camera
from tests.reference import tonemap as ref_tonemap

pytestmark = pytest.mark.image

SIZE = 192
SPHERE_RADIUS = 0.4
REC709 = np.array([0.2126, 0.7152, 0.0722])


@pytest.fixture(scope="module")
def demo_png(gpu, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("demo") / "spheres.png"
    assert main(["render", "builtin:spheres", "-o", str(out), "--size", f"{SIZE}x{SIZE}"]) == 0
    return out


@pytest.fixture(scope="module")
def sphere_stats(demo_png) -> dict[tuple[int, int], dict[str, float]]:
    """Per sphere (metallic index i, roughness index j): peak and mean linear luminance and the
    mean linear colour over the inner 85 % of its projected disk."""
    image = np.asarray(Image.open(demo_png).convert("RGB")).astype(np.float64) / 255.0
    linear = ref_tonemap.srgb_to_linear(image)
    view = load_builtin("spheres").camera_views()[0]
    cam = view.camera
    view_proj = ref_camera.perspective_reversed_z(
        cam.yfov, 1.0, cam.znear, cam.zfar
    ) @ np.linalg.inv(view.world)
    y, x = np.mgrid[0:SIZE, 0:SIZE] + 0.5
    stats = {}
    for i in range(6):
        for j in range(6):
            centre = np.array([(i - 2.5) * 1.0, 0.6 + j * 1.0, 0.0])
            px = ref_camera.ndc_to_pixel(ref_camera.project(view_proj, centre), SIZE, SIZE)
            distance = float(np.linalg.norm(centre - view.position))
            radius_px = SPHERE_RADIUS / (distance * math.tan(cam.yfov / 2)) * SIZE / 2
            disk = (x - px[0]) ** 2 + (y - px[1]) ** 2 < (0.85 * radius_px) ** 2
            assert disk.sum() > 150, "each sphere covers ~ 9 px of radius at 192 px"
            lum = linear[disk] @ REC709
            stats[(i, j)] = {
                "peak": float(lum.max()),
                "mean": float(lum.mean()),
                "red": float(linear[disk][:, 0].mean()),
                "green": float(linear[disk][:, 1].mean()),
            }
    return stats


def test_demo_png_is_a_picture(demo_png) -> None:
    image = np.asarray(Image.open(demo_png))
    assert image.shape == (SIZE, SIZE, 3)
    assert image.std() > 10 and len(np.unique(image.reshape(-1, 3), axis=0)) > 500


def test_the_grid_is_where_the_camera_says(sphere_stats) -> None:
    """Each projected disk is red (the spheres' base colour) wherever it is lit at all."""
    lit = [s for s in sphere_stats.values() if s["mean"] > 0.005]
    assert len(lit) >= 30
    assert all(s["red"] > 2.0 * s["green"] for s in lit)


def test_rough_and_smooth_spheres_differ_in_highlight_peak(sphere_stats) -> None:
    """In every metallic column the highlight's peak falls as roughness grows (the GGX lobe
    widens: 0.2 -> 0.4 -> 0.6 strictly, and 0.2 is at least 3x the roughest; the default sky
    adds a broad reflection to every sphere, which is what keeps the ratio from growing larger).
    Roughness 0 is left out: its highlight (roughness clamped to 0.045) is far smaller than a
    pixel at this size, so whether a pixel centre lands on it is luck."""
    for i in range(6):
        peak = [sphere_stats[(i, j)]["peak"] for j in range(6)]
        assert peak[1] > peak[2] > peak[3] >= 0.95 * peak[5], (i, peak)
        assert peak[1] > 3.0 * peak[5], (i, peak)


def test_metals_differ_from_dielectrics(sphere_stats) -> None:
    """Metals have no diffuse lobe: a smooth red metal only mirrors the sky's red part and the
    sun (mean luminance several times below the dielectric's), and its light is concentrated
    in the highlight (peak / mean at least twice the dielectric's)."""
    for j in (0, 1):
        assert sphere_stats[(0, j)]["mean"] > 3.0 * sphere_stats[(5, j)]["mean"], j
    for j in (1, 2):
        contrast = [sphere_stats[(i, j)]["peak"] / sphere_stats[(i, j)]["mean"] for i in range(6)]
        assert contrast[5] > 2.0 * contrast[0], (j, contrast)
