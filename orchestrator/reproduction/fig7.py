"""Fig. 7: the teleoperation loop's largest step size, monolithic, co-simulated and encrypted, and the
seed code's sign defect."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from pathlib import Path

from encdyn.reproduction.data import forced_until
from encdyn.reproduction.facts import PAPER, spec
from encdyn.reproduction.facts import graph as graph_json
from encdyn.reproduction.measure import (
    Rows,
    extras,
    failure_kind,
    num,
    passed,
)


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


def _forced_ok(r: dict[str, str]) -> bool:
    """Within the tolerance over the forced phase (t <= the end of the operator force)."""
    return not _diverged(r) and num(r.get("error_forced_l2_percent", "")) <= _fig7_terms()[0]


def _limits(rows: Rows, function: str, graph: str, algorithm: str) -> str:
    tol, stab = _limit_pair(rows, function, graph, algorithm)
    forced = _limit(_mine(rows, function, graph, algorithm), _forced_ok)
    return (f"tolerance limit {ms(tol)} over the whole run, {ms(forced)} over the forced phase, stability "
            f"limit {ms(stab)}")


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
            f"monolithic loop at {ms(ref)}, over the whole run or over the forced phase (t <= "
            f"{forced_until():g} s, while the operator pushes); stability limit: the largest Ts up to which "
            f"no run diverges (error >= {DIVERGED_PERCENT} %, the error as large as the motion, or an "
            "overflow)")


def _pct1(x: float) -> str:
    return f"{x:.1f} %"


def non_monotone(rows: Rows, function: str, graph: str, algorithm: str) -> str:
    """Where the whole-run error of a loop falls back below the tolerance after its first crossing:
    the errors there, over the whole run and the forced phase, and the final positions beside the
    reference's; '' when it does not."""
    tol = _fig7_terms()[0]
    mine = [r for r in _mine(rows, function, graph, algorithm) if not _diverged(r)]
    first = next((i for i, r in enumerate(mine) if not passed(r)), None)
    back = [i for i, r in enumerate(mine) if first is not None and i > first and passed(r)]
    if not back:
        return ""
    part = mine[max(first - 1, 0):back[-1] + 2]
    whole = ", ".join(f"{ms(num(r['controller.Ts']))} {_pct1(num(r['error_l2_percent']))} "
                      f"(final xm {num(r['local.x_end']):.3f} m)" for r in part)
    forced = ", ".join(f"{_pct1(num(r['error_forced_l2_percent']))}" for r in part)
    ref = num(part[0]["local.x_end_ref"])
    return (f"its whole-run error is not monotone in Ts: {whole}, against a tolerance of {tol:g} % and a "
            f"final xm of {ref:.4f} m in the reference; over the forced phase the same runs have {forced}. "
            "After the force ends the arms come to rest under Coulomb friction, where they stop depends "
            "on Ts, and the error of the rest of the run is the distance to the reference's rest")


def _forced_monotone(rows: Rows, function: str, graph: str, algorithm: str) -> str:
    mine = [r for r in _mine(rows, function, graph, algorithm) if not _diverged(r)]
    errs = [num(r["error_forced_l2_percent"]) for r in mine]
    ts = [ms(num(r["controller.Ts"])) for r in mine]
    drop = next((i for i in range(1, len(errs)) if errs[i] < errs[i - 1]), None)
    rising = ("rises monotonically over every Ts" if drop is None else
              f"rises monotonically from {ts[0]} to {ts[drop - 1]} (then {errs[drop - 1]:.2f} % at "
              f"{ts[drop - 1]}, {errs[drop]:.2f} % at {ts[drop]})")
    tol = _fig7_terms()[0]
    cross = next((i for i, e in enumerate(errs) if e > tol), None)
    where = ("never crosses the tolerance" if cross is None else
             f"crosses {tol:g} % between {ts[cross - 1]} and {ts[cross]}" if cross else
             "is above it from the first Ts")
    return f"the error {rising} and {where}"


MONOLITHIC = ("run_model_point", "teleop_plain", "jacobi")


def fig7_monolithic(rows: Rows, results: Path) -> tuple[str, str]:
    paper = PAPER["fig7_monolithic_s"]
    forced = _limit(_mine(rows, *MONOLITHIC), _forced_ok)
    bumps = non_monotone(rows, *MONOLITHIC)
    step = min(b - a for a, b in itertools.pairwise(sorted({num(r["controller.Ts"]) for r in rows})))
    near = ("the same" if forced == paper else
            "one grid step apart" if forced is not None and abs(forced - paper) <= step + 1e-12 else "apart")
    return (_limits(rows, *MONOLITHIC),
            f"The monolithic loop (controller sampled at Ts, plants continuous, no co-simulation delay); "
            f"{_criteria()}; {_steps(rows)}. "
            + (f"Above the first crossing {bumps}. " if bumps else "")
            + f"Over the forced phase {_forced_monotone(rows, *MONOLITHIC)}: the paper's Simulink value "
            f"{ms(paper)} against the forced-phase limit {ms(forced)} "
            f"({near}). "
            "docs/figures/fig7-forced.png draws both errors and the final positions against Ts.")


