"""Dyer et al.'s somewhat homomorphic scheme exactly as the seed's appendix states it:
N = pq, Enc(m) = m + s*kappa + r*p mod N with s in [0, kappa) and r in [0, q),
Dec(c) = (c mod p) mod kappa with centred residues so that signed values decode."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from pyref.numbers import centred


class Verdict(IntEnum):
    EXACT = 0
    PLAINTEXT_OVERFLOW = 1
    NOISE_OVERFLOW = 2
    UNKNOWN = 3


def nu_eta(lam: int, rho: int, rho_prime: int) -> tuple[int, int]:
    """Eqs (10) and (11): nu = rho' - rho, eta = floor(lambda^2 / rho') - lambda."""
    return rho_prime - rho, lam * lam // rho_prime - lam


@dataclass(frozen=True)
class Key:
    p: int
    kappa: int
    q: int

    @property
    def n(self) -> int:
        return self.p * self.q

    def encrypt(self, m: int, s: int, r: int) -> int:
        """Eq. (14) with the noise given, so a C ciphertext can be rebuilt."""
        if not (0 <= s < self.kappa and 0 <= r < self.q):
            raise ValueError("noise out of the ranges of eq. (14)")
        return (m + s * self.kappa + r * self.p) % self.n

    def noisy(self, c: int) -> int:
        """The noisy integer m + s*kappa (and its products) as Dec sees it: c mod p, centred."""
        return centred(c, self.p)

    def decrypt(self, c: int) -> int:
        """Eq. (15)."""
        return centred(self.noisy(c), self.kappa)

    def noise_of(self, c: int, m: int) -> tuple[int, int]:
        """Recover (s, r) of a fresh ciphertext of m: s from c mod p, then r from c - m - s*kappa,
        which is r*p modulo N."""
        s, rest = divmod(self.noisy(c) - m, self.kappa)
        if rest:
            raise ValueError("c mod p is not congruent to m modulo kappa")
        r, rest = divmod((c - m - s * self.kappa) % self.n, self.p)
        if rest:
            raise ValueError("c - m - s*kappa is not a multiple of p modulo N")
        return s, r

    def add(self, a: int, b: int) -> int:
        return (a + b) % self.n

    def sub(self, a: int, b: int) -> int:
        return (a - b) % self.n

    def mul(self, a: int, b: int) -> int:
        return a * b % self.n

    def mul_int(self, a: int, v: int) -> int:
        return a * v % self.n

    def classify(self, c: int, m: int | None) -> Verdict:
        """Exact when Dec gives the true plaintext m; otherwise which bound was crossed: the
        plaintext left (-kappa/2, kappa/2), or it fits and the noisy integer left (-p/2, p/2).
        m is None when the true plaintext is not known (a saturated shadow): nothing is claimed."""
        if m is None:
            return Verdict.UNKNOWN
        if self.decrypt(c) == m:
            return Verdict.EXACT
        if 2 * abs(m) >= self.kappa:
            return Verdict.PLAINTEXT_OVERFLOW
        return Verdict.NOISE_OVERFLOW

    def bounds_hold(self, m: int, noisy: int) -> bool:
        """The sufficient conditions behind eqs (16)-(19) for a result whose exact plaintext is m
        and whose exact (unreduced) noisy integer is `noisy`."""
        return 2 * abs(m) < self.kappa and 2 * abs(noisy) < self.p
