"""The mosaik master: the graph's components as mosaik simulators, one TCP connection each.

Placement: a component with "at": "HOST:PORT" runs in that `encdyn serve`; every other one in a
serve process this run starts on loopback and stops. The algorithms map to mosaik connections:
  Jacobi        every connection time-shifted: a component steps from t with its producers'
                outputs at t (their previous step's, the initial outputs at the first step).
  Gauss-Seidel  a connection from a component earlier in the order is direct (its consumer waits
                for the producer's step to t+h); one from later in the order (a back edge) is
                time-shifted.
Initialization runs before mosaik's scheduler starts, as the local master does it: every
component enters initialization mode, then in dependency order gets its producers' current
outputs and exits it. Those initial outputs are the first row and the time-shifted connections'
initial data. A collector in this process receives every recorded variable directly, so a row
exists only once every component has finished that macro step.

Returns the local master's Trace (orchestrator.master), so results, summary and metrics are
those of the local engine; DistributedTrace adds where each component ran, the bytes on the wire
and, after a fault, where and why the run stopped.
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mosaik_api_v3
from mosaik.async_scenario import AsyncWorld
from mosaik.starters import PythonStarter

from orchestrator.distributed.fmusim import PROGRESS
from orchestrator.distributed.links import Fault, Link, LinkFault, LinkStarter
from orchestrator.distributed.processes import Spawned
from orchestrator.distributed.serve import parse_address
from orchestrator.graph import Graph, VarRef, dependency_order
from orchestrator.limbs import DIAGNOSTIC, FLAGS_LIMB
from orchestrator.master import KEY_ID, FmuError, KeyMismatch, Trace
from orchestrator.modeldesc import variables_of
from orchestrator.termination import RunEnd

DEFAULT_CALL_TIMEOUT_S = 30.0
START_TIMEOUT_S = 60.0  # for a simulator process the run starts to listen (imports on a loaded host)
_COLLECTOR = "collector"
log = logging.getLogger(__name__)  # where each component runs; `encdyn run` shows it on stderr


@dataclass
class DistributedTrace(Trace):
    addresses: dict[str, str] = field(default_factory=dict)
    spawned: dict[str, bool] = field(default_factory=dict)
    wire: dict[str, dict[str, int]] = field(default_factory=dict)  # per component: bytes in the steps
    stopped: Fault | None = None


class RemoteFault(FmuError):
    def __init__(self, fault: Fault, model: str) -> None:
        super().__init__(fault.component, model, fault.function, fault.time, "Error", fault.log)
        text = (f"component '{fault.component}' ({model}) at {fault.address}: {fault.function} "
                f"{fault.reason} at t={fault.time:g}")
        if fault.log:
            text += "\nFMU log:\n" + "\n".join(f"  {line}" for line in fault.log)
        self.args = (text,)
        self.fault = fault


def call_timeout(graph: Graph) -> float:
    return float(graph.data["experiment"].get("call_timeout", DEFAULT_CALL_TIMEOUT_S))


def placement(graph: Graph) -> dict[str, str | None]:
    return {name: graph.data["components"][name].get("at") for name in graph.components}


def simulate(graph: Graph, cache: object = None, final_vars: list[VarRef] | None = None,
             progress: Callable[[int], None] | None = None,
             watch: list[VarRef] | None = None) -> DistributedTrace:
    """master.simulate's contract on mosaik (`cache` is unused: the FMUs live in the simulators)."""
    del cache
    trace = DistributedTrace(columns=[str(r) for r in graph.record])
    spawned = Spawned()
    try:
        where = placement(graph)
        spawned.start([n for n, at in where.items() if at is None])
        ready = spawned.addresses(START_TIMEOUT_S)
        faults: list[Fault] = []
        links = {}
        for name, at in where.items():
            got = parse_address(at, f"$.components.{name}.at") if at is not None else ready[name]
            host, port = got if isinstance(got, tuple) else ("127.0.0.1", 0)
            links[name] = Link(name, host, port, call_timeout(graph), graph.start, graph.step, faults)
            trace.addresses[name], trace.spawned[name] = links[name].address, at is None
            if isinstance(got, str):
                raise links[name].fail("start", got)
            log.info("component '%s' at %s (%s)", name, links[name].address,
                     f"started by this run, pid {spawned.pid(name)}" if at is None else "placed there")
        asyncio.run(_Run(graph, links, trace, final_vars or [], watch or [], progress).main())
    except LinkFault as exc:
        trace.stopped = exc.fault
    except FmuError as exc:  # found by this master (a key mismatch), not by a simulator
        trace.error = exc
    finally:
        spawned.stop()
    if trace.stopped is not None:
        trace.error = RemoteFault(trace.stopped, graph.components[trace.stopped.component].md.modelName)
    return trace


