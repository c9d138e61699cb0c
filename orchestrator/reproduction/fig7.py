"""Fig. 7: the teleoperation loop's largest step size, monolithic, co-simulated and encrypted, and the
seed code's sign defect."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from encdyn.reproduction.facts import PAPER, spec
from encdyn.reproduction.facts import graph as graph_json
from encdyn.reproduction.measure import (
    Rows,
    failure_kind,
    num,
    passed,
)
from encdyn.results import read_table


def _mine(rows: Rows, function: str, graph: str, algorithm: str) -> list[dict[str, str]]:
    return sorted((r for r in rows if r["function"] == function and Path(r["graph"]).stem == graph
                   and r["algorithm"] == algorithm), key=lambda r: num(r["controller.Ts"]))


DIVERGED_PERCENT = 100  # an L2 error as large as the reference's own norm: the loop has left it


def _diverged(r: dict[str, str]) -> bool:
    """The loop left the reference: its error is as large as the motion (>= 100 %), or not finite,
    or its values overflowed the encoding."""
    e = num(r["error_l2_percent"])
    overflow = failure_kind(r) in ("plaintext_overflow", "noise_overflow")
    return not math.isfinite(e) or e >= DIVERGED_PERCENT or overflow


def _limit(rows: Rows, ok: Callable[[dict[str, str]], bool]) -> float | None:
    """The largest Ts below which (and at which) every Ts of the list is ok."""
    best = None
    for r in rows:
        if not ok(r):
            break
        best = num(r["controller.Ts"])
    return best


def _limit_pair(rows: Rows, function: str, graph: str, algorithm: str) -> tuple[float | None, float | None]:
    mine = _mine(rows, function, graph, algorithm)
    return _limit(mine, passed), _limit(mine, lambda r: not _diverged(r))


def _limits(rows: Rows, function: str, graph: str, algorithm: str) -> str:
    tol, stab = _limit_pair(rows, function, graph, algorithm)
    return f"tolerance limit {ms(tol)}, stability limit {ms(stab)}"


def ms(ts: float | None) -> str:
    return "none" if ts is None else f"{1000 * ts:g} ms"


def _fig7_terms() -> tuple[float, float]:
    """(the pass tolerance in %, the Ts of the reference) of the Fig. 7 graphs."""
    g = graph_json(spec("fig7").graph[0])
    return float(g["criteria"]["error_percent"]), float(g["reference"]["parameters"]["controller.Ts"])


def _steps(rows: Rows) -> str:
    ts = sorted({num(r["controller.Ts"]) for r in rows})
    gaps = sorted({round(b - a, 12) for a, b in itertools.pairwise(ts)})
    return f"Ts from {ms(ts[0])} to {ms(ts[-1])} in steps of {' or '.join(ms(g) for g in gaps)}"


def _criteria() -> str:
    tol, ref = _fig7_terms()
    return (f"tolerance limit: the largest Ts up to which every run is within {tol:g} % L2 error of the "
            f"monolithic loop at {ms(ref)}; stability limit: the largest Ts up to which no run diverges "
            f"(error >= {DIVERGED_PERCENT} %, the error as large as the motion, or an overflow)")


def fig7_monolithic(rows: Rows, results: Path) -> tuple[str, str]:
    return (_limits(rows, "run_model_point", "teleop_plain", "jacobi"),
            f"The monolithic loop (controller sampled at Ts, plants continuous, no co-simulation delay); "
            f"{_criteria()}; {_steps(rows)}. The paper's Simulink value is "
            f"{ms(PAPER['fig7_monolithic_s'])}.")


def fig7_cosim(rows: Rows, results: Path) -> tuple[str, str]:
    tol, stab = _limit_pair(rows, "", "teleop_plain", "jacobi")
    paper = PAPER["fig7_cosim_s"]
    match = ("the tolerance limit" if tol == paper else "the stability limit" if stab == paper
             else "neither limit")
    return (f"Jacobi: {_limits(rows, '', 'teleop_plain', 'jacobi')}; Gauss-Seidel: "
            f"{_limits(rows, '', 'teleop_plain', 'gauss-seidel')}",
            "Jacobi is the scheme the paper describes (each FMU takes the others' outputs of the previous "
            f"step). The paper's {ms(paper)} is {match} of the Jacobi loop measured here; {_criteria()}.")


def fig7_delay(rows: Rows, results: Path) -> tuple[str, str]:
    lags = {lag: _limits(rows, "run_model_point", f"teleop_lag_{lag}", "jacobi")
            for lag in ("cross", "own", "both")}
    jac = {r["controller.Ts"]: num(r["error_l2_percent"]) for r in _mine(rows, "", "teleop_plain", "jacobi")}
    both = {r["controller.Ts"]: num(r["error_l2_percent"])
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
                    and abs(num(r["controller.Ts"]) - ts) < 1e-12)

    works, fails = PAPER["fig7_encrypted_s"]
    a, b = at(works, "jacobi"), at(fails, "jacobi")
    tau = num(a["tau_median_us"])
    return (f"Ts = {ms(works)}: {'works' if passed(a) else 'fails'} ({num(a['error_l2_percent']):.1f} %); "
            f"Ts = {ms(fails)}: {'works' if passed(b) else 'fails: ' + failure_kind(b)}; Jacobi: "
            f"{_limits(rows, '', 'teleop_encrypted', 'jacobi')}; Gauss-Seidel: "
            f"{_limits(rows, '', 'teleop_encrypted', 'gauss-seidel')}; median cycle {tau:.0f} us "
            f"({1e6 / tau:.0f} Hz)",
            f"Agrees. At {ms(fails)} the Jacobi loop goes unstable, the plant states grow and their "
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
                    and _defect(r) == defect and abs(num(r["controller.Ts"]) - ts) < 1e-12)

    files = [results / "fig7" / "series" / f"{at(d)['id']}.csv" for d in (True, False)]
    if not all(f.is_file() for f in files):
        return "not reproduced yet (the study saves no series)", ""
    seed, ours = (read_table(f) for f in files)
    diff = np.abs(seed["remote.x"] - ours["remote.x"])
    gap, ref_gap = (_l2_percent(seed[v], ours[v]) for v in ("remote.x", "remote.x:ref"))
    largest = [ms(_limit(_mine([r for r in rows if _defect(r) == d], "", "teleop_encrypted", "jacobi"),
                          passed)) for d in (True, False)]
    same = largest[0] == largest[1]
    when = seed["time"][int(np.argmax(diff))]
    return (f"Ts = {ms(ts)}: the remote position differs by {gap:.2f} % L2 (at most "
            f"{1000 * diff.max():.1f} mm, "
            f"at t = {when:.2f} s) from the run with sign(vs); the {ms(_fig7_terms()[1])} monolithic "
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
