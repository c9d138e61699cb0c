"""The Python interface: docs/api.md run block by block as a notebook would, each printed output
compared with the one the page shows; the page's table is the package's exported names; and
importing or drawing chooses no matplotlib backend."""

from __future__ import annotations

import contextlib
import io
import re
import subprocess
import sys

import encdyn

BLOCK = re.compile(r"^```(python|text)\n(.*?)^```$", re.S | re.M)


def test_the_walk_through_runs_as_documented(repo_root, built_fmu_dir, tmp_path, monkeypatch):
    for name in ("examples", "build"):  # the page runs from the repository's root
        (tmp_path / name).symlink_to(repo_root / name)
    monkeypatch.chdir(tmp_path)
    blocks = BLOCK.findall((repo_root / "docs" / "api.md").read_text())
    assert [kind for kind, _ in blocks].count("python") >= 6
    namespace: dict[str, object] = {}
    for i, (kind, text) in enumerate(blocks):
        if kind != "python":
            continue
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(text, f"docs/api.md block {i}", "exec"), namespace)
        shown = blocks[i + 1][1] if i + 1 < len(blocks) and blocks[i + 1][0] == "text" else ""
        assert out.getvalue() == shown, f"block {i}:\n{text}"
    assert not (tmp_path / "results" / "api" / "small" / "figures").exists()  # nothing drawn to files


def test_the_page_lists_every_exported_name(repo_root):
    text = (repo_root / "docs" / "api.md").read_text()
    table = text.split("| function | what it does |", 1)[1].split("\n\n", 1)[0]
    documented = set(re.findall(r"^\| `(\w+)", table, re.M)) | set(re.findall(r", `(\w+)\(", table))
    # the classes the functions return are exported beside them, named in the table's text
    assert documented | {"Graph", "RunResult", "Bound"} == set(encdyn.__all__)
    for name in encdyn.__all__:
        assert getattr(encdyn, name) is not None


def test_importing_encdyn_imports_nothing_heavy(repo_root):
    script = "import sys, encdyn; print(sorted({'numpy', 'matplotlib', 'fmpy'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                         cwd=repo_root).stdout
    assert out.strip() == "[]"


def test_importing_and_drawing_choose_no_backend(repo_root, tmp_path):
    script = """
import sys
import matplotlib
matplotlib.use("svg")
import numpy as np
import encdyn
from encdyn import heatmaps, plots
t = np.linspace(0, 1, 11)
figs = plots.run_figures({"time": t, "m.x": t, "m.x:ref": t, "m.v": 2 * t}, "run")
encdyn.save_figures(figs, sys.argv[1])
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules, sorted(figs))
"""
    out = subprocess.run([sys.executable, "-c", script, str(tmp_path)], capture_output=True, text=True,
                         check=True, cwd=repo_root).stdout
    assert out.split() == ["svg", "False", "['phase_m.png',", "'time_series.png']"]
    assert (tmp_path / "time_series.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_no_module_of_the_package_uses_pyplot_or_sets_a_backend(repo_root):
    """pyplot chooses a backend and keeps every figure alive until closed: the package draws on
    matplotlib.figure.Figure instead (docs/api.md)."""
    found = [f"{p.relative_to(repo_root)}:{i}" for p in sorted((repo_root / "orchestrator").rglob("*.py"))
             for i, line in enumerate(p.read_text().splitlines(), 1)
             if re.search(r"matplotlib\.use\(|import matplotlib\.pyplot|from matplotlib import pyplot", line)]
    assert found == []
