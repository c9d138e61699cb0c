"""The BFV counterpart of eq. (1) (docs/ciphers.md, "The BFV bound"), for seal-bfv.

A polynomial of n terms of degree d in inputs |m_i| <= M decrypts exactly when both sides hold:

    plaintext:  n M^d < t/2, guaranteed by M <= L = t^(1/d) / (n+1)      (eq. (1)'s L, kappa -> t)
    noise:      budget = log2 q_data - rho - ceil(log2(N) / 2) - 1
                         - (d - 1) (rho + log2 N) - ceil(log2 n)  >  0

with t = 2^rho and q_data the coefficient modulus without SEAL's special prime. The budget is
SEAL's invariant noise budget after the d - 1 products of a chain and the sum of n terms, an
empirical fit to SEAL 4.1.2's BFV (each relinearized product spends rho + log2 N bits, a fresh
encryption log2(N)/2 + 1), checked against measured budgets by tests/test_bound_bfv.py: within
3 bits for N = 4096 .. 16384, and at N = 16384 up to 1 bit per product on the safe side. Unlike
Dyer's noise, BFV's does not grow with the magnitude of m: the noise side is a condition on
(rho, q, N, d, n) alone.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from encdyn import limits
from encdyn.errors import UserError


@dataclass(frozen=True)
class BfvBound:
    security: int
    rho: int
    rho_prime: int
    ring: int  # N
    data_bits: int
    degree: int
    terms: int
    log2_L: float
    budget_fresh: int
    budget_per_product: int
    budget_left: int

    @property
    def minimum(self) -> str:
        return "plaintext" if self.budget_left > 0 else "noise"

    @property
    def log2_M(self) -> float | None:
        """log2 of the largest safe input magnitude; None when no input is safe (noise side)."""
        return self.log2_L if self.budget_left > 0 else None

    def as_dict(self) -> dict[str, Any]:
        return asdict(self) | {"minimum": self.minimum, "log2_M": self.log2_M}


def budget(data_bits: int, rho: int, ring: int, degree: int, terms: int) -> tuple[int, int, int]:
    """(fresh budget, bits per product, budget left) of the fit in the module docstring."""
    log_n = int(math.log2(ring))
    fresh = data_bits - rho - math.ceil(log_n / 2) - 1
    per_product = rho + log_n
    left = fresh - (degree - 1) * per_product - math.ceil(math.log2(terms))
    return fresh, per_product, left


def bfv_bound(security: int, rho: int, rho_prime: int, degree: int, terms: int) -> BfvBound:
    """The bound for seal-bfv's parameters; N and q_data come from the backend itself (a context
    of these parameters), so that the rule choosing them is stated once, in C."""
    from encdyn.cipher import Context

    for name, value in (("degree", degree), ("terms", terms)):
        if not isinstance(value, int) or isinstance(value, bool) or value < 1:
            raise UserError(f"{name} must be an integer >= 1, not {value!r}")
    limits.at_most("BOUND_DEGREE", degree, "--degree")
    limits.at_most("BOUND_TERMS", terms, "--terms")
    with Context("seal-bfv", lambda_=security, rho=rho, rho_prime=rho_prime, resolution=1.0, seed=0,
                 diagnose=False) as ctx:
        ring, data_bits = ctx.public_export("N"), ctx.public_export("data_bits")
    fresh, per, left = budget(data_bits, rho, ring, degree, terms)
    log2_l = rho / degree - math.log2(terms + 1)
    return BfvBound(security, rho, rho_prime, ring, data_bits, degree, terms, log2_l, fresh, per, left)
