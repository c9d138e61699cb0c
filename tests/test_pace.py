"""Which links of the pace ring a mosaik run needs (orchestrator.distributed.engine.fewest_shifts):
one is left out only where the graph's own connections bind the two sites as tightly, through
at most one time-shifted connection."""

from __future__ import annotations

from orchestrator.distributed.engine import fewest_shifts

# teleop_split: each plant's site feeds the evaluator directly and gets its torque time-shifted
GAUSS_SEIDEL = {("local", "cloud"): 0, ("cloud", "local"): 1, ("remote", "cloud"): 0, ("cloud", "remote"): 1}
JACOBI = dict.fromkeys(GAUSS_SEIDEL, 1)  # every connection time-shifted


def test_the_split_teleoperation_under_gauss_seidel_needs_no_pace_link():
    ring = [("local", "remote"), ("remote", "cloud"), ("cloud", "local")]
    assert [fewest_shifts(GAUSS_SEIDEL, a, b) for a, b in ring] == [1, 0, 1]


def test_under_jacobi_only_the_link_between_the_two_plant_sites_is_needed():
    ring = [("local", "remote"), ("remote", "cloud"), ("cloud", "local")]
    assert [fewest_shifts(JACOBI, a, b) for a, b in ring] == [2, 1, 1]


def test_unconnected_sites_need_their_link():
    assert fewest_shifts({}, "a", "b") == float("inf")
    assert fewest_shifts({("a", "b"): 1}, "b", "a") == float("inf")  # a connection has a direction
