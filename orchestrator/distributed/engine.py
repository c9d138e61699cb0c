"""The mosaik master: the graph's sites as mosaik simulators, one connection each.

Placement: a site (encdyn.distributed.placement: the components sharing a "site", or one
component without) with "at" (HOST:PORT or unix:PATH) runs in that `encdyn serve`; every other
one in a serve process this run starts on a socket pair of its own (processes) and stops. A
connection inside a site stays there; between sites, a ciphertext travels as one value
(encdyn.distributed.wire). The algorithms map to mosaik connections:
  Jacobi        every connection time-shifted: a component steps from t with its producers'
                outputs at t (their previous step's, the initial outputs at the first step).
  Gauss-Seidel  a connection from a component earlier in the order is direct (its consumer waits
                for the producer's step to t+h); one from later in the order (a back edge) is
                time-shifted.
Initialization runs before mosaik's scheduler starts, as the local master does it: every
component enters initialization mode, then in dependency order gets its producers' current
outputs and exits it. Those initial outputs are the first row and the time-shifted connections'
initial data. Each site answers a step with that step's outputs (fmusim.OUTPUTS_WITH_STEP): its
link answers mosaik's get_data from them, and the run makes a row of them once every site has
answered that macro step, so a row exists only once every component has finished it.

Returns the local master's Trace (encdyn.master), so results, summary and metrics are
those of the local engine; DistributedTrace adds where each component ran, the bytes on the wire
and, after a fault, where and why the run stopped.
"""

from __future__ import annotations

import asyncio
import binascii
import logging
import ssl
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import uvloop
from mosaik.async_scenario import AsyncWorld

from encdyn.distributed.address import parse_address
from encdyn.distributed.fmusim import OUTPUTS_WITH_STEP, PACE, PACE_IN, STEP_NS
from encdyn.distributed.links import Fault, Link, LinkFault, LinkStarter
from encdyn.distributed.placement import Site, sites_of
from encdyn.distributed.plain import initial_outputs, is_plain
from encdyn.distributed.processes import Spawned
from encdyn.distributed.spin import Spinner
from encdyn.distributed.tls import graph_tls
from encdyn.errors import UserError
from encdyn.graph import Graph, VarRef, dependency_order
from encdyn.limbs import DIAGNOSTIC, FLAGS_LIMB
from encdyn.master import FmuError, Trace, check_keys, key_ids_of
from encdyn.termination import RunEnd, final_row

DEFAULT_CALL_TIMEOUT_S = 30.0
MOSAIK_MARGIN_S = 10.0
START_TIMEOUT_S = 60.0  # for a simulator process the run starts to listen (imports on a loaded host)
log = logging.getLogger(__name__)  # where each component runs; `encdyn run` shows it on stderr


@dataclass
class DistributedTrace(Trace):
    sites: list[Site] = field(default_factory=list)
    addresses: dict[str, str] = field(default_factory=dict)  # per site
    spawned: dict[str, bool] = field(default_factory=dict)
    channels: dict[str, str] = field(default_factory=dict)  # per site: how its channel is protected
    wire: dict[str, dict[str, int]] = field(default_factory=dict)  # per site: bytes in the steps
    stopped: Fault | None = None


class RemoteFault(FmuError):
    def __init__(self, fault: Fault, graph: Graph, site: Site) -> None:
        if fault.component is not None:
            model = graph.components[fault.component].md.modelName
            who = f"component '{fault.component}' ({model})"
        else:  # the simulator of a site of several components, not one of them
            model = ", ".join(graph.components[m].md.modelName for m in site.members)
            who = site.describe()
        super().__init__(fault.component or site.name, model, fault.function, fault.time, "Error", fault.log)
        text = f"{who} at {fault.address}: {fault.function} {fault.reason} at t={fault.time:g}"
        if fault.log:
            text += "\nFMU log:\n" + "\n".join(f"  {line}" for line in fault.log)
        self.args = (text,)
        self.fault = fault


