"""Exact overflow diagnosis through the binding, on constructed cases whose verdict the
pure-Python model derives from the exposed key: exact results, plaintext overflow (the L side of
eq. (1)), noise overflow (the R side), and the statistics counters of each kind."""

from __future__ import annotations

from functools import reduce

import pytest
from pyref import bridge, dyer, paillier

from encdyn.cipher import Context, Verdict


@pytest.fixture
def ctx(built_lib_dir):
    # kappa has 31 bits and p 128: a fresh noisy integer m + s*kappa has about 62 bits, so one
    # product fits under p/2 and a product of three does not.
    with Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=21, expose_key=True) as c:
        yield c


def _check(ct, key: dyer.Key, m: int, expected: Verdict) -> None:
    """C's decryption and verdict equal the model's, and the verdict is the one constructed."""
    c = bridge.decode(ct).value
    assert int(key.classify(c, m)) == int(expected)
    assert ct.decrypt_integer() == (key.decrypt(c), expected)


def test_exact_products_and_sums(ctx):
    key = bridge.dyer_key(ctx)
    a, b = ctx.encrypt_integer(1234), ctx.encrypt_integer(-567)
    _check(a * b, key, -699678, Verdict.EXACT)
    _check(a - b * 3, key, 1234 + 1701, Verdict.EXACT)
    assert (a * b).decrypt_integer()[0] == -699678


def test_plaintext_overflow_product_past_kappa_half(ctx):
    key = bridge.dyer_key(ctx)
    x = key.kappa.bit_length() // 2 + 1  # x*x > kappa/2, while the noise of one product fits
    a = ctx.encrypt_integer(1 << x)
    prod = a * a
    assert key.bounds_hold(1 << x, 1 << x) and not key.bounds_hold(1 << (2 * x), 0)
    _check(prod, key, 1 << (2 * x), Verdict.PLAINTEXT_OVERFLOW)
    # Just under the bound is exact: the largest m with 2|m| < kappa.
    half = ctx.encrypt_integer(key.kappa // 2)
    _check(half * 1, key, key.kappa // 2, Verdict.EXACT)
    _check(half + ctx.encrypt_integer(1), key, key.kappa // 2 + 1, Verdict.PLAINTEXT_OVERFLOW)


def test_noise_overflow_repeated_multiplication(built_lib_dir):
    with Context("dyer", lambda_=64, rho=1, rho_prime=12, seed=22, expose_key=True) as small:
        key = bridge.dyer_key(small)
        ones = [small.encrypt_integer(1) for _ in range(6)]
        noisy = [key.noisy(bridge.decode(c).value) for c in ones]
        verdicts = []
        for k in range(1, 7):
            prod = reduce(lambda a, b: a * b, ones[:k])
            e = reduce(lambda a, b: a * b, noisy[:k])
            expected = key.classify(bridge.decode(prod).value, 1)
            if key.bounds_hold(1, e):
                assert expected is dyer.Verdict.EXACT
            _check(prod, key, 1, Verdict(int(expected)))
            verdicts.append(int(expected))
        # kappa has 11 bits: a fresh noisy integer ~22 bits, p/2 ~ 2^63, so k >= 3 overflows.
        assert verdicts[:2] == [Verdict.EXACT] * 2 and Verdict.NOISE_OVERFLOW in verdicts[2:]


def test_statistics_count_each_kind(ctx):
    key = bridge.dyer_key(ctx)
    ctx.reset_stats()
    one, big = ctx.encrypt_integer(1), ctx.encrypt_integer(1 << 20)
    cases = [
        (one + one, 2),  # exact
        (big * big, 1 << 40),  # plaintext overflow
        (one * one * one, 1),  # noise overflow (three fresh noisy integers of ~62 bits)
        (big * 3 - one, 3 * (1 << 20) - 1),  # exact
    ]
    kinds = {Verdict.EXACT: 0, Verdict.PLAINTEXT_OVERFLOW: 0, Verdict.NOISE_OVERFLOW: 0}
    noise_bits = 0
    for ct, m in cases:
        c = bridge.decode(ct).value
        verdict = ct.decrypt_integer()[1]
        assert int(verdict) == int(key.classify(c, m))
        kinds[verdict] += 1
        noise_bits = max(noise_bits, abs(key.noisy(c)).bit_length())
    assert kinds == {Verdict.EXACT: 2, Verdict.PLAINTEXT_OVERFLOW: 1, Verdict.NOISE_OVERFLOW: 1}
    s = ctx.stats()
    assert (s.encryptions, s.decryptions) == (2, 4)
    assert (s.additions, s.multiplications, s.int_multiplications) == (2, 3, 1)
    assert (s.exact, s.plaintext_overflows, s.noise_overflows, s.unclassified) == (2, 1, 1, 0)
    assert s.overflows == 2
    assert s.max_noise_bits == noise_bits
    assert s.max_plaintext_bits == 41  # |m| = 2^40 is the largest plaintext of the run
    ctx.reset_stats()
    assert ctx.stats().decryptions == 0 and ctx.stats().overflows == 0


def _check_unknown(ct, key: dyer.Key) -> None:
    """A saturated shadow: C decrypts as the model does and claims no verdict."""
    d = bridge.decode(ct)
    assert d.flags & 0x02 and d.shadow is None  # CIPHER_CT_SHADOW_SATURATED
    assert key.classify(d.value, d.shadow) is dyer.Verdict.UNKNOWN
    assert ct.decrypt_integer() == (key.decrypt(d.value), Verdict.UNKNOWN)


def test_saturated_shadow_is_unclassified(built_lib_dir):
    with Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=1, expose_key=True) as ctx:
        key = bridge.dyer_key(ctx)
        x = ctx.encrypt_integer(1 << 16)
        for _ in range(6):  # |m| = 2^1024 outgrows the shadow's V limbs
            x = x * x
        assert (1 << 1024).bit_length() > 32 * ctx.value_limbs
        ctx.reset_stats()
        _check_unknown(x, key)
        # x - x of the saturated x cancels: it decrypts (correctly) to 0, no overflow claimed
        zero = x - x
        _check_unknown(zero, key)
        assert zero.decrypt_integer()[0] == 0
        # a product with an exact zero is an exact zero again
        assert (x * 0).decrypt_integer() == (0, Verdict.EXACT)
        s = ctx.stats()
        assert (s.decryptions, s.unclassified, s.exact, s.overflows) == (4, 3, 1, 0)


def test_diagnosis_off_gives_unknown_and_no_shadow(built_lib_dir):
    with Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=21, diagnose=False) as ctx:
        a = ctx.encrypt_integer(5)
        assert bridge.decode(a).shadow is None
        assert (a * a).decrypt_integer() == (25, Verdict.UNKNOWN)
        s = ctx.stats()
        assert (s.exact, s.plaintext_overflows, s.noise_overflows) == (0, 0, 0)
        assert s.unclassified == s.decryptions == 1


def test_paillier_plaintext_overflow_past_n_half(built_lib_dir):
    with Context("paillier", lambda_=512, seed=23, expose_key=True) as ctx:
        key: paillier.Key = bridge.paillier_key(ctx)
        top = key.n // 2  # the largest encodable |m|
        a = ctx.encrypt_integer(top)
        assert a.decrypt_integer() == (top, Verdict.EXACT)
        two = a + a
        assert key.decrypt(bridge.decode(two).value) == 2 * top - key.n
        assert two.decrypt_integer() == (2 * top - key.n, Verdict.PLAINTEXT_OVERFLOW)
        assert ctx.stats().plaintext_overflows == 1
