"""Ciphertext-only key recovery for Dyer's scheme (docs/split.md, docs/ciphers.md).

A Dyer ciphertext is c = m + s·κ + r·p mod N with N = p·q, so c = e + r·p with a small
e = m + s·κ (|e| < κ² ≈ 2^(2ν)): t ciphertexts are an approximate-common-divisor instance. In the
lattice spanned by the rows [2^(2ν+1), c_1, …, c_t] and −N·e_i, the vector q·row_0 + Σ r_i·row_i =
[q·2^(2ν+1), q·e_1, …, q·e_t] is far shorter than the lattice's other vectors once
t > η / (λ − 2ν − 1), and LLL (fplll) finds it: its first entry divided by 2^(2ν+1) is q, so p = N/q.
Then c mod p = m + s·κ, and over a signal whose plaintext is constant the differences are multiples
of κ: their gcd is κ. With p and κ every ciphertext decrypts."""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

# LLL finds a vector within a factor of about 1.02^dim of the shortest, not the shortest itself:
# a few ciphertexts more than the Gaussian-heuristic bound close that gap at every size measured
# (benchmarks/dyer_lattice.py).
SLACK = 2
WINDOW = 4  # samples of one signal whose plaintexts are taken to be equal
SMALL_FACTORS = 1 << 12  # trial division of the gcd, for when few ciphertexts of the signal are seen
MAX_DIMENSION = 400  # fplll's LLL on larger bases with these entry sizes runs for hours


@dataclass(frozen=True)
class Dyer:
    """The public parameters an attacker knows: N and the key-generation sizes."""

    N: int
    lambda_: int
    rho: int
    rho_prime: int

    @property
    def nu(self) -> int:
        return self.rho_prime - self.rho

    @property
    def eta(self) -> int:
        return self.lambda_ * self.lambda_ // self.rho_prime - self.lambda_


def ciphertexts_needed(d: Dyer) -> int | None:
    """t, the ciphertexts (lattice dimension t + 1) that let LLL find q, or None when the noise
    e is not smaller than p (λ ≤ 2ν + 1: then no lattice of this shape separates q)."""
    gap = d.lambda_ - 2 * d.nu - 1
    if gap <= 0:
        return None
    return d.eta // gap + 1 + SLACK


def factor(d: Dyer, cs: Sequence[int]) -> int | None:
    """q (a nontrivial factor of N) from the ciphertext values cs by LLL, or None."""
    from fpylll import LLL, IntegerMatrix

    t = len(cs)
    basis = IntegerMatrix(t + 1, t + 1)
    shift = 2 * d.nu + 1
    basis[0, 0] = 1 << shift
    for i, c in enumerate(cs):
        basis[0, i + 1] = int(c)
        basis[i + 1, i + 1] = -d.N
    LLL.reduction(basis)
    for i in range(t + 1):
        q = abs(int(basis[i, 0])) >> shift
        if 1 < q < d.N and d.N % q == 0:
            return q
    return None


def centred(x: int, m: int) -> int:
    x %= m
    return x - m if x > m // 2 else x


def kappa(p: int, signals: Iterable[Sequence[int]], nu: int) -> int | None:
    """κ from the signals' ciphertext values: the gcd of the differences of c mod p over samples
    whose plaintext is equal, which is κ times the gcd of the s differences (1 for a few samples,
    almost surely). The attacker does not know where a plaintext stays constant (a gain; a
    position at rest; the sign of a velocity): it tries each window of WINDOW consecutive samples
    of each signal, and a ν-bit gcd tells it."""
    for values in signals:
        e = [centred(c, p) for c in values]
        for start in range(max(1, len(e) - WINDOW + 1)):
            window = e[start:start + WINDOW]
            g = math.gcd(*(x - window[0] for x in window[1:]))
            for small in range(2, SMALL_FACTORS if g.bit_length() > nu else 2):
                while g.bit_length() > nu and g % small == 0:  # a common factor of the s differences
                    g //= small
            if g.bit_length() == nu:
                return g
    return None


def decrypt(p: int, kappa_: int, c: int) -> int:
    return centred(centred(c, p), kappa_)


@dataclass(frozen=True)
class Recovery:
    """What the attack found and what it cost."""

    ciphertexts: int  # t: the ciphertext values in the lattice
    seconds: float  # LLL and the gcd
    p: int | None = None
    q: int | None = None
    kappa: int | None = None


def recover(d: Dyer, fresh: Sequence[int], signals: Iterable[Sequence[int]],
            t: int | None = None) -> Recovery:
    """Try the attack on the first t of the distinct ciphertext values `fresh` (t from λ, ρ, ρ′
    unless given), then κ from `signals` (the ciphertext values of each signal)."""
    t = t if t is not None else ciphertexts_needed(d)
    if t is None or t + 1 > MAX_DIMENSION or len(fresh) < t:
        return Recovery(0, 0.0)
    start = time.perf_counter()
    q = factor(d, fresh[:t])
    if q is None:
        return Recovery(t, time.perf_counter() - start)
    p = d.N // q
    if q.bit_length() == d.lambda_ and p.bit_length() != d.lambda_:
        p, q = q, p  # the secret prime is the λ-bit factor
    k = kappa(p, signals, d.nu)
    return Recovery(t, time.perf_counter() - start, p, q, k)


def measure(lambda_: int, rho: int, rho_prime: int, seed: int | None = None) -> tuple[Recovery, bool]:
    """The attack on a fresh key of these sizes made by the cipher library (`cipher info`, the
    benchmark): t ciphertexts of a ramp and six of a constant, as a key holder sends them. Returns
    what it cost and whether it found the key's p and κ exactly."""
    from encdyn import limbs
    from encdyn.cipher import Context

    with Context("dyer", lambda_=lambda_, rho=rho, rho_prime=rho_prime, seed=seed, diagnose=False,
                 expose_key=True) as ctx:
        d = Dyer(ctx.public_export("N"), lambda_, rho, rho_prime)
        t = ciphertexts_needed(d) or 0
        ramp = [limbs.value(ctx.encrypt(0.01 * k, 1).limbs) for k in range(t)]
        gain = [limbs.value(ctx.encrypt(300.0, 1).limbs) for _ in range(6)]
        got = recover(d, ramp, [gain])
        return got, (got.p, got.kappa) == (ctx.secret_export("p"), ctx.secret_export("kappa"))
