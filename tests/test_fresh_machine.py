"""A fresh machine with Mesa's OpenGL driver but no Vulkan driver, made by hiding the Vulkan
drivers (VK_ICD_FILENAMES / VK_DRIVER_FILES pointing nowhere): set-up says it installs
lavapipe and asks apt-get for it, `froxel render` refuses the OpenGL adapter in one line with
exit 4 and leaves nothing behind, and a later Vulkan render with the same cache is unaffected.

apt-get and sudo are stand-ins on PATH that record what they are asked; nothing is installed.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
BOOTSTRAP = ROOT / "scripts" / "bootstrap.sh"
NO_VULKAN = {"VK_ICD_FILENAMES": "/nonexistent", "VK_DRIVER_FILES": "/nonexistent"}

pytestmark = pytest.mark.gpu


def _env(tmp_path: Path, **extra: str) -> dict[str, str]:
    env = dict(os.environ, XDG_RUNTIME_DIR="/tmp", FROXEL_CACHE_DIR=str(tmp_path / "cache"))
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    env.pop("FROXEL_ADAPTER", None)
    env.update(extra)
    return env


def froxel(tmp_path: Path, *args: str, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "froxel", *args],
        capture_output=True,
        text=True,
        env=_env(tmp_path, **env),
        timeout=300,
        check=False,
    )


def fake_tools(tmp_path: Path, apt_status: int) -> Path:
    """apt-get that records its arguments and exits ``apt_status``; sudo that runs its
    arguments (for a non-root run)."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    log = tmp_path / "apt.log"
    (bin_dir / "apt-get").write_text(f'#!/bin/sh\necho "$*" >> {log}\nexit {apt_status}\n')
    (bin_dir / "sudo").write_text('#!/bin/sh\nexec "$@"\n')
    for tool in bin_dir.iterdir():
        tool.chmod(0o755)
    return bin_dir


def bootstrap(tmp_path: Path, apt_status: int, **env: str) -> subprocess.CompletedProcess[str]:
    if not (ROOT / ".venv" / "bin" / "python").exists():
        pytest.skip("scripts/bootstrap.sh --check-driver needs the .venv that make test makes")
    bin_dir = fake_tools(tmp_path, apt_status)
    path = f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}"
    return subprocess.run(
        [str(BOOTSTRAP), "--check-driver"],
        capture_output=True,
        text=True,
        env=_env(tmp_path, PATH=path, **env),
        timeout=300,
        check=False,
    )


def apt_calls(tmp_path: Path) -> list[str]:
    log = tmp_path / "apt.log"
    return log.read_text().splitlines() if log.exists() else []


def test_setup_without_vulkan_installs_lavapipe_and_says_so(tmp_path):
    result = bootstrap(tmp_path, apt_status=0, **NO_VULKAN)
    # The stand-in installs nothing, so the adapter is still missing afterwards.
    assert result.returncode == 1
    assert "no Vulkan, Metal or D3D12 adapter" in result.stderr
    assert "OpenGL" in result.stderr  # what wgpu did find is named
    assert "installing Mesa's software Vulkan driver, lavapipe" in result.stderr
    assert "still no Vulkan adapter after installing lavapipe" in result.stderr
    assert any("install" in c and "mesa-vulkan-drivers" in c for c in apt_calls(tmp_path))
    assert "ready" not in result.stdout


def test_setup_without_vulkan_or_apt_says_what_to_install(tmp_path):
    result = bootstrap(tmp_path, apt_status=100, **NO_VULKAN)
    assert result.returncode == 1
    assert "sudo apt-get install mesa-vulkan-drivers libvulkan1" in result.stderr


def test_setup_with_vulkan_is_ready_without_installing(tmp_path):
    result = bootstrap(tmp_path, apt_status=0)
    assert result.returncode == 0, result.stderr
    assert "bootstrap: ready (adapter:" in result.stdout and "Vulkan" in result.stdout
    assert apt_calls(tmp_path) == []


def _one_line(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, stderr
    assert "Traceback" not in stderr
    return lines[0]


@pytest.mark.parametrize("extra", [[], ["--backend", "gl"], ["--adapter", "OpenGL"]])
def test_render_without_vulkan_refuses_the_gl_adapter_and_leaves_nothing(tmp_path, extra):
    out = tmp_path / "out.png"
    result = froxel(tmp_path, "render", "builtin:spheres", "-o", str(out), *extra, **NO_VULKAN)
    assert result.returncode == 4
    line = _one_line(result.stderr)
    assert line.startswith("froxel: error:") and "mesa-vulkan-drivers" in line
    assert not out.exists()
    cache = tmp_path / "cache"
    assert not cache.exists() or not any(cache.iterdir())


def test_info_without_vulkan_lists_the_gl_adapter_as_unusable(tmp_path):
    result = froxel(tmp_path, "info", **NO_VULKAN)
    assert result.returncode == 4
    assert "OpenGL" in result.stdout and "not usable" in result.stdout
    assert "mesa-vulkan-drivers" in _one_line(result.stderr)


def test_a_later_vulkan_render_is_unaffected(tmp_path, gpu):
    from PIL import Image

    from froxel.render.renderer import Renderer
    from froxel.scene.builtin import load_builtin

    args = ["render", "builtin:spheres", "--size", "32x24"]
    failed = froxel(tmp_path, *args, "-o", str(tmp_path / "gl.png"), **NO_VULKAN)
    assert failed.returncode == 4
    after = froxel(tmp_path, *args, "-o", str(tmp_path / "after.png"))
    assert after.returncode == 0, after.stderr
    image = np.asarray(Image.open(tmp_path / "after.png"), dtype=np.int32)
    # The same render in this process, whose cache the failed run never saw (froxel render
    # supersamples 4 jittered frames by default).
    r = Renderer(size=(32, 24), spp=4, gpu=gpu)
    expected = r.render(load_builtin("spheres")).image[..., :3]
    np.testing.assert_array_equal(image, expected)
    assert image[:4, :, 2].mean() > 40  # the sky at the top is blue, not black
