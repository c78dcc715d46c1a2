"""HDR outputs do not depend on exposure.

Radiance used to be read back from the pre-exposed float16 target, so it clipped at
65504 * 1.2 * 2^EV: at --exposure -8 the sun (radiance ~38,700) came out as 307, and at extreme
exposures as inf or NaN. render(hdr=True) now draws into rgba32float; these tests compare the
radiance across the whole accepted EV range with the value at EV 0 and with the physical value.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from froxel.render.renderer import EXPOSURE_RANGE, Renderer
from froxel.scene.builtin import load_builtin
from froxel.scene.camera import look_at
from froxel.scene.environment import Environment, Sky
from froxel.scene.types import Camera, CameraView

pytestmark = pytest.mark.gpu

EXPOSURES = (EXPOSURE_RANGE[0], -8.0, 0.0, 8.0, EXPOSURE_RANGE[1])
# Radiance near float16's limit in the environment (cube maps are float16: exact here).
BRIGHT = 40000.0


@pytest.mark.parametrize("technique", ["forward", "deferred", "clustered"])
def test_hdr_of_a_bright_environment_is_the_same_at_every_exposure(gpu, technique):
    renderer = Renderer(
        size=(24, 16), technique=technique, env=Environment.uniform(BRIGHT, BRIGHT, BRIGHT)
    )
    scene = load_builtin("spheres")
    frames = {}
    for ev in EXPOSURES:
        renderer.exposure = ev
        frames[ev] = renderer.render(scene, hdr=True).hdr
    reference = frames[0.0]
    assert reference is not None and np.all(np.isfinite(reference))
    background = renderer.render(scene, aovs=True).aovs["coverage"] == 0
    assert background.any() and (~background).any()
    # Where nothing is drawn, the radiance is the environment's, far above float16 at EV < 0.
    np.testing.assert_allclose(reference[background], BRIGHT, rtol=1e-6)
    for ev, hdr in frames.items():
        np.testing.assert_allclose(hdr, reference, rtol=1e-5, atol=1e-3, err_msg=f"EV {ev}")


@pytest.mark.parametrize("aa", ["none", "taa"])
def test_hdr_through_the_camera_pipeline_is_the_same_at_every_exposure(gpu, aa):
    """Under the sky the surfaces pass aerial perspective, and with TAA its float32 history
    (or supersampling's mean): at EV -32 their pre-exposed radiance is far above float16's
    range, and none of those passes may clip it."""
    renderer = Renderer(size=(24, 16), aa=aa, spp=4, env="sky")
    scene = load_builtin("spheres")
    frames = {}
    for ev in (EXPOSURE_RANGE[0], 0.0):
        renderer.exposure = ev
        frames[ev] = renderer.render(scene, hdr=True).hdr
    low, reference = frames[EXPOSURE_RANGE[0]], frames[0.0]
    assert low is not None and reference is not None
    assert float(reference.max()) / 1.2 * 2.0**32 > 65504  # pre-exposed, beyond float16
    np.testing.assert_allclose(low, reference, rtol=1e-4, atol=1e-9)


def test_hdr_of_the_sun_disk_is_its_radiance_at_every_exposure(gpu):
    sky = Sky()
    renderer = Renderer(size=(9, 9), env=Environment.sky(sky), default_light="off")
    # A 0.2 degree field of view centred on the sun (angular radius 0.27 degrees).
    towards = sky.sun_direction
    world = look_at(np.zeros(3), towards)
    view = CameraView(Camera(yfov=math.radians(0.2)), world)
    expected = sky.sun_disk_radiance()
    assert float(expected.max()) > 65504 * 1.2 * 2.0**-8  # what float16 at EV -8 held
    for ev in EXPOSURES:
        renderer.exposure = ev
        hdr = renderer.render(load_builtin("spheres"), camera=view, hdr=True).hdr
        assert hdr is not None
        # The disk plus a little sky around it; the sky adds well under 1 %.
        np.testing.assert_allclose(hdr[4, 4], expected, rtol=0.01, err_msg=f"EV {ev}")


def test_the_tonemapped_image_is_the_same_with_and_without_hdr(gpu):
    renderer = Renderer(size=(24, 16), exposure=-2.0)
    scene = load_builtin("spheres")
    plain = renderer.render(scene).image.astype(int)
    with_hdr = renderer.render(scene, hdr=True).image.astype(int)
    # Only float16 rounding of the radiance target differs: at most one 8-bit step.
    assert np.abs(plain - with_hdr).max() <= 1


@pytest.mark.parametrize("ev", [math.nan, math.inf, -math.inf, 1e308, -1e308, 33.0, -32.5])
def test_renderer_refuses_an_exposure_outside_the_range(gpu, ev):
    with pytest.raises(ValueError, match=r"exposure must be an EV100 in -32\.\.32"):
        Renderer(size=(8, 8), exposure=ev)
