#!/usr/bin/env python3
"""A glTF sample of the material extensions for scripts/ksv_compare.py: the spheres of
builtin:materials (froxel.scene.builtin.material_spheres: one KHR_materials_* extension each,
factors only) in a 4 x 2 grid, written as ``OUT/models/MaterialSpheres/glTF-Binary/
MaterialSpheres.glb`` so that

    .venv/bin/python scripts/material_spheres_glb.py out/ext-assets
    cp -r ../shared/assets/environments out/ext-assets/
    .venv/bin/python scripts/ksv_compare.py --assets out/ext-assets --out out/ksv-ext

compares froxel with the Khronos Sample Renderer on them (docs/gltf.md). The file has no
lights and no camera: both renderers are lit by the environment alone, from the Sample
Renderer's default view.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # tests.gltf_builder writes the file

from tests.gltf_builder import GltfBuilder  # noqa: E402

from froxel.scene.builtin import material_spheres  # noqa: E402
from froxel.scene.geometry import uv_sphere  # noqa: E402
from froxel.scene.types import Material  # noqa: E402


def material_json(m: Material) -> tuple[dict[str, Any], list[str]]:
    """The glTF material of ``m`` (factors only) and the extensions it uses."""
    pbr = {
        "baseColorFactor": list(m.base_color_factor),
        "metallicFactor": m.metallic_factor,
        "roughnessFactor": m.roughness_factor,
    }
    ext: dict[str, dict[str, Any]] = {}
    if m.ior != 1.5:
        ext["KHR_materials_ior"] = {"ior": m.ior}
    if m.specular is not None:
        ext["KHR_materials_specular"] = {
            "specularFactor": m.specular.factor,
            "specularColorFactor": list(m.specular.color_factor),
        }
    if m.clearcoat is not None:
        ext["KHR_materials_clearcoat"] = {
            "clearcoatFactor": m.clearcoat.factor,
            "clearcoatRoughnessFactor": m.clearcoat.roughness_factor,
        }
    if m.sheen is not None:
        ext["KHR_materials_sheen"] = {
            "sheenColorFactor": list(m.sheen.color_factor),
            "sheenRoughnessFactor": m.sheen.roughness_factor,
        }
    if m.iridescence is not None:
        ext["KHR_materials_iridescence"] = {
            "iridescenceFactor": m.iridescence.factor,
            "iridescenceIor": m.iridescence.ior,
            "iridescenceThicknessMinimum": m.iridescence.thickness_minimum,
            "iridescenceThicknessMaximum": m.iridescence.thickness_maximum,
        }
    if m.anisotropy is not None:
        ext["KHR_materials_anisotropy"] = {
            "anisotropyStrength": m.anisotropy.strength,
            "anisotropyRotation": m.anisotropy.rotation,
        }
    if m.transmission is not None:
        ext["KHR_materials_transmission"] = {"transmissionFactor": m.transmission.factor}
    if m.volume is not None:
        ext["KHR_materials_volume"] = {"thicknessFactor": m.volume.thickness_factor}
    if m.dispersion > 0.0:
        ext["KHR_materials_dispersion"] = {"dispersion": m.dispersion}
    if m.unlit:
        ext["KHR_materials_unlit"] = {}
    out: dict[str, Any] = {"name": m.name, "pbrMetallicRoughness": pbr}
    if ext:
        out["extensions"] = ext
    return out, list(ext)


def write(out: Path) -> Path:
    b = GltfBuilder()
    sphere = uv_sphere(0.4, 64, 32)
    assert sphere.tangents is not None
    nodes = []
    for k, (name, m) in enumerate(material_spheres()):
        material, used = material_json(m)
        for extension in used:
            b.use_extension(extension)
        prim = b.primitive(
            sphere.positions,
            normals=sphere.normals,
            tangents=sphere.tangents,
            texcoords=tuple(sphere.texcoords),
            indices=sphere.indices,
            material=b.material(**material),
        )
        row, col = divmod(k, 4)
        at = [(col - 1.5) * 1.0, 0.5 - 1.0 * row, 0.0]
        nodes.append(b.node(name=name, mesh=b.mesh(prim, name=name), translation=at))
    b.scene(nodes, default=True)
    return b.write_glb(out / "models" / "MaterialSpheres" / "glTF-Binary" / "MaterialSpheres.glb")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    parser.add_argument("out", help="the assets folder to write models/MaterialSpheres into")
    path = write(Path(parser.parse_args(argv).out))
    print(f"wrote {path} ({math.ceil(path.stat().st_size / 1024)} KiB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
