"""Classical security level of a factoring modulus, for `encdyn cipher info`.

The anchor is NIST SP 800-57 Part 1 Rev. 5, Table 2 (comparable strengths; IFC column):
1024 -> 80, 2048 -> 112, 3072 -> 128, 7680 -> 192, 15360 -> 256 bits. Between two table sizes
the level is interpolated along the shape of the GNFS heuristic cost
L_N[1/3, (64/9)^(1/3)] (with o(1) dropped), so that it is exact at the table sizes and rises
as the best known factoring attack does; outside the table the GNFS curve is shifted to meet
the nearest end. Dyer's N = pq is unbalanced (p has only lambda bits), so the ECM heuristic
L_p[1/2, sqrt(2)] on the smallest factor is reported too: when it is lower, that is the level.
Both are heuristic estimates of factoring cost only, not proofs of security of a scheme.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

NIST_IFC_TABLE: tuple[tuple[int, int], ...] = (
    (1024, 80),
    (2048, 112),
    (3072, 128),
    (7680, 192),
    (15360, 256),
)
MIN_MODULUS_BITS = 2048  # NIST's 112-bit minimum for keys in use today


def gnfs_bits(modulus_bits: int) -> float:
    """log2 of the GNFS heuristic cost exp((64/9)^(1/3) (ln N)^(1/3) (ln ln N)^(2/3))."""
    ln_n = modulus_bits * math.log(2)
    return (64 / 9) ** (1 / 3) * ln_n ** (1 / 3) * math.log(ln_n) ** (2 / 3) / math.log(2)


def ecm_bits(factor_bits: int) -> float:
    """log2 of the ECM heuristic cost exp(sqrt(2 ln p ln ln p)) of finding a factor p."""
    ln_p = factor_bits * math.log(2)
    return math.sqrt(2 * ln_p * math.log(ln_p)) / math.log(2)


def nist_level(modulus_bits: int) -> float:
    """The NIST table level, interpolated (and extrapolated) along the GNFS curve."""
    table = NIST_IFC_TABLE
    if modulus_bits <= table[0][0]:
        return table[0][1] - (gnfs_bits(table[0][0]) - gnfs_bits(modulus_bits))
    if modulus_bits >= table[-1][0]:
        return table[-1][1] + gnfs_bits(modulus_bits) - gnfs_bits(table[-1][0])
    for (n0, s0), (n1, s1) in itertools.pairwise(table):
        if n0 <= modulus_bits <= n1:
            t = (gnfs_bits(modulus_bits) - gnfs_bits(n0)) / (gnfs_bits(n1) - gnfs_bits(n0))
            return s0 + (s1 - s0) * t
    raise AssertionError("unreachable: the table covers every size")


def nist_bounds(modulus_bits: int) -> tuple[int | None, int | None]:
    """The table levels of the largest table size <= the modulus and the smallest one above."""
    at_least = max((s for n, s in NIST_IFC_TABLE if n <= modulus_bits), default=None)
    below = min((s for n, s in NIST_IFC_TABLE if n > modulus_bits), default=None)
    return at_least, below


@dataclass(frozen=True)
class Estimate:
    modulus_bits: int
    smallest_factor_bits: int
    nist_at_least: int | None  # table level of the largest table size <= modulus_bits
    nist_below: int | None  # table level of the next table size (None past 15360)
    nist_interpolated: float
    ecm: float
    warnings: tuple[str, ...]

    @property
    def level(self) -> float:
        """The estimate: the cheaper of GNFS on N (NIST-anchored) and ECM on the smallest factor."""
        return min(self.nist_interpolated, self.ecm)

    def describe(self) -> str:
        if self.nist_at_least is None:
            table = f"below {NIST_IFC_TABLE[0][1]}"
        elif self.nist_below is None:
            table = f"at least {self.nist_at_least}"
        elif self.nist_interpolated == self.nist_at_least:
            table = f"{self.nist_at_least}"
        else:
            table = f"at least {self.nist_at_least}, below {self.nist_below}"
        return (
            f"about {self.level:.0f} bits classical (NIST SP 800-57 table for a "
            f"{self.modulus_bits}-bit modulus: {table}; GNFS-interpolated {self.nist_interpolated:.0f}; "
            f"ECM on a {self.smallest_factor_bits}-bit factor: {self.ecm:.0f})"
        )


def estimate(modulus_bits: int, smallest_factor_bits: int | None = None) -> Estimate:
    """Security estimate of a factoring modulus; `smallest_factor_bits` defaults to a balanced
    modulus (half the bits)."""
    if modulus_bits < 2:
        raise ValueError(f"modulus_bits must be at least 2, got {modulus_bits}")
    factor = smallest_factor_bits if smallest_factor_bits is not None else modulus_bits // 2
    interpolated = nist_level(modulus_bits)
    ecm = ecm_bits(factor)
    warnings = []
    if modulus_bits < MIN_MODULUS_BITS:
        warnings.append(
            f"the modulus has {modulus_bits} bits, under {MIN_MODULUS_BITS}: below the 112-bit "
            "security NIST SP 800-57 requires for keys in use"
        )
    if ecm < interpolated:
        warnings.append(
            f"the smallest prime factor has only {factor} bits: ECM finds it in about 2^{ecm:.0f} "
            f"operations, below the 2^{interpolated:.0f} of factoring the whole modulus"
        )
    at_least, below = nist_bounds(modulus_bits)
    return Estimate(modulus_bits, factor, at_least, below, interpolated, ecm, tuple(warnings))
