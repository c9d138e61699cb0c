"""System graphs: load an SSP-like JSON graph and validate all of it before anything runs.

Every problem is a UserError whose message names the file, the JSON path (`$.connections[2].to`)
and what was expected. The format is documented in docs/graph.md; the JSON Schema ships in
orchestrator/schemas/graph.schema.json.
"""

from __future__ import annotations

import copy
import json
import math
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from encdyn import backends, limits
from encdyn.distributed.address import parse_address
from encdyn.errors import QUOTE_LIMIT, UserError
from encdyn.modeldesc import (
    article,
    check_binary,
    convert_value,
    describe_fmu,
    feedthrough,
    start_value,
    variables_of,
)

if TYPE_CHECKING:  # fmpy and jsonschema are imported where used: `encdyn --help` needs neither
    import jsonschema
    from fmpy.model_description import ModelDescription, ModelVariable

ALGORITHMS = ("jacobi", "gauss-seidel")
ENGINES = ("local", "mosaik")  # the in-process master, or each component a mosaik simulator process
SAMPLE_TIME = "Ts"  # the parameter of the sampled models (docs/fmu_contract.md)
EXCHANGED_TYPES = ("Real", "Integer", "Boolean", "Enumeration")  # what connections and records carry
LIMB_BYTES = 4  # a ciphertext limb is an fmi2Integer
FILE_SUFFIX = "File"  # a String parameter named *File is a path, relative to the graph file (keyFile)
_ELEMENT = re.compile(r"^(.+)\[([1-9][0-9]*)\]$")


@dataclass(frozen=True)
class VarRef:
    comp: str
    var: str

    def __str__(self) -> str:
        return f"{self.comp}.{self.var}"

    @staticmethod
    def parse(text: str) -> VarRef:
        comp, _, var = text.partition(".")
        return VarRef(comp, var)


@dataclass(frozen=True)
class Connection:
    """src -> dst; with `limbs` > 0 both are ciphertexts and every limb name[i] is connected."""

    src: VarRef
    dst: VarRef
    limbs: int = 0


@dataclass(frozen=True)
class ScalarLink:
    """One FMU variable into another: what a connection means to a master."""

    src: VarRef
    dst: VarRef
    src_vr: int
    dst_vr: int


@dataclass(frozen=True)
class Ciphertext:
    """A ciphertext variable of an FMU: the Integer variables name[1]..name[n] holding its packed
    limb array (header and value limbs, docs/graph.md)."""

    name: str
    causality: str
    limbs: tuple[ModelVariable, ...]  # limbs[i - 1] is name[i]


@dataclass
class Component:
    name: str
    fmu: Path
    md: ModelDescription
    parameters: dict[str, Any]  # values set on the FMU (graph values and overrides), typed
    ciphertexts: dict[str, Ciphertext] = field(default_factory=dict)

    def variable(self, name: str) -> ModelVariable:
        return variables_of(self.md)[name]

    def resolved_parameters(self) -> dict[str, Any]:
        """Every parameter of the FMU with the value this run uses (defaults filled in)."""
        out = {}
        for v in self.md.modelVariables:
            if v.causality == "parameter":
                out[v.name] = self.parameters.get(v.name, start_value(v))
        return out


@dataclass
class Graph:
    source: Path | None
    base_dir: Path
    components: dict[str, Component]
    connections: list[Connection]
    start: float
    stop: float
    step: float
    algorithm: str
    order: list[str]  # Gauss-Seidel step order (also the initialization order), resolved
    record: list[VarRef]
    reference: dict[str, Any] | None
    criteria: dict[str, float]
    data: dict[str, Any] = field(repr=False)  # the JSON with overrides and algorithm applied

    @property
    def name(self) -> str:
        return str(self.source) if self.source else "<graph>"

    @property
    def engine(self) -> str:
        return str(self.data["experiment"].get("engine", "local"))

    def n_steps(self) -> int:
        return round((self.stop - self.start) / self.step)

    def times(self) -> list[float]:
        return [self.start + k * self.step for k in range(self.n_steps() + 1)]

    def scalar_links(self) -> list[ScalarLink]:
        return [link for c in self.connections for link in expand_connection(self.components, c)]

    def ciphertext_bytes_per_step(self) -> int:
        """Bytes of ciphertext limbs crossing FMU boundaries in one macro step (every connection
        moves its value once per step, whatever the algorithm)."""
        return LIMB_BYTES * sum(c.limbs for c in self.connections)


