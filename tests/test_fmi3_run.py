"""The master on FMI 3.0 FMUs: FMPy's own simulate_fmu against `encdyn run` on each plain FMI 3.0
FMU, the FMI 3.0 split examples against their FMI 2.0 twins (the same table bit for bit, the
Binary bytes counted per step), a Binary value past its receiver's maxSize named as the
sender's error, `encdyn inspect` of a Binary, and an FMU with clocks refused at load."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmu_helpers import MODELS

from encdyn import cli
from encdyn.errors import UserError
from encdyn.graph import load_graph
from encdyn.modeldesc import describe_fmu
from encdyn.runner import run_graph


def one_fmu_graph(fmu: Path, dest: Path) -> tuple[Path, list[str]]:
    """A graph of the FMU alone at its default experiment, recording its Real outputs."""
    md = read_model_description(str(fmu))
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]
    exp = md.defaultExperiment
    g = {"components": {"m": {"fmu": str(fmu)}}, "connections": [],
         "experiment": {"start": float(exp.startTime), "stop": float(exp.stopTime),
                        "step": float(exp.stepSize), "algorithm": "jacobi"},
         "record": [f"m.{o}" for o in outputs], "criteria": {"error_percent": 1.0, "cycle_time_us": 1e9}}
    path = dest / "g.json"
    path.write_text(json.dumps(g))
    return path, outputs


@pytest.mark.parametrize("name", sorted({"DuffingPlain", "TeleopLocalPlant", "TeleopRemotePlant",
                                         "TeleopControllerPlain"} & set(MODELS)))
def test_fmpy_simulate_fmu_equals_encdyn_run(built_fmu_dir, tmp_path, name):
    fmu = built_fmu_dir / f"{name}_fmi3.fmu"
    graph, outputs = one_fmu_graph(fmu, tmp_path)
    ours = run_graph(graph).table
    step = float(read_model_description(str(fmu)).defaultExperiment.stepSize)
    theirs = simulate_fmu(str(fmu), output=outputs, output_interval=step)
    assert np.array_equal(ours["time"], theirs["time"])
    # FMPy steps by h = t_{k+1} - t_k, which differs from the master's fixed h in the last bits: the
    # sampled models do not see that, the continuous plants' integrators do (as their FMI 2.0 twins)
    exact = name not in ("TeleopLocalPlant", "TeleopRemotePlant")
    for o in outputs:
        if exact:
            assert np.array_equal(ours[f"m.{o}"], theirs[o]), o
        else:
            np.testing.assert_allclose(ours[f"m.{o}"], theirs[o], rtol=1e-12, atol=1e-12, err_msg=o)


def shortened(repo_root: Path, fmu_dir: Path, name: str, dest: Path, steps: int = 150) -> Path:
    g = json.loads((repo_root / "examples" / f"{name}.json").read_text())
    for c in g["components"].values():
        c["fmu"] = str(fmu_dir / Path(c["fmu"]).name)
        if "publicFile" in c.get("parameters", {}):
            c["parameters"]["publicFile"] = str(repo_root / "examples" / c["parameters"]["publicFile"])
    g["reference"]["graph"] = str(repo_root / "examples" / g["reference"]["graph"])
    g["experiment"]["stop"] = g["experiment"]["start"] + steps * g["experiment"]["step"]
    g["criteria"]["cycle_time_us"] = 1e9
    path = dest / f"{name}.json"
    path.write_text(json.dumps(g))
    return path


@pytest.mark.parametrize("system", ["teleop_split", "duffing_split"])
def test_fmi3_split_examples_equal_their_fmi2_twins(repo_root, built_fmu_dir, tmp_path, system):
    two = run_graph(shortened(repo_root, built_fmu_dir, system, tmp_path))
    three = run_graph(shortened(repo_root, built_fmu_dir, f"{system}_fmi3", tmp_path))
    assert two.summary["pass"] and three.summary["pass"], three.message
    assert set(two.table) == set(three.table)
    for column in two.table:
        assert np.array_equal(two.table[column], three.table[column]), column
    g3 = load_graph(shortened(repo_root, built_fmu_dir, f"{system}_fmi3", tmp_path))
    assert all(c.binary for c in g3.connections if c.src.var.startswith("c"))
    # each value as long as its ciphertext: no more than the Integer arrays, but never empty
    per_step = three.summary["binary_bytes_per_step"]
    limbs = two.summary["ciphertext_bytes_per_step"]
    n = sum(c.binary for c in g3.connections)
    assert 16 * n < per_step <= limbs and three.summary["ciphertext_bytes_per_step"] == 0
    assert three.summary["diagnostic_ciphertexts"] == two.summary["diagnostic_ciphertexts"]


def test_a_binary_past_its_inputs_max_size_is_the_senders_error(repo_root, built_fmu_dir, tmp_path):
    """DuffingSensor's ciphertexts (lambda 256) into TeleopControllerCloud's 88-byte inputs."""
    g = json.loads(shortened(repo_root, built_fmu_dir, "teleop_split_fmi3", tmp_path).read_text())
    g["components"]["duff"] = {"fmu": str(built_fmu_dir / "DuffingSensor_fmi3.fmu"),
                               "parameters": {"seed": 1}}
    g["connections"] = [c for c in g["connections"] if c["to"] != "cloud.cxm"]
    g["connections"].append({"from": "duff.cx", "to": "cloud.cxm"})
    g["experiment"].pop("order")
    g["experiment"]["algorithm"] = "jacobi"
    path = tmp_path / "mixed.json"
    path.write_text(json.dumps(g))
    result = run_graph(path)
    assert result.summary["failure"] is not None
    assert ("component 'duff' (DuffingSensor): fmi3GetBinary returned a value of " in result.message
            and "bytes for 'cx', more than the 88 bytes of its maxSize and its connected inputs' "
                "(the sender's error)" in result.message)


def test_inspect_shows_a_binary_with_its_size(built_fmu_dir, capsys):
    assert cli.main(["inspect", "--json", str(built_fmu_dir / "TeleopControllerCloud_fmi3.fmu")]) == 0
    info = json.loads(capsys.readouterr().out)
    cxm = next(v for v in info["variables"] if v["name"] == "cxm")
    assert (cxm["type"], cxm["maxSize"]) == ("Binary", 88)
    assert cxm["mimeType"] == "application/x-encdyn-ciphertext; layout=wire-limbs32"
    assert info["ciphertexts"] == []  # no Integer limb arrays in FMI 3.0


def test_an_fmu_with_clocks_is_refused_naming_the_clock(built_fmu_dir, tmp_path):
    fmu = tmp_path / "Clocked.fmu"
    with zipfile.ZipFile(built_fmu_dir / "DuffingPlain_fmi3.fmu") as z, zipfile.ZipFile(fmu, "w") as out:
        for item in z.infolist():
            data = z.read(item)
            if item.filename == "modelDescription.xml":
                clock = (b'    <Clock name="tick" valueReference="99" causality="input" '
                         b'variability="discrete" intervalVariability="triggered"/>\n')
                data = data.replace(b"  </ModelVariables>", clock + b"  </ModelVariables>")
            out.writestr(item, data)
    with pytest.raises(UserError, match=r"variable 'tick' is a Clock \(expected an FMU without clocks: "
                                        "EncDyn runs FMI 3.0 as fixed-step Co-Simulation without event mode"):
        describe_fmu(fmu)


def test_over_mosaik_a_binary_is_one_bounded_text():
    """Between sites a Binary is the base64 text of its bytes: set as sent, at most its maxSize,
    and a longer text is refused naming the variable before it is decoded."""
    import base64

    from encdyn.distributed.fmusim import _BinaryWire
    from encdyn.master import _Binaries

    group = _Binaries(["cx"], [7], [8])
    wire = _BinaryWire(group, 0, "cloud.cx")
    wire.put(base64.b64encode(b"\x01\x02\x03\x04\x05").decode())
    assert group.sizes[0] == 5 and wire.get() == base64.b64encode(b"\x01\x02\x03\x04\x05").decode()
    for text in (base64.b64encode(bytes(9)).decode(), "A" * 10**6, "not base64!", 42):
        with pytest.raises(ValueError, match=r"cloud\.cx: expected the base64 text of a Binary of at most 8"):
            wire.put(text)
    assert group.sizes[0] == 5  # the value before stays
