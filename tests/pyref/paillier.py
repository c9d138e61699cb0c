"""Textbook Paillier (1999) with g = N + 1: Enc(m) = g^m r^N mod N^2,
Dec(c) = L(c^lambda mod N^2) * mu mod N with L(u) = (u - 1) / N, lambda = lcm(p-1, q-1),
mu = lambda^-1 mod N; plaintexts are centred in (-N/2, N/2) so negatives decode."""

from __future__ import annotations

from dataclasses import dataclass
from math import gcd, lcm

from pyref.numbers import centred


@dataclass(frozen=True)
class Key:
    p: int
    q: int

    @property
    def n(self) -> int:
        return self.p * self.q

    @property
    def n2(self) -> int:
        return self.n * self.n

    @property
    def lam(self) -> int:
        return lcm(self.p - 1, self.q - 1)

    def encrypt(self, m: int, r: int) -> int:
        if gcd(r, self.n) != 1:
            raise ValueError("r must be a unit modulo N")
        return (1 + (m % self.n) * self.n) * pow(r, self.n, self.n2) % self.n2

    def decrypt(self, c: int) -> int:
        u = pow(c, self.lam, self.n2)
        return centred((u - 1) // self.n * pow(self.lam, -1, self.n), self.n)

    def noise_of(self, c: int, m: int) -> int:
        """Recover r (mod N) of a fresh ciphertext of m: c / g^m = r^N mod N^2, and r^N mod N
        has the N-th root r = (r^N)^(N^-1 mod phi(N)) mod N because gcd(N, phi(N)) = 1."""
        r_n = c * pow(1 + (m % self.n) * self.n, -1, self.n2) % self.n2
        phi = (self.p - 1) * (self.q - 1)
        return pow(r_n % self.n, pow(self.n, -1, phi), self.n)

    def add(self, a: int, b: int) -> int:
        return a * b % self.n2

    def sub(self, a: int, b: int) -> int:
        return a * pow(b, -1, self.n2) % self.n2

    def mul_int(self, a: int, v: int) -> int:
        return pow(a, v, self.n2)

    def bounds_hold(self, m: int) -> bool:
        return 2 * abs(m) < self.n
