"""The fixed-step co-simulation master, on FMPy.

Initialization: instantiate, set parameters, set up the experiment, enter initialization mode;
then, in dependency order, set each component's inputs from its producers' current outputs,
exit its initialization mode and read its outputs, so initial outputs propagate.

A macro step from t to t+h:
  Jacobi        set every component's inputs from the outputs at t, step all, read all: each
                connection delays its value by exactly one communication step.
  Gauss-Seidel  in order, set one component's inputs from the freshest outputs (already at
                t+h for components earlier in the order), step it, read it.
The values of the FMU calls travel in preallocated ctypes arrays and the raw FMI functions are
called directly (orchestrator/fmi2raw.py), so the master adds little to each doStep
(benchmarks/bench_master.py). FMI 2.0 and FMI 3.0 components mix in one graph (fixed-step
Co-Simulation, never event mode): an FMI 3.0 Binary output is copied once per read into a
buffer of its maxSize preallocated here, and every input it feeds is set from that buffer
(a size and a pointer per connection); Trace.binary_bytes counts what they moved.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from ctypes import (
    POINTER,
    Array,
    addressof,
    c_char_p,
    c_int32,
    c_size_t,
    c_uint,
    c_uint8,
    cast,
    memmove,
    sizeof,
)
from dataclasses import dataclass, field, replace
from typing import Any

from encdyn import fmi2raw
from encdyn.fmucache import STATUS_NAMES, FmuCache, Instance, raise_interrupt
from encdyn.graph import Component, Graph, VarRef, dependency_order, expand_connection
from encdyn.limbs import DIAGNOSTIC, FLAGS_LIMB
from encdyn.modeldesc import binary_variables, exchange_kind, variables_of
from encdyn.termination import RunEnd, final_row

_OK_UP_TO = 1  # fmi2Warning: the step went through
_DISCARD = 2


class FmuError(Exception):
    """An FMU returned Discard, Error or Fatal (or could not be loaded): the run stops."""

    def __init__(self, component: str, model: str, function: str, t: float, status: int | str,
                 log: list[str]) -> None:
        self.component, self.function, self.time, self.log = component, function, t, log
        self.status = STATUS_NAMES[status] if isinstance(status, int) and 0 <= status < 6 else str(status)
        text = f"component '{component}' ({model}): {function} returned {self.status} at t={t:g}"
        if log:
            text += "\nFMU log:\n" + "\n".join(f"  {line}" for line in log)
        super().__init__(text)


class SimulationEnded(FmuError):
    """A component ended the simulation (doStep Discard + fmi2Terminated). An engine that honours
    it ends the run cleanly (simulate, here); to one that does not, it is the Discard it was."""

    def __init__(self, end: RunEnd, log: list[str]) -> None:
        super().__init__(end.component, end.model, "fmi2DoStep", end.last_point, _DISCARD, log)
        self.end = end


KEY_ID = "keyId"  # output of the split FMUs: the first 32 bits of their key's id (docs/fmu_contract.md)
SECRET_ID = "secretId"  # output of the key holders: the first 32 bits of their secret part's id
# what each id tells apart, for the message
_IDS = {KEY_ID: "the key holders' key file or seed, the evaluator's public file of it",
        SECRET_ID: "their public parts may agree, their secret values do not: one key file for all key "
                   "holders"}


class KeyMismatch(FmuError):
    """Two components of one system hold different keys: their ciphertexts cannot be combined."""

    def __init__(self, first: str, second: str, ids: tuple[int, int], model: str, t: float,
                 var: str = KEY_ID) -> None:
        super().__init__(second, model, "fmi2ExitInitializationMode", t, "a key mismatch", [])
        Exception.__init__(self, f"components '{first}' and '{second}' hold different keys: {var} "
                           f"{ids[0] & 0xFFFFFFFF:08x} and {ids[1] & 0xFFFFFFFF:08x} (expected one key in a "
                           f"system: {_IDS[var]})")


def key_ids_of(md: Any) -> list[str]:
    """The key ids a split component shows (keyId; a key holder also secretId)."""
    return [n for n in (KEY_ID, SECRET_ID) if (v := variables_of(md).get(n)) is not None
            and v.causality == "output"]


def check_keys(name: str, shown: dict[str, int], seen: dict[str, dict[str, int]], model: str,
               t: float) -> None:
    """A component just initialized shows the ids of those before it that show them too."""
    for var, value in shown.items():
        ids = seen.setdefault(var, {})
        for other, other_value in ids.items():
            if other_value != value:
                raise KeyMismatch(other, name, (other_value, value), model, t, var)
        ids[name] = value


@dataclass
class Trace:
    """What a run produced: recorded values at every communication point reached, timings,
    final values of the requested variables, where each watched counter first became positive
    ({"comp.var": index into `times`}, in the order found), whether a ciphertext crossing a
    connection carried the diagnostic flag (its shadow: plaintext on the wire), the error that
    stopped the run, and the component that ended it early (FMI 2.0's fmi2Terminated), if one did."""

    columns: list[str]
    times: list[float] = field(default_factory=list)
    rows: list[tuple[float, ...]] = field(default_factory=list)
    macro_ns: list[int] = field(default_factory=list)
    component_ns: dict[str, list[int]] = field(default_factory=dict)
    final: dict[str, Any] = field(default_factory=dict)
    first_positive: dict[str, int] = field(default_factory=dict)
    diagnostic_ciphertexts: bool = False
    error: FmuError | None = None
    ended: RunEnd | None = None
    # bytes of Binary values the connections moved in the macro steps (the local master counts
    # them; over mosaik the wire's own count is in summary.json's "distributed")
    binary_bytes: int | None = None


class _Group:
    """Value references of one type and the array their values travel in."""

    def __init__(self, kind: str, vrs: list[int], ctype: Any) -> None:
        self.kind, self.n = kind, len(vrs)
        self.vr = (c_uint * self.n)(*vrs)
        self.values: Array[Any] = (ctype * self.n)()


class _Binaries:
    """Binary variables of one component (FMI 3.0): their sizes and value pointers as the FMU's
    get/set take them. A read group also owns one buffer per variable, of its maxSize (in int32
    limbs, for the ciphertext header), that each read copies into: its connections' inputs are set
    from there. `limit` is the largest value each may send (its maxSize and its inputs')."""

    def __init__(self, names: list[str], vrs: list[int], max_sizes: list[int] | None = None) -> None:
        self.names, self.n = names, len(vrs)
        self.vr = (c_uint * self.n)(*vrs)
        self.sizes: Array[Any] = (c_size_t * self.n)()
        self.values: Array[Any] = (POINTER(c_uint8) * self.n)()
        self.limit = list(max_sizes or [])
        self.buffers = [(c_int32 * -(-m // 4))() for m in self.limit]

    def pointer(self, j: int) -> Any:
        return cast(self.buffers[j], POINTER(c_uint8))


class _Slot:
    """One component in the running master."""

    def __init__(self, comp: Component, inst: Instance) -> None:
        self.comp, self.inst, self.name = comp, inst, comp.name
        self.raw = raw = fmi2raw.of(inst.fmu)
        self.handle, self.do_step, self.get, self.set = raw.handle, raw.do_step, raw.get, raw.set
        self.reads: dict[str, _Group] = {}
        self.writes: dict[str, _Group] = {}
        self.binary_reads: _Binaries | None = None
        self.binary_writes: _Binaries | None = None
        self.links: list[tuple[Array[Any], int, Array[Any], int]] = []  # dst, i, src, j
        self.sizes: list[tuple[Array[Any], int, Array[Any], int]] = []  # Binary: dst sizes, i, src sizes, j
        self.moved = 0  # bytes of Binary values set on this component
        self.runs: list[tuple[int, int, int]] = []  # dst address, src address, bytes: ciphertext limbs
        self.step_ns: list[int] = []
        self.watch: _Group | None = None  # Integer counters still at zero, read every point
        self.watch_keys: list[str] = []

    def fail(self, function: str, t: float, status: int | str) -> FmuError:
        return FmuError(self.name, self.comp.md.modelName, function, t, status, list(self.inst.log))

    def check(self, status: int, function: str, t: float) -> None:
        if status > _OK_UP_TO:
            raise self.fail(function, t, status)

    def push(self, t: float) -> None:
        for dst, i, src, j in self.links:
            dst[i] = src[j]
        for dst_addr, src_addr, size in self.runs:
            memmove(dst_addr, src_addr, size)
        for dst, i, src, j in self.sizes:
            dst[i] = n = src[j]
            self.moved += n
        self.set_groups(self.writes, self.binary_writes, t)

    def set_groups(self, writes: dict[str, _Group], b: _Binaries | None, t: float) -> None:
        for g in writes.values():
            status = self.set[g.kind](self.handle, g.vr, g.n, g.values)
            if status > _OK_UP_TO:  # inline: this runs every step
                raise self.fail(self.raw.name(f"Set{g.kind}"), t, status)
        if b is not None:
            status = self.set["Binary"](self.handle, b.vr, b.n, b.sizes, b.values)
            if status > _OK_UP_TO:
                raise self.fail(self.raw.name("SetBinary"), t, status)

    def pull(self, t: float) -> None:
        for g in self.reads.values():
            status = self.get[g.kind](self.handle, g.vr, g.n, g.values)
            if status > _OK_UP_TO:
                raise self.fail(self.raw.name(f"Get{g.kind}"), t, status)
        b = self.binary_reads
        if b is not None:
            status = self.get["Binary"](self.handle, b.vr, b.n, b.sizes, b.values)
            if status > _OK_UP_TO:
                raise self.fail(self.raw.name("GetBinary"), t, status)
            for j in range(b.n):
                size, buf = b.sizes[j], b.buffers[j]
                if size > b.limit[j]:  # the sender's error: nothing is copied past a buffer
                    raise self.fail(self.raw.name("GetBinary"), t, f"a value of {size} bytes for "
                                    f"'{b.names[j]}', more than the {b.limit[j]} bytes of its maxSize "
                                    "and its connected inputs' (the sender's error)")
                memmove(buf, b.values[j], size)  # the inputs take `size` bytes (zeros after them)

    def step(self, t: float, h: float) -> None:
        t0 = time.perf_counter_ns()
        status = self.do_step(self.handle, t, h, 1)
        self.step_ns.append(time.perf_counter_ns() - t0)
        if status > _OK_UP_TO:
            if status == _DISCARD:
                ends, reached = self.raw.termination()
                if ends:
                    raise SimulationEnded(RunEnd(self.name, self.comp.md.modelName, reached, t),
                                          list(self.inst.log))
            raise self.fail(self.raw.name("DoStep"), t, status)

    def look(self, k: int, t: float, first: dict[str, int]) -> bool:
        """Read the watched counters at communication point k (one fmi2GetInteger); note those
        that became positive and stop watching them. True while some are still at zero."""
        g = self.watch
        assert g is not None
        status = self.get["Integer"](self.handle, g.vr, g.n, g.values)
        if status > _OK_UP_TO:
            raise self.fail(self.raw.name("GetInteger"), t, status)
        hit = [i for i in range(g.n) if g.values[i] > 0]
        if not hit:
            return True
        for i in hit:
            first[self.watch_keys[i]] = k
        keep = [i for i in range(g.n) if i not in hit]
        vrs = [g.vr[i] for i in keep]
        self.watch_keys = [self.watch_keys[i] for i in keep]
        self.watch = _Group("Integer", vrs, self.raw.ctype["Integer"]) if vrs else None
        return self.watch is not None

    def set_parameters(self, t: float) -> None:
        variables = variables_of(self.comp.md)
        for name, value in self.comp.parameters.items():
            v = variables[name]
            vr = (c_uint * 1)(v.valueReference)
            if v.type == "String":
                kind, arr = "String", (c_char_p * 1)(str(value).encode("utf-8"))
                fn = self.raw.set_string
            else:
                kind = kind_of(v.type)
                arr = (self.raw.ctype[kind] * 1)(value)
                fn = self.set[kind]
            self.check(fn(self.handle, vr, 1, arr), f"{self.raw.name(f'Set{kind}')}({name}={value!r})", t)

    def read_now(self, names: list[str], t: float) -> dict[str, Any]:
        variables = variables_of(self.comp.md)
        out = {}
        for name in names:
            v = variables[name]
            kind = kind_of(v.type)
            arr = (self.raw.ctype[kind] * 1)()
            status = self.get[kind](self.handle, (c_uint * 1)(v.valueReference), 1, arr)
            self.check(status, self.raw.name(f"Get{kind}"), t)
            out[name] = bool(arr[0]) if kind == "Boolean" else arr[0]
        return out


def kind_of(fmi_type: str) -> str:
    """The get/set family of a variable type (an Enumeration travels as an Integer, FMI 3.0's
    Float64 and Int32 as Real and Integer)."""
    return exchange_kind(fmi_type)


def _groups(s: _Slot, names: list[str]) -> dict[str, _Group]:
    """The scalar groups of these variables (Binary ones are _Binaries)."""
    variables = variables_of(s.comp.md)
    by_kind: dict[str, list[str]] = {}
    for n in names:
        by_kind.setdefault(kind_of(variables[n].type), []).append(n)
    return {k: _Group(k, [variables[n].valueReference for n in ns], s.raw.ctype[k])
            for k, ns in by_kind.items() if k != "Binary"}


def _index(comp: Component, groups: dict[str, _Group], names: list[str]) -> dict[str, tuple[_Group, int]]:
    variables = variables_of(comp.md)
    pos: dict[str, tuple[_Group, int]] = {}
    counters: dict[str, int] = {}
    for n in names:
        k = kind_of(variables[n].type)
        if k == "Binary":
            continue
        pos[n] = (groups[k], counters.get(k, 0))
        counters[k] = counters.get(k, 0) + 1
    return pos


_Columns = list[tuple[Array[Any], int, str]]
_Flags = list[tuple[Array[Any], int]]


def _wire(graph: Graph, slots: dict[str, _Slot]) -> tuple[_Columns, _Flags]:
    """Build the read/write groups and links; return where each recorded column is read, and
    where the flags limb of each ciphertext leaving a component is."""
    reads: dict[str, dict[str, None]] = {n: {} for n in slots}  # ordered sets: limbs stay adjacent
    writes: dict[str, dict[str, None]] = {n: {} for n in slots}
    links = [x for c in graph.connections if not c.initial for x in expand_connection(graph.components, c)]
    for c in links:
        reads[c.src.comp][c.src.var] = None
        writes[c.dst.comp][c.dst.var] = None
    for r in graph.record:
        reads[r.comp][r.var] = None
    read_pos, write_pos, flags = {}, {}, []
    for n, s in slots.items():
        s.reads = _groups(s, list(reads[n]))
        s.writes = _groups(s, list(writes[n]))
        read_pos[n] = _index(s.comp, s.reads, list(reads[n]))
        write_pos[n] = _index(s.comp, s.writes, list(writes[n]))
    binaries = [c for c in graph.connections if c.binary and not c.initial]
    if binaries:
        flags += _wire_binaries(graph, slots, binaries)
    for c in graph.connections:
        if c.binary or c.initial:
            continue
        scalars = [(write_pos[x.dst.comp][x.dst.var], read_pos[x.src.comp][x.src.var])
                   for x in expand_connection(graph.components, c)]
        (dst_g, i), (src_g, j) = scalars[0]
        if not c.limbs:
            slots[c.dst.comp].links.append((dst_g.values, i, src_g.values, j))
            continue
        # A ciphertext's limbs are adjacent in both arrays: one memmove moves them all, and the
        # next ciphertext between the same two components continues both runs (one memmove).
        assert [(d[1] - i, s[1] - j) for d, s in scalars] == [(k, k) for k in range(c.limbs)]
        width = sizeof(dst_g.values) // dst_g.n
        _add_run(slots[c.dst.comp].runs, addressof(dst_g.values) + i * width,
                 addressof(src_g.values) + j * width, c.limbs * width)
        flags.append((src_g.values, j + FLAGS_LIMB))
    cols = []
    for r in graph.record:
        g, j = read_pos[r.comp][r.var]
        cols.append((g.values, j, g.kind))
    return cols, flags


def _wire_binaries(graph: Graph, slots: dict[str, _Slot], conns: list[Any]) -> _Flags:
    """The Binary groups: each output read into its buffer, each input set from its source's
    buffer. Returns where the flags limb of each ciphertext in EncDyn's wire layout is."""
    from encdyn.graph.wiring import WIRE_LAYOUT

    facts = {n: binary_variables(c.fmu, c.md) for n, c in graph.components.items()}
    outs: dict[str, dict[str, int]] = {}  # component -> output -> the least maxSize it may send
    for c in conns:
        limit = outs.setdefault(c.src.comp, {}).setdefault(c.src.var, _max(facts, c.src))
        outs[c.src.comp][c.src.var] = min(limit, _max(facts, c.dst))
    for name, limits in outs.items():
        vs = variables_of(slots[name].comp.md)
        slots[name].binary_reads = _Binaries(list(limits), [vs[v].valueReference for v in limits],
                                             list(limits.values()))
    flags: _Flags = []
    for name in {c.dst.comp for c in conns}:
        mine = [c for c in conns if c.dst.comp == name]
        vs = variables_of(slots[name].comp.md)
        b = slots[name].binary_writes = _Binaries([c.dst.var for c in mine],
                                                  [vs[c.dst.var].valueReference for c in mine])
        for i, c in enumerate(mine):
            src = slots[c.src.comp].binary_reads
            assert src is not None
            j = src.names.index(c.src.var)
            b.values[i] = src.pointer(j)
            slots[name].sizes.append((b.sizes, i, src.sizes, j))
            if facts[c.src.comp][c.src.var].mime_type.startswith(WIRE_LAYOUT):
                flags.append((src.buffers[j], FLAGS_LIMB))
    return flags


_UNBOUNDED = 1 << 26  # a Binary without maxSize: 64 MiB, the bound docs/graph.md states


def _max(facts: dict[str, Any], ref: VarRef) -> int:
    size = facts[ref.comp][ref.var].max_size
    return _UNBOUNDED if size is None else min(size, _UNBOUNDED)


def _move_once(graph: Graph, src: _Slot, dst: _Slot, c: Any, t: float) -> None:
    """An initial connection: the producer's calculated parameter (it has initialized) into the
    consumer's parameter (still in initialization mode), value by value, once."""
    if c.binary:
        vr_src = (c_uint * 1)(src.comp.variable(c.src.var).valueReference)
        vr_dst = (c_uint * 1)(dst.comp.variable(c.dst.var).valueReference)
        sizes, values = (c_size_t * 1)(), (POINTER(c_uint8) * 1)()
        src.check(src.get["Binary"](src.handle, vr_src, 1, sizes, values), src.raw.name("GetBinary"), t)
        dst.check(dst.set["Binary"](dst.handle, vr_dst, 1, sizes, values), dst.raw.name("SetBinary"), t)
        return
    links = expand_connection(graph.components, c)
    kind = kind_of(src.comp.variable(links[0].src.var).type)
    values = (src.raw.ctype[kind] * len(links))()
    got = src.get[kind](src.handle, (c_uint * len(links))(*[x.src_vr for x in links]), len(links), values)
    src.check(got, src.raw.name(f"Get{kind}"), t)
    put = dst.set[kind](dst.handle, (c_uint * len(links))(*[x.dst_vr for x in links]), len(links), values)
    dst.check(put, dst.raw.name(f"Set{kind}"), t)


def _add_run(runs: list[tuple[int, int, int]], dst: int, src: int, size: int) -> None:
    if runs and runs[-1][0] + runs[-1][2] == dst and runs[-1][1] + runs[-1][2] == src:
        runs[-1] = (runs[-1][0], runs[-1][1], runs[-1][2] + size)
    else:
        runs.append((dst, src, size))


def _diagnostic(flags: _Flags) -> bool:
    return any(arr[i] & DIAGNOSTIC for arr, i in flags)


def _check_one_key(s: _Slot, seen: dict[str, dict[str, int]], t: float) -> None:
    """A component just initialized holds the key of those before it (when it shows its ids)."""
    names = key_ids_of(s.comp.md)
    if names:
        check_keys(s.name, s.read_now(names, t), seen, s.comp.md.modelName, t)


def simulate(
    graph: Graph,
    cache: FmuCache,
    final_vars: list[VarRef] | None = None,
    progress: Callable[[int], None] | None = None,
    watch: list[VarRef] | None = None,
) -> Trace:
    """Run the graph. An FMU failure does not raise: the trace holds the values up to the last
    communication point reached and `error` says which component failed, when and why. A
    component that ends the simulation (Discard + fmi2Terminated) ends the run there: the trace
    stops at the last complete communication point, `ended` says who and when, and every
    instance is terminated as after a full run.
    `watch`: Integer variables (the overflow counters) read at every communication point, outside
    the timed macro step, to find where each first becomes positive (Trace.first_positive)."""
    trace = Trace(columns=[str(r) for r in graph.record])
    slots: dict[str, _Slot] = {}
    healthy = False
    t = graph.start
    try:
        for name, comp in graph.components.items():
            try:
                inst = cache.acquire(comp.fmu, name)
            except Exception as exc:
                raise FmuError(name, comp.md.modelName, "fmi2Instantiate", t, "failure", [str(exc)]) from exc
            slots[name] = _Slot(comp, inst)
        cols, flags = _wire(graph, slots)
        _watch(slots, watch or [])
        _initialize(graph, slots)
        raise_interrupt()
        for s in slots.values():
            s.moved = 0  # the bytes of the macro steps only
        trace.times.append(t)
        trace.rows.append(tuple(arr[j] for arr, j, _ in cols))
        trace.diagnostic_ciphertexts = _diagnostic(flags)
        trace.ended = _run_steps(graph, slots, cols, flags, trace, progress)
        t = trace.times[-1]
        for r in final_vars or []:
            trace.final[str(r)] = slots[r.comp].read_now([r.var], t)[r.var]
        for s in slots.values():
            s.check(s.raw.terminate(s.handle), "fmi2Terminate", t)
        healthy = True
    except FmuError as exc:
        raise_interrupt()  # a signal the FMU's logger took ends the command, not just the run
        trace.error = exc
        if exc.status == "Fatal":
            cache.poison(slots[exc.component].inst)
        if final_vars:
            trace.final.update(_salvage({n: s for n, s in slots.items() if not cache.is_poisoned(s.inst)},
                                        final_vars))
    finally:
        for s in slots.values():
            cache.release(s.inst, healthy)
        trace.component_ns = {n: s.step_ns for n, s in slots.items()}
        trace.binary_bytes = sum(s.moved for s in slots.values())
    return trace


def _watch(slots: dict[str, _Slot], watch: list[VarRef]) -> None:
    """One Integer group per component for its watched counters (Integer by the FMU contract)."""
    for name, s in slots.items():
        names = [r.var for r in watch if r.comp == name]
        if names:
            variables = variables_of(s.comp.md)
            s.watch = _Group("Integer", [variables[n].valueReference for n in names], s.raw.ctype["Integer"])
            s.watch_keys = [f"{name}.{n}" for n in names]


def _salvage(slots: dict[str, _Slot], final_vars: list[VarRef]) -> dict[str, Any]:
    """Final diagnostics of the components that are still answering after a failure."""
    out = {}
    for r in final_vars:
        try:
            out[str(r)] = slots[r.comp].read_now([r.var], float("nan"))[r.var]
        except (FmuError, KeyError):
            continue
    return out


def _initialize(graph: Graph, slots: dict[str, _Slot]) -> None:
    t = graph.start
    keys: dict[str, dict[str, int]] = {}
    for s in slots.values():
        s.set_parameters(t)
        s.check(s.raw.setup_experiment(s.handle, 0, 0.0, t, 1, graph.stop), "fmi2SetupExperiment", t)
        s.check(s.raw.enter_initialization_mode(s.handle), "fmi2EnterInitializationMode", t)
    for s in slots.values():
        s.pull(t)
    for name in dependency_order(list(graph.components), graph.connections):
        s = slots[name]
        for c in graph.connections:
            if c.initial and c.dst.comp == name:
                _move_once(graph, slots[c.src.comp], s, c, t)
        s.push(t)
        s.check(s.raw.exit_initialization_mode(s.handle), "fmi2ExitInitializationMode", t)
        s.pull(t)
        _check_one_key(s, keys, t)  # before a component combines ciphertexts of two keys


def _run_steps(graph: Graph, slots: dict[str, _Slot], cols: _Columns, flags: _Flags, trace: Trace,
               progress: Callable[[int], None] | None) -> RunEnd | None:
    """Every macro step up to the stop time, or up to a component's end of the simulation
    (returned)."""
    try:
        _steps(graph, slots, cols, flags, trace, progress)
    except SimulationEnded as ended:
        return _final_sample(graph, slots[ended.end.component], cols, trace, ended.end)
    return None


def _final_sample(graph: Graph, s: _Slot, cols: _Columns, trace: Trace, end: RunEnd) -> RunEnd:
    """The sample FMPy records when a component ends the run: its recorded variables at the
    time it reached, when that lies past the last complete point (and it still answers)."""
    if end.time is None or not end.time > trace.times[-1]:
        return end
    try:
        s.pull(end.time)
    except FmuError:
        return end
    values = {r.var: arr[j] for (arr, j, _), r in zip(cols, graph.record, strict=True) if r.comp == s.name}
    trace.times.append(end.time)
    trace.rows.append(final_row(trace.columns, s.name, values))
    return replace(end, final_sample=True)


def _steps(graph: Graph, slots: dict[str, _Slot], cols: _Columns, flags: _Flags, trace: Trace,
           progress: Callable[[int], None] | None) -> None:
    h, n = graph.step, graph.n_steps()
    jacobi = graph.algorithm == "jacobi"
    everyone = list(slots.values())
    ordered = [slots[name] for name in graph.order]
    tick = max(1, n // 100)
    clock = time.perf_counter_ns
    first = trace.first_positive
    watching = [s for s in everyone if s.watch is not None and s.look(0, graph.start, first)]
    for k in range(n):
        t = graph.start + k * h
        t0 = clock()
        if jacobi:
            for s in everyone:
                s.push(t)
            for s in everyone:
                s.step(t, h)
            for s in everyone:
                s.pull(t + h)
        else:
            for s in ordered:
                s.push(t)
                s.step(t, h)
                s.pull(t + h)
        trace.rows.append(tuple(arr[j] for arr, j, _ in cols))
        trace.macro_ns.append(clock() - t0)
        raise_interrupt()
        trace.times.append(graph.start + (k + 1) * h)
        if watching:
            watching = [s for s in watching if s.look(k + 1, trace.times[-1], first)]
        if flags and not trace.diagnostic_ciphertexts:  # outside the timed step, until seen once
            trace.diagnostic_ciphertexts = _diagnostic(flags)
        if progress is not None and (k + 1) % tick == 0:
            progress(k + 1)
