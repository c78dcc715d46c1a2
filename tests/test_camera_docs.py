"""docs/camera.md references code by name: every function, pass and setting it names in
backticks exists in the sources (STYLE.md sec. 3)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def defined_names() -> set[str]:
    names: set[str] = set()
    pattern = re.compile(r"^\s*(?:def|class|fn|override|const)\s+([A-Za-z_]\w*)", re.M)
    attribute = re.compile(r"^\s*(?:self\.)?([a-z_]\w*)\s*(?::[^=]*)?=", re.M)
    # Structs and fields shared with WGSL (gpu/layouts.py), and render-graph outputs.
    schema = re.compile(r"(?:Struct|Field|output)\(\s*\"(\w+)\"")
    for path in [*ROOT.glob("src/froxel/**/*.py"), *ROOT.glob("src/froxel/shaders/*.wgsl"),
                 *ROOT.glob("tests/reference/*.py"), *ROOT.glob("tests/test_*.py")]:  # fmt: skip
        text = path.read_text()
        names |= set(pattern.findall(text)) | set(attribute.findall(text))
        names |= set(schema.findall(text))
    # The .cube format's keywords, as the parser knows them.
    lut = (ROOT / "src/froxel/scene/color_lut.py").read_text()
    names |= set(re.findall(r'key == "([A-Z0-9_]+)"', lut))
    return names


def test_camera_doc_names_only_existing_code() -> None:
    doc = (ROOT / "docs" / "camera.md").read_text()
    quoted = set(re.findall(r"`([A-Za-z_][A-Za-z0-9_.]*)(?:\(\))?`", doc))
    # Identifiers: snake_case with an underscore, or CamelCase classes; the last dotted part.
    candidates = {q.split(".")[-1] for q in quoted}
    candidates = {c for c in candidates if "_" in c.strip("_") or re.match(r"[A-Z][a-z]+[A-Z]", c)}
    files = {c for c in candidates if c.endswith(("_wgsl", "_py"))}
    missing = sorted(candidates - files - defined_names())
    assert len(candidates) > 30, "docs/camera.md lost its references"
    assert not missing, f"docs/camera.md names code that does not exist: {missing}"
