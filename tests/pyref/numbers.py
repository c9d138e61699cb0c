"""Number theory the models need: centred residues and a Miller-Rabin probable-prime test."""

from __future__ import annotations

import random

# Deterministic for every n < 3.3e24; past that each extra random base errs with prob. <= 1/4.
_SMALL_BASES = (2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41)


def centred(x: int, m: int) -> int:
    """The residue of x modulo an odd m in (-m/2, m/2)."""
    r = x % m
    return r - m if r > m // 2 else r


def is_probable_prime(n: int, rounds: int = 40) -> bool:
    if n < 2:
        return False
    for b in _SMALL_BASES:
        if n % b == 0:
            return n == b
    d, s = n - 1, 0
    while d % 2 == 0:
        d //= 2
        s += 1
    rng = random.Random(n)  # reproducible bases: a failing test fails every time
    bases = list(_SMALL_BASES) + [rng.randrange(2, n - 1) for _ in range(rounds)]
    for a in bases:
        x = pow(a, d, n)
        if x in (1, n - 1):
            continue
        for _ in range(s - 1):
            x = x * x % n
            if x == n - 1:
                break
        else:
            return False
    return True
