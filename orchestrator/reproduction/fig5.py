"""Fig. 5: the encrypted Duffing run's error at two resolutions, and with the seed code's scales."""

from __future__ import annotations

import math
from pathlib import Path

from encdyn.reproduction.data import fig5_seed_windows
from encdyn.reproduction.facts import PAPER, SEED, component, encoded, spec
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
            f"Agrees that Delta = {res:g} fails, and shows why in EncDyn's own encoding (eqs (3)-(5), Ts "
            f"at scale 1): not an overflow but quantization of the parameters. Ts = {ts:g} is not a "
            f"multiple of {res:g} and is encoded as {m} x {res:g} = {m * res:g}, so every encrypted update "
            f"advances time by {100 * (m * res / ts - 1):.0f} % too much. The seed code encodes Ts "
            "otherwise; its own Fig. 5c is the seed-profile row below.")


def _seed_base(rows: Rows, stem: str) -> dict[str, str]:
    """A fig5_seed run of graph `stem` at the graph's own resolution (not a Fig. 5c point)."""
    return next(r for r in rows if Path(r["graph"]).stem == stem and not r.get("duffing.resolution"))


def fig5_seed(rows: Rows, results: Path) -> tuple[str, str]:
    s = spec("fig5_seed")
    cos, euler = _seed_base(rows, "duffing_seed_cos"), _seed_base(rows, "duffing_seed")
    ws = row_of_graph(rows, "duffing_seed_workspace")
    ws_cos = row_of_graph(rows, "duffing_seed_workspace_cos")
    windows = ", ".join(f"{num(cos[f'error_l2_percent_{w:g}s']):.2f} % over {w:g} s"
                        for w in fig5_seed_windows())
    wsp = duffing_params("fig5_seed", 0)
    value = (f"paper's settings: {num(euler['error_l2_percent']):.3f} % against the Euler update with "
             f"the same forcing; against eq. (2) with gamma cos(omega t): {windows}. Seed workspace: "
             f"{pct(num(ws['error_l2_percent']))} ({'pass' if passed(ws) else 'fail: ' + failure_kind(ws)}) "
             f"against its Euler update, {pct(num(ws_cos['error_l2_percent']))} against eq. (2) with cos")
    base = study_rows(results, "fig5")
    ours = None if base is None else num(_fig5(base, _resolutions(base)[0])["error_l2_percent"])
    own = "" if ours is None else f", against {ours:.3f} % for eqs (3)-(5) (Fig. 5b row)"
    why = ("The seed profile (DuffingEncrypted seedProfile) computes the seed code's step: Ts at scale "
           f"{SEED['ts_scale']} in the velocity update and {SEED['ts_x_scale']} in the position update, v "
           f"at scale {SEED['v_scale']}, x at scale {SEED['x_scale']}, the forcing gamma sin(omega t + "
           "omega pi/2) quantized in plaintext and multiplied into Enc(1). Its encoding error against its "
           f"own Euler update is {num(euler['error_l2_percent']):.3f} %{own}; what moves "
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


DECODES = {0: "decoded exactly", 1: "through a saturating 32-bit int (the seed's decode)",
           2: "through a wrapping 32-bit int"}


def _verdict(r: dict[str, str]) -> str:
    how = "works" if passed(r) else f"fails: {failure_kind(r)}"
    return f"{how} ({num(r['error_l2_percent']):.3g} % error, {r['overflow_total'] or 0} overflow events)"


def fig5_seed_failure(rows: Rows, results: Path) -> tuple[str, str]:
    """Fig. 5c with the seed profile: the Delta = 0.004 points of fig5_seed, decoded three ways."""
    points = {int(num(r["duffing.decode32"])): r for r in rows if r.get("duffing.resolution")}
    res = num(next(iter(points.values()))["duffing.resolution"])
    value = "; ".join(f"{DECODES[k]}: {_verdict(r)}" for k, r in sorted(points.items()))
    ts = duffing_params("fig5_seed", 0)["Ts"]
    m1, m2 = encoded(ts, res, SEED["ts_x_scale"]), encoded(ts, res, SEED["ts_scale"])
    bound = (2 ** (SEED["decode_bits"] - 1) - 1) * res ** SEED["v_scale"]
    vmax = num(points[0]["v_max_abs"])
    base = _seed_base(rows, "duffing_seed")
    res0 = duffing_params("fig5_seed", 0)["resolution"]
    bound0 = (2 ** (SEED["decode_bits"] - 1) - 1) * res0 ** SEED["v_scale"]
    fig5 = study_rows(results, "fig5")
    ours = "" if fig5 is None else (f", {num(_fig5(fig5, _resolutions(fig5)[0])['v_max_abs']):.3f} in "
                                     "EncDyn's own run (Fig. 5b row)")
    same = len({r["error_l2_percent"] for r in points.values()}) == 1
    why = (f"The seed code's velocity update takes Ts at scale {SEED['ts_scale']}: {ts:g} = {m2} x "
           f"{res:g}^{SEED['ts_scale']} exactly; its position update takes Ts at scale "
           f"{SEED['ts_x_scale']}: {ts:g} / {res:g} = {ts / res:g} is rounded to {m1}, so x advances by "
           f"{m1 * res ** SEED['ts_x_scale']:g} v per step, {100 * (m1 * res / ts - 1):.0f} % too much, "
           "while v advances by the right Ts a. That reproduces the paper's failure at this Delta without "
           "any overflow. The 32-bit decode does not: the largest |v| of the run is "
           f"{vmax:.3f}, below the 32-bit bound (2^{SEED['decode_bits'] - 1} - 1) Delta^{SEED['v_scale']} "
           f"= {bound:.4f}, so "
           + ("no decoded integer is clipped or wrapped and the three decodes give the same run. "
              if same else "the decodes differ. ")
           + f"At Delta = {res0:g} the bound is {bound0:.3f} against |v| up to "
           f"{num(base['v_max_abs']):.3f}{ours}: neither run comes near it, nor is either bound the "
           "paper's 'maximum velocity threshold of 0.45'. The seed's decode is Boost's static_cast<int> "
           "of a cpp_int, which saturates (decode32 = 1); wrap-around (decode32 = 2) is shown beside it.")
    return value, why


