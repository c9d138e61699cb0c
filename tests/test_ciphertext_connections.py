"""Ciphertext variables (Integer arrays name[1]..name[n]) and array connections, on the test FMUs
TestLimbs4/TestLimbs3 (z = w + n, held like a sampled model): what is moved, what is refused
(exit 2 naming both ends), how inspect, SSP and the byte count see a ciphertext."""

from __future__ import annotations

import json

import numpy as np
import pytest
from fmus.build import build_all
from fmus.fixtures import write_graph

from encdyn import cli
from encdyn.graph import LIMB_BYTES, expand_connection, load_graph, scalar_links
from encdyn.runner import run_graph


@pytest.fixture(scope="module")
def blocks(tmp_path_factory):
    return build_all(tmp_path_factory.mktemp("blocks"))


def limb_graph(blocks, connections, algorithm="jacobi", b="TestLimbs4"):
    """a (w unconnected: z = n = k at step k) -> b (z = w + n)."""
    return {
        "components": {"a": {"fmu": str(blocks["TestLimbs4"])}, "b": {"fmu": str(blocks[b])},
                       "h": {"fmu": str(blocks["TestHold"])}},
        "connections": connections,
        "experiment": {"start": 0.0, "stop": 0.5, "step": 0.1, "algorithm": algorithm},
        "record": ["a.z[1]", "b.z[1]", "b.z[2]", "b.z[3]"] + (["b.z[4]"] if b == "TestLimbs4" else []),
        "criteria": {"error_percent": 1.0, "cycle_time_us": 1e6},
    }


WHOLE = [{"from": "a.z", "to": "b.w"}]


@pytest.mark.parametrize("algorithm, delay", [("jacobi", 1), ("gauss-seidel", 0)])
def test_a_ciphertext_connection_moves_every_limb(blocks, algorithm, delay):
    table = run_graph(limb_graph(blocks, WHOLE, algorithm)).table
    k = np.arange(6)
    # b.w holds a.z = step count, one step late under Jacobi; b.z = b.w + b's own step count
    expected = np.maximum(k - delay, 0) + k
    assert np.array_equal(table["a.z[1]"], k)
    for i in range(1, 5):
        assert np.array_equal(table[f"b.z[{i}]"], expected), i


def test_limb_by_limb_connections_are_one_ciphertext_connection(blocks):
    limbwise = [{"from": f"a.z[{i}]", "to": f"b.w[{i}]"} for i in (3, 1, 4, 2)]
    g, whole = load_graph(limb_graph(blocks, limbwise)), load_graph(limb_graph(blocks, WHOLE))
    assert [(str(c.src), str(c.dst), c.limbs) for c in g.connections] == [("a.z", "b.w", 4)]
    assert scalar_links(g) == scalar_links(whole)
    assert np.array_equal(run_graph(limb_graph(blocks, limbwise)).table["b.z[2]"],
                          run_graph(limb_graph(blocks, WHOLE)).table["b.z[2]"])


def test_expansion_pairs_limb_i_with_limb_i_by_value_reference(blocks):
    g = load_graph(limb_graph(blocks, WHOLE))
    links = expand_connection(g.components, g.connections[0])
    src, dst = g.components["a"], g.components["b"]
    assert [(str(x.src), str(x.dst)) for x in links] == [(f"a.z[{i}]", f"b.w[{i}]") for i in range(1, 5)]
    # testblock.c: w[i] at value reference 10 + i - 1, z[i] at 14 + i - 1
    assert [(x.src_vr, x.dst_vr) for x in links] == [(13 + i, 9 + i) for i in range(1, 5)]
    assert [x.src_vr for x in links] == [src.variable(f"z[{i}]").valueReference for i in range(1, 5)]
    assert [x.dst_vr for x in links] == [dst.variable(f"w[{i}]").valueReference for i in range(1, 5)]


def test_bytes_per_step_count_every_ciphertext_wire(blocks):
    fan_out = limb_graph(blocks, [*WHOLE, {"from": "a.z", "to": "c.w"}, {"from": "a.y", "to": "b.u"}])
    fan_out["components"]["c"] = {"fmu": str(blocks["TestLimbs4"])}
    assert load_graph(fan_out).ciphertext_bytes_per_step() == 2 * 4 * LIMB_BYTES
    scalar_only = limb_graph(blocks, [{"from": "a.y", "to": "b.u"}])
    assert load_graph(scalar_only).ciphertext_bytes_per_step() == 0


