"""The compact tables behind docs/reproduction.md (docs/data/), so that the document is rebuilt
from committed data and each of its numbers traces to a row.

Per study, `<study>.csv` holds the rows of its results table with the columns the claims read
(the swept parameters, the graph and scheme, pass, failure kind, error, overflow and plaintext
figures, metrics), plus the numbers the claims take from its saved series (an error over part of
a run, a final position, a largest value); `<study>.json` holds what is not one row's: the sweep's
pass/fail prediction shares (sweep.json) and the numbers that compare two runs' series. No time
series are kept. `export` writes them from results/studies/ (`encdyn reproduce --studies`);
`study_rows` and `extras` read them back (`encdyn reproduce`).
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from encdyn import atomic
from encdyn.metrics import l2_error_percent
from encdyn.paths import REPO_ROOT
from encdyn.reproduction.facts import graph as graph_json
from encdyn.reproduction.facts import spec
from encdyn.results import read_table
from encdyn.sweep import table
from encdyn.sweep.row import Row, number

DATA = REPO_ROOT / "docs" / "data"
# result columns the claims read (parameters, with a "." in their name, and metrics are kept too)
KEPT = ("graph", "algorithm", "function", "direction", "pass", "failure", "error_l2_percent",
        "overflow_total", "overflow_first", "max_plaintext_bits", "tau_median_us")
Series = dict[str, np.ndarray]


def _window_error(t: Series, until: float) -> float:
    """The L2 error of a saved series over t <= until (encdyn.metrics.l2_error_percent)."""
    keep = t["time"] <= until + 1e-9
    names = [k for k in t if k.endswith(":ref")]
    return l2_error_percent({k: t[k.removesuffix(":ref")][keep] for k in names},
                            {k: t[k][keep] for k in names})


def _graph_stop(path: Path) -> float:
    return float(graph_json(path)["experiment"]["stop"])


def fig5_seed_windows() -> list[float]:
    """The run lengths of fig5_seed's graphs: the eq. (2) error is read over each."""
    s = spec("fig5_seed")
    return sorted({_graph_stop(g) for g in s.graph + tuple(v.graph for v in s.points if v.graph)})


def _v_max(t: Series) -> dict[str, float]:
    return {"v_max_abs": float(np.max(np.abs(t["duffing.v"])))}


def _fig5_seed_row(t: Series) -> dict[str, float]:
    return {**{f"error_l2_percent_{w:g}s": _window_error(t, w) for w in fig5_seed_windows()}, **_v_max(t)}


def forced_until() -> float:
    """The end of the operator force of the Fig. 7 graphs (the local plant's f_stop)."""
    return float(graph_json(spec("fig7").graph[0])["components"]["local"]["parameters"]["f_stop"])


def _fig7_row(t: Series) -> dict[str, float]:
    out = {"error_forced_l2_percent": _window_error(t, forced_until())}
    for name in ("local.x", "remote.x"):
        out[f"{name}_end"] = float(t[name][-1])
        out[f"{name}_end_ref"] = float(t[f"{name}:ref"][-1])
    return out


ROW_EXTRAS: dict[str, Callable[[Series], dict[str, float]]] = {"fig5": _v_max, "fig5_seed": _fig5_seed_row,
                                                                "fig7": _fig7_row}


def _l2_percent(a: np.ndarray, b: np.ndarray) -> float:
    return float(100 * np.linalg.norm(a - b) / np.linalg.norm(b))


def _fig7_sign_defect(rows: list[Row], series: Callable[[Row], Series | None]) -> dict[str, Any]:
    """The encrypted Jacobi run at the paper's 4 ms with the seed code's sign(vm) against the one
    with sign(vs): how far the remote arm's position moves, and how far the references move."""
    from encdyn.reproduction.facts import PAPER

    ts = PAPER["fig7_encrypted_s"][0]

    def at(defect: bool) -> Series | None:
        r = next((r for r in rows if "encrypted" in r["graph"] and r["algorithm"] == "jacobi"
                  and (r.get("controller.seedSignDefect") == "true") == defect
                  and abs(number(r["controller.Ts"]) - ts) < 1e-12), None)
        return None if r is None else series(r)

    seed, ours = at(True), at(False)
    if seed is None or ours is None:
        return {}
    diff = np.abs(seed["remote.x"] - ours["remote.x"])
    return {"Ts": ts, "gap_percent": _l2_percent(seed["remote.x"], ours["remote.x"]),
            "ref_gap_percent": _l2_percent(seed["remote.x:ref"], ours["remote.x:ref"]),
            "max_m": float(diff.max()), "at_s": float(seed["time"][int(np.argmax(diff))])}


def lag_steps(lead: np.ndarray, follow: np.ndarray, dt: float, ts: float, most: float = 4.0) -> float:
    """How many controller steps Ts `follow` lags `lead` (sampled every dt): the shift s, to a
    hundredth of a sample and within `most` steps either way, that minimizes the mean squared
    difference of follow(n) and lead(n - s) (linear interpolation) over their common part; NaN
    when the best shift is at the edge of that window (no minimum inside it)."""
    n = np.arange(len(lead), dtype=float)

    def misfit(s: float) -> float:
        shifted = np.interp(n - s, n, lead, left=np.nan, right=np.nan)
        keep = np.isfinite(shifted)
        return float(np.mean((follow[keep] - shifted[keep]) ** 2))

    shifts = np.round(np.arange(-most * ts / dt, most * ts / dt + 1e-9, 0.01), 2)
    i = min(range(len(shifts)), key=lambda k: misfit(shifts[k]))
    return float("nan") if i in (0, len(shifts) - 1) else round(float(shifts[i] * dt / ts), 2)


