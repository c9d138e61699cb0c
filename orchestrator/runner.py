"""run_graph: load and validate a graph, run it with the master, compute its reference and
metrics, and return the summary (exactly what summary.json holds) with the time series.

This is the interface the sweeps code against (team notes): run_graph(graph, overrides,
algorithm, cache) -> RunResult with .summary and .table.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from encdyn import metrics, numeric
from encdyn.errors import UserError
from encdyn.fmucache import FmuCache
from encdyn.graph import Graph, VarRef, load_graph
from encdyn.master import Trace, simulate
from encdyn.modeldesc import variables_of
from encdyn.references.models import model_reference

REF_SUFFIX = ":ref"
# Never in a summary: names that look like key material (a seed is not a key: it reproduces a run;
# rhoPrime is a size, not a prime).
_SECRET = re.compile(r"key|secret|private|^kappa$", re.IGNORECASE)


@dataclass
class RunResult:
    summary: dict[str, Any]
    table: dict[str, np.ndarray]  # "time", every recorded "comp.var", and "comp.var:ref" beside compared ones
    graph: Graph
    message: str | None = None  # the FMU error with its log lines, when the run stopped on one


def run_graph(
    graph: Graph | Path | str | dict[str, Any],
    overrides: dict[str, object] | None = None,
    algorithm: str | None = None,
    cache: FmuCache | None = None,
    progress: Callable[[int], None] | None = None,
    engine: str | None = None,
) -> RunResult:
    """Run one graph. UserError for bad input (nothing has run then); an FMU failure is a
    result with failure "fmu_error", not an exception. A run a component ended early (FMI 2.0's
    fmi2Terminated) is judged on what ran: the reference is compared over the same span.
    `engine` overrides the graph's: "local" (the in-process master) or "mosaik"
    (encdyn.distributed). A Graph (encdyn.load_graph) runs as it was loaded, with its overrides,
    algorithm and engine: `overrides` then reach only its reference graph."""
    g = graph if isinstance(graph, Graph) else load_graph(graph, overrides, algorithm, engine=engine)
    own = cache is None
    cache = cache or FmuCache()
    try:
        # The reference first: a problem with it (an unknown role or variable, a reference graph
        # that does not load) is bad input, to be reported before the run, not after it.
        ref = reference_table(g, np.asarray(g.times()), overrides or {}, cache)
        diagnostics = diagnostics_of(g)
        counters = [r for r in diagnostics if r.var in metrics.COUNTERS]
        trace = _engine(g)(g, cache, diagnostics, progress, watch=counters)
        if ref is not None and trace.ended is not None and trace.ended.final_sample:
            # judged where FMPy's table is: up to the sample at the time the component reached,
            # which holds only that component's variables
            ref = reference_table(g, np.asarray(trace.times), overrides or {}, cache)
            ending = f"{trace.ended.component}."
            ref = {k: v if k.startswith(ending) else v[:len(trace.times) - 1] for k, v in ref.items()}
    finally:
        if own:
            cache.close()
    done = len(trace.times)
    if ref is not None:  # cut to the points reached; nothing to compare when the run stopped at once
        ref = {k: v[:done] for k, v in ref.items()} if done > 1 else None
    result = _result(g, trace, ref)
    if g.engine == "mosaik":
        from encdyn.distributed.engine import engine_summary

        result.summary["distributed"] = engine_summary(trace)  # type: ignore[arg-type]
    return result


def _engine(g: Graph) -> Callable[..., Trace]:
    if g.engine == "mosaik":
        from encdyn.distributed.engine import simulate as distributed

        return distributed
    return simulate


def diagnostics_of(g: Graph) -> list[VarRef]:
    out = []
    for name, comp in g.components.items():
        variables = variables_of(comp.md)
        out += [VarRef(name, d) for d in metrics.DIAGNOSTICS if d in variables]
    return out


def reference_table(g: Graph, times: np.ndarray, overrides: dict[str, object],
                    cache: FmuCache) -> dict[str, np.ndarray] | None:
    """{"comp.var": values at `times`} for every compared variable, or None without a reference."""
    ref = g.reference
    if ref is None:
        return None
    if "graph" in ref:
        twin = load_graph(ref["graph"])
        keep = {k: v for k, v in overrides.items() if _has_parameter(twin, k)}
        data = twin.data
        data["experiment"].update(start=g.start, stop=g.stop, step=g.step)
        twin = load_graph(data, keep, ref.get("algorithm", g.algorithm), base_dir=twin.base_dir,
                          name=str(ref["graph"]))
        mapping = ref.get("map") or {str(r): str(r) for r in g.record if r in twin.record}
        recorded = [str(r) for r in twin.record]
        missing = [v for v in mapping.values() if v not in recorded]
        if missing:
            raise UserError(f"{g.name}: $.reference.map: '{missing[0]}' is not recorded by the reference "
                            f"graph {ref['graph']} (it records: {', '.join(recorded)})")
        tr = simulate(twin, cache)
        if tr.error is not None:
            raise UserError(f"{g.name}: $.reference.graph: the reference graph {ref['graph']} failed: "
                            f"{tr.error}")
        cols = {c: np.array([row[i] for row in tr.rows], float) for i, c in enumerate(tr.columns)}
        same = _same_times(tr.times, times, g.step)
        return {k: cols[v][:same] for k, v in mapping.items()}
    try:
        with numeric.computed(f"the {ref['model']} reference"):
            values = model_reference(g, times)
    except UserError as exc:  # e.g. parameters the continuous equation cannot be integrated with
        raise UserError(f"{g.name}: $.reference: {exc}") from None
    out = {}
    for key, var in ref["map"].items():
        if var not in values:
            raise UserError(f"{g.name}: $.reference.map.{key}: '{var}' is not a variable of the "
                            f"{ref['model']} reference (expected one of: {', '.join(values)})")
        out[key] = values[var]
    return out


def _same_times(ref_times: list[float], times: np.ndarray, step: float) -> int:
    """How many of the first communication times the reference shares with the run: both step
    from the start alike, until one of them ended early, perhaps with a sample between points."""
    n = min(len(ref_times), len(times))
    differ = np.flatnonzero(np.abs(np.asarray(ref_times[:n]) - times[:n]) > 1e-9 * step)
    return int(differ[0]) if differ.size else n


def _has_parameter(g: Graph, key: str) -> bool:
    ref = VarRef.parse(key)
    comp = g.components.get(ref.comp)
    return comp is not None and ref.var in comp.resolved_parameters()


def _result(g: Graph, trace: Trace, ref: dict[str, np.ndarray] | None) -> RunResult:
    done = len(trace.times)
    table: dict[str, np.ndarray] = {"time": np.asarray(trace.times, float)}
    # A reference graph a component ended early covers fewer points: compared where it has them.
    span = min([done, *(len(v) for v in (ref or {}).values())])
    for i, col in enumerate(trace.columns):
        table[col] = np.array([row[i] for row in trace.rows], float)
        if ref is not None and col in ref:
            table[col + REF_SUFFIX] = np.pad(np.asarray(ref[col], float), (0, done - len(ref[col])),
                                             constant_values=np.nan)
    if ref is not None and span > 1:
        ref = {k: v[:done] for k, v in ref.items()}
        y = {k: table[k][:len(v)] for k, v in ref.items()}
        error: float | None = metrics.l2_error_percent(y, ref)
        max_abs: dict[str, float] = metrics.max_abs_errors(y, ref)
    else:
        error, max_abs = None, {}
    events, pt_bits, noise_bits = metrics.overflow_summary(trace.final)
    first = metrics.first_overflow(trace.first_positive, trace.times)
    cycle = metrics.time_stats_us(trace.macro_ns)
    # a cycle-time criterion measured for one engine judges runs on that engine only
    timed = g.criteria.get("cycle_time_engine", g.engine) == g.engine
    criteria_us = g.criteria["cycle_time_us"]
    ok, failure = metrics.verdict(error, events, cycle["median"] if timed else None, g.criteria,
                                  trace.error is not None, first["kind"] if first else None,
                                  compared=g.reference is None or span > 1)
    summary = {
        "graph": g.name,
        "algorithm": g.algorithm,
        "order": g.order,
        "reference": _describe_reference(g),
        "parameters": _parameters(g),
        "start": g.start,
        "stop": g.stop,
        "step": g.step,
        "steps_done": len(trace.macro_ns),
        "ended_by": None if trace.ended is None else trace.ended.as_json(),
        "error_l2_percent": _finite(error),
        "max_abs_error": {k: _finite(v) for k, v in max_abs.items()},
        "overflow_events": events,
        "overflow_first": first,
        "max_plaintext_bits": pt_bits,
        "max_noise_bits": noise_bits,
        "unclassified_decryptions": metrics.unclassified_decryptions(trace.final),
        "ciphertext_bytes_per_step": g.ciphertext_bytes_per_step(),
        "binary_bytes_per_step": _binary_per_step(g, trace),
        "diagnostic_ciphertexts": trace.diagnostic_ciphertexts,
        "cycle_time_us": cycle,
        "component_step_us": {n: metrics.time_stats_us(ns) for n, ns in trace.component_ns.items()},
        "criteria": {k: v if isinstance(v, str) else float(v) for k, v in g.criteria.items()},
        "timing": {"engine": g.engine, "judged": timed,  # judged or not: did the median meet it?
                   "pass": None if cycle["median"] is None else cycle["median"] <= criteria_us},
        "pass": ok,
        "failure": failure,
        "message": None if trace.error is None else str(trace.error),
    }
    return RunResult(summary=summary, table=table, graph=g, message=summary["message"])


def _binary_per_step(g: Graph, trace: Trace) -> float | None:
    """The bytes of Binary values the connections moved per macro step, on average (each value
    is as long as its ciphertext); None without Binary connections."""
    if trace.binary_bytes is None or not any(c.binary for c in g.connections):
        return None
    steps = len(trace.macro_ns)
    return trace.binary_bytes / steps if steps else 0.0


def _finite(x: float | None) -> float | None:
    """JSON has no infinity: a non-finite error is reported as null (and fails the run)."""
    return x if x is not None and math.isfinite(x) else None


def _describe_reference(g: Graph) -> str | None:
    ref = g.reference
    if ref is None:
        return None
    return str(ref["graph"]) if "graph" in ref else ref["model"]


def _parameters(g: Graph) -> dict[str, Any]:
    out = {}
    for name, comp in g.components.items():
        for pname, value in comp.resolved_parameters().items():
            if not _SECRET.search(pname):
                out[f"{name}.{pname}"] = value
    return out
