"""Mutual TLS 1.3 between a run and its serves (docs/distributed.md, "Security"), on loopback:
a run whose every simulator is a TLS serve gives the local engine's results; a serve lets in
only a client with a certificate of the deployment's CA, and a run only a serve with one for
the address it was given; every refusal is one line naming the peer and the reason."""

from __future__ import annotations

import datetime
import json
import shutil
import socket
import ssl
from pathlib import Path

import pytest
from serve_support import Serve, moving

from encdyn import cli
from encdyn.distributed.tls import init_ca, issue
from encdyn.graph import ALGORITHMS
from encdyn.paths import fmu_dir
from encdyn.results import table_csv
from encdyn.runner import run_graph

ALL_EXAMPLES = ("duffing_plain", "duffing_encrypted", "teleop_plain", "teleop_encrypted", "teleop_split",
                "duffing_split")


@pytest.fixture(scope="module")
def pki(tmp_path_factory) -> Path:
    """The deployment's CA ("ca") with a serve's certificate for 127.0.0.1 and a run's; another CA
    with the same two; an expired serve certificate and one for another address."""
    d = tmp_path_factory.mktemp("pki")
    for ca in ("ca", "other"):
        init_ca(d / ca)
        issue(d / ca, "serve", ["127.0.0.1"])
        issue(d / ca, "run", [])
    long_ago = datetime.datetime(2020, 1, 1, tzinfo=datetime.UTC)
    issue(d / "ca", "expired", ["127.0.0.1"], days=1, starts=long_ago)
    issue(d / "ca", "elsewhere", ["127.0.0.2"])
    return d


@pytest.fixture(scope="module")
def repository(repo_root, built_fmu_dir, tmp_path_factory) -> Path:
    """A serve's repository: the built FMUs and the examples' public files (keys/)."""
    repo = tmp_path_factory.mktemp("repository")
    for fmu in built_fmu_dir.glob("*.fmu"):
        shutil.copy(fmu, repo)
    shutil.copytree(repo_root / "examples" / "keys", repo / "keys")
    return repo


def example_copy(repo_root: Path, name: str, dest: Path, address: str | None = None, tls: object = None,
                 steps: int = 200) -> Path:
    """Example `name`, `steps` steps, judged on the error alone; with `address`, every component
    placed there (its files the serve's: relative, as the example writes them) and
    experiment.tls = `tls`; else the files beside the example."""
    source = repo_root / "examples" / f"{name}.json"
    g = json.loads(source.read_text())
    for c in g["components"].values():
        c["fmu"] = str((source.parent / c["fmu"]).resolve())
        if address is not None:
            c["at"] = address
            c.pop("site", None)
        else:
            for key, value in c.get("parameters", {}).items():
                if key.endswith("File"):
                    c["parameters"][key] = str((source.parent / value).resolve())
    g["experiment"]["stop"] = g["experiment"].get("start", 0.0) + steps * g["experiment"]["step"]
    if address is not None:
        g["experiment"].update(tls=tls, engine="mosaik")
    g["criteria"]["cycle_time_us"] = 1e6
    if "graph" in g.get("reference", {}):
        g["reference"]["graph"] = str((source.parent / g["reference"]["graph"]).resolve())
    path = dest / f"{name}{'_placed' if address else ''}.json"
    path.write_text(json.dumps(g))
    return path


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("name", ALL_EXAMPLES)
def test_a_run_whose_every_channel_is_mutual_tls_gives_the_local_results(repo_root, pki, repository,
                                                                         tmp_path, name, algorithm):
    local = run_graph(example_copy(repo_root, name, tmp_path), algorithm=algorithm)
    with Serve("--fmus", str(repository), tls=pki / "ca" / "serve") as serve:
        graph = example_copy(repo_root, name, tmp_path, serve.address, str(pki / "ca" / "run"))
        remote = run_graph(graph, algorithm=algorithm)
        rc, log = serve.stop()
    assert remote.summary.get("message") is None, remote.summary["message"]
    assert table_csv(remote.table) == table_csv(local.table) and moving(local.table)
    sims = remote.summary["distributed"]["simulators"].values()
    assert {s["channel"] for s in sims} == {"mutual TLS 1.3"} and len(sims) == len(local.graph.components)
    assert rc == 0 and log.count("(certificate 'run')") == len(sims)


