"""Axis labels of a sweep's figures from the models' own descriptions: a parameter column
"comp.var" is labelled with the description its component's FMU gives the variable (read from
the model description; nothing runs), "comp.nu" (nu = rho' - rho) with what it is. The spec's
own labels win over these (encdyn.heatmaps)."""

from __future__ import annotations

from pathlib import Path

from encdyn.errors import UserError
from encdyn.graph import read_json
from encdyn.modeldesc import describe_fmu, variables_of
from encdyn.sweep.check import VIRTUAL_NU
from encdyn.sweep.spec import SweepSpec

SHORT = 50  # characters of a description an axis shows whole; a longer one up to its first ':'


def _short(text: str) -> str:
    text = " ".join(text.split())
    return text if len(text) <= SHORT else text.split(":")[0].split(";")[0][:SHORT]


def column_labels(spec: SweepSpec) -> dict[str, str]:
    """{"comp.var": "description (comp.var)"} for the spec's parameter columns its graphs' FMUs
    describe."""
    out: dict[str, str] = {}
    for graph in spec.graph:
        try:
            components = read_json(Path(graph)).get("components", {})
        except UserError:
            continue  # the sweep itself reports a graph that does not load
        for column in spec.params:
            comp, _, var = column.partition(".")
            c = components.get(comp)
            if column in out or not isinstance(c, dict) or not isinstance(c.get("fmu"), str):
                continue
            if var == VIRTUAL_NU:
                out[column] = f"nu = rho' - rho, bits ({column})"
                continue
            try:
                v = variables_of(describe_fmu((Path(graph).parent / c["fmu"]).resolve())).get(var)
            except UserError:
                continue
            if v is not None and v.description:
                unit = f" [{v.unit}]" if v.unit else ""
                out[column] = f"{_short(v.description)}{unit} ({column})"
    return out
