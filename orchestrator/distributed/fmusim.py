"""One site's FMU instances as a mosaik simulator (API v3, time-based, one tick = one macro
step): each component an entity, of a model named after it.

The master sends everything at `init`: the experiment and the algorithm, and for each component
(in stepping order) its name, its FMU (a path, or a model name looked up in the serve's own
directory), parameters, and the inputs it will set and the outputs it will read; a ciphertext
is one value (encdyn.distributed.wire), and so is an FMI 3.0 Binary (the base64 text of its bytes,
at most its maxSize). The connections between the site's own components
never leave it: a step runs them as the local master does (encdyn.master), whose FMU calls these are,
so a component computes here exactly what it computes in-process. Initialization is driven by
the master through extra methods, in the local master's order: `outputs_now` after entering
initialization mode, `exit_init` with the producers' initial outputs; `finish` terminates.

A failure travels to the master as a JSON object (component, function, reason, time, FMU log) in
the exception's message, so the master can name the component and its address.
"""

from __future__ import annotations

import binascii
import json
import re
from pathlib import Path
from typing import Any

import mosaik_api_v3

from encdyn.distributed.wire import LIMB_BYTES, limbs_of, text_of
from encdyn.errors import UserError, quoted
from encdyn.fmucache import FmuCache
from encdyn.graph import Component, ciphertexts_of, is_file_parameter
from encdyn.master import FmuError, SimulationEnded, _Binaries, _Group, _groups, _index, _Slot
from encdyn.modeldesc import binary_variables, describe_fmu, description_xml, exchange_kind, variables_of

# The pace ring (engine.py): every entity has an output PACE (its steps done) and an input
# PACE_IN (ignored), so that the run can chain the sites with time-shifted connections.
PACE, PACE_IN = "_pace", "_pace_in"
# An init parameter of the engine's master: answer a step with [next time, every output of it],
# so that the get_data mosaik sends next is answered in the master (one round trip a step, not two).
OUTPUTS_WITH_STEP = "outputs_with_step"
# In a step's answer, each component's own fmi2DoStep time (ns), beside its outputs: the run has
# every completed step's, also after a fault, when no `finish` comes.
STEP_NS = "_step_ns"
# mosaik's "extra methods" of a site's simulator: initialization, termination
EXTRA_METHODS = ["outputs_now", "exit_init", "finish"]
_MODEL_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
# What each file parameter of EncDyn's FMUs takes (docs/fmu_contract.md): a key file by the kind
# its own header says (`encdyn-key VERSION`, then `kind public` or `kind secret`); any other
# *File parameter takes data, which is never a key file.
FILE_ROLES = {"publicFile": "public", "keyFile": "secret"}
_KEY_HEADER = re.compile(rb"^encdyn-key [0-9]{1,6}\nkind ([a-z]{1,16})\n")


def key_kind(path: Path) -> str | None:
    """'public' or 'secret' for an EncDyn key file (by its first two lines), 'unknown' for one of
    another kind, else None."""
    with path.open("rb") as f:
        found = _KEY_HEADER.match(f.read(64))
    if found is None:
        return None
    kind = found.group(1).decode()
    return kind if kind in ("public", "secret") else "unknown"


class SimFailure(Exception):
    """What the master needs to report a failure: the FMI function, why, when, the FMU log; or,
    with `reached`, that the FMU ended the simulation (Discard + fmi2Terminated) at that time, and
    `sample`, its outputs read there (the master's last row, as FMPy records it)."""

    def __init__(self, component: str | None, function: str, reason: str, t: float,
                 log: list[str] | None = None, ended: bool = False, reached: float | None = None,
                 sample: dict[str, Any] | None = None) -> None:
        super().__init__(json.dumps({"component": component, "function": function, "reason": reason,
                                     "time": t, "log": log or [], "ended": ended, "reached": reached,
                                     "sample": sample}))


