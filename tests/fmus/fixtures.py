"""Helpers over the test FMUs (graphs built around them)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any


def chain_graph(fmus: dict[str, Path], algorithm: str = "jacobi", middle: str = "TestHold",
                start: float = 1.0) -> dict[str, Any]:
    """src (y = t) -> b (y = u) -> c (y = 2 u + 0.5), all recorded."""
    return {
        "components": {
            "src": {"fmu": str(fmus["TestHold"]), "parameters": {"k": 0.0, "r": 1.0}},
            "b": {"fmu": str(fmus[middle])},
            "c": {"fmu": str(fmus["TestHold"]), "parameters": {"k": 2.0, "c": 0.5}},
        },
        "connections": [{"from": "src.y", "to": "b.u"}, {"from": "b.y", "to": "c.u"}],
        "experiment": {"start": start, "stop": start + 0.5, "step": 0.1, "algorithm": algorithm},
        "record": ["src.y", "b.y", "c.y"],
        "criteria": {"error_percent": 1.0, "cycle_time_us": 1e6},
    }


def write_graph(path: Path, graph: dict[str, Any]) -> Path:
    path.write_text(json.dumps(graph))
    return path
