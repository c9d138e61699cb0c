"""The real sweep point: one `run_graph` in this worker process, turned into a table row.

One FmuCache per worker process (created on first use, closed at exit) means one extraction per
FMU per worker, and instances reused through fmi2Reset: an encrypted FMU whose key parameters
(lambda, rho, rho', seed) did not change keeps its key (cipher_restart), so a worker running a
key group's points generates that key once.
"""

from __future__ import annotations

import atexit
import functools
import math
from pathlib import Path
from typing import Any

import numpy as np

from encdyn import atomic, results, security
from encdyn.fmucache import FmuCache
from encdyn.graph import Graph, VarRef, as_path, read_json
from encdyn.metrics import COUNTERS
from encdyn.modeldesc import variables_of
from encdyn.sweep.task import PointTask
from encdyn.termination import ended_text

_cache: FmuCache | None = None


def worker_cache() -> FmuCache:
    global _cache
    if _cache is None:
        _cache = FmuCache(reuse_instances=True)
        atexit.register(_cache.close)
    return _cache


def prepared_graph(graph_file: str | Path, stop_time: float | None = None, step: object | None = None,
                   stop_periods: tuple[float, float] | None = None,
                   criteria: dict[str, float] | None = None, whole_steps: bool = False) -> dict[str, Any]:
    """The base graph's JSON with the spec's stop time, step and criteria, FMU paths made
    absolute (a graph given as a dict has no file to be relative to); with whole_steps the stop
    time is rounded to a whole number of steps. No FMU is read: point_graph loads the result once."""
    path = Path(graph_file)
    graph = read_json(path)
    for comp in graph.get("components", {}).values():
        if isinstance(comp, dict) and "fmu" in comp:  # loading the graph says what is missing
            comp["fmu"] = str((path.parent / comp["fmu"]).resolve())
            if "at" not in comp:  # a placed component's files are its serve's
                comp["parameters"] = files_from(path.parent, comp.get("parameters", {}))
    if stop_time is not None:
        graph["experiment"]["stop"] = stop_time
    if step is not None:
        graph["experiment"]["step"] = step
    if stop_periods:  # whole forcing periods: the next run of a chain starts in phase
        omega, periods = stop_periods
        h = float(graph["experiment"]["step"])
        graph["experiment"]["stop"] = round(periods * 2 * math.pi / omega / h) * h
    if whole_steps:  # a Ts sweep whose steps do not all divide the stop time
        h = float(graph["experiment"]["step"])
        graph["experiment"]["stop"] = round(float(graph["experiment"]["stop"]) / h) * h
    graph["criteria"] = {**graph.get("criteria", {}), **(criteria or {})}
    ref = graph.get("reference")
    if isinstance(ref, dict) and "graph" in ref:
        ref["graph"] = str((path.parent / ref["graph"]).resolve())
    exp = graph.get("experiment")  # loading the graph says what is missing
    tls = exp.get("tls") if isinstance(exp, dict) else None  # the run's certificate files: absolute
    if isinstance(tls, str):
        graph["experiment"]["tls"] = str((path.parent / tls).resolve())
    elif isinstance(tls, dict):
        graph["experiment"]["tls"] = {k: str((path.parent / v).resolve()) for k, v in tls.items()}
    return graph


def files_from(folder: Path, parameters: dict[str, Any]) -> dict[str, Any]:
    """These parameter values with each *File path (a key or public file) relative to `folder`
    made absolute, as loading a graph from its file does for a component with an FMU file."""
    return {p: as_path(p, v, folder) for p, v in parameters.items()}


@functools.lru_cache(maxsize=64)
def _served(graph: str) -> frozenset[str]:
    """The components of a graph file that a serve runs from its own directory (placed: `at`)."""
    comps = read_json(Path(graph)).get("components", {})
    return frozenset(n for n, c in comps.items() if isinstance(c, dict) and "at" in c)


def spec_files(folder: Path, values: dict[str, Any], graph: str) -> dict[str, Any]:
    """A spec's parameter values ("comp.param") with each *File path made absolute against the
    spec's folder, except a placed component's: those name files of the serve's own directory."""
    served = _served(graph)
    mine = {k: v for k, v in values.items() if k.partition(".")[0] not in served}
    return {**values, **files_from(folder, mine)}


def task_graph(task: PointTask) -> dict[str, Any]:
    """The JSON of the graph a point runs."""
    return prepared_graph(task.graph, task.stop_time, task.step, task.stop_periods, task.criteria,
                          task.whole_steps)


def point_graph(task: PointTask) -> Graph:
    """The graph a point runs, loaded (and validated) once: the spec's edits, the point's
    parameters, algorithm and engine, and every overflow counter of its FMUs recorded."""
    from encdyn.graph import load_graph

    g = load_graph(task_graph(task), task.overrides, task.algorithm, engine=task.engine)
    counters = [VarRef(name, c) for name, comp in g.components.items() for c in COUNTERS
                if c in variables_of(comp.md)]
    g.record = [*g.record, *(r for r in counters if r not in g.record)]
    return g