def expand_connection(components: dict[str, Component], c: Connection) -> list[ScalarLink]:
    """A connection as the scalar variables it moves: one link, or one per ciphertext limb."""
    src, dst = components[c.src.comp], components[c.dst.comp]
    if not c.limbs:
        return [ScalarLink(c.src, c.dst, src.variable(c.src.var).valueReference,
                           dst.variable(c.dst.var).valueReference)]
    pairs = zip(src.ciphertexts[c.src.var].limbs, dst.ciphertexts[c.dst.var].limbs, strict=True)
    return [ScalarLink(VarRef(c.src.comp, a.name), VarRef(c.dst.comp, b.name), a.valueReference,
                       b.valueReference) for a, b in pairs]


def ciphertexts_of(md: ModelDescription) -> dict[str, Ciphertext]:
    """The Integer arrays name[1]..name[n] of one causality, complete, as ciphertext variables."""
    found: dict[str, dict[int, ModelVariable]] = {}
    for v in md.modelVariables:
        m = _ELEMENT.match(v.name)
        if m and v.type == "Integer":
            found.setdefault(m.group(1), {})[int(m.group(2))] = v
    out = {}
    for name, elements in found.items():
        limbs = tuple(elements.get(i) for i in range(1, len(elements) + 1))
        if all(limbs) and len({v.causality for v in elements.values()}) == 1 and name not in variables_of(md):
            out[name] = Ciphertext(name, limbs[0].causality, limbs)  # type: ignore[union-attr, arg-type]
    return out


def limb_of(ciphertexts: dict[str, Ciphertext], var: str) -> tuple[Ciphertext, int] | None:
    """(ciphertext, 1-based index) when `var` is one limb of one of these ciphertext variables."""
    m = _ELEMENT.match(var)
    ct = ciphertexts.get(m.group(1)) if m else None
    return (ct, int(m.group(2))) if ct and m else None


def variable_names(comp_md: ModelDescription) -> list[str]:
    """An FMU's variable names with each ciphertext as one entry, name[1..n]."""
    cts = ciphertexts_of(comp_md)
    out = []
    for v in comp_md.modelVariables:
        limb = limb_of(cts, v.name)
        if limb is None:
            out.append(v.name)
        elif limb[1] == 1:
            out.append(f"{limb[0].name}[1..{len(limb[0].limbs)}]")
    return out


def schema() -> dict[str, Any]:
    return json.loads(resources.files("encdyn").joinpath("schemas/graph.schema.json").read_text())


def _jsonpath(parts: Any) -> str:
    out = "$"
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else f".{p}"
    return out


def _schema_message(err: jsonschema.ValidationError) -> str:
    path = _jsonpath(err.absolute_path)
    v = err.validator
    if v == "required":
        missing = err.message.split("'")[1]
        return f"{path}: missing field '{missing}'"
    if v == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        unknown = sorted(set(err.instance) - set(allowed))
        return f"{path}: unknown field '{unknown[0]}' (expected one of: {', '.join(allowed)})"
    if v == "type":
        return f"{path}: expected {err.validator_value}, got {_shown(err.instance)}"
    if v == "enum":
        allowed = ", ".join(map(str, err.validator_value))
        return f"{path}: expected one of {allowed}, got {_shown(err.instance)}"
    if v == "exclusiveMinimum":
        return f"{path}: expected a number > {err.validator_value}, got {_shown(err.instance)}"
    if v == "pattern":
        what = "HOST:PORT or unix:/PATH" if list(err.absolute_path)[-1:] == ["at"] else _PATTERNS.get(
            err.validator_value, f"text matching {err.validator_value}")
        return f"{path}: expected {what}, got {_shown(err.instance)}"
    return f"{path}: {_cut(err.message)}"


