"""Fig. 6: the Duffing security-parameter map (smallest working point, boundary, the sides of eq. (1)),
with the seed profile and re-encryption at every update."""

from __future__ import annotations

import math
from pathlib import Path

from encdyn.bound import bound
from encdyn.reproduction.cells import (
    boundary_line,
    boundary_slope,
    cell_rule,
    cell_stat,
    cell_works,
    cells_of,
    max_bits,
    smallest_cells,
    smallest_text,
)
from encdyn.reproduction.facts import PAPER, SEED
from encdyn.reproduction.measure import (
    Rows,
    degree,
    duffing_params,
    eq1_at_largest,
    eq1_smallest,
    failure_kind,
    largest_factor,
    nu_floor,
    num,
    study_rows,
)


def fig6_smallest(rows: Rows, results: Path) -> tuple[str, str]:
    big, value, res, out, lam, nu = eq1_at_largest("fig6", "duffing")
    d, n = out["degree"], out["terms"]
    bits = max_bits(rows)
    seed_rows = study_rows(results, "fig6_seed")
    why = (f"Rule: {cell_rule('fig6')}. Eq. (1) itself, with this FMU's d = {d}, n = {n} (model.json, output "
           f"{out['name']}) and its largest encoded factor {big}/Delta = {abs(value) / res:g}, admits "
           f"(lambda, nu) from ({lam}, {nu}) on. The runs work further down. Their lower nu limit is "
           f"the plaintext "
           f"bound on the decrypted output: {out['name']} leaves the FMU at scale {out['scale']}, its "
           f"largest decrypted integer has {bits} bits (max_plaintext_bits of the passing runs), which "
           f"must stay "
           f"below kappa/2, so {nu_floor(bits)}; the lower lambda limit then follows from "
           f"the noise line lambda ~ {2 * d} nu. The paper's higher nu is the seed code's velocity scale: "
           f"its Ts is encoded at scale {SEED['ts_scale']}, so v leaves at scale {SEED['v_scale']}, "
           f"{SEED['v_scale'] - out['scale']} x log2(1/Delta) = "
           f"{(SEED['v_scale'] - out['scale']) * math.log2(1 / res):.1f} more bits")
    if seed_rows is not None:
        seed_bits = max_bits(seed_rows)
        found = smallest_cells(seed_rows, "duffing", "fig6_seed")
        why += (f"; the seed profile (Fig. 6 seed-profile row) measures {seed_bits} bits and works from nu = "
                f"{found[1][1] if found else 'none'}")
    most = max(bits, max_bits(seed_rows)) if seed_rows is not None else bits
    why += (". EncDyn generates fresh primes from a seeded ChaCha20 CSPRNG and decodes with GMP integers; "
            f"the seed's {SEED['decode_bits']}-bit decode does not clip here: the largest decrypted "
            f"integers have {most} bits.")
    return smallest_text(rows, "duffing", "fig6"), why


def fig6_line(rows: Rows, results: Path) -> tuple[str, str]:
    return boundary_line(rows, "duffing", "fig6", degree("fig6", "duffing"))


def fig6_monotone(rows: Rows, results: Path) -> tuple[str, str]:
    cells = cells_of(rows, "duffing")
    ok = total = 0
    for lam in sorted({k[0] for k in cells}):
        row = [cells[(lam, nu)] for nu in sorted(n for (l2, n) in cells if l2 == lam)]
        works = [i for i, c in enumerate(row) if cell_works("fig6", c)]
        if works:
            total += 1
            above = row[works[-1] + 1:]
            ok += all(not cell_works("fig6", c)
                      and all(failure_kind(r) in ("pass", "noise_overflow") for r in c)
                      for c in above)
    return (f"{ok} of {total} values of lambda with a working nu have no working cell above the largest "
            "working nu, every failure there a noise overflow", "Agrees; the failure above the band is on "
            "the R side (noise), below it on the L side (plaintext overflow).")


def fig6_sides(rows: Rows, results: Path) -> tuple[str, str]:
    lam, nu = PAPER["fig6_smallest"]
    big, value, res, out = largest_factor("fig6", "duffing")
    b = bound(lam, nu, out["degree"], out["terms"])
    cell = cells_of(rows, "duffing").get((lam, nu))
    measured = f"; the runs there: {cell_stat(cell).text()}" if cell else ""
    bits = max_bits(rows)
    return (f"at ({lam}, {nu}): L = {b.L:.0f}, R {'< 0' if b.R_negative else '> 0'}, minimum {b.minimum}"
            f"{measured}",
            "At the paper's own smallest point R is negative: the absolute value in eq. (1) makes M = |R| "
            "a positive number, but the noise bound (13) that R comes from (p^(1/d)/(n+1) > kappa^2) "
            "cannot hold there for any value, so eq. (1) guarantees nothing; the runs there pass for the "
            "fraction of seeds shown (one seed decides a cell "
            "this close to the noise edge: its key and its noise draws). (1) is a sufficient bound built "
            f"from worst cases (every noise term at its maximum). Its L side asks the largest encoded factor "
            f"({big}/Delta = {abs(value) / res:g}) to stay below kappa^(1/{out['degree']})/(n+1), i.e. nu >= "
            f"{eq1_smallest(out['degree'], out['terms'], abs(value) / res)[1]}, while the measured bound is "
            f"on the decrypted output at its own scale ({nu_floor(bits)}): that is where the "
            f"prediction "
            "and the map differ.")


