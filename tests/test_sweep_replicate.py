"""Seed replication: the Wilson interval against hand-computed values, the edge cells of a
synthetic map, and the two waves of an adaptive sweep (which points run)."""

from __future__ import annotations

import json
import os

import pytest
from sweep_helpers import LOG_ENV, calls, make_spec

from encdyn import heatmaps
from encdyn.cli import main
from encdyn.sweep import engine, grid, replicate, table

FAKE = f"{__name__}:seeded_point"


def test_wilson_against_hand_computed_values():
    # k = 7, n = 8, z = 1.96: p = .875, z^2/n = .4802; centre = (.875 + .2401) / 1.4802 = .75348,
    # half = 1.96 / 1.4802 * sqrt(.875 * .125 / 8 + .4802 / 32) = 1.32415 * .17068 = .22601
    lo, hi = replicate.wilson(7, 8)
    assert lo == pytest.approx(0.5291, abs=1e-4) and hi == pytest.approx(0.9776, abs=1e-4)
    # all pass: the lower bound is n / (n + z^2) = 20 / 23.8415 = .83887, the upper bound 1
    lo, hi = replicate.wilson(20, 20)
    assert lo == pytest.approx(20 / (20 + replicate.Z95**2), rel=1e-12) and hi == 1.0
    assert lo == pytest.approx(0.8389, abs=1e-4)
    # none pass: [0, z^2 / (n + z^2)]
    assert replicate.wilson(0, 10) == pytest.approx((0.0, 3.8415 / 13.8415), abs=1e-4)
    # k = 1, n = 2: z^2/n = 1.9208, centre (.5 + .9604) / 2.9208 = .5,
    # half = 1.96 / 2.9208 * sqrt(.25 / 2 + 1.9208 / 8) = .67105 * .60424 = .40548
    assert replicate.wilson(1, 2) == pytest.approx((0.0945, 0.9055), abs=1e-4)
    with pytest.raises(ValueError):
        replicate.wilson(3, 2)


def test_min_seeds_for_an_all_pass_lower_bound():
    # n / (n + 3.8415) >= .9 needs n >= 34.57; >= .8 needs n >= 15.37
    assert replicate.min_seeds(0.9) == 35 and replicate.min_seeds(0.8) == 16
    assert replicate.wilson(35, 35)[0] >= 0.9 > replicate.wilson(34, 34)[0]


def test_edge_cells_of_a_synthetic_map():
    # pass where x + y <= 3 on a 5 x 5 grid, except (1, 1), whose first seeds disagree
    results = {("g", (x, y)): [x + y <= 3] for x in range(5) for y in range(5)}
    results[("g", (1, 1))] = [True, False]
    results[("other", (0, 0))] = [False]  # another variant: never a neighbour of "g"'s cells
    edges = replicate.edge_cells(results)
    boundary = {("g", (x, y)) for x in range(5) for y in range(5) if x + y in (3, 4)}
    assert edges == boundary | {("g", (1, 1))} | {("g", (0, 1)), ("g", (1, 0)), ("g", (1, 2)), ("g", (2, 1))}


def seeded_point(task):
    """Pass iff lambda >= 6 nu; at (lambda, nu) = (60, 10) only the odd seeds pass."""
    o = task.overrides
    with open(os.environ[LOG_ENV], "a") as f:
        f.write(f"{os.getpid()} {task.id}\n")
    lam, nu, seed = o["c.lambda"], o["c.rhoPrime"] - 1, o["c.seed"]
    ok = bool(seed % 2) if (lam, nu) == (60, 10) else lam >= 6 * nu
    return {"pass": ok, "failure": None if ok else "noise_overflow"}


def _spec(d, first):
    return make_spec(d, point_function=FAKE,
                     grid={"c.lambda": [40, 50, 60, 70, 80], "c.nu": [6, 8, 10, 12, 14]},
                     replicate={"param": "c.seed", "seeds": 6, "first": first},
                     plot={"x": "c.nu", "y": "c.lambda"})


def _cell(row):
    return int(row["c.lambda"]), int(row["c.nu"])


