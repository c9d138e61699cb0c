"""Sweep specifications (TOML or JSON): loading and validation.

Every error names the file, the key and what was expected, and is a UserError (exit 2).
The format is documented in docs/sweeps.md; `SweepSpec` is the validated form.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from orchestrator.errors import UserError

ALGORITHMS = ("jacobi", "gauss-seidel")
METRIC_OPS = ("maxabs", "rms", "final", "amplitude")
_TOP_KEYS = {
    "name", "description", "graph", "algorithm", "timeout", "repeats", "grid", "fixed",
    "criteria", "stop_time", "step_from", "continuation", "metrics", "save_series", "plot", "point_function",
}
_CRITERIA_KEYS = {"error_percent", "cycle_time_us"}
_PLOT_KEYS = {"x", "y", "degree", "terms", "lines", "title", "log_x", "log_y"}
# Parameters a grid may vary besides component parameters ("comp.param").
SPECIAL_AXES = ("graph", "algorithm")


@dataclass(frozen=True)
class Metric:
    name: str
    var: str  # a recorded output, "comp.var"
    op: str
    after: float  # fraction of the run from which the metric is taken (0 = whole run)


@dataclass(frozen=True)
class Continuation:
    param: str  # the parameter stepped along the chain, "comp.param"
    values: tuple[object, ...]
    carry: dict[str, str]  # parameter of the next run <- recorded output at the end of this run
    directions: tuple[str, ...]  # "up" (values in order) and/or "down" (reversed)


@dataclass(frozen=True)
class PlotSpec:
    x: str
    y: str
    degree: int | None = None
    terms: int | None = None
    lines: tuple[str, ...] = ()
    title: str = ""
    log_x: bool = False
    log_y: bool = False


@dataclass(frozen=True)
class SweepSpec:
    path: Path
    name: str
    description: str
    graph: tuple[Path, ...]  # one or more base graphs (more = a grid axis)
    algorithm: tuple[str | None, ...]
    grid: dict[str, tuple[object, ...]]
    fixed: dict[str, object]
    timeout: float
    repeats: int
    criteria: dict[str, float]
    stop_time: float | None
    step_from: str | None  # the communication step follows this parameter (e.g. Ts sweeps)
    continuation: Continuation | None
    metrics: tuple[Metric, ...]
    save_series: bool
    plot: PlotSpec | None
    point_function: str
    raw: dict[str, Any] = field(repr=False, default_factory=dict)

    @property
    def axes(self) -> list[str]:
        """Columns that vary between points, in table order."""
        out = [a for a in SPECIAL_AXES if len(getattr(self, a)) > 1]
        out += list(self.grid)
        if self.continuation is not None:
            out += ["direction", self.continuation.param]
        if self.repeats > 1:
            out.append("repeat")
        return out


class _Checker:
    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, key: str, expected: str, got: object = None) -> UserError:
        got_s = "" if got is None else f", got {got!r}"
        return UserError(f"{self.path}: key '{key}': expected {expected}{got_s}")

    def number(self, key: str, value: object, positive: bool = True) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise self.fail(key, "a finite number", value)
        if positive and value <= 0:
            raise self.fail(key, "a number > 0", value)
        return float(value)

    def string(self, key: str, value: object) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(key, "a non-empty string", value)
        return value

    def table(self, key: str, value: object, allowed: set[str] | None = None) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(key, "a table", value)
        if allowed is not None:
            unknown = sorted(set(value) - allowed)
            if unknown:
                raise self.fail(f"{key}.{unknown[0]}", f"one of {sorted(allowed)}")
        return value

    def param_name(self, name: str, where: str | None = None) -> str:
        comp, dot, pname = name.partition(".")
        if not dot or not comp or not pname:
            raise self.fail(where or name, "a parameter name 'component.parameter'", name)
        return name

    def scalar(self, key: str, value: object) -> object:
        if not isinstance(value, bool | int | float | str):
            raise self.fail(key, "a number, boolean or string", value)
        return value

    def values(self, key: str, value: object) -> tuple[object, ...]:
        """A list of values, or {start, stop, step} (stop included) or {start, stop, num}."""
        if isinstance(value, list):
            if not value:
                raise self.fail(key, "a non-empty list of values")
            return tuple(self.scalar(f"{key}[{i}]", v) for i, v in enumerate(value))
        if isinstance(value, dict):
            return self._range(key, value)
        raise self.fail(key, "a list of values or a table {start, stop, step} or {start, stop, num}", value)

    def _range(self, key: str, value: dict[str, Any]) -> tuple[object, ...]:
        self.table(key, value, {"start", "stop", "step", "num"})
        if "start" not in value or "stop" not in value or ("step" in value) == ("num" in value):
            raise self.fail(key, "a table with start, stop and exactly one of step or num")
        start = self.number(f"{key}.start", value["start"], positive=False)
        stop = self.number(f"{key}.stop", value["stop"], positive=False)
        ints = all(isinstance(value[k], int) for k in value)
        if "num" in value:
            num = value["num"]
            if not isinstance(num, int) or isinstance(num, bool) or num < 1:
                raise self.fail(f"{key}.num", "an integer >= 1", num)
            if num == 1:
                return (value["start"],)
            vals = [start + (stop - start) * i / (num - 1) for i in range(num)]
            ints = False
        else:
            step = self.number(f"{key}.step", value["step"])
            if stop < start:
                raise self.fail(f"{key}.stop", f"a value >= start ({start:g})", value["stop"])
            count = math.floor((stop - start) / step + 1e-9) + 1
            vals = [start + i * step for i in range(count)]
        return tuple(round(v) if ints else round(v, 12) for v in vals)


def load(path: Path) -> SweepSpec:
    """Read and validate a sweep spec; relative graph paths are relative to the spec file."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: sweep spec not found")
    text = path.read_text(encoding="utf-8")
    try:
        if path.suffix == ".toml":
            raw = tomllib.loads(text)
        elif path.suffix == ".json":
            raw = json.loads(text)
        else:
            raise UserError(f"{path}: expected a .toml or .json sweep spec")
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise UserError(f"{path}: not valid {path.suffix[1:].upper()}: {exc}") from None
    return parse(raw, path)


