#!/usr/bin/env bash
# Installs froxel and its test tools into .venv, and makes sure wgpu finds a GPU adapter.
# Where it finds none, it installs Mesa's software Vulkan driver (lavapipe) when it can
# (root + apt-get), and otherwise stops saying what to install.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-python3}

as_root() { if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else return 1; fi; }
apt_install() {
    command -v apt-get >/dev/null || return 1
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$@" >/dev/null 2>&1 || {
        as_root apt-get update -q >/dev/null 2>&1 && \
        as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$@" >/dev/null
    }
}

if ! command -v "$PY" >/dev/null; then
    echo "bootstrap: $PY not found; install Python >= 3.11" >&2; exit 1
fi
"$PY" -c 'import sys; sys.exit(sys.version_info < (3, 11))' || {
    echo "bootstrap: froxel needs Python >= 3.11 ($PY is $("$PY" --version))" >&2; exit 1; }
if ! "$PY" -m venv --help >/dev/null 2>&1 || ! "$PY" -c 'import ensurepip' 2>/dev/null; then
    apt_install python3-venv || { echo "bootstrap: install python3-venv" >&2; exit 1; }
fi
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip >/dev/null
.venv/bin/python -m pip install -q -e ".[dev,viewer,compressed,ray,notebook]"

# Only Vulkan, Metal or D3D12 adapters count: wgpu's OpenGL backend (e.g. Mesa's llvmpipe GL)
# cannot run froxel's compute passes.
probe='import sys; from froxel.gpu.context import usable_adapters; sys.exit(0 if usable_adapters() else 1)'
if ! XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp} .venv/bin/python -c "$probe" 2>/dev/null; then
    echo "bootstrap: no Vulkan, Metal or D3D12 adapter; installing Mesa's lavapipe (mesa-vulkan-drivers)" >&2
    if ! apt_install mesa-vulkan-drivers libvulkan1; then
        echo "bootstrap: wgpu finds no Vulkan adapter. Install a GPU driver, or Mesa's software" \
             "driver: sudo apt-get install mesa-vulkan-drivers libvulkan1" >&2
        exit 1
    fi
    XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp} .venv/bin/python -c "$probe" || {
        echo "bootstrap: still no adapter after installing lavapipe" >&2; exit 1; }
fi
# The viewer's window tests need a virtual X server, and glfw the X client libraries.
if ! command -v Xvfb >/dev/null; then
    apt_install xvfb libx11-6 libx11-xcb1 libxrandr2 libxinerama1 libxcursor1 libxi6 libxext6 \
        libxrender1 || echo "bootstrap: no Xvfb (apt-get install xvfb); the viewer's window" \
        "tests will skip unless a DISPLAY is set" >&2
fi
echo "bootstrap: ready ($(XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp} .venv/bin/python -m froxel info | head -1 | sed 's/^ *//'))"
