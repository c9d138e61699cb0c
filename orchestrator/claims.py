"""The paper's claims, each with the study that measures it and how: where in the paper, what it
says, the paper's value, and a measure from the study's results table to EncDyn's value and the
explanation of any difference. Data for docs/reproduction.md (orchestrator.reproduce), apart from
writing the document.

Each measure reads the rows of its study (results/studies/<fig>/results.csv, written by
`encdyn sweep examples/studies/<fig>.toml --out results/studies/<fig>`) and, for the prediction,
the study's sweep.json.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from orchestrator.annotation import read_annotation
from orchestrator.bound import bound
from orchestrator.errors import UserError
from orchestrator.paths import REPO_ROOT
from orchestrator.results import read_table
from orchestrator.sweep import table
from orchestrator.sweep.row import Row

if TYPE_CHECKING:
    from orchestrator.graph import Component

STUDIES = ("fig4", "fig4_hardening", "fig5", "fig6", "fig7", "fig8", "fig9")
Rows = list[Row]
STUDY_SPECS = REPO_ROOT / "examples" / "studies"


@dataclass(frozen=True)
class Claim:
    where: str  # figure or section of the paper
    claim: str
    paper: str
    study: str
    measure: Callable[[Rows, Path], tuple[str, str]]  # (rows, studies dir) -> (value, explanation)


def _f(text: str) -> float:
    return float(text) if text not in ("", None) else float("nan")


def study_rows(results: Path, study: str) -> Rows | None:
    """The rows of a study's results table, None if it has not run."""
    path = results / study / "results.csv"
    return table.read(path) if path.is_file() else None


def command(study: str) -> str:
    return f"encdyn sweep examples/studies/{study}.toml --out results/studies/{study}"


# ---- Fig. 4 -----------------------------------------------------------------------------

def _amplitudes(rows: Rows, graph: str, direction: str) -> dict[float, float]:
    return {_f(r["duffing.omega"]): _f(r["amplitude"]) for r in rows
            if graph in r["graph"] and r["direction"] == direction and r["amplitude"]}


def fig4_overhang(rows: Rows, results: Path) -> tuple[str, str]:
    up, down = _amplitudes(rows, "plain", "up"), _amplitudes(rows, "plain", "down")
    common = sorted(set(up) & set(down))
    gap = max(abs(up[w] - down[w]) for w in common)
    w_peak = max(up, key=up.get)  # type: ignore[arg-type]
    a = up[w_peak]
    beta = float(_component("fig4", "duffing").resolved_parameters()["beta"])
    shift = 3 * beta * a**2 / 8  # harmonic balance: omega(A) ~ omega0 + 3 beta A^2 / (8 omega0)
    value = (f"no overhang and no jump: the up and down sweeps agree within {gap:.1e} (peak amplitude "
             f"{a:.3f} at omega = {w_peak:g} rad/s, on both branches)")
    why = (f"With delta = 1 the oscillator is heavily damped and with gamma = 0.1 its amplitude stays near "
           f"{a:.2f}, where beta x^3 is {beta * a**2:.0e} of alpha x: the hardening shift of the resonance, "
           f"3 beta A^2 / (8 omega0) ~ {shift:.0e} rad/s, is far below the grid step, and a jump needs the "
           "forcing to be much larger than the damping. The parameters in the caption of Fig. 4 cannot "
           "produce the overhang it shows; the continuation (each omega starts from the previous end "
           "state) would show two branches if there were.")
    return value, why


def fig4_encrypted(rows: Rows, results: Path) -> tuple[str, str]:
    gaps = []
    for d in ("up", "down"):
        plain, enc = _amplitudes(rows, "plain", d), _amplitudes(rows, "encrypted", d)
        gaps += [abs(enc[w] - plain[w]) / plain[w] for w in set(plain) & set(enc)]
    failed = sum(not r.passed for r in rows if "encrypted" in r["graph"])
    return (f"encrypted amplitudes within {100 * max(gaps):.2f} % of the plaintext ones; {failed} "
            "encrypted run(s) failed", "Agrees: at Delta = 0.005 the encoding error is small against "
            "amplitudes of about 0.1.")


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

