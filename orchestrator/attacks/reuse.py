"""Randomness reused anywhere in what the evaluator saw: one ciphertext in two places (equal
plaintexts show as equal), and pairs whose difference modulo the ciphertext modulus is small,
which is what two encryptions with one noise draw look like (Dyer: c_a − c_b ≡ m_a − m_b mod N).
Compared across all signals, steps, components and both directions, not per connection."""

from __future__ import annotations

from encdyn.attacks.evidence import Check, Evidence, Seen

SHOWN = 3  # pairs named in a finding


def _pairs(ev: Evidence, bound: int) -> tuple[int, list[tuple[Seen, Seen, int]]]:
    """(emissions compared, pairs whose values differ by less than `bound` modulo the modulus:
    (a, b, b − a)). Sorted by value, a pair closer than `bound` is among the neighbours within
    `bound`, so each emission is compared with few others (n log n, not n²)."""
    n = ev.public.modulus
    seen = sorted(ev.emissions(), key=lambda s: s.value)
    values = [s.value for s in seen]
    pairs: list[tuple[Seen, Seen, int]] = []
    for i, a in enumerate(seen):
        j = i + 1
        while j < len(seen) and values[j] - values[i] < bound:
            pairs.append((a, seen[j], values[j] - values[i]))
            j += 1
    if len(seen) > 1 and values[0] + n - values[-1] < bound:  # across the wrap at the modulus
        pairs.append((seen[-1], seen[0], values[0] + n - values[-1]))
    return len(seen), pairs


def _shown(pairs: list[tuple[Seen, Seen, int]], with_difference: bool) -> str:
    def one(a: Seen, b: Seen, d: int) -> str:
        return f"{b.where} − {a.where} = {d}" if with_difference else f"{a.where} = {b.where}"
    more = f" and {len(pairs) - SHOWN} more" if len(pairs) > SHOWN else ""
    return "; ".join(one(*p) for p in pairs[:SHOWN]) + more


def repeats(ev: Evidence) -> Check:
    count, pairs = _pairs(ev, 1)
    check = Check("no ciphertext repeats anywhere (all signals, steps and directions)",
                  f"{count} ciphertexts, one per sample of their producer")
    if pairs:
        check.finding = (f"{len(pairs)} pairs of equal ciphertexts: {_shown(pairs, False)}: the encryption "
                         "is not fresh, equal plaintexts show as equal")
    return check


def noise_reuse(ev: Evidence) -> Check:
    half = ev.public.modulus.bit_length() // 2
    count, close = _pairs(ev, 1 << half)
    pairs = [p for p in close if p[2] != 0]  # equal ones are the repeats'
    check = Check(f"no two ciphertexts differ by less than 2^{half} modulo the modulus (noise reuse)",
                  f"{count} ciphertexts, all pairs")
    if pairs:
        check.finding = (f"{len(pairs)} pairs of ciphertexts differ by little: {_shown(pairs, True)}: they "
                         "were encrypted with one noise draw, so their difference is their plaintexts' "
                         "difference")
    return check
