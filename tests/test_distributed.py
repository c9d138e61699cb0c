"""The mosaik engine (encdyn.distributed) against the local master on the built FMUs:
the same results.csv byte for byte, components placed at a running `encdyn serve`, and no
simulator process left behind. Every process a test needs is started and stopped by the test,
on ephemeral loopback ports, Unix sockets in the test's own directory, or socket pairs;
readiness is the serve's "listening on" line."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fmus.build import build_all, build_interop
from serve_support import EXAMPLES, Serve, copy_examples, moving
from serve_support import READY_S as _READY_S

from encdyn import cli
from encdyn.distributed.address import Address
from encdyn.distributed.processes import Lines
from encdyn.distributed.serve import READY
from encdyn.graph import ALGORITHMS
from encdyn.results import table_csv
from encdyn.runner import run_graph


def children() -> set[int]:
    """The live child processes of this one (the simulators a run would leave behind)."""
    out: set[int] = set()
    for task in Path("/proc/self/task").iterdir():
        text = (task / "children").read_text().split()
        out.update(int(p) for p in text)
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
    assert table_csv(remote.table) == table_csv(local.table) and moving(local.table)
    assert remote.summary["steps_done"] == local.summary["steps_done"] > 0
    for key in ("error_l2_percent", "max_abs_error", "overflow_events", "max_noise_bits"):
        assert remote.summary[key] == local.summary[key]
    d = remote.summary["distributed"]
    assert set(d["components"]) == set(local.graph.components) and d["stopped"] is None
    comps = d["components"].values()
    assert all(comp["address"].startswith("process ") and comp["started_by_run"] for comp in comps)
    assert len({comp["address"] for comp in comps}) == len(comps)
    assert set(d["simulators"]) == set(d["components"])  # no sites: a simulator for each component
    for sim in d["simulators"].values():
        assert sim["bytes_sent_per_step"] > 0 and sim["bytes_received_per_step"] > 0
    assert children() == before  # the run stopped the simulators it started


def test_a_master_that_sleeps_between_answers_gets_the_same_results(examples):
    # "spin": false (docs/distributed.md): the master's loop waits in the kernel, not polling
    g = json.loads(examples["teleop_encrypted"].read_text())
    g["experiment"].update(spin=False, algorithm="gauss-seidel")
    graph = examples["teleop_encrypted"].with_name("teleop_encrypted_sleeping.json")  # beside its reference
    graph.write_text(json.dumps(g))
    local = run_graph(graph)
    remote = run_graph(graph, engine="mosaik")
    assert table_csv(remote.table) == table_csv(local.table) and moving(local.table)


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
    assert table_csv(remote.table) == table_csv(local.table) and moving(local.table)
    comps = remote.summary["distributed"]["components"]
    assert comps["controller"] == {**comps["controller"], "address": serve.address, "started_by_run": False}
    assert comps["local"]["started_by_run"] and comps["local"]["address"] != serve.address
    assert rc == 0 and "connection from 127.0.0.1:" in log
    assert "instantiated component 'controller' (TeleopControllerEncrypted)" in log
    assert log.rstrip().endswith("stopped")


def test_serve_refuses_a_bad_listen_address(capsys):
    assert cli.main(["serve", "--listen", "nowhere"]) == 2
    err = capsys.readouterr().err
    assert "--listen: expected HOST:PORT (a port 0..65535) or unix:PATH, got 'nowhere'" in err


def test_a_component_placed_at_a_serve_on_a_unix_socket(examples, tmp_path):
    socket_path = tmp_path / "evaluator.sock"
    with Serve(listen=f"unix:{socket_path}") as serve:
        assert serve.address == f"unix:{socket_path}"
        assert socket_path.is_socket() and socket_path.stat().st_mode & 0o777 == 0o600  # its user's alone
        graph = placed(examples["teleop_encrypted"], tmp_path, {"controller": serve.address})
        remote = run_graph(graph, engine="mosaik")
        rc, log = serve.stop()
    local = run_graph(examples["teleop_encrypted"])
    assert table_csv(remote.table) == table_csv(local.table) and moving(local.table)
    assert remote.summary["distributed"]["components"]["controller"]["address"] == f"unix:{socket_path}"
    assert rc == 0 and f"connection from local process {os.getpid()} (uid {os.getuid()}, connection 0)" in log
    assert not socket_path.exists()  # a stopped serve removes its socket


def listening_sockets(pid: int) -> set[str]:
    """The sockets that process `pid` listens on (Unix, TCP, TCP6), as /proc names their inodes."""
    listening = set()
    for line in Path("/proc/net/unix").read_text().splitlines()[1:]:
        fields = line.split()
        if int(fields[3], 16) & 0x10000:  # __SO_ACCEPTCON: a listening socket
            listening.add(fields[6])
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A":  # TCP_LISTEN
                listening.add(fields[9])
    held = {os.readlink(f).removeprefix("socket:[").rstrip("]") for f in Path(f"/proc/{pid}/fd").iterdir()
            if os.readlink(f).startswith("socket:[")}
    return held & listening


@pytest.mark.parametrize("umask", [0o000, 0o022])
def test_a_serves_unix_socket_is_its_users_alone_whatever_the_umask(tmp_path, umask):
    from encdyn.distributed.serve import _unix_socket

    old = os.umask(umask)
    try:
        with _unix_socket(str(tmp_path / "s.sock")):
            assert (tmp_path / "s.sock").stat().st_mode & 0o777 == 0o600
    finally:
        os.umask(old)


def test_a_stopping_serve_removes_its_own_socket_and_no_other(tmp_path):
    path = tmp_path / "evaluator.sock"
    first = Serve("--quiet", listen=f"unix:{path}")
    try:
        path.unlink()  # taken away while the first runs: a second serve takes the path
        with Serve("--quiet", listen=f"unix:{path}") as second:
            assert first.stop()[0] == 0
            with socket.socket(socket.AF_UNIX) as client:
                client.connect(str(path))  # the second one's socket: still there, still served
            assert second.stop()[0] == 0
    finally:
        first.stop()
    assert not path.exists()


def test_the_run_reaches_its_own_simulators_through_socket_pairs_nobody_else_can_reach():
    from encdyn.distributed.processes import Spawned

    spawned = Spawned()
    try:
        spawned.start(["a", "b"])
        assert spawned.not_ready(_READY_S) == {}
        pids = {name: proc.pid for name, proc in spawned.procs.items()}
        ready = {name: spawned.address(name) for name in pids}
        assert {name: str(a) for name, a in ready.items()} == {n: f"process {pid}" for n, pid in pids.items()}
        for pid in pids.values():
            assert listening_sockets(pid) == set()  # it listens nowhere: only the run holds its other end
        pair = ready["a"]
        assert isinstance(pair, Address) and pair.pair is not None and pair.here
        pair.pair.sendall(b"\0\0\0\2[]")  # not mosaik's: the serve ends that session, and with it itself
        assert spawned.procs["a"].wait(_READY_S) == 0
        ends = list(spawned.ends.values())
    finally:
        spawned.stop()
    assert spawned.procs == {} and spawned.ends == {} and not children() & set(pids.values())
    assert all(end.fileno() == -1 for end in ends)  # closed: the run keeps no descriptor of theirs


# --- faults: each stops the run naming the component and its address, exit 1, whole steps kept


def free_port() -> int:
    """A loopback port nothing listens on (bound, then released)."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def with_timeout(graph: Path, seconds: float) -> Path:
    g = json.loads(graph.read_text())
    g["experiment"]["call_timeout"] = seconds
    graph.write_text(json.dumps(g))
    return graph


