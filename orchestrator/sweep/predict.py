"""Predict pass/fail over a sweep's grid from eq. (1), without running the grid.

In the appendix, M bounds the plaintext integers m_1..m_n fed to a polynomial of degree d with
n terms (eqs (12), (13)): every encrypted factor, encoded at scale 1, must stay below M. So for
each encrypted component the predictor takes
  - d and n of its polynomial: from the FMU's modelDescription.xml, the outputs with attributes
    `degree` and `terms` under <VendorAnnotations><Tool name="EncDyn"> (written there from the
    model's model.json);
  - the largest factor |value| among the model's encrypted factors, listed in the same
    annotation (EncryptedOutputs/Factor, sums of products of its variables such as "mm - mms"),
    evaluated on its parameters (from the point, else the graph, else the FMU default) and
    signals (largest |value| over one plaintext run, with the `plain` cipher backend: the same
    encoding, no encryption);
and predicts, with F = max|factor| / Delta (the encoded magnitude) and M from `bound`:
  R <= 0            fail, noise_overflow (no value can be evaluated: the R side)
  F >= M            fail, plaintext_overflow when L is the minimum, noise_overflow when R is
  otherwise         pass.
Signal magnitudes come from the base parameters: the predictor does not foresee a grid axis
that changes the trajectory itself (Ts, omega).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from encdyn.annotation import Output, read_annotation
from encdyn.bound import bound
from encdyn.errors import UserError
from encdyn.sweep.row import NOT_RUN, Row, matches, number
from encdyn.sweep.spec import PlotSpec, SweepSpec


@dataclass(frozen=True)
class Polynomial:
    degree: int
    terms: int
    source: str  # where d and n come from ("modelDescription.xml")
    outputs: tuple[Output, ...] = ()
    factors: tuple[str, ...] = ()  # the encrypted factors, as annotated


def factor_value(expression: str, values: Mapping[str, float]) -> float:
    """An annotated factor ("mm - mms", "cf*mu_m", "x*x*x", "1") at these variable values: the
    annotation is data, read by this small grammar (signed sums of products), never run as code."""
    total = 0.0
    for sign, term in re.findall(r"([+-]?)\s*([^+-]+)", expression):
        product = 1.0
        for atom in term.split("*"):
            atom = atom.strip()
            product *= float(values[atom]) if atom[0].isalpha() or atom[0] == "_" else float(atom)
        total += -product if sign == "-" else product
    return total


def read_polynomial(fmu: Path) -> Polynomial | None:
    """The largest degree (and its term count) that the FMU's EncDyn annotation declares, with
    every annotated output and the encrypted factors; None without an annotation."""
    found = read_annotation(fmu)
    if found is None or not found.outputs:
        return None
    top = max(found.outputs, key=lambda o: (o.degree, o.terms))
    return Polynomial(top.degree, top.terms, "modelDescription.xml", found.outputs, found.factors)


@dataclass(frozen=True)
class Prediction:
    passed: bool
    failure: str | None
    log2_factor: float  # log2 of the largest encoded factor F
    log2_M: float
    minimum: str  # side of (1) that is the minimum
    R_negative: bool


@dataclass
class _Encrypted:
    name: str
    model: str
    poly: Polynomial
    params: dict[str, Any]  # resolved parameter values of the base graph
    signals: dict[str, float]  # largest |value| of each input/output of the component


class Predictor:
    """Built once per graph (one plaintext run); `predict` is then pure arithmetic."""

    def __init__(self, components: list[_Encrypted]) -> None:
        self.components = components

    @property
    def sources(self) -> dict[str, str]:
        return {c.name: f"{c.model}: d={c.poly.degree}, n={c.poly.terms} from {c.poly.source}"
                for c in self.components}

    def predict(self, overrides: Mapping[str, object], method: str = "eq1") -> Prediction | None:
        """Prediction for one point (parameter values "comp.param"; "comp.nu" is accepted).
        method "eq1": eq. (1) as above. method "bounds": the decryption bounds themselves on each
        annotated output y at its scale k: plaintext overflow when |y|/Delta^k >= kappa/2 =
        2^(nu-2); noise overflow when its noise, at most terms * (kappa^2)^d < terms * 2^(2 d nu)
        (each fresh factor carries m + s kappa with s < kappa), reaches p/2 = 2^(lambda-2)."""
        worst: Prediction | None = None
        for c in self.components:
            p = dict(c.params)
            for key, value in overrides.items():
                comp, _, name = key.rpartition(".")
                if comp == c.name:
                    p[name] = value
            rho = int(p.get("rho", 1))
            nu = int(p["nu"]) if "nu" in p else int(p["rhoPrime"]) - rho
            delta = float(p["resolution"])
            values = {**p, **c.signals}
            factor = max(abs(factor_value(f, values)) for f in c.poly.factors) / delta
            if str(p.get("cipher")) == "seal-bfv":
                # BFV's counterpart of (1) for both methods: its noise side has no magnitude
                pred = self._bfv(factor, int(p["lambda"]), rho, int(p["rhoPrime"]), c.poly)
                if worst is None or (worst.passed and not pred.passed):
                    worst = pred
                continue
            b = bound(int(p["lambda"]), nu, c.poly.degree, c.poly.terms)
            if method == "bounds":
                pred = self._bounds(c, int(p["lambda"]), nu, delta, b)
            else:
                pred = self._eq1(factor, b)
            if worst is None or (worst.passed and not pred.passed):
                worst = pred
        return worst


    @staticmethod
    def _bfv(factor: float, lam: int, rho: int, rho_prime: int, poly: Polynomial) -> Prediction:
        """The BFV bound (encdyn.bound_bfv): noise overflow when the budget is spent, plaintext
        overflow when the largest encoded factor reaches L = t^(1/d)/(n+1)."""
        from encdyn.bound_bfv import bfv_bound

        bb = bfv_bound(lam, rho, rho_prime, poly.degree, poly.terms)
        log2_f = math.log2(factor) if factor > 0 else -math.inf
        failure = ("noise_overflow" if bb.budget_left <= 0 else
                   "plaintext_overflow" if log2_f >= bb.log2_L else None)
        return Prediction(failure is None, failure, log2_f, bb.log2_L, bb.minimum, False)

    @staticmethod
    def _eq1(factor: float, b: Any) -> Prediction:
        log2_f = math.log2(factor) if factor > 0 else -math.inf
        if b.R_sign <= 0:
            failure: str | None = "noise_overflow"
        elif log2_f >= b.log2_M:
            failure = "plaintext_overflow" if b.minimum == "L" else "noise_overflow"
        else:
            failure = None
        return Prediction(failure is None, failure, log2_f, b.log2_M, b.minimum, b.R_negative)

    @staticmethod
    def _bounds(c: _Encrypted, lam: int, nu: int, delta: float, b: Any) -> Prediction:
        log2_m = -math.inf
        failure = None
        for o in c.poly.outputs:
            y = c.signals.get(o.name, 0.0)
            log2_y = math.log2(y / delta**o.scale) if y > 0 else -math.inf
            log2_m = max(log2_m, log2_y)
            if 2 * o.degree * nu + math.log2(o.terms) >= lam - 2:
                failure = "noise_overflow"
            elif log2_y >= nu - 2 and failure is None:
                failure = "plaintext_overflow"
        return Prediction(failure is None, failure, log2_m, b.log2_M, b.minimum, b.R_negative)


def _plain_run_magnitudes(graph: dict[str, Any], names: dict[str, list[str]]) -> dict[str, float]:
    """Largest |value| of each connected input and output of the encrypted components, from
    one run with the `plain` backend (fixed-point encoding without encryption). `names`: the
    encrypted components and their Real outputs."""
    from encdyn.fmucache import FmuCache
    from encdyn.runner import run_graph

    record = list(graph["record"])
    sources: dict[str, str] = {}  # "comp.input" -> the recorded source "comp.output"
    for conn in graph.get("connections", []):
        if conn["to"].partition(".")[0] in names:
            sources[conn["to"]] = conn["from"]
    outputs = [f"{n}.{v}" for n, outs in names.items() for v in outs]
    for var in [*sources.values(), *outputs]:
        if var not in record:
            record.append(var)
    graph = {**graph, "record": record}
    overrides = {f"{n}.cipher": "plain" for n in names}
    with FmuCache() as cache:
        result = run_graph(graph, overrides=overrides, cache=cache)
    out = {k: float(np.max(np.abs(v))) for k, v in result.table.items() if k != "time"}
    for dst, src in sources.items():
        out[dst] = out[src]
    return out


def build(graph_path: Path) -> Predictor:
    """A predictor for a graph file: reads each encrypted component's polynomial and runs the
    graph once in plaintext for the signal magnitudes."""
    from encdyn.graph import load_graph
    from encdyn.sweep.point import prepared_graph

    data = prepared_graph(graph_path)
    g = load_graph(data)
    enc = {n: c for n, c in g.components.items() if "lambda" in c.resolved_parameters()}
    outputs = {n: [v.name for v in c.md.modelVariables if v.causality == "output" and v.type == "Real"]
               for n, c in enc.items()}
    mags = _plain_run_magnitudes(data, outputs)
    comps = []
    for name, c in enc.items():
        poly = read_polynomial(c.fmu)
        if poly is None or not poly.factors:
            continue  # no annotated polynomial and factors: left out of the prediction
        signals = {k.partition(".")[2]: v for k, v in mags.items() if k.partition(".")[0] == name}
        comps.append(_Encrypted(name, c.md.modelName, poly, c.resolved_parameters(), signals))
    return Predictor(comps)


def agreement(pairs: list[tuple[bool, bool]]) -> float | None:
    """Share of (predicted, measured) pairs that agree."""
    return sum(p == m for p, m in pairs) / len(pairs) if pairs else None


# prediction methods of Predictor.predict, and how results and figures name them
METHODS = {"eq1": "eq. (1)", "bounds": "decryption bounds"}
BOUND_AXES = ("lambda", "nu", "rhoPrime", "resolution")  # a map over one of these gets a prediction


class PointPredictor(Protocol):
    """What the analysis and the figures need of a predictor (tests give their own)."""

    sources: dict[str, str]

    def predict(self, overrides: Mapping[str, object], method: str = "eq1") -> Prediction | None: ...


def wants_prediction(plot: PlotSpec) -> bool:
    return plot.kind == "map" and {a.rpartition(".")[2] for a in (plot.x, plot.y)} & set(BOUND_AXES) != set()


def predict_row(predictor: PointPredictor, row: Row, method: str) -> Prediction | None:
    """The prediction at a table row's parameters ("comp.param" columns, numbers where numeric)."""
    params = {k: number(v) if k.count(".") == 1 and number(v) == number(v) else v for k, v in row.items()}
    return predictor.predict(params, method=method)


