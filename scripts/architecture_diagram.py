"""Draws docs/images/architecture.png: froxel's data flow and the clustered technique's render
graph (RenderGraph.to_dot), with Graphviz `dot` (apt-get install graphviz)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from froxel.render.passes.options import ShadingOptions
from froxel.render.techniques import GraphSettings, build_graph

ROOT = Path(__file__).resolve().parents[1]

FLOW = """
  subgraph cluster_flow {
    label="data flow"; fontname=Helvetica; style=rounded;
    node [shape=box style="rounded,filled" fillcolor="#eef3fb" fontname=Helvetica fontsize=10];
    n_file [label="glTF file / builtin:NAME"];
    n_scene [label="Scene\\nscene/ (numpy, no GPU)"];
    n_gpuscene [label="GpuScene  (bind group 0)\\nrender/scene_gpu/\\nvertex + index stores,\\n\
instance table, material table,\\ntexture arrays, lights, environment,\\n\
shadow records and maps"];
    n_views [label="ViewSet  (bind group 1)\\nrender/view.py\\ncamera, cascades, cube faces"];
    n_graph [label="RenderGraph\\nrender/graph.py\\nordered, pruned, aliased, timed"];
    n_passes [label="passes  (bind group 2 from each I/O table)\\nrender/passes/"];
    n_wgsl [label="WGSL\\nshaders/ libraries + generated declarations\\n\
surface_at(), BRDF, lights, IBL"];
    n_out [label="linear HDR -> tonemap\\n-> PNG / EXR / AOVs / window"];
    n_file -> n_scene -> n_gpuscene -> n_graph; n_views -> n_graph;
    n_graph -> n_passes -> n_wgsl -> n_out;
  }
"""


def main() -> int:
    if shutil.which("dot") is None:
        print("architecture_diagram: needs Graphviz `dot` (apt-get install graphviz)")
        return 1
    graph = build_graph("clustered", GraphSettings(ShadingOptions(), with_aovs=True))
    dot = graph.to_dot()
    body = dot.split("\n", 2)[2].rsplit("}", 1)[0]
    text = (
        "digraph froxel {\n  compound=true; rankdir=LR; fontname=Helvetica;\n"
        + FLOW
        + '  subgraph cluster_graph {\n    label="technique clustered (RenderGraph.to_dot)";'
        + " style=rounded;\n"
        + body
        + "  }\n}\n"
    )
    out = ROOT / "docs" / "images" / "architecture.png"
    subprocess.run(["dot", "-Tpng", "-Gdpi=110", "-o", str(out)], input=text.encode(), check=True)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