class _Collector(mosaik_api_v3.Simulator):
    """Receives every collected variable after each macro step; appends the row to the trace."""

    def __init__(self, run: _Run) -> None:
        super().__init__({"type": "time-based", "models": {"Collector": {"public": True, "params": [],
                                                                        "attrs": [], "any_inputs": True}}})
        self.run = run

    def create(self, num: int, model: str, **params: Any) -> list[dict[str, Any]]:
        return [{"eid": "rows", "type": model}]

    def step(self, time: int, inputs: dict[str, Any], max_advance: int) -> int:
        values = {key: next(iter(by_source.values())) for key, by_source in inputs.get("rows", {}).items()}
        self.run.row(time + 1, values)
        return time + 1

    def get_data(self, outputs: dict[str, list[str]]) -> dict[str, Any]:
        return {}


class _Run:
    def __init__(self, graph: Graph, links: dict[str, Link], trace: DistributedTrace,
                 final_vars: list[VarRef], watch: list[VarRef],
                 progress: Callable[[int], None] | None) -> None:
        self.g, self.links, self.trace, self.progress = graph, links, trace, progress
        self.scalars = graph.scalar_links()  # a ciphertext connection is one per limb
        self.final_keys = [str(r) for r in final_vars]
        self.watching = [str(r) for r in watch]
        # the flags limb of each ciphertext on a wire: does it carry its shadow (plaintext)?
        self.flags = [VarRef(c.src.comp, f"{c.src.var}[{FLAGS_LIMB + 1}]")
                      for c in graph.connections if c.limbs]
        collected = [*graph.record, *final_vars, *watch, *self.flags]
        self.collected = list(dict.fromkeys(collected))  # each once, in order
        self.tick = max(1, graph.n_steps() // 100)
        self.last_ns = 0

    def reads(self, name: str) -> list[str]:
        """What a component's simulator reads after each step: its connected outputs and its
        collected variables."""
        names = [c.src.var for c in self.scalars if c.src.comp == name]
        names += [r.var for r in self.collected if r.comp == name]
        if self.shows_key(name):
            names.append(KEY_ID)
        return list(dict.fromkeys(names))

    def shows_key(self, name: str) -> bool:
        v = variables_of(self.g.components[name].md).get(KEY_ID)
        return v is not None and v.causality == "output"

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
            tr.diagnostic_ciphertexts = any(values[str(f)] & DIAGNOSTIC for f in self.flags)
        hit = [key for key in self.watching if values[key] > 0]
        for key in hit:
            tr.first_positive[key] = k
        self.watching = [key for key in self.watching if key not in hit]
        if self.progress is not None and k > 0 and k % self.tick == 0:
            self.progress(k)

    async def main(self) -> None:
        g = self.g
        world = AsyncWorld(mosaik_config={"start_timeout": call_timeout(g), "stop_timeout": call_timeout(g)},
                           time_resolution=g.step, configure_logging=False, skip_greetings=True)
        try:
            await self._run(world)
        except LinkFault as exc:
            f = exc.fault
            if not f.ended:
                raise
            model = g.components[f.component].md.modelName  # ended as the local master ends it
            self.trace.ended = RunEnd(f.component, model, f.reached, self.trace.times[-1])
        finally:
            # the other simulators' step loops still wait on a failed one: end them, then the connections
            for task in asyncio.all_tasks():
                if task.get_name().startswith("Runner for "):
                    task.cancel()
            await world.shutdown()
            for link in self.links.values():  # those whose initialization failed too
                if link.proxy is not None:
                    await link.proxy.stop()

    async def _run(self, world: AsyncWorld) -> None:
        g = self.g
        entities, outputs = {}, {}
        for name, comp in g.components.items():
            inputs = [c.dst.var for c in self.scalars if c.dst.comp == name]
            spec = g.data["components"][name]  # a model of the serve's directory, or this FMU file
            source = {"model": spec["model"]} if "model" in spec else {"fmu": str(comp.fmu)}
            factory = await world.start(LinkStarter(self.links[name]), name, component=name, **source,
                                        parameters=comp.parameters, start=g.start, stop=g.stop, step=g.step,
                                        inputs=inputs, outputs=self.reads(name))
            entities[name] = (await factory.FMU.create(1))[0]
        for name in g.components:
            outputs[name] = await self.links[name].call("outputs_now")
        keys: dict[str, int] = {}
        for name in dependency_order(list(g.components), g.connections):
            feed = {c.dst.var: outputs[c.src.comp][c.src.var] for c in self.scalars if c.dst.comp == name}
            outputs[name] = await self.links[name].call("exit_init", feed)
            if self.shows_key(name):  # one key in a system, checked as the local master checks it
                key = outputs[name][KEY_ID]
                for other, other_key in keys.items():
                    if other_key != key:
                        model = g.components[name].md.modelName
                        raise KeyMismatch(other, name, (other_key, key), model, g.start)
                keys[name] = key
        self.row(0, {str(r): outputs[r.comp][r.var] for r in self.collected})
        jacobi = g.algorithm == "jacobi"
        for c in self.scalars:
            shifted = jacobi or g.order.index(c.src.comp) >= g.order.index(c.dst.comp)
            world.connect_one(entities[c.src.comp], entities[c.dst.comp], c.src.var, c.dst.var,
                              time_shifted=shifted,
                              **({"initial_data": outputs[c.src.comp][c.src.var]} if shifted else {}))
        collector = await world.start(PythonStarter(_Collector, args=(self,)), _COLLECTOR)
        rows = (await collector.Collector.create(1))[0]
        for name in g.components:
            mine = [r for r in self.collected if r.comp == name]
            for r in mine:
                world.connect_one(entities[name], rows, r.var, str(r))
            if not mine:  # still a row only after this component's step
                world.connect_one(entities[name], rows, PROGRESS, f"{name}.{PROGRESS}")
        setup = {n: (link.sent, link.received) for n, link in self.links.items()}
        log.info("%d components connected and initialized; stepping", len(self.links))
        self.last_ns = time.perf_counter_ns()
        tr = self.trace
        try:
            await world.run(until=g.n_steps(), print_progress=False)
        finally:
            for name, link in self.links.items():
                sent, received = setup[name]
                tr.wire[name] = {"sent": link.sent - sent, "received": link.received - received}
        for name, link in self.links.items():
            tr.component_ns[name] = await link.call("finish", g.stop)


def engine_summary(trace: DistributedTrace) -> dict[str, Any]:
    """What summary.json adds for a mosaik run: each component's address and the bytes its
    connection carried per macro step (mosaik's frames on the TCP stream, setup excluded)."""
    steps = len(trace.macro_ns)
    comps: dict[str, Any] = {}
    for name, address in trace.addresses.items():
        w = trace.wire.get(name)
        comps[name] = {"address": address, "started_by_run": trace.spawned[name],
                       "bytes_sent_per_step": w["sent"] / steps if w and steps else None,
                       "bytes_received_per_step": w["received"] / steps if w and steps else None}
    total = sum(w["sent"] + w["received"] for w in trace.wire.values())
    return {"engine": "mosaik", "components": comps,
            "bytes_per_step": total / steps if steps and trace.wire else None,
            "stopped": None if trace.stopped is None else trace.stopped.describe()}
