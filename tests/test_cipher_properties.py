"""Property tests: random small polynomials of encrypted inputs, computed by the C library through
the binding and by the pure-Python models, agree exactly (values, shadows, decryptions,
verdicts); while the scheme's bounds hold, the decryption is the true result."""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from typing import Any

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from pyref import bridge, limbs

from encdyn.cipher import Context, Verdict

SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
Expr = Any  # ("x", i) | (op, Expr, Expr) | ("mul_int", Expr, int)


@st.composite
def polynomials(draw: st.DrawFn, linear: bool) -> tuple[list[int], Expr]:
    inputs = draw(st.lists(st.integers(-(2**14), 2**14), min_size=1, max_size=4))
    leaf = st.tuples(st.just("x"), st.integers(0, len(inputs) - 1))

    def extend(children: st.SearchStrategy) -> st.SearchStrategy:
        ops = [
            st.tuples(st.sampled_from(["add", "sub"]), children, children),
            st.tuples(st.just("mul_int"), children, st.integers(-50, 50)),
        ]
        if not linear:
            ops.append(st.tuples(st.just("mul"), children, children))
        return st.one_of(ops)

    return inputs, draw(st.recursive(leaf, extend, max_leaves=6))


def evaluate(expr: Expr, leaves: list, ops: dict[str, Callable]) -> Any:
    if expr[0] == "x":
        return leaves[expr[1]]
    left = evaluate(expr[1], leaves, ops)
    right = expr[2] if expr[0] == "mul_int" else evaluate(expr[2], leaves, ops)
    return ops[expr[0]](left, right)


INTEGERS = {"add": int.__add__, "sub": int.__sub__, "mul": int.__mul__, "mul_int": int.__mul__}
CIPHERTEXTS = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "mul_int": lambda a, v: a * v,
}


def model_ops(key: Any) -> dict[str, Callable]:
    return {name: getattr(key, name) for name in INTEGERS if hasattr(key, name)}


@pytest.fixture(scope="module")
def dyer_ctx(built_lib_dir):
    with Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=11, expose_key=True) as ctx:
        yield ctx


@pytest.fixture(scope="module")
def paillier_ctx(built_lib_dir):
    with Context("paillier", lambda_=512, seed=12, expose_key=True) as ctx:
        yield ctx


@pytest.fixture(scope="module")
def plain_ctx(built_lib_dir):
    with Context("plain", seed=13) as ctx:
        yield ctx


@SETTINGS
@given(polynomials(linear=False))
def test_dyer_polynomials_match_model(dyer_ctx, case):
    inputs, expr = case
    key = bridge.dyer_key(dyer_ctx)
    cts = [dyer_ctx.encrypt_integer(m, 0) for m in inputs]
    values = [bridge.decode(c).value for c in cts]
    m = evaluate(expr, inputs, INTEGERS)
    noisy = evaluate(expr, [key.noisy(v) for v in values], INTEGERS)  # exact, unreduced
    c_model = evaluate(expr, values, model_ops(key))

    out = evaluate(expr, cts, CIPHERTEXTS)
    got = bridge.decode(out)
    assert (got.magic, got.tag, got.scale) == (limbs.MAGIC, dyer_ctx.scheme_tag, 0)
    assert got.value == c_model < key.n
    assert got.shadow == m
    value, verdict = out.decrypt_integer()
    assert value == key.decrypt(c_model)
    assert int(verdict) == int(key.classify(c_model, m))
    event(verdict.name)
    if key.bounds_hold(m, noisy):
        assert (value, verdict) == (m, Verdict.EXACT)


@SETTINGS
@given(polynomials(linear=True))
def test_paillier_linear_polynomials_match_model(paillier_ctx, case):
    inputs, expr = case
    key = bridge.paillier_key(paillier_ctx)
    cts = [paillier_ctx.encrypt_integer(m, 0) for m in inputs]
    m = evaluate(expr, inputs, INTEGERS)
    out = evaluate(expr, cts, CIPHERTEXTS)
    got = bridge.decode(out)
    assert got.tag == paillier_ctx.scheme_tag and got.shadow == m
    assert got.value < key.n2
    assert key.decrypt(got.value) == m  # the model decrypts the C ciphertext
    assert key.bounds_hold(m)
    assert out.decrypt_integer() == (m, Verdict.EXACT)


@SETTINGS
@given(polynomials(linear=False))
def test_plain_polynomials_are_exact_integer_arithmetic(plain_ctx, case):
    inputs, expr = case
    m = evaluate(expr, inputs, INTEGERS)
    out = evaluate(expr, [plain_ctx.encrypt_integer(x, 0) for x in inputs], CIPHERTEXTS)
    got = bridge.decode(out)
    assert (-got.value if got.flags & limbs.FLAG_NEGATIVE else got.value) == m
    assert out.decrypt_integer()[0] == m


def _round_away(q: float) -> int:
    f = abs(Fraction(q))
    n = int(f + Fraction(1, 2))
    return n if q >= 0 else -n


@pytest.mark.parametrize("backend", ["dyer_ctx", "paillier_ctx", "plain_ctx"])
@SETTINGS
@given(j=st.integers(-(10**4), 10**4), frac=st.floats(0.0, 0.4) | st.floats(0.6, 0.99))
def test_fixed_point_encoding_and_scales(request, backend, j, frac):
    ctx = request.getfixturevalue(backend)
    res = ctx.resolution
    x = (j + frac) * res
    a = ctx.encrypt(x, 1)
    m = _round_away(x / res)
    assert m == (j if frac < 0.5 else j + 1)
    assert a.scale == 1 and a.decrypt_integer()[0] == m
    assert a.decrypt() == pytest.approx(m * res, rel=1e-12)
    # A constant encoded at scale 2 adds to a scale-2 term (the paper's Duffing needs this).
    c2 = ctx.encrypt(0.5, 2)
    assert c2.scale == 2 and c2.decrypt_integer()[0] == _round_away(0.5 / res**2)
    if ctx.scheme != "paillier":
        sq = a * a + c2
        assert sq.scale == 2
        assert sq.decrypt_integer()[0] == m * m + _round_away(0.5 / res**2)
        assert sq.decrypt() == pytest.approx((m * m + _round_away(0.5 / res**2)) * res**2, rel=1e-12)