def assert_prefix_of_local(remote, local) -> int:
    """The rows a stopped run kept are the local engine's first rows, exactly; their count."""
    n = len(remote.table["time"])
    assert remote.summary["steps_done"] == n - 1
    for col, values in remote.table.items():
        assert values.tolist() == local.table[col][:n].tolist(), col
    return n


def test_an_unreachable_simulator_stops_the_run_naming_it(examples, tmp_path, capsys):
    before = children()
    address = f"127.0.0.1:{free_port()}"
    graph = placed(examples["teleop_encrypted"], tmp_path, {"controller": address})
    out = tmp_path / "out"
    assert cli.main(["run", str(graph), "--engine", "mosaik", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert (f"component 'controller' (TeleopControllerEncrypted) at {address}: connect cannot reach the "
            "simulator") in err
    s = json.loads((out / "summary.json").read_text())
    assert s["failure"] == "fmu_error" and s["steps_done"] == 0
    stopped = s["distributed"]["stopped"]
    assert stopped == {**stopped, "component": "controller", "address": address, "function": "connect",
                       "time": 0.0}
    assert (out / "results.csv").read_text().splitlines()[0].startswith("time,")
    assert children() == before


def test_an_absent_unix_socket_stops_the_run_naming_it(examples, tmp_path, capsys):
    address = f"unix:{tmp_path / 'nobody.sock'}"
    graph = placed(examples["teleop_encrypted"], tmp_path, {"controller": address})
    out = tmp_path / "out"
    assert cli.main(["run", str(graph), "--engine", "mosaik", "--out", str(out)]) == 1
    assert (f"component 'controller' (TeleopControllerEncrypted) at {address}: connect cannot reach the "
            "simulator: No such file or directory") in capsys.readouterr().err
    assert json.loads((out / "summary.json").read_text())["distributed"]["stopped"]["address"] == address


def test_a_simulator_killed_mid_run_stops_it_after_the_last_whole_step(examples, tmp_path):
    local = run_graph(examples["teleop_encrypted"])
    with Serve() as serve:
        graph = placed(examples["teleop_encrypted"], tmp_path, {"remote": serve.address})

        def kill_at_step_160(done: int) -> None:
            if done == 160:
                os.kill(serve.proc.pid, signal.SIGKILL)

        before = children() - {serve.proc.pid}
        result = run_graph(graph, engine="mosaik", progress=kill_at_step_160)
        serve.stop()
    s = result.summary
    assert s["failure"] == "fmu_error" and not s["pass"]
    assert f"component 'remote' (TeleopRemotePlant) at {serve.address}: " in s["message"]
    assert "lost the connection" in s["message"]
    assert s["distributed"]["stopped"]["component"] == "remote"
    assert assert_prefix_of_local(result, local) in (161, 162)  # step 160 recorded; 161 maybe in flight
    assert children() - {serve.proc.pid} == before


def test_a_hung_simulator_stops_the_run_at_the_call_timeout(examples, tmp_path):
    local = run_graph(examples["teleop_plain"])
    with Serve() as serve:
        graph = with_timeout(placed(examples["teleop_plain"], tmp_path, {"controller": serve.address}), 1.0)

        def stop_at_step_150(done: int) -> None:
            if done == 150:
                os.kill(serve.proc.pid, signal.SIGSTOP)

        result = run_graph(graph, engine="mosaik", progress=stop_at_step_150)
        rc, _ = serve.stop()
    s = result.summary
    assert f"component 'controller' (TeleopControllerPlain) at {serve.address}: " in s["message"]
    assert "got no answer within 1 s (call timeout" in s["message"]
    assert s["distributed"]["stopped"]["component"] == "controller" and s["failure"] == "fmu_error"
    assert assert_prefix_of_local(result, local) in (151, 152)
    assert set(s["component_step_us"]) == {"local", "remote", "controller"}  # each step's answer had them
    assert rc == 0  # continued and stopped cleanly by SIGTERM


def test_a_simulator_hung_before_init_stops_the_run_naming_it(examples, tmp_path, capsys):
    # it accepts the connection (the kernel does) but never answers: the link's timer, not mosaik's
    with Serve() as serve:
        os.kill(serve.proc.pid, signal.SIGSTOP)
        graph = with_timeout(placed(examples["teleop_plain"], tmp_path, {"controller": serve.address}), 1.0)
        out = tmp_path / "out"
        code = cli.main(["run", str(graph), "--engine", "mosaik", "--out", str(out)])
        rc, _ = serve.stop()
    assert code == 1 and rc == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["distributed"]["stopped"]["component"] == "controller" and s["steps_done"] == 0
    assert (f"component 'controller' (TeleopControllerPlain) at {serve.address}: init got no answer "
            "within 1 s (call timeout") in capsys.readouterr().err


def test_an_fmu_error_in_a_remote_simulator_carries_the_fmus_log(examples, tmp_path, capsys):
    with Serve() as serve:
        graph = placed(examples["teleop_plain"], tmp_path, {"remote": serve.address})
        out = tmp_path / "out"
        argv = ["run", str(graph), "--engine", "mosaik", "--out", str(out), "--set", "remote.hInt=1e-300"]
        assert cli.main(argv) == 1
        serve.stop()
    err = capsys.readouterr().err
    assert f"component 'remote' (TeleopRemotePlant) at {serve.address}: fmi2DoStep returned Error at t=0" \
        in err
    assert "FMU log:" in err and "hInt" in err  # the FMU's own reason, from the other process
    s = json.loads((out / "summary.json").read_text())
    assert s["steps_done"] == 0 and s["distributed"]["stopped"]["function"] == "fmi2DoStep"
    assert len((out / "results.csv").read_text().splitlines()) == 2  # the header and t = 0
    # the components that did step report their doStep times, as after a local run's fault; which of
    # the two other processes answered its step before the remote fault arrived is a race (Jacobi)
    steps = s["component_step_us"]
    assert steps and set(steps) <= {"local", "controller"}
    assert all(steps[c]["median"] > 0 for c in steps)


def stepping_run(examples: dict[str, Path], tmp: Path,
                 call_timeout: float = 30) -> tuple[subprocess.Popen[bytes], list[int]]:
    """teleop_plain on mosaik for far longer than a test, in a child process with its own TMPDIR,
    once it is stepping; the pids of the simulators it started."""
    g = json.loads(examples["teleop_plain"].read_text())
    g["experiment"].update(stop=1000.0, call_timeout=call_timeout)
    path = examples["teleop_plain"].parent / "long.json"
    path.write_text(json.dumps(g))
    cmd = [sys.executable, "-m", "encdyn.cli", "run", str(path), "--engine", "mosaik", "--out",
           str(tmp / "long")]
    (tmp / "tmp").mkdir()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, "TMPDIR": str(tmp / "tmp")})
    assert proc.stderr is not None
    pids, deadline, lines = [], time.monotonic() + _READY_S, Lines(proc.stderr.fileno())
    while True:
        line = lines.next(deadline)
        assert line, "the run did not say it was stepping"
        if "(started by this run)" in line:
            pids.append(int(line.partition(" at process ")[2].partition(" ")[0]))
        if line.endswith("stepping"):
            return proc, pids


