"""`encdyn cipher info`: the reported values match an exposed twin context of the same seed,
the JSON keys are stable, bad parameters give the library's message and exit 2, and no key
material ever appears in the output."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from pyref import bridge, dyer

from encdyn import security
from encdyn.cipher import Context
from encdyn.cli import main

ARGS = ["cipher", "info", "--scheme", "dyer", "--lambda", "256", "--rho", "1", "--rho-prime", "36"]
JSON_KEYS = {
    "scheme",
    "parameters",
    "key_bits",
    "value_limbs",
    "ct_limbs",
    "wire_limbs",
    "key_id",
    "capabilities",
    "nu",
    "eta",
    "security",
}


def _info(capsys, *extra: str) -> tuple[int, str, str]:
    rc = main([*ARGS, "--seed", "71", *extra])
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.fixture(scope="module")
def twin(built_lib_dir):
    with Context("dyer", lambda_=256, rho=1, rho_prime=36, seed=71, expose_key=True) as ctx:
        yield ctx


def test_json_values_match_the_twin(capsys, twin):
    rc, out, _ = _info(capsys, "--json")
    assert rc == 0
    info = json.loads(out)
    assert set(info) == JSON_KEYS
    key = bridge.dyer_key(twin)
    assert info["parameters"] == {"lambda": 256, "rho": 1, "rho_prime": 36, "resolution": 0.005, "seed": 71}
    assert (info["nu"], info["eta"]) == dyer.nu_eta(256, 1, 36) == (35, 1564)
    assert info["key_bits"] == {
        "p": 256,
        "kappa": 35,
        "q": 1564,
        "N": key.n.bit_length(),
        "modulus": key.n.bit_length(),
    }
    assert (info["value_limbs"], info["ct_limbs"]) == (twin.value_limbs, twin.ct_limbs)
    assert (info["wire_limbs"], info["key_id"]) == (4 + twin.value_limbs, twin.key_id)
    assert info["capabilities"] == ["encrypted", "add", "sub", "mul", "mul_int", "diagnose"]
    est = security.estimate(key.n.bit_length(), 256)
    sec = info["security"]
    assert sec["level_bits"] == round(est.ecm, 1) == round(est.level, 1)
    assert (sec["nist_at_least"], sec["nist_below"]) == (80, 112)
    assert sec["modulus_bits"] == key.n.bit_length() and sec["smallest_factor_bits"] == 256
    assert any("under 2048" in w for w in sec["warnings"])
    # beside the factoring estimate, the lattice attack measured on a fresh key of these sizes:
    # t from lambda, rho, rho' (attacks.lattice), the key's p and kappa found exactly
    lat = sec["lattice_attack"]
    assert lat["key_recovered"] is True
    assert lat["ciphertexts"] == 1564 // (256 - 2 * 35 - 1) + 1 + 2 == lat["dimension"] - 1


def test_text_output(capsys, twin):
    rc, out, _ = _info(capsys)
    assert rc == 0
    rows = dict(line.split(None, 1) for line in out.splitlines() if not line.startswith("warning:"))
    assert rows["scheme"] == "dyer" and rows["nu"] == "35" and rows["eta"] == "1564"
    assert out.count("\nbits ") == 5
    assert f"limbs         {twin.ct_limbs} per ciphertext ({twin.value_limbs} value limbs)" in out
    assert "warning: the modulus has" in out and "NIST SP 800-57" in out


def test_no_key_material_in_output(capsys, twin):
    secrets = [str(twin.secret_export(w)) for w in ("p", "kappa", "q")]
    for extra in ((), ("--json",)):
        rc, out, err = _info(capsys, *extra)
        assert rc == 0
        for s in secrets:
            assert s not in out and s not in err


def test_paillier_and_plain(capsys, built_lib_dir):
    assert main(["cipher", "info", "--scheme", "paillier", "--lambda", "2048", "--seed", "72", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["key_bits"]["N"] == 2048 and info["key_bits"]["N2"] in (4095, 4096)
    assert "mul" not in info["capabilities"] and "nu" not in info
    assert info["parameters"] == {"lambda": 2048, "resolution": 0.005, "seed": 72}
    assert info["security"]["level_bits"] == 112 and info["security"]["warnings"] == []
    assert main(["cipher", "info", "--scheme", "plain", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["security"]["level_bits"] == 0 and "encrypted" not in info["capabilities"]


@pytest.mark.parametrize(
    ("extra", "code", "named"),
    [
        (["--rho-prime", "2"], "CIPHER_E_PARAM", ("nu", "rho")),
        (["--lambda", "16", "--rho-prime", "15"], "CIPHER_E_PARAM", ("eta",)),
        (["--resolution", "0"], "CIPHER_E_PARAM", ("resolution",)),
        (["--scheme", "nosuch"], "CIPHER_E_BACKEND", ("nosuch",)),
    ],
)
def test_bad_parameters_exit_2_with_the_library_message(capsys, built_lib_dir, extra, code, named):
    rc = main([*ARGS, *extra])
    captured = capsys.readouterr()
    assert rc == 2 and captured.out == ""
    assert captured.err.startswith("encdyn cipher: error: ") and code in captured.err
    assert any(n in captured.err for n in named)


def test_bad_parameters_no_traceback_from_the_console_script(built_lib_dir):
    proc = subprocess.run(
        [sys.executable, "-m", "encdyn.cli", *ARGS, "--rho-prime", "2"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and proc.stdout == ""