_PATTERNS = {  # what the schema's patterns mean, in words
    r"^[A-Za-z_][A-Za-z0-9_]*\.[^.\s][^\s]*$": "'component.variable'",
    r"^[A-Za-z_][A-Za-z0-9_]*$": "a name of letters, digits and '_' (not starting with a digit)",
}


def _shown(value: Any) -> str:
    """A JSON value in a message, cut to a bounded length (a 500k-entry list is not echoed)."""
    return _cut(json.dumps(value))


def _cut(text: str) -> str:
    return text if len(text) <= QUOTE_LIMIT else f"{text[:QUOTE_LIMIT]}... ({len(text)} characters)"


def _first_schema_error(data: dict[str, Any]) -> str | None:
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema())
    errors = sorted(validator.iter_errors(data), key=lambda e: list(map(str, e.absolute_path)))
    if not errors:
        return None
    err = errors[0]
    if err.validator == "oneOf" and err.context:
        # A reference is either a model or a graph: report against the branch the user meant.
        branch = 1 if isinstance(err.instance, dict) and "graph" in err.instance else 0
        sub = [e for e in err.context if e.schema_path[0] == branch]
        if sub:
            return _schema_message(sub[0])
    return _schema_message(err)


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
        msg = _first_schema_error(self.data)
        if msg:
            raise UserError(f"{self.name}: {msg}")
        if algorithm is not None:
            if algorithm not in ALGORITHMS:
                raise UserError(f"--algorithm: expected one of {', '.join(ALGORITHMS)}, got '{algorithm}'")
            self.data["experiment"]["algorithm"] = algorithm
        comps = self._components()
        self._apply_overrides(comps, overrides)
        self._check_backends(comps, overrides)
        conns = self._connections(comps)
        exp = self.data["experiment"]
        start, stop, step = float(exp.get("start", 0.0)), float(exp["stop"]), float(exp["step"])
        for key, value in (("start", start), ("stop", stop), ("step", step)):
            if not math.isfinite(value):
                raise self.fail(f"$.experiment.{key}", f"expected a finite number, got {value}")
        if stop <= start:
            raise self.fail("$.experiment.stop", f"expected a stop time > start ({start}), got {stop}")
        if step > stop - start:
            raise self.fail("$.experiment.step", f"step {step:.6g} is longer than the run (stop - start = "
                            f"{stop - start:.6g}): expected a step that divides it")
        n = (stop - start) / step
        limits.at_most("STEPS", n, f"{self.name}: $.experiment: communication steps (stop - start)/step")
        if abs(n - round(n)) > 1e-9 * max(1.0, n):
            raise self.fail("$.experiment.step", f"expected a step that divides stop - start, got {step}")
        self._check_sample_times(comps, step)
        algo = exp.get("algorithm", "jacobi")
        order = self._order(comps, conns, algo)
        record = self._varrefs(comps, self.data["record"], "$.record")
        reference = self._reference(comps, record)
        if exp.get("engine") == "mosaik":  # the sites must step as the graph's order says
            from encdyn.distributed.placement import sites_of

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
            if isinstance(value, int | float) and not math.isfinite(value):
                raise self.fail(f"$.criteria.{key}", f"expected a finite number, got {value}")
        return out

    def _components(self) -> dict[str, Component]:
        comps = {}
        for name, spec in self.data["components"].items():
            where = f"{self.name}: $.components.{name}.fmu"
            if "at" in spec:  # before anything connects to it or starts a simulator
                parse_address(spec["at"], f"{self.name}: $.components.{name}.at")
            if "model" in spec:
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
            if "at" not in spec:  # a serve elsewhere runs it on its own platform
                check_binary(path, md, where)
            comp = Component(name=name, fmu=path, md=md, parameters={}, ciphertexts=ciphertexts_of(md))
            base = None if "model" in spec else self.base  # a served model's files are the serve's
            for pname, value in spec.get("parameters", {}).items():
                ppath = f"$.components.{name}.parameters.{pname}"
                typed = self._parameter_value(comp, pname, value, ppath)
                comp.parameters[pname] = as_path(pname, typed, base)
            self._finite_defaults(comp, where)
            comps[name] = comp
        self._once_per_process(comps)
        return comps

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

        md = describe_served(spec["at"], spec["model"], f"{self.name}: {where}.model")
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
            params = sorted(n for n, x in variables.items() if x.causality == "parameter")
            raise self.fail(where, f"'{pname}' is not a variable of {comp.md.modelName} "
                            f"(its parameters: {', '.join(params) or 'none'})")
        if v.causality != "parameter":
            raise self.fail(where, f"'{pname}' of {comp.md.modelName} is {article(v.causality)} "
                            "(expected a parameter)")
        return convert_value(v, value, f"{self.name}: {where}")

    def _apply_overrides(self, comps: dict[str, Component], overrides: dict[str, Any]) -> None:
        for key, value in overrides.items():
            ref = VarRef.parse(key)
            where = f"--set {key}"
            if not ref.var:
                raise UserError(f"{where}: expected COMP.PARAM (a component and one of its parameters)")
            if ref.comp not in comps:
                raise UserError(f"{where}: no component '{ref.comp}' in {self.name} "
                                f"(components: {', '.join(comps)}; expected COMP.PARAM=VALUE)")
            comp = comps[ref.comp]
            v = variables_of(comp.md).get(ref.var)
            if v is None or v.causality != "parameter":
                what = "not a variable" if v is None else f"{article(v.causality)}"
                raise UserError(f"{where}: '{ref.var}' of component '{ref.comp}' is {what} "
                                "(expected a parameter)")
            served = "model" in self.data["components"][ref.comp]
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
                    f"({comp.md.modelName} has: {', '.join(variable_names(comp.md))})")
            raise self.fail(where, what)
        return ref, v

    def _varrefs(self, comps: dict[str, Component], texts: list[str], where: str) -> list[VarRef]:
        out = []
        for i, t in enumerate(texts):
            ref, v = self._varref(comps, t, f"{where}[{i}]")
            if v.type not in EXCHANGED_TYPES:
                raise self.fail(f"{where}[{i}]", f"'{ref}' is {article(v.type)} (expected a Real, Integer, "
                                "Boolean or Enumeration variable)")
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
            if scaus != "output":
                raise self.fail(where + ".from", f"'{src}' is {article(scaus)} (expected an output)")
            if dcaus != "input":
                raise self.fail(where + ".to", f"'{dst}' is {article(dcaus)} (expected an input)")
            if stype not in EXCHANGED_TYPES:
                raise self.fail(where + ".from", f"'{src}' is {article(stype)} (expected a Real, Integer, "
                                "Boolean or Enumeration variable)")
            if sn != dn:
                raise self.fail(where, _mismatch(src, sn, stype, dst, dn, dtype))
            if stype != dtype:
                raise self.fail(where, f"'{src}' is {stype} but '{dst}' is {dtype} "
                                "(expected the same type on both ends)")
            conn = Connection(src, dst, sn)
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
        return conns + self._whole_ciphertexts(comps, limbs)

    def _whole_ciphertexts(self, comps: dict[str, Component],
                           limbs: dict[int, Connection]) -> list[Connection]:
        """Connections given limb by limb must connect every limb of one ciphertext to the same
        limb of another (what an SSP file, which has no arrays, holds): they become one connection."""
        groups: dict[tuple[VarRef, VarRef], list[int]] = {}
        for i, c in limbs.items():
            s = limb_of(comps[c.src.comp].ciphertexts, c.src.var)
            d = limb_of(comps[c.dst.comp].ciphertexts, c.dst.var)
            whole = (VarRef(c.src.comp, s[0].name) if s else c.src,
                     VarRef(c.dst.comp, d[0].name) if d else c.dst)
            if not (s and d and s[1] == d[1] and len(s[0].limbs) == len(d[0].limbs)):
                raise self.fail(f"$.connections[{i}]", _partial(c, whole, s, d))
            groups.setdefault(whole, []).append(i)
        out = []
        for (src, dst), where in groups.items():
            n = len(comps[src.comp].ciphertexts[src.var].limbs)
            if len(where) != n:
                raise self.fail(f"$.connections[{where[0]}]", f"'{src}' -> '{dst}' is connected in "
                                f"{len(where)} of its {n} limbs (expected every limb, best as one "
                                f"connection: \"from\": \"{src}\", \"to\": \"{dst}\")")
            out.append(Connection(src, dst, n))
        return out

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


