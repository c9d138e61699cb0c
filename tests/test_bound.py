"""Eq. (1) against values worked out by hand (exponents chosen so that the d-th roots are exact)."""

from __future__ import annotations

import json
import math

import pytest

from encdyn.bound import bound
from encdyn.cli import main
from encdyn.errors import UserError


def test_paper_duffing_parameters():
    # lambda=256, nu=35, d=3, n=4: kappa=2^34, p=2^255.
    # L = 2^(34/3)/5 = 516.0637...; R = 2^85/5 - 2^68 = 7736830097628447365293670.4
    b = bound(256, 35, 3, 4)
    assert b.L == pytest.approx(2 ** (34 / 3) / 5, rel=1e-12)
    assert b.L == pytest.approx(516.06366, rel=1e-7)
    assert b.R == pytest.approx(7736830097628447365293670.4, rel=1e-12)
    assert b.minimum == "L" and not b.R_negative
    assert b.M == pytest.approx(b.L)


def test_left_side_is_minimum_with_exact_roots():
    # lambda=193, nu=31, d=3, n=3: L = 2^10/4 = 256; R = 2^64/4 - 2^60 = 3*2^60.
    b = bound(193, 31, 3, 3)
    assert b.L == 256.0
    assert b.R == pytest.approx(3 * 2.0**60, rel=1e-12)
    assert (b.minimum, b.M) == ("L", 256.0)


def test_negative_right_side_is_reported():
    # lambda=121, nu=31, d=3, n=1: R = 2^40/2 - 2^60 < 0, so min is R and M = 2^60 - 2^39.
    b = bound(121, 31, 3, 1)
    assert b.R_negative and b.R_sign == -1
    assert b.minimum == "R"
    assert b.M == pytest.approx(2.0**60 - 2.0**39, rel=1e-12)
    assert "cannot hold for any value" in b.note()


def test_right_side_exactly_zero():
    # lambda = 2 nu, d = n = 1: R = 2^39/2 - 2^38 = 0, decided with integers, not floats.
    b = bound(40, 20, 1, 1)
    assert b.R_sign == 0 and b.R == 0.0 and b.M == 0.0 and b.minimum == "R"


def test_huge_lambda_in_log_space():
    # lambda=4097: p = 2^4096 overflows a float; log2 R = log2(2^4095 - 2^38) ~ 4095.
    b = bound(4097, 20, 1, 1)
    assert b.log2_L == 18.0
    assert b.log2_abs_R == pytest.approx(4095.0, abs=1e-9)
    assert math.isinf(b.R) and b.minimum == "L" and b.M == 2.0**18


def test_paper_empirical_line_is_the_sign_change_of_R():
    # R = 0 when (lambda-1)/d - log2(n+1) = 2(nu-1): for d=3, n=4 at lambda ~ 6 nu + 2.
    nu = 32
    assert bound(6 * nu + 1, nu, 3, 4).R_negative
    assert not bound(6 * nu + 3, nu, 3, 4).R_negative


def test_invalid_parameters():
    with pytest.raises(UserError, match="degree must be an integer >= 1"):
        bound(256, 35, 0, 4)


def test_cli_json(capsys):
    assert main(["bound", "--lambda", "193", "--nu", "31", "--degree", "3", "--terms", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["lambda"] == 193 and out["L"] == 256.0 and out["minimum"] == "L"
    assert out["R_negative"] is False


def test_cli_text_warns_on_negative_R(capsys):
    assert main(["bound", "--lambda", "121", "--nu", "31", "--degree", "3", "--terms", "1"]) == 0
    assert "WARNING: R <= 0" in capsys.readouterr().out


def test_cli_bad_value_exits_2(capsys):
    assert main(["bound", "--lambda", "1", "--nu", "31", "--degree", "3", "--terms", "1"]) == 2
    assert "lambda must be an integer >= 2" in capsys.readouterr().err


def test_cli_reads_degree_and_terms_from_the_fmu(capsys, built_fmu_dir):
    # DuffingEncrypted's v_next = Ts a + v with a a sum of 4 products of scale-1 ciphertexts:
    # degree 3 (Ts x factor x signal), 4 + 1 = 5 monomials (docs/fmus.md derives the same)
    fmu = str(built_fmu_dir / "DuffingEncrypted.fmu")
    assert main(["bound", "--lambda", "256", "--nu", "35", "--fmu", fmu, "--output", "v", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["degree"], out["terms"]) == (3, 5)
    assert out["log2_L"] == pytest.approx(34 / 3 - math.log2(6))


@pytest.mark.parametrize(("extra", "message"), [
    (["--fmu", "{dir}/DuffingEncrypted.fmu", "--output", "a"], "'a' is not an encrypted output of this FMU "
     "(annotated: v, x)"),
    (["--fmu", "{dir}/DuffingPlain.fmu", "--output", "x"], "the FMU has no EncDyn annotation"),
    (["--fmu", "{dir}/DuffingEncrypted.fmu"], "expected --output NAME"),
    (["--fmu", "{dir}/DuffingEncrypted.fmu", "--output", "v", "--degree", "3"], "not both"),
    (["--output", "v"], "--output: needs --fmu"),
    ([], "expected --degree and --terms, or --fmu FMU --output NAME"),
])
def test_cli_fmu_mistakes_exit_2(capsys, built_fmu_dir, extra, message):
    args = [a.format(dir=built_fmu_dir) for a in extra]
    assert main(["bound", "--lambda", "256", "--nu", "35", *args]) == 2
    assert message in capsys.readouterr().err