def evaluate(spec: SweepSpec, rows: list[Row], predictor: PointPredictor) -> dict[str, Any]:
    """sweep.json's prediction: per method, the share of the rows drawn in the spec's
    prediction maps where the prediction agrees with the measurement (points that crashed,
    timed out or failed on an error are left out: the prediction is about overflows)."""
    out: dict[str, Any] = {"sources": predictor.sources}
    shown = [r for r in rows if any(matches(r, plot.where) for plot in spec.plots if wants_prediction(plot))]
    for method in METHODS:
        pairs, disagree = [], []
        for r in shown:
            pred = predict_row(predictor, r, method)
            if pred is not None and r.failure not in NOT_RUN:
                pairs.append((pred.passed, r.passed))
                if pred.passed != r.passed:
                    disagree.append(point_name(spec, r))
        out[method] = {"agreement": agreement(pairs), "points": len(pairs),
                       "disagree": list(dict.fromkeys(disagree))}
    return out


def point_name(spec: SweepSpec, row: Row) -> str:
    """A point by its values on the spec's varying axes (its seed left out: a cell)."""
    seed = spec.replicate.param if spec.replicate else None
    return ", ".join(f"{a}={row.get(a, '')}" for a in spec.axes if a not in ("repeat", seed))


NAMED_POINTS = 8  # disagreeing points a line names at most


