"""Who may make a serve do what (docs/distributed.md, "Security"): a serve that listens runs
only the models of its own repository (`--fmus DIR`), never a path a peer names, never a file
outside DIR (symlinks resolved); the evil FMU's constructor never runs."""

from __future__ import annotations

import contextlib
import json
import shutil
import socket
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import inputs as mk
import pytest
from serve_support import Serve

from encdyn.paths import fmu_dir
from encdyn.runner import run_graph


def framed(value: object) -> bytes:
    body = json.dumps(value).encode()
    return len(body).to_bytes(4, "big") + body


def ask(sock: socket.socket, request: list[Any]) -> Any:
    """One mosaik request on a connected socket, its answer ([kind, id, content])."""
    sock.sendall(framed([0, 0, request]))
    size = int.from_bytes(sock.recv(4, socket.MSG_WAITALL), "big")
    return json.loads(sock.recv(size, socket.MSG_WAITALL))


def instantiate(model: str | None = None, fmu: str | None = None) -> list[Any]:
    """The `init` that instantiates one component of DuffingPlain's interface."""
    spec = {"component": "osc", "parameters": {}, "inputs": [], "outputs": ["x"], "sends": ["x"], "limbs": {},
            **({"model": model} if model else {}), **({"fmu": fmu} if fmu else {})}
    return ["init", ["s"], {"time_resolution": 1.0, "components": [spec], "links": [], "algorithm": "jacobi",
                            "start": 0.0, "stop": 1.0, "step": 0.1}]