def gone(pid: int) -> bool:
    return not Path(f"/proc/{pid}").exists() or "Z" in Path(f"/proc/{pid}/stat").read_text().split()[2]


@pytest.mark.parametrize(("sig", "code", "said"), [(signal.SIGINT, 130, b"interrupted"),
                                                   (signal.SIGTERM, 143, b"terminated")])
def test_ctrl_c_or_sigterm_stops_the_run_and_every_simulator_it_started(examples, tmp_path, sig, code, said):
    proc, pids = stepping_run(examples, tmp_path)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code and said in err
    assert len(pids) == 3 and all(gone(pid) for pid in pids)
    assert list((tmp_path / "tmp").iterdir()) == []  # their unpacked FMUs and the run's: removed


def test_a_stopped_simulator_the_run_started_is_continued_then_ended_and_leaves_no_files(examples, tmp_path):
    proc, pids = stepping_run(examples, tmp_path, call_timeout=2)
    os.kill(pids[-1], signal.SIGSTOP)  # the controller's: the run times out on it
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1 and " got no answer within 2 s (call timeout" in err.decode()
    assert all(gone(pid) for pid in pids)
    assert list((tmp_path / "tmp").iterdir()) == []  # its unpacked FMUs too: it was continued, so it ended


def test_a_simulator_the_run_started_killed_mid_run_is_a_lost_connection(examples, tmp_path):
    proc, pids = stepping_run(examples, tmp_path)
    os.kill(pids[-1], signal.SIGKILL)  # the controller's: the last site
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1
    assert f"component 'controller' (TeleopControllerPlain) at process {pids[-1]}: " in err.decode()
    assert " lost the connection (the simulator process died or closed it)" in err.decode()
    assert all(gone(pid) for pid in pids)


def test_a_run_without_standard_streams_still_reaches_its_simulators(examples, tmp_path):
    # the socket pair's child end would otherwise be fd 0 or 1, which Popen redirects in the child
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "encdyn.cli", "run", str(examples["duffing_plain"]), "--engine",
           "mosaik", "--out", str(out)]
    done = subprocess.run(cmd, stderr=subprocess.PIPE, timeout=120,
                          preexec_fn=lambda: (os.close(0), os.close(1)))
    assert done.returncode == 0, done.stderr.decode()[-2000:]
    assert json.loads((out / "summary.json").read_text())["pass"] is True


