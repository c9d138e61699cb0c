"""The raw FMI functions of an FMPy instance, for the master's hot loop, one shape for FMI 2.0
and FMI 3.0.

FMPy's FMU2Slave/FMU3Slave methods (doStep, getReal, ...) convert their arguments, may log each
call and raise FMICallException on an error status. The master needs none of that: it keeps its
values in preallocated ctypes arrays, and it needs the status itself (a Warning goes on, a
Discard names the component, the function and the time). FMPy 0.3.32 keeps the ctypes function
pointers it loaded from the binary, with their argtypes already set, in the private dict
`_functions` of both classes; this module is the one place that reads it, so an FMPy upgrade
that moves it breaks here, loudly (KeyError/AttributeError), and nowhere else.

`Raw` calls every function with FMI 2.0's arguments (get/set: handle, vr, n, values); for an
FMI 3.0 instance `fmi3raw.of` wraps the FMI 3.0 functions into that shape (their extra nValues,
doStep's output flags, the experiment given with fmi3EnterInitializationMode) and adds the
Binary get/set.
"""

from __future__ import annotations

from collections.abc import Callable
from ctypes import c_double, c_int
from dataclasses import dataclass
from typing import Any

from fmpy.fmi2 import FMU2Slave

from encdyn.termination import termination_requested

TYPES = ("Real", "Integer", "Boolean")  # the get/set families the master exchanges

RawFunction = Callable[..., int]  # a ctypes function (or a wrapper) returning an fmi2Status


@dataclass(frozen=True)
class Raw:
    """The raw functions of one Co-Simulation instance and its handle."""

    handle: Any
    do_step: RawFunction
    get: dict[str, RawFunction]  # by TYPES (and "Binary" in FMI 3.0: handle, vr, n, sizes, values)
    set: dict[str, RawFunction]
    set_string: RawFunction
    setup_experiment: RawFunction
    enter_initialization_mode: RawFunction
    exit_initialization_mode: RawFunction
    terminate: RawFunction
    ctype: dict[str, Any]  # the C type of each family's values
    names: dict[str, str]  # "GetReal" -> the FMI function's name, for messages
    # After a Discard from doStep: (the FMU asks to end the simulation, the time it reached)
    termination: Callable[[], tuple[bool, float | None]]

    def name(self, call: str) -> str:
        return self.names.get(call, f"fmi2{call}")


def of(fmu: Any) -> Raw:
    """The raw functions of an FMU2Slave or FMU3Slave instance."""
    if not isinstance(fmu, FMU2Slave):
        from encdyn.fmi3raw import fmi3_raw

        return fmi3_raw(fmu)
    fns = fmu._functions  # the single private access, see the module docstring
    return Raw(
        handle=fmu.component,
        do_step=fns["fmi2DoStep"],
        get={k: fns[f"fmi2Get{k}"] for k in TYPES},
        set={k: fns[f"fmi2Set{k}"] for k in TYPES},
        set_string=fns["fmi2SetString"],
        setup_experiment=fns["fmi2SetupExperiment"],
        enter_initialization_mode=fns["fmi2EnterInitializationMode"],
        exit_initialization_mode=fns["fmi2ExitInitializationMode"],
        terminate=fns["fmi2Terminate"],
        ctype={"Real": c_double, "Integer": c_int, "Boolean": c_int},
        names={},
        termination=lambda: termination_requested(fmu),
    )