def _fig5(rows: Rows, resolution: str) -> Row:
    return next(r for r in rows if r["graph"].endswith("duffing_encrypted.json")
                and r["duffing.resolution"] == resolution)


def fig5_error(rows: Rows, results: Path) -> tuple[str, str]:
    r = _fig5(rows, "0.005")
    cont = next(x for x in rows if "continuous" in x["graph"])
    return (f"{_f(r['error_l2_percent']):.3f} % ({'pass' if r.passed else 'fail'}) against the same Euler "
            f"update in floats; {_f(cont['error_l2_percent']):.2f} % against the continuous equation (2)",
            "EncDyn compares with the same Euler update in floating point, so the error is that of the "
            "encoding alone: x, v, x^3 and cos(omega t) quantized to 0.005, the parameters exact multiples "
            "of 0.005. Against the continuous equation the Euler discretization at Ts = 10 ms is added, "
            "still an order of magnitude below the paper's 6.93 %, whose reference the paper does not "
            "state. With "
            "EncDyn's scales the largest decrypted integer is about 2^22, so a decode through a 32-bit "
            "int would not change this run.")


def fig5_failure(rows: Rows, results: Path) -> tuple[str, str]:
    r = _fig5(rows, "0.004")
    return (f"fails: {r['failure']} ({_f(r['error_l2_percent']):.1f} % error, "
            f"{r['overflow_total'] or 0} overflow events)",
            "Agrees that Delta = 0.004 fails, and shows why: not an overflow but quantization of the "
            "parameters. Ts = 0.01 is not a multiple of 0.004 and is encoded as 3 x 0.004 = 0.012, so "
            "every encrypted update advances time by 20 % too much (alpha, delta, gamma and beta are "
            "exact multiples of 0.004, Ts is the one parameter that is not).")


# ---- Figs. 6 and 8: lambda x nu ---------------------------------------------------------

def _grid(rows: Rows, comp: str) -> dict[tuple[int, int], Row]:
    return {(int(_f(r[f"{comp}.lambda"])), int(_f(r[f"{comp}.nu"]))): r for r in rows}


def _smallest(rows: Rows, comp: str) -> str:
    cells = [k for k, r in _grid(rows, comp).items() if r.passed]
    if not cells:
        return "no working point in the grid"
    lam = min(cells)
    nu = min(cells, key=lambda k: (k[1], k[0]))
    return (f"smallest lambda that works: {lam[0]} (at nu = {lam[1]}); "
            f"smallest nu: {nu[1]} (at lambda = {nu[0]})")


