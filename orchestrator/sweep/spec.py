"""Sweep specifications (TOML or JSON): loading and validation.

Every error names the file, the key and what was expected, and is a UserError (exit 2).
The format is documented in docs/sweeps.md; `SweepSpec` is the validated form.
"""

from __future__ import annotations

import difflib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from encdyn import limits, numeric
from encdyn.errors import UserError
from encdyn.graph.model import ALGORITHMS, ENGINES
from encdyn.sweep import functions
from encdyn.sweep.replicate import Replication
from encdyn.sweep.table import RESULT_COLUMNS

METRIC_OPS = ("maxabs", "rms", "final", "amplitude")
_TOP_KEYS = {
    "name", "description", "graph", "algorithm", "timeout", "repeats", "grid", "fixed",
    "criteria", "stop_time", "stop_periods", "step_from", "points", "continuation", "metrics",
    "save_series", "plot", "labels",
    "point_function", "replicate", "engine", "whole_steps",
}
_REPLICATE_KEYS = {"param", "seeds", "first", "level"}
MAX_SEEDS = 1000  # a user-controlled size: bounded before any point runs
_CRITERIA_KEYS = {"error_percent", "cycle_time_us"}
_PLOT_KEYS = {"kind", "x", "y", "degree", "terms", "lines", "title", "log_x", "log_y", "vars", "where",
              "name", "labels"}
PLOT_KINDS = ("map", "curve", "series")
# Parameters a grid may vary besides component parameters ("comp.param").
SPECIAL_AXES = ("graph", "algorithm")


@dataclass(frozen=True)
class Variant:
    """One [[points]] entry: parameter values, and optionally its own graph, algorithm or point
    function. The grid is expanded for every entry."""

    params: dict[str, object] = field(default_factory=dict)
    graph: Path | None = None
    algorithm: str | None = None
    function: str | None = None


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
    """A figure: "map" (pass/fail and value maps over x and y), "curve" (column y against x, one
    line per combination of the other varying columns) or "series" (the saved time series
    `vars` of the points, filtered by `where`)."""

    kind: str
    x: str
    y: str
    name: str = ""
    vars: tuple[str, ...] = ()
    where: dict[str, tuple[str, ...]] = field(default_factory=dict)
    degree: int | None = None
    terms: int | None = None
    lines: tuple[str, ...] = ()
    title: str = ""
    log_x: bool = False
    log_y: bool = False
    # what a reader sees instead of raw values: "column=value" (or several, comma-separated) -> a
    # legend label ("" leaves the terms out); a bare column name -> its axis label
    labels: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class SweepSpec:
    path: Path
    name: str
    description: str
    graph: tuple[Path, ...]  # one or more base graphs (more = a grid axis)
    algorithm: tuple[str | None, ...]
    grid: dict[str, tuple[object, ...]]
    fixed: dict[str, object]
    points: tuple[Variant, ...]
    timeout: float
    repeats: int
    criteria: dict[str, float]
    stop_time: float | None
    step_from: str | None  # the communication step follows this parameter (e.g. Ts sweeps)
    stop_periods: tuple[str, float] | None  # (angular frequency parameter, periods): stop time
    continuation: Continuation | None
    metrics: tuple[Metric, ...]
    save_series: bool
    plots: tuple[PlotSpec, ...]
    point_function: str
    replicate: Replication | None = None  # seeds per cell, adaptive at the edge ([replicate])
    engine: str | None = None  # run every point on this engine ("local", "mosaik"); None: the graph's
    whole_steps: bool = False  # the stop time rounded to a whole number of steps (Ts sweeps)

    @property
    def params(self) -> list[str]:
        """Every parameter column, in table order."""
        cont = [self.continuation.param] if self.continuation else []
        variants = [k for v in self.points for k in v.params]
        seed = [self.replicate.param] if self.replicate else []
        return list(dict.fromkeys([*self.fixed, *variants, *self.grid, *cont, *seed]))

    @property
    def varied(self) -> dict[str, tuple[object, ...]]:
        """The grid axes, with the replicated seed as the last one."""
        seed = {self.replicate.param: self.replicate.values} if self.replicate else {}
        return {**self.grid, **seed}

    @property
    def axes(self) -> list[str]:
        """Columns that vary between points, in table order."""
        out = [a for a in SPECIAL_AXES
               if len({*getattr(self, a), *(getattr(v, a) for v in self.points if getattr(v, a))}) > 1]
        out += ["function"] if len({v.function for v in self.points}) > 1 else []
        out += list(dict.fromkeys(k for v in self.points for k in v.params if len(self.points) > 1))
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
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, "a finite number", value)
        x = numeric.finite(value, f"{self.path}: key '{key}'")
        if positive and x <= 0:
            raise self.fail(key, "a number > 0", value)
        return x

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
            limits.at_most("GRID_POINTS", num, f"{self.path}: {key}.num: values of one axis")
            if num == 1:
                return (value["start"],)
            vals = [start + (stop - start) * i / (num - 1) for i in range(num)]
            ints = False
        else:
            step = self.number(f"{key}.step", value["step"])
            if stop < start:
                raise self.fail(f"{key}.stop", f"a value >= start ({start:g})", value["stop"])
            count = math.floor((stop - start) / step + 1e-9) + 1
            limits.at_most("GRID_POINTS", count, f"{self.path}: {key}: values of one axis")
            vals = [start + i * step for i in range(count)]
        return tuple(round(v) if ints else round(v, 12) for v in vals)