def client_tls(graph: Graph, sites: list[Site]) -> ssl.SSLContext | None:
    """The run's TLS context for its serves over TCP (experiment.tls); without one, a serve over
    TCP must be on loopback (an `encdyn serve --insecure-loopback`)."""
    files = graph_tls(graph.data["experiment"], graph.base_dir)
    for site in sites:
        if site.at is not None:
            at = parse_address(site.at, f"$.components.{site.members[0]}.at")
            plain = is_plain(graph.data["components"][site.members[0]])  # mosaik's channel has no TLS
            if at.tcp and not at.here and (files is None or plain):
                raise UserError(f"{graph.name}: $.components.{site.members[0]}.at: {at} is reached over TCP "
                                "without TLS (expected experiment.tls, the folder of `encdyn cert issue`, "
                                "and an encdyn serve there; plain TCP only on loopback)")
    if files is not None:
        return files.context(server=False, where=f"{graph.name}: $.experiment.tls")
    return None


def call_timeout(graph: Graph) -> float:
    return float(graph.data["experiment"].get("call_timeout", DEFAULT_CALL_TIMEOUT_S))


def simulate(graph: Graph, cache: object = None, final_vars: list[VarRef] | None = None,
             progress: Callable[[int], None] | None = None,
             watch: list[VarRef] | None = None) -> DistributedTrace:
    """master.simulate's contract on mosaik (`cache` is unused: the FMUs live in the simulators)."""
    del cache
    trace = DistributedTrace(columns=[str(r) for r in graph.record])
    trace.sites = sites = sites_of(graph.data, graph.order, graph.connections, graph.algorithm, graph.name)
    tls = client_tls(graph, sites)
    spawned = Spawned()
    try:
        spawned.start([s.name for s in sites if s.at is None])
        not_ready = spawned.not_ready(START_TIMEOUT_S)
        faults: list[Fault] = []
        links = {}
        for site in sites:
            at = site.at
            where = (parse_address(at, f"$.components.{site.members[0]}.at") if at is not None
                     else spawned.address(site.name))
            spec = graph.data["components"][site.members[0]]
            link = Link(site, where, call_timeout(graph), graph.start, graph.step, faults,
                        tls=tls if where.tcp and not is_plain(spec) else None,
                        plain={} if is_plain(spec) else None)
            links[site.name] = link
            trace.addresses[site.name], trace.spawned[site.name] = link.address, at is None
            trace.channels[site.name] = link.channel
            if site.name in not_ready:
                raise link.fail("start", not_ready[site.name])
            log.info("%s at %s (%s), %s", site.describe(), link.address,
                     "started by this run" if at is None else "placed there", link.channel)
            if where.tcp and tls is None:
                log.warning("warning: the channel to %s at %s is unauthenticated and unencrypted (no "
                            "experiment.tls)", site.describe(), link.address)
        # uvloop: the master's event loop is most of a macro step's cost (benchmarks/bench_distributed.py)
        uvloop.run(_Run(graph, links, trace, final_vars or [], watch or [], progress).main())
    except LinkFault as exc:
        trace.stopped = exc.fault
    except FmuError as exc:  # found by this master (a key mismatch), not by a simulator
        trace.error = exc
    finally:
        spawned.stop()
    if trace.stopped is not None:
        stopped_in = next(s for s in sites if s.name == trace.stopped.site)
        trace.error = RemoteFault(trace.stopped, graph, stopped_in)
    return trace


