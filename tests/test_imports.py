"""The package's layout rules, read from the sources (module-level imports, TYPE_CHECKING blocks
left out): no import cycle between modules; drawing (heatmaps, plots) apart from the sweep
engine; the mosaik placement on the graph's data model only."""

from __future__ import annotations

import ast
from pathlib import Path


def _modules(root: Path) -> dict[str, Path]:
    out = {}
    for p in root.rglob("*.py"):
        parts = ["encdyn", *p.relative_to(root).with_suffix("").parts]
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    return out


def _imports(path: Path, modules: dict[str, Path]) -> set[str]:
    """The encdyn modules a module imports when it is imported (not inside its functions)."""
    out = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "encdyn":
            for alias in node.names:
                name = f"{node.module}.{alias.name}"
                out.add(name if name in modules else node.module)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in modules}
    return out


def _graph(repo_root: Path) -> dict[str, set[str]]:
    modules = _modules(repo_root / "orchestrator")
    edges = {}
    for name, path in modules.items():
        direct = _imports(path, modules)
        # importing a.b.c runs the packages a.b first, unless they are this module's own
        parents = {".".join(d.split(".")[:i]) for d in direct for i in range(2, d.count(".") + 1)}
        edges[name] = direct | {p for p in parents if p in modules and not f"{name}.".startswith(f"{p}.")}
    return edges


def test_no_import_cycle(repo_root):
    edges = _graph(repo_root)
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append([*path[path.index(nxt):], nxt])
            elif nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = 2

    for name in sorted(edges):
        if name not in state:
            visit(name, [name])
    assert cycles == []


def test_drawing_and_placement_depend_on_what_they_need_only(repo_root):
    edges = _graph(repo_root)
    for drawing in ("encdyn.heatmaps", "encdyn.plots"):
        assert "encdyn.sweep.engine" not in edges[drawing], drawing
    assert {m for m in edges["encdyn.distributed.placement"] if m.startswith("encdyn.graph")} == \
        {"encdyn.graph.model", "encdyn.graph"}  # the model (whose package is imported with it)