def key_sizes(parameters: dict[str, Any]) -> tuple[int | None, float | None]:
    """Modulus bits floor(lambda^2/rho') (= lambda + eta, eq. (11)) of the encrypted component,
    and its security estimate (encdyn.security: NIST SP 800-57 anchored, ECM on p). For the SEAL
    backends: the coefficient modulus bits rho' and lambda, the level SEAL's check confirmed."""
    for name, lam in parameters.items():
        comp, _, pname = name.rpartition(".")
        rho_prime = parameters.get(f"{comp}.rhoPrime")
        if pname == "lambda" and rho_prime and str(parameters.get(f"{comp}.cipher", "")).startswith("seal-"):
            return int(rho_prime), float(lam)
        if pname == "lambda" and rho_prime:
            modulus = int(lam) ** 2 // int(rho_prime)
            eta = modulus - int(lam)
            if modulus < 2 or eta < 1:
                return modulus, None
            return modulus, security.estimate(modulus, min(int(lam), eta)).level
    return None, None


def summary_row(s: dict[str, Any]) -> dict[str, Any]:
    """The table's result columns from a summary.json."""
    ov = s.get("overflow_events") or {}
    tau = s.get("cycle_time_us") or {}
    modulus, level = key_sizes(s.get("parameters", {}))
    failure = s.get("failure")
    return {
        "pass": bool(s.get("pass")),
        "failure": failure,
        "reason": "; ".join(filter(None, [_reason(s) if failure else None, ended_text(s)])) or None,
        "error_l2_percent": s.get("error_l2_percent"),
        "overflow_plaintext": ov.get("plaintext"),
        "overflow_noise": ov.get("noise"),
        "overflow_total": ov.get("total"),
        "max_plaintext_bits": s.get("max_plaintext_bits"),
        "max_noise_bits": s.get("max_noise_bits"),
        "unclassified_decryptions": s.get("unclassified_decryptions"),
        "tau_median_us": tau.get("median"),
        "tau_p99_us": tau.get("p99"),
        "tau_max_us": tau.get("max"),
        "modulus_bits": modulus,
        "security_bits": None if level is None else round(level, 1),
    }


def _reason(s: dict[str, Any]) -> str:
    f = s["failure"]
    ov = s.get("overflow_events") or {}
    crit = s.get("criteria") or {}
    if f == "plaintext_overflow":
        return f"{ov.get('plaintext')} plaintext overflow(s) (|m| >= kappa/2, the L side of (1))"
    if f == "noise_overflow":
        return f"{ov.get('noise')} noise overflow(s) (noise beyond p/2, the R side of (1))"
    if f == "error_above_tolerance":
        return f"L2 error {s.get('error_l2_percent')} % > {crit.get('error_percent')} %"
    if f == "cycle_time_above_tolerance":
        tau = (s.get("cycle_time_us") or {}).get("median")
        return f"cycle time {tau} us > {crit.get('cycle_time_us')} us"
    return str(s.get("message") or f)


def metric(cols: dict[str, np.ndarray], var: str, op: str, after: float) -> float:
    t, y = cols["time"], cols[var]
    y = y[t >= t[0] + after * (t[-1] - t[0])]
    if op == "maxabs":
        return float(np.max(np.abs(y)))
    if op == "rms":
        return float(np.sqrt(np.mean(y**2)))
    if op == "amplitude":  # half the peak-to-peak swing of the window
        return float((np.max(y) - np.min(y)) / 2)
    return float(y[-1])  # "final"


def run_point(task: PointTask) -> dict[str, Any]:
    from encdyn.runner import run_graph

    result = run_graph(point_graph(task), overrides=task.overrides, cache=worker_cache())
    row = summary_row(result.summary)
    row["overflow_first"] = (result.summary["overflow_first"] or {}).get("kind")
    if task.metrics or task.end_vars or task.series_path:
        cols = result.table
        for m in task.metrics:
            row[m.name] = metric(cols, m.var, m.op, m.after)
        for var in task.end_vars:
            value = float(cols[var][-1])
            row[f"end:{var}"] = value if math.isfinite(value) else None
        if task.series_path:
            atomic.write_text(Path(task.series_path), results.table_csv(cols))
    return row


def run_model_point(task: PointTask) -> dict[str, Any]:
    """A point without FMUs: the graph's model reference at the point's parameters (e.g. the
    monolithic teleoperation loop at its Ts, the paper's "plaintext Simulink" model) against the
    same reference with the reference's own `parameters` on top (e.g. Ts = 1 ms: the truth). A
    reference `lag` applies to the model, never to the truth."""
    from encdyn.graph import load_graph
    from encdyn.metrics import l2_error_percent, verdict
    from encdyn.references.models import model_reference

    graph = task_graph(task)
    lag = graph["reference"].pop("lag", None)
    g = load_graph(graph, task.overrides, task.algorithm)
    times = np.asarray(g.times())
    truth = model_reference(g, times)
    graph["reference"].pop("parameters", None)
    if lag is not None:
        graph["reference"]["lag"] = lag
    model = model_reference(load_graph(graph, task.overrides, task.algorithm), times)
    mapping = g.reference["map"] if g.reference else {}
    error = l2_error_percent({k: model[v] for k, v in mapping.items()},
                             {k: truth[v] for k, v in mapping.items()})
    ok, failure = verdict(error, {"plaintext": 0, "noise": 0, "total": 0}, None, g.criteria)
    if task.series_path:
        cols = {"time": times, **{k: model[v] for k, v in mapping.items()},
                **{f"{k}:ref": truth[v] for k, v in mapping.items()}}
        atomic.write_text(Path(task.series_path), results.table_csv(cols))
    summary = {"error_l2_percent": error if math.isfinite(error) else None, "criteria": g.criteria,
               "pass": ok, "failure": failure}
    return {"pass": ok, "failure": failure, "reason": _reason(summary) if failure else None,
            "error_l2_percent": summary["error_l2_percent"]}
