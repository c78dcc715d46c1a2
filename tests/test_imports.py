"""The package's import graph: no circles (lazy imports inside functions count too, so a
circle cannot hide in one), and the layers of DESIGN.md: only gpu/ imports wgpu, scene/ imports
neither gpu/ nor render/, and the app reaches the renderer through its public modules."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "froxel"


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return isinstance(test, ast.Name) and test.id == "TYPE_CHECKING"


def _imports(path: Path) -> set[str]:
    """froxel modules ``path`` imports at run time (TYPE_CHECKING blocks excluded)."""
    tree = ast.parse(path.read_text())
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("froxel"))
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("froxel"):
            for a in node.names:
                candidate = f"{node.module}.{a.name}"
                found.add(
                    candidate
                    if (PACKAGE.parent / (candidate.replace(".", "/") + ".py")).exists()
                    else node.module
                )
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def import_graph() -> dict[str, set[str]]:
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        # A package's __init__ imported through a submodule is not an edge to that submodule.
        graph[name] = {m for m in _imports(path) if m in modules and m != name}
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan 1972)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def strong(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in graph:
        if v not in index:
            strong(v)
    return out


def _package_edges_removed(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """Edges into a package's __init__ from its own submodules are how Python resolves
    ``from froxel.x import y``: not a design circle. Drop __init__ modules' outgoing edges to
    their own children, which only re-export."""
    out = {}
    for name, deps in graph.items():
        out[name] = {d for d in deps if not d.startswith(name + ".")}
    return out


def test_no_import_circles() -> None:
    cycles = _cycles(_package_edges_removed(import_graph()))
    assert not cycles, f"import circles: {cycles}"


def test_layers() -> None:
    graph = import_graph()
    for name, path in ((_module_name(p), p) for p in PACKAGE.rglob("*.py")):
        text = path.read_text()
        if "import wgpu" in text or "from wgpu" in text:
            assert name.startswith("froxel.gpu"), f"{name} imports wgpu"
        if name.startswith("froxel.scene"):
            assert not any(d.startswith(("froxel.gpu", "froxel.render")) for d in graph[name]), name
        if name.startswith("froxel.app"):
            # The app uses the renderer's public modules, never a pass or the GPU scene.
            private = ("froxel.render.passes", "froxel.render.scene_gpu", "froxel.render.graph")
            assert not any(d.startswith(private) for d in graph[name]), (name, graph[name])


def test_architecture_doc_names_real_files() -> None:
    """Every file docs/architecture.md points to exists (so the map cannot drift)."""
    import re

    root = SRC.parent
    text = (root / "docs" / "architecture.md").read_text()
    names = set(re.findall(r"`([\w/]+\.(?:py|wgsl|png))`", text))
    names |= set(re.findall(r"`((?:render|gpu|scene|app|shaders)/[\w/]*)`", text))
    assert len(names) > 20
    for name in names:
        candidates = [root / name, PACKAGE / name, root / "docs" / name, PACKAGE / "shaders" / name]
        candidates += [PACKAGE / "render" / name, PACKAGE / "render" / "scene_gpu" / name]
        candidates += [PACKAGE / "render" / "ibl" / name, PACKAGE / "gpu" / name]
        assert any(c.exists() for c in candidates), name
