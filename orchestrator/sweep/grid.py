"""Grid expansion: a spec becomes a list of points, each with a stable id.

A point's id hashes what defines it (graph, algorithm, parameters, repeat, chain position), so a
resumed sweep recognises finished points even if the grid was reordered or extended.
Points are ordered by their cipher key parameters, so that a worker running consecutive
points with the same key reuses its FMU instance and key (cipher_restart, FmuCache).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass, field

from encdyn import limits
from encdyn.sweep.spec import SweepSpec, Variant

# Parameters that select a key: points that share them can share one key generation.
KEY_PARAMS = ("cipher", "lambda", "rho", "rhoPrime", "nu", "seed")


@dataclass(frozen=True)
class Point:
    id: str
    graph: str
    algorithm: str | None
    params: dict[str, object]  # the table's parameter columns (may hold the virtual "comp.nu")
    repeat: int = 0
    function: str | None = None  # the point function, when a [[points]] entry names its own
    direction: str | None = None  # continuation chains: "up" or "down"
    after: str | None = None  # id of the point whose end state this one starts from
    carry: dict[str, str] = field(default_factory=dict)  # param <- output at the end of `after`

    def key_group(self) -> tuple[object, ...]:
        return (self.graph, *sorted((k, str(v)) for k, v in self.params.items()
                                    if k.rpartition(".")[2] in KEY_PARAMS))

    def columns(self) -> dict[str, object]:
        out: dict[str, object] = {"graph": self.graph, "algorithm": self.algorithm or "",
                                  "function": (self.function or "").rpartition(":")[2]}
        if self.direction is not None:
            out["direction"] = self.direction
        out.update(self.params)
        out["repeat"] = self.repeat
        return out


def overrides(params: dict[str, object]) -> dict[str, object]:
    """The FMU parameter values of a point: a virtual `comp.nu` becomes `comp.rhoPrime = nu + rho`
    (nu = rho' - rho, eq. (10)), with rho from the point or the FMU default 1."""
    out: dict[str, object] = {}
    for name, value in params.items():
        comp, _, pname = name.rpartition(".")
        if pname == "nu":
            rho = params.get(f"{comp}.rho", 1)
            out[f"{comp}.rhoPrime"] = int(value) + int(rho)  # type: ignore[call-overload]
        else:
            out[name] = value
    return out


def point_id(**what: object) -> str:
    blob = json.dumps(what, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def run_settings(spec: SweepSpec) -> dict[str, object]:
    """What else a point's result depends on: part of its id, so that a resumed sweep whose spec
    changed any of it runs the point again instead of keeping a stale row."""
    return {"stop_time": spec.stop_time, "stop_periods": spec.stop_periods, "step_from": spec.step_from,
            "criteria": spec.criteria, "timeout": spec.timeout, "point_function": spec.point_function,
            "metrics": [repr(m) for m in spec.metrics]}


def graph_digest(path: object) -> str:
    """sha256 of a graph file's bytes (its content, not only its name, defines the point)."""
    try:
        with open(str(path), "rb") as f:
            return hashlib.sha256(f.read()).hexdigest()
    except OSError:
        return ""  # the graph check reports the missing file, naming the spec's key


def count(spec: SweepSpec) -> int:
    """The number of points expand(spec) gives, without building them."""
    varied = spec.varied
    per_chain = len(spec.continuation.directions) * len(spec.continuation.values) if spec.continuation else 1
    combos = math.prod(len(v) for v in varied.values()) * spec.repeats * per_chain
    variants = spec.points or (Variant(),)
    return sum((1 if v.graph else len(spec.graph)) * (1 if v.algorithm else len(spec.algorithm))
               for v in variants) * combos


def expand(spec: SweepSpec) -> list[Point]:
    limits.at_most("GRID_POINTS", count(spec), f"{spec.path}: number of points of the grid")
    varied = spec.varied
    axes = list(varied)
    points: list[Point] = []
    combos = [
        (v, graph, algo, combo, rep)
        for v in spec.points or (Variant(),)
        for graph, algo, combo, rep in itertools.product(
            (v.graph,) if v.graph else spec.graph, (v.algorithm,) if v.algorithm else spec.algorithm,
            itertools.product(*varied.values()), range(spec.repeats))
    ]
    settings = run_settings(spec)
    contents = {str(g): graph_digest(g) for g in {*spec.graph, *(v.graph for v in spec.points if v.graph)}}
    for v, graph, algo, combo, rep in combos:
        params = {**spec.fixed, **v.params, **dict(zip(axes, combo, strict=True))}
        # the graph as the spec names it, relative to the spec: a study directory moved or cloned
        # elsewhere keeps its points (its content is in graph_sha256)
        base = {"graph": os.path.relpath(graph, spec.path.parent), "algorithm": algo, "params": params,
                "repeat": rep, "function": v.function, "graph_sha256": contents[str(graph)], **settings}
        if spec.continuation is None:
            points.append(Point(point_id(**base), str(graph), algo, params, rep, v.function))
            continue
        cont = spec.continuation
        for direction in cont.directions:
            values = cont.values if direction == "up" else tuple(reversed(cont.values))
            prev: str | None = None
            for step, value in enumerate(values):
                p = {**params, cont.param: value}
                pid = point_id(**{**base, "params": p, "direction": direction, "step": step})
                carry = dict(cont.carry) if prev is not None else {}
                points.append(Point(pid, str(graph), algo, p, rep, v.function, direction, prev, carry))
                prev = pid
    order = {g: i for i, g in enumerate(dict.fromkeys(p.key_group() for p in points))}
    # stable sort: chains keep their order, points of one key group become neighbours
    return sorted(points, key=lambda p: order[p.key_group()])
