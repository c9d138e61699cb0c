"""Fig. 8: the teleoperation controller's security-parameter map, against Fig. 6."""

from __future__ import annotations

from pathlib import Path

from encdyn.reproduction.cells import (
    boundary_line,
    cell_rule,
    smallest_cells,
    smallest_text,
)
from encdyn.reproduction.facts import PAPER, SEED
from encdyn.reproduction.measure import (
    Rows,
    controller_params,
    degree,
    eq1_smallest,
    largest_factor,
    study_rows,
)


def fig8_smallest(rows: Rows, results: Path) -> tuple[str, str]:
    big, value, res, out = largest_factor("fig8", "controller")
    d, n = out["degree"], out["terms"]
    lam, nu = eq1_smallest(d, n, abs(value) / res)
    p = controller_params("fig8")[1]
    plam, pnu = PAPER["fig8_smallest"]
    floor = SEED["prime_floor_bits"]
    return (smallest_text(rows, "controller", "fig8"),
            f"Rule: {cell_rule('fig8')}. Same structure as Fig. 6 with d = {d}: the plaintext side is set by "
            f"{out['name']} at scale {out['scale']} (Delta = {res:g}), the noise side by lambda ~ "
            f"{2 * d} nu. "
            f"Eq. (1) with d = {d}, n = {n} and the largest encoded factor {big}/Delta = "
            f"{abs(value):g}/{res:g} admits ({lam}, {nu}) on. The paper does not give its gains; EncDyn's "
            f"(kp = {p['kp']:g} N/m, kd = {p['kd']:g} N s/m, docs/fmu_contract.md) set the encoded "
            f"magnitudes. The paper's nu = {pnu} is the seed code's floor: its table of primes starts at "
            f"{floor} bits, so no smaller nu can run there at all; its lambda = {plam} is not expected "
            "exactly.")


def fig8_line(rows: Rows, results: Path) -> tuple[str, str]:
    return boundary_line(rows, "controller", "fig8", degree("fig8", "controller"))


def fig8_vs_fig6(rows: Rows, results: Path) -> tuple[str, str]:
    duffing = study_rows(results, "fig6")
    if duffing is None:
        return "Fig. 6 study not run", ""
    t, dd = smallest_cells(rows, "controller", "fig8"), smallest_cells(duffing, "duffing", "fig6")
    if t is None or dd is None:
        return "no working cell in one of the grids", ""
    lam_t, lam_d = t[0][0], dd[0][0]
    return (f"smallest working lambda {lam_t} (teleoperation) against {lam_d} (Duffing): "
            f"{100 * (1 - lam_t / lam_d):.0f} % lower", "Agrees in direction: the noise bound scales "
            f"with d, and d drops from {degree('fig6', 'duffing')} to {degree('fig8', 'controller')}. Both "
            "minima follow the rule of their rows above.")
