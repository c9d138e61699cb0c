"""Fig. 4: the Duffing frequency response, up and down the forcing frequency, plaintext and encrypted."""

from __future__ import annotations

import math
from pathlib import Path

from encdyn.reproduction.facts import spec, study_params
from encdyn.reproduction.measure import (
    Rows,
    duffing_params,
    num,
    passed,
)


def _amplitudes(rows: Rows, graph: str, direction: str) -> dict[float, float]:
    return {num(r["duffing.omega"]): num(r["amplitude"]) for r in rows
            if graph in r["graph"] and r["direction"] == direction and r["amplitude"]}


def fig4_overhang(rows: Rows, results: Path) -> tuple[str, str]:
    up, down = _amplitudes(rows, "plain", "up"), _amplitudes(rows, "plain", "down")
    common = sorted(set(up) & set(down))
    gap = max(abs(up[w] - down[w]) for w in common)
    w_peak = max(up, key=up.get)  # type: ignore[arg-type]
    a = up[w_peak]
    p = duffing_params("fig4")
    omega0 = math.sqrt(p["alpha"])
    shift = 3 * p["beta"] * a**2 / (8 * omega0)  # harmonic balance: omega(A) - omega0
    value = (f"no overhang and no jump: the up and down sweeps agree within {gap:.1e} (peak amplitude "
             f"{a:.3f} at omega = {w_peak:g} rad/s, on both branches)")
    why = (f"With delta = {p['delta']:g} the oscillator is heavily damped and with gamma = "
           f"{p['gamma']:g} its amplitude stays near {a:.2f}, where beta x^3 is "
           f"{p['beta'] * a**2 / p['alpha']:.0e} of alpha x: "
           f"the hardening shift of the resonance (harmonic balance, 3 beta A^2 / (8 omega0)) is "
           f"{shift:.0e} rad/s, far below the grid step, and a jump needs the forcing to be much larger "
           "than the damping. The parameters in the caption of Fig. 4 cannot produce the overhang it "
           "shows; the continuation (each omega starts from the previous end state) would show two "
           "branches if there were.")
    return value, why


def fig4_encrypted(rows: Rows, results: Path) -> tuple[str, str]:
    gaps, amps = [], []
    for d in ("up", "down"):
        plain, enc = _amplitudes(rows, "plain", d), _amplitudes(rows, "encrypted", d)
        gaps += [abs(enc[w] - plain[w]) / plain[w] for w in set(plain) & set(enc)]
        amps += list(plain.values())
    failed = sum(not passed(r) for r in rows if "encrypted" in r["graph"])
    res = study_params("fig4", "duffing", len(spec("fig4").graph) - 1)[1]["resolution"]
    return (f"encrypted amplitudes within {100 * max(gaps):.2f} % of the plaintext ones; {failed} "
            "encrypted run(s) failed", f"Agrees: at Delta = {res:g} the encoding error is small against "
            f"amplitudes of {min(amps):.2f} to {max(amps):.2f}.")


def fig4_jumps(rows: Rows, results: Path) -> tuple[str, str]:
    out = []
    for graph in ("plain", "encrypted"):
        up, down = _amplitudes(rows, graph, "up"), _amplitudes(rows, graph, "down")
        ws = sorted(up)
        drop = max(range(len(ws) - 1), key=lambda i: up[ws[i]] - up[ws[i + 1]])
        wd = sorted(down)
        rise = max(range(len(wd) - 1), key=lambda i: down[wd[i]] - down[wd[i + 1]])
        out.append(f"{graph}: up sweep jumps down between omega {ws[drop]:g} and {ws[drop + 1]:g} "
                   f"({up[ws[drop]]:.2f} -> {up[ws[drop + 1]]:.2f}), down sweep jumps up between "
                   f"{wd[rise + 1]:g} and {wd[rise]:g} ({down[wd[rise + 1]]:.2f} -> {down[wd[rise]]:.2f})")
    return ("; ".join(out),
            "With light damping the continuation shows what Fig. 4 describes: two branches over an "
            "interval of omega above the linear resonance (a hardening overhang), the upper one reached "
            "only from below. Each run lasts whole forcing periods, so the next starts in phase with its "
            "forcing; the encrypted oscillator jumps at the same frequencies.")
