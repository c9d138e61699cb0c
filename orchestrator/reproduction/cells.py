"""Figs. 6, 8 (and the summary rule): a lambda x nu map replicated over seeds, read as cells, each
working or not by its study's Wilson rule; the noise boundary and the prediction's agreement."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from encdyn.reproduction.facts import spec
from encdyn.reproduction.measure import (
    Rows,
    extras,
    failure_kind,
    num,
    passed,
)
from encdyn.sweep import replicate

Cells = dict[tuple[int, int], Rows]


def cells_of(rows: Rows, comp: str) -> Cells:
    out: Cells = {}
    for r in rows:
        out.setdefault((int(num(r[f"{comp}.lambda"])), int(num(r[f"{comp}.nu"]))), []).append(r)
    return out


def cell_stat(cell: Rows) -> replicate.CellStat:
    return replicate.stat(passed(r) for r in cell)


def cell_works(study: str, cell: Rows) -> bool:
    """A cell with its study's full count of seeds works when its lower Wilson bound reaches the
    spec's level; a cell off the edge (fewer seeds, all agreeing with its neighbours) keeps the
    common verdict of its seeds; without replication a cell works when its run passes."""
    rep = spec(study).replicate
    st = cell_stat(cell)
    if rep is None or st.runs < rep.seeds:
        return st.passes == st.runs
    return st.works(rep.level)


def cell_rule(study: str) -> str:
    rep = spec(study).replicate
    if rep is None:
        return "one seed per cell"
    k = next(k for k in range(rep.seeds + 1) if replicate.wilson(k, rep.seeds)[0] >= rep.level) \
        if replicate.wilson(rep.seeds, rep.seeds)[0] >= rep.level else None
    need = f"{k} of {rep.seeds} seeds passing" if k is not None else f"more than {rep.seeds} seeds"
    return (f"a cell works when the lower bound of its 95 % Wilson interval is >= {rep.level:g} ({need}); a "
            f"cell off the edge ({rep.first} seed(s), agreeing with its neighbours) when its seeds pass")


def smallest_cells(rows: Rows, comp: str, study: str) -> tuple[tuple[int, int], tuple[int, int]] | None:
    cells = cells_of(rows, comp)
    good = [k for k, c in cells.items() if cell_works(study, c)]
    if not good:
        return None
    return min(good), min(good, key=lambda k: (k[1], k[0]))


def smallest_text(rows: Rows, comp: str, study: str) -> str:
    found = smallest_cells(rows, comp, study)
    if found is None:
        return "no working cell in the grid"
    cells = cells_of(rows, comp)
    lam, nu = found
    any_pass = min((k for k, c in cells.items() if cell_stat(c).passes), default=None)
    out = (f"smallest lambda that works: {lam[0]} at nu = {lam[1]}, {cell_stat(cells[lam]).text()}; "
           "smallest nu: "
           f"{nu[1]} at lambda = {nu[0]}, {cell_stat(cells[nu]).text()}")
    if any_pass is not None and any_pass < lam:
        out += (f"; a seed passes from lambda = {any_pass[0]} on (nu = {any_pass[1]}: "
                f"{cell_stat(cells[any_pass]).text()})")
    return out


def boundary_slope(rows: Rows, comp: str, study: str) -> tuple[float, int]:
    """lambda/nu along the noise boundary: for each nu, the smallest lambda from which on every
    cell works, when a cell below it fails by noise overflow."""
    cells = cells_of(rows, comp)
    lams = sorted({k[0] for k in cells})
    ratios = []
    for nu in sorted({k[1] for k in cells}):
        column = [(lam, cells[(lam, nu)]) for lam in lams if (lam, nu) in cells]
        works = [cell_works(study, c) for _, c in column]
        if not works[-1]:
            continue
        first = len(works) - next(i for i, w in enumerate(reversed(works)) if not w) if not all(works) else 0
        noisy = any(failure_kind(r) == "noise_overflow" for _, c in column[:first] for r in c)
        if first and noisy:
            ratios.append(column[first][0] / nu)
    ratios.sort()
    return (ratios[len(ratios) // 2] if ratios else float("nan")), len(ratios)


def boundary_line(rows: Rows, comp: str, study: str, d: int) -> tuple[str, str]:
    slope, n = boundary_slope(rows, comp, study)
    return (f"lambda/nu at the noise boundary: {slope:.2f} (median over {n} values of nu)",
            f"The boundary is the sign change of R in eq. (1): R > 0 iff (lambda-1)/d - log2(n+1) > "
            f"2(nu-1), i.e. lambda ~ {2 * d} nu: a degree-{d} product of fresh ciphertexts carries noise "
            f"~ kappa^{2 * d} = 2^({2 * d} nu), which must stay below p/2 = 2^(lambda-2). Per nu the "
            f"boundary is the smallest lambda from which on every cell works ({cell_rule(study)}).")


def max_bits(rows: Rows) -> int:
    return max(int(num(r["max_plaintext_bits"])) for r in rows if passed(r) and r.get("max_plaintext_bits"))


def agreement(data: Path, study: str) -> str:
    pred = extras(data, study).get("prediction") or {}
    parts = []
    for method, label in (("eq1", "eq. (1)"), ("bounds", "the decryption bounds")):
        got = pred.get(method) or {}
        if got.get("agreement") is not None:
            parts.append(f"{label}: {100 * got['agreement']:.0f} % of {got['points']} runs")
    return "; ".join(parts) or "no prediction recorded"


def prediction(study: str) -> Callable[[Rows, Path], tuple[str, str]]:
    def measure(rows: Rows, results: Path) -> tuple[str, str]:
        del rows  # the shares are computed by the sweep (its sweep.json), over the same rows
        return (agreement(results, study),
                "Predicted from one plaintext run and each FMU's annotated degree, scale and terms, "
                "without running the grid. Eq. (1) bounds every encrypted factor at scale 1 by M: it is "
                "sufficient, not necessary, so it calls failures where the runs work (its L side asks "
                "for more bits of nu than the decrypted output needs). The decryption bounds compare each "
                "output at its own scale with kappa/2 and its noise (at most terms x 2^(2 d nu)) with "
                "p/2; both miss failures that are not overflows (error above tolerance).")

    return measure