def parse(raw: dict[str, Any], path: Path) -> SweepSpec:
    c = _Checker(path)
    c.table("(top level)", raw, _TOP_KEYS)
    if "graph" not in raw:
        raise c.fail("graph", "the base graph: a path, or a list of paths, relative to the spec")
    graphs_raw = raw["graph"] if isinstance(raw["graph"], list) else [raw["graph"]]
    graphs = []
    for i, g in enumerate(graphs_raw):
        key = "graph" if len(graphs_raw) == 1 else f"graph[{i}]"
        gp = (path.parent / c.string(key, g)).resolve()
        if not gp.is_file():
            raise c.fail(key, f"an existing graph file (looked for {gp})", g)
        graphs.append(gp)
    algos_raw = raw.get("algorithm", [None])
    algos_raw = algos_raw if isinstance(algos_raw, list) else [algos_raw]
    for i, a in enumerate(algos_raw):
        if a is not None and a not in ALGORITHMS:
            raise c.fail("algorithm" if len(algos_raw) == 1 else f"algorithm[{i}]", f"one of {ALGORITHMS}", a)
    grid = {c.param_name(k, f"grid.{k}"): c.values(f"grid.{k}", v) for k, v in
            c.table("grid", raw.get("grid", {})).items()}
    fixed = {c.param_name(k, f"fixed.{k}"): c.scalar(f"fixed.{k}", v) for k, v in
             c.table("fixed", raw.get("fixed", {})).items()}
    both = sorted(set(grid) & set(fixed))
    if both:
        raise c.fail(f"fixed.{both[0]}", "a parameter not also in [grid]")
    criteria = {k: c.number(f"criteria.{k}", v) for k, v in
                c.table("criteria", raw.get("criteria", {}), _CRITERIA_KEYS).items()}
    repeats = raw.get("repeats", 1)
    if not isinstance(repeats, int) or isinstance(repeats, bool) or repeats < 1:
        raise c.fail("repeats", "an integer >= 1", repeats)
    stop_time = raw.get("stop_time")
    step_from = raw.get("step_from")
    if step_from is not None:
        c.param_name(c.string("step_from", step_from), "step_from")
    continuation = _continuation(c, raw["continuation"], grid, fixed) if "continuation" in raw else None
    metrics = tuple(_metric(c, k, v) for k, v in c.table("metrics", raw.get("metrics", {})).items())
    save_series = raw.get("save_series", False)
    if not isinstance(save_series, bool):
        raise c.fail("save_series", "true or false", save_series)
    plot = _plot(c, raw["plot"]) if "plot" in raw else None
    return SweepSpec(
        path=path.resolve(),
        name=c.string("name", raw.get("name", path.stem)),
        description=str(raw.get("description", "")),
        graph=tuple(graphs),
        algorithm=tuple(algos_raw),
        grid=grid,
        fixed=fixed,
        timeout=c.number("timeout", raw.get("timeout", 120)),
        repeats=repeats,
        criteria=criteria,
        stop_time=None if stop_time is None else c.number("stop_time", stop_time),
        step_from=step_from,
        continuation=continuation,
        metrics=metrics,
        save_series=save_series,
        plot=plot,
        point_function=c.string("point_function", raw.get("point_function", DEFAULT_POINT_FUNCTION)),
        raw=raw,
    )


