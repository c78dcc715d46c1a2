"""The split-sum LUT against a float64 quadrature of the same BRDFs, and its disk cache."""

from __future__ import annotations

import numpy as np
import pytest

from froxel.cache import CacheWarning
from tests.reference.ibl import dfg_integrate

pytestmark = pytest.mark.gpu

SIZE = 128  # DFG_LUT_SIZE
# Texels spanning the LUT, grazing and normal incidence, smooth and rough.
GRID = (0, 1, 3, 8, 20, 40, 64, 90, 115, 127)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FROXEL_CACHE_DIR", str(tmp_path))
    return tmp_path


@pytest.fixture(scope="module")
def gpu_lut(shared):
    """The LUT computed now on the GPU (not read from a cache)."""
    from froxel.gpu.resources import read_texture
    from froxel.render.passes.dfg_lut import compute_dfg_lut

    return read_texture(shared.device, compute_dfg_lut(shared, SIZE)).astype(np.float64)


def test_lut_matches_float64_quadrature(gpu_lut):
    err = np.zeros(4)
    for j in GRID:
        for i in GRID:
            ref = dfg_integrate((i + 0.5) / SIZE, (j + 0.5) / SIZE)
            err = np.maximum(err, np.abs(gpu_lut[j, i] - ref))
    # rg: glTF (height-correlated Smith) scale and bias; ba: seed (separable Smith).
    assert err.max() < 0.005, f"max abs error per channel {err}"


def test_lut_reference_is_converged():
    """The reference itself: doubling its resolution changes it far less than the tolerance."""
    for nov, r in ((0.004, 0.15), (0.004, 1.0), (0.5, 0.5), (1.0, 0.004)):
        coarse = dfg_integrate(nov, r, 1024, 48)
        fine = dfg_integrate(nov, r, 4096, 96)
        assert np.abs(coarse - fine).max() < 5e-4


def test_lut_analytic_limits():
    """At roughness 0 the lobe is a mirror: A + B = 1 and B = (1 - NoV)^5 (Schlick at VoH = NoV)."""
    for nov in (0.2, 0.6, 0.95):
        scale, bias, seed_scale, seed_bias = dfg_integrate(nov, 1e-3)
        assert scale + bias == pytest.approx(1.0, abs=2e-3)
        assert bias == pytest.approx((1 - nov) ** 5, abs=2e-3)
        assert seed_scale + seed_bias == pytest.approx(1.0, abs=2e-3)


def test_lut_disk_cache_round_trip(shared, cache, monkeypatch, gpu_lut):
    from froxel.gpu.resources import read_texture
    from froxel.render import ibl
    from froxel.render.passes import dfg_lut

    runs = []
    compute = dfg_lut.compute_dfg_lut

    def counting(*args, **kwargs):
        runs.append(1)
        return compute(*args, **kwargs)

    monkeypatch.setattr(dfg_lut, "compute_dfg_lut", counting)
    first = read_texture(shared.device, ibl.load_or_compute_dfg_lut(shared, SIZE))
    assert len(runs) == 1
    files = list(cache.glob("dfg_lut-*.fxc"))
    assert len(files) == 1
    second = read_texture(shared.device, ibl.load_or_compute_dfg_lut(shared, SIZE))
    assert len(runs) == 1, "the second start recomputed the LUT instead of loading it"
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(first.astype(np.float64), gpu_lut)


def test_lut_cache_used_by_a_new_device_context(gpu, cache, monkeypatch):
    """A second start (new SharedResources) loads the LUT; a corrupt file is recomputed."""
    from froxel.render import ibl
    from froxel.render.passes import dfg_lut
    from froxel.render.shared import SharedResources

    runs = []
    compute = dfg_lut.compute_dfg_lut
    monkeypatch.setattr(
        dfg_lut, "compute_dfg_lut", lambda *a, **k: runs.append(1) or compute(*a, **k)
    )
    SharedResources(gpu)
    shared = SharedResources(gpu)
    assert len(runs) == 1
    path = ibl.dfg_lut_cache_key(shared, SIZE, 1024).path
    path.write_bytes(b"not a cache entry")
    with pytest.warns(CacheWarning, match="ignoring the cache entry"):
        SharedResources(gpu)
    assert len(runs) == 2


def test_cache_dir_honours_environment(monkeypatch, tmp_path):
    from froxel.render.ibl import cache_dir

    monkeypatch.delenv("FROXEL_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "froxel"
    monkeypatch.setenv("FROXEL_CACHE_DIR", str(tmp_path / "mine"))
    assert cache_dir() == tmp_path / "mine"
