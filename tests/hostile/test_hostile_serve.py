"""What crosses a mosaik connection is input too: a request to `encdyn serve` that is too long
or not mosaik's ends only its own connection, and an answer that is too long or answers another
request stops the run, naming the component, its address and what was wrong (exit 1)."""

from __future__ import annotations

import json
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import inputs as mk
import pytest
from serve_support import Serve

from encdyn import cli
from encdyn.distributed.frames import MAX_FRAME_BYTES
from encdyn.distributed.processes import Lines
from encdyn.distributed.serve import READY
from encdyn.limits import limit
from encdyn.paths import fmu_dir
from encdyn.results import table_csv
from encdyn.runner import run_graph


def test_a_serve_drops_a_bad_or_oversized_request_and_keeps_serving(tmp_path):
    most = limit("SERVE_REQUEST_BYTES")
    with Serve() as serve:
        host, port = serve.address.rsplit(":", 1)
        for frame in ((most + 1).to_bytes(4, "big"), (5).to_bytes(4, "big") + b"{nope"):
            with socket.create_connection((host, int(port)), timeout=30) as s:
                s.sendall(frame)
                assert s.recv(1) == b""  # the serve closed this connection, answering nothing
        graph = mk.graph(tmp_path, edit=lambda g: g["components"]["osc"].update(at=serve.address))
        remote = run_graph(graph, engine="mosaik")  # and still runs a component
        rc, log = serve.stop()
    assert table_csv(remote.table) == table_csv(run_graph(mk.graph(tmp_path, name="local.json")).table)
    assert f"a request of {most + 1} bytes (at most {most})" in log
    assert "session ended: JSONDecodeError" in log and rc == 0


class FakeServe:
    """A listener that answers the first request it gets with `answer(request_id)` (raw bytes)."""

    def __init__(self, answer) -> None:
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.address = f"127.0.0.1:{self.sock.getsockname()[1]}"
        self.answer = answer
        self.thread = threading.Thread(target=self.serve, daemon=True)
        self.thread.start()

    def serve(self) -> None:
        conn, _ = self.sock.accept()
        with conn:
            size = int.from_bytes(conn.recv(4, socket.MSG_WAITALL), "big")
            _, msg_id, _ = json.loads(conn.recv(size, socket.MSG_WAITALL))
            conn.sendall(self.answer(msg_id))
            conn.recv(1)  # until the run closes the connection

    def close(self) -> None:
        self.sock.close()
        self.thread.join(30)


def _framed(value: object) -> bytes:
    body = json.dumps(value).encode()
    return len(body).to_bytes(4, "big") + body


def _run_against(tmp_path: Path, answer, capsys) -> tuple[int, str, dict]:
    fake = FakeServe(answer)
    try:
        graph = mk.graph(tmp_path, edit=lambda g: g["components"]["osc"].update(at=fake.address))
        out = tmp_path / "out"
        code = cli.main(["run", str(graph), "--engine", "mosaik", "--out", str(out)])
    finally:
        fake.close()
    summary = json.loads((out / "summary.json").read_text())
    return code, capsys.readouterr().err, summary | {"at": fake.address}


def test_an_oversized_answer_stops_the_run_naming_the_component(tmp_path, capsys):
    code, err, s = _run_against(tmp_path, lambda msg_id: (MAX_FRAME_BYTES + 1).to_bytes(4, "big"), capsys)
    assert code == 1 and s["failure"] == "fmu_error" and s["steps_done"] == 0
    assert (f"component 'osc' (DuffingPlain) at {s['at']}: init broke mosaik's protocol: an answer of "
            f"{MAX_FRAME_BYTES + 1} bytes (at most {MAX_FRAME_BYTES})") in err


def test_an_answer_to_another_request_stops_the_run_naming_the_component(tmp_path, capsys):
    code, err, s = _run_against(tmp_path, lambda msg_id: _framed([1, msg_id + 7, {}]), capsys)
    assert code == 1 and s["distributed"]["stopped"]["component"] == "osc"
    assert (f"component 'osc' (DuffingPlain) at {s['at']}: init broke mosaik's protocol: an answer to "
            "request 7, expected 0") in err  # the run's first request is number 0


def test_an_answer_to_no_request_stops_the_run_naming_the_component(tmp_path, capsys):
    meta = {"api_version": "3.0", "type": "time-based", "models": {"osc": {"public": True, "params": [],
                                                                           "attrs": []}}}
    # init's answer, then a frame nothing asked for: the next request (create) finds the link cut
    code, err, s = _run_against(tmp_path, lambda msg_id: _framed([1, msg_id, meta]) + _framed([1, 1, {}]),
                                capsys)
    assert code == 1 and s["distributed"]["stopped"]["component"] == "osc"
    assert f"component 'osc' (DuffingPlain) at {s['at']}: create broke mosaik's protocol: an answer to no " \
           "request" in err



def test_an_answer_that_is_not_mosaiks_stops_the_run_naming_the_component(tmp_path, capsys):
    code, err, s = _run_against(tmp_path, lambda msg_id: _framed({"kind": 1}), capsys)
    assert code == 1 and s["distributed"]["stopped"]["component"] == "osc"
    assert (f"component 'osc' (DuffingPlain) at {s['at']}: init broke mosaik's protocol: an answer that is "
            "not [kind, id, content]: \"{'kind': 1}\"") in err


