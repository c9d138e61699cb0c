"""One FMU instance as a mosaik simulator (API v3, time-based, one tick = one macro step).

The master sends everything at `init`: the component's name, its FMU (a path, or a model name
looked up in the serve's own directory), parameters, experiment, and the inputs it will set and
the outputs it will read. The FMU calls are the local master's (orchestrator.master), so a
component computes here exactly what it computes in-process. Initialization is driven by the
master through extra methods, in the local master's order: `outputs_now` after entering
initialization mode, `exit_init` with the producers' initial outputs; `finish` terminates.

A failure travels to the master as a JSON object (function, reason, time, FMU log) in the
exception's message, so the master can name the component and its address.
"""

from __future__ import annotations

import json
import re
import zipfile
from pathlib import Path
from typing import Any

import mosaik_api_v3

from orchestrator.errors import UserError
from orchestrator.fmucache import FmuCache
from orchestrator.graph import Component
from orchestrator.master import FmuError, SimulationEnded, _groups, _index, _Slot
from orchestrator.modeldesc import describe_fmu, variables_of

MODEL = "FMU"
PROGRESS = "_k"  # a synthetic output: how many steps this simulator has done
_MODEL_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")


class SimFailure(Exception):
    """What the master needs to report a failure: the FMI function, why, when, the FMU log; or,
    with `reached`, that the FMU ended the simulation (Discard + fmi2Terminated) at that time."""

    def __init__(self, function: str, reason: str, t: float, log: list[str] | None = None,
                 ended: bool = False, reached: float | None = None) -> None:
        super().__init__(json.dumps({"function": function, "reason": reason, "time": t, "log": log or [],
                                     "ended": ended, "reached": reached}))


class FmuStore:
    """Where a serve finds FMUs: a directory of models (the graph names one; paths are refused),
    or, without a directory, the FMU paths the master sends."""

    def __init__(self, directory: Path | None) -> None:
        self.directory = directory

    def models(self) -> list[str]:
        assert self.directory is not None
        return sorted(p.stem for p in self.directory.glob("*.fmu"))

    def find(self, fmu: str | None, model: str | None) -> Path:
        if self.directory is None:
            if fmu is None:
                raise UserError(f"model '{model}' was asked for, but this serve has no --fmus directory "
                                "(expected an FMU path)")
            return Path(fmu)
        if model is None:
            raise UserError(f"this serve runs only the models in {self.directory}, not FMU paths "
                            f"(got '{fmu}'; expected a model name)")
        path = self.directory / f"{model}.fmu"
        if not _MODEL_NAME.match(model) or not path.is_file():
            raise UserError(f"model '{model}' is not in {self.directory} "
                            f"(it has: {', '.join(self.models()) or 'none'})")
        return path


def model_description_xml(path: Path) -> str:
    with zipfile.ZipFile(path) as z:
        return z.read("modelDescription.xml").decode("utf-8")


