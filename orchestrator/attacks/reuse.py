"""Randomness reused anywhere in what the evaluator saw: one ciphertext in two places (equal
plaintexts show as equal), and pairs whose difference modulo the ciphertext modulus is small,
which is what two encryptions with one noise draw look like (Dyer: c_a − c_b ≡ m_a − m_b mod N).
Compared across all signals, steps, components and both directions, not per connection."""

from __future__ import annotations

from encdyn.attacks.evidence import Check, Evidence, Seen

SHOWN = 3  # pairs named in a finding


def _pairs(ev: Evidence, n: int, bound: int) -> tuple[int, list[tuple[Seen, Seen, int]]]:
    """(emissions compared, pairs whose values differ by less than `bound` modulo n: (a, b, b − a)).
    Sorted by value, a pair closer than `bound` is among the neighbours within `bound`, so each
    emission is compared with few others (n log n, not n²)."""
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


def _count(pairs: list[tuple[Seen, Seen, int]]) -> str:
    return f"{len(pairs)} pair{'s' if len(pairs) != 1 else ''}"


def _shown(pairs: list[tuple[Seen, Seen, int]], with_difference: bool) -> str:
    def one(a: Seen, b: Seen, d: int) -> str:
        return f"{b.where} − {a.where} = {d}" if with_difference else f"{a.where} = {b.where}"
    more = f" and {len(pairs) - SHOWN} more" if len(pairs) > SHOWN else ""
    return "; ".join(one(*p) for p in pairs[:SHOWN]) + more


def repeats(ev: Evidence) -> Check:
    first: dict[tuple[int, ...], Seen] = {}
    pairs: list[tuple[Seen, Seen, int]] = []
    count = 0
    for s in ev.emissions():  # whole wire arrays: any scheme's ciphertext, integer or not
        count += 1
        if s.wire in first:
            pairs.append((first[s.wire], s, 0))
        else:
            first[s.wire] = s
    check = Check("no ciphertext repeats anywhere (all signals, steps and directions)",
                  f"{count} ciphertexts, one per sample of their producer")
    if pairs:
        check.finding = (f"{_count(pairs)} of equal ciphertexts: {_shown(pairs, False)}: the encryption "
                         "is not fresh, equal plaintexts show as equal")
    return check


def noise_reuse(ev: Evidence) -> Check:
    n = ev.public.modulus
    if n is None:  # the scheme's own attacks test its randomness (encdyn.attacks.SCHEME_ATTACKS)
        return Check("no two ciphertexts differ by little modulo the modulus (noise reuse)",
                     f"not applicable: {ev.public.scheme} ciphertexts are no integers")
    half = n.bit_length() // 2
    count, close = _pairs(ev, n, 1 << half)
    pairs = [p for p in close if p[2] != 0]  # equal ones are the repeats'
    check = Check(f"no two ciphertexts differ by less than 2^{half} modulo the modulus (noise reuse)",
                  f"{count} ciphertexts, all pairs")
    if pairs:
        check.finding = (f"{_count(pairs)} of ciphertexts differ by little: {_shown(pairs, True)}: they "
                         "were encrypted with one noise draw, so their difference is their plaintexts' "
                         "difference")
    return check
