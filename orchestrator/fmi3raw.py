"""FMI 3.0 Co-Simulation instances in the shape of encdyn.fmi2raw.Raw (see its docstring): the
fixed-step life cycle without event mode, Float64/Int32/Boolean values as the Real/Integer/
Boolean families, and Binary values (size + pointer arrays)."""

from __future__ import annotations

from ctypes import byref, c_bool, c_double, c_int32
from typing import Any

from encdyn.fmi2raw import Raw

# The family of each FMI 3.0 function the master calls, for messages that name it.
_FAMILIES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "Binary": "Binary"}


def fmi3_raw(fmu: Any) -> Raw:
    fns = fmu._functions  # the single private access, see encdyn.fmi2raw
    event, terminate, early, last = c_bool(), c_bool(), c_bool(), c_double()
    outputs = (byref(event), byref(terminate), byref(early), byref(last))
    step = fns["fmi3DoStep"]
    experiment: list[Any] = [False, 0.0, 0.0, False, 0.0]

    def do_step(handle: Any, t: float, h: float, no_prior: int) -> int:
        return int(step(handle, t, h, bool(no_prior), *outputs))

    def setup_experiment(handle: Any, tol_defined: int, tol: float, start: float, stop_defined: int,
                         stop: float) -> int:
        del handle  # FMI 3.0 takes the experiment when it enters initialization mode
        experiment[:] = [bool(tol_defined), tol, start, bool(stop_defined), stop]
        return 0

    enter = fns["fmi3EnterInitializationMode"]

    def enter_initialization_mode(handle: Any) -> int:
        return int(enter(handle, *experiment))

    def termination() -> tuple[bool, float | None]:
        return bool(terminate.value), float(last.value) if terminate.value else None

    def counted(fn: Any) -> Any:  # FMI 3.0 adds nValues, equal to n for scalars and Binary values
        if fn.argtypes is not None and len(fn.argtypes) == 6:  # get/setBinary: sizes, values
            return lambda handle, vr, n, sizes, values: fn(handle, vr, n, sizes, values, n)
        return lambda handle, vr, n, values: fn(handle, vr, n, values, n)

    families = dict(_FAMILIES)
    set_string = counted(fns["fmi3SetString"])
    return Raw(
        handle=fmu.component,
        do_step=do_step,
        get={k: counted(fns[f"fmi3Get{t}"]) for k, t in families.items()},
        set={k: counted(fns[f"fmi3Set{t}"]) for k, t in families.items()},
        set_string=set_string,
        setup_experiment=setup_experiment,
        enter_initialization_mode=enter_initialization_mode,
        exit_initialization_mode=fns["fmi3ExitInitializationMode"],
        terminate=fns["fmi3Terminate"],
        ctype={"Real": c_double, "Integer": c_int32, "Boolean": c_bool},
        names={**{f"{op}{k}": f"fmi3{op}{t}" for op in ("Get", "Set") for k, t in families.items()},
               "DoStep": "fmi3DoStep", "SetString": "fmi3SetString",
               "SetupExperiment": "fmi3EnterInitializationMode",
               "EnterInitializationMode": "fmi3EnterInitializationMode",
               "ExitInitializationMode": "fmi3ExitInitializationMode", "Terminate": "fmi3Terminate"},
        termination=termination,
    )
