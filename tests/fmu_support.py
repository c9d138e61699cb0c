"""Helpers shared by the tests of the native FMUs (tests/test_fmu_*.py): one FMU instance
driven by name through FMPy, with the FMU's log captured, the teleoperation loop, and fmu_driver
under valgrind.
This module holds no tests."""

from __future__ import annotations

import atexit
import shutil
import subprocess
from collections.abc import Iterable
from ctypes import byref
from pathlib import Path

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

_EXTRACTED: dict[Path, str] = {}


def extracted(fmu: Path) -> str:
    """One extraction per FMU file per test session."""
    if fmu not in _EXTRACTED:
        _EXTRACTED[fmu] = extract(str(fmu))
        atexit.register(shutil.rmtree, _EXTRACTED[fmu], True)
    return _EXTRACTED[fmu]


class Instance:
    """An FMU instance addressed by variable names; `log` collects (status, message)."""

    def __init__(self, fmu: Path, name: str = "inst", unzipdir: str | None = None) -> None:
        self.dir = unzipdir or extracted(fmu)
        self.md = read_model_description(self.dir)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.log: list[tuple[int, str]] = []
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._logger)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self._callbacks))
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=self._callbacks)
        self.time = 0.0

    def _logger(self, env, name, status, category, message) -> None:
        self.log.append((status, message.decode()))

    def messages(self) -> str:
        return "\n".join(m for _, m in self.log)

    def set(self, **values: object) -> None:
        for name, value in values.items():
            v = self.vars[name]
            getattr(self.slave, f"set{v.type}")([v.valueReference], [value])  # setReal, setInteger, ...

    def get(self, *names: str) -> list:
        variables = [self.vars[n] for n in names]
        return [getattr(self.slave, f"get{v.type}")([v.valueReference])[0] for v in variables]

    def init(self, start: float = 0.0, **params: object) -> None:
        self.set(**params)
        self.slave.setupExperiment(startTime=start)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        self.time = start

    def step(self, h: float) -> None:
        self.slave.doStep(self.time, h)
        self.time += h

    def close(self) -> None:
        self.slave.freeInstance()


def call_fails(fn: object, *args: object, **kwargs: object) -> bool:
    """True when the FMI call raises FMPy's FMICallException (status fmi2Error or worse)."""
    try:
        fn(*args, **kwargs)  # type: ignore[operator]
    except FMICallException:
        return True
    return False


def teleop_loop(
    fmu_dir: Path,
    Ts: float,
    scheme: str,
    controller: str = "TeleopControllerPlain",
    T: float = 4.0,
    controller_params: dict | None = None,
) -> dict[str, np.ndarray]:
    """Local plant, controller, remote plant at macro step Ts. 'jacobi': every FMU gets the
    outputs of the last communication point (the paper's one-step delay per connection);
    'gauss-seidel': plants first, then the controller with their fresh outputs."""
    local = Instance(fmu_dir / "TeleopLocalPlant.fmu", "local")
    remote = Instance(fmu_dir / "TeleopRemotePlant.fmu", "remote")
    ctrl = Instance(fmu_dir / f"{controller}.fmu", "controller")
    try:
        local.init()
        remote.init()
        ctrl.set(**(controller_params or {}), Ts=Ts)

        def measure() -> dict[str, float]:
            xm, vm, am = local.get("x", "v", "a")
            xs, vs, as_ = remote.get("x", "v", "a")
            return {"xm": xm, "vm": vm, "am": am, "xs": xs, "vs": vs, "as": as_}

        ctrl.set(**measure())
        ctrl.init()
        rows = []
        for _ in range(round(T / Ts)):
            tau_m, tau_s = ctrl.get("tau_m", "tau_s")
            meas = measure()
            local.set(tau=tau_m)
            remote.set(tau=tau_s)
            if scheme == "jacobi":
                ctrl.set(**meas)
            local.step(Ts)
            remote.step(Ts)
            if scheme != "jacobi":
                ctrl.set(**measure())
            ctrl.step(Ts)
            xm, xs = local.get("x")[0], remote.get("x")[0]
            rows.append((local.time, xm, xs))
            if not (abs(xm) < 1e3 and abs(xs) < 1e3):
                break
        a = np.array(rows)
        out = {"t": a[:, 0], "xm": a[:, 1], "xs": a[:, 2]}
        if "overflowEvents" in ctrl.vars:
            out["overflowEvents"] = np.array(ctrl.get("overflowEvents"))
        return out
    finally:
        for inst in (local, remote, ctrl):
            inst.close()


MONOMIAL_BASE = 256  # what tests/backends/monomials.c puts in every fresh ciphertext


def build_monomials_backend(repo_root: Path, out_dir: Path) -> Path:
    """libcipher_monomials.so (tests/backends/monomials.c) in out_dir, which it returns: a test
    backend ships in no FMU, so an FMU finds it on ENCDYN_CIPHER_PATH."""
    subprocess.run(["gcc", "-std=c11", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC",
                    "-fvisibility=hidden", f"-I{repo_root / 'cipher_c' / 'include'}",
                    f"-I{repo_root / 'cipher_c' / 'backends'}",
                    str(repo_root / "tests" / "backends" / "monomials.c"), "-lgmp",
                    "-o", str(out_dir / "libcipher_monomials.so")], check=True)
    return out_dir


def monomials(m: int) -> tuple[int, int]:
    """(degree, terms) of the polynomial whose value at MONOMIAL_BASE the monomials backend
    decrypted to m: base-256 digit d of m counts its monomials of degree d."""
    digits = []
    while m:
        m, digit = divmod(m, MONOMIAL_BASE)
        digits.append(digit)
    return len(digits) - 1, sum(digits)


def rms(values: Iterable[float]) -> float:
    v = np.asarray(list(values), dtype=float)
    return float(np.sqrt(np.mean(v**2)))


def driver_args(unzipdir: str, params: dict[str, object]) -> list[str]:
    """fmu_driver's arguments for an extracted FMU, FMI 2.0 or 3.0 (which the driver tells apart)."""
    md = read_model_description(unzipdir)
    vrs = {v.name: v for v in md.modelVariables}
    platform = "x86_64-linux" if md.fmiVersion == "3.0" else "linux64"
    args = [str(Path(unzipdir, "binaries", platform, f"{md.coSimulation.modelIdentifier}.so")), md.guid]
    for name, value in params.items():
        kind = {"Real": "--real", "Float64": "--real", "Integer": "--int", "Int32": "--int",
                "String": "--string"}[vrs[name].type]
        args += [kind, f"{vrs[name].valueReference}={value}"]
    return args


def valgrind_driver(
    built_fmu_dir: Path,
    built_lib_dir: Path,
    repo_root: Path,
    name: str,
    params: dict[str, object],
    *args: str,
) -> str:
    """fmu_driver over the named FMU with `params` set, under valgrind (leaks are errors); its stdout."""
    driver = built_lib_dir.parent / "bin" / "fmu_driver"
    supp = repo_root / "native_fmus" / "bench" / "valgrind.supp"
    cmd = ["valgrind", "--leak-check=full", "--error-exitcode=1", "-q", f"--suppressions={supp}", str(driver)]
    cmd += [*driver_args(extracted(built_fmu_dir / f"{name}.fmu"), params), *args]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    return run.stdout
