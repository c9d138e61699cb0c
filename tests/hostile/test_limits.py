"""The grid is counted before it is built (encdyn.sweep.grid.count): the count must be
the number of points expand() then builds, for every study of the paper and the examples."""

from __future__ import annotations

import pytest

from encdyn.paths import REPO_ROOT
from encdyn.sweep import grid
from encdyn.sweep import spec as specs

STUDIES = sorted((REPO_ROOT / "examples" / "studies").glob("*.toml"))


@pytest.mark.parametrize("path", STUDIES, ids=[p.stem for p in STUDIES])
def test_count_is_the_number_of_points_expand_builds(path):
    s = specs.load(path)
    assert grid.count(s) == len(grid.expand(s)) > 0


def test_a_grid_over_the_limit_is_refused_before_it_is_built(monkeypatch):
    s = specs.load(STUDIES[0])
    n = grid.count(s)
    monkeypatch.setenv("ENCDYN_MAX_GRID_POINTS", str(n - 1))
    with pytest.raises(Exception, match=rf"number of points of the grid: {n} is over the limit of {n - 1:,}"):
        grid.expand(s)
    monkeypatch.setenv("ENCDYN_MAX_GRID_POINTS", str(n))
    assert len(grid.expand(s)) == n