# --- what the local master does beyond plain values, the mosaik engine does too


@pytest.fixture(scope="module")
def test_fmus(tmp_path_factory):
    d = tmp_path_factory.mktemp("testfmus")
    return {**build_interop(d), **build_all(d)}


@pytest.mark.parametrize("algorithm, stride, flagged", [("jacobi", 1, True), ("gauss-seidel", 4, False)])
def test_a_ciphertext_connection_moves_every_limb_between_processes(test_fmus, algorithm, stride, flagged):
    # a.z[4] is the flags limb: stride 1 sets its shadow bit after one step, stride 4 never
    graph = {
        "components": {"a": {"fmu": str(test_fmus["TestLimbs4"]), "parameters": {"stride": stride}},
                       "b": {"fmu": str(test_fmus["TestLimbs4"])}},
        "connections": [{"from": "a.z", "to": "b.w"}],
        "experiment": {"start": 0.0, "stop": 0.5, "step": 0.1, "algorithm": algorithm},
        "record": ["a.z[1]", "b.z[1]", "b.z[2]", "b.z[3]", "b.z[4]"],
        "criteria": {"error_percent": 1.0, "cycle_time_us": 1e6},
    }
    local, remote = run_graph(graph), run_graph(graph, engine="mosaik")
    assert table_csv(remote.table) == table_csv(local.table)
    k = [0, 1, 2, 3, 4, 5]  # b.z[1] = a.z[1] = stride * a's steps, held (one step late under
    delay = 1 if algorithm == "jacobi" else 0  # Jacobi), + b's own step count
    assert remote.table["b.z[1]"].tolist() == [stride * max(i - delay, 0) + i for i in k]
    assert remote.summary["diagnostic_ciphertexts"] is local.summary["diagnostic_ciphertexts"] is flagged


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_an_fmu_that_terminates_ends_the_mosaik_run_as_the_local_one(test_fmus, algorithm):
    graph = {
        "components": {"stair": {"fmu": str(test_fmus["TestStair"])}},
        "experiment": {"start": 0.0, "stop": 10.0, "step": 0.4, "algorithm": algorithm},
        "record": ["stair.counter", "stair.y"],
        "criteria": {"error_percent": 1.0, "cycle_time_us": 1e6},
    }
    local, remote = run_graph(graph), run_graph(graph, engine="mosaik")
    assert table_csv(remote.table) == table_csv(local.table)
    end = {"component": "stair", "model": "TestStair", "time": 9.0, "last_point": 8.8, "final_sample": True,
           "results_end": 9.0}
    assert remote.summary["ended_by"] == local.summary["ended_by"] == end
    s = remote.summary
    assert len(s["component_step_us"]) == 1 and s["component_step_us"]["stair"]["median"] > 0
    assert (s["pass"], s["failure"], s["message"]) == (True, None, None)
    assert remote.summary["distributed"]["stopped"] is None


def chain(test_fmus, algorithm: str, source: dict, sink: dict, sites: dict[str, str]) -> dict:
    """A source feeding a sink (no feedback: the source could run ahead of the sink)."""
    graph = {
        "components": {"a": {**source, "fmu": str(test_fmus[source["fmu"]])},
                       "b": {"fmu": str(test_fmus["TestHold"]), "parameters": sink}},
        "connections": [{"from": "a.y", "to": "b.u"}],
        "experiment": {"start": 0.0, "stop": 6.0, "step": 0.05, "algorithm": algorithm},
        "record": ["a.y", "b.y"],
        "criteria": {"error_percent": 1.0, "cycle_time_us": 1e6},
    }
    for name, site in sites.items():
        graph["components"][name]["site"] = site
    return graph


@pytest.mark.parametrize("sites", [{}, {"a": "s", "b": "s"}])
@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_a_run_stopped_early_in_a_chain_keeps_the_local_masters_rows_and_verdict(test_fmus, algorithm, sites):
    # a source that ends the simulation; a sink that fails; a source that ends before a sink
    # that would fail later: every site stops at the step where the local master stops (a site
    # running ahead of the one it feeds would have left fewer rows, or the wrong verdict)
    cases = [({"fmu": "TestStair", "parameters": {"stopCount": 10}}, {"k": 2.0}),
             ({"fmu": "TestHold", "parameters": {"r": 1.0}}, {"k": 2.0, "failTime": 3.0}),
             ({"fmu": "TestStair", "parameters": {"stopCount": 2}}, {"k": 2.0, "failTime": 5.0})]
    for source, sink in cases:
        graph = chain(test_fmus, algorithm, source, sink, sites)
        local = run_graph(json.loads(json.dumps(graph)))
        for _ in range(2):  # the race it guards against was lost in most runs
            remote = run_graph(json.loads(json.dumps(graph)), engine="mosaik")
            assert table_csv(remote.table) == table_csv(local.table), (source, sink)
            for key in ("pass", "failure", "ended_by", "steps_done"):
                assert remote.summary[key] == local.summary[key], (source, sink, key)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_unconnected_components_end_where_the_local_run_ends(test_fmus, algorithm):
    # nothing connects them, so only the engine's pace keeps the one that ends later from
    # running ahead and ending first (it did in about one run in six)
    stair = str(test_fmus["TestStair"])
    graph = {
        "components": {"a": {"fmu": stair, "parameters": {"stopCount": 12}},
                       "b": {"fmu": stair, "parameters": {"stopCount": 5}}},
        "experiment": {"start": 0.0, "stop": 10.0, "step": 0.2, "algorithm": algorithm},
        "record": ["a.counter", "b.counter"],
        "criteria": {"error_percent": 1.0, "cycle_time_us": 1e6},
    }
    local = run_graph(json.loads(json.dumps(graph)))
    assert local.summary["ended_by"]["component"] == "b"
    for _ in range(6):
        remote = run_graph(json.loads(json.dumps(graph)), engine="mosaik")
        assert table_csv(remote.table) == table_csv(local.table)
        assert remote.summary["ended_by"] == local.summary["ended_by"]


