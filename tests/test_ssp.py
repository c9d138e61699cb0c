"""SSP export/import: the .ssd is valid SSP 1.0 (FMPy's schema), a round trip reproduces the
same run, and FMPy's own SSP simulator runs the exported file as it is."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmus.build import build_all
from fmus.fixtures import chain_graph, write_graph
from lxml import etree

from encdyn import cli
from encdyn.runner import run_graph
from encdyn.ssp import SCHEMA


@pytest.fixture(scope="module")
def blocks(tmp_path_factory):
    return build_all(tmp_path_factory.mktemp("blocks"))


def _round_trip(graph_path, tmp_path):
    ssp, back = tmp_path / "system.ssp", tmp_path / "imported" / "graph.json"
    assert cli.main(["ssp", "export", str(graph_path), str(ssp)]) == 0
    with zipfile.ZipFile(ssp) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
        names = set(z.namelist())
    assert etree.XMLSchema(etree.parse(str(SCHEMA))).validate(root)
    assert cli.main(["ssp", "import", str(ssp), str(back)]) == 0
    return ssp, back, names


def test_round_trip_reproduces_the_run(blocks, tmp_path):
    g = chain_graph(blocks, "gauss-seidel", middle="TestGain")
    g["components"]["b"]["parameters"] = {"k": 3.0, "label": "x", "enabled": True, "failStatus": 2}
    path = write_graph(tmp_path / "chain.json", g)
    _, back, names = _round_trip(path, tmp_path)
    assert names == {"SystemStructure.ssd", "resources/TestHold.fmu", "resources/TestGain.fmu"}
    imported = json.loads(back.read_text())
    assert imported["components"]["b"]["parameters"] == g["components"]["b"]["parameters"]
    assert imported["experiment"]["algorithm"] == "gauss-seidel"
    a, b = run_graph(path), run_graph(back)
    assert list(a.table) == list(b.table)
    for col in a.table:
        assert np.array_equal(a.table[col], b.table[col])
    assert a.summary["parameters"] == b.summary["parameters"]


def test_round_trip_of_the_teleoperation_example_and_fmpy_runs_it(built_fmu_dir, repo_root, tmp_path):
    g = json.loads((repo_root / "examples" / "teleop_plain.json").read_text())
    for c in g["components"].values():
        c["fmu"] = str(built_fmu_dir / c["fmu"].rsplit("/", 1)[1])
    g["experiment"]["stop"] = 0.8  # the operator's force starts at 0.5 s
    path = write_graph(tmp_path / "teleop.json", g)
    ssp, back, _ = _round_trip(path, tmp_path)
    ours = run_graph(path)
    again = run_graph(back)
    for col in ours.table:
        assert np.array_equal(ours.table[col], again.table[col])
    assert again.summary["reference"] == "teleop-cosim-delay"
    # FMPy's simulate_ssp: Jacobi without initial propagation, each row labelled with the time
    # its step started. The system starts at rest (all initial values 0), and the graph's
    # parameter values equal the FMU defaults that FMPy keeps, so its rows are ours shifted by one.
    theirs = simulate_ssp(str(ssp), stop_time=0.8, step_size=0.004)
    assert np.ptp(ours.table["local.x"]) > 0.001 and np.ptp(ours.table["controller.tau_s"]) > 0.1
    for col in ("local.x", "remote.v", "controller.tau_s"):
        assert np.allclose(theirs[col], ours.table[col][1:len(theirs) + 1], rtol=0, atol=1e-12)


def test_import_rejects_what_is_not_an_ssp(tmp_path, capsys):
    bogus = tmp_path / "x.ssp"
    bogus.write_text("not a zip")
    assert cli.main(["ssp", "import", str(bogus), str(tmp_path / "g.json")]) == 2
    assert "expected an .ssp archive" in capsys.readouterr().err
    assert not (tmp_path / "g.json").exists()
