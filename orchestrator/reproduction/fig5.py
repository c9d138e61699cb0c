"""Fig. 5: the encrypted Duffing run's error at two resolutions, and with the seed code's scales."""

from __future__ import annotations

import math
from pathlib import Path

from encdyn.metrics import l2_error_percent
from encdyn.reproduction.facts import PAPER, SEED, component, encoded, spec
from encdyn.reproduction.facts import graph as graph_json
from encdyn.reproduction.measure import (
    Rows,
    degree,
    duffing_params,
    failure_kind,
    num,
    passed,
    pct,
    row_of_graph,
    study_rows,
)
from encdyn.results import read_table


def _fig5(rows: Rows, resolution: float) -> dict[str, str]:
    return next(r for r in rows if r["graph"].endswith("duffing_encrypted.json")
                and num(r["duffing.resolution"]) == resolution)


def _resolutions(rows: Rows) -> tuple[float, float]:
    """fig5's (working, failing) Delta: its two encrypted runs against the Euler update."""
    enc = sorted({num(r["duffing.resolution"]) for r in rows
                  if r["graph"].endswith("duffing_encrypted.json")})
    return enc[-1], enc[0]


def fig5_error(rows: Rows, results: Path) -> tuple[str, str]:
    res = _resolutions(rows)[0]
    r = _fig5(rows, res)
    cont = next(x for x in rows if "continuous" in x["graph"])
    p = duffing_params("fig5")
    params = {k: p[k] for k in ("alpha", "beta", "delta", "gamma", "Ts")}
    exact = [k for k, v in params.items() if abs(encoded(v, res) * res - v) <= 1e-12 * abs(v)]
    bits = int(num(r["max_plaintext_bits"]))
    return (f"{num(r['error_l2_percent']):.3f} % ({'pass' if passed(r) else 'fail'}) against the same Euler "
            f"update in floats; {num(cont['error_l2_percent']):.2f} % against the continuous equation (2)",
            "EncDyn compares with the same Euler update in floating point, so the error is that of the "
            f"encoding alone: x, v, x^3 and cos(omega t) quantized to {res:g}; of the parameters, "
            f"{', '.join(exact) or 'none'} "
            f"{'are exact multiples' if len(exact) != 1 else 'is an exact multiple'} "
            "of it. "
            f"Against the continuous equation the Euler discretization at Ts = {1000 * p['Ts']:g} ms is "
            f"added, still below the paper's {PAPER['fig5_error_percent']} %. The largest decrypted integer "
            f"of this run has {bits} bits, so a decode through a {SEED['decode_bits']}-bit int would "
            f"not change it. "
            "The seed "
            "profile's rows below measure the seed code's own choices.")


def fig5_failure(rows: Rows, results: Path) -> tuple[str, str]:
    res = _resolutions(rows)[1]
    r = _fig5(rows, res)
    ts = duffing_params("fig5")["Ts"]
    m = encoded(ts, res)
    return (f"fails: {r['failure']} ({num(r['error_l2_percent']):.1f} % error, "
            f"{r['overflow_total'] or 0} overflow events)",
            f"Agrees that Delta = {res:g} fails, and shows why: not an overflow but quantization of the "
            f"parameters. Ts = {ts:g} is not a multiple of {res:g} and is encoded as {m} x {res:g} = "
            f"{m * res:g}, so every encrypted update advances time by {100 * (m * res / ts - 1):.0f} % too "
            "much.")


def _series_error(results: Path, study: str, row: dict[str, str], until: float) -> float:
    """The L2 error of a saved series over t <= until (encdyn.metrics.l2_error_percent)."""
    t = read_table(results / study / "series" / f"{row['id']}.csv")
    keep = t["time"] <= until + 1e-9
    names = [k for k in t if k.endswith(":ref")]
    return l2_error_percent({k: t[k.removesuffix(":ref")][keep] for k in names},
                            {k: t[k][keep] for k in names})


def fig5_seed(rows: Rows, results: Path) -> tuple[str, str]:
    s = spec("fig5_seed")
    stops = sorted({graph_stop(g) for g in s.graph + tuple(v.graph for v in s.points if v.graph)})
    cos, euler = row_of_graph(rows, "duffing_seed_cos"), row_of_graph(rows, "duffing_seed")
    ws = row_of_graph(rows, "duffing_seed_workspace")
    ws_cos = row_of_graph(rows, "duffing_seed_workspace_cos")
    windows = ", ".join(f"{_series_error(results, 'fig5_seed', cos, t):.2f} % over {t:g} s" for t in stops)
    wsp = duffing_params("fig5_seed", 0)
    value = (f"paper's settings: {num(euler['error_l2_percent']):.3f} % against the Euler update with "
             f"the same forcing; against eq. (2) with gamma cos(omega t): {windows}. Seed workspace: "
             f"{pct(num(ws['error_l2_percent']))} ({'pass' if passed(ws) else 'fail: ' + failure_kind(ws)}) "
             f"against its Euler update, {pct(num(ws_cos['error_l2_percent']))} against eq. (2) with cos")
    base = study_rows(results, "fig5")
    ours = None if base is None else num(_fig5(base, _resolutions(base)[0])["error_l2_percent"])
    own = "" if ours is None else f", against {ours:.3f} % for eqs (3)-(5) (Fig. 5b row)"
    why = ("The seed profile (DuffingEncrypted seedProfile) computes the seed code's step: Ts at scale "
           f"{SEED['ts_scale']}, v at scale {SEED['v_scale']}, the forcing gamma sin(omega t + omega "
           f"pi/2) quantized in plaintext and "
           "multiplied into "
           "Enc(1). Its encoding error against its own Euler update is "
           f"{num(euler['error_l2_percent']):.3f} %{own}; what moves "
           "the error towards the paper's number is the reference: the phase-shifted sine against the "
           f"paper's cos(omega t) (omega = {wsp['omega']:g} rad/s, phase omega pi/2 = "
           f"{wsp['omega'] * math.pi / 2:.2f} rad). None of these run lengths gives "
           f"{PAPER['fig5_error_percent']} % exactly, so the paper's reference and run length stay open.")
    wg = next(v.graph for v in s.points if v.graph and v.graph.stem == "duffing_seed_workspace")
    w = component(wg, "duffing")[1]
    nu = int(w["rhoPrime"]) - int(w["rho"])
    why += (f" The workspace's key (lambda = {w['lambda']}, rho' = {w['rhoPrime']}, so nu = {nu}) has "
            f"lambda/nu = {int(w['lambda']) / nu:.2f}, against the noise boundary lambda ~ "
            f"{2 * degree('fig6', 'duffing')} nu of a degree-{degree('fig6', 'duffing')} update: "
            f"{'it fails on the noise side' if not passed(ws) else 'it works'} here.")
    return value, why


def graph_stop(path: Path) -> float:
    return float(graph_json(path)["experiment"]["stop"])
