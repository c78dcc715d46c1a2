"""WGSL errors in composed modules name the library file and its line (gpu/shaders.py)."""

from __future__ import annotations

import re

import pytest

from froxel.errors import ShaderError
from froxel.gpu.pipelines import create_compute_pipeline
from froxel.gpu.shaders import SHADER_DIR, compose, create_shader_module


def line_of(library_file: str, pattern: str) -> int:
    """1-based line of the first match of ``pattern`` in a library file (never hard-coded, so
    the test survives edits above it)."""
    for number, text in enumerate((SHADER_DIR / library_file).read_text().splitlines(), 1):
        if re.search(pattern, text):
            return number
    raise AssertionError(f"{pattern!r} not in {library_file}")


def shader_error(device, sources) -> str:
    with pytest.raises(ShaderError) as info:
        create_shader_module(device, sources, "test module")
    return str(info.value)


def test_error_in_a_user_source_names_it(gpu) -> None:
    broken = (
        "my_pass.wgsl",
        "fn f() -> f32 {\n    let x = 1.0;\n    return x + undefined_value;\n}\n",
    )
    message = shader_error(gpu.device, ["generated/layouts.wgsl", "common.wgsl", broken])
    assert "my_pass.wgsl:3:16" in message
    assert "undefined_value" in message
    # The listing marks the offending line with its origin.
    assert re.search(r"^> my_pass\.wgsl:3 +\| +return x \+ undefined_value;", message, re.M)


def test_error_inside_a_library_file_names_its_line(gpu) -> None:
    """brdf.wgsl composed without common.wgsl: PI is undefined where D_GGX first uses it."""
    message = shader_error(gpu.device, ["brdf.wgsl"])
    line = line_of("brdf.wgsl", r"\bPI\b")
    assert f"brdf.wgsl:{line}:" in message, message
    assert "PI" in message


def test_redefinition_names_both_places(gpu) -> None:
    """A user source that redefines a library function: naga's secondary label (the library's
    definition) is only in its code frame, whose gutter is remapped to file:line too."""
    prelude = ("prelude.wgsl", "fn D_GGX(x: f32) -> f32 {\n    return x;\n}\n")
    message = shader_error(gpu.device, [prelude, "common.wgsl", "brdf.wgsl"])
    assert "prelude.wgsl:1:4" in message
    assert f"brdf.wgsl:{line_of('brdf.wgsl', r'^fn D_GGX')} │" in message, message


def test_composed_lines_map_back() -> None:
    composed = compose(["common.wgsl", ("x.wgsl", "// one\n// two\n")])
    n_common = len((SHADER_DIR / "common.wgsl").read_text().rstrip("\n").split("\n"))
    assert composed.locate(1) == ("common.wgsl", 1)
    assert composed.locate(n_common) == ("common.wgsl", n_common)
    assert composed.locate(n_common + 2) == ("x.wgsl", 2)
    assert composed.locate(n_common + 3) == ("<composed>", n_common + 3)


def test_pipeline_errors_name_the_pipeline(gpu) -> None:
    module = create_shader_module(
        gpu.device,
        [("ok.wgsl", "@compute @workgroup_size(1)\nfn main() {\n}\n")],
        "ok",
    )
    with pytest.raises(ShaderError, match="could not create compute pipeline 'my pipeline'"):
        create_compute_pipeline(
            gpu.device,
            "my pipeline",
            layout="auto",
            compute={"module": module, "entry_point": "nope"},
        )