def is_file_parameter(pname: str, value: Any) -> bool:
    """A String parameter named *File (or "comp.*File") with a path in it."""
    return pname.endswith(FILE_SUFFIX) and isinstance(value, str) and bool(value)


def as_path(pname: str, value: Any, base: Path | None) -> Any:
    """A String parameter named *File is a path: made absolute against base (the graph's folder,
    or the working directory for --set), since the FMU does not run where the graph is. With no
    base (a model served from a serve's own directory) it stays as written: a relative path names
    a file in that directory, found by the serve (encdyn.distributed.fmusim)."""
    if base is not None and is_file_parameter(pname, value):
        return str((base / value).resolve())
    return value


def _describe(ref: VarRef, limbs: int, kind: str) -> str:
    return f"'{ref}' is a ciphertext of {limbs} Integer limbs" if limbs else f"'{ref}' is {article(kind)}"


def _mismatch(src: VarRef, sn: int, stype: str, dst: VarRef, dn: int, dtype: str) -> str:
    if sn and dn:
        return (f"'{src}' is a ciphertext of {sn} Integer limbs but '{dst}' one of {dn} (expected "
                "ciphertexts of the same length: the FMUs were built for different key sizes)")
    return (f"{_describe(src, sn, stype)} but {_describe(dst, dn, dtype)} (expected a ciphertext on "
            "both ends or on neither)")


