"""The limiting equation (1) of the paper, evaluated as written.

    M(n, d, lambda, nu) = | min{ kappa^(1/d) / (n+1),  p^(1/d) / (n+1) - kappa^2 } |
                            `-------- L --------'   `----------- R -----------'

p is a lambda-bit prime and kappa a nu-bit prime. A b-bit prime lies in [2^(b-1), 2^b); we take
the worst case, the smallest: kappa = 2^(nu-1), p = 2^(lambda-1). Both sides are computed in
log2 space so that any lambda works (2^(lambda-1) overflows a float from lambda = 1025 on); the
sign of R, the one thing that decides whether any value can be evaluated, is decided with exact
integers: R > 0  <=>  2^(lambda-1) > ((n+1) * 2^(2(nu-1)))^d.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from encdyn import limits
from encdyn.errors import UserError


@dataclass(frozen=True)
class Bound:
    lam: int
    nu: int
    degree: int
    terms: int
    log2_kappa: float
    log2_p: float
    log2_L: float
    log2_abs_R: float  # -inf when R == 0
    R_sign: int  # -1, 0 or +1
    minimum: str  # "L" or "R": the side that is the minimum of (1) (R when R <= 0)

    @property
    def L(self) -> float:
        return _pow2(self.log2_L)

    @property
    def R(self) -> float:
        return self.R_sign * _pow2(self.log2_abs_R)

    @property
    def log2_M(self) -> float:
        return self.log2_L if self.minimum == "L" else self.log2_abs_R

    @property
    def M(self) -> float:
        return _pow2(self.log2_M)

    @property
    def R_negative(self) -> bool:
        return self.R_sign <= 0

    def as_dict(self) -> dict[str, object]:
        fields = asdict(self)
        out: dict[str, object] = {"lambda": fields.pop("lam"), **fields}
        for key in ("L", "R", "M", "log2_M", "R_negative"):
            out[key] = getattr(self, key)
        for key, value in out.items():
            # JSON has no infinity: a log2 of -inf is a value of 0; a value of +-inf is one
            # beyond the float range, given exactly by its log2 field.
            if isinstance(value, float) and math.isinf(value):
                out[key] = None
        out["note"] = self.note()
        return out

    def note(self) -> str:
        if self.R_sign > 0:
            return f"R > 0; the minimum is {self.minimum}, so M = {self.minimum}."
        return (
            "R <= 0: p^(1/d)/(n+1) <= kappa^2, so the worst-case noise bound (13) cannot hold for any "
            "value and eq. (1) guarantees no polynomial of this degree and term count (the absolute "
            "value in (1) makes M = |R| positive, but no value reaches it). The bound is sufficient, "
            "not necessary: a run's actual noise can stay below p/2 all the same (docs/reproduction.md, "
            "Fig. 6)."
        )


def _pow2(log2_x: float) -> float:
    if log2_x == -math.inf:
        return 0.0
    return math.inf if log2_x >= 1024 else 2.0**log2_x


def _log2_diff(a: float, b: float) -> float:
    """log2(2^a - 2^b) for a > b, without forming 2^a."""
    return a + math.log2(-math.expm1((b - a) * math.log(2)))


def bound(lam: int, nu: int, degree: int, terms: int) -> Bound:
    """Eq. (1) for a lambda-bit p, a nu-bit kappa, a polynomial of `degree` with `terms` terms."""
    for name, value, low in (("lambda", lam, 2), ("nu", nu, 2), ("degree", degree, 1), ("terms", terms, 1)):
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            raise UserError(f"{name} must be an integer >= {low}, not {value!r}")
    for name, value, key in (("--lambda", lam, "BOUND_BITS"), ("--nu", nu, "BOUND_BITS"),
                             ("--degree", degree, "BOUND_DEGREE"), ("--terms", terms, "BOUND_TERMS")):
        limits.at_most(key, value, name)
    log2_kappa, log2_p = float(nu - 1), float(lam - 1)
    log2_n1 = math.log2(terms + 1)
    log2_L = log2_kappa / degree - log2_n1
    log2_a = log2_p / degree - log2_n1  # p^(1/d)/(n+1)
    log2_b = 2 * log2_kappa  # kappa^2
    lhs, rhs = 1 << (lam - 1), ((terms + 1) << (2 * (nu - 1))) ** degree
    R_sign = (lhs > rhs) - (lhs < rhs)
    if R_sign == 0:
        log2_abs_R = -math.inf
    elif R_sign > 0:
        log2_abs_R = _log2_diff(log2_a, log2_b) if log2_a > log2_b else -math.inf
    else:
        log2_abs_R = _log2_diff(log2_b, log2_a) if log2_b > log2_a else -math.inf
    minimum = "L" if R_sign > 0 and log2_L <= log2_abs_R else "R"
    return Bound(lam, nu, degree, terms, log2_kappa, log2_p, log2_L, log2_abs_R, R_sign, minimum)