BAD = {
    "different lengths": (WHOLE, "TestLimbs3",
                          "$.connections[0]: 'a.z' is a ciphertext of 4 Integer limbs but 'b.w' one of 3"),
    "ciphertext to a Real": ([{"from": "a.z", "to": "h.u"}], "TestLimbs4",
                             "$.connections[0]: 'a.z' is a ciphertext of 4 Integer limbs but 'h.u' is a "
                             "Real"),
    "a Real to a ciphertext": ([{"from": "h.y", "to": "b.w"}], "TestLimbs4",
                               "$.connections[0]: 'h.y' is a Real but 'b.w' is a ciphertext of 4 Integer"),
    "partial": ([{"from": "a.z[1]", "to": "b.w[1]"}, {"from": "a.z[2]", "to": "b.w[2]"}], "TestLimbs4",
                "$.connections[0]: 'a.z' -> 'b.w' is connected in 2 of its 4 limbs"),
    "limb to a scalar Integer": ([{"from": "a.n", "to": "b.w[1]"}], "TestLimbs4",
                                 "$.connections[0]: 'a.n' -> 'b.w[1]' connects one limb of a ciphertext "
                                 "('b.w') with a scalar"),
    "limbs crossed": ([{"from": "a.z[1]", "to": "b.w[2]"}], "TestLimbs4",
                      "$.connections[0]: 'a.z[1]' -> 'b.w[2]' connects limb 1 to limb 2"),
    "limbs of different lengths": ([{"from": f"a.z[{i}]", "to": f"b.w[{i}]"} for i in (1, 2, 3)],
                                   "TestLimbs3",
                                   "$.connections[0]: 'a.z[1]' -> 'b.w[1]': 'a.z' is a ciphertext of 4 "
                                   "Integer limbs but 'b.w' one of 3"),
    "a limb fed twice": ([*WHOLE, {"from": "a.z[2]", "to": "b.w[2]"}], "TestLimbs4",
                         "$.connections[1].to: input 'b.w[2]' is already fed by $.connections[0]"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_ciphertext_connections_exit_2_naming_both_ends(blocks, tmp_path, capsys, case):
    conns, b, expected = BAD[case]
    path = write_graph(tmp_path / "graph.json", limb_graph(blocks, conns, b=b))
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"encdyn run: error: {path}: {expected}"), err
    assert "Traceback" not in err and not out.exists()


def test_recording_a_whole_ciphertext_names_a_limb_instead(blocks, tmp_path, capsys):
    g = limb_graph(blocks, WHOLE)
    g["record"].append("b.w")
    path = write_graph(tmp_path / "graph.json", g)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert ("$.record[5]: 'b.w' is a ciphertext of 4 Integer limbs (expected a scalar variable here, "
            "e.g. its limb 'b.w[1]')") in capsys.readouterr().err


def test_inspect_shows_a_ciphertext_as_one_line_with_its_length(blocks, tmp_path, capsys):
    assert cli.main(["inspect", str(blocks["TestLimbs3"])]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "  w: ciphertext, 3 Integer limbs w[1]..w[3]" in lines
    assert "  z: ciphertext, 3 Integer limbs z[1]..z[3]" in lines
    assert not any("w[2]" in line or "z[2]" in line for line in lines)
    assert cli.main(["inspect", "--json", str(blocks["TestLimbs3"])]) == 0
    info = json.loads(capsys.readouterr().out)
    assert [(c["name"], c["causality"], c["limbs"]) for c in info["ciphertexts"]] == [
        ("w", "input", 3), ("z", "output", 3)]
    path = write_graph(tmp_path / "graph.json", limb_graph(blocks, WHOLE))
    assert cli.main(["inspect", str(path)]) == 0
    assert "  a.z -> b.w (ciphertext, 4 limbs)" in capsys.readouterr().out.splitlines()


def test_ssp_round_trip_keeps_a_ciphertext_connection(blocks, tmp_path):
    path = write_graph(tmp_path / "limbs.json", limb_graph(blocks, WHOLE))
    ssp, back = tmp_path / "limbs.ssp", tmp_path / "back" / "limbs.json"
    assert cli.main(["ssp", "export", str(path), str(ssp)]) == 0
    assert cli.main(["ssp", "import", str(ssp), str(back)]) == 0
    g = load_graph(back)
    assert [(str(c.src), str(c.dst), c.limbs) for c in g.connections] == [("a.z", "b.w", 4)]
    assert np.array_equal(run_graph(back).table["b.z[4]"], run_graph(path).table["b.z[4]"])


@pytest.mark.parametrize("stride, flagged", [(1, True), (4, False)])
def test_run_reports_ciphertext_bytes_and_diagnostic_flags(blocks, tmp_path, capsys, stride, flagged):
    # a.z[4] is the flags limb (cipher.h ct[3]) and equals stride * steps: with stride 1 its low
    # bit, CIPHER_CT_SHADOW, is set after the first step; with stride 4 bits 0 and 1 never are
    g = limb_graph(blocks, WHOLE)
    g["components"]["a"]["parameters"] = {"stride": stride}
    path = write_graph(tmp_path / "graph.json", g)
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out)]) == 0
    line = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ciphertext_bytes_per_step"] == 16  # 4 limbs of 4 bytes, one connection
    assert summary["diagnostic_ciphertexts"] is flagged
    assert ", ciphertexts 16 B/step" in line
    assert ("shadows carried plaintext" in line) is flagged


def test_components_showing_different_keys_fail_initialization_naming_both(blocks, tmp_path, capsys):
    g = limb_graph(blocks, WHOLE)
    g["components"]["a"]["parameters"] = {"key": 7}
    g["components"]["b"]["parameters"] = {"key": -2}
    path = write_graph(tmp_path / "graph.json", g)
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out)]) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["failure"], summary["steps_done"]) == ("fmu_error", 0)
    assert summary["message"].startswith("components 'a' and 'b' hold different keys: keyId 00000007 and "
                                         "fffffffe")
    g["components"]["b"]["parameters"] = {"key": 7}
    assert run_graph(g).summary["failure"] is None
