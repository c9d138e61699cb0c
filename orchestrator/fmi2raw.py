"""The raw FMI 2.0 functions of an FMPy instance, for the master's hot loop.

FMPy's FMU2Slave methods (doStep, getReal, ...) convert their arguments, may log each call
and raise FMICallException on an error status. The master needs none of that: it keeps its
values in preallocated ctypes arrays, and it needs the status itself (a Warning goes on, a
Discard names the component, the function and the time). FMPy 0.3.32 keeps the ctypes function
pointers it loaded from the binary, with their argtypes already set, in the private dict
`FMU2Slave._functions`; this module is the one place that reads it, so an FMPy upgrade that
moves it breaks here, loudly (KeyError/AttributeError), and nowhere else.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from fmpy.fmi2 import FMU2Slave

TYPES = ("Real", "Integer", "Boolean")  # the get/set families the master exchanges

RawFunction = Callable[..., int]  # a ctypes function returning an fmi2Status


@dataclass(frozen=True)
class Fmi2Raw:
    """The raw functions of one FMI 2.0 Co-Simulation instance and its fmi2Component handle."""

    handle: Any
    do_step: RawFunction
    get: dict[str, RawFunction]  # by TYPES
    set: dict[str, RawFunction]
    set_string: RawFunction
    setup_experiment: RawFunction
    enter_initialization_mode: RawFunction
    exit_initialization_mode: RawFunction
    terminate: RawFunction

    @staticmethod
    def of(fmu: FMU2Slave) -> Fmi2Raw:
        fns = fmu._functions  # the single private access, see the module docstring
        return Fmi2Raw(
            handle=fmu.component,
            do_step=fns["fmi2DoStep"],
            get={k: fns[f"fmi2Get{k}"] for k in TYPES},
            set={k: fns[f"fmi2Set{k}"] for k in TYPES},
            set_string=fns["fmi2SetString"],
            setup_experiment=fns["fmi2SetupExperiment"],
            enter_initialization_mode=fns["fmi2EnterInitializationMode"],
            exit_initialization_mode=fns["fmi2ExitInitializationMode"],
            terminate=fns["fmi2Terminate"],
        )
