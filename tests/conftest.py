"""Shared fixtures: one GPU context and shared resources for the whole run."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")

ASSETS = Path(__file__).resolve().parents[2] / "shared" / "assets"
ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"


@pytest.fixture(scope="session")
def gpu():
    from froxel.errors import GpuError
    from froxel.gpu.context import get_context

    try:
        return get_context()
    except GpuError as exc:  # only when no adapter exists at all; CI always has lavapipe
        pytest.skip(f"no wgpu adapter: {exc}")


@pytest.fixture(scope="session")
def shared(gpu):
    from froxel.render.shared import shared_resources

    return shared_resources(gpu)


@pytest.fixture
def artifacts(request) -> Path:
    """A folder for diff images of a failing image test."""
    path = ARTIFACTS / request.node.name
    path.mkdir(parents=True, exist_ok=True)
    return path
