"""The security estimate against NIST SP 800-57 Part 1 Table 2 (IFC column)."""

from __future__ import annotations

import pytest

from encdyn import security

NIST = [(1024, 80), (2048, 112), (3072, 128), (7680, 192), (15360, 256)]


@pytest.mark.parametrize(("bits", "level"), NIST)
def test_table_sizes_give_the_table_level(bits, level):
    est = security.estimate(bits)
    assert est.nist_interpolated == pytest.approx(level, abs=1e-9)
    assert est.nist_at_least == level
    assert est.level == pytest.approx(level, abs=1e-9)  # balanced factors: ECM is no cheaper


def test_between_table_sizes():
    est = security.estimate(1820, smallest_factor_bits=1564)
    assert (est.nist_at_least, est.nist_below) == (80, 112)
    assert 80 < est.nist_interpolated < 112
    assert "at least 80, below 112" in est.describe()
    sizes = range(1024, 15361, 64)
    levels = [security.nist_level(b) for b in sizes]
    assert levels == sorted(levels) and len(set(levels)) == len(levels)


def test_outside_the_table():
    assert security.estimate(512).nist_at_least is None
    assert security.nist_level(512) < 80
    assert security.estimate(20000).nist_below is None and security.nist_level(20000) > 256
    assert "below 80" in security.estimate(512).describe()


def test_gnfs_and_ecm_heuristics_hand_values():
    # log2 exp((64/9)^(1/3) (ln N)^(1/3) (ln ln N)^(2/3)) for N = 2^1024 is 86.77 (o(1) dropped);
    # log2 exp(sqrt(2 ln p ln ln p)) for p = 2^256 is 61.85.
    assert security.gnfs_bits(1024) == pytest.approx(86.766, abs=1e-3)
    assert security.ecm_bits(256) == pytest.approx(61.849, abs=1e-3)


def test_warnings():
    assert security.estimate(2048).warnings == ()
    small = security.estimate(1820, smallest_factor_bits=1564)
    assert any("under 2048" in w for w in small.warnings)
    unbalanced = security.estimate(1820, smallest_factor_bits=256)
    assert unbalanced.level == pytest.approx(unbalanced.ecm) and unbalanced.ecm < 80
    assert any("ECM" in w for w in unbalanced.warnings)