DEFAULT_POINT_FUNCTION = "orchestrator.sweep.point:run_point"


def _continuation(c: _Checker, raw: object, grid: dict[str, Any], fixed: dict[str, Any]) -> Continuation:
    t = c.table("continuation", raw, {"param", "values", "carry", "directions"})
    for key in ("param", "values", "carry"):
        if key not in t:
            raise c.fail(f"continuation.{key}", "a value (param, values and carry are required)")
    param = c.param_name(c.string("continuation.param", t["param"]), "continuation.param")
    if param in grid or param in fixed:
        raise c.fail("continuation.param", "a parameter not also in [grid] or [fixed]", param)
    carry = {c.param_name(k, f"continuation.carry.{k}"):
             c.param_name(c.string(f"continuation.carry.{k}", v), f"continuation.carry.{k}")
             for k, v in c.table("continuation.carry", t["carry"]).items()}
    if not carry:
        raise c.fail("continuation.carry", "at least one 'param' = 'output' pair")
    dirs = t.get("directions", ["up"])
    if not isinstance(dirs, list) or not dirs or any(d not in ("up", "down") for d in dirs):
        raise c.fail("continuation.directions", "a list of 'up' and/or 'down'", dirs)
    return Continuation(param, c.values("continuation.values", t["values"]), carry, tuple(dirs))


def _metric(c: _Checker, name: str, raw: object) -> Metric:
    t = c.table(f"metrics.{name}", raw, {"var", "op", "after"})
    var = c.param_name(c.string(f"metrics.{name}.var", t.get("var")), f"metrics.{name}.var")
    op = t.get("op", "maxabs")
    if op not in METRIC_OPS:
        raise c.fail(f"metrics.{name}.op", f"one of {METRIC_OPS}", op)
    after = c.number(f"metrics.{name}.after", t.get("after", 0.0), positive=False)
    if not 0 <= after < 1:
        raise c.fail(f"metrics.{name}.after", "a fraction of the run in [0, 1)", after)
    return Metric(name, var, op, after)


def _plot(c: _Checker, raw: object) -> PlotSpec:
    t = c.table("plot", raw, _PLOT_KEYS)
    for key in ("x", "y"):
        if key not in t:
            raise c.fail(f"plot.{key}", "the column on this axis")
    ints = {}
    for key in ("degree", "terms"):
        v = t.get(key)
        if v is not None and (not isinstance(v, int) or isinstance(v, bool) or v < 1):
            raise c.fail(f"plot.{key}", "an integer >= 1", v)
        ints[key] = v
    lines = t.get("lines", [])
    if not isinstance(lines, list) or not all(isinstance(x, str) for x in lines):
        raise c.fail("plot.lines", "a list of line names", lines)
    return PlotSpec(x=c.string("plot.x", t["x"]), y=c.string("plot.y", t["y"]), lines=tuple(lines),
                    title=str(t.get("title", "")), log_x=bool(t.get("log_x", False)),
                    log_y=bool(t.get("log_y", False)), **ints)
