"""scripts/ksv_compare.py on the smallest sample model: froxel against the Khronos glTF Sample
Renderer, same camera, environment orientation and gamma-2.2 output. Needs the shared harness
and assets beside the repository, node and Debian's chromium (the test never installs it: on
a machine without it the test skips; `scripts/ksv_compare.py` installs it when run by hand),
and takes a few seconds once the harness has prefiltered the environment (2.5 minutes the first
time on two cores). The floors are today's numbers less a margin (docs/gltf.md records them):
a change that makes froxel drift away from the reference fails here."""

from __future__ import annotations

import importlib.util
import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
SCRIPT = ROOT / "scripts" / "ksv_compare.py"


def _load_script():
    spec = importlib.util.spec_from_file_location("ksv_compare", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def test_env_rotation_matches_the_viewers_lookup():
    """The derivation in env_rotation, checked on directions: the viewer's column for
    R_y(90) d equals froxel's for R_y(-r) d (tests/reference/ibl.py's equirect_uv)."""
    from froxel.scene.environment import rotation_y
    from tests.reference.ibl import equirect_uv

    ksv = _load_script()
    rng = np.random.default_rng(1)
    d = rng.normal(size=(200, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    for a in (0.0, 90.0, 37.0):
        lookup = d @ rotation_y(a).T
        u_ksv = 0.5 + np.arctan2(lookup[:, 2], lookup[:, 0]) / (2 * math.pi)
        e = d @ rotation_y(-ksv.env_rotation(a)).T
        u_froxel = equirect_uv(e)[:, 0]
        wrapped = (u_ksv - u_froxel + 0.5) % 1.0 - 0.5
        np.testing.assert_allclose(wrapped, 0.0, atol=1e-9)


@pytest.mark.gpu
def test_box_against_the_sample_renderer(tmp_path):
    harness, assets = SHARED / "ksv", SHARED / "assets"
    if not (harness / "render_reference.sh").is_file() or not assets.is_dir():
        pytest.skip(f"the shared Sample Renderer harness or assets are not at {SHARED}")
    if shutil.which("node") is None or not Path("/usr/bin/chromium").is_file():
        pytest.skip("the Sample Renderer harness needs node and Debian's chromium")
    ksv = _load_script()
    args = ["--out", str(tmp_path), "--size", "96", "--models", "Box", "--envs", "venice_sunset_1k"]
    args += ["--harness", str(harness), "--assets", str(assets)]
    results = ksv.run(ksv.build_parser().parse_args(args))
    assert len(results) == 1
    r = results[0]
    assert r.foreground_pixels > 1000
    assert r.psnr_db >= BOX_PSNR_FLOOR, r
    assert r.flip <= BOX_FLIP_CEILING, r
    assert (tmp_path / "Box__venice_sunset_1k.froxel.png").is_file()


# Measured 39.35 dB and 0.0442 (96 px, lavapipe), 3 dB and 0.015 of margin.
BOX_PSNR_FLOOR = 36.0
BOX_FLIP_CEILING = 0.06
