"""Fig. 9: which side of eq. (1) bounds the teleoperation controller, over nu and Delta."""

from __future__ import annotations

from pathlib import Path

from encdyn.bound import bound
from encdyn.reproduction.facts import PAPER, study_params
from encdyn.reproduction.measure import (
    Rows,
    failure_kind,
    largest_factor,
    num,
    passed,
)


def runs_of(values: list[int], grid: list[int]) -> str:
    """Values of a grid as runs of consecutive grid points, 'a-b, c, d-e': a gap shows as a break."""
    out: list[list[int]] = []
    for v in values:
        if out and grid.index(v) == grid.index(out[-1][-1]) + 1:
            out[-1].append(v)
        else:
            out.append([v])
    return ", ".join(f"{r[0]}-{r[-1]}" if len(r) > 1 else f"{r[0]}" for r in out)


def fig9_sides(rows: Rows, results: Path) -> tuple[str, str]:
    lam = int(study_params("fig9", "controller")[1]["lambda"])
    out = largest_factor("fig9", "controller")[3]
    d, n = out["degree"], out["terms"]
    switch = next((nu for nu in range(2, 4 * lam) if bound(lam, nu, d, n).minimum == "R"), None)
    by_delta: dict[float, list[int]] = {}
    for r in rows:
        if passed(r):
            by_delta.setdefault(num(r["controller.resolution"]), []).append(int(num(r["controller.nu"])))
    grid = sorted({int(num(r["controller.nu"])) for r in rows})
    ranges = "; ".join(f"Delta {d_:g}: nu {runs_of(sorted(v), grid)}" for d_, v in sorted(by_delta.items()))
    noise = sorted({int(num(r["controller.nu"])) for r in rows if failure_kind(r) == "noise_overflow"})
    accuracy = sorted({num(r["controller.resolution"]) for r in rows} - set(by_delta))
    # a Delta that never works and fails on accuracy wherever it does not overflow
    kinds = ("error_above_tolerance", "plaintext_overflow", "noise_overflow")
    inaccurate = [d_ for d_ in accuracy if all(failure_kind(r) in kinds for r in rows
                                               if num(r["controller.resolution"]) == d_)]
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
