"""`encdyn audit` on the split examples (the Dyer key recovered from what the evaluator saw, exit 1,
verified against the key holders' key and their plaintexts) and on variants built here: a key
holder in test-bed mode, one ciphertext wired to two inputs, a run that fails, an evaluator fed
a plaintext signal; bad input exits 2."""

from __future__ import annotations

import json

import pytest
from fmus.build import build_block
from fmus.fixtures import write_graph

from encdyn import cli
from encdyn.cipher import Context

GENERIC = ("no component runs in test-bed mode (diagnose = true)",
           "only ciphertexts and the public file reached it",
           "no ciphertext carries a diagnostic shadow",
           "every Integer is part of a well-formed ciphertext of the public key (cipher_unpack)",
           "no ciphertext repeats anywhere (all signals, steps and directions)",
           "no two ciphertexts differ by less than 2^{half} modulo the modulus (noise reuse)",
           "no encrypt or decrypt attempted on its public context")
LATTICE = "the key does not fall to lattice reduction (Dyer: q from LLL, κ from a gcd)"


def audit(capsys, *args: str) -> tuple[int, list[str]]:
    code = cli.main(["audit", *map(str, args)])
    return code, capsys.readouterr().out.splitlines()


def variant(repo_root, tmp_path, name: str, edit) -> str:
    """A copy of an example with absolute paths, edited, 0.2 s long (50 points)."""
    examples = repo_root / "examples"
    g = json.loads((examples / f"{name}.json").read_text())
    for c in g["components"].values():
        c["fmu"] = str((examples / c["fmu"]).resolve())
        if "publicFile" in c["parameters"]:
            c["parameters"]["publicFile"] = str(examples / c["parameters"]["publicFile"])
    del g["reference"]  # the audit compares with nothing
    g["experiment"]["stop"] = 0.2
    edit(g)
    return str(write_graph(tmp_path / f"{name}_variant.json", g))


# (ciphertext connections in and out) x (points), N's bits, the lattice's t and nu = rho' - rho;
# teleop_split's 6 gains cross once, at initialization, so its kappa comes from a signal whose
# plaintext stays put for a few samples (the plants at rest before the force starts)
@pytest.mark.parametrize("name, seen, wire_bits, t, nu",
                         [("teleop_split", 10 * 1001 + 6, 512, 8, 31),
                          ("duffing_split", 13 * 2001, 1820, 11, 35)])
def test_the_dyer_key_falls_on_both_split_examples(repo_root, tmp_path, capsys, name, seen, wire_bits, t,
                                                   nu):
    graph = repo_root / "examples" / f"{name}.json"
    report = tmp_path / "findings.json"
    code, lines = audit(capsys, graph, "--json", report)
    assert code == 1
    assert lines[0] == f"audit {graph}: evaluator 'cloud', the graph as given"
    generic = [c.format(half=wire_bits // 2) for c in GENERIC]
    assert [line.split(" (")[0] for line in lines[1:8]] == [f"  clean  {c.split(' (')[0]}" for c in generic]
    found = lines[8]
    assert found.startswith(f"  FOUND  {LATTICE}: key recovered from {t} ciphertexts in ")
    # the recovered p and kappa equal the key holders' (from their seed); every ciphertext in and
    # out decrypts with them to what the key holders' own key gives
    assert found.endswith(f"N = p·q, κ of {nu} bits; p and κ are the key holders'; all {seen} recorded "
                          "ciphertexts decrypt to what the key holders encrypted")
    assert lines[-1] == "1 finding"
    written = json.loads(report.read_text())
    assert written["findings"] == 1 and written["checks"][-1]["finding"] == found.split(f"{LATTICE}: ")[1]


def test_a_key_holder_in_test_bed_mode_is_a_finding_not_overridden(repo_root, tmp_path, capsys):
    def diagnose(g):
        g["components"]["site_m"]["parameters"]["diagnose"] = True

    code, lines = audit(capsys, variant(repo_root, tmp_path, "teleop_split", diagnose))
    assert code == 1
    assert (f"  FOUND  {GENERIC[0]}: site_m.diagnose = true: its ciphertexts carry their plaintext as a "
            "shadow to whoever receives them") in lines
    assert (f"  FOUND  {GENERIC[2]}: 208 ciphertexts carry the diagnostic flag, the first entering on "
            "'site_m.cxm' at point 0: its shadow holds the plaintext") in lines  # 4 signals x 51, 4 gains


def test_one_ciphertext_wired_to_two_inputs_is_a_repeat(repo_root, tmp_path, capsys):
    def twice(g):
        for c in g["connections"]:
            if c["to"] == "cloud.cvm":
                c["from"] = "site_m.cxm"

    code, lines = audit(capsys, variant(repo_root, tmp_path, "teleop_split", twice))
    assert code == 1
    repeat = next(line for line in lines if line.startswith(f"  FOUND  {GENERIC[4]}"))
    assert repeat.startswith(f"  FOUND  {GENERIC[4]}: 51 pairs of equal ciphertexts: ")  # every point
    assert "'site_m.cxm' at point" in repeat


def test_a_failed_audit_run_exits_1(repo_root, capsys):
    # a key whose ciphertexts do not fit the key holder's 22-Integer variables: its initialization fails
    code, lines = audit(capsys, repo_root / "examples" / "teleop_split.json", "--set", "site_m.lambda=256",
                        "--set", "site_m.rhoPrime=36")
    assert code == 1
    assert lines[1].startswith("  FOUND  the graph runs: the audit run failed, so nothing can be certified: ")
    assert lines[-1] == "1 finding"


def test_an_evaluator_fed_a_plaintext_signal_is_found(repo_root, tmp_path, capsys):
    # a stand-in evaluator (a test FMU with a 22-limb ciphertext input, a Real input and a
    # publicFile) gets the local key holder's ciphertext of xm, and xm itself in the clear
    spy = build_block(tmp_path, "TestLimbs22", feedthrough=False, limbs=22)
    public = str(repo_root / "examples" / "keys" / "teleop_split.pub")
    with Context.from_key_file(public, want="public") as ctx:
        key_id = int(ctx.key_id[:8], 16)

    def spied(g):
        g["components"]["spy"] = {"fmu": str(spy), "parameters": {
            "publicFile": public, "key": key_id - (1 << 32) if key_id >= 1 << 31 else key_id}}
        g["connections"] += [{"from": "site_m.cxm", "to": "spy.w"}, {"from": "local.x", "to": "spy.u"}]
        g["experiment"]["order"].append("spy")

    code, lines = audit(capsys, variant(repo_root, tmp_path, "teleop_split", spied), "--component", "spy")
    assert code == 1
    assert (f"  FOUND  {GENERIC[1]}: input 'spy.u' is fed 'local.x', a Real, not a ciphertext: that signal "
            "reaches the evaluator in the clear") in lines
    assert f"  FOUND  {GENERIC[6]}: it has no output refusedCalls, so its refused calls cannot be counted" \
        in lines


@pytest.mark.parametrize("args, expected", [
    (["--component", "nobody"], "--component nobody: no component 'nobody'"),
    (["--component", "site_m"], "component 'site_m': no publicFile set"),
])
def test_bad_audit_input_exits_2(repo_root, capsys, args, expected):
    assert cli.main(["audit", str(repo_root / "examples" / "teleop_split.json"), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("encdyn audit: error: ") and expected in err
