#!/usr/bin/env bash
# Makes benchmarks/.venv-pyrender: pyrender for the comparison of `froxel bench --batch`.
# pyrender 0.1.45 (its last release, 2021) pins PyOpenGL 3.1.0, whose OSMesa binding is broken;
# a newer PyOpenGL works with it. NumPy < 2 because pyrender uses removed NumPy aliases.
set -euo pipefail
cd "$(dirname "$0")"
PY=${PY:-python3}
if ! ldconfig -p | grep -q libOSMesa; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get install -y -q libosmesa6 >/dev/null || { apt-get update -q >/dev/null && apt-get install -y -q libosmesa6 >/dev/null; }
    else
        echo "pyrender_env: install Mesa's OSMesa (apt-get install libosmesa6), or use PYOPENGL_PLATFORM=egl" >&2
    fi
fi
[ -x .venv-pyrender/bin/python ] || "$PY" -m venv .venv-pyrender
.venv-pyrender/bin/pip install -q "pyrender==0.1.45" "numpy<2"
.venv-pyrender/bin/pip install -q "pyopengl>=3.1.7"
echo "pyrender_env: ready (benchmarks/.venv-pyrender/bin/python)"
