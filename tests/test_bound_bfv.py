"""The BFV bound (encdyn.bound_bfv) against measured runs of seal-bfv: the predicted noise budget
left after a chain of d - 1 products summed n times is SEAL's measured invariant noise budget
within 3 bits (and at most 1 bit per product more cautious); a predicted positive budget
decrypts exactly and a spent one is a noise overflow; the plaintext side L keeps n L^d < t/2."""

from __future__ import annotations

import pytest

from encdyn import cli
from encdyn.bound_bfv import bfv_bound
from encdyn.cipher import Context, Verdict

CASES = [(20, 109, 2, 1), (20, 109, 2, 6), (24, 109, 3, 2), (30, 218, 3, 5), (40, 218, 3, 4), (40, 218, 4, 1),
         (32, 438, 5, 3)]


@pytest.fixture(scope="module")
def available(built_lib_dir) -> None:
    if not (built_lib_dir / "libcipher_seal-bfv.so").exists():
        pytest.skip("seal-bfv is not built (scripts/setup.sh builds SEAL)")


@pytest.mark.parametrize(("rho", "rho_prime", "degree", "terms"), CASES)
def test_budget_matches_seal(available, rho, rho_prime, degree, terms):
    b = bfv_bound(128, rho, rho_prime, degree, terms)
    ctx = Context("seal-bfv", lambda_=128, rho=rho, rho_prime=rho_prime, resolution=1.0, seed=2)
    prod = ctx.encrypt_integer(1)
    for _ in range(degree - 1):
        prod = prod * ctx.encrypt_integer(1)
    total = prod
    for _ in range(terms - 1):
        total = total + prod
    ctx.reset_stats()
    m, verdict = total.decrypt_integer()
    measured = b.data_bits - rho - ctx.stats().max_noise_bits
    if b.budget_left > 3:
        assert (m, verdict) == (terms, Verdict.EXACT)
        # the fit errs on the safe side at large N: within 3 bits, plus up to 1 per product above
        assert -3 <= measured - b.budget_left <= 3 + (degree - 1), (measured, b.budget_left)
    elif b.budget_left < -3:
        assert verdict == Verdict.NOISE_OVERFLOW
    assert terms * (2**b.log2_L) ** degree < 2 ** (rho - 1)


def test_cli_bound_names_the_side(available, capsys):
    assert cli.main(["bound", "--scheme", "seal-bfv", "--lambda", "128", "--rho", "40", "--rho-prime", "218",
                     "--degree", "4", "--terms", "1"]) == 0
    out = capsys.readouterr().out
    assert "minimum: noise" in out and "none: the noise budget is spent" in out
    assert cli.main(["bound", "--scheme", "seal-bfv", "--lambda", "128", "--nu", "3", "--degree", "2",
                     "--terms", "1"]) == 2


def test_sweep_predictor_uses_the_bfv_bound(available):
    """A sweep over seal-bfv predicts with the BFV bound (examples/studies/bfv_map.toml): a
    factor past L is a plaintext overflow, a spent budget a noise overflow whatever the factor."""
    from encdyn.sweep.predict import Polynomial, Predictor

    torque = Polynomial(2, 6, "test")
    assert Predictor._bfv(2.0**8, 128, 22, 109, torque).passed  # L = 2^8.19, 6 bits of budget left
    assert Predictor._bfv(2.0**9, 128, 22, 109, torque).failure == "plaintext_overflow"
    assert Predictor._bfv(2.0, 128, 30, 100, torque).failure == "noise_overflow"


def test_sweep_rows_report_seal_security():
    """A sweep row of a SEAL point gives q's bits and the level SEAL checked, not Dyer's sizes."""
    from encdyn.sweep.point import key_sizes

    seal = {"controller.cipher": "seal-bfv", "controller.lambda": 128, "controller.rhoPrime": 109}
    assert key_sizes(seal) == (109, 128.0)
    dyer = {"controller.cipher": "dyer", "controller.lambda": 128, "controller.rhoPrime": 32}
    assert key_sizes(dyer)[0] == 128**2 // 32
