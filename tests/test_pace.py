"""Which links of the pace ring a mosaik run needs (encdyn.distributed.engine.pace_needed):
one is left out only where the graph's own connections between sites bound the two sites as
the link would, both ways."""

from __future__ import annotations

from encdyn.distributed.engine import fewest_shifts, pace_needed

# teleop_split: each plant's site feeds the evaluator directly and gets its torque time-shifted
GAUSS_SEIDEL = {("local", "cloud"): 0, ("cloud", "local"): 1, ("remote", "cloud"): 0, ("cloud", "remote"): 1}
JACOBI = dict.fromkeys(GAUSS_SEIDEL, 1)  # every connection time-shifted
RING = [("local", "remote"), ("remote", "cloud"), ("cloud", "local")]


def test_the_split_teleoperation_under_gauss_seidel_needs_no_pace_link():
    assert [fewest_shifts(GAUSS_SEIDEL, a, b) for a, b in RING] == [1, 0, 1]
    assert [pace_needed(GAUSS_SEIDEL, a, b) for a, b in RING] == [False, False, False]


def test_under_jacobi_only_the_link_between_the_two_plant_sites_is_needed():
    assert [fewest_shifts(JACOBI, a, b) for a, b in RING] == [2, 1, 1]
    assert [pace_needed(JACOBI, a, b) for a, b in RING] == [True, False, False]


def test_a_path_one_way_only_does_not_replace_a_pace_link():
    # Gauss-Seidel in the order a, b, c: a -> c direct, c -> b a back edge (time-shifted). The
    # path a -> c -> b keeps b from running ahead of a, but nothing keeps a from running two
    # steps ahead of b (a review reproduced it on mosaik): the link a -> b stays
    shifts = {("a", "c"): 0, ("c", "b"): 1}
    assert fewest_shifts(shifts, "a", "b") == 1 and fewest_shifts(shifts, "b", "a") == float("inf")
    assert pace_needed(shifts, "a", "b")


def test_unconnected_sites_need_their_link():
    assert fewest_shifts({}, "a", "b") == float("inf") and pace_needed({}, "a", "b")
    assert fewest_shifts({("a", "b"): 1}, "b", "a") == float("inf")  # a connection has a direction
    assert not pace_needed({("a", "b"): 1}, "a", "b") and pace_needed({("a", "b"): 1}, "b", "a")
