"""The attacks `encdyn audit` runs on what an evaluator saw (docs/split.md).

Every attack takes the `Evidence` (each ciphertext that crossed the evaluator's boundary, the
graph's view of it and the public file) and returns a `Check`: what it looked at, what it cost, and
a finding when it succeeded. Generic attacks run for every scheme; a scheme adds its own in
`SCHEME_ATTACKS` (Dyer: the lattice key recovery)."""

from __future__ import annotations

from collections.abc import Callable

from encdyn.attacks import dyer, reuse, wire
from encdyn.attacks.evidence import Check, Evidence

Attack = Callable[[Evidence], Check]

GENERIC: tuple[Attack, ...] = (wire.graph_as_run, wire.only_ciphertexts, wire.shadows, wire.well_formed,
                               reuse.repeats, reuse.noise_reuse, wire.refused)
SCHEME_ATTACKS: dict[str, tuple[Attack, ...]] = {"dyer": (dyer.key_recovery,)}


def run_all(ev: Evidence) -> list[Check]:
    return [attack(ev) for attack in (*GENERIC, *SCHEME_ATTACKS.get(ev.public.scheme, ()))]
