"""End to end on the built FMUs: every example runs; the encrypted Duffing example passes at its
defaults; past the bound it fails with overflow events; `encdyn run` writes what it promises."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from encdyn import cli
from encdyn.cipher import Context
from encdyn.commands import run as run_cmd
from encdyn.fmucache import FmuCache
from encdyn.references import duffing
from encdyn.results import read_table
from encdyn.runner import run_graph

SUMMARY_KEYS = {"graph", "algorithm", "parameters", "error_l2_percent", "max_abs_error", "overflow_events",
                "overflow_first", "max_plaintext_bits", "max_noise_bits", "cycle_time_us",
                "component_step_us", "criteria", "pass", "failure", "unclassified_decryptions"}
EXAMPLES = ("duffing_plain", "duffing_encrypted", "teleop_plain", "teleop_encrypted")


def s_params(summary: dict) -> dict[str, float]:
    return {k.split(".", 1)[1]: v for k, v in summary["parameters"].items() if k.startswith("osc.")}


def _copy_examples(repo_root: Path, fmu_dir: Path, dest: Path, stop: dict[str, float]) -> dict[str, Path]:
    """The examples with absolute FMU paths and shorter stop times, side by side in dest."""
    out = {}
    for name in EXAMPLES:
        g = json.loads((repo_root / "examples" / f"{name}.json").read_text())
        for c in g["components"].values():
            c["fmu"] = str(fmu_dir / Path(c["fmu"]).name)
        g["experiment"]["stop"] = stop[name.split("_")[0]]
        out[name] = dest / f"{name}.json"
        out[name].write_text(json.dumps(g))
    return out


@pytest.fixture(scope="module")
def examples(built_fmu_dir, repo_root, tmp_path_factory):
    return _copy_examples(repo_root, built_fmu_dir, tmp_path_factory.mktemp("examples"),
                          {"duffing": 5.0, "teleop": 1.0})


@pytest.mark.parametrize("name", EXAMPLES)
def test_each_example_runs(examples, name):
    s = run_graph(examples[name]).summary
    assert SUMMARY_KEYS <= set(s)
    # every example passes its own criteria against its reference (teleoperation included)
    assert s["pass"] and s["failure"] is None and s["message"] is None, s
    assert s["error_l2_percent"] is not None and s["overflow_events"]["total"] == 0
    assert s["error_l2_percent"] <= s["criteria"]["error_percent"]


def test_the_examples_run_as_shipped_from_the_repository(built_fmu_dir, repo_root):
    # relative FMU paths (../build/fmus) resolve against the graph file
    assert run_graph(repo_root / "examples" / "duffing_plain.json").summary["pass"]


def test_encrypted_duffing_passes_at_its_defaults_and_fails_past_the_bound(examples, tmp_path, capsys):
    out = tmp_path / "ok"
    assert cli.main(["run", str(examples["duffing_encrypted"]), "--out", str(out), "--plot"]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("PASS ") and str(out / "summary.json") in line
    s = json.loads((out / "summary.json").read_text())
    assert s["pass"] and s["overflow_events"] == {"plaintext": 0, "noise": 0, "total": 0}
    assert s["overflow_first"] is None
    assert s["max_noise_bits"] > 0 and s["max_plaintext_bits"] > 0
    assert s["unclassified_decryptions"] == 0 and "unclassified" not in line  # diagnosis on: all checked
    assert s["parameters"]["osc.lambda"] == 256 and s["parameters"]["osc.seed"] == 1
    assert {p.name for p in out.glob("*.png")} == {"time_series.png", "phase_osc.png"}
    table = read_table(out / "results.csv")
    assert list(table)[:5] == ["time", "osc.x", "osc.x:ref", "osc.v", "osc.v:ref"]
    assert np.max(np.abs(table["osc.x"] - table["osc.x:ref"])) == s["max_abs_error"]["osc.x"]
    euler = duffing.euler(s_params(s), table["time"])  # the reference column is eqs (3)-(5)
    assert np.array_equal(table["osc.x:ref"], euler["x"])

    bad = tmp_path / "bad"
    argv = ["run", str(examples["duffing_encrypted"]), "--out", str(bad), "--set", "osc.lambda=128",
            "--set", "osc.rhoPrime=36"]
    assert cli.main(argv) == 1
    s = json.loads((bad / "summary.json").read_text())
    # lambda=128 is past the noise bound from the first update (tests/test_fmu_duffing.py); the
    # garbage state then overflows the plaintext too, but the failure is the first kind
    assert s["overflow_events"]["plaintext"] > 0 and s["overflow_events"]["noise"] > 0
    assert not s["pass"] and s["failure"] == "noise_overflow"
    first_point = s["start"] + s["step"]
    assert s["overflow_first"] == {"kind": "noise_overflow", "time": first_point, "component": "osc"}
    assert capsys.readouterr().out.startswith("FAIL (noise_overflow) ")


def test_a_run_without_diagnosis_says_its_decryptions_were_not_checked(examples, tmp_path, capsys):
    out = tmp_path / "off"
    argv = ["run", str(examples["duffing_encrypted"]), "--out", str(out), "--set", "osc.diagnose=false"]
    assert cli.main(argv) == 0  # not a failure: the error still judges the run (docs/graph.md)
    line = capsys.readouterr().out.strip()
    s = json.loads((out / "summary.json").read_text())
    steps = round((s["stop"] - s["start"]) / s["step"])
    assert s["steps_done"] == steps and s["step"] == s["parameters"]["osc.Ts"]  # one update per step
    # two decryptions (v and x) per update, none classified, so no overflow counted either
    assert s["unclassified_decryptions"] == 2 * steps
    assert s["overflow_events"]["total"] == 0 and s["pass"]
    assert f"overflow events 0 ({2 * steps} decryptions unclassified: diagnosis off)" in line


def test_unclassified_decryptions_with_diagnosis_on_are_named_unchecked():
    # a plaintext past its shadow leaves a decryption unclassified although diagnose is true
    s = {"unclassified_decryptions": 3, "parameters": {"osc.diagnose": True, "osc.seed": 1}}
    assert run_cmd.unclassified_text(s) == " (3 decryptions unclassified: not checked for overflow)"
    assert run_cmd.unclassified_text(dict(s, unclassified_decryptions=0)) == ""


@pytest.mark.parametrize("name, setting", [("duffing_encrypted", "osc.cipher=paillier"),
                                           ("teleop_encrypted", "controller.cipher=paillier")])
def test_an_fmu_error_is_reported_with_the_fmus_log(examples, tmp_path, capsys, name, setting):
    # the FMU fails at initialization: no step completes, so there is nothing to compare with the
    # reference (a model reference, a reference graph), and the FMU failure is what is reported.
    # (A step that is not a multiple of Ts no longer gets this far: the graph check refuses it; nor
    # does a backend the library refuses, cipher = 'nosuch': the orchestrator checks the cipher
    # parameters first. Paillier passes that check and the FMU refuses it: it cannot multiply.)
    comp = setting.split(".")[0]
    model = {"osc": "DuffingEncrypted", "controller": "TeleopControllerEncrypted"}[comp]
    out = tmp_path / "err"
    assert cli.main(["run", str(examples[name]), "--out", str(out), "--set", setting]) == 1
    captured = capsys.readouterr()
    head = f"component '{comp}' ({model}): fmi2ExitInitializationMode returned Error at t=0"
    assert captured.err.startswith(f"encdyn run: {head}\nFMU log:\n")
    assert "cannot multiply ciphertexts" in captured.err.split("FMU log:")[1]
    assert "is not a variable" not in captured.err
    assert captured.out.startswith("FAIL (fmu_error) ")
    assert "no step completed, nothing compared" in captured.out
    # both files whole (written through a temporary name: none is left behind)
    assert sorted(p.name for p in out.iterdir()) == ["results.csv", "summary.json"]
    s = json.loads((out / "summary.json").read_text())
    assert (s["pass"], s["failure"], s["steps_done"]) == (False, "fmu_error", 0)
    assert s["message"].startswith(head) and "cannot multiply" in s["message"].split("FMU log:")[1]
    assert s["error_l2_percent"] is None and s["max_abs_error"] == {} and s["overflow_first"] is None
    assert all(len(col) == 0 for col in read_table(out / "results.csv").values())


def test_summary_holds_every_parameter_and_no_key_material(examples):
    s = run_graph(examples["teleop_encrypted"]).summary
    p = s["parameters"]
    assert (p["controller.lambda"], p["controller.rho"], p["controller.rhoPrime"]) == (128, 1, 32)
    # the same seed gives the same key: its secret values must appear nowhere in the summary
    with Context("dyer", lambda_=128, rho=1, rho_prime=32, resolution=p["controller.resolution"],
                 seed=p["controller.seed"], expose_key=True) as twin:
        secrets = [twin.secret_export(name) for name in ("p", "kappa", "q")]
    text = json.dumps(s)
    assert all(str(v) not in text for v in secrets)
    assert set(s["component_step_us"]) == {"local", "controller", "remote"}


@pytest.mark.parametrize("name, override", [("duffing_encrypted", {"osc.alpha": 2.0}),
                                            ("teleop_encrypted", {"controller.kp": 200.0})])
def test_reused_instances_reproduce_a_fresh_run(examples, name, override):
    # what sweeps rely on: fmi2Reset brings an instance back to its defaults and its seeded keys
    fresh = run_graph(examples[name]).table
    with FmuCache(reuse_instances=True) as cache:
        run_graph(examples[name], override, cache=cache)
        again = run_graph(examples[name], cache=cache).table
        assert all(len(pool) == 1 for pool in cache._pool.values())
    for col in fresh:
        assert np.array_equal(fresh[col], again[col]), col


def test_inspect_shows_an_fmu_and_a_resolved_graph(built_fmu_dir, examples, capsys):
    assert cli.main(["inspect", str(built_fmu_dir / "DuffingEncrypted.fmu")]) == 0
    out = capsys.readouterr().out
    assert "DuffingEncrypted (FMI 2.0 Co-Simulation)" in out
    assert "  lambda: Integer = 256" in out and "  rhoPrime: Integer = 36" in out
    assert "  overflowNoise: Integer" in out
    assert cli.main(["inspect", str(examples["teleop_plain"]), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["experiment"]["order"] == ["local", "remote", "controller"]
    assert info["experiment"]["steps"] == 250
    kp = info["components"]["controller"]["parameters"]["kp"]
    assert kp["set"] is False and kp["value"] > 0  # the FMU's default, resolved
    assert cli.main(["inspect", str(examples["teleop_plain"]).replace(".json", ".txt")]) == 2
