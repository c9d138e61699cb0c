"""Before any point runs: every parameter a spec sets names a parameter of its graph, with a value
of that parameter's type. Otherwise a typo ran every point into the same error row and then
broke the figures on the missing column with a traceback."""

from __future__ import annotations

from pathlib import Path

from encdyn import backends, numeric
from encdyn.errors import UserError
from encdyn.graph import Graph, load_graph
from encdyn.metrics import COUNTERS
from encdyn.modeldesc import convert_value, variables_of
from encdyn.sweep.functions import BUNDLED
from encdyn.sweep.grid import Point
from encdyn.sweep.spec import DEFAULT_POINT_FUNCTION, SweepSpec

# The point functions that pass a point's parameters to the graph's FMUs; another point function
# gives its parameters its own meaning, so its points are not checked here.
FMU_POINT_FUNCTIONS = BUNDLED
VIRTUAL_NU = "nu"  # comp.nu sets comp.rhoPrime = nu + rho (grid.overrides)


def check_parameters(spec: SweepSpec, points: list[Point]) -> None:
    """Raise a UserError naming the spec, the parameter and what was expected."""
    graphs: dict[str, Graph] = {}
    seen: set[tuple[str, str, str]] = set()
    for p in points:
        if (p.function or spec.point_function) not in FMU_POINT_FUNCTIONS:
            continue
        if p.graph not in graphs:
            graphs[p.graph] = load_graph(Path(p.graph))
            _check_stop_time(spec, graphs[p.graph])
            if (p.function or spec.point_function) == DEFAULT_POINT_FUNCTION:
                _check_outputs(spec, graphs[p.graph])
        for name, value in p.params.items():
            if (p.graph, name, repr(value)) not in seen:
                seen.add((p.graph, name, repr(value)))
                _check(spec, graphs[p.graph], name, value)


def _check_stop_time(spec: SweepSpec, g: Graph) -> None:
    """The spec's stop time with the graph's start and step: too many steps, or steps below the
    float spacing of the times, fail every point alike, so they are refused before the first."""
    if spec.stop_time is not None and spec.step_from is None:
        numeric.steps(g.start, spec.stop_time, g.step,
                      f"{spec.path}: key 'stop_time' = {spec.stop_time:g} with {g.name}: $.experiment")


def _check_outputs(spec: SweepSpec, g: Graph) -> None:
    """A metric's var and a continuation's carried outputs are read from the run's recorded
    series: otherwise every point failed with a bare KeyError."""
    recorded = {str(r) for r in g.record}
    recorded |= {f"{name}.{c}" for name, comp in g.components.items() for c in COUNTERS
                 if c in variables_of(comp.md)}  # point.point_graph records these too
    wanted = [(f"metrics.{m.name}.var", m.var) for m in spec.metrics]
    if spec.continuation is not None:
        wanted += [(f"continuation.carry.{k}", v) for k, v in spec.continuation.carry.items()]
    for key, var in wanted:
        if var not in recorded:
            raise UserError(f"{spec.path}: key '{key}': expected a variable {g.name} records "
                            f"({', '.join(sorted(recorded))}), got '{var}'")


def _check(spec: SweepSpec, g: Graph, name: str, value: object) -> None:
    where = f"{spec.path}: parameter '{name}'"
    comp_name, _, pname = name.partition(".")
    comp = g.components.get(comp_name)
    if comp is None:
        raise UserError(f"{where}: no component '{comp_name}' in {g.name} "
                        f"(components: {', '.join(g.components)})")
    variables = variables_of(comp.md)
    params = [n for n, v in variables.items() if v.causality == "parameter"]
    if pname == VIRTUAL_NU and "rhoPrime" in params:
        if isinstance(value, bool) or not isinstance(value, int | float) or value != int(value):
            raise UserError(f"{where}: nu = rho' - rho is an integer, got {value!r}")
        return
    v = variables.get(pname)
    if v is None or v.causality != "parameter":
        raise UserError(f"{where}: '{pname}' is not a parameter of component '{comp_name}' "
                        f"({comp.md.modelName} has: {', '.join(params) or 'none'})")
    typed = convert_value(v, value, where, from_text=True)
    if pname == backends.CIPHER_PARAMETER and v.type == "String":
        backends.check(typed, where)
