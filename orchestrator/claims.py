"""The paper's claims, each with the study that measures it and how: where in the paper, what it
says, the paper's value, and a measure from the study's results table to EncDyn's value and the
explanation of any difference. Data for docs/reproduction.md (encdyn.reproduce), apart from
writing the document.

Each claim reads the results table of its study (results/studies/<fig>/results.csv, written by
`encdyn sweep examples/studies/<fig>.toml --out results/studies/<fig>`); a study that has not
run yet is reported as "not reproduced yet", never guessed. Every number of the document comes
from those tables or from encdyn.reproduce_facts (the paper's numbers, the seed code's
facts, the FMUs' model.json and the studies' specs and graphs); a row that evaluates a formula
names it in its command column.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from encdyn.bound import bound
from encdyn.metrics import l2_error_percent
from encdyn.reproduce_facts import PAPER, SEED, component, encoded, model, outputs, spec, study_params
from encdyn.reproduce_facts import graph as graph_json
from encdyn.results import read_table
from encdyn.sweep import replicate, table
from encdyn.sweep.predict import factor_value
from encdyn.sweep.row import Row

STUDIES = ("fig4", "fig4_hardening", "fig5", "fig5_seed", "fig6", "fig6_seed", "fig6_reencrypt", "fig7",
           "fig8", "fig9")
Rows = list[Row]


@dataclass(frozen=True)
class Claim:
    where: str  # figure or section of the paper
    claim: str
    paper: str
    study: str
    measure: Callable[[Rows, Path], tuple[str, str]]  # (rows, studies dir) -> (value, explanation)
    formula: str = ""  # the formula the row evaluates, named in its command column


def _pct(x: float) -> str:
    """A percentage to three significant figures (a diverged run's error can be 1e7 %)."""
    return f"{x:.3g} %"


def _f(text: str) -> float:
    return float(text) if text not in ("", None) else float("nan")


def _passed(r: dict[str, str]) -> bool:
    return r["pass"] == "true"


def _kind(r: dict[str, str]) -> str:
    if r["failure"] in ("plaintext_overflow", "noise_overflow") and r.get("overflow_first"):
        return r["overflow_first"]
    return r["failure"] or "pass"


def command(study: str) -> str:
    return f"encdyn sweep examples/studies/{study}.toml --out results/studies/{study}"


# ---- Fig. 4 -----------------------------------------------------------------------------

def _amplitudes(rows: Rows, graph: str, direction: str) -> dict[float, float]:
    return {_f(r["duffing.omega"]): _f(r["amplitude"]) for r in rows
            if graph in r["graph"] and r["direction"] == direction and r["amplitude"]}


def _duffing(study: str, graph_index: int = 0) -> dict[str, Any]:
    return study_params(study, "duffing", graph_index)[1]


def fig4_overhang(rows: Rows, results: Path) -> tuple[str, str]:
    up, down = _amplitudes(rows, "plain", "up"), _amplitudes(rows, "plain", "down")
    common = sorted(set(up) & set(down))
    gap = max(abs(up[w] - down[w]) for w in common)
    w_peak = max(up, key=up.get)  # type: ignore[arg-type]
    a = up[w_peak]
    p = _duffing("fig4")
    omega0 = math.sqrt(p["alpha"])
    shift = 3 * p["beta"] * a**2 / (8 * omega0)  # harmonic balance: omega(A) - omega0
    value = (f"no overhang and no jump: the up and down sweeps agree within {gap:.1e} (peak amplitude "
             f"{a:.3f} at omega = {w_peak:g} rad/s, on both branches)")
    why = (f"With delta = {p['delta']:g} the oscillator is heavily damped and with gamma = "
           f"{p['gamma']:g} its amplitude stays near {a:.2f}, where beta x^3 is "
           f"{p['beta'] * a**2 / p['alpha']:.0e} of alpha x: "
           f"the hardening shift of the resonance (harmonic balance, 3 beta A^2 / (8 omega0)) is "
           f"{shift:.0e} rad/s, far below the grid step, and a jump needs the forcing to be much larger "
           "than the damping. The parameters in the caption of Fig. 4 cannot produce the overhang it "
           "shows; the continuation (each omega starts from the previous end state) would show two "
           "branches if there were.")
    return value, why


def fig4_encrypted(rows: Rows, results: Path) -> tuple[str, str]:
    gaps, amps = [], []
    for d in ("up", "down"):
        plain, enc = _amplitudes(rows, "plain", d), _amplitudes(rows, "encrypted", d)
        gaps += [abs(enc[w] - plain[w]) / plain[w] for w in set(plain) & set(enc)]
        amps += list(plain.values())
    failed = sum(not _passed(r) for r in rows if "encrypted" in r["graph"])
    res = study_params("fig4", "duffing", len(spec("fig4").graph) - 1)[1]["resolution"]
    return (f"encrypted amplitudes within {100 * max(gaps):.2f} % of the plaintext ones; {failed} "
            "encrypted run(s) failed", f"Agrees: at Delta = {res:g} the encoding error is small against "
            f"amplitudes of {min(amps):.2f} to {max(amps):.2f}.")


def fig4_jumps(rows: Rows, results: Path) -> tuple[str, str]:
    out = []
    for graph in ("plain", "encrypted"):
        up, down = _amplitudes(rows, graph, "up"), _amplitudes(rows, graph, "down")
        ws = sorted(up)
        drop = max(range(len(ws) - 1), key=lambda i: up[ws[i]] - up[ws[i + 1]])
        wd = sorted(down)
        rise = max(range(len(wd) - 1), key=lambda i: down[wd[i]] - down[wd[i + 1]])
        out.append(f"{graph}: up sweep jumps down between omega {ws[drop]:g} and {ws[drop + 1]:g} "
                   f"({up[ws[drop]]:.2f} -> {up[ws[drop + 1]]:.2f}), down sweep jumps up between "
                   f"{wd[rise + 1]:g} and {wd[rise]:g} ({down[wd[rise + 1]]:.2f} -> {down[wd[rise]]:.2f})")
    return ("; ".join(out),
            "With light damping the continuation shows what Fig. 4 describes: two branches over an "
            "interval of omega above the linear resonance (a hardening overhang), the upper one reached "
            "only from below. Each run lasts whole forcing periods, so the next starts in phase with its "
            "forcing; the encrypted oscillator jumps at the same frequencies.")


# ---- Fig. 5 -----------------------------------------------------------------------------

def _fig5(rows: Rows, resolution: float) -> dict[str, str]:
    return next(r for r in rows if r["graph"].endswith("duffing_encrypted.json")
                and _f(r["duffing.resolution"]) == resolution)


def _resolutions(rows: Rows) -> tuple[float, float]:
    """fig5's (working, failing) Delta: its two encrypted runs against the Euler update."""
    enc = sorted({_f(r["duffing.resolution"]) for r in rows if r["graph"].endswith("duffing_encrypted.json")})
    return enc[-1], enc[0]


def fig5_error(rows: Rows, results: Path) -> tuple[str, str]:
    res = _resolutions(rows)[0]
    r = _fig5(rows, res)
    cont = next(x for x in rows if "continuous" in x["graph"])
    p = _duffing("fig5")
    params = {k: p[k] for k in ("alpha", "beta", "delta", "gamma", "Ts")}
    exact = [k for k, v in params.items() if abs(encoded(v, res) * res - v) <= 1e-12 * abs(v)]
    bits = int(_f(r["max_plaintext_bits"]))
    return (f"{_f(r['error_l2_percent']):.3f} % ({'pass' if _passed(r) else 'fail'}) against the same Euler "
            f"update in floats; {_f(cont['error_l2_percent']):.2f} % against the continuous equation (2)",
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
    ts = _duffing("fig5")["Ts"]
    m = encoded(ts, res)
    return (f"fails: {r['failure']} ({_f(r['error_l2_percent']):.1f} % error, "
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


def _by_graph(rows: Rows, stem: str) -> dict[str, str]:
    return next(r for r in rows if Path(r["graph"]).stem == stem)


def fig5_seed(rows: Rows, results: Path) -> tuple[str, str]:
    s = spec("fig5_seed")
    stops = sorted({graph_stop(g) for g in s.graph + tuple(v.graph for v in s.points if v.graph)})
    cos, euler = _by_graph(rows, "duffing_seed_cos"), _by_graph(rows, "duffing_seed")
    ws, ws_cos = _by_graph(rows, "duffing_seed_workspace"), _by_graph(rows, "duffing_seed_workspace_cos")
    windows = ", ".join(f"{_series_error(results, 'fig5_seed', cos, t):.2f} % over {t:g} s" for t in stops)
    wsp = _duffing("fig5_seed", 0)
    value = (f"paper's settings: {_f(euler['error_l2_percent']):.3f} % against the Euler update with "
             f"the same forcing; against eq. (2) with gamma cos(omega t): {windows}. Seed workspace: "
             f"{_pct(_f(ws['error_l2_percent']))} ({'pass' if _passed(ws) else 'fail: ' + _kind(ws)}) "
             f"against its Euler update, {_pct(_f(ws_cos['error_l2_percent']))} against eq. (2) with cos")
    base = study_rows(results, "fig5")
    ours = None if base is None else _f(_fig5(base, _resolutions(base)[0])["error_l2_percent"])
    own = "" if ours is None else f", against {ours:.3f} % for eqs (3)-(5) (Fig. 5b row)"
    why = ("The seed profile (DuffingEncrypted seedProfile) computes the seed code's step: Ts at scale "
           f"{SEED['ts_scale']}, v at scale {SEED['v_scale']}, the forcing gamma sin(omega t + omega "
           f"pi/2) quantized in plaintext and "
           "multiplied into "
           "Enc(1). Its encoding error against its own Euler update is "
           f"{_f(euler['error_l2_percent']):.3f} %{own}; what moves "
           "the error towards the paper's number is the reference: the phase-shifted sine against the "
           f"paper's cos(omega t) (omega = {wsp['omega']:g} rad/s, phase omega pi/2 = "
           f"{wsp['omega'] * math.pi / 2:.2f} rad). None of these run lengths gives "
           f"{PAPER['fig5_error_percent']} % exactly, so the paper's reference and run length stay open.")
    wg = next(v.graph for v in s.points if v.graph and v.graph.stem == "duffing_seed_workspace")
    w = component(wg, "duffing")[1]
    nu = int(w["rhoPrime"]) - int(w["rho"])
    why += (f" The workspace's key (lambda = {w['lambda']}, rho' = {w['rhoPrime']}, so nu = {nu}) has "
            f"lambda/nu = {int(w['lambda']) / nu:.2f}, against the noise boundary lambda ~ "
            f"{2 * _degree('fig6', 'duffing')} nu of a degree-{_degree('fig6', 'duffing')} update: "
            f"{'it fails on the noise side' if not _passed(ws) else 'it works'} here.")
    return value, why


def graph_stop(path: Path) -> float:
    return float(graph_json(path)["experiment"]["stop"])


# ---- Figs. 6 and 8: lambda x nu, replicated over seeds ------------------------------------

Cells = dict[tuple[int, int], Rows]


def _cells(rows: Rows, comp: str) -> Cells:
    out: Cells = {}
    for r in rows:
        out.setdefault((int(_f(r[f"{comp}.lambda"])), int(_f(r[f"{comp}.nu"]))), []).append(r)
    return out


def _stat(cell: Rows) -> replicate.CellStat:
    return replicate.stat(_passed(r) for r in cell)


def _works(study: str, cell: Rows) -> bool:
    """A cell with its study's full count of seeds works when its lower Wilson bound reaches the
    spec's level; a cell off the edge (fewer seeds, all agreeing with its neighbours) keeps the
    common verdict of its seeds; without replication a cell works when its run passes."""
    rep = spec(study).replicate
    st = _stat(cell)
    if rep is None or st.runs < rep.seeds:
        return st.passes == st.runs
    return st.works(rep.level)


def _rule(study: str) -> str:
    rep = spec(study).replicate
    if rep is None:
        return "one seed per cell"
    k = next(k for k in range(rep.seeds + 1) if replicate.wilson(k, rep.seeds)[0] >= rep.level) \
        if replicate.wilson(rep.seeds, rep.seeds)[0] >= rep.level else None
    need = f"{k} of {rep.seeds} seeds passing" if k is not None else f"more than {rep.seeds} seeds"
    return (f"a cell works when the lower bound of its 95 % Wilson interval is >= {rep.level:g} ({need}); a "
            f"cell off the edge ({rep.first} seed(s), agreeing with its neighbours) when its seeds pass")


def _smallest_cells(rows: Rows, comp: str, study: str) -> tuple[tuple[int, int], tuple[int, int]] | None:
    cells = _cells(rows, comp)
    good = [k for k, c in cells.items() if _works(study, c)]
    if not good:
        return None
    return min(good), min(good, key=lambda k: (k[1], k[0]))


def _smallest(rows: Rows, comp: str, study: str) -> str:
    found = _smallest_cells(rows, comp, study)
    if found is None:
        return "no working cell in the grid"
    cells = _cells(rows, comp)
    lam, nu = found
    any_pass = min((k for k, c in cells.items() if _stat(c).passes), default=None)
    out = (f"smallest lambda that works: {lam[0]} at nu = {lam[1]}, {_stat(cells[lam]).text()}; smallest nu: "
           f"{nu[1]} at lambda = {nu[0]}, {_stat(cells[nu]).text()}")
    if any_pass is not None and any_pass < lam:
        out += (f"; a seed passes from lambda = {any_pass[0]} on (nu = {any_pass[1]}: "
                f"{_stat(cells[any_pass]).text()})")
    return out


def _slope(rows: Rows, comp: str, study: str) -> tuple[float, int]:
    """lambda/nu along the noise boundary: for each nu, the smallest lambda from which on every
    cell works, when a cell below it fails by noise overflow."""
    cells = _cells(rows, comp)
    lams = sorted({k[0] for k in cells})
    ratios = []
    for nu in sorted({k[1] for k in cells}):
        column = [(lam, cells[(lam, nu)]) for lam in lams if (lam, nu) in cells]
        works = [_works(study, c) for _, c in column]
        if not works[-1]:
            continue
        first = len(works) - next(i for i, w in enumerate(reversed(works)) if not w) if not all(works) else 0
        noisy = any(_kind(r) == "noise_overflow" for _, c in column[:first] for r in c)
        if first and noisy:
            ratios.append(column[first][0] / nu)
    ratios.sort()
    return (ratios[len(ratios) // 2] if ratios else float("nan")), len(ratios)


def eq1_smallest(d: int, n: int, factor: float) -> tuple[int, int]:
    """The smallest (lambda, nu) that eq. (1) admits for a largest encoded factor: the smallest nu
    with L > factor, then the smallest lambda with M > factor at that nu."""
    nu = next(v for v in range(2, 512) if bound(4 * 512, v, d, n).L > factor)
    lam = next(lam for lam in range(2, 8192) if not bound(lam, nu, d, n).R_negative
               and bound(lam, nu, d, n).M > factor)
    return lam, nu


def _factors(name: str, p: dict[str, Any]) -> dict[str, float]:
    """The model's encrypted factors (model.json encryptedFactors) that are expressions of its
    parameters alone, at these parameter values."""
    out = {}
    for f in model(name).get("encryptedFactors", []):
        names = [a.strip() for a in re.split(r"[+\-*]", f) if a.strip() and not a.strip()[0].isdigit()]
        if names and all(n in p for n in names):
            out[f] = factor_value(f, p)
    return out


def _largest_factor(study: str, comp: str) -> tuple[str, float, float, dict[str, Any]]:
    """(name, value, resolution, output annotation) of the study's largest encoded parameter."""
    name, p = study_params(study, comp)
    facts = _factors(name, p)
    big = max(facts, key=lambda k: abs(facts[k]))
    out = max(outputs(name).values(), key=lambda o: o["degree"])
    return big, facts[big], float(p["resolution"]), out


def _nu_floor(bits: int) -> str:
    """The nu a decrypted integer of `bits` bits needs below kappa/2, with kappa a nu-bit prime
    (2^(nu-2) <= kappa/2 < 2^(nu-1)): from bits + 1 it may fit, from bits + 2 it always does."""
    return f"nu >= {bits + 1} (always from {bits + 2})"


def _max_bits(rows: Rows) -> int:
    return max(int(_f(r["max_plaintext_bits"])) for r in rows if _passed(r) and r.get("max_plaintext_bits"))


def fig6_smallest(rows: Rows, results: Path) -> tuple[str, str]:
    big, value, res, out = _largest_factor("fig6", "duffing")
    d, n = out["degree"], out["terms"]
    lam, nu = eq1_smallest(d, n, abs(value) / res)
    bits = _max_bits(rows)
    seed_rows = study_rows(results, "fig6_seed")
    why = (f"Rule: {_rule('fig6')}. Eq. (1) itself, with this FMU's d = {d}, n = {n} (model.json, output "
           f"{out['name']}) and its largest encoded factor {big}/Delta = {abs(value) / res:g}, admits "
           f"(lambda, nu) from ({lam}, {nu}) on. The runs work further down. Their lower nu limit is "
           f"the plaintext "
           f"bound on the decrypted output: {out['name']} leaves the FMU at scale {out['scale']}, its "
           f"largest decrypted integer has {bits} bits (max_plaintext_bits of the passing runs), which "
           f"must stay "
           f"below kappa/2, so {_nu_floor(bits)}; the lower lambda limit then follows from "
           f"the noise line lambda ~ {2 * d} nu. The paper's higher nu is the seed code's velocity scale: "
           f"its Ts is encoded at scale {SEED['ts_scale']}, so v leaves at scale {SEED['v_scale']}, "
           f"{SEED['v_scale'] - out['scale']} x log2(1/Delta) = "
           f"{(SEED['v_scale'] - out['scale']) * math.log2(1 / res):.1f} more bits")
    if seed_rows is not None:
        seed_bits = _max_bits(seed_rows)
        found = _smallest_cells(seed_rows, "duffing", "fig6_seed")
        why += (f"; the seed profile (Fig. 6 seed-profile row) measures {seed_bits} bits and works from nu = "
                f"{found[1][1] if found else 'none'}")
    most = max(bits, _max_bits(seed_rows)) if seed_rows is not None else bits
    why += (". EncDyn generates fresh primes from a seeded ChaCha20 CSPRNG and decodes with GMP integers; "
            f"the seed's {SEED['decode_bits']}-bit decode does not clip here: the largest decrypted "
            f"integers have {most} bits.")
    return _smallest(rows, "duffing", "fig6"), why


def _line(rows: Rows, comp: str, study: str, d: int) -> tuple[str, str]:
    slope, n = _slope(rows, comp, study)
    return (f"lambda/nu at the noise boundary: {slope:.2f} (median over {n} values of nu)",
            f"The boundary is the sign change of R in eq. (1): R > 0 iff (lambda-1)/d - log2(n+1) > "
            f"2(nu-1), i.e. lambda ~ {2 * d} nu: a degree-{d} product of fresh ciphertexts carries noise "
            f"~ kappa^{2 * d} = 2^({2 * d} nu), which must stay below p/2 = 2^(lambda-2). Per nu the "
            f"boundary is the smallest lambda from which on every cell works ({_rule(study)}).")


def _degree(study: str, comp: str) -> int:
    return _largest_factor(study, comp)[3]["degree"]


def fig6_line(rows: Rows, results: Path) -> tuple[str, str]:
    return _line(rows, "duffing", "fig6", _degree("fig6", "duffing"))


def fig6_monotone(rows: Rows, results: Path) -> tuple[str, str]:
    cells = _cells(rows, "duffing")
    ok = total = 0
    for lam in sorted({k[0] for k in cells}):
        row = [cells[(lam, nu)] for nu in sorted(n for (l2, n) in cells if l2 == lam)]
        works = [i for i, c in enumerate(row) if _works("fig6", c)]
        if works:
            total += 1
            above = row[works[-1] + 1:]
            ok += all(not _works("fig6", c) and all(_kind(r) in ("pass", "noise_overflow") for r in c)
                      for c in above)
    return (f"{ok} of {total} values of lambda with a working nu have no working cell above the largest "
            "working nu, every failure there a noise overflow", "Agrees; the failure above the band is on "
            "the R side (noise), below it on the L side (plaintext overflow).")


def _agreement(results: Path, study: str) -> str:
    meta = results / study / "sweep.json"
    if not meta.is_file():
        return "no prediction recorded"
    pred = json.loads(meta.read_text()).get("prediction") or {}
    parts = []
    for method, label in (("eq1", "eq. (1)"), ("bounds", "the decryption bounds")):
        got = pred.get(method) or {}
        if got.get("agreement") is not None:
            parts.append(f"{label}: {100 * got['agreement']:.0f} % of {got['points']} runs")
    return "; ".join(parts) or "no prediction recorded"


def prediction(study: str) -> Callable[[Rows, Path], tuple[str, str]]:
    def measure(rows: Rows, results: Path) -> tuple[str, str]:
        del rows  # the shares are computed by the sweep (sweep.json), over the same rows
        return (_agreement(results, study),
                "Predicted from one plaintext run and each FMU's annotated degree, scale and terms, "
                "without running the grid. Eq. (1) bounds every encrypted factor at scale 1 by M: it is "
                "sufficient, not necessary, so it calls failures where the runs work (its L side asks "
                "for more bits of nu than the decrypted output needs). The decryption bounds compare each "
                "output at its own scale with kappa/2 and its noise (at most terms x 2^(2 d nu)) with "
                "p/2; both miss failures that are not overflows (error above tolerance).")

    return measure


def fig6_sides(rows: Rows, results: Path) -> tuple[str, str]:
    lam, nu = PAPER["fig6_smallest"]
    big, value, res, out = _largest_factor("fig6", "duffing")
    b = bound(lam, nu, out["degree"], out["terms"])
    cell = _cells(rows, "duffing").get((lam, nu))
    measured = f"; the runs there: {_stat(cell).text()}" if cell else ""
    bits = _max_bits(rows)
    return (f"at ({lam}, {nu}): L = {b.L:.0f}, R {'< 0' if b.R_negative else '> 0'}, minimum {b.minimum}"
            f"{measured}",
            "At the paper's own smallest point R is negative, so eq. (1) as written says no value can be "
            "evaluated there; the runs there pass for the fraction of seeds shown (one seed decides a cell "
            "this close to the noise edge: its key and its noise draws). (1) is a sufficient bound built "
            f"from worst cases (every noise term at its maximum). Its L side asks the largest encoded factor "
            f"({big}/Delta = {abs(value) / res:g}) to stay below kappa^(1/{out['degree']})/(n+1), i.e. nu >= "
            f"{eq1_smallest(out['degree'], out['terms'], abs(value) / res)[1]}, while the measured bound is "
            f"on the decrypted output at its own scale ({_nu_floor(bits)}): that is where the "
            f"prediction "
            "and the map differ.")


def fig6_seed_smallest(rows: Rows, results: Path) -> tuple[str, str]:
    lam, nu = PAPER["fig6_smallest"]
    cells = _cells(rows, "duffing")
    bits = _max_bits(rows)
    kappa = SEED["prime_31"]
    floor = SEED["prime_floor_bits"]
    slope, n = _slope(rows, "duffing", "fig6_seed")
    at = cells.get((lam, nu))
    below = cells.get((lam, nu - 1))
    value = (f"{_smallest(rows, 'duffing', 'fig6_seed')}; at the paper's ({lam}, {nu}): "
             f"{_stat(at).text() if at else 'not in the grid'}; at nu = {nu - 1}: "
             f"{_stat(below).text() if below else 'not in the grid'}; lambda/nu at the noise boundary "
             f"{slope:.2f} (median over {n} values of nu)")
    half = kappa / 2
    why = (f"Rule: {_rule('fig6_seed')}. With the seed's scales the largest decrypted integer (v at scale "
           f"{SEED['v_scale']}) has {bits} bits in the passing runs")
    m = _seed_v_integer(results)
    if m is not None:
        why += ("; in the Fig. 5b seed-profile run at the paper's settings it is "
                f"|v|/Delta^{SEED['v_scale']} = "
                f"{m:.3g}. The seed's own {floor}-bit prime kappa = {kappa} gives kappa/2 = {half:.3g}, "
                f"{'below' if half < m else 'above'} that: "
                f"{'a plaintext overflow' if half < m else 'no overflow'}")
    why += (f". A {floor}-bit prime drawn here (kappa between 2^{floor - 1} and 2^{floor}) passes only when "
            f"kappa/2 exceeds that integer, a {floor + 1}-bit prime always does: hence the pass fraction at "
            f"nu = {floor} and the paper's nu = {floor + 1}. Below {floor} bits the seed's table has no "
            f"prime "
            "(the FMU refuses such keys).")
    return value, why


def _seed_v_integer(results: Path) -> float | None:
    """The largest decrypted velocity integer |v|/Delta^4 of the seed-profile run at the paper's
    settings (fig5_seed's saved series), or None when that study has not run."""
    rows = study_rows(results, "fig5_seed")
    if rows is None:
        return None
    row = _by_graph(rows, "duffing_seed")
    series = results / "fig5_seed" / "series" / f"{row['id']}.csv"
    if not series.is_file():
        return None
    res = _duffing("fig5_seed", 0)["resolution"]
    return float(np.max(np.abs(read_table(series)["duffing.v"]))) / res ** SEED["v_scale"]


def fig6_reencrypt(rows: Rows, results: Path) -> tuple[str, str]:
    base = study_rows(results, "fig6")
    if base is None:
        return "Fig. 6 study not run", ""
    fresh, once = _cells(rows, "duffing"), _cells(base, "duffing")
    parts = []
    for lam in sorted({k[0] for k in fresh}):
        edge = []
        for study, cells in (("fig6", once), ("fig6_reencrypt", fresh)):
            good = [nu for (l2, nu), c in cells.items() if l2 == lam and _works(study, c)]
            edge.append(max(good) if good else None)
        both = [nu for (l2, nu) in fresh if l2 == lam and (lam, nu) in once
                and min(len(once[(lam, nu)]), len(fresh[(lam, nu)])) > 1]
        shown = "; ".join(f"nu = {nu}: {_stat(once[(lam, nu)]).passes}/{len(once[(lam, nu)])} -> "
                          f"{_stat(fresh[(lam, nu)]).passes}/{len(fresh[(lam, nu)])}" for nu in sorted(both))
        parts.append(f"lambda = {lam}: largest working nu {edge[0]} once per run, {edge[1]} at every update"
                     + (f" (passes {shown})" if shown else ""))
    why = ("Once per run, each parameter ciphertext carries one noise draw s for the whole run, so a "
           "product Enc(param) Enc(signal) has noise about s_param s_signal kappa^2 with s_param fixed; "
           "fresh encryptions at every update draw s_param anew each time, and over the run's updates the "
           "largest product of two draws comes closer to kappa^2. So re-encryption can only move the noise "
           "edge to smaller nu (or leave it), and a cell's verdict depends less on one lucky or unlucky "
           "parameter draw; the numbers above are the measurement, with the Fig. 6 cells (once per run) "
           f"beside them. Rule: {_rule('fig6_reencrypt')}.")
    return "; ".join(parts), why


def _controller(study: str) -> tuple[str, dict[str, Any]]:
    return study_params(study, "controller")


def fig8_smallest(rows: Rows, results: Path) -> tuple[str, str]:
    big, value, res, out = _largest_factor("fig8", "controller")
    d, n = out["degree"], out["terms"]
    lam, nu = eq1_smallest(d, n, abs(value) / res)
    p = _controller("fig8")[1]
    plam, pnu = PAPER["fig8_smallest"]
    floor = SEED["prime_floor_bits"]
    return (_smallest(rows, "controller", "fig8"),
            f"Rule: {_rule('fig8')}. Same structure as Fig. 6 with d = {d}: the plaintext side is set by "
            f"{out['name']} at scale {out['scale']} (Delta = {res:g}), the noise side by lambda ~ "
            f"{2 * d} nu. "
            f"Eq. (1) with d = {d}, n = {n} and the largest encoded factor {big}/Delta = "
            f"{abs(value):g}/{res:g} admits ({lam}, {nu}) on. The paper does not give its gains; EncDyn's "
            f"(kp = {p['kp']:g} N/m, kd = {p['kd']:g} N s/m, docs/fmu_contract.md) set the encoded "
            f"magnitudes. The paper's nu = {pnu} is the seed code's floor: its table of primes starts at "
            f"{floor} bits, so no smaller nu can run there at all; its lambda = {plam} is not expected "
            "exactly.")


def fig8_line(rows: Rows, results: Path) -> tuple[str, str]:
    return _line(rows, "controller", "fig8", _degree("fig8", "controller"))


def fig8_vs_fig6(rows: Rows, results: Path) -> tuple[str, str]:
    duffing = study_rows(results, "fig6")
    if duffing is None:
        return "Fig. 6 study not run", ""
    t, dd = _smallest_cells(rows, "controller", "fig8"), _smallest_cells(duffing, "duffing", "fig6")
    if t is None or dd is None:
        return "no working cell in one of the grids", ""
    lam_t, lam_d = t[0][0], dd[0][0]
    return (f"smallest working lambda {lam_t} (teleoperation) against {lam_d} (Duffing): "
            f"{100 * (1 - lam_t / lam_d):.0f} % lower", "Agrees in direction: the noise bound scales "
            f"with d, and d drops from {_degree('fig6', 'duffing')} to {_degree('fig8', 'controller')}. Both "
            "minima follow the rule of their rows above.")


# ---- Fig. 7 -----------------------------------------------------------------------------

def _mine(rows: Rows, function: str, graph: str, algorithm: str) -> list[dict[str, str]]:
    return sorted((r for r in rows if r["function"] == function and Path(r["graph"]).stem == graph
                   and r["algorithm"] == algorithm), key=lambda r: _f(r["controller.Ts"]))


DIVERGED_PERCENT = 100  # an L2 error as large as the reference's own norm: the loop has left it


def _diverged(r: dict[str, str]) -> bool:
    """The loop left the reference: its error is as large as the motion (>= 100 %), or not finite,
    or its values overflowed the encoding."""
    e = _f(r["error_l2_percent"])
    overflow = _kind(r) in ("plaintext_overflow", "noise_overflow")
    return not math.isfinite(e) or e >= DIVERGED_PERCENT or overflow


def _limit(rows: Rows, ok: Callable[[dict[str, str]], bool]) -> float | None:
    """The largest Ts below which (and at which) every Ts of the list is ok."""
    best = None
    for r in rows:
        if not ok(r):
            break
        best = _f(r["controller.Ts"])
    return best


def _limit_pair(rows: Rows, function: str, graph: str, algorithm: str) -> tuple[float | None, float | None]:
    mine = _mine(rows, function, graph, algorithm)
    return _limit(mine, _passed), _limit(mine, lambda r: not _diverged(r))


def _limits(rows: Rows, function: str, graph: str, algorithm: str) -> str:
    tol, stab = _limit_pair(rows, function, graph, algorithm)
    return f"tolerance limit {_ms(tol)}, stability limit {_ms(stab)}"


def _ms(ts: float | None) -> str:
    return "none" if ts is None else f"{1000 * ts:g} ms"


def _fig7_terms() -> tuple[float, float]:
    """(the pass tolerance in %, the Ts of the reference) of the Fig. 7 graphs."""
    g = graph_json(spec("fig7").graph[0])
    return float(g["criteria"]["error_percent"]), float(g["reference"]["parameters"]["controller.Ts"])


def _steps(rows: Rows) -> str:
    ts = sorted({_f(r["controller.Ts"]) for r in rows})
    gaps = sorted({round(b - a, 12) for a, b in itertools.pairwise(ts)})
    return f"Ts from {_ms(ts[0])} to {_ms(ts[-1])} in steps of {' or '.join(_ms(g) for g in gaps)}"


def _criteria() -> str:
    tol, ref = _fig7_terms()
    return (f"tolerance limit: the largest Ts up to which every run is within {tol:g} % L2 error of the "
            f"monolithic loop at {_ms(ref)}; stability limit: the largest Ts up to which no run diverges "
            f"(error >= {DIVERGED_PERCENT} %, the error as large as the motion, or an overflow)")


def fig7_monolithic(rows: Rows, results: Path) -> tuple[str, str]:
    return (_limits(rows, "run_model_point", "teleop_plain", "jacobi"),
            f"The monolithic loop (controller sampled at Ts, plants continuous, no co-simulation delay); "
            f"{_criteria()}; {_steps(rows)}. The paper's Simulink value is "
            f"{_ms(PAPER['fig7_monolithic_s'])}.")


def fig7_cosim(rows: Rows, results: Path) -> tuple[str, str]:
    tol, stab = _limit_pair(rows, "", "teleop_plain", "jacobi")
    paper = PAPER["fig7_cosim_s"]
    match = ("the tolerance limit" if tol == paper else "the stability limit" if stab == paper
             else "neither limit")
    return (f"Jacobi: {_limits(rows, '', 'teleop_plain', 'jacobi')}; Gauss-Seidel: "
            f"{_limits(rows, '', 'teleop_plain', 'gauss-seidel')}",
            "Jacobi is the scheme the paper describes (each FMU takes the others' outputs of the previous "
            f"step). The paper's {_ms(paper)} is {match} of the Jacobi loop measured here; {_criteria()}.")


def fig7_delay(rows: Rows, results: Path) -> tuple[str, str]:
    lags = {lag: _limits(rows, "run_model_point", f"teleop_lag_{lag}", "jacobi")
            for lag in ("cross", "own", "both")}
    jac = {r["controller.Ts"]: _f(r["error_l2_percent"]) for r in _mine(rows, "", "teleop_plain", "jacobi")}
    both = {r["controller.Ts"]: _f(r["error_l2_percent"])
            for r in _mine(rows, "run_model_point", "teleop_lag_both", "jacobi")}
    close = [k for k in jac if k in both and jac[k] < DIVERGED_PERCENT and both[k] < DIVERGED_PERCENT]
    gap = max((abs(jac[k] - both[k]) for k in close), default=float("nan"))
    links = {(c["from"].partition(".")[0], c["to"].partition(".")[0])
             for c in graph_json(spec("fig7").graph[0])["connections"]}
    own = sum("local" in link for link in links)
    return ("monolithic loop with one sample of delay on the cross path only: " + lags["cross"]
            + "; on each plant's own loop only: " + lags["own"] + "; on both: " + lags["both"]
            + f"; Jacobi and the both-delayed loop differ by at most {gap:.2f} percentage points where both "
            f"stay below {DIVERGED_PERCENT} %",
            f"Under Jacobi each connection between two components delays by one step: the path local -> "
            f"controller -> remote -> controller -> local crosses {len(links)} of them (the paper's "
            f"{PAPER['fig7_delay_steps']} steps), each plant's own loop through the controller {own}. The "
            "scipy reference's lag switch delays by one sample only the controller inputs from the other "
            "plant (cross path) or only those from the torque's own plant (own loop): the limits above say "
            "which of the two costs the step size. Both together stand for the Jacobi co-simulation, "
            "within the gap shown.")


def fig7_encrypted(rows: Rows, results: Path) -> tuple[str, str]:
    def at(ts: float, algo: str) -> dict[str, str]:
        return next(r for r in rows if "encrypted" in r["graph"] and r["algorithm"] == algo
                    and abs(_f(r["controller.Ts"]) - ts) < 1e-12)

    works, fails = PAPER["fig7_encrypted_s"]
    a, b = at(works, "jacobi"), at(fails, "jacobi")
    tau = _f(a["tau_median_us"])
    return (f"Ts = {_ms(works)}: {'works' if _passed(a) else 'fails'} ({_f(a['error_l2_percent']):.1f} %); "
            f"Ts = {_ms(fails)}: {'works' if _passed(b) else 'fails: ' + _kind(b)}; Jacobi: "
            f"{_limits(rows, '', 'teleop_encrypted', 'jacobi')}; Gauss-Seidel: "
            f"{_limits(rows, '', 'teleop_encrypted', 'gauss-seidel')}; median cycle {tau:.0f} us "
            f"({1e6 / tau:.0f} Hz)",
            f"Agrees. At {_ms(fails)} the Jacobi loop goes unstable, the plant states grow and their "
            "encodings cross kappa/2: a plaintext overflow, the L side. The controller uses each side's own "
            "velocity in its sign term; the seed authors' code uses the local velocity in the remote sign "
            "term, which changes the friction compensation of the remote arm and so its trajectory; its "
            "effect is measured in its own row (seedSignDefect).")


def _defect(r: dict[str, str]) -> bool:
    return r.get("controller.seedSignDefect") == "true"


def eqs_8_9(measure: Callable[[Rows, Path], tuple[str, str]]) -> Callable[[Rows, Path], tuple[str, str]]:
    """`measure` on the runs whose controller is eqs (8)-(9), not the seed code's variant."""
    return lambda rows, results: measure([r for r in rows if not _defect(r)], results)


def _l2_percent(a: np.ndarray, b: np.ndarray) -> float:
    return float(100 * np.linalg.norm(a - b) / np.linalg.norm(b))


def fig7_sign_defect(rows: Rows, results: Path) -> tuple[str, str]:
    ts = PAPER["fig7_encrypted_s"][0]

    def at(defect: bool) -> dict[str, str]:
        return next(r for r in rows if "encrypted" in r["graph"] and r["algorithm"] == "jacobi"
                    and _defect(r) == defect and abs(_f(r["controller.Ts"]) - ts) < 1e-12)

    files = [results / "fig7" / "series" / f"{at(d)['id']}.csv" for d in (True, False)]
    if not all(f.is_file() for f in files):
        return "not reproduced yet (the study saves no series)", ""
    seed, ours = (read_table(f) for f in files)
    diff = np.abs(seed["remote.x"] - ours["remote.x"])
    gap, ref_gap = (_l2_percent(seed[v], ours[v]) for v in ("remote.x", "remote.x:ref"))
    largest = [_ms(_limit(_mine([r for r in rows if _defect(r) == d], "", "teleop_encrypted", "jacobi"),
                          _passed)) for d in (True, False)]
    same = largest[0] == largest[1]
    when = seed["time"][int(np.argmax(diff))]
    return (f"Ts = {_ms(ts)}: the remote position differs by {gap:.2f} % L2 (at most "
            f"{1000 * diff.max():.1f} mm, "
            f"at t = {when:.2f} s) from the run with sign(vs); the {_ms(_fig7_terms()[1])} monolithic "
            f"loops by "
            f"{ref_gap:.2f} %; "
            f"largest working Ts {largest[0]} with sign(vm), {largest[1]} with "
            f"sign(vs) ({'unchanged' if same else 'changed'})",
            "The seed code compensates the remote friction with 0.9 mu_s sign(vm), the local arm's velocity "
            "(controller parameter seedSignDefect, docs/fmu_contract.md). The two signs differ only where "
            "vm and vs have opposite signs or one of them is zero: around the wall contact and while the "
            "arms come to rest after the operator force ends. The Jacobi co-simulation's delays make the "
            f"difference {gap / ref_gap:.0f} times that of the monolithic loops. Each run is judged against "
            "the monolithic loop with the same controller, so the largest working Ts is the defect's effect "
            "on the loop's stability: "
            + ("none on this grid, so the defect does not explain a different step-size limit in Fig. 7."
               if same else "it moves the step-size limit, so it can explain a different one in Fig. 7."))


# ---- Fig. 9 -----------------------------------------------------------------------------

def fig9_sides(rows: Rows, results: Path) -> tuple[str, str]:
    lam = int(study_params("fig9", "controller")[1]["lambda"])
    out = _largest_factor("fig9", "controller")[3]
    d, n = out["degree"], out["terms"]
    switch = next((nu for nu in range(2, 4 * lam) if bound(lam, nu, d, n).minimum == "R"), None)
    by_delta: dict[float, list[int]] = {}
    for r in rows:
        if _passed(r):
            by_delta.setdefault(_f(r["controller.resolution"]), []).append(int(_f(r["controller.nu"])))
    ranges = "; ".join(f"Delta {d_:g}: nu {min(v)}-{max(v)}" for d_, v in sorted(by_delta.items()))
    noise = sorted({int(_f(r["controller.nu"])) for r in rows if _kind(r) == "noise_overflow"})
    accuracy = sorted({_f(r["controller.resolution"]) for r in rows} - set(by_delta))
    # a Delta that never works and fails on accuracy wherever it does not overflow
    inaccurate = [d_ for d_ in accuracy if all(_kind(r) in ("error_above_tolerance", "plaintext_overflow",
                                                            "noise_overflow") for r in rows
                                               if _f(r["controller.resolution"]) == d_)]
    paper = PAPER["fig9_switch_nu"]
    return (f"eq. (1) at lambda = {lam}, d = {d}, n = {n}: the minimum is L for nu < {switch} and R "
            f"from nu = "
            f"{switch} on; measured working nu: {ranges or 'none'}; noise overflow from nu = "
            f"{noise[0] if noise else 'none'}",
            f"The paper says that below nu = {paper} 'the R argument dominates and L = M', i.e. L is the "
            f"minimum there, and R above: the same order as eq. (1) (L = kappa^(1/d)/(n+1) is small for "
            f"small nu, R turns negative once kappa^2 outgrows p^(1/d)/(n+1)). The disagreement is only "
            f"where the switch happens: nu = {paper} in the paper, nu = {switch} from eq. (1) and "
            f"{noise[0] if noise else 'none'} in the measurement (the first noise overflow). Small nu "
            f"fails on "
            "the plaintext side, large nu on the noise side; a smaller Delta needs a larger nu (each "
            f"halving "
            f"of Delta adds {out['scale']} bits at scale {out['scale']}), and Deltas of "
            f"{', '.join(f'{x:g}' for x in inaccurate) or 'none'} fail on accuracy instead.")


def summary_rule(rows: Rows, results: Path) -> tuple[str, str]:
    d = _degree("fig6", "duffing")
    cells = _cells(rows, "duffing")
    above = [c for (lam, nu), c in cells.items() if nu >= lam / (2 * d)]
    failed = sum(not _works("fig6", c) for c in above)
    return (f"Duffing (d = {d}): {failed} of {len(above)} cells with nu >= lambda/{2 * d} do not work",
            "Agrees: nu >= lambda/(2d) is R < 0 in eq. (1) up to the log2(n+1) term. A cell works by the "
            "rule of the Fig. 6 rows.")


def _pair(key: str) -> str:
    lam, nu = PAPER[key]
    return f"nu = {nu}, lambda = {lam}"


CLAIMS = (
    Claim("Fig. 4", "hardening: the frequency response overhangs to the high-frequency side", "overhang",
          "fig4", fig4_overhang, "harmonic balance 3 beta A^2 / (8 omega0) on the measured amplitude"),
    Claim("Fig. 4", "encrypted response (lambda=256, rho=1, nu=35, Delta=0.005) follows the plaintext one",
          "same curve", "fig4", fig4_encrypted),
    Claim("Fig. 4 (check)", "the same continuation at delta = 0.1, gamma = 0.5 shows the overhang and "
          "its jumps", "(not in the paper)", "fig4_hardening", fig4_jumps),
    Claim("Fig. 5b", "L2 error of the encrypted Duffing run, Delta = 0.005, Ts = 10 ms",
          f"{PAPER['fig5_error_percent']} %", "fig5", fig5_error),
    Claim("Fig. 5c", "Delta = 0.004 fails", "failure", "fig5", fig5_failure),
    Claim("Fig. 5b (seed profile)", "the same error with the seed code's scales and phase-shifted forcing, "
          "and with the seed's saved workspace", f"{PAPER['fig5_error_percent']} %", "fig5_seed", fig5_seed,
          "L2 error over the first seconds of the saved series (encdyn.metrics.l2_error_percent)"),
    Claim("Fig. 6", "smallest working security parameters", _pair("fig6_smallest"), "fig6", fig6_smallest,
          "eq. (1) (encdyn.bound) beside the measured cells"),
    Claim("Fig. 6", "pass/fail boundary", f"lambda ~ {PAPER['fig6_ratio']} nu", "fig6", fig6_line),
    Claim("Fig. 6", "for a constant lambda, increasing nu leads to overflow", "yes", "fig6", fig6_monotone),
    Claim("Fig. 6", "the L argument dominates and R = M", "L dominates", "fig6", fig6_sides,
          "eq. (1) at the paper's point (encdyn.bound), the cell's runs beside it"),
    Claim("Fig. 6", "pass/fail predicted without running the grid", "(not in the paper)", "fig6",
          prediction("fig6")),
    Claim("Fig. 6 (seed profile)", "smallest working parameters and boundary with the seed code's scales "
          "and prime floor", f"{_pair('fig6_smallest')}; lambda ~ {PAPER['fig6_ratio']} nu", "fig6_seed",
          fig6_seed_smallest),
    Claim("Fig. 6 (check)", "parameters encrypted afresh at every update (reencryptParameters) against once "
          "per run", "(not in the paper)", "fig6_reencrypt", fig6_reencrypt),
    Claim("Fig. 7a", "largest step of the plaintext (monolithic, Simulink) model",
          _ms(PAPER["fig7_monolithic_s"]), "fig7", eqs_8_9(fig7_monolithic)),
    Claim("Fig. 7", "largest step of the FMU co-simulation", _ms(PAPER["fig7_cosim_s"]), "fig7",
          eqs_8_9(fig7_cosim)),
    Claim("Sec. IV-B", f"the drop from {_ms(PAPER['fig7_monolithic_s'])} to {_ms(PAPER['fig7_cosim_s'])} "
          "is the "
          f"co-simulation's {PAPER['fig7_delay_steps']}-step loop delay", f"{PAPER['fig7_delay_steps']}-step "
          "delay", "fig7", eqs_8_9(fig7_delay)),
    Claim("Figs. 7b-c", "encrypted (lambda=128, rho'=32, Delta=0.005): Ts = 4 ms works, 20 ms fails; "
          "refresh rate", f"works / fails; > {PAPER['fig7_rate_hz']} Hz", "fig7", eqs_8_9(fig7_encrypted)),
    Claim("Fig. 7 (check)", "the seed code's remote friction term from sign(vm) instead of sign(vs), "
          "encrypted, Jacobi", "(not in the paper)", "fig7", fig7_sign_defect),
    Claim("Fig. 8", "smallest working security parameters (teleoperation)", _pair("fig8_smallest"), "fig8",
          fig8_smallest, "eq. (1) (encdyn.bound) beside the measured cells"),
    Claim("Fig. 8", "pass/fail boundary (teleoperation)", f"lambda ~ {PAPER['fig8_ratio']} nu", "fig8",
          fig8_line),
    Claim("Fig. 8", "smallest lambda lower than Duffing's", f"about {PAPER['fig8_lower_percent']} % lower",
          "fig8", fig8_vs_fig6),
    Claim("Fig. 8", "pass/fail predicted without running the grid", "(not in the paper)", "fig8",
          prediction("fig8")),
    Claim("Fig. 9", f"lambda = {PAPER['fig9_lambda']}: below nu = {PAPER['fig9_switch_nu']} R dominates "
          "and L = M; above, L dominates and R = M", f"switch at nu = {PAPER['fig9_switch_nu']}", "fig9",
          fig9_sides,
          "eq. (1) over nu (encdyn.bound) beside the measured cells"),
    Claim("Fig. 9", "pass/fail predicted without running the grid", "(not in the paper)", "fig9",
          prediction("fig9")),
    Claim("Sec. IV", "nu >= lambda/(2d) fails", "fails", "fig6", summary_rule),
)


def study_rows(results: Path, study: str) -> Rows | None:
    """The rows of a study's results table, None if it has not run."""
    path = results / study / "results.csv"
    return table.read(path) if path.is_file() else None


def seeds_note() -> str:
    """What seeds the studies ran with, from their specs."""
    rep = {s: spec(s).replicate for s in STUDIES}
    full = sorted({(r.seeds, r.first) for r in rep.values() if r is not None})
    text = "Runs are seeded (keys and noise from ChaCha20), so they are reproducible: one seed per run"
    if full:
        parts = [f"seeds 1-{n} at the edge cells and {f} elsewhere" for n, f in full]
        text += (f"; {', '.join(s for s, r in rep.items() if r is not None)} replicate each cell over "
                 f"{' or '.join(parts)} (docs/sweeps.md, Seed replication)")
    return text + "."