def _partial(c: Connection, whole: tuple[VarRef, VarRef], s: tuple[Ciphertext, int] | None,
             d: tuple[Ciphertext, int] | None) -> str:
    """Why a connection of single limbs is not part of a whole ciphertext connection."""
    head = f"'{c.src}' -> '{c.dst}'"
    if not (s and d):
        return (f"{head} connects one limb of a ciphertext ('{whole[0] if s else whole[1]}') with a scalar "
                "(expected ciphertext to ciphertext, every limb: \"from\": \"comp.name\" without [i])")
    if len(s[0].limbs) != len(d[0].limbs):
        return (f"{head}: '{whole[0]}' is a ciphertext of {len(s[0].limbs)} Integer limbs but '{whole[1]}' "
                f"one of {len(d[0].limbs)} (expected ciphertexts of the same length)")
    return f"{head} connects limb {s[1]} to limb {d[1]} (expected each limb to the same limb)"


def dependency_order(names: list[str], conns: list[Connection]) -> list[str]:
    """Producers before consumers. A cycle is broken at the remaining component with the fewest
    connections from components not yet placed (ties: declaration order), so in the
    teleoperation loop both plants (one input each) come before the controller (six)."""
    order: list[str] = []
    while len(order) < len(names):
        placed = set(order)
        waiting = {n: sum(1 for c in conns if c.dst.comp == n and c.src.comp not in placed | {n})
                   for n in names if n not in placed}
        order.append(min(waiting, key=lambda n: (waiting[n], names.index(n))))
    return order


def feedthrough_cycle(comps: dict[str, Component], conns: list[ScalarLink]) -> list[str] | None:
    """A cycle of variables through connections and direct feedthrough, named, or None."""
    edges: dict[str, set[str]] = {}
    for c in conns:
        edges.setdefault(str(c.src), set()).add(str(c.dst))
    for name, comp in comps.items():
        for out, ins in feedthrough(comp.md).items():
            for i in ins:
                edges.setdefault(f"{name}.{i}", set()).add(f"{name}.{out}")
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt):], nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None
