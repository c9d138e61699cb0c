"""Encoding and decoding at every scale: while resolution^k is a normal double the library computes
round(x / resolution^k) and m * resolution^k exactly as C's pow does (the FMUs rely on it); past
that range the value is still right to double precision, and a value with no double is an error,
never a silent 0 or inf. The reference is exact rational arithmetic on the double resolution."""

from __future__ import annotations

import math
from fractions import Fraction

import pytest

from encdyn.cipher import CipherError, Code, Context

CAPACITY_BITS = 4096  # CIPHER_PLAIN_CAPACITY_BITS


def _round_half_away(q: Fraction) -> int:
    n = math.floor(abs(q) + Fraction(1, 2))
    return n if q >= 0 else -n


def _close(x: float, exact: Fraction) -> bool:
    """x is the exact value to double precision (within one unit in the last place)."""
    ref = float(exact)
    return math.isfinite(x) and abs(x - ref) <= math.ulp(ref)


@pytest.fixture
def plain(built_lib_dir):
    with Context("plain", resolution=0.005) as c:
        yield c


def test_normal_scales_match_pow_bit_for_bit(plain):
    res = plain.resolution
    for k in range(4):
        for x in (1.0, -2.5, 0.123456789, 12345.678):
            m = plain.encrypt(x, k).decrypt_integer()[0]
            assert m == _round_half_away(Fraction(x / res**k))  # C's round of the double quotient
            assert plain.encrypt_integer(m, k).decrypt() == m * res**k


def test_product_past_the_underflow_of_pow(plain):
    # 200 = round(1 / 0.005); pow(0.005, 150) underflows to 0, the product is about 1
    a = plain.encrypt(1.0, 1)
    x = a
    for _ in range(149):
        x = x * a
    assert x.scale == 150 and x.decrypt_integer()[0] == 200**150
    assert _close(x.decrypt(), Fraction(200**150) * Fraction(plain.resolution) ** 150)
    assert abs(x.decrypt() - 1.0) < 1e-14


@pytest.mark.parametrize("k", [150, 200, 400, 530])
def test_encode_and_decode_at_large_scales(plain, k):
    delta_k = Fraction(plain.resolution) ** k
    for x in (1.0, -3.75, 1e-300):
        m = _round_half_away(Fraction(x) / delta_k)
        assert m.bit_length() < CAPACITY_BITS
        ct = plain.encrypt(x, k)
        assert ct.decrypt_integer()[0] == m
        assert _close(ct.decrypt(), m * delta_k)


def test_subnormal_result_and_underflow(plain):
    tiny = plain.encrypt_integer(3, 135)  # 3 * 0.005^135 is about 7e-311: subnormal
    assert _close(tiny.decrypt(), 3 * Fraction(plain.resolution) ** 135)
    with pytest.raises(CipherError) as err:
        plain.encrypt_integer(1, 150).decrypt()  # about 7e-346: below every double
    assert err.value.code == Code.RANGE and "below" in err.value.message
    assert plain.encrypt_integer(0, 4096).decrypt() == 0.0


def test_overflow_is_an_error_not_inf(built_lib_dir):
    with Context("plain", resolution=1e10) as c:
        one = c.encrypt_integer(1, 1)
        x = one
        for _ in range(30):
            x = x * one
        with pytest.raises(CipherError) as err:
            x.decrypt()  # 1e310
        assert err.value.code == Code.RANGE and "resolution" in err.value.message
        assert _close(c.encrypt_integer(17, 30).decrypt(), 17 * Fraction(1e10) ** 30)
        zero = c.encrypt(1.0, 1)  # round(1e-10) = 0
        x = zero
        for _ in range(149):
            x = x * zero
        assert x.decrypt() == 0.0  # 0 * inf is no NaN here
        assert c.encrypt(1e300, 40).decrypt_integer()[0] == 0


def test_encoding_too_large_for_the_key(plain):
    with pytest.raises(CipherError) as err:
        plain.encrypt(1.0, 4096)  # about 2^31300
    assert err.value.code == Code.RANGE and "resolution" in err.value.message
    with pytest.raises(CipherError) as err:
        plain.encrypt(1.0, 600)  # about 2^4586: past the capacity
    assert err.value.code == Code.RANGE