class _Run:
    def __init__(self, graph: Graph, links: dict[str, Link], trace: DistributedTrace,
                 final_vars: list[VarRef], watch: list[VarRef],
                 progress: Callable[[int], None] | None) -> None:
        self.g, self.links, self.trace, self.progress = graph, links, trace, progress
        self.site = {m: s.name for s in trace.sites for m in s.members}
        # between sites: mosaik connections; inside one: the site's own
        # (an initial connection moves once, in the initialization the master drives)
        steps = [c for c in graph.connections if not c.initial]
        self.inside = [c for c in steps if self.site[c.src.comp] == self.site[c.dst.comp]]
        self.between = [c for c in steps if c not in self.inside]
        self.final_keys = [str(r) for r in final_vars]
        self.watching = [str(r) for r in watch]
        # the flags limb of each ciphertext on a wire: does it carry its shadow (plaintext)?
        self.flags = [VarRef(c.src.comp, f"{c.src.var}[{FLAGS_LIMB + 1}]")
                      for c in graph.connections if c.limbs]
        self.flags += [c.src for c in graph.connections if c.binary]  # the flags limb read from its text
        collected = [*graph.record, *final_vars, *watch, *self.flags]
        self.collected = list(dict.fromkeys(collected))  # each once, in order
        self.keys = [(str(r), r.comp, r.var) for r in self.collected]
        self.flag_keys = [str(f) for f in self.flags]
        self.tick = max(1, graph.n_steps() // 100)
        self.pending: dict[int, dict[str, dict[str, Any]]] = {}  # point: outputs of the sites that answered
        self.before_run: set[asyncio.Task[Any]] | None = None  # the tasks there were before mosaik's run
        self.last_ns = 0

    def reads(self, name: str) -> list[str]:
        """What a component's simulator reads after each step: its connected outputs and its
        collected variables."""
        names = [c.src.var for c in self.g.connections if c.src.comp == name]
        names += [r.var for r in self.collected if r.comp == name]
        names += key_ids_of(self.g.components[name].md)
        return list(dict.fromkeys(names))

    def spec(self, name: str) -> dict[str, Any]:
        """What a site's simulator needs of one of its components."""
        comp, spec = self.g.components[name], self.g.data["components"][name]
        # a model of the serve's directory (by name: a serve opens nothing else), or, in a
        # simulator this run started, this FMU file
        source: dict[str, str]
        if "model" in spec:
            source = {"model": spec["model"]}
        elif "at" in spec:  # the serve's copy of this FMU, which must be this one
            source = {"model": comp.fmu.stem, "guid": comp.md.guid}
        else:
            source = {"fmu": str(comp.fmu)}
        ends = [(c.dst, c.limbs) for c in self.g.connections] + [(c.src, c.limbs) for c in self.g.connections]
        return {"component": name, **source, "parameters": comp.parameters,
                "inputs": [c.dst.var for c in self.g.connections if c.dst.comp == name and not c.initial],
                "initial_inputs": [c.dst.var for c in self.g.connections if c.dst.comp == name and c.initial],
                "outputs": self.reads(name),
                "sends": self.sends(name),
                "limbs": {end.var: n for end, n in ends if end.comp == name and n}}  # its ciphertexts

    def sends(self, name: str) -> list[str]:
        """What a component's simulator answers each step with: its outputs connected to other
        sites, and its collected variables (those connected inside its site stay there)."""
        names = [c.src.var for c in self.between if c.src.comp == name]
        names += [r.var for r in self.collected if r.comp == name]
        return list(dict.fromkeys(names))

    def answered(self, k: int, outputs: dict[str, dict[str, Any]]) -> None:
        """A site answered its step from point k with its components' outputs; the row of point
        k + 1 once every component has. (A point completes after the ones before it: each site
        answers its steps in order.)"""
        times = self.trace.component_ns
        for comp, out in outputs.items():  # its doStep time, measured next to the FMU (not a plain one's)
            if STEP_NS in out:
                times.setdefault(comp, []).append(out.pop(STEP_NS))
        got = self.pending.setdefault(k, {})
        got.update(outputs)
        if len(got) == len(self.g.components):
            del self.pending[k]
            self.row(k + 1, {key: got[comp][var] for key, comp, var in self.keys})

    def row(self, k: int, values: dict[str, Any]) -> None:
        """Communication point k (0: after initialization) with the collected values."""
        tr = self.trace
        now = time.perf_counter_ns()
        if k > 0:
            tr.macro_ns.append(now - self.last_ns)
        self.last_ns = now
        tr.times.append(self.g.start + k * self.g.step)
        tr.rows.append(tuple(values[c] for c in tr.columns))
        for key in self.final_keys:
            tr.final[key] = values[key]
        if not tr.diagnostic_ciphertexts:
            tr.diagnostic_ciphertexts = any(_flags_of(values[key]) & DIAGNOSTIC for key in self.flag_keys)
        hit = [key for key in self.watching if values[key] > 0]
        for key in hit:
            tr.first_positive[key] = k
        self.watching = [key for key in self.watching if key not in hit]
        if self.progress is not None and k > 0 and k % self.tick == 0:
            self.progress(k)

    async def main(self) -> None:
        g = self.g
        # mosaik's own bound on init and stop a little later than each link's: a simulator that
        # hangs there is then the link's named fault, not mosaik's exit
        bound = call_timeout(g) + MOSAIK_MARGIN_S
        world = AsyncWorld(mosaik_config={"start_timeout": bound, "stop_timeout": bound},
                           time_resolution=g.step, configure_logging=False, skip_greetings=True)
        try:
            await self._run(world)
        except LinkFault as exc:
            f = exc.fault
            if not f.ended or f.component is None:
                raise
            model = g.components[f.component].md.modelName  # ended as the local master ends it
            tr = self.trace
            tr.ended = RunEnd(f.component, model, f.reached, tr.times[-1])
            if f.sample is not None and f.reached is not None and f.reached > tr.times[-1]:
                tr.times.append(f.reached)
                tr.rows.append(final_row(tr.columns, f.component, f.sample))
                tr.ended = replace(tr.ended, final_sample=True)
        finally:
            # the other simulators' step loops (the tasks mosaik's run started) still wait on a
            # failed one: end them, then the connections
            if self.before_run is not None:
                for task in asyncio.all_tasks() - self.before_run - {asyncio.current_task()}:
                    task.cancel()
            await world.shutdown()
            for link in self.links.values():  # those whose initialization failed too
                if link.proxy is not None:
                    await link.proxy.stop()

    async def _run(self, world: AsyncWorld) -> None:
        g = self.g
        entities, outputs = {}, {}
        for site in self.trace.sites:
            inside = [[c.src.comp, c.src.var, c.dst.comp, c.dst.var] for c in self.inside
                      if self.site[c.dst.comp] == site.name]
            link = self.links[site.name]
            if link.plain is not None:  # an ordinary mosaik simulator: its own init and model
                name = site.members[0]
                factory = await world.start(LinkStarter(link), site.name)
                model = g.data["components"][name]["mosaik"]["model"]
                if model not in factory.models:
                    raise link.fail("create", f"has no model '{model}' (it has: {', '.join(factory.models)})")
                entities[name] = (await factory.models[model].create(1, **g.components[name].parameters))[0]
                link.plain.update(eid=entities[name].eid, reads=self.reads(name))
                continue
            factory = await world.start(LinkStarter(link), site.name,
                                        components=[self.spec(name) for name in site.members], links=inside,
                                        algorithm=g.algorithm, start=g.start, stop=g.stop, step=g.step,
                                        **{OUTPUTS_WITH_STEP: True})
            for name in site.members:
                entities[name] = (await factory.models[name].create(1))[0]
        plain = {name: initial_outputs(g.data["components"][name]) for name in g.components
                 if is_plain(g.data["components"][name])}
        for name in g.components:  # a plain one's: before its first step, as the graph declares them
            outputs[name] = plain[name] if name in plain else await self.links[self.site[name]].call(
                "outputs_now", name)
        keys: dict[str, dict[str, int]] = {}
        for name in dependency_order(list(g.components), g.connections):
            if name in plain:
                continue
            feed = {c.dst.var: outputs[c.src.comp][c.src.var] for c in g.connections if c.dst.comp == name}
            outputs[name] = await self.links[self.site[name]].call("exit_init", name, feed)
            # one key in a system, checked as the local master checks it
            md = g.components[name].md
            shown = {var: outputs[name][var] for var in key_ids_of(md)}
            check_keys(name, shown, keys, md.modelName, g.start)
        self.row(0, {str(r): outputs[r.comp][r.var] for r in self.collected})
        jacobi = g.algorithm == "jacobi"
        shifts: dict[tuple[str, str], int] = {}  # between two sites: 0 if one connection is direct, else 1
        for c in self.between:
            shifted = jacobi or g.order.index(c.src.comp) >= g.order.index(c.dst.comp)
            world.connect_one(entities[c.src.comp], entities[c.dst.comp], c.src.var, c.dst.var,
                              time_shifted=shifted,
                              **({"initial_data": outputs[c.src.comp][c.src.var]} if shifted else {}))
            pair = (self.site[c.src.comp], self.site[c.dst.comp])
            shifts[pair] = min(shifts.get(pair, 1), int(shifted))
        # The pace ring: a time-shifted connection from each site to the next (the last to the
        # first). With lazy stepping no site then runs ahead of another, connected or not, so a
        # fault or an early end stops every site where the local master stops. A link of the
        # ring is left out where the graph's connections already bind the two sites as tightly
        # (pace_needed; each pace connection is mosaik's work in every step).
        sites = [s for s in self.trace.sites if self.links[s.name].plain is None]  # plain ones have no pace
        for src, dst in zip(sites, sites[1:] + sites[:1], strict=True):
            if src is not dst and pace_needed(shifts, src.name, dst.name):
                world.connect_one(entities[src.members[0]], entities[dst.members[0]], PACE, PACE_IN,
                                  time_shifted=True, initial_data=0)
        spinner = Spinner() if g.data["experiment"].get("spin", True) else None
        for link in self.links.values():
            link.answered = self.answered
            link.spinner = spinner
        setup = {n: (link.sent, link.received) for n, link in self.links.items()}
        log.info("%d simulators connected and initialized; stepping", len(self.links))
        self.last_ns = time.perf_counter_ns()
        tr = self.trace
        try:
            # lazy stepping (mosaik's default): no site runs ahead of those it feeds, so a fault or
            # an early end stops every site at the same step, as in the local master, and the rows
            # not yet complete stay few
            spinning = asyncio.create_task(spinner.run()) if spinner is not None else None
            try:
                self.before_run = asyncio.all_tasks()
                await world.run(until=g.n_steps(), print_progress=False)
            finally:
                if spinning is not None:
                    spinning.cancel()
        finally:
            for name, link in self.links.items():
                sent, received = setup[name]
                tr.wire[name] = {"sent": link.sent - sent, "received": link.received - received}
        for link in self.links.values():
            if link.plain is None:
                await link.call("finish", g.stop)


def pace_needed(shifts: dict[tuple[str, str], int], src: str, dst: str) -> bool:
    """Whether the pace link src -> dst (time-shifted) bounds the two sites more than the
    graph's connections between sites (`shifts`) do. It keeps dst at most a step ahead of src and,
    by lazy stepping, src at most a step ahead of dst. A connection src -> dst already does both; so
    do two paths, src to dst and dst to src, each through at most one time-shifted connection
    (along a path, a direct connection lets its consumer get no step ahead, a time-shifted one
    one step)."""
    if (src, dst) in shifts:
        return False
    return fewest_shifts(shifts, src, dst) > 1 or fewest_shifts(shifts, dst, src) > 1


def fewest_shifts(shifts: dict[tuple[str, str], int], src: str, dst: str) -> float:
    """The fewest time-shifted connections on a path of sites from src to dst (inf: none)."""
    best = {src: 0}
    frontier = [src]
    while frontier:  # Bellman-Ford on a handful of sites: weights 0 and 1, no negative cycles
        reached = []
        for (a, b), w in shifts.items():
            if a in frontier and best[a] + w < best.get(b, float("inf")):
                best[b] = best[a] + w
                reached.append(b)
        frontier = reached
    return best.get(dst, float("inf"))


def engine_summary(trace: DistributedTrace) -> dict[str, Any]:
    """What summary.json adds for a mosaik run: where each component ran (its site's simulator),
    and for each simulator its address and the bytes its connection carried per macro step
    (mosaik's frames on its stream, setup excluded)."""
    steps = len(trace.macro_ns)
    comps: dict[str, Any] = {}
    sims: dict[str, Any] = {}
    for site in trace.sites:
        address, spawned = trace.addresses.get(site.name), trace.spawned.get(site.name)
        if address is None:  # the run stopped before this simulator was reached
            continue
        for name in site.members:
            comps[name] = {"address": address, "started_by_run": spawned, "site": site.name}
        w = trace.wire.get(site.name)
        sims[site.name] = {"components": list(site.members), "address": address, "started_by_run": spawned,
                           "channel": trace.channels.get(site.name),
                           "bytes_sent_per_step": w["sent"] / steps if w and steps else None,
                           "bytes_received_per_step": w["received"] / steps if w and steps else None}
    total = sum(w["sent"] + w["received"] for w in trace.wire.values())
    return {"engine": "mosaik", "components": comps, "simulators": sims,
            "bytes_per_step": total / steps if steps and trace.wire else None,
            "stopped": None if trace.stopped is None else trace.stopped.describe()}


def _flags_of(value: Any) -> int:
    """A ciphertext's flags limb: collected as an Integer limb, or read from a Binary's base64
    text (its fourth little-endian int32; an empty or short value has none)."""
    if not isinstance(value, str):
        return int(value)
    raw = binascii.a2b_base64(value[:24])  # 24 characters: the first 18 bytes, the header's 16
    return int.from_bytes(raw[4 * FLAGS_LIMB:4 * FLAGS_LIMB + 4], "little") if len(raw) >= 16 else 0
