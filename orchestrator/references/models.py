"""Model references of a graph: which components play which role, and their parameter values
(the graph's values and overrides over the FMUs' defaults, with the reference's own
`parameters` on top), so no second copy of the model parameters exists."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from encdyn.errors import UserError
from encdyn.graph import Graph
from encdyn.references import duffing, teleop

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


_CONTROLLER = ("mm", "ms", "mms", "mu_m", "mu_s", "kp", "kd", "cf", "Ts", "seedSignDefect")
_PLANT = ("m", "b", "mu", "x0", "v0")
_LOCAL = (*_PLANT, "f_amp", "f_start", "f_stop")
_REMOTE = (*_PLANT, "x_wall", "k_wall", "b_wall")


def _teleop(local: tuple, remote: tuple, ctrl: tuple, times: tuple[float, ...], delays: str | None,
            order: tuple[str, ...], lag: str) -> dict[str, np.ndarray]:
    return teleop.closed_loop(dict(local), dict(remote), dict(ctrl), np.asarray(times), delays=delays,
                              order=order, lag=lag)


# A sweep's points share one teleoperation reference (the Fig. 8 and 9 grids vary only the
# cipher): computing it once per worker instead of once per point (seconds each, scipy events).
_teleop_cached = functools.lru_cache(maxsize=8)(_teleop)


def _key(values: dict[str, Any], names: tuple[str, ...]) -> tuple[tuple[str, Any], ...]:
    return tuple((k, values.get(k)) for k in names)


def model_reference(graph: Graph, times: np.ndarray) -> dict[str, np.ndarray]:
    """The reference variables of graph's model reference at `times`."""
    model = graph.reference["model"]
    if model.startswith("duffing"):
        osc = roles(graph, "duffing")["oscillator"]
        need = (*duffing.PARAMETERS, "Ts") if model == "duffing-euler" else duffing.PARAMETERS
        p = parameters(graph, osc, need)
        return duffing.continuous(p, times) if model == "duffing-continuous" else duffing.euler(p, times)
    r = roles(graph, "teleop")
    local = _key(parameters(graph, r["local"], _LOCAL), _LOCAL)
    remote = _key(parameters(graph, r["remote"], _REMOTE), _REMOTE)
    ctrl = _key(parameters(graph, r["controller"], _CONTROLLER[:-1]), _CONTROLLER)
    by_comp = {c: role for role, c in r.items()}
    order = tuple(by_comp[c] for c in graph.order if c in by_comp)
    monolithic = model == "teleop-monolithic"
    got = _teleop_cached(local, remote, ctrl, tuple(float(t) for t in times),
                         None if monolithic else graph.algorithm, order,
                         graph.reference.get("lag", "none") if monolithic else "none")
    return {k: v.copy() for k, v in got.items()}  # the cached arrays stay as computed
