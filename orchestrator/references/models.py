"""Model references of a graph: which components play which role, and their parameter values
(the graph's values and overrides over the FMUs' defaults, with the reference's own
`parameters` on top), so no second copy of the model parameters exists."""

from __future__ import annotations

from typing import Any

import numpy as np

from orchestrator.errors import UserError
from orchestrator.graph import Graph
from orchestrator.references import duffing, teleop

# role -> predicate on the FMU's model name
_ROLES = {
    "duffing": {"oscillator": lambda m: m.startswith("Duffing")},
    "teleop": {
        "local": lambda m: m == "TeleopLocalPlant",
        "remote": lambda m: m == "TeleopRemotePlant",
        "controller": lambda m: m.startswith("TeleopController"),
    },
}


def roles(graph: Graph, family: str) -> dict[str, str]:
    """role -> component name: from $.reference.components, else the one component whose FMU fits."""
    given = (graph.reference or {}).get("components", {})
    out = {}
    for role, fits in _ROLES[family].items():
        if role in given:
            out[role] = given[role]
            continue
        found = [n for n, c in graph.components.items() if fits(c.md.modelName or "")]
        if len(found) != 1:
            raise UserError(f"{graph.name}: $.reference.components.{role}: expected the component that is "
                            f"the {role} (found {len(found)} candidates: {', '.join(found) or 'none'})")
        out[role] = found[0]
    unknown = set(given) - set(out)
    if unknown:
        raise UserError(f"{graph.name}: $.reference.components: unknown role '{sorted(unknown)[0]}' "
                        f"(expected: {', '.join(_ROLES[family])})")
    return out


def parameters(graph: Graph, comp: str, needed: tuple[str, ...]) -> dict[str, Any]:
    """comp's parameter values, with the reference's `parameters` on top: a bare name applies to
    every component of the model, "comp.param" to that component only."""
    values = graph.components[comp].resolved_parameters()
    for key, value in (graph.reference or {}).get("parameters", {}).items():
        owner, _, name = key.rpartition(".")
        if owner in ("", comp):
            values[name] = value
    missing = [k for k in needed if values.get(k) is None]
    if missing:
        raise UserError(f"{graph.name}: $.reference: component '{comp}' has no parameter "
                        f"{', '.join(missing)} (expected a {graph.reference['model']} model)")
    return values


_CONTROLLER = ("mm", "ms", "mms", "mu_m", "mu_s", "kp", "kd", "cf", "Ts")
_PLANT = ("m", "b", "mu", "x0", "v0")


def model_reference(graph: Graph, times: np.ndarray) -> dict[str, np.ndarray]:
    """The reference variables of graph's model reference at `times`."""
    model = graph.reference["model"]
    if model.startswith("duffing"):
        osc = roles(graph, "duffing")["oscillator"]
        need = (*duffing.PARAMETERS, "Ts") if model == "duffing-euler" else duffing.PARAMETERS
        p = parameters(graph, osc, need)
        return duffing.continuous(p, times) if model == "duffing-continuous" else duffing.euler(p, times)
    r = roles(graph, "teleop")
    local = parameters(graph, r["local"], (*_PLANT, "f_amp", "f_start", "f_stop"))
    remote = parameters(graph, r["remote"], (*_PLANT, "x_wall", "k_wall", "b_wall"))
    ctrl = parameters(graph, r["controller"], _CONTROLLER)
    if model == "teleop-monolithic":
        return teleop.closed_loop(local, remote, ctrl, times)
    by_comp = {c: role for role, c in r.items()}
    order = [by_comp[c] for c in graph.order if c in by_comp]
    return teleop.closed_loop(local, remote, ctrl, times, delays=graph.algorithm, order=order)
