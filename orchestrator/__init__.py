"""EncDyn: simulate and evaluate encrypted dynamic systems by FMU co-simulation.

The Python interface (docs/api.md walks through it):

    import encdyn
    result = encdyn.run_graph("examples/duffing_encrypted.json")   # engine="mosaik" for processes
    result.summary["error_l2_percent"], result.table["osc.x"]
    encdyn.run_sweep("study.toml", "results/study"); encdyn.sweep_rows("study.toml", "results/study")
    encdyn.eq1_bound(192, 32, degree=3, terms=5).M
    encdyn.inspect_fmu("build/fmus/DuffingEncrypted.fmu")["variables"]
    encdyn.run_figures(result)["time_series.png"]                  # matplotlib Figures

The names are imported on first use, so `import encdyn` (and the command line) stays light
and chooses no matplotlib backend. (eq1_bound, not bound: encdyn.bound is the module.)
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# public name -> the module that defines it
_API = {
    "UserError": "encdyn.errors",
    "Graph": "encdyn.graph",
    "load_graph": "encdyn.graph",
    "RunResult": "encdyn.runner",
    "run_graph": "encdyn.runner",
    "Bound": "encdyn.bound",
    "eq1_bound": "encdyn.api",
    "load_spec": "encdyn.api",
    "run_sweep": "encdyn.api",
    "sweep_rows": "encdyn.api",
    "sweep_figures": "encdyn.api",
    "run_figures": "encdyn.api",
    "save_figures": "encdyn.api",
    "inspect_fmu": "encdyn.api",
}
__all__ = sorted(_API)


def __getattr__(name: str) -> Any:
    if name not in _API:
        raise AttributeError(f"module 'encdyn' has no attribute '{name}'")
    value = getattr(importlib.import_module(_API[name]), name)
    globals()[name] = value  # once: the next access is a plain attribute
    return value


def __dir__() -> list[str]:
    return [*__all__, "__version__"]
