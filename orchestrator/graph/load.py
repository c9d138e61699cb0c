"""Load a system graph (an SSP-like JSON file, docs/graph.md) and validate all of it before
anything runs.

Every problem is a UserError whose message names the file, the JSON path (`$.connections[2].to`)
and what was expected.
"""

from __future__ import annotations

import copy
import functools
import json
import math
import os
import stat
from pathlib import Path
from typing import TYPE_CHECKING, Any

from encdyn import backends, limits, numeric
from encdyn.distributed.address import parse_address
from encdyn.errors import UserError, cut, listed, quoted
from encdyn.graph.model import (
    ALGORITHMS,
    EXCHANGED_TYPES,
    SAMPLE_TIME,
    Component,
    Connection,
    Graph,
    VarRef,
    as_path,
    is_file_parameter,
)
from encdyn.graph.order import dependency_order, feedthrough_cycle
from encdyn.graph.schema import first_schema_error
from encdyn.graph.wiring import (
    binary_wire,
    ciphertexts_of,
    expand_connection,
    limb_of,
    mismatch,
    variable_names,
    whole_ciphertexts,
)
from encdyn.modeldesc import (
    article,
    check_binary,
    convert_value,
    describe_fmu,
    exchange_kind,
    start_value,
    variables_of,
)

if TYPE_CHECKING:  # fmpy is imported where used: `encdyn --help` does not need it
    from fmpy.model_description import ModelDescription, ModelVariable


class _DuplicateKey(Exception):
    pass


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKey(key)
        out[key] = value
    return out


