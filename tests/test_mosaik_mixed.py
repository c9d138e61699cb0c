"""An ordinary mosaik API-v3 simulator in an EncDyn world (docs/distributed.md, "Ordinary mosaik
simulators"): examples/mosaik_mixed.json is teleop_plain with its controller the plain mosaik
simulator examples/mosaik_controller.py (mosaik_api_v3 alone); every row equals teleop_plain's."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from serve_support import READY_S, moving

from encdyn.distributed.processes import Lines
from encdyn.graph import ALGORITHMS
from encdyn.runner import run_graph

STEPS = 200  # to 0.8 s: the operator's force starts at 0.5 s


def short(source: Path, dest: Path, at: str | None = None) -> Path:
    g = json.loads(source.read_text())
    for c in g["components"].values():
        if "fmu" in c:
            c["fmu"] = str((source.parent / c["fmu"]).resolve())
        if at is not None and "mosaik" in c:
            c["at"] = at
    g["experiment"]["stop"] = g["experiment"].get("start", 0.0) + STEPS * g["experiment"]["step"]
    g["criteria"]["cycle_time_us"] = 1e6
    g.pop("reference", None)
    path = dest / source.name
    path.write_text(json.dumps(g))
    return path


@pytest.fixture
def controller():
    """examples/mosaik_controller.py listening on an ephemeral port: its address."""
    script = Path(__file__).parents[1] / "examples" / "mosaik_controller.py"
    proc = subprocess.Popen([sys.executable, str(script), "127.0.0.1:0"], stdout=subprocess.PIPE)
    try:
        assert proc.stdout is not None
        line = Lines(proc.stdout.fileno()).next(time.monotonic() + READY_S)
        assert line.startswith("listening on "), line
        yield line.split()[-1]
        proc.wait(60)  # it serves one run and exits
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(30)
        if proc.stdout is not None:
            proc.stdout.close()


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_an_ordinary_mosaik_simulator_beside_encdyn_sites_equals_the_all_encdyn_graph(
        repo_root, built_fmu_dir, tmp_path, controller, algorithm):
    mixed = run_graph(short(repo_root / "examples" / "mosaik_mixed.json", tmp_path, controller),
                      algorithm=algorithm)
    plain = run_graph(short(repo_root / "examples" / "teleop_plain.json", tmp_path), algorithm=algorithm)
    assert mixed.summary["message"] is None, mixed.summary["message"]
    assert set(mixed.table) == set(plain.table) and moving(plain.table)
    for column, values in plain.table.items():  # every value, bit for bit
        assert np.array_equal(mixed.table[column], values), column
    sims = mixed.summary["distributed"]["simulators"]
    assert sims["controller"]["channel"] == "plain TCP, unauthenticated (an ordinary mosaik simulator)"
    assert sims["controller"]["address"] == controller and not sims["controller"]["started_by_run"]