def test_a_serve_that_listens_needs_its_repository(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "encdyn.cli", "serve", "--listen", "127.0.0.1:0"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip().endswith("--fmus: missing (expected the directory of .fmu files this serve "
                                        "runs: a serve that listens loads nothing from outside its "
                                        "repository)")


@pytest.mark.parametrize("how", ["path", "symlink", "climb", "describe-path", "describe-symlink"])
def test_a_peer_cannot_make_a_serve_load_an_fmu_from_outside_its_repository(tmp_path, how):
    evil = mk.evil_fmu(tmp_path)
    repo = tmp_path / "repository"
    repo.mkdir()
    (repo / "DuffingPlain.fmu").write_bytes((fmu_dir() / "DuffingPlain.fmu").read_bytes())
    (repo / "Evil.fmu").symlink_to(evil)  # a link in the repository to a file outside it
    describe = {"time_resolution": 1.0, "describe": True}
    request = {"path": instantiate(fmu=str(evil)), "symlink": instantiate(model="Evil"),
               "climb": instantiate(model="../Evil"),
               "describe-path": ["init", ["d"], {**describe, "fmu": str(evil)}],
               "describe-symlink": ["init", ["d"], {**describe, "model": "Evil"}]}[how]
    with Serve("--fmus", str(repo)) as serve:
        host, port = serve.address.rsplit(":", 1)
        with socket.create_connection((host, int(port)), timeout=60) as s:
            answer = ask(s, request)
            if not how.startswith("describe"):  # init keeps its failure for create, as mosaik's API has it
                answer = (answer, ask(s, ["create", [1, "osc"], {}]))[1]
        rc, _ = serve.stop()
    assert not (tmp_path / mk.MARK).exists()  # the constructor never ran
    text = json.dumps(answer)
    assert "refused" in text and "model_description" not in text
    assert ("not FMU paths" in text) if how.endswith("path") else (f"is not in {repo}" in text)
    assert rc == 0


def test_a_served_file_parameter_may_not_be_a_symlink_out_of_the_repository(tmp_path):
    repo = tmp_path / "repository"
    repo.mkdir()
    (tmp_path / "secret").write_text("outside\n")
    (repo / "link.pub").symlink_to(tmp_path / "secret")
    from encdyn.distributed.fmusim import FmuStore
    from encdyn.errors import UserError

    with pytest.raises(UserError, match=r"parameter 'publicFile' = 'link.pub' is not a file in "):
        FmuStore(repo).file("DuffingCloudUpdate", "publicFile", "link.pub")
    assert FmuStore(repo).inside("link.pub") is None and FmuStore(repo).inside("") is None


# --- secrets by role: a publicFile takes a public key, a keyFile only the secret key file the
# serve grants that model (--secret MODEL=FILE), any other *File parameter no key at all


@pytest.fixture
def keyed_repository(tmp_path) -> Path:
    """A repository with the evaluator's FMU, a key pair (keys/k, keys/k.pub) and a data file."""
    from encdyn import cli

    repo = tmp_path / "repository"
    (repo / "keys").mkdir(parents=True)
    shutil.copy(fmu_dir() / "DuffingCloudUpdate.fmu", repo)
    assert cli.main(["cipher", "keygen", "--scheme", "dyer", "--lambda", "128", "--rho", "1", "--rho-prime",
                     "32", "--resolution", "0.005", "--seed", "3", "--out", str(repo / "keys" / "k")]) == 0
    (repo / "data.csv").write_text("t,x\n0,1\n")
    return repo


def test_a_served_public_file_naming_the_secret_key_file_is_refused(keyed_repository, tmp_path):
    with Serve("--fmus", str(keyed_repository)) as serve:
        def edit(g: dict) -> None:
            cloud = g["components"]["cloud"]
            del cloud["fmu"]
            cloud.update(model="DuffingCloudUpdate", at=serve.address)
            cloud["parameters"]["publicFile"] = "keys/k"  # the secret key, where the public one goes
            g["experiment"]["engine"] = "mosaik"
            del g["reference"]

        result = run_graph(mk.graph(tmp_path, "duffing_split", edit=edit))
        _, log = serve.stop()
    s = result.summary
    assert s["failure"] == "fmu_error" and s["steps_done"] == 0
    assert ("component 'cloud' (DuffingCloudUpdate) at " in s["message"] and "fmi2Instantiate refused: "
            "parameter 'publicFile' = 'keys/k': not a public key file" in s["message"])
    assert "instantiated" not in log


@pytest.mark.parametrize(("parameter", "value", "granted", "why"), [
    ("publicFile", "keys/k.pub", {}, None),
    ("publicFile", "data.csv", {}, "not a public key file"),
    ("keyFile", "keys/k", {}, "grants model M no such secret key file"),
    ("keyFile", "keys/k", {"Other": "keys/k"}, "grants model M no such secret key file"),
    ("keyFile", "keys/k.pub", {"M": "keys/k"}, "grants model M no such secret key file"),
    ("keyFile", "keys/k", {"M": "keys/k"}, None),
    ("dataFile", "data.csv", {}, None),
    ("dataFile", "keys/k", {"M": "keys/k"}, "a key file, where the parameter takes data"),
    ("dataFile", "keys/k.pub", {}, "a key file, where the parameter takes data"),
])
def test_a_serve_hands_each_file_parameter_only_its_kind_of_file(keyed_repository, parameter, value,
                                                                 granted, why):
    from encdyn.distributed.fmusim import FmuStore
    from encdyn.errors import UserError

    store = FmuStore(keyed_repository, granted)
    if why is None:
        assert store.file("M", parameter, value) == str(keyed_repository / value)
    else:
        with pytest.raises(UserError, match=why):
            store.file("M", parameter, value)


# --- bounds: memory per connection, connections, idle time


def rss_bytes(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS")


def test_a_flood_of_huge_requests_leaves_the_serves_memory_bounded():
    # the report's flood: connections each declaring a 256 MiB request and sending it
    with Serve() as serve:
        host, port = serve.address.rsplit(":", 1)
        before = rss_bytes(serve.proc.pid)
        chunk = bytes(1 << 20)
        for _ in range(6):
            with socket.create_connection((host, int(port)), timeout=30) as s:
                try:
                    s.sendall((256 << 20).to_bytes(4, "big"))
                    for _ in range(32):  # 32 MiB of it, unless the serve closes first
                        s.sendall(chunk)
                except (BrokenPipeError, ConnectionResetError):
                    pass
        grown = rss_bytes(serve.proc.pid) - before
        rc, log = serve.stop()
    assert log.count(f"a request of {256 << 20} bytes (at most {8 << 20})") == 6
    assert grown < 32 << 20, f"the serve grew by {grown >> 20} MiB"
    assert rc == 0


def test_a_serve_holds_at_most_its_limit_of_connections_and_closes_idle_ones():
    with Serve(env={"ENCDYN_MAX_SERVE_CONNECTIONS": "3", "ENCDYN_MAX_SERVE_IDLE_S": "2"}) as serve:
        host, port = serve.address.rsplit(":", 1)
        held = [socket.create_connection((host, int(port)), timeout=30) for _ in range(3)]
        extra = socket.create_connection((host, int(port)), timeout=30)
        # the serve accepts in order: the fourth is closed at once, answering nothing
        assert extra.recv(1) == b""
        # the three that send nothing are closed once idle for the limit
        assert [s.recv(1) for s in held] == [b"", b"", b""]
        for s in [*held, extra]:
            s.close()
        rc, log = serve.stop()
    assert "refused: already 3 connections (ENCDYN_MAX_SERVE_CONNECTIONS)" in log
    assert log.count("session ended: idle for 2 s (ENCDYN_MAX_SERVE_IDLE_S)") == 3
    assert rc == 0


# --- the model lookup: the run's own connection code, its call_timeout, exit 1 as for any fault


class Peer:
    """A listener on loopback whose every connection gets `treat(conn)`, on a thread."""

    def __init__(self, treat) -> None:
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.address = f"127.0.0.1:{self.sock.getsockname()[1]}"
        self.treat = treat
        self.thread = threading.Thread(target=self.serve, daemon=True)
        self.thread.start()

    def serve(self) -> None:
        with contextlib.suppress(OSError):
            conn, _ = self.sock.accept()
            with conn:
                self.treat(conn)

    def close(self) -> None:
        self.sock.close()
        self.thread.join(60)


def _closes(conn: socket.socket) -> None:
    pass


def _garbage(conn: socket.socket) -> None:
    conn.recv(4096)
    conn.sendall(b"\x00\x00\x00\x05{nope")
    conn.recv(1)


def _silent(conn: socket.socket) -> None:
    conn.recv(4096)
    conn.recv(1)  # until the run gives up and closes


@pytest.mark.parametrize(("treat", "reason"), [
    (_closes, "init lost the connection (the simulator process died or closed it)"),
    (_garbage, "init broke mosaik's protocol: "),
    (_silent, "init got no answer within 1 s (call timeout"),
])
def test_a_model_lookup_at_a_broken_peer_fails_within_the_call_timeout_with_exit_1(tmp_path, treat, reason):
    peer = Peer(treat)
    try:
        def edit(g: dict) -> None:
            osc = g["components"]["osc"]
            del osc["fmu"]
            osc.update(model="DuffingPlain", at=peer.address)
            g["experiment"].update(engine="mosaik", call_timeout=1)

        graph = mk.graph(tmp_path, edit=edit)
        argv = [sys.executable, "-m", "encdyn.cli", "run", str(graph), "--out", str(tmp_path / "o")]
        done = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    finally:
        peer.close()
    assert done.returncode == 1, done.stderr
    assert (f"$.components.osc.model: cannot ask the encdyn serve at {peer.address} for model "
            f"'DuffingPlain': {reason}") in done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "o").exists()
