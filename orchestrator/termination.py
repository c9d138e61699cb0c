"""Early termination in FMI 2.0 Co-Simulation: a slave ends the simulation by returning
fmi2Discard from fmi2DoStep and answering fmi2GetBooleanStatus(fmi2Terminated) with true
(fmi2GetRealStatus(fmi2LastSuccessfulTime) then says how far it got), as the Reference-FMUs'
Stair does and FMPy's simulate_fmu honours. A Discard without that answer is a failed step,
which this project's masters do not retry: an FMU error.

`termination_requested` is the decision every engine makes after a Discard from doStep;
`final_row` the sample FMPy records at the time reached; `RunEnd` is what a run that ended so
reports (summary.json's `ended_by`), `ended_text` says it to people.
The local master's doStep raises it as encdyn.master.SimulationEnded, an FmuError (the
Discard) that an engine honouring termination catches first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated


@dataclass(frozen=True)
class RunEnd:
    """Which component ended the run, the time it reached (its fmi2LastSuccessfulTime, None
    when it does not say), and the last complete communication point. As FMPy's simulate_fmu
    does, the results end with a sample at the time reached when it lies past that point
    (`final_sample`: the ending component's recorded variables; the others have no value there),
    and the run is judged up to it."""

    component: str
    model: str
    time: float | None
    last_point: float
    final_sample: bool = False

    @property
    def results_end(self) -> float:
        return self.time if self.final_sample and self.time is not None else self.last_point

    def as_json(self) -> dict[str, Any]:
        return {"component": self.component, "model": self.model, "time": self.time,
                "last_point": self.last_point, "final_sample": self.final_sample,
                "results_end": self.results_end}


def termination_requested(fmu: Any) -> tuple[bool, float | None]:
    """After fmi2DoStep returned fmi2Discard on `fmu` (an FMPy FMU2Slave): (True, the FMU's last
    successful time or None) when it asks to end the simulation, (False, None) otherwise. An FMU
    that cannot answer fmi2Terminated is not asking."""
    try:
        if not fmu.getBooleanStatus(fmi2Terminated):
            return False, None
    except FMICallException:
        return False, None
    try:
        t = fmu.getRealStatus(fmi2LastSuccessfulTime)
    except FMICallException:
        return True, None
    return True, t if math.isfinite(t) else None


def ended_text(summary: dict[str, Any]) -> str | None:
    """That a component ended the run and so what was judged, for `encdyn run`'s line and a
    sweep row's reason; None for a run that reached its stop time (or stopped on an error)."""
    end = summary.get("ended_by")
    if not end:
        return None
    reached = "" if end["time"] is None else f" at t={end['time']:g}"
    return (f"ended by component '{end['component']}'{reached} (fmi2Terminated), judged over "
            f"{summary['start']:g} .. {end['results_end']:g} s")


def final_row(columns: list[str], component: str, values: dict[str, Any]) -> tuple[float, ...]:
    """The results' last row when `component` ended the run past the last complete point: its
    recorded variables ("comp.var" columns) from `values` (by variable name, read at the time it
    reached), NaN for every other component's, which has no value at that time."""
    prefix = f"{component}."
    return tuple(float(values.get(c[len(prefix):], math.nan)) if c.startswith(prefix) else math.nan
                 for c in columns)
