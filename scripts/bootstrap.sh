#!/usr/bin/env bash
# Installs froxel and its test tools into .venv, and makes sure wgpu finds a GPU adapter of a
# backend froxel renders with (Vulkan, Metal or D3D12; wgpu's OpenGL adapters do not count).
# Where it finds none, it installs Mesa's software Vulkan driver (lavapipe) when it can
# (root or sudo, and apt-get), says so, and otherwise stops saying what to install.
#
#   scripts/bootstrap.sh                 everything (make demo / make test run this)
#   scripts/bootstrap.sh --check-driver  only the adapter check (and lavapipe), with .venv there
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-python3}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}

as_root() { if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else return 1; fi; }
apt_install() {
    command -v apt-get >/dev/null || return 1
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$@" >/dev/null 2>&1 || {
        as_root apt-get update -q >/dev/null 2>&1 && \
        as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$@" >/dev/null
    }
}

install_python() {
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
}

# Prints the adapter froxel would render with, or fails (wgpu's own chatter goes nowhere).
probe() {
    .venv/bin/python -c 'from froxel.gpu.context import adapter_label, usable_adapters as u
a = u()
print(adapter_label(a[0])) if a else exit(1)' 2>/dev/null
}

# What wgpu does find, for the message when nothing usable is there.
found() {
    .venv/bin/python -c 'from froxel.gpu.context import describe_adapters as d
print(", ".join(a["adapter"] + " (" + a["backend"] + ")" for a in d()) or "none")' \
        2>/dev/null || echo "unknown"
}

check_driver() {
    if adapter=$(probe); then
        echo "bootstrap: ready (adapter: $adapter)"
        return
    fi
    echo "bootstrap: no Vulkan, Metal or D3D12 adapter (wgpu finds: $(found));" \
         "installing Mesa's software Vulkan driver, lavapipe (mesa-vulkan-drivers)" >&2
    if ! apt_install mesa-vulkan-drivers libvulkan1; then
        echo "bootstrap: could not install it. Install a GPU driver, or Mesa's software" \
             "driver: sudo apt-get install mesa-vulkan-drivers libvulkan1" >&2
        exit 1
    fi
    if ! adapter=$(probe); then
        echo "bootstrap: still no Vulkan adapter after installing lavapipe (wgpu finds:" \
             "$(found)); is VK_ICD_FILENAMES or VK_DRIVER_FILES set?" >&2
        exit 1
    fi
    echo "bootstrap: installed lavapipe; ready (adapter: $adapter)"
}

if [ "${1:-}" = "--check-driver" ]; then
    [ -x .venv/bin/python ] || { echo "bootstrap: no .venv; run scripts/bootstrap.sh" >&2; exit 1; }
    check_driver
    exit 0
fi
install_python
# The viewer's window tests need a virtual X server, and glfw the X client libraries.
if ! command -v Xvfb >/dev/null; then
    apt_install xvfb libx11-6 libx11-xcb1 libxrandr2 libxinerama1 libxcursor1 libxi6 libxext6 \
        libxrender1 || echo "bootstrap: no Xvfb (apt-get install xvfb); the viewer's window" \
        "tests will skip unless a DISPLAY is set" >&2
fi
check_driver