DELAY_VARIANTS = (("", "teleop_plain", "jacobi"), ("", "teleop_plain", "gauss-seidel"),
                  ("run_model_point", "teleop_lag_cross", "jacobi"),
                  ("run_model_point", "teleop_lag_own", "jacobi"),
                  ("run_model_point", "teleop_lag_both", "jacobi"))
MONOLITHIC = ("run_model_point", "teleop_plain", "jacobi")


def _variant(r: Row) -> tuple[str, str, str]:
    return (r["function"], Path(r["graph"]).stem, r["algorithm"])


def free_motion() -> tuple[float, float]:
    """(start of the operator force, the remote arm's wall position) of the Fig. 7 graphs."""
    c = graph_json(spec("fig7").graph[0])["components"]
    return float(c["local"]["parameters"]["f_start"]), float(c["remote"]["parameters"]["x_wall"])


def _fig7_delays(rows: list[Row], series: Callable[[Row], Series | None]) -> dict[str, Any]:
    """Per loop variant and Ts (plaintext, eqs (8)-(9), passing runs): how many steps of Ts each
    arm's motion lags the monolithic loop's at the same Ts over the free motion (from the start of
    the force to the monolithic remote arm's wall contact), from the position increments
    (lag_steps; None where no shift fits within the window), so a delay of the loop is measured
    in the motion rather than counted in the graph."""
    start, wall = free_motion()
    mono = {r["controller.Ts"]: series(r) for r in rows if _variant(r) == MONOLITHIC}
    out: dict[str, dict[str, list[float]]] = {}
    for r in rows:
        v, m = _variant(r), mono.get(r["controller.Ts"])
        if v not in DELAY_VARIANTS or r.get("controller.seedSignDefect") == "true" or r["pass"] != "true" \
                or m is None or (t := series(r)) is None or not np.any(m["remote.x"] >= wall):
            continue
        hit = float(m["time"][int(np.argmax(m["remote.x"] >= wall))])
        keep = (t["time"] >= start) & (t["time"] <= hit)
        dt, ts = float(t["time"][1] - t["time"][0]), number(r["controller.Ts"])
        lags = [lag_steps(np.diff(m[a][keep]), np.diff(t[a][keep]), dt, ts) for a in ("local.x", "remote.x")]
        out.setdefault("/".join(x for x in v if x), {})[r["controller.Ts"]] = [
            None if np.isnan(x) else x for x in lags]
    return out


STUDY_EXTRAS: dict[str, list[tuple[str, Callable[[list[Row], Callable[[Row], Series | None]], Any]]]] = {
    "fig7": [("sign_defect", _fig7_sign_defect), ("lag_steps", _fig7_delays)]}


def _kept_columns(study: str, header: list[str]) -> list[str]:
    metrics = {m.name for m in spec(study).metrics}
    return [c for c in header if c in KEPT or "." in c or c in metrics]


def _cell(x: float) -> str:
    return repr(float(x))


def export(results: Path, data: Path = DATA) -> list[Path]:
    """Write docs/data/<study>.csv (and .json) for every study that has run in `results`."""
    from encdyn.reproduction.claims import STUDIES

    data.mkdir(parents=True, exist_ok=True)
    written = []
    for study in STUDIES:
        path = results / study / "results.csv"
        if not path.is_file():
            continue
        rows = table.read(path)

        def series(r: Row, study: str = study) -> Series | None:
            f = results / study / "series" / f"{r['id']}.csv"
            return read_table(f) if f.is_file() else None

        header = _kept_columns(study, list(rows[0].cells) if rows else [])
        extra_rows = []
        for r in rows:
            t = series(r) if study in ROW_EXTRAS else None
            extra_rows.append({k: _cell(v) for k, v in ROW_EXTRAS[study](t).items()} if t is not None else {})
        extra_cols = sorted({k for e in extra_rows for k in e})
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header + extra_cols)
        for r, e in zip(rows, extra_rows, strict=True):
            w.writerow([r[c] for c in header] + [e.get(c, "") for c in extra_cols])
        atomic.write_text(data / f"{study}.csv", buf.getvalue())
        written.append(data / f"{study}.csv")
        meta: dict[str, Any] = {}
        sweep = results / study / "sweep.json"
        if sweep.is_file() and (pred := json.loads(sweep.read_text()).get("prediction")):
            meta["prediction"] = {m: {k: p.get(k) for k in ("agreement", "points")} for m, p in pred.items()
                                  if isinstance(p, dict)}
        for name, fn in STUDY_EXTRAS.get(study, []):
            meta[name] = fn(rows, series)
        if meta:
            atomic.write_text(data / f"{study}.json", json.dumps(meta, indent=1, sort_keys=True) + "\n")
            written.append(data / f"{study}.json")
    return written

