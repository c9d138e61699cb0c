"""Split systems (docs/split.md) against their monolithic twins: key holders at the plants, a
keyless evaluator between them. Decryption below the bounds is exact, so while nothing
overflows the split trajectories must equal the monolithic FMUs' bit for bit, with `dyer` and
with `plain`; an overflow shows on the split side (the key holder's decryption) where and when
the monolithic FMU shows it; two keys in one system stop it at initialization."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from pyref import keyfile

from encdyn import cli
from encdyn.cipher import Context
from encdyn.runner import run_graph

# split example -> (its twin, {split column: twin column}, {split overrides for plain},
# {twin overrides for plain}, the cipher parameters of the key holders)
CASES = {
    "teleop_split": ("teleop_encrypted", {"local.x": "local.x", "local.v": "local.v", "remote.x": "remote.x",
                                          "remote.v": "remote.v", "site_m.tau": "controller.tau_m",
                                          "site_s.tau": "controller.tau_s", "remote.f_s": "remote.f_s"},
                     ("site_m", "site_s"), "controller", dict(lambda_=128, rho_prime=32)),
    "duffing_split": ("duffing_encrypted", {"sensor.x": "osc.x", "sensor.v": "osc.v"},
                      ("sensor",), "osc", dict(lambda_=256, rho_prime=36)),
}
# limbs of one ciphertext variable (docs/fmu_contract.md) x ciphertext connections in a step x 4 bytes
# (the teleoperation's 6 gains cross once, at initialization: its 8 signals and 2 commands per step)
BYTES = {"teleop_split": 22 * (4 + 4 + 2) * 4, "duffing_split": 63 * (11 + 2) * 4}


def keygen(out: Path, scheme: str, lambda_: int, rho_prime: int, seed: int = 1) -> Path:
    assert cli.main(["cipher", "keygen", "--scheme", scheme, "--lambda", str(lambda_), "--rho", "1",
                     "--rho-prime", str(rho_prime), "--resolution", "0.005", "--seed", str(seed),
                     "--out", str(out)]) == 0
    return out.with_name(out.name + ".pub")


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """Run from another directory: the graphs' key paths are relative to the graph file."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_split_example_equals_its_monolithic_twin_exactly(repo_root, elsewhere, name):
    twin, mapping, *_ = CASES[name]
    result = run_graph(repo_root / "examples" / f"{name}.json")
    s = result.summary
    assert s["pass"] and s["steps_done"] == result.graph.n_steps() and s["overflow_events"]["total"] == 0
    assert s["error_l2_percent"] == 0.0 and s["reference"].endswith(f"{twin}.json")
    for col in mapping:
        assert np.array_equal(result.table[col], result.table[col + ":ref"]), col
    assert s["ciphertext_bytes_per_step"] == BYTES[name]
    # split key holders default to diagnose = false: no shadow crosses to the evaluator
    assert s["diagnostic_ciphertexts"] is False


@pytest.mark.parametrize("name", sorted(CASES))
def test_with_plain_the_split_equals_the_plain_monolithic_twin_exactly(repo_root, elsewhere, name):
    twin, mapping, holders, cipher_comp, sizes = CASES[name]
    public = keygen(elsewhere / "plain", "plain", **sizes)
    split = run_graph(repo_root / "examples" / f"{name}.json",
                      {**{f"{h}.cipher": "plain" for h in holders}, "cloud.publicFile": str(public)})
    mono = run_graph(repo_root / "examples" / f"{twin}.json", {f"{cipher_comp}.cipher": "plain"})
    assert split.summary["failure"] is None and mono.summary["failure"] is None
    assert split.summary["parameters"][f"{holders[0]}.cipher"] == "plain"
    assert mono.summary["parameters"][f"{cipher_comp}.cipher"] == "plain"
    for col, twin_col in mapping.items():
        assert np.array_equal(split.table[col], mono.table[twin_col]), col
    # and equals the dyer twin too (its reference, which the overrides do not reach): the same
    # encodings, decrypted exactly
    assert np.array_equal(split.table[next(iter(mapping))], split.table[next(iter(mapping)) + ":ref"])


def test_a_noise_overflow_shows_at_the_key_holder_as_in_the_monolithic_fmu(repo_root, elsewhere):
    # lambda = 128 with rho' = 36 leaves the noise no room (docs/cli.md): the first step overflows
    public = keygen(elsewhere / "small", "dyer", 128, 36)
    split = run_graph(repo_root / "examples" / "duffing_split.json",
                      {"sensor.lambda": 128, "sensor.diagnose": True,
                       "cloud.publicFile": str(public)}).summary
    mono = run_graph(repo_root / "examples" / "duffing_encrypted.json", {"osc.lambda": 128}).summary
    assert mono["failure"] == "noise_overflow" and mono["overflow_first"]["component"] == "osc"
    assert split["failure"] == mono["failure"]
    assert split["overflow_first"] == {**mono["overflow_first"], "component": "sensor"}
    assert split["overflow_events"]["noise"] > 0 and split["max_noise_bits"] == mono["max_noise_bits"]


def test_two_keys_in_one_system_fail_initialization_naming_both_holders(repo_root, elsewhere, capsys):
    graph = repo_root / "examples" / "teleop_split.json"
    assert cli.main(["run", str(graph), "--set", "site_s.seed=2", "--out", str(elsewhere / "out")]) == 1
    err = capsys.readouterr().err
    assert "components 'site_m' and 'site_s' hold different keys: keyId" in err
    summary = json.loads((elsewhere / "out" / "summary.json").read_text())
    assert (summary["failure"], summary["steps_done"]) == ("fmu_error", 0)


def test_secrets_that_differ_under_one_public_part_fail_initialization_naming_both(repo_root, elsewhere,
                                                                                  capsys):
    # a second secret file of the same N and key id, with another 31-bit prime kappa (a valid key,
    # consistent checksums): the key id alone would pass it, and site_s would decrypt garbage
    public = keygen(elsewhere / "site.key", "dyer", 128, 32)
    key = elsewhere / "site.key"
    with Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=2, expose_key=True) as other:
        forged = keyfile.with_secret(key.read_text(), "kappa", str(other.secret_export("kappa")))
    (elsewhere / "forged.key").write_text(forged)
    (elsewhere / "forged.key").chmod(0o600)
    graph = repo_root / "examples" / "teleop_split.json"
    sets = {"site_m.keyFile": str(key), "site_s.keyFile": str(elsewhere / "forged.key"),
            "cloud.publicFile": str(public)}
    argv = [arg for k, v in sets.items() for arg in ("--set", f"{k}={v}")]
    assert cli.main(["run", str(graph), *argv, "--out", str(elsewhere / "out")]) == 1
    err = capsys.readouterr().err
    assert "components 'site_m' and 'site_s' hold different keys: secretId" in err
    assert "their public parts may agree, their secret values do not" in err


def test_inspect_lists_an_evaluator_whose_inputs_are_all_ciphertexts(built_fmu_dir, capsys):
    assert cli.main(["inspect", str(built_fmu_dir / "TeleopControllerCloud.fmu")]) == 0
    lines = capsys.readouterr().out.splitlines()
    inputs = lines.index("inputs:")
    cts = lines[inputs + 1:lines.index("outputs:")]
    assert len(cts) == 8 and all(": ciphertext, 22 Integer limbs " in line for line in cts)
    # the gains are ciphertext parameters, set once from the key holders' calculated parameters
    params = lines[lines.index("parameters:") + 1:inputs]
    assert sum(": ciphertext, 22 Integer limbs " in line for line in params) == 6
