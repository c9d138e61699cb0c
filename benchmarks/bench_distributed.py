"""The macro step on the mosaik engine against the local engine and against mosaik's own floor,
all measured in the same run (docs/distributed.md, README "Performance").

  local       `encdyn run` on the same graph (the in-process master)
  mosaik      --engine mosaik: one simulator process per site (the plant and key holder of each
              side, the evaluator), started by the run on socket pairs, as every run does
  floor       the same scenario (topology, connections, initialization, outputs) with no-op
              simulators that answer every call at once with the same number of values: what
              mosaik and the engine's bookkeeping cost without any FMU (on Unix sockets: the
              same kind of connection as a socket pair's)
  mosaik/tcp  the same simulators as `encdyn serve` processes on loopback TCP ports, placed with
  floor/tcp   "at" (how a serve on another host is reached), and their floor

and, for the machine, a round trip between two processes on one CPU and on two, over loopback
TCP and over a Unix socket: what waking a process costs here, which every remote call pays.

The graph is examples/teleop_split.json when it exists, else teleop_encrypted.json. Each engine
runs ROUNDS times, interleaved; the medians of the runs' median macro steps are printed with the
ratios (targets: mosaik <= 1.3 x floor, and >= 1 kHz on this host; both transports).

    .venv/bin/python benchmarks/bench_distributed.py [--rounds N] [--stop SECONDS]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import mosaik_api_v3
import uvloop

from encdyn.distributed.address import parse_address
from encdyn.distributed.fmusim import EXTRA_METHODS, OUTPUTS_WITH_STEP, PACE, PACE_IN, STEP_NS
from encdyn.distributed.placement import sites_of
from encdyn.distributed.processes import Lines
from encdyn.distributed.serve import READY, serve
from encdyn.distributed.wire import LIMB_BYTES, text_of
from encdyn.graph import load_graph
from encdyn.paths import REPO_ROOT, fmu_dir
from encdyn.runner import run_graph
from encdyn.sweep.point import files_from

_EXAMPLES = REPO_ROOT / "examples"


class NoopSimulator(mosaik_api_v3.Simulator):
    """FmuSimulator's protocol without an FMU: the same entities and attributes, constant values
    of the same size (a double, or the text of zero limbs for a ciphertext), the same answer to a
    step (with its outputs, when the master asks for that)."""

    def __init__(self, log: Any = None) -> None:
        super().__init__({"models": {}, "extra_methods": EXTRA_METHODS})

    def init(self, sid: str, time_resolution: float = 1.0, **p: Any) -> dict[str, Any]:
        self.values = {c["component"]: {n: self.value(n, c["limbs"]) for n in c["outputs"]}
                       for c in p["components"]}
        self.sends = {c["component"]: {n: self.value(n, c["limbs"]) for n in c["sends"]}
                      for c in p["components"]}
        self.with_step = bool(p.get(OUTPUTS_WITH_STEP))
        self.meta["models"] = {c["component"]: {"public": True, "params": [],
                                                "attrs": [*c["inputs"], *c["outputs"], PACE, PACE_IN]}
                               for c in p["components"]}
        return self.meta

    @staticmethod
    def value(name: str, limbs: dict[str, int]) -> Any:
        if name in limbs:
            return text_of(bytes(LIMB_BYTES * limbs[name]))
        return 0 if name.endswith("]") else 1 / 3  # one limb (an Integer), or a double

    def create(self, num: int, model: str, **params: Any) -> list[dict[str, Any]]:
        return [{"eid": model, "type": model}]

    def outputs_now(self, component: str) -> dict[str, Any]:
        return self.values[component]

    def exit_init(self, component: str, inputs: dict[str, Any]) -> dict[str, Any]:
        return self.values[component]

    def step(self, time: int, inputs: dict[str, Any], max_advance: int) -> int | list[Any]:
        if self.with_step:
            return [time + 1, {n: {**v, PACE: time + 1, STEP_NS: 0} for n, v in self.sends.items()}]
        return time + 1

    def get_data(self, outputs: dict[str, list[str]]) -> dict[str, dict[str, Any]]:
        return {eid: {a: self.values[eid].get(a, 0) for a in attrs} for eid, attrs in outputs.items()}

    def finish(self, t: float) -> None:
        pass


def _echo(conn: socket.socket) -> None:
    while data := conn.recv(4096):
        conn.sendall(data)
    os._exit(0)


def round_trip_us(cpus: tuple[int, int], unix: bool, n: int = 3000) -> float:
    """The median round trip of 100 bytes between this process and a child echoing them, each
    pinned to one of `cpus`, over loopback TCP or a Unix socket: the machine's own cost of waking
    a process (on another CPU: through an inter-processor interrupt, which a virtual machine's
    halted vCPU takes from its hypervisor), under every mosaik call."""
    if unix:
        near, far = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
    else:
        with socket.create_server(("127.0.0.1", 0)) as listener:
            near = socket.create_connection(listener.getsockname())
            far, _ = listener.accept()
        for end in (near, far):
            end.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    child = os.fork()
    if child == 0:  # the echo: no Python beyond recv and send
        os.sched_setaffinity(0, {cpus[1]})
        near.close()
        _echo(far)
    far.close()
    mask = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {cpus[0]})
    try:
        with near:
            times = []
            for _ in range(n):
                t0 = time.perf_counter_ns()
                near.sendall(bytes(100))
                got = 0
                while got < 100:
                    chunk = near.recv(4096)
                    if not chunk:
                        raise SystemExit("the echo process of the round-trip measurement ended early")
                    got += len(chunk)
                times.append(time.perf_counter_ns() - t0)
    finally:
        os.sched_setaffinity(0, mask)
        os.waitpid(child, 0)
    return statistics.median(times) / 1e3


def the_graph() -> Path:
    split = _EXAMPLES / "teleop_split.json"
    return split if split.exists() else _EXAMPLES / "teleop_encrypted.json"


def shortened(graph: Path, stop: float, dest: Path, at: dict[str, str] | None = None, kind: str = "") -> Path:
    g = json.loads(graph.read_text())
    g["experiment"]["stop"] = g["experiment"].get("start", 0.0) + stop
    for name, comp in g["components"].items():
        comp["fmu"] = str((graph.parent / comp["fmu"]).resolve())
        if name in (at or {}):  # its files are the serve's, in its repository as beside the graph
            comp["at"] = at[name]
        else:
            comp["parameters"] = files_from(graph.parent, comp.get("parameters", {}))  # graph-relative
    ref = g.get("reference", {})
    if "graph" in ref:
        ref["graph"] = str((graph.parent / ref["graph"]).resolve())
    out = dest / f"{graph.stem}{'_' + kind if kind else ''}.json"
    out.write_text(json.dumps(g))
    return out


def median_step_us(graph: Path, engine: str) -> float:
    return float(run_graph(graph, engine=engine).summary["cycle_time_us"]["median"])


SITES = (1, 2, 4, 8)


def independent(n: int, stop: float, dest: Path, at: list[str] | None = None) -> Path:
    """n independent sites: copies of duffing_plain's oscillator, unconnected, each a site of its
    own (a simulator the run starts, or placed at at[i]), each recorded; no reference."""
    source = _EXAMPLES / "duffing_plain.json"
    base = json.loads(source.read_text())
    osc = base["components"]["osc"]
    osc["fmu"] = str((source.parent / osc["fmu"]).resolve())
    comps = {f"osc{i}": {**osc, **({"at": at[i]} if at else {})} for i in range(n)}
    g = {"components": comps, "connections": [], "record": [f"osc{i}.x" for i in range(n)],
         "experiment": {**base["experiment"], "stop": stop, "engine": "mosaik"},
         "criteria": {"error_percent": 100.0, "cycle_time_us": 1e6}}
    out = dest / f"sites{n}{'_floor' if at else ''}.json"
    out.write_text(json.dumps(g))
    return out


def sites_axis(stop: float, rounds: int, dest: Path, procs: list[subprocess.Popen[bytes]]) -> None:
    """The macro step of n independent sites on the engine (socket pairs) against mosaik's floor
    for the same scenario (no-op simulators on Unix sockets), both in this run, n in SITES."""
    runs: dict[tuple[int, str], list[float]] = {}
    graphs = {}
    for n in SITES:
        sockets = [f"unix:{dest}/sites{n}_{i}.sock" for i in range(n)]
        names = [f"osc{i}" for i in range(n)]
        at = start_servers(names, sockets, True, dest, procs)
        graphs[n, "mosaik"] = independent(n, stop, dest)
        graphs[n, "floor"] = independent(n, stop, dest, [at[name] for name in names])
    for _ in range(rounds):
        for key, graph in graphs.items():
            runs.setdefault(key, []).append(median_step_us(graph, "mosaik"))
    print(f"independent sites (duffing_plain's oscillator each), {round(stop / 0.01)} macro steps, {rounds} "
          "rounds")
    print(f"{'sites':>5} {'mosaik (us)':>12} {'floor (us)':>11} {'ratio':>6}")
    for n in SITES:
        m, f = statistics.median(runs[n, "mosaik"]), statistics.median(runs[n, "floor"])
        print(f"{n:>5} {m:>12.1f} {f:>11.1f} {m / f:>6.2f}  (target <= 1.3)")


def repository(graph: Path, dest: Path) -> Path:
    """A serve's repository for the graph: the built FMUs, and the graph's files (its keys/)."""
    repo = dest / "repository"
    shutil.copytree(fmu_dir(), repo)
    if (graph.parent / "keys").is_dir():
        shutil.copytree(graph.parent / "keys", repo / "keys")
    return repo


@contextlib.contextmanager
def serves() -> Iterator[list[subprocess.Popen[bytes]]]:
    """The serve processes a measurement starts, each stopped at the end, also on a failure."""
    procs: list[subprocess.Popen[bytes]] = []
    try:
        yield procs
    finally:
        for p in procs:
            p.terminate()
            p.wait(10)


def start_servers(names: list[str], listen: list[str], noop: bool, repo: Path,
                  procs: list[subprocess.Popen[bytes]]) -> dict[str, str]:
    """A serve per name, listening there (no-op simulators, or `encdyn serve` of `repo`), each
    added to `procs` as it starts (the caller stops them, also when a later one fails); where
    each is."""
    at = {}
    for name, address in zip(names, listen, strict=True):
        cmd = ([sys.executable, __file__, "--noop-serve", address] if noop else
               [sys.executable, "-m", "encdyn.cli", "serve", "--listen", address, "--fmus", str(repo),
                "--insecure-loopback", "--quiet"])
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE)
        procs.append(p)
        assert p.stdout is not None
        line = Lines(p.stdout.fileno()).next(time.monotonic() + 60)
        if not line.startswith(READY):
            raise SystemExit(f"a simulator process did not start: {line!r}")
        at[name] = line[len(READY):].split()[0]
    return at


KINDS = ("local", "mosaik", "floor", "mosaik/tcp", "floor/tcp")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--stop", type=float, default=2.0, help="simulated seconds per run")
    ap.add_argument("--sites", action="store_true", help="the sites axis instead: 1, 2, 4, 8 independent "
                    "sites against mosaik's floor for each")
    ap.add_argument("--noop-serve", metavar="ADDRESS", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.noop_serve:
        at = parse_address(args.noop_serve, "--noop-serve")
        uvloop.run(serve(at, NoopSimulator, log=lambda text: None))
        return
    if args.sites:
        with tempfile.TemporaryDirectory() as tmp, serves() as procs:
            sites_axis(args.stop, args.rounds, Path(tmp), procs)
        return
    source = the_graph()
    with tempfile.TemporaryDirectory() as tmp:
        g = load_graph(source, engine="mosaik")
        sites = sites_of(g.data, g.order, g.connections, g.algorithm, g.name)  # the simulators the run has
        names = [s.name for s in sites]
        with serves() as procs:
            graphs = {"local": shortened(source, args.stop, Path(tmp))}
            graphs["mosaik"] = graphs["local"]
            repo = repository(source, Path(tmp))
            sockets = [f"unix:{tmp}/noop{i}.sock" for i in range(len(names))]
            ports = ["127.0.0.1:0"] * len(names)
            for kind, noop, listen in (("floor", True, sockets), ("floor/tcp", True, ports),
                                       ("mosaik/tcp", False, ports)):
                at_site = start_servers(names, listen, noop, repo, procs)
                at = {name: at_site[s.name] for s in sites for name in s.members}
                graphs[kind] = shortened(source, args.stop, Path(tmp), at, kind.replace("/", "_"))
            runs: dict[str, list[float]] = {k: [] for k in KINDS}
            for _ in range(args.rounds):
                for kind in runs:
                    runs[kind].append(median_step_us(graphs[kind], "local" if kind == "local" else "mosaik"))
    cpus = sorted(os.sched_getaffinity(0))
    pairs = {"one CPU": (cpus[0], cpus[0])} | ({"two CPUs": (cpus[0], cpus[1])} if len(cpus) > 1 else {})
    wake = {f"{where} {'unix' if unix else 'tcp'}": round_trip_us(pair, unix)
            for where, pair in pairs.items() for unix in (False, True)}
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(f"{source.name}: {len(g.components)} components in {len(sites)} simulator processes, "
          f"{round(args.stop / g.step)} macro steps per run, {args.rounds} rounds")
    print(f"{'engine':<11} {'macro step (us)':>16} {'rate (kHz)':>11}")
    for k in KINDS:
        print(f"{k:<11} {med[k]:>16.1f} {1e3 / med[k]:>11.2f}")
    print("round trip between two processes (the machine's wake-up cost): "
          + ", ".join(f"{where} {us:.1f} us" for where, us in wake.items()))
    for suffix in ("", "/tcp"):
        m, f = med["mosaik" + suffix], med["floor" + suffix]
        print(f"mosaik{suffix} / floor{suffix} = {m / f:.2f} (target <= 1.3); mosaik{suffix} / local = "
              f"{m / med['local']:.1f}; rate {1e3 / m:.2f} kHz (target >= 1)")
    print(f"unix / tcp = {med['mosaik'] / med['mosaik/tcp']:.2f} (the run's own simulators against serves on "
          "loopback ports)")


if __name__ == "__main__":
    main()
