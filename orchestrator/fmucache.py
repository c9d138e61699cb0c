"""FmuCache: one extraction per FMU file per process, and (when asked) live instances kept
between runs and reused through fmi2Reset, as sweeps do.

Each instance gets its own FMI callbacks whose componentEnvironment is a key into a table of
log buffers, so the FMU's own log lines can be shown when it fails. (FMPy's native logger
proxy keeps one process-wide Python logger; routing by componentEnvironment keeps instances
apart.)
"""

from __future__ import annotations

import itertools
import shutil
import tempfile
from collections import deque
from ctypes import byref, c_void_p
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fmpy import extract
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave
from fmpy.model_description import ModelDescription

from encdyn.modeldesc import describe_fmu

STATUS_NAMES = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
_LOG_LINES = 200  # per instance: the newest lines are the ones that explain a failure

_sinks: dict[int, deque[str]] = {}
_keys = itertools.count(1)


_interrupts: list[KeyboardInterrupt] = []  # taken inside the logger callback, raised after the call


def _line(status: int, category: bytes, message: bytes) -> str:
    label = STATUS_NAMES[status] if 0 <= status < len(STATUS_NAMES) else str(status)
    cat = (category or b"").decode("utf-8", "replace")
    return f"[{label}] {cat}: {(message or b'').decode('utf-8', 'replace')}"


def _log(env: Any, instance: bytes, status: int, category: bytes, message: bytes) -> None:
    try:
        sink = _sinks.get(int(env or 0))
        if sink is not None:
            sink.append(_line(status, category, message))
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM (encdyn.cli) while the FMU logged:
        _interrupts.append(exc)  # ctypes would print and drop it, and the run would go on


def raise_interrupt() -> None:
    """Raise the interrupt that arrived while an FMU's logger callback ran, now that the FMU's
    call has returned (the master asks once per communication point and after a failure)."""
    if _interrupts:
        exc = _interrupts.pop()
        _interrupts.clear()
        raise exc


_LOGGER = fmi2CallbackLoggerTYPE(_log)


def _log3(sink: deque[str]) -> Any:
    """An FMI 3.0 instance's logMessage callback (FMPy passes no instanceEnvironment: one
    callback per instance, which FMU3Slave keeps alive)."""

    def log(env: Any, status: int, category: bytes, message: bytes) -> None:
        del env
        try:
            sink.append(_line(status, category, message))
        except KeyboardInterrupt as exc:  # as _log: raised after the FMU's call
            _interrupts.append(exc)

    return log


def _callbacks(key: int) -> fmi2CallbackFunctions:
    from fmpy import calloc, free
    from fmpy.logging import addLoggerProxy

    cb = fmi2CallbackFunctions()
    cb.logger = _LOGGER
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    cb.componentEnvironment = c_void_p(key)
    addLoggerProxy(byref(cb))
    return cb


def _claim_logger() -> None:
    """Point FMPy's process-wide logger proxy back at our router (fmpy.simulate_fmu, run in the
    same process, points it at its own logger)."""
    _callbacks(0)


@dataclass
class Unpacked:
    path: Path
    md: ModelDescription
    unzipdir: Path


@dataclass
class Instance:
    """A live FMU instance with its log buffer."""

    fmu: FMU2Slave | FMU3Slave
    unpacked: Unpacked
    name: str
    key: int
    log: deque[str] = field(default_factory=lambda: deque(maxlen=_LOG_LINES))
    callbacks: fmi2CallbackFunctions | None = None  # kept alive as long as the instance

    def free(self) -> None:
        _sinks.pop(self.key, None)
        self.fmu.freeInstance()