def _named(points: list[str]) -> str:
    more = f"; ... ({len(points) - NAMED_POINTS} more)" if len(points) > NAMED_POINTS else ""
    return "; ".join(f"({p})" for p in points[:NAMED_POINTS]) + more


@dataclass
class Analysis:
    predictor: PointPredictor | None = None
    prediction: dict[str, Any] | None = None  # what sweep.json records
    lines: list[str] = field(default_factory=list)  # what the command prints


def analyse(spec: SweepSpec, rows: list[Row]) -> Analysis:
    """The prediction of a sweep whose figures include a prediction map, against its rows."""
    if not rows or not any(wants_prediction(plot) for plot in spec.plots):
        return Analysis()
    try:
        predictor = build(spec.graph[-1])
    except UserError as exc:  # a graph the predictor cannot run: the measured map stands alone
        return Analysis(lines=[f"no prediction: {exc}"])
    if not predictor.components:
        return Analysis(lines=["no prediction: no encrypted component with a known polynomial"])
    result = Analysis(predictor, evaluate(spec, rows, predictor))
    result.lines += [f"prediction for {name}: {text}" for name, text in predictor.sources.items()]
    for method, label in METHODS.items():
        got = result.prediction[method]
        if got["agreement"] is not None:
            wrong = f"; it predicts otherwise at {_named(got['disagree'])}" if got["disagree"] else ""
            result.lines.append(f"prediction ({label}) agrees with the measurement on "
                                f"{got['agreement']:.0%} of {got['points']} grid points{wrong}")
    return result
