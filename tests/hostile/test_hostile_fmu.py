"""The hostile corpus against the native FMUs through FMPy: NULL arrays with n > 0 and
non-finite times are fmi2Error with a message naming the call and the argument, never a
crash of the host, and the instance still answers afterwards."""

from __future__ import annotations

import math

import pytest
from fmpy.fmi2 import fmi2Error
from fmu_helpers import MODELS
from fmu_support import Instance

CALLS = {
    # name: (call on the raw C functions, words its message must contain)
    "GetReal-NULL-arrays": (lambda s: s.fmi2GetReal(s.component, None, 1, None), ("fmi2GetReal", "NULL")),
    "GetInteger-NULL-values": (lambda s: s.fmi2GetInteger(s.component, (s.vr * 1)(0), 1, None),
                               ("fmi2GetInteger", "value array")),
    "GetBoolean-NULL-refs": (lambda s: s.fmi2GetBoolean(s.component, None, 2, (s.bools * 2)()),
                             ("fmi2GetBoolean", "value reference array")),
    "GetString-NULL-arrays": (lambda s: s.fmi2GetString(s.component, None, 1, None),
                              ("fmi2GetString", "NULL")),
    "SetReal-NULL-arrays": (lambda s: s.fmi2SetReal(s.component, None, 1, None), ("fmi2SetReal", "NULL")),
    "SetInteger-NULL-values": (lambda s: s.fmi2SetInteger(s.component, (s.vr * 1)(0), 1, None),
                               ("fmi2SetInteger", "value array")),
    "SetBoolean-NULL-arrays": (lambda s: s.fmi2SetBoolean(s.component, None, 3, None),
                               ("fmi2SetBoolean", "NULL")),
    "SetString-NULL-arrays": (lambda s: s.fmi2SetString(s.component, None, 1, None),
                              ("fmi2SetString", "NULL")),
    "DoStep-at-NaN": (lambda s: s.fmi2DoStep(s.component, math.nan, 0.01, 1), ("fmi2DoStep", "nan")),
    "DoStep-at-infinity": (lambda s: s.fmi2DoStep(s.component, math.inf, 0.01, 1), ("fmi2DoStep", "inf")),
    "DoStep-step-NaN": (lambda s: s.fmi2DoStep(s.component, 0.0, math.nan, 1), ("fmi2DoStep", "nan")),
    "DoStep-step-infinity": (lambda s: s.fmi2DoStep(s.component, 0.0, math.inf, 1), ("fmi2DoStep", "inf")),
    "GetFMUstate-NULL": (lambda s: s.fmi2GetFMUstate(s.component, None), ("fmi2GetFMUstate",)),
    "GetRealStatus-NULL": (lambda s: s.fmi2GetRealStatus(s.component, 2, None),
                           ("fmi2GetRealStatus", "NULL")),
}


def _raw(slave):
    """The FMU's C functions without FMPy's status check: return the status, do not raise."""
    import ctypes

    from fmpy.fmi2 import fmi2Boolean, fmi2ValueReference

    class Raw:
        component = slave.component
        vr = fmi2ValueReference
        bools = fmi2Boolean

        def __getattr__(self, name):
            return getattr(slave.dll, name)

    for name in ("fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal",
                 "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2GetRealStatus"):
        getattr(slave.dll, name).restype = ctypes.c_int
    slave.dll.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    slave.dll.fmi2DoStep.restype = ctypes.c_int
    return Raw()


@pytest.mark.parametrize("fmu", MODELS)
@pytest.mark.parametrize("call", sorted(CALLS))
def test_fmu_refuses_a_hostile_call(built_fmu_dir, fmu, call):
    inst = Instance(built_fmu_dir / f"{fmu}.fmu")
    try:
        inst.init()
        fn, words = CALLS[call]
        assert fn(_raw(inst.slave)) == fmi2Error
        log = inst.messages()
        for word in words:
            assert word in log, log
        real = next(v.name for v in inst.md.modelVariables if v.type == "Real")
        assert len(inst.get(real)) == 1  # the instance still answers
    finally:
        inst.close()