def read_json(path: Path) -> dict[str, Any]:
    text = limits.text_file(path, "a graph JSON file")
    try:
        data = json.loads(text, object_pairs_hook=_unique_keys, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        raise UserError(f"{path}: line {exc.lineno} column {exc.colno}: invalid JSON: {exc.msg}") from exc
    except RecursionError:
        raise UserError(f"{path}: nested too deeply (at most {limits.limit('DEPTH')} levels)") from None
    except ValueError as exc:  # an integer of more digits than Python converts
        raise UserError(f"{path}: {str(exc)[:160]}") from None
    except _DuplicateKey as exc:
        raise UserError(f"{path}: duplicate key '{exc.args[0]}' in one JSON object (expected each key "
                        "once: JSON would keep only the last, e.g. one of two components)") from None
    if not isinstance(data, dict):
        raise UserError(f"{path}: $: expected a JSON object")
    limits.depth(data, str(path))
    return data


def _no_constant(name: str) -> float:
    """NaN and Infinity are no JSON: Python's reader accepts them, a graph does not."""
    raise ValueError(f"{name} is not a JSON number (expected a finite number)")


def load_graph(
    graph: Path | str | dict[str, Any],
    overrides: dict[str, Any] | None = None,
    algorithm: str | None = None,
    base_dir: Path | None = None,
    engine: str | None = None,
    name: str | None = None,
) -> Graph:
    """Load and fully validate a graph (a file, or a dict with FMU paths relative to base_dir);
    `algorithm` and `engine` override the experiment's; `name` is the file a dict came from,
    for messages."""
    if isinstance(graph, dict):
        source, data = None, copy.deepcopy(graph)
        base = Path(base_dir) if base_dir else Path.cwd()
    else:
        source = Path(graph)
        data = read_json(source)
        base = source.resolve().parent
    if engine is not None and isinstance(data.get("experiment"), dict):
        data["experiment"]["engine"] = engine
    return _Loader(source, base, data, name).load(overrides or {}, algorithm)


class _Loader:
    def __init__(self, source: Path | None, base: Path, data: dict[str, Any], name: str | None) -> None:
        self.source, self.base, self.data = source, base, data
        self.name = name or (str(source) if source else "<graph>")

    def fail(self, path: str, what: str) -> UserError:
        return UserError(f"{self.name}: {path}: {what}")

    def load(self, overrides: dict[str, Any], algorithm: str | None) -> Graph:
        if isinstance(self.data.get("components"), dict):  # before the schema: its cost grows with them
            limits.at_most("COMPONENTS", len(self.data["components"]), f"{self.name}: $.components: "
                           "number of components")
        msg = first_schema_error(self.data)
        if msg:
            raise UserError(f"{self.name}: {msg}")
        if algorithm is not None:
            if algorithm not in ALGORITHMS:
                raise UserError(f"--algorithm: expected one of {', '.join(ALGORITHMS)}, got '{algorithm}'")
            self.data["experiment"]["algorithm"] = algorithm
        comps = self._components()
        self._apply_overrides(comps, overrides)
        self._check_backends(comps, overrides)
        self._check_files(comps)
        conns = self._connections(comps)
        exp = self.data["experiment"]
        start, stop, step = (numeric.finite(exp.get(key, 0.0), f"{self.name}: $.experiment.{key}")
                             for key in ("start", "stop", "step"))
        numeric.steps(start, stop, step, f"{self.name}: $.experiment")
        self._check_sample_times(comps, step)
        algo = exp.get("algorithm", "jacobi")
        order = self._order(comps, conns, algo)
        record = self._varrefs(comps, self.data["record"], "$.record")
        reference = self._reference(comps, record)
        if exp.get("engine") == "mosaik":  # the sites must step as the graph's order says
            from encdyn.distributed.placement import sites_of  # not at import: placement imports the model

            sites_of(self.data, order, conns, algo, self.name)
        return Graph(
            source=self.source, base_dir=self.base, components=comps, connections=conns,
            start=start, stop=stop, step=step, algorithm=algo, order=order, record=record,
            reference=reference, criteria=self._criteria(), data=self.data,
        )

    @staticmethod
    def _finite_defaults(comp: Component, where: str) -> None:
        """A Real parameter the graph leaves at the FMU's start value needs a finite one: a start of
        1e999 reached the reference integration as inf and ended in scipy's traceback."""
        for pname, value in comp.resolved_parameters().items():
            if isinstance(value, float) and not math.isfinite(value) and pname not in comp.parameters:
                raise UserError(f"{where}: the model description of '{comp.fmu}' gives parameter "
                                f"'{pname}' the start value {value}, which is not a finite number "
                                f"(set $.components.{comp.name}.parameters.{pname} to a finite value)")

    def _criteria(self) -> dict[str, float]:
        out = dict(self.data["criteria"])
        for key, value in out.items():
            if isinstance(value, int | float) and not isinstance(value, bool):
                numeric.finite(value, f"{self.name}: $.criteria.{key}")
        return out

    def _components(self) -> dict[str, Component]:
        comps = {}
        for name, spec in self.data["components"].items():
            where = f"{self.name}: $.components.{name}.fmu"
            if "at" in spec:  # before anything connects to it or starts a simulator
                parse_address(spec["at"], f"{self.name}: $.components.{name}.at")
            if "mosaik" in spec:
                path, md = self._plain_simulator(name, spec)
            elif "model" in spec:
                path, md = self._served_model(name, spec)
            elif "fmu" in spec:
                path = (self.base / spec["fmu"]).resolve()
                md = describe_fmu(path, where)
            else:
                raise self.fail(f"$.components.{name}", "missing field 'fmu' (or 'model' with 'at': a model "
                                "of the encdyn serve there)")
            if md.coSimulation.needsExecutionTool:
                raise UserError(f"{where}: {md.modelName} ('{path}') needs an execution tool "
                                '(needsExecutionTool="true": it drives a simulator that must be '
                                "installed and started beside it), which EncDyn does not provide "
                                "(expected a standalone FMU, exported with its solver)")
            if "at" not in spec:  # a serve elsewhere runs it on its own platform (no binary here)
                check_binary(path, md, where)
            comp = Component(name=name, fmu=path, md=md, parameters={}, ciphertexts=ciphertexts_of(md))
            base = None if "at" in spec else self.base  # a placed component's files are its serve's
            for pname, value in spec.get("parameters", {}).items():
                ppath = f"$.components.{name}.parameters.{pname}"
                typed = self._parameter_value(comp, pname, value, ppath)
                comp.parameters[pname] = as_path(pname, typed, base)
            self._finite_defaults(comp, where)
            comps[name] = comp
        self._once_per_process(comps)
        return comps

    def _plain_simulator(self, name: str, spec: dict[str, Any]) -> tuple[Path, ModelDescription]:
        """An ordinary mosaik simulator at 'at' (encdyn.distributed.plain): its declared interface."""
        from encdyn.distributed.plain import plain_description

        where = f"$.components.{name}"
        if "fmu" in spec or "model" in spec:
            raise self.fail(where, "'mosaik' with 'fmu' or 'model' (expected one: an ordinary mosaik "
                            "simulator, an FMU, or a model of an encdyn serve)")
        if "at" not in spec:
            raise self.fail(where, "'mosaik' without 'at' (expected the address where the ordinary mosaik "
                            "simulator listens: python sim.py -r HOST:PORT)")
        if self.data["experiment"].get("engine") != "mosaik":
            raise self.fail(f"{where}.mosaik", "an ordinary mosaik simulator runs only on the mosaik engine "
                            "(expected experiment.engine \"mosaik\" or --engine mosaik)")
        if "site" in spec:
            raise self.fail(f"{where}.site", "an ordinary mosaik simulator is a site of its own (expected no "
                            "'site')")
        plain = spec["mosaik"]
        missing = [n for n in plain.get("outputs", []) if n not in plain.get("initial", {})]
        if missing:
            raise self.fail(f"{where}.mosaik.initial", f"no value for output '{missing[0]}' (expected each "
                            "output's value before the first step: mosaik's API has no initialization)")
        return Path(f"{plain['model']}.mosaik"), plain_description(name, spec)

    def _served_model(self, name: str, spec: dict[str, Any]) -> tuple[Path, ModelDescription]:
        """A model of a serve's FMU directory: its description comes from that serve."""
        where = f"$.components.{name}"
        if "fmu" in spec:
            raise self.fail(where, "both 'fmu' and 'model' (expected one: a file here, or a model of the "
                            "encdyn serve at 'at')")
        if "at" not in spec:
            raise self.fail(where, f"model '{spec['model']}' without 'at' (expected the address of the "
                            "encdyn serve whose directory has it)")
        if self.data["experiment"].get("engine") != "mosaik":
            raise self.fail(f"{where}.model", "a model of an encdyn serve runs only on the mosaik engine "
                            "(expected experiment.engine \"mosaik\" or --engine mosaik)")
        from encdyn.distributed.describe import describe_served

        md = describe_served(spec["at"], spec["model"], f"{self.name}: {where}.model",
                             self.data["experiment"], self.base)
        return Path(f"{spec['model']}.fmu"), md

    def _once_per_process(self, comps: dict[str, Component]) -> None:
        """An FMU flagged canBeInstantiatedOnlyOncePerProcess (one copy of it or several: the same
        GUID) cannot be two components of a run in one process. On the mosaik engine each
        site has a process of its own (a component without a site is one), unless two are placed
        at the same serve."""
        first: dict[tuple[str, str | None], str] = {}
        mosaik = self.data["experiment"].get("engine") == "mosaik"
        for name, comp in comps.items():
            if not comp.md.coSimulation.canBeInstantiatedOnlyOncePerProcess:
                continue
            spec = self.data["components"][name]
            at, site = spec.get("at"), spec.get("site")
            if mosaik and at is None and site is None:
                continue
            process = (f"at {at}" if at is not None else f"site {site}") if mosaik else None
            other = first.setdefault((comp.md.guid, process), name)
            if other != name:
                shared = (f"both would run in one process, the {'serve' if at else 'simulator of'} "
                          f"{process} (expected different addresses or sites)" if mosaik
                          else "a local run has one process (expected at most one component of such an "
                          'FMU, or experiment.engine "mosaik", which runs each in a process of its own)')
                raise self.fail(f"$.components.{name}.fmu", f"components '{other}' and '{name}' are both "
                                f"{comp.md.modelName}, which can be instantiated only once per process "
                                f'(canBeInstantiatedOnlyOncePerProcess="true"); {shared}')

    def _parameter_value(self, comp: Component, pname: str, value: Any, where: str) -> Any:
        variables = variables_of(comp.md)
        v = variables.get(pname)
        if v is None:
            raise self.fail(where, f"'{pname}' is not a variable of {comp.md.modelName} "
                            f"(its parameters: {listed(_parameters(comp))})")
        if v.causality != "parameter":
            raise self.fail(where, f"'{pname}' of {comp.md.modelName} is {article(v.causality)} "
                            "(expected a parameter)")
        return convert_value(v, value, f"{self.name}: {where}")

    def _apply_overrides(self, comps: dict[str, Component], overrides: dict[str, Any]) -> None:
        for key, value in overrides.items():
            ref = VarRef.parse(key)
            where = f"--set {cut(key)}"
            if not ref.var:
                raise UserError(f"{where}: expected COMP.PARAM (a component and one of its parameters)")
            if ref.comp not in comps:
                raise UserError(f"{where}: no component '{cut(ref.comp)}' in {self.name} "
                                f"(components: {', '.join(comps)}; expected COMP.PARAM=VALUE)")
            comp = comps[ref.comp]
            v = variables_of(comp.md).get(ref.var)
            if v is None or v.causality != "parameter":
                what = "not a variable" if v is None else f"{article(v.causality)}"
                raise UserError(f"{where}: '{cut(ref.var)}' of component '{ref.comp}' is {what} (expected "
                                f"a parameter of {comp.md.modelName}: {listed(_parameters(comp))})")
            served = "at" in self.data["components"][ref.comp]
            comp.parameters[ref.var] = as_path(ref.var, convert_value(v, value, where, from_text=True),
                                               None if served else Path.cwd())
            self.data["components"][ref.comp].setdefault("parameters", {})[ref.var] = comp.parameters[ref.var]

    def _check_backends(self, comps: dict[str, Component], overrides: dict[str, Any]) -> None:
        """Every backend a component would load, from the graph, --set or the FMU's own start
        value, is a bundled name or a library the user allowed (encdyn.backends)."""
        for name, comp in comps.items():
            v = variables_of(comp.md).get(backends.CIPHER_PARAMETER)
            if v is None or v.type != "String" or v.causality != "parameter":
                continue
            value = comp.resolved_parameters()[v.name]
            key = f"{name}.{v.name}"
            if key in overrides:
                where = f"--set {key}"
            elif v.name in self.data["components"][name].get("parameters", {}):
                where = f"{self.name}: $.components.{name}.parameters.{v.name}"
            else:
                where = f"{self.name}: $.components.{name}: the start value of {v.name} in {comp.fmu}"
            backends.check(str(value or ""), where)

    def _check_files(self, comps: dict[str, Component]) -> None:
        """A *File parameter that names something other than a regular file (a FIFO, a device, a
        directory) is refused: the FMU's open() of a FIFO blocked the run inside an FMI call."""
        for name, comp in comps.items():
            for pname, value in comp.parameters.items():
                if not (is_file_parameter(pname, value) and os.path.isabs(value)):
                    continue  # a served model's relative path is the serve's to find
                try:
                    mode = os.stat(value).st_mode
                except OSError:
                    continue  # a missing file is the FMU's to report, naming it
                if not stat.S_ISREG(mode):
                    raise self.fail(f"$.components.{name}.parameters.{pname}",
                                    f"{quoted(value)} is not a regular file (expected a file to read)")

    def _check_sample_times(self, comps: dict[str, Component], step: float) -> None:
        """A sampled model (a parameter Ts) needs a step that is a whole multiple of Ts: the native
        FMUs refuse another step only once running, FMUs exported by OpenModelica not at all."""
        for name, comp in comps.items():
            v = variables_of(comp.md).get(SAMPLE_TIME)
            if v is None or v.causality != "parameter" or v.type not in ("Real", "Integer"):
                continue
            ts = comp.parameters.get(SAMPLE_TIME, start_value(v))
            if ts is None:
                continue
            n = step / ts if ts > 0 else 0.0
            k = round(n) if math.isfinite(n) else 0
            if k < 1 or abs(step - k * ts) > 1e-9 * step:
                raise self.fail("$.experiment.step", f"component '{name}' ({comp.md.modelName}) samples "
                                f"at Ts = {ts:.15g}, so its communication step must be a whole multiple of "
                                f"Ts > 0 (tolerance 1e-9), got step {step:.15g}")

    def _varref(self, comps: dict[str, Component], text: str, where: str) -> tuple[VarRef, ModelVariable]:
        ref = VarRef.parse(text)
        comp = comps.get(ref.comp)
        if comp is None:
            raise self.fail(where, f"unknown component '{ref.comp}' (components: {', '.join(comps)})")
        v = variables_of(comp.md).get(ref.var)
        if v is None:
            ct = comp.ciphertexts.get(ref.var)
            what = (f"'{ref}' is a ciphertext of {len(ct.limbs)} Integer limbs (expected a scalar "
                    f"variable here, e.g. its limb '{ref}[1]')" if ct else
                    f"unknown variable '{ref.var}' of component '{ref.comp}' "
                    f"({comp.md.modelName} has: {listed(variable_names(comp.md))})")
            raise self.fail(where, what)
        return ref, v

    def _varrefs(self, comps: dict[str, Component], texts: list[str], where: str) -> list[VarRef]:
        out = []
        for i, t in enumerate(texts):
            ref, v = self._varref(comps, t, f"{where}[{i}]")
            if exchange_kind(v.type) not in EXCHANGED_TYPES:
                raise self.fail(f"{where}[{i}]", f"'{ref}' is {article(v.type)} (expected a Real, Integer, "
                                "Boolean or Enumeration variable, or FMI 3.0's Float64 or Int32)")
            out.append(ref)
        return out

    def _endpoint(self, comps: dict[str, Component], text: str, where: str) -> tuple[VarRef, str, str, int]:
        """(ref, type, causality, limbs): limbs > 0 for a whole ciphertext variable."""
        ref = VarRef.parse(text)
        ct = comps[ref.comp].ciphertexts.get(ref.var) if ref.comp in comps else None
        if ct is not None:
            return ref, "Integer", ct.causality, len(ct.limbs)
        ref, v = self._varref(comps, text, where)
        return ref, v.type, v.causality or "variable", 0

    def _connections(self, comps: dict[str, Component]) -> list[Connection]:
        conns, fed, limbs = [], {}, {}
        for i, c in enumerate(self.data.get("connections", [])):
            where = f"$.connections[{i}]"
            src, stype, scaus, sn = self._endpoint(comps, c["from"], where + ".from")
            dst, dtype, dcaus, dn = self._endpoint(comps, c["to"], where + ".to")
            initial = scaus == "calculatedParameter"  # moved once, at initialization
            if scaus not in ("output", "calculatedParameter"):
                raise self.fail(where + ".from", f"'{src}' is {article(scaus)} (expected an output, or a "
                                "calculated parameter into a parameter)")
            if dcaus != ("parameter" if initial else "input"):
                raise self.fail(where + ".to", f"'{dst}' is {article(dcaus)} (expected "
                                f"{'a parameter: from a calculated parameter' if initial else 'an input'})")
            if initial and dst.var in comps[dst.comp].parameters:
                raise self.fail(where + ".to", f"parameter '{dst}' is given a value in "
                                f"$.components.{dst.comp}.parameters and by this connection (expected one)")
            binary = "Binary" in (stype, dtype)
            if binary:
                binary_wire(comps, (src, stype, sn), (dst, dtype, dn), functools.partial(self.fail, where))
            elif exchange_kind(stype) not in EXCHANGED_TYPES:
                raise self.fail(where + ".from", f"'{src}' is {article(stype)} (expected a Real, Integer, "
                                "Boolean or Enumeration variable, FMI 3.0's Float64, Int32 or a Binary)")
            if sn != dn:
                raise self.fail(where, mismatch(src, sn, stype, dst, dn, dtype))
            if exchange_kind(stype) != exchange_kind(dtype):
                raise self.fail(where, f"'{src}' is {stype} but '{dst}' is {dtype} "
                                "(expected the same type on both ends)")
            conn = Connection(src, dst, sn, binary, initial)
            for link in expand_connection(comps, conn):
                if link.dst in fed:
                    raise self.fail(where + ".to", f"input '{link.dst}' is already fed by "
                                    f"$.connections[{fed[link.dst]}] (expected at most one connection "
                                    "into each input)")
                fed[link.dst] = i
            if not sn and (limb_of(comps[src.comp].ciphertexts, src.var)
                           or limb_of(comps[dst.comp].ciphertexts, dst.var)):
                limbs[i] = conn
            else:
                conns.append(conn)
        return conns + whole_ciphertexts(comps, limbs, self.fail)


    def _order(self, comps: dict[str, Component], conns: list[Connection], algo: str) -> list[str]:
        given = self.data["experiment"].get("order")
        if given is not None:
            if sorted(given) != sorted(comps):
                raise self.fail("$.experiment.order", f"expected each component exactly once "
                                f"({', '.join(comps)}), got {', '.join(given)}")
            order = list(given)
        else:
            order = dependency_order(list(comps), conns)
        if algo == "gauss-seidel":
            links = [link for c in conns for link in expand_connection(comps, c)]
            cycle = feedthrough_cycle(comps, links)
            if cycle:
                raise self.fail("$.experiment.algorithm", "Gauss-Seidel cannot order a direct-feedthrough "
                                f"cycle (an algebraic loop): {' -> '.join(cycle)}")
        return order

    def _reference(self, comps: dict[str, Component], record: list[VarRef]) -> dict[str, Any] | None:
        ref = self.data.get("reference")
        if ref is None:
            return None
        ref = copy.deepcopy(ref)
        for key in ref.get("map", {}):
            self._varref(comps, key, f"$.reference.map.{key}")
            if VarRef.parse(key) not in record:
                raise self.fail(f"$.reference.map.{key}", f"'{key}' is compared but not recorded "
                                "(expected it in $.record)")
        if "graph" in ref:
            path = (self.base / ref["graph"]).resolve()
            if not path.is_file():
                raise self.fail("$.reference.graph", f"reference graph '{path}' does not exist")
            if self.source is not None and path == self.source.resolve():
                raise self.fail("$.reference.graph", "a graph cannot be its own reference")
            ref["graph"] = path
        for role, comp in ref.get("components", {}).items():
            if comp not in comps:
                raise self.fail(f"$.reference.components.{role}", f"unknown component '{comp}'")
        for key, value in ref.get("parameters", {}).items():
            ref["parameters"][key] = self._reference_parameter(comps, key, value)
        return ref

    def _reference_parameter(self, comps: dict[str, Component], key: str, value: Any) -> Any:
        """A reference's own parameter names a parameter of a component (comp.name) or of some
        component (name): a misspelt one would otherwise be ignored and the truth be wrong. Its
        value is checked, and typed, as the FMU variable's type demands (as a component's)."""
        owner, _, pname = key.rpartition(".")
        where = f"$.reference.parameters.{key}"
        if owner and owner not in comps:
            raise self.fail(where, f"unknown component '{owner}' (components: {', '.join(comps)})")
        targets = [comps[owner]] if owner else list(comps.values())
        found = [v for c in targets if (v := variables_of(c.md).get(pname)) and v.causality == "parameter"]
        if not found:
            whose = f"of component '{owner}'" if owner else "of any component"
            raise self.fail(where, f"'{pname}' is not a parameter {whose} (expected 'comp.param' or "
                            "'param' naming an FMU parameter)")
        typed = [convert_value(v, value, f"{self.name}: {where}") for v in found]  # each must accept it
        return typed[0]


def _parameters(comp: Component) -> list[str]:
    return sorted(v.name for v in comp.md.modelVariables if v.causality == "parameter")