def test_a_run_says_which_channels_are_unauthenticated(examples_dir, tmp_path, capsys):
    with Serve() as serve:  # --insecure-loopback
        graph = json.loads(examples_dir["teleop_plain"].read_text())
        graph["components"]["controller"]["at"] = serve.address
        path = tmp_path / "g.json"
        path.write_text(json.dumps(graph))
        assert cli.main(["run", str(path), "--engine", "mosaik", "--out", str(tmp_path / "out")]) == 0
        serve.stop()
    err = capsys.readouterr().err
    assert (f"encdyn run: warning: the channel to component 'controller' at {serve.address} is "
            "unauthenticated and unencrypted (no experiment.tls)") in err
    sims = json.loads((tmp_path / "out" / "summary.json").read_text())["distributed"]["simulators"]
    assert sims["controller"]["channel"] == "plain TCP, unauthenticated"
    assert sims["local"]["channel"] == "socket pair"


@pytest.fixture
def examples_dir(repo_root, built_fmu_dir, tmp_path):
    from serve_support import copy_examples

    return copy_examples(repo_root, built_fmu_dir, tmp_path)


# --- refusals: each one line, naming the peer and the reason


def _refused_run(repo_root: Path, tmp_path: Path, serve_cert: Path, tls: object,
                 capsys) -> tuple[int, str, str]:
    with Serve("--fmus", str(fmu_dir()), tls=serve_cert) as serve:
        graph = example_copy(repo_root, "duffing_plain", tmp_path, serve.address, tls, steps=10)
        code = cli.main(["run", str(graph), "--out", str(tmp_path / "out")])
        _, log = serve.stop()
    return code, capsys.readouterr().err, log + f"\naddress {serve.address}"


@pytest.mark.parametrize(("serve_cert", "reason"), [
    ("other/serve", "certificate verify failed: self-signed certificate in certificate chain"),
    ("ca/expired", "certificate verify failed: certificate has expired"),
    ("ca/elsewhere", "certificate verify failed: IP address mismatch, certificate is not valid for "
                     "'127.0.0.1'"),
])
def test_a_run_refuses_a_serve_without_a_valid_certificate_for_its_address(repo_root, pki, tmp_path,
                                                                           capsys, serve_cert, reason):
    code, err, log = _refused_run(repo_root, tmp_path, pki / serve_cert, str(pki / "ca" / "run"), capsys)
    address = log.rsplit("address ", 1)[1]
    assert code == 1
    assert (f"component 'osc' (DuffingPlain) at {address}: connect TLS: {reason} (expected a serve with a "
            "certificate of this run's CA for 127.0.0.1)") in err
    assert "instantiated" not in log


def test_a_serve_refuses_a_client_certificate_of_another_ca(repo_root, pki, tmp_path, capsys):
    tls = {"cert": str(pki / "other" / "run" / "cert.pem"), "key": str(pki / "other" / "run" / "key.pem"),
           "ca": str(pki / "ca" / "ca.pem")}  # it trusts the serve, the serve does not trust it
    code, err, log = _refused_run(repo_root, tmp_path, pki / "ca" / "serve", tls, capsys)
    assert code == 1 and "init lost the connection before any answer (the serve may have refused this " \
        "run's certificate: its log says why)" in err
    assert "refused: TLS: certificate verify failed" in log and "instantiated" not in log


def _raw(address: str, context: ssl.SSLContext | None) -> bytes:
    """A mosaik `init` of the key holder from a client of our own; what the serve answers."""
    host, port = address.rsplit(":", 1)
    body = json.dumps([0, 0, ["init", ["x"], {"time_resolution": 1.0, "components": [
        {"component": "k", "model": "TeleopKeyHolderLocal", "parameters": {}, "inputs": [], "outputs": [],
         "sends": [], "limbs": {}}], "links": [], "algorithm": "jacobi", "start": 0, "stop": 1,
        "step": 0.1}]]).encode()
    with socket.create_connection((host, int(port)), timeout=30) as plain:
        sock = context.wrap_socket(plain, server_hostname=host) if context is not None else plain
        try:
            sock.sendall(len(body).to_bytes(4, "big") + body)
            return sock.recv(1 << 16)
        except (ssl.SSLError, ConnectionError) as exc:
            return repr(exc).encode()


@pytest.mark.parametrize("client", ["plain", "no-certificate"])
def test_a_serve_lets_no_unauthenticated_client_in(pki, client):
    # the oracle of the report: a client of its own that asks a served key holder to instantiate
    context = None
    if client == "no-certificate":
        context = ssl.create_default_context(cafile=str(pki / "ca" / "ca.pem"))
    with Serve(tls=pki / "ca" / "serve") as serve:
        answer = _raw(serve.address, context)
        rc, log = serve.stop()
    assert b"TeleopKeyHolderLocal" not in answer and b'"models"' not in answer  # no init was answered
    why = "peer did not return a certificate" if client == "no-certificate" else "wrong version number"
    refusal = next(line for line in log.splitlines() if "refused" in line)
    assert refusal.startswith("encdyn serve: 127.0.0.1:") and f"refused: TLS: {why}" in refusal
    assert "instantiated" not in log and rc == 0