def fig7_cosim(rows: Rows, results: Path) -> tuple[str, str]:
    tol, stab = _limit_pair(rows, "", "teleop_plain", "jacobi")
    paper = PAPER["fig7_cosim_s"]
    match = ("the tolerance limit" if tol == paper else "the stability limit" if stab == paper
             else "neither limit")
    bumps = non_monotone(rows, "", "teleop_plain", "jacobi")
    return (f"Jacobi: {_limits(rows, '', 'teleop_plain', 'jacobi')}; Gauss-Seidel: "
            f"{_limits(rows, '', 'teleop_plain', 'gauss-seidel')}",
            "Jacobi is the scheme the paper describes (each FMU takes the others' outputs of the previous "
            f"step). The paper's {ms(paper)} is {match} of the Jacobi loop measured here (whole run); "
            f"{_criteria()}." + (f" Under Jacobi too, {bumps}." if bumps else ""))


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
    measured = {k: v for k, v in extras(results, "fig7").get("lag_steps", {}).items() if v}
    shifts = "; ".join(f"{k}: {_lag_text(measured[k])}" for k in sorted(measured))
    jacobi = measured.get("teleop_plain/jacobi", {})
    remote = [lag[1] for lag in jacobi.values() if lag[1] is not None]
    return ("monolithic loop with one sample of delay on the cross path only: " + lags["cross"]
            + "; on each plant's own loop only: " + lags["own"] + "; on both: " + lags["both"]
            + f"; Jacobi and the both-delayed loop differ by at most {gap:.2f} percentage points where both "
            f"stay below {DIVERGED_PERCENT} %; measured shift of the arms' motion against the monolithic "
            f"loop at the same Ts: {shifts or 'not measured'}",
            f"Under Jacobi each connection between two components delays by one step: the path local -> "
            f"controller -> remote -> controller -> local crosses {len(links)} of them (the paper's "
            f"{PAPER['fig7_delay_steps']} steps), each plant's own loop through the controller {own}. The "
            "scipy reference's lag switch delays by one sample only the controller inputs from the other "
            "plant (cross path) or only those from the torque's own plant (own loop): the limits above say "
            "which of the two costs the step size. Both together stand for the Jacobi co-simulation, "
            f"within the gap shown. {_additive(rows)} Measured in the motion (each arm's "
            "position increments against the monolithic loop's at the same Ts, over the free motion from "
            "the start of the force to the wall contact, passing runs: the shift that fits best, within 4 "
            "steps either way), "
            + (f"the Jacobi co-simulation's remote arm lags by {min(remote):.2f} to {max(remote):.2f} steps, "
               "against the two connections (local -> controller -> remote) the count gives that path; "
               f"the round trip the paper counts as {PAPER['fig7_delay_steps']} steps is a count of "
               "connections, and the measured lags are what the motion shows of it."
               if remote else "no shift of the Jacobi arms was found."))


def _additive(rows: Rows) -> str:
    """Whether the step size the two delayed paths cost (the stability limit against the
    monolithic loop's) adds up: cross alone + own alone against both."""
    mono = _limit_pair(rows, *MONOLITHIC)[1]
    cost = {lag: _limit_pair(rows, "run_model_point", f"teleop_lag_{lag}", "jacobi")[1]
            for lag in ("cross", "own", "both")}
    if mono is None or any(v is None for v in cost.values()):
        return ""
    c = {k: mono - v for k, v in cost.items()}  # type: ignore[operator]
    adds = abs(c["cross"] + c["own"] - c["both"]) < 1e-9
    return (f"Against the monolithic loop's stability limit the cross path alone costs {ms(c['cross'])}, "
            f"the own loops alone {ms(c['own'])}, both {ms(c['both'])}: the costs "
            + ("add up." if adds else f"do not add up ({ms(c['cross'] + c['own'])} against {ms(c['both'])}), "
               "as the two delays act in the same loop."))


def _lag_text(by_ts: dict[str, list[float | None]]) -> str:
    """'local a-b, remote c-d steps over n values of Ts' (a range over Ts; misses counted)."""
    parts = []
    for i, arm in enumerate(("local", "remote")):
        got = [lag[i] for lag in by_ts.values() if lag[i] is not None]
        missed = len(by_ts) - len(got)
        span = f"{min(got) + 0.0:.2f} to {max(got) + 0.0:.2f}" if got else "none"
        parts.append(f"{arm} {span}" + (f" (no fit in {missed})" if missed else ""))
    return f"{', '.join(parts)} steps over {len(by_ts)} values of Ts"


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


def fig7_sign_defect(rows: Rows, results: Path) -> tuple[str, str]:
    d = extras(results, "fig7").get("sign_defect")
    if not d:
        return "not reproduced yet (the study saves no series)", ""
    gap, ref_gap = d["gap_percent"], d["ref_gap_percent"]
    largest = [ms(_limit(_mine([r for r in rows if _defect(r) == s], "", "teleop_encrypted", "jacobi"),
                          passed)) for s in (True, False)]
    same = largest[0] == largest[1]
    return (f"Ts = {ms(d['Ts'])}: the remote position differs by {gap:.2f} % L2 (at most "
            f"{1000 * d['max_m']:.1f} mm, at t = {d['at_s']:.2f} s) from the run with sign(vs); the "
            f"{ms(_fig7_terms()[1])} monolithic loops by {ref_gap:.2f} %; "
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