def test_adaptive_sweep_gives_the_full_count_only_to_edge_cells(sweep_dir):
    out = sweep_dir / "out"
    outcome = engine.run_sweep(_spec(sweep_dir, 1), out, workers=2, progress=False)
    rows = table.read(out / "results.csv")
    counts: dict[tuple[int, int], int] = {}
    for r in rows:
        counts[_cell(r)] = counts.get(_cell(r), 0) + 1
    # seed 1 passes at (60, 10) like lambda >= 6 nu would not: the edge of the first wave is the
    # cells next to the line lambda = 6 nu and (60, 10) with its neighbours
    passed = {(lam, nu): lam >= 6 * nu or (lam, nu) == (60, 10) for lam in (40, 50, 60, 70, 80)
              for nu in (6, 8, 10, 12, 14)}
    lams, nus = (40, 50, 60, 70, 80), (6, 8, 10, 12, 14)

    def neighbours(lam, nu):
        i, j = lams.index(lam), nus.index(nu)
        for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)):
            if 0 <= a < 5 and 0 <= b < 5:
                yield lams[a], nus[b]

    edge = {c for c in passed if any(passed[n] != passed[c] for n in neighbours(*c))}
    assert {c for c, n in counts.items() if n == 6} == edge
    assert {c for c, n in counts.items() if n == 1} == set(passed) - edge
    assert outcome.ran == len(rows) == 6 * len(edge) + 25 - len(edge)
    at = [r for r in rows if _cell(r) == (60, 10)]
    assert sorted(r["pass"] for r in at) == ["false"] * 3 + ["true"] * 3
    heatmaps.plot_sweep(_spec(sweep_dir, 1), engine.finished_rows(_spec(sweep_dir, 1), out), out)
    assert (out / "figures" / "s-passprob.png").stat().st_size > 0
    # the map marks exactly the single-seed cells (off the edge) as one draw
    by_cell: dict[tuple[float, float], list] = {}
    for r in rows:
        by_cell.setdefault((float(r["c.nu"]), float(r["c.lambda"])), []).append(r)
    marked = {(int(y), int(x)) for x, y in heatmaps.single_draw_cells(by_cell, 6)}
    assert marked == set(passed) - edge
    # a resumed sweep runs nothing more, in either wave
    before = len(calls(sweep_dir))
    again = engine.run_sweep(_spec(sweep_dir, 1), out, workers=2, progress=False, resume=True)
    assert again.ran == 0 and len(calls(sweep_dir)) == before


def test_the_command_says_what_each_wave_runs(sweep_dir, capsys):
    path = sweep_dir / "s.json"
    path.write_text(json.dumps({"graph": "g.json", "point_function": FAKE, "timeout": 5,
                                "grid": {"c.lambda": [40, 50, 60, 70, 80], "c.nu": [6, 8, 10, 12, 14]},
                                "replicate": {"param": "c.seed", "seeds": 6, "first": 1}}))
    assert main(["sweep", str(path), "--out", str(sweep_dir / "out"), "--workers", "2", "--quiet"]) == 0
    rows = table.read(sweep_dir / "out" / "results.csv")
    edge = sum(1 for c in {_cell(r) for r in rows} if sum(_cell(r) == c for r in rows) == 6)
    assert edge > 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[:2] == [
        "sweep s: 25 points (seed 1 of every cell; the edge cells' other seeds follow), 0 already "
        "finished, on 2 local worker(s)",
        f"sweep s: the {edge} edge cells over seeds 1-6: {6 * edge} points, {edge} already finished"]


def test_first_seeds_that_disagree_make_an_edge_cell(sweep_dir):
    out = sweep_dir / "out"
    engine.run_sweep(_spec(sweep_dir, 2), out, workers=2, progress=False)
    counts: dict[tuple[int, int], int] = {}
    for r in table.read(out / "results.csv"):
        counts[_cell(r)] = counts.get(_cell(r), 0) + 1
    assert counts[(60, 10)] == 6  # seeds 1 and 2 disagree there
    assert counts[(80, 6)] == counts[(40, 14)] == 2  # far from the edge: the first two seeds only


def test_replicated_points_have_their_seed_in_the_table_and_ids(sweep_dir):
    spec = _spec(sweep_dir, 6)
    points = grid.expand(spec)
    assert len(points) == 25 * 6 and len({p.id for p in points}) == len(points)
    assert sorted({p.params["c.seed"] for p in points}) == [1, 2, 3, 4, 5, 6]
    assert "c.seed" in engine.columns(spec) and "c.seed" not in spec.axes


@pytest.mark.parametrize("rep, message", [
    ({"param": "c.seed"}, "key 'replicate'"),
    ({"param": "c.seed", "seeds": 0}, "key 'replicate.seeds': expected an integer in [1, 1000]"),
    ({"param": "c.seed", "seeds": 5, "first": 6}, "key 'replicate.first': expected an integer in [1, 5]"),
    ({"param": "c.seed", "seeds": 5, "level": 1.0}, "key 'replicate.level'"),
    ({"param": "c.lambda", "seeds": 5}, "key 'replicate.param'"),
])
def test_replicate_errors_exit_2(sweep_dir, capsys, rep, message):
    path = sweep_dir / "bad.json"
    path.write_text(json.dumps({"graph": "g.json", "point_function": FAKE,
                                "grid": {"c.lambda": [40]}, "replicate": rep}))
    assert main(["sweep", str(path), "--out", str(sweep_dir / "out"), "--quiet"]) == 2
    assert message in capsys.readouterr().err