class FmuCache:
    def __init__(self, reuse_instances: bool = False) -> None:
        self.reuse_instances = reuse_instances
        self._tmp = Path(tempfile.mkdtemp(prefix="encdyn-fmus-"))
        self._unpacked: dict[Path, Unpacked] = {}
        self._pool: dict[tuple[Path, str], list[Instance]] = {}
        self.extractions = 0  # how many archives this cache unpacked (tests check "once")
        self._poisoned: set[Path] = set()  # extraction directories of FMUs that returned fmi2Fatal
        self._uncalled: list[Instance] = []  # their instances, kept (callbacks alive), never called

    def __enter__(self) -> FmuCache:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def unpacked(self, path: Path) -> Unpacked:
        path = Path(path).resolve()
        got = self._unpacked.get(path)
        if got is None:
            md = describe_fmu(path)
            target = self._tmp / f"{self.extractions}-{path.stem}"
            extract(str(path), str(target))
            self.extractions += 1
            got = self._unpacked[path] = Unpacked(path, md, target)
        return got

    def acquire(self, path: Path, name: str) -> Instance:
        """An instantiated FMU: a pooled one (reset after its last run) or a new one."""
        _claim_logger()
        pool = self._pool.get((Path(path).resolve(), name))
        if pool:
            inst = pool.pop()
            inst.log.clear()
            return inst
        u = self.unpacked(path)
        if u.md.coSimulation.canBeInstantiatedOnlyOncePerProcess:
            self._drop_pooled(u.path)  # a pooled instance (another component name) would be a second
        key = next(_keys)
        log: deque[str] = deque(maxlen=_LOG_LINES)
        _sinks[key] = log
        fmi3 = u.md.fmiVersion == "3.0"
        try:
            kind = FMU3Slave if fmi3 else FMU2Slave
            fmu = kind(guid=u.md.guid, unzipDirectory=str(u.unzipdir),
                       modelIdentifier=u.md.coSimulation.modelIdentifier, instanceName=name)
        except BaseException:
            _sinks.pop(key, None)
            raise
        inst = Instance(fmu=fmu, unpacked=u, name=name, key=key, log=log,
                        callbacks=None if fmi3 else _callbacks(key))
        try:
            if fmi3:  # fixed-step Co-Simulation: never event mode; the log goes to this instance's sink
                fmu.instantiate(eventModeUsed=False, logMessage=_log3(log))
            else:
                fmu.instantiate(callbacks=inst.callbacks)
        except BaseException:
            _sinks.pop(key, None)
            fmu.freeLibrary()
            raise
        return inst

    def _drop_pooled(self, path: Path) -> None:
        for key in [k for k in self._pool if k[0] == path]:
            for inst in self._pool.pop(key):
                inst.free()

    def poison(self, inst: Instance) -> None:
        """`inst` returned fmi2Fatal: FMI 2.0 then allows no further call to any instance of its
        FMU, fmi2FreeInstance included. Its instances (pooled ones now, the others as they are
        released) stay uncalled until the process ends, and the next acquire extracts the FMU
        again, so that a fresh copy of its library is loaded."""
        u = inst.unpacked
        self._poisoned.add(u.unzipdir)
        self._unpacked.pop(u.path, None)
        for key in [k for k in self._pool if k[0] == u.path]:
            for other in self._pool.pop(key):
                self._leave_uncalled(other)

    def is_poisoned(self, inst: Instance) -> bool:
        return inst.unpacked.unzipdir in self._poisoned

    def _leave_uncalled(self, inst: Instance) -> None:
        _sinks.pop(inst.key, None)
        self._uncalled.append(inst)

    def release(self, inst: Instance, healthy: bool) -> None:
        """Give an instance back: pooled after fmi2Reset when reuse is on and the run went well,
        freed otherwise (an instance that saw an error is never reused), left uncalled after an
        fmi2Fatal of its FMU (poison)."""
        if self.is_poisoned(inst):
            self._leave_uncalled(inst)
            return
        if self.reuse_instances and healthy:
            try:
                inst.fmu.reset()
            except Exception:
                inst.free()
                return
            self._pool.setdefault((inst.unpacked.path, inst.name), []).append(inst)
            return
        inst.free()

    def close(self) -> None:
        for pool in self._pool.values():
            for inst in pool:
                inst.free()
        self._pool.clear()
        self._unpacked.clear()
        shutil.rmtree(self._tmp, ignore_errors=True)