def load(path: Path) -> SweepSpec:
    """Read and validate a sweep spec; relative graph paths are relative to the spec file."""
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: sweep spec not found")
    text = limits.text_file(path, "a sweep spec (TOML or JSON)")
    try:
        if path.suffix == ".toml":
            raw = tomllib.loads(text)
        elif path.suffix == ".json":
            raw = json.loads(text)
        else:
            raise UserError(f"{path}: expected a .toml or .json sweep spec")
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise UserError(f"{path}: not valid {path.suffix[1:].upper()}: {str(exc)[:200]}") from None
    except RecursionError:
        raise UserError(f"{path}: nested too deeply (at most {limits.limit('DEPTH')} levels)") from None
    except ValueError as exc:  # an integer of more digits than Python converts
        raise UserError(f"{path}: {str(exc)[:160]}") from None
    if not isinstance(raw, dict):
        raise UserError(f"{path}: expected a table (a JSON object) at the top level")
    limits.depth(raw, str(path))
    return parse(raw, path)


def _engine(c: _Checker, engine: object) -> str | None:
    if engine is not None and engine not in ENGINES:
        raise c.fail("engine", f"one of {', '.join(ENGINES)}", engine)
    return engine  # type: ignore[return-value]


def parse(raw: dict[str, Any], path: Path) -> SweepSpec:
    c = _Checker(path)
    c.table("(top level)", raw, _TOP_KEYS)
    if "graph" not in raw:
        raise c.fail("graph", "the base graph: a path, or a list of paths, relative to the spec")
    graphs_raw = raw["graph"] if isinstance(raw["graph"], list) else [raw["graph"]]
    graphs = [_graph(c, path, "graph" if len(graphs_raw) == 1 else f"graph[{i}]", g)
              for i, g in enumerate(graphs_raw)]
    algos_raw = raw.get("algorithm", [None])
    algos_raw = algos_raw if isinstance(algos_raw, list) else [algos_raw]
    for i, a in enumerate(algos_raw):
        if a is not None and a not in ALGORITHMS:
            raise c.fail("algorithm" if len(algos_raw) == 1 else f"algorithm[{i}]", f"one of {ALGORITHMS}", a)
    grid = {c.param_name(k, f"grid.{k}"): c.values(f"grid.{k}", v) for k, v in
            c.table("grid", raw.get("grid", {})).items()}
    fixed = {c.param_name(k, f"fixed.{k}"): c.scalar(f"fixed.{k}", v) for k, v in
             c.table("fixed", raw.get("fixed", {})).items()}
    points = tuple(_variant(c, path, i, v) for i, v in enumerate(_list(c, "points", raw.get("points", []))))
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
    stop_periods = None
    if "stop_periods" in raw:
        t = c.table("stop_periods", raw["stop_periods"], {"omega", "periods"})
        if "omega" not in t or "periods" not in t:
            raise c.fail("stop_periods", "a table { omega = 'comp.param', periods = N }")
        stop_periods = (c.param_name(c.string("stop_periods.omega", t["omega"]), "stop_periods.omega"),
                        c.number("stop_periods.periods", t["periods"]))
        if stop_time is not None:
            raise c.fail("stop_periods", "either stop_time or stop_periods, not both")
    if step_from is not None:
        c.param_name(c.string("step_from", step_from), "step_from")
    continuation = _continuation(c, raw["continuation"], grid, fixed) if "continuation" in raw else None
    metrics = tuple(_metric(c, k, v) for k, v in c.table("metrics", raw.get("metrics", {})).items())
    save_series = raw.get("save_series", False)
    if not isinstance(save_series, bool):
        raise c.fail("save_series", "true or false", save_series)
    whole_steps = raw.get("whole_steps", False)
    if not isinstance(whole_steps, bool):
        raise c.fail("whole_steps", "true or false", whole_steps)
    plots_raw = raw.get("plot", [])
    one = isinstance(plots_raw, dict)
    labels = _labels(c, "labels", raw.get("labels", {}))
    plots = tuple(_plot(c, "plot" if one else f"plot[{i}]", t, labels)
                  for i, t in enumerate([plots_raw] if one else _list(c, "plot", plots_raw)))
    spec = SweepSpec(
        path=path.resolve(),
        name=c.string("name", raw.get("name", path.stem)),
        description=str(raw.get("description", "")),
        graph=tuple(graphs),
        algorithm=tuple(algos_raw),
        grid=grid,
        fixed=fixed,
        points=points,
        timeout=numeric.seconds(raw.get("timeout", 120), f"{path}: key 'timeout'"),
        engine=_engine(c, raw.get("engine")),
        repeats=repeats,
        criteria=criteria,
        stop_time=None if stop_time is None else c.number("stop_time", stop_time),
        step_from=step_from,
        stop_periods=stop_periods,
        continuation=continuation,
        metrics=metrics,
        save_series=save_series,
        plots=plots,
        point_function=functions.check(
            c.string("point_function", raw.get("point_function", DEFAULT_POINT_FUNCTION)),
            f"{path}: key 'point_function'"),
        whole_steps=whole_steps,
        replicate=(_replicate(c, raw["replicate"], grid, fixed, points, continuation is not None)
                   if "replicate" in raw else None),
    )
    _plot_columns(c, spec, "plot" if one else "plot[{}]")
    _parameter_refs(c, spec)
    return spec