class FmuSimulator(mosaik_api_v3.Simulator):
    def __init__(self, store: FmuStore, log: Any = None) -> None:
        super().__init__({"models": {}, "extra_methods": ["outputs_now", "exit_init", "finish"]})
        self.store = store
        self.say = log or (lambda text: None)
        self.cache: FmuCache | None = None
        self.slot: _Slot | None = None
        self.steps = 0
        self.terminated = False
        self.failure: SimFailure | None = None

    def init(self, sid: str, time_resolution: float = 1.0, **p: Any) -> dict[str, Any]:
        """mosaik_api_v3 answers no failure of `init` (the exception ends the connection), so a
        failure here is kept and raised by `create`, which the master calls next."""
        self.meta["models"] = {MODEL: {"public": True, "params": [], "attrs": [PROGRESS]}}
        try:
            return self._init(p)
        except SimFailure as exc:
            self.failure = exc
            return {**self.meta, "refused": str(exc)} if p.get("describe") else self.meta

    def _init(self, p: dict[str, Any]) -> dict[str, Any]:
        try:
            path = self.store.find(p.get("fmu"), p.get("model"))
            md = describe_fmu(path)
        except UserError as exc:
            raise SimFailure("fmi2Instantiate", f"refused: {exc}", p.get("start", 0.0)) from None
        if p.get("describe"):  # the master reads the model description of a model it does not have
            return {**self.meta, "model_description": model_description_xml(path)}
        self.start, self.step_size = float(p["start"]), float(p["step"])
        comp = Component(name=p["component"], fmu=path, md=md, parameters=dict(p["parameters"]))
        unknown = [n for n in [*p["inputs"], *p["outputs"], *comp.parameters] if n not in variables_of(md)]
        if unknown:
            raise SimFailure("fmi2Instantiate", f"refused: '{unknown[0]}' is not a variable of "
                             f"{md.modelName}", self.start)
        self.cache = FmuCache()
        try:
            inst = self.cache.acquire(path, comp.name)
        except Exception as exc:
            raise SimFailure("fmi2Instantiate", "failed", self.start, [str(exc)]) from None
        self.slot = s = _Slot(comp, inst)
        s.writes, s.reads = _groups(comp, p["inputs"]), _groups(comp, p["outputs"])
        self.inputs = _index(comp, s.writes, p["inputs"])
        self.outputs = _index(comp, s.reads, p["outputs"])
        self.say(f"instantiated component '{comp.name}' ({md.modelName}) from {path}")
        try:
            s.set_parameters(self.start)
            s.check(s.raw.setup_experiment(s.handle, 0, 0.0, self.start, 1, float(p["stop"])),
                    "fmi2SetupExperiment", self.start)
            s.check(s.raw.enter_initialization_mode(s.handle), "fmi2EnterInitializationMode", self.start)
        except FmuError as exc:
            raise self._failure(exc) from None
        attrs = [*p["inputs"], *p["outputs"], PROGRESS]
        self.meta["models"] = {MODEL: {"public": True, "params": [], "attrs": attrs}}
        return self.meta

    def create(self, num: int, model: str, **params: Any) -> list[dict[str, Any]]:
        if self.failure is not None:
            raise self.failure
        return [{"eid": self.live().name, "type": MODEL}]

    def _failure(self, exc: FmuError) -> SimFailure:
        if exc.status == "Fatal" and self.cache is not None and self.slot is not None:
            self.cache.poison(self.slot.inst)  # FMI 2.0: no further call to it, not even a free
        return SimFailure(exc.function, f"returned {exc.status}", exc.time, exc.log)

    def live(self) -> _Slot:
        if self.slot is None:
            raise SimFailure("fmi2Instantiate", "was never called", 0.0)
        return self.slot

    def _set(self, values: dict[str, Any]) -> None:
        for name, value in values.items():
            group, i = self.inputs[name]
            group.values[i] = value

    def _values(self) -> dict[str, Any]:
        return {n: g.values[i] for n, (g, i) in self.outputs.items()}

    def outputs_now(self) -> dict[str, Any]:
        s = self.live()
        try:
            s.pull(self.start)
        except FmuError as exc:
            raise self._failure(exc) from None
        return self._values()

    def exit_init(self, inputs: dict[str, Any]) -> dict[str, Any]:
        s, t = self.live(), self.start
        self._set(inputs)
        try:
            s.push(t)
            s.check(s.raw.exit_initialization_mode(s.handle), "fmi2ExitInitializationMode", t)
            s.pull(t)
        except FmuError as exc:
            raise self._failure(exc) from None
        return self._values()

    def step(self, time: int, inputs: dict[str, Any], max_advance: int) -> int:
        s = self.live()
        t = self.start + time * self.step_size  # as the local master: start + k h
        for attrs in inputs.values():
            self._set({name: next(iter(by_source.values())) for name, by_source in attrs.items()})
        try:
            s.push(t)
            s.step(t, self.step_size)
            s.pull(t + self.step_size)
        except SimulationEnded as end:
            raise SimFailure("fmi2DoStep", "ended the simulation (fmi2Terminated)", t, ended=True,
                             reached=end.end.time) from None
        except FmuError as exc:
            raise self._failure(exc) from None
        self.steps = time + 1
        return time + 1

    def get_data(self, outputs: dict[str, list[str]]) -> dict[str, dict[str, Any]]:
        values = self._values()
        values[PROGRESS] = self.steps
        return {eid: {a: values[a] for a in attrs} for eid, attrs in outputs.items()}

    def finish(self, t: float) -> list[int]:
        """fmi2Terminate; the doStep durations (ns) measured here, next to the FMU."""
        s = self.live()
        self.terminated = True
        try:
            s.check(s.raw.terminate(s.handle), "fmi2Terminate", t)
        except FmuError as exc:
            raise self._failure(exc) from None
        return s.step_ns

    def finalize(self) -> None:
        """The connection closed: terminate an instance the master could not terminate (a run
        ended early or stopped on another component's fault), free it."""
        if self.cache is not None:
            if self.slot is not None:
                if not self.terminated and not self.cache.is_poisoned(self.slot.inst):
                    self.slot.raw.terminate(self.slot.handle)  # its status changes nothing now
                self.cache.release(self.slot.inst, healthy=False)
                self.say(f"freed component '{self.slot.name}'")
            self.cache.close()
        self.slot, self.cache = None, None