class FmuStore:
    """Where a serve finds FMUs: its repository, a directory of models that a peer names (never
    a path: nothing outside the directory is opened, unpacked or loaded, symlinks resolved); or,
    for the simulator a run starts on a socket pair of its own (`encdyn serve --fd`, whose one
    peer is that run), the FMU paths the run sends (directory None)."""

    def __init__(self, directory: Path | None, secrets: dict[str, str] | None = None) -> None:
        self.directory = directory.resolve() if directory is not None else None
        self.secrets = secrets or {}  # model: the one secret key file it may be given (--secret)

    def models(self) -> list[str]:
        assert self.directory is not None
        return sorted(p.stem for p in self.directory.glob("*.fmu"))

    def inside(self, relative: str) -> Path | None:
        """The file that `relative` names in the directory, its symlinks resolved, if it stays
        there; else None."""
        assert self.directory is not None
        if not relative or "\0" in relative or Path(relative).is_absolute():
            return None
        path = (self.directory / relative).resolve()
        return path if path.is_relative_to(self.directory) and path.is_file() else None

    def file(self, model: str, parameter: str, value: str) -> str:
        """A served model's *File parameter: a relative path naming a file in this serve's
        directory (as it runs only the models there, it opens only the files there: a peer cannot
        point an FMU at another file of this host), of the kind the parameter takes: a
        publicFile a public key file, a keyFile the secret key file this serve grants this model
        (--secret), any other parameter no key file."""
        assert self.directory is not None
        path = self.inside(value)
        if path is None:
            raise UserError(f"parameter '{parameter}' = {quoted(value)} is not a file in {self.directory} (a "
                            "served model's *File parameters name files in the serve's directory)")
        role, kind = FILE_ROLES.get(parameter, "data"), key_kind(path)
        granted = self.inside(self.secrets[model]) if model in self.secrets else None
        named = f"parameter '{parameter}' = {quoted(value)}"
        if role == "public" and kind != "public":
            raise UserError(f"{named}: not a public key file (expected one of `encdyn cipher keygen`'s .pub "
                            "files: a serve hands a publicFile only a public key)")
        if role == "secret" and (kind != "secret" or granted != path):
            raise UserError(f"{named}: this serve grants model {model} no such secret key file (expected the "
                            "one `encdyn serve --secret MODEL=FILE` names)")
        if role == "data" and kind is not None:
            raise UserError(f"{named}: a key file, where the parameter takes data (a serve hands keys only "
                            "to publicFile and, as granted, keyFile)")
        return str(path)

    def find(self, fmu: str | None, model: str | None) -> Path:
        if self.directory is None:
            if fmu is None:
                raise UserError(f"model {quoted(model)} was asked for, but this simulator runs the run's "
                                "FMU paths (expected an FMU path)")
            return Path(fmu)
        if model is None:
            raise UserError(f"this serve runs only the models in {self.directory}, not FMU paths "
                            f"(got {quoted(fmu)}; expected a model name)")
        path = self.inside(f"{model}.fmu") if isinstance(model, str) and _MODEL_NAME.match(model) else None
        if path is None:
            raise UserError(f"model {quoted(model)} is not in {self.directory} "
                            f"(it has: {', '.join(self.models()) or 'none'})")
        return path


def model_description_xml(path: Path) -> str:
    return description_xml(path, str(path)).decode("utf-8")


class _Wire:
    """Where one exchanged value lives in a component's value arrays: a scalar, or the adjacent
    limbs of a ciphertext, which travels as one text (encdyn.distributed.wire)."""

    def __init__(self, values: Any, i: int, limbs: int, what: str) -> None:
        self.values, self.i, self.limbs, self.what = values, i, limbs, what
        # a ciphertext's limbs as bytes in place (a slice of a memoryview copies without a ctypes call)
        start = i * LIMB_BYTES
        self.bytes = memoryview(values).cast("B")[start:start + limbs * LIMB_BYTES]

    def get(self) -> Any:
        return text_of(self.bytes) if self.limbs else self.values[self.i]

    def put(self, value: Any) -> None:
        if self.limbs:
            self.bytes[:] = limbs_of(value, self.limbs, self.what)
        else:
            self.values[self.i] = value

    def take(self, src: _Wire) -> None:
        """The value of another component's wire in this site (no text between them)."""
        if self.limbs:
            self.bytes[:] = src.bytes
        else:
            self.values[self.i] = src.values[src.i]