def _parameter_refs(c: _Checker, spec: SweepSpec) -> None:
    """step_from and stop_periods.omega read a point's parameter: step_from naming none was
    silently ignored (the graph's step), stop_periods.omega a KeyError traceback mid-sweep."""
    everywhere = [*spec.fixed, *spec.grid, *([spec.continuation.param] if spec.continuation else [])]
    if spec.step_from is not None and spec.step_from not in spec.params:
        raise c.fail("step_from", f"a parameter the spec sets ({', '.join(spec.params) or 'none'})",
                     spec.step_from)
    omega = spec.stop_periods[0] if spec.stop_periods else None
    if omega is not None and omega not in everywhere and not (
            spec.points and all(omega in v.params for v in spec.points)):
        raise c.fail("stop_periods.omega", "a parameter every point sets ([fixed], [grid], "
                     f"[continuation] or each [[points]] entry: {', '.join(spec.params) or 'none'})", omega)


DEFAULT_POINT_FUNCTION = functions.DEFAULT


def _plot_columns(c: _Checker, spec: SweepSpec, key: str) -> None:
    """A figure's axes and `where` filters name columns of the results table; a typo there
    surfaced only after every point had run, as a KeyError from the plotting code."""
    cont = spec.continuation
    known = [*spec.params, *SPECIAL_AXES, "function", "repeat", *(m.name for m in spec.metrics),
             *(["direction", *(f"end:{v}" for v in cont.carry.values())] if cont else []), *RESULT_COLUMNS]
    for i, plot in enumerate(spec.plots):
        axes = {"x": plot.x, "y": plot.y} if plot.kind != "series" else {}
        for name, column in [*axes.items(), *((f"where.{w}", w) for w in plot.where)]:
            if column not in known:
                # the typo may be in the grid instead ("duffing.lamda" there, "duffing.lambda" here)
                near = difflib.get_close_matches(column, known, 1)
                hint = f"; closest: '{near[0]}'" if near else ""
                raise c.fail(f"{key.format(i)}.{name}",
                             f"a column of the results table ({', '.join(known)}{hint})", column)


def _graph(c: _Checker, spec_path: Path, key: str, value: object) -> Path:
    gp = (spec_path.parent / c.string(key, value)).resolve()
    if not gp.is_file():
        raise c.fail(key, f"an existing graph file (looked for {gp})", value)
    return gp


def _list(c: _Checker, key: str, value: object) -> list[Any]:
    if not isinstance(value, list):
        raise c.fail(key, "a list", value)
    return value


