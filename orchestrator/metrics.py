"""Run metrics: the paper's error, per-variable largest error, overflow events, cycle-time
statistics and the pass/fail verdict (the test-bed flow of Fig. 1a).

error_l2_percent = 100 * ||y - y_ref||_2 / ||y_ref||_2, where y stacks every compared variable
at every communication point (t_0 included) into one vector (docs/graph.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

# Diagnostics outputs of the encrypted FMUs (docs/fmu_contract.md), final values are cumulative.
DIAGNOSTICS = ("overflowPlaintext", "overflowNoise", "maxPlaintextBits", "maxNoiseBits",
               "unclassifiedDecryptions")

# The cumulative overflow counters among them, and the failure kind each one stands for.
COUNTERS = {"overflowPlaintext": "plaintext_overflow", "overflowNoise": "noise_overflow"}

FAILURES = ("fmu_error", "plaintext_overflow", "noise_overflow", "nothing_compared",
            "error_above_tolerance", "cycle_time_above_tolerance")


def l2_error_percent(y: Mapping[str, np.ndarray], y_ref: Mapping[str, np.ndarray]) -> float:
    """Percent L2 norm of the stacked difference relative to the stacked reference. A reference
    of norm zero gives 0 when y matches it exactly and inf otherwise; non-finite values give inf."""
    diff = np.concatenate([np.asarray(y[k], float) - np.asarray(y_ref[k], float) for k in y_ref])
    ref = np.concatenate([np.asarray(y_ref[k], float) for k in y_ref])
    if not (np.all(np.isfinite(diff)) and np.all(np.isfinite(ref))):
        return math.inf
    num, den = float(np.linalg.norm(diff)), float(np.linalg.norm(ref))
    if den == 0.0:
        return 0.0 if num == 0.0 else math.inf
    return 100.0 * num / den


def max_abs_errors(y: Mapping[str, np.ndarray], y_ref: Mapping[str, np.ndarray]) -> dict[str, float]:
    out = {}
    for k in y_ref:
        d = np.abs(np.asarray(y[k], float) - np.asarray(y_ref[k], float))
        out[k] = float(np.max(d)) if np.all(np.isfinite(d)) else math.inf
    return out


def time_stats_us(ns: list[int] | np.ndarray) -> dict[str, float | None]:
    """Median, 99th percentile (linear interpolation) and maximum, in microseconds."""
    if len(ns) == 0:
        return {"median": None, "p99": None, "max": None}
    us = np.asarray(ns, float) / 1000.0
    return {"median": float(np.median(us)), "p99": float(np.percentile(us, 99)), "max": float(np.max(us))}


def overflow_summary(final: Mapping[str, Any]) -> tuple[dict[str, int], int | None, int | None]:
    """Overflow events summed over components, and the largest plaintext / noise bits seen
    (None when no component reports them). Keys of `final` are "comp.var"."""
    events = {"plaintext": 0, "noise": 0}
    bits: dict[str, int | None] = {"maxPlaintextBits": None, "maxNoiseBits": None}
    for key, value in final.items():
        var = key.rpartition(".")[2]
        if var == "overflowPlaintext":
            events["plaintext"] += int(value)
        elif var == "overflowNoise":
            events["noise"] += int(value)
        elif var in bits:
            prev = bits[var]
            bits[var] = int(value) if prev is None else max(prev, int(value))
    events["total"] = events["plaintext"] + events["noise"]
    return events, bits["maxPlaintextBits"], bits["maxNoiseBits"]


def unclassified_decryptions(final: Mapping[str, Any]) -> int:
    """Decryptions whose verdict is unknown (diagnosis off, or a plaintext past its shadow),
    summed over components: none of them was checked, so they are not in the overflow events.
    Keys of `final` are "comp.var"."""
    return sum(int(v) for k, v in final.items() if k.rpartition(".")[2] == "unclassifiedDecryptions")


def first_overflow(first_positive: Mapping[str, int], times: Sequence[float]) -> dict[str, Any] | None:
    """The overflow that occurred first: {"kind", "time", "component"}, or None without one.
    `first_positive` maps "comp.var" (a counter of COUNTERS) to the index in `times` of the first
    communication point where it was positive, in the order found (by time, then the graph's
    component order). At the same point noise comes first: a noise-overflowed decryption gives a
    garbage value whose later products can overflow the plaintext bound within the same step,
    while a plaintext overflow leaves the noise of the fresh re-encryption small."""
    found = []
    for key, k in first_positive.items():
        comp, _, var = key.rpartition(".")
        kind = COUNTERS[var]
        found.append((k, kind != "noise_overflow", kind, comp))
    if not found:
        return None
    k, _, kind, comp = min(found, key=lambda f: f[:2])  # min keeps the first of equals: component order
    return {"kind": kind, "time": float(times[k]), "component": comp}


def verdict(
    error_percent: float | None,
    events: Mapping[str, int],
    cycle_median_us: float | None,
    criteria: Mapping[str, float],
    fmu_failed: bool = False,
    first_kind: str | None = None,
    compared: bool = True,
) -> tuple[bool, str | None]:
    """(pass, failure kind). The first failing check wins, in this order: an FMU error, an
    overflow (it fails the run even when the error is small: the result is wrong by
    construction), the error, the cycle time (median). The overflow kind is `first_kind`, the
    one that occurred first (first_overflow), when known; else plaintext before noise.
    Unclassified decryptions are no check of their own: diagnosis off is a legitimate way to run
    (the deployed mode, or a timing measurement), so the error still judges such a run; the
    summary and `encdyn run` say how many decryptions went unchecked. A run with a reference
    that reached no communication point past t0 (`compared` false: a component ended it in its
    first step) fails with nothing_compared: a pass there would vouch for values never checked."""
    if fmu_failed:
        return False, "fmu_error"
    if events.get("plaintext", 0) > 0 or events.get("noise", 0) > 0:
        if first_kind is not None:
            return False, first_kind
        return False, "plaintext_overflow" if events.get("plaintext", 0) > 0 else "noise_overflow"
    if not compared:
        return False, "nothing_compared"
    if error_percent is not None and not error_percent <= criteria["error_percent"]:
        return False, "error_above_tolerance"
    if cycle_median_us is not None and cycle_median_us > criteria["cycle_time_us"]:
        return False, "cycle_time_above_tolerance"
    return True, None
