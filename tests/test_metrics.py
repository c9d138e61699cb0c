"""Metrics against hand-computed numbers, and the pass/fail logic."""

from __future__ import annotations

import math

import numpy as np
import pytest

from encdyn import metrics
from encdyn.master import Trace

CRIT = {"error_percent": 5.0, "cycle_time_us": 60.0}


def test_l2_error_stacks_all_variables():
    y = {"a": np.array([1.0, 2.0]), "b": np.array([0.0, 1.0])}
    ref = {"a": np.array([1.0, 1.0]), "b": np.array([0.0, 2.0])}
    # diff (0, 1, 0, -1): norm sqrt(2); reference (1, 1, 0, 2): norm sqrt(6)
    assert metrics.l2_error_percent(y, ref) == pytest.approx(100 * math.sqrt(2 / 6), rel=1e-15)
    assert metrics.max_abs_errors(y, ref) == {"a": 1.0, "b": 1.0}


def test_l2_error_edge_cases():
    zero = {"a": np.zeros(3)}
    assert metrics.l2_error_percent(zero, zero) == 0.0
    assert metrics.l2_error_percent({"a": np.ones(3)}, zero) == math.inf
    assert metrics.l2_error_percent({"a": np.array([1.0, np.nan])}, {"a": np.ones(2)}) == math.inf
    assert metrics.max_abs_errors({"a": np.array([np.inf])}, {"a": np.ones(1)}) == {"a": math.inf}


def test_time_stats_in_microseconds():
    ns = [1000 * k for k in range(1, 101)]  # 1 .. 100 us
    s = metrics.time_stats_us(ns)
    assert s["median"] == pytest.approx(50.5)
    assert s["p99"] == pytest.approx(99.01)  # linear: 1 + 0.99 * 99
    assert s["max"] == 100.0
    assert metrics.time_stats_us([]) == {"median": None, "p99": None, "max": None}


def test_overflow_summary_sums_components_and_takes_largest_bits():
    final = {"a.overflowPlaintext": 2, "a.overflowNoise": 0, "a.maxPlaintextBits": 30, "a.maxNoiseBits": 100,
             "b.overflowPlaintext": 1, "b.overflowNoise": 4, "b.maxPlaintextBits": 41, "b.maxNoiseBits": 90,
             "b.x": 7.0}
    events, pt, noise = metrics.overflow_summary(final)
    assert events == {"plaintext": 3, "noise": 4, "total": 7}
    assert (pt, noise) == (41, 100)
    assert metrics.overflow_summary({}) == ({"plaintext": 0, "noise": 0, "total": 0}, None, None)


def test_unclassified_decryptions_sum_over_components():
    final = {"a.unclassifiedDecryptions": 40, "a.overflowNoise": 0, "b.unclassifiedDecryptions": 2,
             "b.x": 7.0, "c.overflowPlaintext": 0}
    assert metrics.unclassified_decryptions(final) == 42
    assert metrics.unclassified_decryptions({}) == 0


def test_the_first_overflow_in_time_is_the_failure_not_the_plaintext_kind():
    # a hand-built trace: noise overflows at t=0.2, the garbage state then overflows the
    # plaintext at t=0.3 and more often: the counters alone would name the plaintext kind
    trace = Trace(columns=[], times=[0.0, 0.1, 0.2, 0.3, 0.4],
                  first_positive={"osc.overflowNoise": 2, "osc.overflowPlaintext": 3})
    events = {"plaintext": 7, "noise": 2, "total": 9}
    first = metrics.first_overflow(trace.first_positive, trace.times)
    assert first == {"kind": "noise_overflow", "time": 0.2, "component": "osc"}
    assert metrics.verdict(0.1, events, 30.0, CRIT, False, first["kind"]) == (False, "noise_overflow")
    assert metrics.verdict(0.1, events, 30.0, CRIT) == (False, "plaintext_overflow")  # kind unknown
    assert metrics.first_overflow({}, trace.times) is None


@pytest.mark.parametrize("first_positive, expected", [
    # another component's plaintext overflow one point earlier comes first
    ({"a.overflowNoise": 2, "b.overflowPlaintext": 1}, ("plaintext_overflow", 0.1, "b")),
    # the same point: noise first (docs/graph.md), whatever the order found
    ({"a.overflowPlaintext": 1, "a.overflowNoise": 1}, ("noise_overflow", 0.1, "a")),
    # the same point and kind in two components: the first in the graph's order
    ({"b.overflowNoise": 3, "a.overflowNoise": 3}, ("noise_overflow", 0.3, "b")),
])
def test_first_overflow_ties(first_positive, expected):
    first = metrics.first_overflow(first_positive, [0.0, 0.1, 0.2, 0.3])
    assert (first["kind"], first["time"], first["component"]) == expected


@pytest.mark.parametrize("error, events, tau, fmu, expected", [
    (1.0, {"plaintext": 0, "noise": 0}, 30.0, False, (True, None)),
    (5.0, {"plaintext": 0, "noise": 0}, 60.0, False, (True, None)),  # limits are inclusive
    (5.01, {"plaintext": 0, "noise": 0}, 30.0, False, (False, "error_above_tolerance")),
    (math.inf, {"plaintext": 0, "noise": 0}, 30.0, False, (False, "error_above_tolerance")),
    (1.0, {"plaintext": 0, "noise": 0}, 60.5, False, (False, "cycle_time_above_tolerance")),
    # an overflow fails the run even when the error is small, and before the error and time
    (0.1, {"plaintext": 0, "noise": 1}, 30.0, False, (False, "noise_overflow")),
    (9.0, {"plaintext": 2, "noise": 1}, 90.0, False, (False, "plaintext_overflow")),
    (0.1, {"plaintext": 2, "noise": 1}, 30.0, True, (False, "fmu_error")),
    (None, {"plaintext": 0, "noise": 0}, None, False, (True, None)),  # no reference, no steps
])
def test_verdict(error, events, tau, fmu, expected):
    assert metrics.verdict(error, events, tau, CRIT, fmu) == expected
    assert expected[1] is None or expected[1] in metrics.FAILURES
