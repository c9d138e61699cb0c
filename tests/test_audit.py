"""`encdyn audit` on the split examples (clean, exit 0) and on leaky variants built here (exit 1,
the finding named): an evaluator fed a plaintext signal, and one fed diagnostic ciphertexts."""

from __future__ import annotations

import json

import pytest
from fmus.build import build_block
from fmus.fixtures import write_graph

from encdyn import cli
from encdyn.cipher import Context

CHECKS = ("only ciphertexts and the public file reached it",
          "every Integer is part of a well-formed ciphertext below N, without diagnostic flag",
          "no ciphertext of one signal repeats across steps",
          "no encrypt or decrypt attempted on its public context")


def audit(capsys, *args: str) -> tuple[int, list[str]]:
    code = cli.main(["audit", *map(str, args)])
    return code, capsys.readouterr().out.splitlines()


@pytest.mark.parametrize("name", ["teleop_split", "duffing_split"])
def test_the_split_examples_are_clean(repo_root, capsys, name):
    code, lines = audit(capsys, repo_root / "examples" / f"{name}.json")
    assert code == 0, lines
    graph = repo_root / "examples" / f"{name}.json"
    assert lines[0] == f"audit {graph}: evaluator 'cloud', diagnose = false everywhere"
    assert [line.split(" (")[0] for line in lines[1:5]] == [f"  clean  {c}" for c in CHECKS]
    assert lines[-1] == "clean"


def test_diagnostic_ciphertexts_reaching_the_evaluator_are_found(repo_root, capsys):
    code, lines = audit(capsys, repo_root / "examples" / "teleop_split.json", "--set", "site_m.diagnose=true")
    assert code == 1
    assert (f"  FOUND  {CHECKS[1]}: entering on 'site_m.cxm' -> 'cloud.cxm' at point 0: it carries the "
            "diagnostic flag: its shadow holds the plaintext") in lines
    assert lines[-1] == "1 finding"


def test_an_evaluator_fed_a_plaintext_signal_is_found(repo_root, tmp_path, capsys):
    # a stand-in evaluator (a test FMU with a 22-limb ciphertext input, a Real input and a
    # publicFile) gets the local key holder's ciphertext of xm, and xm itself in the clear
    spy = build_block(tmp_path, "TestLimbs22", feedthrough=False, limbs=22)
    examples = repo_root / "examples"
    g = json.loads((examples / "teleop_split.json").read_text())
    for c in g["components"].values():
        c["fmu"] = str((examples / c["fmu"]).resolve())
    public = str(examples / "keys" / "teleop_split.pub")
    g["components"]["cloud"]["parameters"]["publicFile"] = public
    del g["reference"]  # the audit compares with nothing
    with Context.from_key_file(public, want="public") as ctx:
        key_id = int(ctx.key_id[:8], 16)
    g["components"]["spy"] = {"fmu": str(spy), "parameters": {
        "publicFile": public, "key": key_id - (1 << 32) if key_id >= 1 << 31 else key_id}}
    g["connections"] += [{"from": "site_m.cxm", "to": "spy.w"}, {"from": "local.x", "to": "spy.u"}]
    g["experiment"]["order"].append("spy")
    path = write_graph(tmp_path / "leaky.json", g)
    code, lines = audit(capsys, path, "--component", "spy")
    assert code == 1
    assert (f"  FOUND  {CHECKS[0]}: input 'spy.u' is fed 'local.x', a Real, not a ciphertext: that signal "
            "reaches the evaluator in the clear") in lines
    assert f"  FOUND  {CHECKS[3]}: it has no output refusedCalls, so its refused calls cannot be counted" \
        in lines


@pytest.mark.parametrize("args, expected", [
    (["--component", "nobody"], "--component nobody: no component 'nobody'"),
    (["--component", "site_m"], "component 'site_m': no publicFile set"),
])
def test_bad_audit_input_exits_2(repo_root, capsys, args, expected):
    assert cli.main(["audit", str(repo_root / "examples" / "teleop_split.json"), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("encdyn audit: error: ") and expected in err