@pytest.mark.parametrize("public", ["../outside.pub", "keys/missing.pub", "keys", "/etc/hostname"])
def test_a_served_models_file_parameter_outside_the_serves_directory_is_refused(tmp_path, public):
    # a file parameter of a model served from a serve's own directory names a file in it: one that
    # leaves the directory, or is not a file there, is refused naming the parameter and the directory
    repo = tmp_path / "repository"
    (repo / "keys").mkdir(parents=True)
    shutil.copy(fmu_dir() / "DuffingCloudUpdate.fmu", repo)
    (tmp_path / "outside.pub").write_bytes((mk.EXAMPLES / "keys" / "duffing_split.pub").read_bytes())
    with Serve("--fmus", str(repo)) as serve:
        def edit(g: dict) -> None:
            cloud = g["components"]["cloud"]
            del cloud["fmu"]
            cloud.update(model="DuffingCloudUpdate", at=serve.address)
            cloud["parameters"]["publicFile"] = public
            g["experiment"]["engine"] = "mosaik"
            del g["reference"]

        result = run_graph(mk.graph(tmp_path, "duffing_split", edit=edit))
        serve.stop()
    s = result.summary
    assert s["failure"] == "fmu_error" and s["distributed"]["stopped"]["component"] == "cloud"
    assert (f"fmi2Instantiate refused: parameter 'publicFile' = '{public}' is not a file in {repo} (a served "
            "model's *File parameters name files in the serve's directory)") in s["message"]


_OLD_SERVE = """
import sys
from encdyn import cli
from encdyn.distributed import fmusim
sent = fmusim._Member.sent
fmusim._Member.sent = lambda self, steps: {k: v for k, v in sent(self, steps).items() if k != fmusim.STEP_NS}
sys.exit(cli.main(["serve", "--listen", "127.0.0.1:0", "--insecure-loopback", "--fmus", sys.argv[1],
                   "--once"]))
"""


def test_a_serve_whose_steps_lack_their_timings_is_a_named_fault(tmp_path, capsys):
    # another version's serve: its step answers carry the outputs but not each doStep time
    proc = subprocess.Popen([sys.executable, "-c", _OLD_SERVE, str(fmu_dir())], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL)
    try:
        assert proc.stdout is not None
        line = Lines(proc.stdout.fileno()).next(time.monotonic() + 60)
        address = line[len(READY):].split()[0]
        graph = mk.graph(tmp_path, edit=lambda g: g["components"]["osc"].update(at=address))
        out = tmp_path / "out"
        code = cli.main(["run", str(graph), "--engine", "mosaik", "--out", str(out)])
    finally:
        proc.kill()
        proc.wait(30)
    assert code == 1
    err = capsys.readouterr().err
    assert (f"component 'osc' (DuffingPlain) at {address}: fmi2DoStep answered a step without each "
            "component's doStep time (expected an encdyn serve of this version there)") in err
    assert json.loads((out / "summary.json").read_text())["distributed"]["stopped"]["component"] == "osc"


def test_an_answer_nested_too_deeply_is_a_named_protocol_fault(tmp_path, capsys):
    deep = b"[" * 200_000  # deeper than Python's JSON parser goes
    code, err, s = _run_against(tmp_path, lambda msg_id: len(deep).to_bytes(4, "big") + deep, capsys)
    assert code == 1 and s["distributed"]["stopped"]["component"] == "osc"
    assert f"component 'osc' (DuffingPlain) at {s['at']}: init broke mosaik's protocol: an answer nested " \
           "too deeply to read" in err


def _kind_of_socket(kind: str) -> socket.socket:
    if kind == "datagram":
        return socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    if kind == "listening":
        sock.bind("")  # an autobound abstract name: nothing on disk
        sock.listen()
    return sock


@pytest.mark.parametrize(("kind", "why"), [("datagram", "not a stream socket"),
                                           ("listening", "not connected"), ("unconnected", "not connected")])
def test_serve_fd_refuses_a_socket_that_is_not_a_connection(kind, why):
    with _kind_of_socket(kind) as sock:
        fd = sock.fileno()
        done = subprocess.run([sys.executable, "-m", "encdyn.cli", "serve", "--fd", str(fd)],
                              pass_fds=(fd,), capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stdout == ""  # never ready: nothing to wait for
    assert done.stderr == (f"encdyn serve: error: --fd {fd}: {why} (expected a connected stream socket "
                           "this process inherited, above 2)\n")


def test_a_served_model_description_over_the_limits_is_refused_by_the_serve(tmp_path, capsys):
    # the serve reads its model descriptions through the same limits as every other reader: one
    # of more than ENCDYN_MAX_VARIABLES variables is refused there, and the run names it (exit 2)
    repo = tmp_path / "repository"
    repo.mkdir()
    extra = "".join(f'<ScalarVariable name="extra{i}" valueReference="{90_000 + i}" causality="local">'
                    "<Real/></ScalarVariable>" for i in range(100_001))
    mk.fmu_with(repo, "DuffingPlain.fmu", "Big.fmu",
                lambda xml: xml.replace("<ModelVariables>", "<ModelVariables>" + extra))
    with Serve("--fmus", str(repo)) as serve:
        def edit(g: dict) -> None:
            osc = g["components"]["osc"]
            del osc["fmu"]
            osc.update(model="Big", at=serve.address)
            g["experiment"]["engine"] = "mosaik"
        graph = mk.graph(tmp_path, edit=edit)
        assert cli.main(["run", str(graph), "--out", str(tmp_path / "out")]) == 2
        serve.stop()
    err = capsys.readouterr().err.strip()
    assert f"$.components.osc.model: the encdyn serve at {serve.address}: refused: " in err
    assert "Big.fmu: modelDescription.xml has more than 100,000 model variables (ENCDYN_MAX_VARIABLES" in err
    assert len(err.splitlines()) == 1 and not (tmp_path / "out").exists()