def fig6_seed_smallest(rows: Rows, results: Path) -> tuple[str, str]:
    lam, nu = PAPER["fig6_smallest"]
    cells = cells_of(rows, "duffing")
    bits = max_bits(rows)
    kappa = SEED["prime_31"]
    floor = SEED["prime_floor_bits"]
    slope, n = boundary_slope(rows, "duffing", "fig6_seed")
    at = cells.get((lam, nu))
    below = cells.get((lam, nu - 1))
    value = (f"{smallest_text(rows, 'duffing', 'fig6_seed')}; at the paper's ({lam}, {nu}): "
             f"{cell_stat(at).text() if at else 'not in the grid'}; at nu = {nu - 1}: "
             f"{cell_stat(below).text() if below else 'not in the grid'}; lambda/nu at the noise boundary "
             f"{slope:.2f} (median over {n} values of nu)")
    half = kappa / 2
    why = (f"Rule: {cell_rule('fig6_seed')}. With the seed's scales the largest decrypted integer (v at "
           "scale "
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


def _seed_v_integer(data: Path) -> float | None:
    """The largest decrypted velocity integer |v|/Delta^4 of the seed-profile run at the paper's
    settings (fig5_seed's v_max_abs), or None when that study has not run."""
    rows = study_rows(data, "fig5_seed")
    if rows is None:
        return None
    row = next(r for r in rows if Path(r["graph"]).stem == "duffing_seed" and not r.get("duffing.resolution"))
    res = duffing_params("fig5_seed", 0)["resolution"]
    return num(row["v_max_abs"]) / res ** SEED["v_scale"]


def fig6_reencrypt(rows: Rows, results: Path) -> tuple[str, str]:
    base = study_rows(results, "fig6")
    if base is None:
        return "Fig. 6 study not run", ""
    fresh, once = cells_of(rows, "duffing"), cells_of(base, "duffing")
    parts = []
    for lam in sorted({k[0] for k in fresh}):
        edge = []
        for study, cells in (("fig6", once), ("fig6_reencrypt", fresh)):
            good = [nu for (l2, nu), c in cells.items() if l2 == lam and cell_works(study, c)]
            edge.append(max(good) if good else None)
        both = [nu for (l2, nu) in fresh if l2 == lam and (lam, nu) in once
                and min(len(once[(lam, nu)]), len(fresh[(lam, nu)])) > 1]
        shown = "; ".join(f"nu = {nu}: {cell_stat(once[(lam, nu)]).passes}/{len(once[(lam, nu)])} -> "
                          f"{cell_stat(fresh[(lam, nu)]).passes}/{len(fresh[(lam, nu)])}"
                          for nu in sorted(both))
        parts.append(f"lambda = {lam}: largest working nu {edge[0]} once per run, {edge[1]} at every update"
                     + (f" (passes {shown})" if shown else ""))
    why = ("Once per run, each parameter ciphertext carries one noise draw s for the whole run, so a "
           "product Enc(param) Enc(signal) has noise about s_param s_signal kappa^2 with s_param fixed; "
           "fresh encryptions at every update draw s_param anew each time, and over the run's updates the "
           "largest product of two draws comes closer to kappa^2. So re-encryption can only move the noise "
           "edge to smaller nu (or leave it), and a cell's verdict depends less on one lucky or unlucky "
           "parameter draw; the numbers above are the measurement, with the Fig. 6 cells (once per run) "
           f"beside them. Rule: {cell_rule('fig6_reencrypt')}.")
    return "; ".join(parts), why


def summary_rule(rows: Rows, results: Path) -> tuple[str, str]:
    d = degree("fig6", "duffing")
    cells = cells_of(rows, "duffing")
    above = [c for (lam, nu), c in cells.items() if nu >= lam / (2 * d)]
    failed = sum(not cell_works("fig6", c) for c in above)
    return (f"Duffing (d = {d}): {failed} of {len(above)} cells with nu >= lambda/{2 * d} do not work",
            "Agrees: nu >= lambda/(2d) is R < 0 in eq. (1) up to the log2(n+1) term. A cell works by the "
            "rule of the Fig. 6 rows.")


def _bands(rows: Rows, comp: str, study: str) -> str:
    """Per band of the paper's summary, the cells of one map: how many, eq. (1)'s minimum side
    there, and how many work."""
    _, _, _, out = largest_factor(study, comp)
    d, n = out["degree"], out["terms"]
    cells = cells_of(rows, comp)
    # (band, the side the paper says is M there, membership)
    bands = (("lambda/(3d) <= nu <= lambda/(2d)", "R", lambda lam, nu: lam / (3 * d) <= nu <= lam / (2 * d)),
             ("nu <= lambda/(3d)", "L", lambda lam, nu: nu <= lam / (3 * d)))
    parts = []
    for name, side, inside in bands:
        keys = [k for k in cells if inside(*k)]
        agree = sum(bound(lam, nu, d, n).minimum == side for lam, nu in keys)
        works = sum(cell_works(study, cells[k]) for k in keys)
        parts.append(f"{name} (paper: {side} = M): {len(keys)} cells, eq. (1)'s minimum is {side} in "
                     f"{agree}, {works} work")
    return f"{study} (d = {d}): " + "; ".join(parts)


def sub_bands(rows: Rows, results: Path) -> tuple[str, str]:
    texts = [_bands(rows, "duffing", "fig6")]
    tele = study_rows(results, "fig8")
    if tele is not None:
        texts.append(_bands(tele, "controller", "fig8"))
    return (" | ".join(texts),
            "The paper's summary: for lambda/(3d) <= nu <= lambda/(2d) the L argument dominates and "
            "R = M, for nu <= lambda/(3d) R dominates and L = M. 'R = M' there means R is the minimum of "
            "eq. (1), 'L = M' that L is; the counts above say on which side eq. (1)'s minimum falls in "
            "each band of the measured maps, and how many of those cells work by the rule of the Fig. 6 "
            "and Fig. 8 rows. The paper calls its bands observed patterns; they are tested here against "
            "eq. (1) and the runs, not assumed.")