def _variant(c: _Checker, spec_path: Path, i: int, raw: object) -> Variant:
    key = f"points[{i}]"
    t = c.table(key, raw)
    params = {c.param_name(k, f"{key}.{k}"): c.scalar(f"{key}.{k}", v) for k, v in t.items()
              if k not in ("graph", "algorithm", "point_function")}
    algo = t.get("algorithm")
    if algo is not None and algo not in ALGORITHMS:
        raise c.fail(f"{key}.algorithm", f"one of {ALGORITHMS}", algo)
    graph = _graph(c, spec_path, f"{key}.graph", t["graph"]) if "graph" in t else None
    function = (functions.check(c.string(f"{key}.point_function", t["point_function"]),
                                f"{spec_path}: key '{key}.point_function'")
                if "point_function" in t else None)
    return Variant(params, graph, algo, function)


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


def _count(c: _Checker, key: str, value: object, low: int, high: int) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= high:
        raise c.fail(key, f"an integer in [{low}, {high}]", value)
    return value


def _replicate(c: _Checker, raw: object, grid: dict[str, Any], fixed: dict[str, Any],
               points: tuple[Variant, ...], chained: bool) -> Replication:
    t = c.table("replicate", raw, _REPLICATE_KEYS)
    if "param" not in t or "seeds" not in t:
        raise c.fail("replicate", "a table { param = 'comp.seed', seeds = N } (first, level optional)")
    param = c.param_name(c.string("replicate.param", t["param"]), "replicate.param")
    if param in grid or param in fixed or any(param in v.params for v in points):
        raise c.fail("replicate.param", "a parameter the spec does not also set ([grid], [fixed], "
                     "[[points]])", param)
    seeds = _count(c, "replicate.seeds", t["seeds"], 1, MAX_SEEDS)
    first = _count(c, "replicate.first", t.get("first", seeds), 1, seeds)
    level = c.number("replicate.level", t.get("level", 0.8))
    if not level < 1:
        raise c.fail("replicate.level", "a pass probability in (0, 1)", t.get("level"))
    if chained and first < seeds:  # the edge wave would cut continuation chains apart
        raise c.fail("replicate.first", f"= seeds ({seeds}) in a spec with [continuation]", first)
    return Replication(param, seeds, first, level)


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


def _labels(c: _Checker, key: str, raw: object) -> dict[str, str]:
    out = {}
    for k, v in c.table(key, raw).items():
        terms = [t.partition("=") for t in k.split(",")] if "=" in k else []
        if not k.strip() or any(not col.strip() or not eq for col, eq, _ in terms):
            raise c.fail(f"{key}.{k}", "a column name, or 'column=value' terms separated by commas")
        if not isinstance(v, str):
            raise c.fail(f"{key}.{k}", "a string (the label)", v)
        out[", ".join(f"{col.strip()}={val.strip()}" for col, _, val in terms) if terms else k.strip()] = v
    return out


def _plot(c: _Checker, key: str, raw: object, labels: dict[str, str]) -> PlotSpec:
    t = c.table(key, raw, _PLOT_KEYS)
    kind = t.get("kind", "map")
    if kind not in PLOT_KINDS:
        raise c.fail(f"{key}.kind", f"one of {PLOT_KINDS}", kind)
    for axis in ("x", "y") if kind != "series" else ():
        if axis not in t:
            raise c.fail(f"{key}.{axis}", "the column on this axis")
    ints = {}
    for name in ("degree", "terms"):
        v = t.get(name)
        if v is not None and (not isinstance(v, int) or isinstance(v, bool) or v < 1):
            raise c.fail(f"{key}.{name}", "an integer >= 1", v)
        ints[name] = v
    lists = {}
    for name in ("lines", "vars"):
        v = t.get(name, [])
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise c.fail(f"{key}.{name}", "a list of strings", v)
        lists[name] = tuple(v)
    if kind == "series" and not lists["vars"]:
        raise c.fail(f"{key}.vars", "the recorded variables to draw ('comp.var')")
    where = {k: tuple(str(x) for x in c.values(f"{key}.where.{k}", v))
             for k, v in c.table(f"{key}.where", t.get("where", {})).items()}
    labels = {**labels, **_labels(c, f"{key}.labels", t.get("labels", {}))}
    return PlotSpec(kind=kind, x=str(t.get("x", "time")), y=str(t.get("y", "")),
                    name=str(t.get("name", kind)), where=where, labels=labels, title=str(t.get("title", "")),
                    log_x=bool(t.get("log_x", False)), log_y=bool(t.get("log_y", False)), **lists, **ints)
