"""The mosaik engine (orchestrator.distributed) against the local master on the built FMUs:
the same results.csv byte for byte, components placed at a running `encdyn serve`, and no
simulator process left behind. Every process a test needs is started and stopped by the test,
on ephemeral loopback ports; readiness is the serve's "listening on" line."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from orchestrator import cli
from orchestrator.distributed.processes import readline_before
from orchestrator.distributed.serve import READY
from orchestrator.results import table_csv
from orchestrator.runner import run_graph

EXAMPLES = ("duffing_plain", "duffing_encrypted", "teleop_plain", "teleop_encrypted")
ALGORITHMS = ("jacobi", "gauss-seidel")
_READY_S = 60.0  # bound on a serve's start (imports on a loaded machine)


def children() -> set[int]:
    """The live child processes of this one (the simulators a run would leave behind)."""
    out: set[int] = set()
    for task in Path("/proc/self/task").iterdir():
        text = (task / "children").read_text().split()
        out.update(int(p) for p in text)
    return out


class Serve:
    """An `encdyn serve` the test owns: started, waited for, stopped (SIGTERM) and reaped."""

    def __init__(self, *args: str) -> None:
        cmd = [sys.executable, "-m", "orchestrator.cli", "serve", "--listen", "127.0.0.1:0", *args]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        assert self.proc.stdout is not None
        line = readline_before(self.proc.stdout.fileno(), time.monotonic() + _READY_S)
        if not line.startswith(READY):
            self.stop()
            pytest.fail(f"encdyn serve did not get ready: {line!r}")
        self.address = line[len(READY):].split()[0]

    def stop(self) -> tuple[int, str]:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGCONT)  # a test may have stopped it
            self.proc.terminate()
        _, err = self.proc.communicate(timeout=30)
        return self.proc.returncode, err.decode()

    def __enter__(self) -> Serve:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.communicate(timeout=30)


def copy_examples(repo_root: Path, fmu_dir: Path, dest: Path) -> dict[str, Path]:
    """The examples with absolute FMU paths and short runs (100 teleoperation steps, 200 Duffing)."""
    out = {}
    for name in EXAMPLES:
        g = json.loads((repo_root / "examples" / f"{name}.json").read_text())
        for c in g["components"].values():
            c["fmu"] = str(fmu_dir / Path(c["fmu"]).name)
        g["experiment"]["stop"] = g["experiment"].get("start", 0.0) + 100 * g["experiment"]["step"] * (
            2 if name.startswith("duffing") else 1)
        out[name] = dest / f"{name}.json"
        out[name].write_text(json.dumps(g))
    return out


@pytest.fixture(scope="module")
def examples(built_fmu_dir, repo_root, tmp_path_factory):
    return copy_examples(repo_root, built_fmu_dir, tmp_path_factory.mktemp("examples"))


def placed(graph: Path, dest: Path, at: dict[str, str]) -> Path:
    g = json.loads(graph.read_text())
    for name, address in at.items():
        g["components"][name]["at"] = address
    out = dest / graph.name
    out.write_text(json.dumps(g))
    for other in graph.parent.glob("*.json"):  # the reference twins beside it
        if not (dest / other.name).exists():
            (dest / other.name).write_text(other.read_text())
    return out


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("name", EXAMPLES)
def test_mosaik_writes_the_local_engines_results_csv(examples, name, algorithm):
    before = children()
    local = run_graph(examples[name], algorithm=algorithm)
    remote = run_graph(examples[name], algorithm=algorithm, engine="mosaik")
    assert table_csv(remote.table) == table_csv(local.table)
    assert remote.summary["steps_done"] == local.summary["steps_done"] > 0
    for key in ("error_l2_percent", "max_abs_error", "overflow_events", "max_noise_bits"):
        assert remote.summary[key] == local.summary[key]
    d = remote.summary["distributed"]
    assert set(d["components"]) == set(local.graph.components) and d["stopped"] is None
    for comp in d["components"].values():
        assert comp["address"].startswith("127.0.0.1:") and comp["started_by_run"]
        assert comp["bytes_sent_per_step"] > 0 and comp["bytes_received_per_step"] > 0
    assert children() == before  # the run stopped the simulators it started


def test_encdyn_run_engine_mosaik_writes_the_same_files(examples, tmp_path, capsys):
    assert cli.main(["run", str(examples["duffing_plain"]), "--out", str(tmp_path / "l")]) == 0
    argv = ["run", str(examples["duffing_plain"]), "--engine", "mosaik", "--out", str(tmp_path / "m")]
    assert cli.main(argv) == 0
    assert (tmp_path / "m" / "results.csv").read_bytes() == (tmp_path / "l" / "results.csv").read_bytes()
    s = json.loads((tmp_path / "m" / "summary.json").read_text())
    assert s["distributed"]["engine"] == "mosaik" and s["pass"]
    assert capsys.readouterr().out.splitlines()[-1].startswith("PASS ")


def test_the_graphs_experiment_chooses_the_engine(examples, tmp_path):
    g = json.loads(examples["duffing_plain"].read_text())
    g["experiment"]["engine"] = "mosaik"
    path = tmp_path / "g.json"
    path.write_text(json.dumps(g))
    assert "distributed" in run_graph(path).summary
    assert "distributed" not in run_graph(path, engine="local").summary


def test_a_component_placed_at_a_running_serve(examples, tmp_path):
    with Serve() as serve:
        graph = placed(examples["teleop_encrypted"], tmp_path, {"controller": serve.address})
        remote = run_graph(graph, engine="mosaik")
        rc, log = serve.stop()
    local = run_graph(examples["teleop_encrypted"])
    assert table_csv(remote.table) == table_csv(local.table)
    comps = remote.summary["distributed"]["components"]
    assert comps["controller"] == {**comps["controller"], "address": serve.address, "started_by_run": False}
    assert comps["local"]["started_by_run"] and comps["local"]["address"] != serve.address
    assert rc == 0 and "connection from 127.0.0.1:" in log
    assert "instantiated component 'controller' (TeleopControllerEncrypted)" in log
    assert log.rstrip().endswith("stopped")


def test_serve_refuses_a_bad_listen_address(capsys):
    assert cli.main(["serve", "--listen", "nowhere"]) == 2
    assert "--listen: expected HOST:PORT" in capsys.readouterr().err