# --- a serve's own FMU directory: the graph names a model there, the FMU never travels


def served(graph: Path, dest: Path, address: str, component: str, model: str) -> Path:
    g = json.loads(graph.read_text())
    spec = g["components"][component]
    del spec["fmu"]
    spec.update(model=model, at=address)
    g["experiment"]["engine"] = "mosaik"
    out = dest / graph.name
    out.write_text(json.dumps(g))
    for other in graph.parent.glob("*.json"):
        if not (dest / other.name).exists():
            (dest / other.name).write_text(other.read_text())
    return out


@pytest.mark.parametrize("transport", ["tcp", "unix"])
def test_a_serve_runs_a_model_from_its_own_fmu_directory(examples, built_fmu_dir, tmp_path, transport):
    fmus = tmp_path / "repository"
    fmus.mkdir()
    (fmus / "TeleopControllerEncrypted.fmu").write_bytes((built_fmu_dir / "TeleopControllerEncrypted.fmu")
                                                         .read_bytes())
    listen = f"unix:{tmp_path / 'repository.sock'}" if transport == "unix" else "127.0.0.1:0"
    with Serve("--fmus", str(fmus), listen=listen) as serve:  # the description is asked for there too
        graph = served(examples["teleop_encrypted"], tmp_path, serve.address, "controller",
                       "TeleopControllerEncrypted")
        remote = run_graph(graph)
        rc, log = serve.stop()
    assert table_csv(remote.table) == table_csv(run_graph(examples["teleop_encrypted"]).table)
    assert remote.summary["distributed"]["components"]["controller"]["address"] == serve.address
    assert rc == 0 and f"from {fmus / 'TeleopControllerEncrypted.fmu'}" in log


def test_a_model_the_serve_does_not_have_is_a_named_error(examples, built_fmu_dir, tmp_path, capsys):
    with Serve("--fmus", str(built_fmu_dir)) as serve:
        graph = served(examples["teleop_encrypted"], tmp_path, serve.address, "controller", "NoSuchModel")
        assert cli.main(["run", str(graph), "--out", str(tmp_path / "out")]) == 2
        serve.stop()
    err = capsys.readouterr().err
    assert f"$.components.controller.model: the encdyn serve at {serve.address}: refused: model " in err
    has = sorted(p.stem for p in built_fmu_dir.glob("*.fmu"))
    assert f"'NoSuchModel' is not in {built_fmu_dir} (it has: {has[0]}, {has[1]}, " in err
    assert not (tmp_path / "out").exists()


def test_a_served_model_needs_the_mosaik_engine(examples, tmp_path, capsys):
    graph = served(examples["teleop_plain"], tmp_path, "127.0.0.1:1", "controller", "TeleopControllerPlain")
    assert cli.main(["run", str(graph), "--engine", "local"]) == 2
    assert "a model of an encdyn serve runs only on the mosaik engine" in capsys.readouterr().err


def test_components_showing_different_keys_stop_a_mosaik_run_naming_both(test_fmus):
    graph = {
        "components": {"a": {"fmu": str(test_fmus["TestLimbs4"]), "parameters": {"key": 7}},
                       "b": {"fmu": str(test_fmus["TestLimbs4"]), "parameters": {"key": -2}}},
        "connections": [{"from": "a.z", "to": "b.w"}],
        "experiment": {"start": 0.0, "stop": 0.5, "step": 0.1},
        "record": ["b.z[1]"],
        "criteria": {"error_percent": 1.0, "cycle_time_us": 1e6},
    }
    s = run_graph(graph, engine="mosaik").summary
    assert (s["failure"], s["steps_done"]) == ("fmu_error", 0)
    assert s["message"].startswith("components 'a' and 'b' hold different keys: keyId 00000007 and fffffffe")
    graph["components"]["b"]["parameters"] = {"key": 7}
    assert run_graph(graph, engine="mosaik").summary["failure"] is None


# --- sweeps on the mosaik engine


def test_a_sweep_runs_its_points_on_mosaik_and_a_failing_simulator_is_a_failed_row(examples, tmp_path):
    from encdyn.sweep import engine, table
    from encdyn.sweep import spec as specs

    unreachable = f"127.0.0.1:{free_port()}"
    (tmp_path / "far").mkdir()
    placed(examples["duffing_plain"], tmp_path / "far", {"osc": unreachable})
    raw = {"graph": [str(examples["duffing_plain"]), str(tmp_path / "far" / "duffing_plain.json")],
           "stop_time": 1.0, "timeout": 120, "points": [{"osc.x0": 1.0}, {"osc.x0": 0.5}],
           "criteria": {"cycle_time_us": 1e6}}  # judged on the error: timings are not asserted
    rows = {}
    for name in ("local", "mosaik"):
        spec = specs.parse({**raw, "engine": name}, tmp_path / f"{name}.toml")
        out = engine.run_sweep(spec, tmp_path / name, workers=1, progress=False)
        rows[name] = {(r["graph"], r["osc.x0"]): r for r in table.read(out.table)}
    near = os.path.relpath(examples["duffing_plain"], tmp_path)
    for x0 in ("1.0", "0.5"):
        assert rows["mosaik"][(near, x0)]["error_l2_percent"] == rows["local"][(near, x0)]["error_l2_percent"]
        assert rows["mosaik"][(near, x0)]["pass"] == "true"
        far = rows["mosaik"][("far/duffing_plain.json", x0)]
        assert (far["pass"], far["failure"]) == ("false", "fmu_error")
        assert f"component 'osc' (DuffingPlain) at {unreachable}: connect cannot reach" in far["reason"]