class _BinaryWire:
    """An FMI 3.0 Binary value in its component's Binary group: the first sizes[j] bytes of buffer
    j. Between sites one base64 text, refused past the buffer (the variable's maxSize)."""

    def __init__(self, group: _Binaries, j: int, what: str) -> None:
        self.group, self.j, self.what = group, j, what
        self.bytes = memoryview(group.buffers[j]).cast("B")
        self.limbs = 0

    def get(self) -> str:
        return binascii.b2a_base64(self.bytes[:self.group.sizes[self.j]], newline=False).decode("ascii")

    def put(self, value: Any) -> None:
        cap = len(self.bytes)
        raw = None
        # the text is bounded before it is decoded: 4 characters per 3 bytes of maxSize
        if isinstance(value, str) and len(value) <= 4 * (cap // 3 + 1):
            try:
                raw = binascii.a2b_base64(value, strict_mode=True)
            except (binascii.Error, ValueError):
                raw = None
        if raw is None or len(raw) > cap:
            raise ValueError(f"{self.what}: expected the base64 text of a Binary of at most {cap} bytes "
                             f"(its maxSize), got {str(value)[:40]!r}")
        self._set(raw)

    def take(self, src: Any) -> None:
        self._set(src.bytes[:src.group.sizes[src.j]])

    def _set(self, raw: bytes | memoryview) -> None:
        if len(raw) > len(self.bytes):
            raise ValueError(f"{self.what}: a Binary of {len(raw)} bytes, more than its maxSize of "
                             f"{len(self.bytes)} bytes")
        self.bytes[:len(raw)] = raw
        self.group.sizes[self.j] = len(raw)


class _Member:
    """One component of the site: its instance, the values it exchanges by name, and the
    connections into it from the site's other components."""

    def __init__(self, slot: _Slot, inputs: list[str], outputs: list[str], sends: list[str],
                 initial: list[str]) -> None:
        self.slot, self.name = slot, slot.name
        slot.writes, slot.binary_writes, self.inputs = _wires(slot, inputs)
        slot.reads, slot.binary_reads, self.outputs = _wires(slot, outputs)
        # parameters set once, from calculated parameters, before initialization ends
        self.initial, self.initial_binary, wires = _wires(slot, initial)
        self.at_init = {**self.inputs, **wires}
        self.sending = [(n, self.outputs[n]) for n in sends]  # what a step answers with
        self.links: list[tuple[Any, Any]] = []  # (into this one, from a site member): _Wire or _BinaryWire

    def values(self) -> dict[str, Any]:
        return {n: w.get() for n, w in self.outputs.items()}

    def sent(self, steps: int) -> dict[str, Any]:
        """What a step answers with: the outputs to send, PACE (its steps done), its doStep time."""
        out = {n: w.get() for n, w in self.sending}
        out[PACE] = steps
        out[STEP_NS] = self.slot.step_ns[-1]
        return out

    def take(self, values: dict[str, Any]) -> None:
        """The values at initialization: inputs and the parameters of initial connections."""
        for name, value in values.items():
            self.at_init[name].put(value)

    def push(self, t: float) -> None:
        for dst, src in self.links:
            dst.take(src)
        self.slot.push(t)


def _wires(slot: _Slot, names: list[str]) -> tuple[dict[str, _Group], _Binaries | None, dict[str, Any]]:
    """The read or write groups for these names (a ciphertext as its limbs, adjacent; the Binary
    ones in one group, each with a buffer of its maxSize) and where each name's value is in them."""
    comp = slot.comp
    cts = ciphertexts_of(comp.md)
    variables = variables_of(comp.md)
    binaries = [n for n in names if n in variables and exchange_kind(variables[n].type) == "Binary"]
    scalars = [limb.name for n in names if n in cts for limb in cts[n].limbs]
    scalars = list(dict.fromkeys([*scalars, *(n for n in names if n not in cts and n not in binaries)]))
    groups = _groups(slot, scalars)
    index = _index(comp, groups, scalars)
    out: dict[str, Any] = {}
    binary = None
    if binaries:
        facts = binary_variables(comp.fmu, comp.md)
        sizes = [facts[n].max_size for n in binaries]
        if None in sizes:
            raise SimFailure(comp.name, "fmi3InstantiateCoSimulation", f"refused: Binary variable "
                             f"'{binaries[sizes.index(None)]}' has no maxSize (expected a bound for what "
                             "crosses between sites)", 0.0)
        binary = _Binaries(binaries, [variables[n].valueReference for n in binaries], sizes)  # type: ignore[arg-type]
        for j, n in enumerate(binaries):
            binary.values[j] = binary.pointer(j)  # as an input, set from its own buffer
            out[n] = _BinaryWire(binary, j, f"{comp.name}.{n}")
    for n in names:
        if n in binaries:
            continue
        if n in cts:
            group, i = index[cts[n].limbs[0].name]
            assert all(index[limb.name] == (group, i + k) for k, limb in enumerate(cts[n].limbs))
            out[n] = _Wire(group.values, i, len(cts[n].limbs), f"{comp.name}.{n}")
        else:
            group, i = index[n]
            out[n] = _Wire(group.values, i, 0, f"{comp.name}.{n}")
    return groups, binary, out


class FmuSimulator(mosaik_api_v3.Simulator):
    def __init__(self, store: FmuStore, log: Any = None) -> None:
        super().__init__({"models": {}, "extra_methods": EXTRA_METHODS})
        self.store = store
        self.say = log or (lambda text: None)
        self.cache: FmuCache | None = None
        self.members: dict[str, _Member] = {}  # in stepping order
        self.terminated = False
        self.failure: SimFailure | None = None

    def init(self, sid: str, time_resolution: float = 1.0, **p: Any) -> dict[str, Any]:
        """mosaik_api_v3 answers no failure of `init` (the exception ends the connection), so a
        failure here is kept and raised by `create`, which the master calls next (for a model of
        each component: those exist from the start)."""
        self.meta["models"] = {spec["component"]: {"public": True, "params": [], "attrs": []}
                               for spec in p.get("components", [])}
        try:
            if p.get("describe"):  # the master reads the model description of a model it does not have
                return {**self.meta, "model_description": self._description(p)}
            return self._init(p)
        except SimFailure as exc:
            self.failure = exc
            return {**self.meta, "refused": str(exc)} if p.get("describe") else self.meta

    def _description(self, p: dict[str, Any]) -> str:
        """The asked model's description, within the limits every reader of one applies."""
        path = self._find(p, None)
        try:
            return model_description_xml(path)
        except UserError as exc:
            raise SimFailure(None, "describe", f"refused: {exc}", p.get("start", 0.0)) from None

    def _find(self, p: dict[str, Any], component: str | None) -> Path:
        try:
            return self.store.find(p.get("fmu"), p.get("model"))
        except UserError as exc:
            raise SimFailure(component, "fmi2Instantiate", f"refused: {exc}", p.get("start", 0.0)) from None

    def _init(self, p: dict[str, Any]) -> dict[str, Any]:
        self.start, self.step_size = float(p["start"]), float(p["step"])
        self.jacobi = p["algorithm"] == "jacobi"
        self.outputs_with_step = bool(p.get(OUTPUTS_WITH_STEP))
        self.cache = FmuCache()
        for spec in p["components"]:
            self._instantiate(spec, float(p["stop"]))
        for src, src_var, dst, dst_var in p["links"]:
            member = self.members[dst]
            member.links.append((member.inputs[dst_var], self.members[src].outputs[src_var]))
        self.meta["models"] = {
            name: {"public": True, "params": [], "attrs": [*m.inputs, *m.outputs, PACE, PACE_IN]}
            for name, m in self.members.items()}
        return self.meta

    def _instantiate(self, spec: dict[str, Any], stop: float) -> None:
        name = spec["component"]
        path = self._find({**spec, "start": self.start}, name)
        try:
            md = describe_fmu(path)
        except UserError as exc:
            raise SimFailure(name, "fmi2Instantiate", f"refused: {exc}", self.start) from None
        parameters = dict(spec["parameters"])
        if self.store.directory is not None:  # the model's files are in this serve's directory too
            for pname, value in parameters.items():
                if is_file_parameter(pname, value):
                    try:
                        parameters[pname] = self.store.file(path.stem, pname, value)
                    except UserError as exc:
                        raise SimFailure(name, "fmi2Instantiate", f"refused: {exc}", self.start) from None
        if spec.get("guid") not in (None, md.guid):  # the run checked the graph against another FMU
            raise SimFailure(name, "fmi2Instantiate", f"refused: model {md.modelName} here has GUID "
                             f"{md.guid}, not {quoted(spec['guid'])} as the run's copy of it", self.start)
        comp = Component(name=name, fmu=path, md=md, parameters=parameters)
        cts = ciphertexts_of(md)
        unknown = [n for n in [*spec["inputs"], *spec["initial_inputs"], *spec["outputs"], *comp.parameters]
                 if n not in variables_of(md) and n not in cts]
        if unknown:
            raise SimFailure(name, "fmi2Instantiate", f"refused: '{unknown[0]}' is not a variable of "
                             f"{md.modelName}", self.start)
        for ct, n in spec["limbs"].items():  # the master read another model description than this FMU's
            if ct not in cts or len(cts[ct].limbs) != n:
                raise SimFailure(name, "fmi2Instantiate", f"refused: '{ct}' of {md.modelName} here is not a "
                                 f"ciphertext of {n} limbs, as the master expects", self.start)
        assert self.cache is not None
        try:
            inst = self.cache.acquire(path, name)
        except Exception as exc:
            raise SimFailure(name, "fmi2Instantiate", "failed", self.start, [str(exc)]) from None
        slot = _Slot(comp, inst)
        if any(n not in spec["outputs"] for n in spec["sends"]):
            raise SimFailure(name, "fmi2Instantiate", "refused: a value to send that is not read", self.start)
        self.members[name] = _Member(slot, spec["inputs"], spec["outputs"], spec["sends"],
                                     spec["initial_inputs"])
        self.say(f"instantiated component '{name}' ({md.modelName}) from {path}")
        try:
            slot.set_parameters(self.start)
            slot.check(slot.raw.setup_experiment(slot.handle, 0, 0.0, self.start, 1, stop),
                       "fmi2SetupExperiment", self.start)
            slot.check(slot.raw.enter_initialization_mode(slot.handle), "fmi2EnterInitializationMode",
                       self.start)
        except FmuError as exc:
            raise self._failure(exc) from None

    def create(self, num: int, model: str, **params: Any) -> list[dict[str, Any]]:
        if self.failure is not None:
            raise self.failure
        return [{"eid": self.member(model).name, "type": model}]

    def _failure(self, exc: FmuError) -> SimFailure:
        if isinstance(exc, SimulationEnded):
            return SimFailure(exc.component, "fmi2DoStep", "ended the simulation (fmi2Terminated)", exc.time,
                              ended=True, reached=exc.end.time, sample=self._sample(exc))
        if exc.status == "Fatal" and self.cache is not None and exc.component in self.members:
            self.cache.poison(self.members[exc.component].slot.inst)  # FMI 2.0: no further call, not a free
        return SimFailure(exc.component, exc.function, f"returned {exc.status}", exc.time, exc.log)

    def _sample(self, exc: SimulationEnded) -> dict[str, Any] | None:
        """The ending component's outputs at the time it reached, when past its last step's start."""
        m = self.members.get(exc.component)
        if m is None or exc.end.time is None or not exc.end.time > exc.time:
            return None
        try:
            m.slot.pull(exc.end.time)
        except FmuError:
            return None
        return m.values()

    def member(self, name: str) -> _Member:
        if name not in self.members:
            raise SimFailure(name, "fmi2Instantiate", "was never called", 0.0)
        return self.members[name]

    def outputs_now(self, component: str) -> dict[str, Any]:
        m = self.member(component)
        try:
            m.slot.pull(self.start)
        except FmuError as exc:
            raise self._failure(exc) from None
        return m.values()

    def exit_init(self, component: str, inputs: dict[str, Any]) -> dict[str, Any]:
        m, t = self.member(component), self.start
        m.take(inputs)
        try:
            m.slot.set_groups(m.initial, m.initial_binary, t)
            m.slot.push(t)
            m.slot.check(m.slot.raw.exit_initialization_mode(m.slot.handle), "fmi2ExitInitializationMode", t)
            m.slot.pull(t)
        except FmuError as exc:
            raise self._failure(exc) from None
        return m.values()

    def step(self, time: int, inputs: dict[str, Any], max_advance: int) -> int | list[Any]:
        t, h = self.start + time * self.step_size, self.step_size  # as the local master: start + k h
        for eid, attrs in inputs.items():
            wires = self.members[eid].inputs
            for name, by_source in attrs.items():
                if name != PACE_IN:
                    for value in by_source.values():  # one source: a connection has one producer
                        wires[name].put(value)
        members = self.members.values()
        try:
            if self.jacobi:  # every member from the values at t, its site's included
                for m in members:
                    m.push(t)
                for m in members:
                    m.slot.step(t, h)
                for m in members:
                    m.slot.pull(t + h)
            else:
                for m in members:
                    m.push(t)
                    m.slot.step(t, h)
                    m.slot.pull(t + h)
        except FmuError as exc:
            raise self._failure(exc) from None
        if self.outputs_with_step:
            return [time + 1, {n: m.sent(time + 1) for n, m in self.members.items()}]
        return time + 1

    def get_data(self, outputs: dict[str, list[str]]) -> dict[str, dict[str, Any]]:
        out = {}
        for eid, attrs in outputs.items():
            m = self.members[eid]
            out[eid] = {a: m.outputs[a].get() for a in attrs}
        return out

    def finish(self, t: float) -> None:
        """fmi2Terminate each."""
        self.terminated = True
        for m in self.members.values():
            try:
                m.slot.check(m.slot.raw.terminate(m.slot.handle), "fmi2Terminate", t)
            except FmuError as exc:
                raise self._failure(exc) from None

    def finalize(self) -> None:
        """The connection closed: terminate the instances the master could not terminate (a run
        ended early or stopped on another component's fault), free them."""
        if self.cache is not None:
            for m in self.members.values():
                if not self.terminated and not self.cache.is_poisoned(m.slot.inst):
                    m.slot.raw.terminate(m.slot.handle)  # its status changes nothing now
                self.cache.release(m.slot.inst, healthy=False)
                self.say(f"freed component '{m.name}'")
            self.cache.close()
        self.members, self.cache = {}, None
