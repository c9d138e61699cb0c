"""The pure-Python models themselves, against hand-derived numbers, before they judge the C code."""

from __future__ import annotations

import pytest
from pyref import dyer, limbs, paillier
from pyref.numbers import centred, is_probable_prime


@pytest.mark.parametrize(
    ("n", "prime"),
    [
        (2, True),
        (97, True),
        (561, False),  # Carmichael number
        (41041, False),  # Carmichael number
        (3215031751, False),  # strong pseudoprime to bases 2, 3, 5, 7
        (2**61 - 1, True),
        (2**67 - 1, False),  # 193707721 * 761838257287
        (2**127 - 1, True),
        (2**521 - 1, True),
        ((2**89 - 1) * (2**107 - 1), False),
    ],
)
def test_miller_rabin_known_numbers(n, prime):
    assert is_probable_prime(n) is prime


def test_centred_residues():
    assert [centred(x, 7) for x in range(7)] == [0, 1, 2, 3, -3, -2, -1]
    assert centred(-10, 7) == -3


def test_dyer_model_hand_example():
    # kappa = 11, p = 1009, q = 13: Enc(3; s=2, r=5) = 3 + 22 + 5045 = 5070 < N = 13117.
    key = dyer.Key(p=1009, kappa=11, q=13)
    c = key.encrypt(3, 2, 5)
    assert c == 5070
    assert key.noisy(c) == 25 and key.decrypt(c) == 3
    assert key.noise_of(c, 3) == (2, 5)
    neg = key.encrypt(-4, 1, 0)  # -4 + 11 = 7
    assert key.decrypt(neg) == -4
    # 3 * -4 = -12 leaves (-5.5, 5.5): the noisy 25 * 7 = 175 = 16*11 - 1 decrypts to -1.
    assert key.decrypt(key.mul(c, neg)) == -1
    assert key.classify(key.mul(c, neg), -12) is dyer.Verdict.PLAINTEXT_OVERFLOW
    assert key.classify(c, None) is dyer.Verdict.UNKNOWN  # true plaintext unknown: no claim
    assert dyer.nu_eta(256, 1, 36) == (35, 1564)


def test_dyer_model_noise_overflow():
    key = dyer.Key(p=1009, kappa=11, q=13)
    c = key.encrypt(1, 10, 7)  # noisy integer 111
    sq = key.mul(c, c)  # 12321 > p/2: reduced mod p it is 12321 - 12*1009 = 213
    assert not key.bounds_hold(1, 111 * 111)
    assert key.decrypt(sq) == centred(213, 11) == 4
    assert key.classify(sq, 1) is dyer.Verdict.NOISE_OVERFLOW


def test_paillier_model_round_trip_and_homomorphism():
    key = paillier.Key(p=11, q=17)  # N = 187
    for m in range(-93, 94):
        assert key.decrypt(key.encrypt(m, 5)) == m
    a, b = key.encrypt(40, 3), key.encrypt(-55, 7)
    assert key.decrypt(key.add(a, b)) == -15
    assert key.decrypt(key.sub(a, b)) == 95 - 187
    assert key.decrypt(key.mul_int(a, -2)) == -80
    with pytest.raises(ValueError):
        key.encrypt(1, 11)


def test_limb_codec():
    value = (1 << 95) + (1 << 31) + 5
    ls = limbs.from_int(value, 3)
    assert ls == [(1 << 31) + 5 - (1 << 32), 0, -(1 << 31)]
    assert limbs.to_int(ls) == value
    assert all(-(1 << 31) <= x < 1 << 31 for x in ls)
    with pytest.raises(ValueError):
        limbs.from_int(1 << 96, 3)


def test_paillier_model_recovers_noise():
    key = paillier.Key(p=11, q=17)
    for m, r in ((5, 3), (-40, 100), (0, 186)):
        c = key.encrypt(m, r)
        assert key.noise_of(c, m) == r
        assert key.encrypt(m, key.noise_of(c, m)) == c
