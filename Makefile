# The two set-up commands of the README:
#   make demo   install everything, render builtin:spheres to out/demo.png
#   make test   install everything, run lint, type checks and the test suite
PY ?= python3
# Vulkan's loader complains without one on headless machines.
export XDG_RUNTIME_DIR ?= /tmp
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test check lint setup layouts

$(VENV)/.installed: pyproject.toml scripts/bootstrap.sh
	PY=$(PY) scripts/bootstrap.sh
	touch $@

setup: $(VENV)/.installed

demo: setup
	$(BIN)/froxel render builtin:spheres -o out/demo.png --size 960x720

lint: setup
	$(BIN)/ruff check src tests
	$(BIN)/ruff format --check src tests
	$(BIN)/mypy src

test: lint
	$(BIN)/python -m pytest -q

layouts: setup
	$(BIN)/python -m froxel.gpu.layouts