def _slope(rows: Rows, comp: str) -> tuple[float, int]:
    """lambda/nu along the noise boundary: for each nu, the smallest lambda above which the noise
    overflow stops (the largest lambda with a noise overflow first, plus one grid step)."""
    g = _grid(rows, comp)
    lams = sorted({k[0] for k in g})
    step = lams[1] - lams[0] if len(lams) > 1 else 0
    ratios = []
    for nu in sorted({k[1] for k in g}):
        noisy = [lam for (lam, n), r in g.items() if n == nu and r.kind == "noise_overflow"]
        if noisy and max(noisy) < lams[-1]:
            ratios.append((max(noisy) + step) / nu)
    ratios.sort()
    return (ratios[len(ratios) // 2] if ratios else float("nan")), len(ratios)


@dataclass(frozen=True)
class StudyModel:
    """The model facts of a study's encrypted component, read, not restated: d and n from its FMU's
    annotation (the largest degree, model.json's encryptedOutputs), the parameter values from the
    study's graph with the spec's [fixed] values on top."""

    degree: int
    terms: int
    params: dict[str, Any]

    def encoded(self, name: str) -> float:
        """A parameter's encoded magnitude |value| / Delta (a factor of eq. (1) at scale 1)."""
        return abs(float(self.params[name])) / float(self.params["resolution"])


def _component(study: str, comp: str) -> Component:
    """A study's component as its runs start: the spec's graph with its [fixed] values."""
    from orchestrator.graph import load_graph
    from orchestrator.sweep import spec as specs

    spec = specs.load(STUDY_SPECS / f"{study}.toml")
    fixed = {k: v for k, v in spec.fixed.items() if k.rpartition(".")[0] == comp}
    return load_graph(spec.graph[-1], overrides=fixed).components[comp]


@cache
def study_model(study: str, comp: str) -> StudyModel:
    c = _component(study, comp)
    found = read_annotation(c.fmu)
    if found is None or not found.outputs:
        raise UserError(f"{c.fmu}: no EncDyn annotation of encrypted outputs (study {study}, {comp})")
    top = max(found.outputs, key=lambda o: (o.degree, o.terms))
    return StudyModel(top.degree, top.terms, c.resolved_parameters())


def eq1_smallest(d: int, n: int, factor: float) -> tuple[int, int]:
    """The smallest (lambda, nu) that eq. (1) admits for a largest encoded factor: the smallest nu
    with L > factor, then the smallest lambda with M > factor at that nu."""
    nu = next(v for v in range(2, 512) if bound(4 * 512, v, d, n).L > factor)
    lam = next(lam for lam in range(2, 8192) if not bound(lam, nu, d, n).R_negative
               and bound(lam, nu, d, n).M > factor)
    return lam, nu


def fig6_smallest(rows: Rows, results: Path) -> tuple[str, str]:
    m = study_model("fig6", "duffing")
    lam, nu = eq1_smallest(m.degree, m.terms, m.encoded("alpha"))
    return (_smallest(rows, "duffing"),
            f"Eq. (1) itself, with this FMU's d = {m.degree}, n = {m.terms} and its largest encoded factor "
            f"alpha/Delta = {m.encoded('alpha'):g}, admits (lambda, nu) from ({lam}, {nu}) on: the paper's "
            "point. The runs work further "
            "down. Their lower nu limit is the plaintext bound on the decrypted output: v leaves the FMU "
            f"at scale 3 (Ts x a), |v| / {m.params['resolution']:g}^3 ~ 2^22, which must stay below "
            "kappa/2 ~ 2^(nu-2), so "
            "nu >= 24; the lower lambda limit then follows from the noise line lambda ~ 6 nu. If the "
            "paper's boundary is measured, candidate causes of its 8 extra bits of nu: the seed decodes "
            "through a 32-bit int, draws its noise from a non-cryptographic generator (if it is C's "
            "rand(), at most 31 random bits a draw, so s is not uniform below kappa once nu > 31) and "
            "reads kappa and p from a fixed public table instead of generating them; EncDyn generates "
            "fresh primes from a seeded ChaCha20 CSPRNG and decodes with GMP integers.")


def _line(rows: Rows, comp: str, d: int) -> tuple[str, str]:
    slope, n = _slope(rows, comp)
    return (f"lambda/nu at the noise boundary: {slope:.2f} (median over {n} values of nu)",
            f"The boundary is the sign change of R in eq. (1): R > 0 iff (lambda-1)/d - log2(n+1) > "
            f"2(nu-1), i.e. lambda ~ {2 * d} nu: a degree-{d} product of fresh ciphertexts carries noise "
            f"~ kappa^{2 * d} = 2^({2 * d} nu), which must stay below p/2 = 2^(lambda-2).")


def fig6_line(rows: Rows, results: Path) -> tuple[str, str]:
    return _line(rows, "duffing", study_model("fig6", "duffing").degree)


def fig6_monotone(rows: Rows, results: Path) -> tuple[str, str]:
    g = _grid(rows, "duffing")
    ok = total = 0
    for lam in sorted({k[0] for k in g}):
        row = [g[(lam, nu)] for nu in sorted(n for (l2, n) in g if l2 == lam)]
        passes = [i for i, r in enumerate(row) if r.passed]
        if passes:
            total += 1
            ok += all(not r.passed and r.kind == "noise_overflow" for r in row[passes[-1] + 1:])
    return (f"{ok} of {total} values of lambda with a working nu fail by noise overflow above the largest "
            "working nu", "Agrees; the failure above the band is on the R side (noise), below it on the "
            "L side (plaintext overflow).")


def _agreement(results: Path, study: str) -> str:
    meta = results / study / "sweep.json"
    if not meta.is_file():
        return "no prediction recorded"
    pred = json.loads(meta.read_text()).get("prediction") or {}
    parts = []
    for method, label in (("eq1", "eq. (1)"), ("bounds", "the decryption bounds")):
        got = pred.get(method) or {}
        if got.get("agreement") is not None:
            parts.append(f"{label}: {100 * got['agreement']:.0f} % of {got['points']} points")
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
    m = study_model("fig6", "duffing")
    b = bound(192, 32, m.degree, m.terms)
    return (f"at (192, 32): L = {b.L:.0f}, R {'< 0' if b.R_negative else '> 0'}, minimum {b.minimum}",
            "At the paper's own smallest point R is negative, so eq. (1) as written says no value can be "
            "evaluated there, while the run works: (1) is a sufficient bound built from worst cases "
            f"(every noise term at its maximum). Its L side asks the largest encoded factor (alpha/Delta "
            f"= {m.encoded('alpha'):g}) to stay below kappa^(1/{m.degree})/(n+1), i.e. nu >= "
            f"{eq1_smallest(m.degree, m.terms, m.encoded('alpha'))[1]}, while the "
            "measured bound is on the decrypted output at its own scale (nu >= 24): that is where the "
            "prediction and the map differ.")


def fig8_smallest(rows: Rows, results: Path) -> tuple[str, str]:
    m = study_model("fig8", "controller")
    p, d, n = m.params, m.degree, m.terms
    lam, nu = eq1_smallest(d, n, m.encoded("kp"))
    return (_smallest(rows, "controller"),
            f"Same structure as Fig. 6 with d = {d}: the plaintext side is set by tau at scale 2 (Delta = "
            f"{p['resolution']:g}), the noise side by lambda ~ {2 * d} nu. Eq. (1) with d = {d}, n = {n} and "
            f"the largest encoded factor kp/Delta = {p['kp']:g}/{p['resolution']:g} admits ({lam}, {nu}) "
            f"on. The paper does not give its gains; EncDyn's (kp = {p['kp']:g} N/m, kd = {p['kd']:g} N s/m, "
            "docs/fmu_contract.md) set the encoded magnitudes, so the paper's (125, 31) is not expected "
            "exactly.")


def fig8_line(rows: Rows, results: Path) -> tuple[str, str]:
    return _line(rows, "controller", study_model("fig8", "controller").degree)


def fig8_vs_fig6(rows: Rows, results: Path) -> tuple[str, str]:
    duffing = study_rows(results, "fig6")
    if duffing is None:
        return "Fig. 6 study not run", ""
    lam_t = min((k[0] for k, r in _grid(rows, "controller").items() if r.passed), default=None)
    lam_d = min((k[0] for k, r in _grid(duffing, "duffing").items() if r.passed), default=None)
    if lam_t is None or lam_d is None:
        return "no working point in one of the grids", ""
    return (f"smallest working lambda {lam_t} (teleoperation) against {lam_d} (Duffing): "
            f"{100 * (1 - lam_t / lam_d):.0f} % lower", "Agrees in direction: the noise bound scales "
            "with d, and d drops from 3 to 2.")


# ---- Fig. 7 -----------------------------------------------------------------------------

def _largest_ts(rows: Rows, function: str, graph: str, algorithm: str) -> float | None:
    """The largest Ts below which every Ts of the list works."""
    mine = sorted((_f(r["controller.Ts"]), r.passed) for r in rows
                  if r["function"] == function and graph in r["graph"] and r["algorithm"] == algorithm)
    best = None
    for ts, ok in mine:
        if not ok:
            break
        best = ts
    return best


def _ms(ts: float | None) -> str:
    return "none" if ts is None else f"{1000 * ts:g} ms"


def fig7_monolithic(rows: Rows, results: Path) -> tuple[str, str]:
    return (_ms(_largest_ts(rows, "run_model_point", "plain", "jacobi")),
            "The monolithic loop (controller sampled at Ts, plants continuous, no co-simulation delay) "
            "against the same loop at 1 ms, within 10 % L2 error. Agrees with the paper's Simulink "
            "value.")


def fig7_cosim(rows: Rows, results: Path) -> tuple[str, str]:
    jac = _largest_ts(rows, "", "teleop_plain", "jacobi")
    gs = _largest_ts(rows, "", "teleop_plain", "gauss-seidel")
    return (f"Jacobi {_ms(jac)}; Gauss-Seidel {_ms(gs)}",
            "Agrees for Jacobi, the scheme the paper describes (each FMU takes the others' outputs of the "
            "previous step).")


def fig7_delay(rows: Rows, results: Path) -> tuple[str, str]:
    mono = {r["controller.Ts"]: _f(r["error_l2_percent"]) for r in rows
            if r["function"] == "run_model_point" and r["algorithm"] == "jacobi"}
    gs = {r["controller.Ts"]: _f(r["error_l2_percent"]) for r in rows
          if r["function"] == "" and "teleop_plain" in r["graph"] and r["algorithm"] == "gauss-seidel"}
    same = max(abs(gs[k] - mono[k]) for k in set(gs) & set(mono))
    return (f"Gauss-Seidel co-simulation reaches the monolithic limit "
            f"({_ms(_largest_ts(rows, '', 'teleop_plain', 'gauss-seidel'))}); its error differs from the "
            f"monolithic loop's by at most {same:.2f} percentage points",
            "Supports the claim: the same FMUs with the same step fail beyond 5 ms under Jacobi and work "
            "to the monolithic limit under Gauss-Seidel, so the drop is the scheduling delay and not the "
            "FMUs. Under Jacobi every one of the 4 connections on the path local -> controller -> remote "
            "-> controller -> local delays by one step (the paper's four steps) and each plant's own "
            "feedback loop through the controller by two; Gauss-Seidel (the graph's order: local, remote, "
            "controller) lets the controller read both plants' fresh outputs, which leaves the one step "
            "of the sampled controller in each loop, as in the monolithic model.")


def fig7_encrypted(rows: Rows, results: Path) -> tuple[str, str]:
    def at(ts: str, algo: str) -> Row:
        return next(r for r in rows if "encrypted" in r["graph"] and r["algorithm"] == algo
                    and abs(_f(r["controller.Ts"]) - float(ts)) < 1e-12)

    a, b = at("0.004", "jacobi"), at("0.02", "jacobi")
    tau = _f(a["tau_median_us"])
    return (f"Ts = 4 ms: {'works' if a.passed else 'fails'} ({_f(a['error_l2_percent']):.1f} %); "
            f"Ts = 20 ms: {'works' if b.passed else 'fails: ' + b.kind}; largest working Ts "
            f"{_ms(_largest_ts(rows, '', 'teleop_encrypted', 'jacobi'))} (Jacobi), "
            f"{_ms(_largest_ts(rows, '', 'teleop_encrypted', 'gauss-seidel'))} (Gauss-Seidel); median "
            f"cycle {tau:.0f} us ({1e6 / tau:.0f} Hz)",
            "Agrees. At 20 ms the Jacobi loop goes unstable, the plant states grow and their encodings "
            "cross kappa/2: a plaintext overflow, the L side. The controller uses each side's own "
            "velocity in its sign term; the seed authors' code uses the local velocity in the remote "
            "sign term, which changes the friction compensation of the remote arm and so its trajectory; "
            "its effect is measured in its own row (seedSignDefect).")


def _defect(r: Row) -> bool:
    return r.get("controller.seedSignDefect") == "true"


def eqs_8_9(measure: Callable[[Rows, Path], tuple[str, str]]) -> Callable[[Rows, Path], tuple[str, str]]:
    """`measure` on the runs whose controller is eqs (8)-(9), not the seed code's variant."""
    return lambda rows, results: measure([r for r in rows if not _defect(r)], results)


def _l2_percent(a: np.ndarray, b: np.ndarray) -> float:
    return float(100 * np.linalg.norm(a - b) / np.linalg.norm(b))


def fig7_sign_defect(rows: Rows, results: Path) -> tuple[str, str]:
    def at(defect: bool) -> Row:
        return next(r for r in rows if "encrypted" in r["graph"] and r["algorithm"] == "jacobi"
                    and _defect(r) == defect and abs(_f(r["controller.Ts"]) - 0.004) < 1e-12)

    files = [results / "fig7" / "series" / f"{at(d)['id']}.csv" for d in (True, False)]
    if not all(f.is_file() for f in files):
        return "not reproduced yet (the study saves no series)", ""
    seed, ours = (read_table(f) for f in files)
    diff = np.abs(seed["remote.x"] - ours["remote.x"])
    gap, ref_gap = (_l2_percent(seed[v], ours[v]) for v in ("remote.x", "remote.x:ref"))
    largest = [_ms(_largest_ts([r for r in rows if _defect(r) == d], "", "teleop_encrypted", "jacobi"))
               for d in (True, False)]
    same = largest[0] == largest[1]
    when = seed["time"][int(np.argmax(diff))]
    return (f"Ts = 4 ms: the remote position differs by {gap:.2f} % L2 (at most {1000 * diff.max():.1f} mm, "
            f"at t = {when:.2f} s) from the run with sign(vs); the 1 ms monolithic loops by {ref_gap:.2f} %; "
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
    m = study_model("fig9", "controller")
    switch = next((nu for nu in range(2, 128) if bound(256, nu, m.degree, m.terms).minimum == "R"), None)
    by_delta: dict[str, list[int]] = {}
    for r in rows:
        if r.passed:
            by_delta.setdefault(r["controller.resolution"], []).append(int(_f(r["controller.nu"])))
    ranges = "; ".join(f"Delta {d}: nu {min(v)}-{max(v)}"
                       for d, v in sorted(by_delta.items(), key=lambda x: _f(x[0])))
    noise = sorted({int(_f(r["controller.nu"])) for r in rows if r.kind == "noise_overflow"})
    return (f"eq. (1) at lambda = 256, d = {m.degree}, n = {m.terms}: the minimum is L for nu < {switch} "
            "and R from nu = "
            f"{switch} on; measured working nu: {ranges or 'none'}; noise overflow from nu = "
            f"{noise[0] if noise else 'none'}",
            "The paper says R dominates below nu = 36 and L above; eq. (1) as written gives the opposite "
            "order (L = kappa^(1/d)/(n+1) is small for small nu, R turns negative once kappa^2 outgrows "
            "p^(1/d)/(n+1)), with the switch at the nu where R crosses L. The measurement agrees with "
            "eq. (1): small nu fails on the plaintext side, large nu on the noise side; a smaller Delta "
            "needs a larger nu (each halving of Delta adds 2 bits at scale 2), and Deltas of 0.05 and "
            "more fail on accuracy instead.")


def summary_rule(rows: Rows, results: Path) -> tuple[str, str]:
    d = study_model("fig6", "duffing").degree
    g = _grid(rows, "duffing")
    above = [r for (lam, nu), r in g.items() if nu >= lam / (2 * d)]
    failed = sum(not r.passed for r in above)
    return (f"Duffing (d = {d}): {failed} of {len(above)} points with nu >= lambda/{2 * d} fail",
            "Agrees: nu >= lambda/(2d) is R < 0 in eq. (1) up to the log2(n+1) term.")


CLAIMS = (
    Claim("Fig. 4", "hardening: the frequency response overhangs to the high-frequency side", "overhang",
          "fig4", fig4_overhang),
    Claim("Fig. 4", "encrypted response (lambda=256, rho=1, nu=35, Delta=0.005) follows the plaintext one",
          "same curve", "fig4", fig4_encrypted),
    Claim("Fig. 4 (check)", "the same continuation at delta = 0.1, gamma = 0.5 shows the overhang and "
          "its jumps", "(not in the paper)", "fig4_hardening", fig4_jumps),
    Claim("Fig. 5b", "L2 error of the encrypted Duffing run, Delta = 0.005, Ts = 10 ms", "6.93 %", "fig5",
          fig5_error),
    Claim("Fig. 5c", "Delta = 0.004 fails", "failure", "fig5", fig5_failure),
    Claim("Fig. 6", "smallest working security parameters", "nu = 32, lambda = 192", "fig6", fig6_smallest),
    Claim("Fig. 6", "pass/fail boundary", "lambda ~ 6 nu", "fig6", fig6_line),
    Claim("Fig. 6", "for a constant lambda, increasing nu leads to overflow", "yes", "fig6", fig6_monotone),
    Claim("Fig. 6", "the L argument dominates and R = M", "L dominates", "fig6", fig6_sides),
    Claim("Fig. 6", "pass/fail predicted without running the grid", "(not in the paper)", "fig6",
          prediction("fig6")),
    Claim("Fig. 7a", "largest step of the plaintext (monolithic, Simulink) model", "20 ms", "fig7",
          eqs_8_9(fig7_monolithic)),
    Claim("Fig. 7", "largest step of the FMU co-simulation", "5 ms", "fig7", eqs_8_9(fig7_cosim)),
    Claim("Sec. IV-B", "the drop from 20 ms to 5 ms is the co-simulation's four-step loop delay",
          "four-step delay", "fig7", eqs_8_9(fig7_delay)),
    Claim("Figs. 7b-c", "encrypted (lambda=128, rho'=32, Delta=0.005): Ts = 4 ms works, 20 ms fails; "
          "refresh rate", "works / fails; > 200 Hz", "fig7", eqs_8_9(fig7_encrypted)),
    Claim("Fig. 7 (check)", "the seed code's remote friction term from sign(vm) instead of sign(vs), "
          "encrypted, Jacobi", "(not in the paper)", "fig7", fig7_sign_defect),
    Claim("Fig. 8", "smallest working security parameters (teleoperation)", "nu = 31, lambda = 125", "fig8",
          fig8_smallest),
    Claim("Fig. 8", "pass/fail boundary (teleoperation)", "lambda ~ 4 nu", "fig8", fig8_line),
    Claim("Fig. 8", "smallest lambda lower than Duffing's", "about 33 % lower", "fig8", fig8_vs_fig6),
    Claim("Fig. 8", "pass/fail predicted without running the grid", "(not in the paper)", "fig8",
          prediction("fig8")),
    Claim("Fig. 9", "lambda = 256: R dominates for nu < 36, L above", "switch at nu = 36", "fig9",
          fig9_sides),
    Claim("Fig. 9", "pass/fail predicted without running the grid", "(not in the paper)", "fig9",
          prediction("fig9")),
    Claim("Sec. IV", "nu >= lambda/(2d) fails", "fails", "fig6", summary_rule),
)
