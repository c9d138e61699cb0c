"""Fig. 8: the teleoperation controller's security-parameter map, against Fig. 6."""

from __future__ import annotations

import itertools
from pathlib import Path

from encdyn.reproduction.cells import (
    boundary_line,
    boundary_slope,
    cell_rule,
    cell_stat,
    cell_works,
    cells_of,
    smallest_cells,
    smallest_text,
)
from encdyn.reproduction.facts import PAPER, SEED, SEED_TELEOP
from encdyn.reproduction.measure import (
    Rows,
    controller_params,
    degree,
    eq1_at_largest,
    failure_kind,
    num,
    passed,
    study_rows,
)


def fig8_smallest(rows: Rows, results: Path) -> tuple[str, str]:
    big, value, res, out, lam, nu = eq1_at_largest("fig8", "controller")
    d, n = out["degree"], out["terms"]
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
            f"magnitudes (the seed's own are in its binary Simulink files). Why the paper's map starts at "
            f"({plam}, {pnu}) is measured with the seed's controller and its {floor}-bit floor in the "
            "seed-profile row below.")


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


def fig8_seed(rows: Rows, results: Path) -> tuple[str, str]:
    """Fig. 8 with the seed's teleoperation controller: where the map starts, against (125, 31)."""
    plam, pnu = PAPER["fig8_smallest"]
    floor = SEED_TELEOP["prime_floor_bits"]
    cells = cells_of(rows, "controller")
    lams = sorted({lam for lam, _ in cells})
    step = min(b - a for a, b in itertools.pairwise(lams)) if len(lams) > 1 else 0
    below = sorted({failure_kind(r) for (lam, nu), c in cells.items() if nu < floor for r in c})
    at_floor = "; ".join(f"{lam}: {cell_stat(cells[(lam, floor)]).text()}" for lam in lams
                         if (lam, floor) in cells and abs(lam - plam) <= 2 * step)
    found = smallest_cells(rows, "controller", "fig8_seed")
    slope, n = boundary_slope(rows, "controller", "fig8_seed")
    value = (f"{smallest_text(rows, 'controller', 'fig8_seed')}; below nu = {floor}: "
             f"{', '.join(below) or 'no cell'} (refused); at nu = {floor}, lambda {at_floor}; lambda/nu at "
             f"the noise boundary {slope:.2f} (median over {n} values of nu)")
    d = degree("fig8", "controller")
    if found is None:
        return value, f"Rule: {cell_rule('fig8_seed')}. No cell works, so the reading cannot be checked."
    ours = smallest_cells(study_rows(results, "fig8") or [], "controller", "fig8")
    start_nu = found[1][1]
    lam = min(k for k, c in cells.items() if k[1] == start_nu and cell_works("fig8_seed", c))[0]
    reading = ("supports" if start_nu == pnu and abs(lam - plam) <= step else "does not support")
    why = (f"Rule: {cell_rule('fig8_seed')}. With the seed's controller (seedProfile: the mass gains "
           "added in ciphertext, 7 monomials per force; seedSignDefect; its saturating 32-bit decode) the "
           f"FMU refuses nu < {floor}, as the seed's table of primes has none, so the map can start no "
           f"lower than nu = {floor}; it starts at nu = {start_nu}. There its smallest working lambda is "
           f"{lam}, in a grid of lambda steps of {step}: the noise line lambda ~ {2 * d} nu of a "
           f"degree-{d} update puts it near {slope:.2f} x {start_nu} = {slope * start_nu:.0f}. "
           + (f"EncDyn's own controller works from nu = {ours[1][1]} (Fig. 8 row), so the floor, not the "
              "plaintext side, sets the seed's smallest nu. " if ours else "")
           + f"This {reading} the reading of the paper's ({plam}, {pnu}) as the {floor}-bit floor "
           f"combined with the noise line (agreement within one grid step of {step} in lambda and "
           "exactly in nu is what 'supports' requires).")
    return value, why


def teleop_seed_workspace(rows: Rows, results: Path) -> tuple[str, str]:
    r = rows[0]
    lam, rho, rho_prime = SEED_TELEOP["key"]
    how = "works" if passed(r) else f"fails: {failure_kind(r)}"
    return (f"{how}: {num(r['error_l2_percent']):.2f} % L2 error against the monolithic loop with the same "
            f"controller, {r['overflow_total'] or 0} overflow events",
            f"The seed's FMU run (lambda = {lam}, rho = {rho}, rho_ = {rho_prime}, so nu = "
            f"{rho_prime - rho}; Delta = {SEED_TELEOP['resolution']:g}; {SEED_TELEOP['stop_s']:g} s at "
            f"{1000 * SEED_TELEOP['step_s']:g} ms) with its controller, EncDyn's plants, gains and masses. "
            f"Its key is {lam - PAPER['fig8_smallest'][0]} bits of lambda and "
            f"{rho_prime - rho - PAPER['fig8_smallest'][1]} of nu from the paper's smallest Fig. 8 point.")