def test_a_sweep_engine_must_be_known(examples, tmp_path):
    from encdyn.errors import UserError
    from encdyn.sweep import spec as specs

    with pytest.raises(UserError, match="key 'engine': expected one of local, mosaik, got 'dask'"):
        specs.parse({"graph": str(examples["duffing_plain"]), "engine": "dask"}, tmp_path / "s.toml")


# --- the evaluator in a network namespace of its own: only the mosaik connection reaches it


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, timeout=30)


@pytest.fixture
def namespace():
    """A network namespace with its own address, joined to this one by a veth pair; removed after."""
    pid = os.getpid() % 100000
    name, here, there = f"encdyn-{pid}", f"ed{pid}a", f"ed{pid}b"
    subnet = f"10.{200 + pid % 50}.{pid // 50 % 250}"
    try:
        _ip("netns", "add", name)
    except (OSError, subprocess.CalledProcessError) as exc:
        pytest.skip(f"network namespaces are not permitted here ({exc})")
    try:
        _ip("link", "add", here, "type", "veth", "peer", "name", there)
        _ip("link", "set", there, "netns", name)
        _ip("addr", "add", f"{subnet}.1/30", "dev", here)
        _ip("link", "set", here, "up")
        _ip("-n", name, "addr", "add", f"{subnet}.2/30", "dev", there)
        _ip("-n", name, "link", "set", there, "up")
        _ip("-n", name, "link", "set", "lo", "up")
        yield name, f"{subnet}.2", there
    finally:
        subprocess.run(["ip", "link", "del", here], capture_output=True, timeout=30)
        subprocess.run(["ip", "netns", "del", name], capture_output=True, timeout=30)


def _bytes(ns: str, dev: str) -> int:
    out = subprocess.run(["ip", "netns", "exec", ns, "cat", f"/sys/class/net/{dev}/statistics/rx_bytes",
                          f"/sys/class/net/{dev}/statistics/tx_bytes"], capture_output=True, text=True,
                         check=True, timeout=30).stdout.split()
    return int(out[0]) + int(out[1])


