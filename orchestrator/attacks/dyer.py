"""Dyer key recovery on what the evaluator saw (attacks.lattice), verified against the key
holders' own key when the audit can make it: the recovered p and κ, and every recorded
ciphertext decrypted with them against the key holders' decryption of it."""

from __future__ import annotations

from typing import Any

from encdyn import limbs
from encdyn.attacks import lattice
from encdyn.attacks.evidence import Check, Evidence


def public_parameters(ev: Evidence) -> lattice.Dyer:
    s = ev.public.sizes
    return lattice.Dyer(ev.public.modulus, s["lambda"], s["rho"], s["rho_prime"])


def key_recovery(ev: Evidence) -> Check:
    d = public_parameters(ev)
    t = lattice.ciphertexts_needed(d)
    fresh = list(dict.fromkeys(s.value for s in ev.emissions() if s.direction == "entering"))
    signals = [list(dict.fromkeys(_values(series))) for series in ev.entering.values()]
    got = lattice.recover(d, fresh, [s for s in signals if len(s) > 2])
    shape = f"lattice of dimension {got.ciphertexts + 1} from {got.ciphertexts} ciphertexts"
    check = Check("the key does not fall to lattice reduction (Dyer: q from LLL, κ from a gcd)",
                  f"{shape}, {got.seconds:.3f} s" if got.ciphertexts else
                  f"needs {t} ciphertexts, {len(fresh)} seen" if t else "the noise is not below p")
    if got.p is None:
        return check
    found = f"key recovered from {got.ciphertexts} ciphertexts in {got.seconds:.3f} s ({shape}): N = p·q"
    if got.kappa is None:
        check.finding = (f"{found}; κ not found (no window of a signal with one plaintext), so N is "
                         "factored only")
        return check
    check.finding = f"{found}, κ of {got.kappa.bit_length()} bits; {_verified(ev, got)}"
    return check


def _values(series: list[list[int]]) -> list[int]:
    return [limbs.value(ct) for ct in series]


def _verified(ev: Evidence, got: lattice.Recovery) -> str:
    """How the recovered key compares with the key holders' (when the audit holds it)."""
    if ev.secret is None:
        return "not compared with the key holders' key (not reproducible from the graph)"
    true_p, true_kappa = ev.secret.secret_export("p"), ev.secret.secret_export("kappa")
    if (got.p, got.kappa) != (true_p, true_kappa):
        return "it differs from the key holders' key"
    seen = list(ev.all_seen())
    wrong = [s for s in seen if lattice.decrypt(got.p, got.kappa, s.value) != _plaintext(ev.secret, s.wire)]
    if wrong:
        return f"p and κ are the key holders', but {len(wrong)} of {len(seen)} ciphertexts decrypt otherwise"
    return (f"p and κ are the key holders'; all {len(seen)} recorded ciphertexts decrypt to what the key "
            "holders encrypted")


def _plaintext(secret: Any, wire: tuple[int, ...]) -> int:
    return secret.unpack(wire).decrypt_integer()[0]
