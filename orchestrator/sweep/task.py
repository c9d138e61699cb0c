"""What a worker needs to run one point: plain, picklable data, built by the engine from the
spec and the point, and read by the point function (`module:function`, a PointTask -> row)."""

from __future__ import annotations

from dataclasses import dataclass, field

from encdyn.sweep.spec import Metric


@dataclass(frozen=True)
class PointTask:
    id: str
    function: str  # "module:function" of the point function
    graph: str  # path of the graph file
    algorithm: str | None
    overrides: dict[str, object]  # FMU parameter values, "comp.param" (carried end state included)
    criteria: dict[str, float] = field(default_factory=dict)
    stop_time: float | None = None
    step: object | None = None  # the step, from the spec's step_from parameter
    stop_periods: tuple[float, float] | None = None  # (omega, periods): whole forcing periods
    metrics: tuple[Metric, ...] = ()
    end_vars: tuple[str, ...] = ()  # recorded outputs whose final values the row carries
    series_path: str | None = None  # where to save the run's time series, if at all
    engine: str | None = None  # "local" or "mosaik" for every point; None: the graph's
    whole_steps: bool = False  # round the stop time to a whole number of steps