def test_a_component_served_over_mutual_tls_from_its_own_network_namespace(examples, built_fmu_dir, tmp_path,
                                                                          namespace):
    from encdyn.distributed.tls import init_ca, issue

    ns, address, dev = namespace
    init_ca(tmp_path / "pki")
    serve_cert, run_cert = issue(tmp_path / "pki", "serve", [address]), issue(tmp_path / "pki", "run", [])
    cmd = ["ip", "netns", "exec", ns, sys.executable, "-m", "encdyn.cli", "serve", "--listen",
           f"{address}:0", "--fmus", str(built_fmu_dir), "--tls", str(serve_cert), "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert proc.stdout is not None
        line = Lines(proc.stdout.fileno()).next(time.monotonic() + _READY_S)
        assert line.startswith(READY + address + ":"), line
        at = line[len(READY):].split()[0]
        before = _bytes(ns, dev)
        graph = placed(examples["teleop_encrypted"], tmp_path, {"controller": at})
        g = json.loads(graph.read_text())
        g["experiment"]["tls"] = str(run_cert)
        graph.write_text(json.dumps(g))
        remote = run_graph(graph, engine="mosaik")
        crossed = _bytes(ns, dev) - before
    finally:
        proc.terminate()
        proc.communicate(timeout=30)
    assert table_csv(remote.table) == table_csv(run_graph(examples["teleop_encrypted"]).table)
    comp = remote.summary["distributed"]["simulators"]["controller"]
    assert comp["address"] == at and comp["channel"] == "mutual TLS 1.3"
    # everything that crossed into the namespace is that one TLS connection: its mosaik frames
    # (counted by the run, before encryption) plus TLS records and TCP/IP headers, no other traffic
    steps = remote.summary["steps_done"]
    frames = (comp["bytes_sent_per_step"] + comp["bytes_received_per_step"]) * steps
    assert frames < crossed < 3 * frames + 200_000


# --- the split-key examples: the keyless evaluator in its own serve, the key holders in the run

# and their FMI 3.0 twins, whose ciphertexts cross as one Binary value (a base64 text) each
SPLIT = ("teleop_split", "duffing_split", "teleop_split_fmi3", "duffing_split_fmi3")


def evaluator_of(graph: dict) -> str:
    """The split system's keyless evaluator: the component whose model runs in the cloud."""
    from encdyn.modeldesc import describe_fmu

    cloud = [n for n, c in graph["components"].items() if "Cloud" in describe_fmu(Path(c["fmu"])).modelName]
    assert len(cloud) == 1, graph["components"]
    return cloud[0]


def split_copy(source: Path, dest: Path) -> Path:
    """A split example with absolute paths (FMUs, key files, reference graph), 200 steps (past the
    start of the operator's force), judged on the error alone."""
    g = json.loads(source.read_text())
    for c in g["components"].values():
        c["fmu"] = str((source.parent / c["fmu"]).resolve())
        for key, value in c.get("parameters", {}).items():  # key files beside the example
            if isinstance(value, str) and (source.parent / value).exists():
                c["parameters"][key] = str((source.parent / value).resolve())
    g["experiment"]["stop"] = g["experiment"].get("start", 0.0) + 200 * g["experiment"]["step"]
    g["criteria"]["cycle_time_us"] = 1e6
    if "graph" in g.get("reference", {}):
        g["reference"]["graph"] = str((source.parent / g["reference"]["graph"]).resolve())
    path = dest / source.name
    path.write_text(json.dumps(g))
    return path


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("name", SPLIT)
def test_a_split_example_runs_with_its_evaluator_in_a_serve_of_its_own(repo_root, built_fmu_dir, tmp_path,
                                                                      name, algorithm):
    path = split_copy(repo_root / "examples" / f"{name}.json", tmp_path)
    g = json.loads(path.read_text())
    local = run_graph(path, algorithm=algorithm)
    evaluator = evaluator_of(g)
    repo = tmp_path / "repository"  # the evaluator's FMU and its public file: the serve's own
    repo.mkdir()
    shutil.copy(g["components"][evaluator]["fmu"], repo)
    parameters = g["components"][evaluator]["parameters"]
    shutil.copy(parameters["publicFile"], repo)
    parameters["publicFile"] = Path(parameters["publicFile"]).name
    with Serve("--fmus", str(repo)) as serve:
        g["components"][evaluator]["at"] = serve.address
        path.write_text(json.dumps(g))
        remote = run_graph(path, algorithm=algorithm, engine="mosaik")
        serve.stop()
    assert table_csv(remote.table) == table_csv(local.table) and moving(local.table)
    comps = remote.summary["distributed"]["components"]
    assert comps[evaluator]["address"] == serve.address and not comps[evaluator]["started_by_run"]
    assert all(c["started_by_run"] for n, c in comps.items() if n != evaluator)  # the key holders


def a_served_evaluator(repo_root: Path, fmus: Path, tmp_path: Path, public: str) -> tuple[Path, Path]:
    """teleop_split with its evaluator served from a repository of its own (its FMU and, under
    keys/, its public file) and `publicFile` = `public`; the graph where that file is not."""
    repo = tmp_path / "repository"
    (repo / "keys").mkdir(parents=True)
    shutil.copy(fmus / "TeleopControllerCloud.fmu", repo)
    shutil.copy(repo_root / "examples" / "keys" / "teleop_split.pub", repo / "keys")
    path = split_copy(repo_root / "examples" / "teleop_split.json", tmp_path)
    g = json.loads(path.read_text())
    cloud = g["components"]["cloud"]
    del cloud["fmu"]
    cloud.update(model="TeleopControllerCloud")
    cloud["parameters"]["publicFile"] = public
    g["experiment"]["engine"] = "mosaik"
    path.write_text(json.dumps(g))
    return path, repo


def test_a_served_models_file_parameters_name_files_of_the_serves_directory(repo_root, built_fmu_dir,
                                                                               tmp_path):
    # the public file is in the serve's repository, not beside the graph: it never travels either
    path, repo = a_served_evaluator(repo_root, built_fmu_dir, tmp_path, "keys/teleop_split.pub")
    assert not (path.parent / "keys").exists()
    (tmp_path / "local").mkdir()
    local = run_graph(split_copy(repo_root / "examples" / "teleop_split.json", tmp_path / "local"))
    with Serve("--fmus", str(repo)) as serve:
        g = json.loads(path.read_text())
        g["components"]["cloud"]["at"] = serve.address
        path.write_text(json.dumps(g))
        remote = run_graph(path)
        rc, log = serve.stop()
    assert table_csv(remote.table) == table_csv(local.table) and moving(local.table)
    assert rc == 0 and "instantiated component 'cloud'" in log


# --- sites: the components of one site share a simulator; the connections inside it stay there


def sited(graph: Path, dest: Path, sites: dict[str, str], at: dict[str, str] | None = None) -> Path:
    out = placed(graph, dest, at or {})
    g = json.loads(out.read_text())
    for name, site in sites.items():
        g["components"][name]["site"] = site
    out.write_text(json.dumps(g))
    return out


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_one_site_for_the_whole_loop_is_the_local_master_in_another_process(examples, tmp_path, algorithm):
    # every connection stays inside the one simulator: the back edges and Jacobi's delays are
    # the site's own, so this checks the site's stepping against the local master's
    everyone = {n: "all" for n in ("local", "controller", "remote")}
    graph = sited(examples["teleop_encrypted"], tmp_path, everyone)
    before = children()
    remote = run_graph(graph, algorithm=algorithm, engine="mosaik")
    local = run_graph(examples["teleop_encrypted"], algorithm=algorithm)
    assert table_csv(remote.table) == table_csv(local.table) and moving(local.table)
    sims = remote.summary["distributed"]["simulators"]
    assert list(sims) == ["all"] and sims["all"]["components"] == remote.graph.order
    assert {c["site"] for c in remote.summary["distributed"]["components"].values()} == {"all"}
    assert children() == before


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_teleop_split_runs_as_three_simulators_its_sites(repo_root, built_fmu_dir, tmp_path, algorithm):
    g = json.loads((repo_root / "examples" / "teleop_split.json").read_text())
    assert {n: c.get("site") for n, c in g["components"].items()} == {
        "local": "local_site", "site_m": "local_site", "remote": "remote_site", "site_s": "remote_site",
        "cloud": None}
    path = split_copy(repo_root / "examples" / "teleop_split.json", tmp_path)
    local = run_graph(path, algorithm=algorithm)
    remote = run_graph(path, algorithm=algorithm, engine="mosaik")
    assert table_csv(remote.table) == table_csv(local.table) and moving(local.table)
    sims = remote.summary["distributed"]["simulators"]
    assert {s: v["components"] for s, v in sims.items()} == {
        "local_site": ["local", "site_m"], "remote_site": ["remote", "site_s"], "cloud": ["cloud"]}
    assert all(v["bytes_sent_per_step"] > 0 for v in sims.values())
    # the plants' values never leave their site: every connection between sites is a ciphertext
    site = {n: c.get("site", n) for n, c in g["components"].items()}
    between = [c for c in remote.graph.connections if site[c.src.comp] != site[c.dst.comp]]
    assert len(between) == 16 and all(c.limbs > 0 for c in between)


def test_an_fmu_error_inside_a_site_names_the_component_and_a_lost_site_names_the_site(examples, tmp_path):
    with Serve() as serve:
        graph = sited(examples["teleop_plain"], tmp_path, {"local": "plants", "remote": "plants"},
                      {"local": serve.address, "remote": serve.address})
        broken = run_graph(graph, engine="mosaik", overrides={"remote.hInt": 1e-300}).summary
        local = run_graph(examples["teleop_plain"])

        def kill_at_step_140(done: int) -> None:
            if done == 140:
                os.kill(serve.proc.pid, signal.SIGKILL)

        killed = run_graph(graph, engine="mosaik", progress=kill_at_step_140)
        serve.stop()
    assert f"component 'remote' (TeleopRemotePlant) at {serve.address}: fmi2DoStep returned Error" \
        in broken["message"]
    assert broken["distributed"]["stopped"] == {**broken["distributed"]["stopped"], "component": "remote",
                                                "site": "plants"}
    s = killed.summary
    assert f"site 'plants' (components 'local', 'remote') at {serve.address}: " in s["message"]
    assert "lost the connection" in s["message"]
    assert s["distributed"]["stopped"] == {**s["distributed"]["stopped"], "component": None, "site": "plants"}
    assert assert_prefix_of_local(killed, local) in (141, 142)


def test_a_sweep_runs_a_model_that_lives_only_in_a_serves_directory(examples, built_fmu_dir, tmp_path):
    from encdyn.sweep import engine, table
    from encdyn.sweep import spec as specs

    fmus = tmp_path / "repository"
    fmus.mkdir()
    (fmus / "DuffingPlain.fmu").write_bytes((built_fmu_dir / "DuffingPlain.fmu").read_bytes())
    raw = {"stop_time": 1.0, "timeout": 120, "points": [{"osc.x0": 1.0}, {"osc.x0": 0.5}],
           "criteria": {"cycle_time_us": 1e6}}
    rows = {}
    with Serve("--fmus", str(fmus)) as serve:
        graph = served(examples["duffing_plain"], tmp_path, serve.address, "osc", "DuffingPlain")
        for name, path in (("local", examples["duffing_plain"]), ("served", graph)):
            spec = specs.parse({**raw, "graph": str(path), "engine": "mosaik"}, tmp_path / f"{name}.toml")
            out = engine.run_sweep(spec, tmp_path / name, workers=1, progress=False)
            rows[name] = {r["osc.x0"]: r for r in table.read(out.table)}
        serve.stop()
    for x0 in ("1.0", "0.5"):
        assert rows["served"][x0]["pass"] == "true", rows["served"][x0]
        assert rows["served"][x0]["error_l2_percent"] == rows["local"][x0]["error_l2_percent"]



def test_a_sweep_leaves_a_served_models_file_values_to_the_serve(repo_root, built_fmu_dir, tmp_path):
    # a spec value "keys/teleop_split.pub" for the served evaluator names the serve's file, not
    # one beside the spec (there is none there)
    from encdyn.sweep import engine, table
    from encdyn.sweep import spec as specs

    path, repo = a_served_evaluator(repo_root, built_fmu_dir, tmp_path, "nowhere.pub")
    with Serve("--fmus", str(repo)) as serve:
        g = json.loads(path.read_text())
        g["components"]["cloud"]["at"] = serve.address
        path.write_text(json.dumps(g))
        raw = {"graph": str(path), "stop_time": 0.8, "grid": {"cloud.publicFile": ["keys/teleop_split.pub"]}}
        spec = specs.parse(raw, tmp_path / "spec.toml")
        out = engine.run_sweep(spec, tmp_path / "out", workers=1, progress=False)
        serve.stop()
    rows = table.read(out.table)
    assert [(r["pass"], r["failure"]) for r in rows] == [("true", "")], rows[0]["reason"]


# --- verdicts: a timing criterion judges the engine it was measured for


@pytest.mark.parametrize("name", ["teleop_plain", "teleop_encrypted"])
def test_the_teleop_examples_pass_on_both_engines(repo_root, built_fmu_dir, name):
    verdicts = {engine: run_graph(repo_root / "examples" / f"{name}.json", engine=engine).summary
                for engine in ("local", "mosaik")}
    assert verdicts["local"]["error_l2_percent"] == verdicts["mosaik"]["error_l2_percent"]
    assert [s["pass"] for s in verdicts.values()] == [True, True], [s["failure"] for s in verdicts.values()]
    assert verdicts["local"]["timing"]["judged"] and not verdicts["mosaik"]["timing"]["judged"]


def test_a_cycle_time_criterion_for_one_engine_is_reported_not_judged_on_another(examples, tmp_path):
    g = json.loads(examples["duffing_plain"].read_text())
    g["criteria"].update(cycle_time_us=0.001, cycle_time_engine="local")  # no macro step is that fast
    path = examples["duffing_plain"].with_name("duffing_timed.json")
    path.write_text(json.dumps(g))
    local, remote = (run_graph(path, engine=e).summary for e in ("local", "mosaik"))
    assert (local["pass"], local["failure"]) == (False, "cycle_time_above_tolerance")
    assert local["timing"] == {"engine": "local", "judged": True, "pass": False}
    assert (remote["pass"], remote["failure"]) == (True, None)
    assert remote["timing"] == {"engine": "mosaik", "judged": False, "pass": False}
    assert remote["criteria"]["cycle_time_engine"] == "local"
