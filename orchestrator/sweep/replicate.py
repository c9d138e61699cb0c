"""Seed replication: a cell (a point without its seed) runs over several seeds, its pass
fraction gets a 95 % Wilson interval, and adaptive replication gives the full count of seeds
only to the cells at the pass/fail edge.

A cell's verdict under one seed is one random draw (its key and its noise), so near the edge a
single-seed map says little. Running every cell over N seeds costs N times the map; the edge is
a thin band, so the first `first` seeds run everywhere and the remaining ones only where the
first seeds disagree among themselves or with a neighbouring cell (one grid step along one
axis). One round: a cell whose first seeds agree with all its neighbours keeps `first` seeds.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # spec.py imports Replication from here
    from encdyn.sweep.grid import Point
    from encdyn.sweep.row import Row
    from encdyn.sweep.spec import SweepSpec

# z of a two-sided 95 % interval: the 0.975 quantile of the standard normal
Z95 = 1.959963984540054

# A cell's place: (what is not a grid axis, the indices along the grid axes).
Coord = tuple[Hashable, tuple[int, ...]]


@dataclass(frozen=True)
class Replication:
    param: str  # the FMU parameter that takes the seed values 1..seeds ("duffing.seed")
    seeds: int  # seeds of an edge cell
    first: int  # seeds of every cell
    level: float  # a cell works when the lower bound of its Wilson interval reaches this

    @property
    def values(self) -> tuple[int, ...]:
        return tuple(range(1, self.seeds + 1))


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of k successes in n trials (n >= 1)."""
    if n < 1 or not 0 <= k <= n:
        raise ValueError(f"wilson: expected 0 <= k <= n and n >= 1, got k={k}, n={n}")
    p = k / n
    z2n = z * z / n
    centre = (p + z2n / 2) / (1 + z2n)
    half = z / (1 + z2n) * math.sqrt(p * (1 - p) / n + z2n / (4 * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def min_seeds(level: float, z: float = Z95) -> int:
    """The fewest seeds for which all-pass reaches a lower Wilson bound of `level`:
    n / (n + z^2) >= level."""
    return math.ceil(level * z * z / (1 - level) - 1e-12)


@dataclass(frozen=True)
class CellStat:
    passes: int
    runs: int

    @property
    def interval(self) -> tuple[float, float]:
        return wilson(self.passes, self.runs)

    def works(self, level: float) -> bool:
        return self.interval[0] >= level

    def text(self) -> str:
        lo, hi = self.interval
        return f"{self.passes}/{self.runs} (95 % Wilson [{lo:.2f}, {hi:.2f}])"


def stat(passes: Iterable[bool]) -> CellStat:
    got = list(passes)
    return CellStat(sum(got), len(got))


def edge_cells(results: Mapping[Coord, list[bool]]) -> set[Coord]:
    """The cells whose results disagree among themselves, or whose common verdict differs from
    a neighbour's (same non-grid part, one index apart along one grid axis)."""

    def state(got: list[bool]) -> str:
        return "pass" if all(got) else "fail" if not any(got) else "mixed"

    states = {c: state(r) for c, r in results.items() if r}
    edges = set()
    for (rest, idx), s in states.items():
        if s == "mixed":
            edges.add((rest, idx))
            continue
        for axis in range(len(idx)):
            for d in (-1, 1):
                other = states.get((rest, (*idx[:axis], idx[axis] + d, *idx[axis + 1:])))
                if other is not None and other != s:
                    edges.add((rest, idx))
    return edges


def coord(spec: SweepSpec, point: Point) -> Coord:
    """The cell of a point: its identity without the seed, split into the part that is no grid
    axis and its indices along the grid axes (the neighbourhood of edge_cells)."""
    seed = spec.replicate.param if spec.replicate else None
    rest = tuple(sorted((k, repr(v)) for k, v in point.params.items() if k not in spec.grid and k != seed))
    idx = tuple(spec.grid[a].index(point.params[a]) for a in spec.grid)
    return (point.graph, point.algorithm, point.function, point.direction, rest), idx


def _seed(spec: SweepSpec, point: Point) -> int:
    assert spec.replicate is not None
    return int(point.params[spec.replicate.param])  # type: ignore[call-overload]


Done = Mapping[str, "Row"]  # finished rows by point id
Wave = Callable[[list["Point"], Done], Callable[["Point"], bool]]


def waves(spec: SweepSpec) -> list[Wave]:
    """The sweep's waves: each makes, from the spec's points and the rows finished so far, the
    test of which points it runs. Without adaptive replication one wave runs every point."""
    rep = spec.replicate
    if rep is None or rep.first == rep.seeds:
        return [lambda points, done: lambda p: True]

    def first(points: list[Point], done: Done) -> Callable[[Point], bool]:
        return lambda p: _seed(spec, p) <= rep.first

    def edge(points: list[Point], done: Done) -> Callable[[Point], bool]:
        results: dict[Coord, list[bool]] = {}
        for p in points:
            if _seed(spec, p) <= rep.first and p.id in done:
                results.setdefault(coord(spec, p), []).append(done[p.id].passed)
        edges = edge_cells(results)
        return lambda p: coord(spec, p) in edges

    return [first, edge]
