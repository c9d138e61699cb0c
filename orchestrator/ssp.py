"""SSP 1.0 interoperability: export a graph as an .ssp (SystemStructure.ssd, the FMUs under
resources/, parameter values as inline ParameterBindings), import an .ssp as a graph.

The exported SystemStructure.ssd is validated against the SSP 1.0 schema that FMPy ships
before anything is written. What SSP 1.0 has no element for (communication step, algorithm,
order, recorded variables, reference, criteria) travels in an ssc:Annotation of type
org.encdyn.graph as JSON, so a round trip reproduces the same run; other tools ignore it.
"""

from __future__ import annotations

import filecmp
import io
import json
import os
import shutil
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import fmpy
from fmpy.ssp.ssd import read_ssd
from lxml import etree

from encdyn import atomic, limits, paths
from encdyn.errors import UserError, quoted
from encdyn.graph import Graph, load_graph, scalar_links
from encdyn.modeldesc import description_xml, parse_text, variables_of

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
ANNOTATION = "org.encdyn.graph"
_ENCDYN_NS = "urn:encdyn:graph"
SCHEMA = Path(fmpy.__file__).parent / "ssp" / "schema" / "SystemStructureDescription.xsd"
_TYPES = ("Real", "Integer", "Boolean", "String")
_CONNECTOR_KINDS = ("input", "output", "parameter", "calculatedParameter")
DEFAULT_CRITERIA = {"error_percent": 100.0, "cycle_time_us": 1e6}


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def validate_ssd(root: etree._Element) -> None:
    schema = etree.XMLSchema(etree.parse(str(SCHEMA)))
    if not schema.validate(root):
        errors = "; ".join(f"line {e.line}: {e.message}" for e in schema.error_log)
        raise RuntimeError(f"exported SystemStructure.ssd is not valid SSP 1.0: {errors}")


def _unique_stem(stem: str, taken: set[str]) -> str:
    """stem, or stem_2, stem_3, ...: the first not taken (two FMU files of one name stay two)."""
    name, n = stem, 1
    while name in taken:
        n += 1
        name = f"{stem}_{n}"
    taken.add(name)
    return name


def _sources(g: Graph) -> dict[Path, str]:
    """One resources/<name>.fmu per distinct FMU file."""
    out: dict[Path, str] = {}
    taken: set[str] = set()
    for comp in g.components.values():
        if comp.fmu not in out:
            out[comp.fmu] = f"resources/{_unique_stem(comp.fmu.stem, taken)}.fmu"
    return out


def build_ssd(g: Graph, sources: dict[Path, str]) -> etree._Element:
    root = etree.Element(_q("ssd", "SystemStructureDescription"), nsmap=NS, version="1.0",
                         name=g.source.stem if g.source else "system")
    system = etree.SubElement(root, _q("ssd", "System"), name="system")
    elements = etree.SubElement(system, _q("ssd", "Elements"))
    connectors = _connector_names(g)
    for name, comp in g.components.items():
        el = etree.SubElement(elements, _q("ssd", "Component"), name=name, source=sources[comp.fmu],
                              type="application/x-fmu-sharedlibrary")
        variables = variables_of(comp.md)
        if connectors[name]:
            conns = etree.SubElement(el, _q("ssd", "Connectors"))
            for var in connectors[name]:
                v = variables[var]
                c = etree.SubElement(conns, _q("ssd", "Connector"), name=var, kind=v.causality)
                etree.SubElement(c, _q("ssc", v.type if v.type in _TYPES else "Integer"))
        if comp.parameters:
            _bindings(el, name, comp.parameters, variables)
    links = scalar_links(g)  # SSP 1.0 connects scalars: a ciphertext limb by limb
    conns_el = etree.SubElement(system, _q("ssd", "Connections")) if links else None
    for c in links:
        etree.SubElement(conns_el, _q("ssd", "Connection"), startElement=c.src.comp, startConnector=c.src.var,
                         endElement=c.dst.comp, endConnector=c.dst.var)
    etree.SubElement(root, _q("ssd", "DefaultExperiment"), startTime=repr(g.start), stopTime=repr(g.stop))
    annotations = etree.SubElement(root, _q("ssd", "Annotations"))
    ann = etree.SubElement(annotations, _q("ssc", "Annotation"), type=ANNOTATION)
    extra = etree.SubElement(ann, f"{{{_ENCDYN_NS}}}graph", nsmap={"encdyn": _ENCDYN_NS})
    extra.text = json.dumps(_extras(g))
    return root


def _connector_names(g: Graph) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {n: [] for n in g.components}
    links = scalar_links(g)
    refs = [*(c.src for c in links), *(c.dst for c in links), *g.record]
    for r in refs:
        v = g.components[r.comp].variable(r.var)
        if v.causality in _CONNECTOR_KINDS and r.var not in out[r.comp]:
            out[r.comp].append(r.var)
    return out


def _bindings(el: etree._Element, name: str, params: dict[str, Any], variables: dict[str, Any]) -> None:
    bindings = etree.SubElement(el, _q("ssd", "ParameterBindings"))
    binding = etree.SubElement(bindings, _q("ssd", "ParameterBinding"))
    values = etree.SubElement(binding, _q("ssd", "ParameterValues"))
    pset = etree.SubElement(values, _q("ssv", "ParameterSet"), version="1.0", name=name)
    plist = etree.SubElement(pset, _q("ssv", "Parameters"))
    for pname, value in params.items():
        p = etree.SubElement(plist, _q("ssv", "Parameter"), name=pname)
        kind = variables[pname].type
        etree.SubElement(p, _q("ssv", kind if kind in _TYPES else "Integer"), value=_text(value))


def _extras(g: Graph) -> dict[str, Any]:
    ref = g.data.get("reference")
    if ref is not None and "graph" in ref:
        ref = {**ref, "graph": str(g.reference["graph"])}
    out = {
        "experiment": {k: v for k, v in g.data["experiment"].items() if k not in ("start", "stop")},
        "record": [str(r) for r in g.record],
        "criteria": g.criteria,
        "reference": ref,
    }
    if "description" in g.data:
        out["description"] = g.data["description"]
    return out


def export_ssp(graph_path: Path, out: Path) -> Path:
    g = load_graph(graph_path)
    sources = _sources(g)
    root = build_ssd(g, sources)
    validate_ssd(root)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", etree.tostring(root, xml_declaration=True, encoding="UTF-8",
                                                          pretty_print=True))
        for fmu, name in sources.items():
            z.write(fmu, name)
    atomic.write_bytes(out, buf.getvalue())
    return out


# key: (its types, what the message says is expected); a graph without a reference has null
_EXTRA_TYPES = {"experiment": (dict, "an object"), "record": (list, "a list"),
                "criteria": (dict, "an object"), "reference": ((dict, type(None)), "an object or null"),
                "description": (str, "a string")}


def _read_extras(ssp: Path, text: bytes) -> tuple[dict[str, Any], dict[str, str]]:
    """The EncDyn annotation and the DefaultExperiment attributes (FMPy's reader skips both)."""
    root = etree.fromstring(text, etree.XMLParser(resolve_entities=False, no_network=True))
    de = root.find("ssd:DefaultExperiment", NS)
    times = dict(de.attrib) if de is not None else {}
    for ann in root.findall("ssd:Annotations/ssc:Annotation", NS):
        if ann.get("type") == ANNOTATION:
            el = ann.find(f"{{{_ENCDYN_NS}}}graph")
            if el is not None and el.text:
                return _annotation(ssp, el.text), times
    return {}, times


def _annotation(ssp: Path, text: str) -> dict[str, Any]:
    where = f"{ssp}: SystemStructure.ssd: the {ANNOTATION} annotation"
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise UserError(f"{where} is not JSON: {str(exc)[:100]}") from None
    if not isinstance(data, dict):
        raise UserError(f"{where}: expected a JSON object, got {type(data).__name__}")
    limits.depth(data, where)
    for key, (kinds, expected) in _EXTRA_TYPES.items():
        if key in data and not isinstance(data[key], kinds):
            raise UserError(f"{where}: '{key}': expected {expected}, got {quoted(data[key])}")
    return data


def _typed(kind: str | None, text: str, where: str, name: str) -> Any:
    return text if kind in (None, "String") else parse_text(kind, text, where, name)


def import_ssp(ssp: Path, out: Path, step: float | None = None) -> Path:
    """Write OUT.json and the SSP's FMUs into OUT's directory (<stem>_fmus/); validate the result
    as a graph before anything is kept."""
    if not zipfile.is_zipfile(ssp):
        raise UserError(f"{ssp}: expected an .ssp archive (a zip with SystemStructure.ssd)")
    fmu_dir = out.parent / f"{out.stem}_fmus"
    paths.own_dir(fmu_dir, "OUT.json")
    limits.archive(ssp, str(ssp))
    with zipfile.ZipFile(ssp) as z:
        try:
            text = limits.member(z, "SystemStructure.ssd", "XML_BYTES", str(ssp))
        except KeyError:
            raise UserError(f"{ssp}: no SystemStructure.ssd in the archive (expected an .ssp)") from None
    try:
        ssd = read_ssd(str(ssp))
        extras, times = _read_extras(ssp, text)
    except UserError:
        raise
    except Exception as exc:
        why = " ".join(str(exc).split())  # one line: the schema's report spans several
        raise UserError(f"{ssp}: SystemStructure.ssd is not valid SSP 1.0: {why[:300]}") from None
    graph = _graph_from_ssd(ssp, ssd, extras, times, fmu_dir, out, step)
    out.parent.mkdir(parents=True, exist_ok=True)
    # absolute: the graph checked below names its FMUs by this path, relative to out.parent
    staging = Path(tempfile.mkdtemp(prefix=f".{out.stem}_fmus.", dir=out.parent)).resolve()
    placed: list[Path] = []
    made_dir = not fmu_dir.exists()
    try:
        _unpack_fmus(ssp, graph, staging)
        # every check first
        load_graph(_with_dir(graph, staging), base_dir=out.parent, name=str(ssp))
        _place(ssp, staging, fmu_dir, placed)
        atomic.write_text(out, json.dumps(graph, indent=2) + "\n")
    except BaseException:
        for path in placed:  # only what this import added: nothing that was there is touched
            path.unlink(missing_ok=True)
        if made_dir and fmu_dir.is_dir() and not any(fmu_dir.iterdir()):
            fmu_dir.rmdir()
        raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return out


def _place(ssp: Path, staging: Path, fmu_dir: Path, placed: list[Path]) -> None:
    """Move the unpacked FMUs into fmu_dir without replacing any file there: one with the same
    bytes is kept as it is, one with other bytes is refused before anything moves."""
    for f in staging.iterdir():
        dest = fmu_dir / f.name
        if os.path.lexists(dest) and not (dest.is_file() and not dest.is_symlink()
                                          and filecmp.cmp(f, dest, shallow=False)):
            raise UserError(f"{ssp}: {dest} exists and is not this archive's {f.name} (an import never "
                            "replaces a file: remove it or choose another OUT.json)")
    fmu_dir.mkdir(exist_ok=True)
    for f in sorted(staging.iterdir()):
        dest = fmu_dir / f.name
        if not os.path.lexists(dest):
            os.link(f, dest)  # unlike a rename, fails rather than replace a file that appeared since
            placed.append(dest)


def _with_dir(graph: dict[str, Any], staging: Path) -> dict[str, Any]:
    g = json.loads(json.dumps(graph))
    for c in g["components"].values():
        c["fmu"] = str(staging / Path(c["fmu"]).name)
    return g


def _unpack_fmus(ssp: Path, graph: dict[str, Any], target: Path) -> None:
    with zipfile.ZipFile(ssp) as z:
        for c in graph["components"].values():
            member = c.pop("_source")
            dest = target / Path(c["fmu"]).name
            if not dest.exists():
                try:
                    dest.write_bytes(z.read(member))
                except KeyError:
                    raise UserError(f"{ssp}: component source '{member}' is not in the archive") from None


def _graph_from_ssd(ssp: Path, ssd: Any, extras: dict[str, Any], times: dict[str, str], fmu_dir: Path,
                    out: Path, step: float | None) -> dict[str, Any]:
    system = ssd.system
    components: dict[str, Any] = {}
    names: dict[str, str] = {}  # source in the archive -> its file in fmu_dir, distinct per source
    taken: set[str] = set()
    limits.at_most("COMPONENTS", len(system.elements), f"{ssp}: number of components")
    for el in system.elements:
        if not hasattr(el, "source") or el.source is None:
            raise UserError(f"{ssp}: element '{el.name}' is not an FMU component "
                            "(expected a flat system of FMUs)")
        kinds = _parameter_kinds(ssp, el.source)
        params = {}
        for binding in el.parameterBindings:
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    where = f"{ssp}: component '{el.name}'"
                    params[p.name] = _typed(kinds.get(p.name, p.type), p.value, where, p.name)
        if el.name in components:  # a dict would keep the last of them silently
            raise UserError(f"{ssp}: two components are named '{el.name}' (expected unique names, as a "
                            "graph's components have)")
        if el.source not in names:
            names[el.source] = f"{_unique_stem(Path(el.source).stem, taken)}.fmu"
        rel = f"{fmu_dir.name}/{names[el.source]}"
        components[el.name] = {"fmu": rel, "parameters": params, "_source": el.source}
    connections = []
    for c in system.connections:
        if c.startElement is None or c.endElement is None:
            raise UserError(f"{ssp}: a connection to a system connector is not supported "
                            "(expected connections between components)")
        connections.append({"from": f"{c.startElement}.{c.startConnector}",
                            "to": f"{c.endElement}.{c.endConnector}"})
    exp = dict(extras.get("experiment", {}))
    if step is not None:
        exp["step"] = step
    if "step" not in exp:
        raise UserError(f"{ssp}: no communication step (it has no EncDyn annotation): pass --step")
    where = f"{ssp}: DefaultExperiment"
    start = _typed("Real", times.get("startTime", "0.0"), where, "startTime")
    stop = _typed("Real", times["stopTime"], where, "stopTime") if "stopTime" in times else None
    if stop is None:
        raise UserError(f"{ssp}: no DefaultExperiment stopTime (expected the end of the experiment)")
    record = extras.get("record") or [f"{e.name}.{c.name}" for e in system.elements for c in e.connectors
                                      if c.kind == "output"]
    graph: dict[str, Any] = {}
    if "description" in extras:
        graph["description"] = extras["description"]
    graph.update(components=components, connections=connections,
                 experiment={"start": start, "stop": stop, **exp}, record=record,
                 criteria=extras.get("criteria", DEFAULT_CRITERIA))
    ref = extras.get("reference")
    if ref is not None:
        if "graph" in ref:
            ref = {**ref, "graph": _relative(Path(ref["graph"]), out.parent)}
        graph["reference"] = ref
    return graph


def _relative(path: Path, base: Path) -> str:
    return os.path.relpath(path, base.resolve())


def _parameter_kinds(ssp: Path, source: str) -> dict[str, str]:
    with zipfile.ZipFile(ssp) as z:
        try:
            data = z.read(source)
        except KeyError:
            raise UserError(f"{ssp}: component source '{source}' is not in the archive") from None
    description_xml(io.BytesIO(data), f"{ssp}: component source '{source}'")
    try:
        md = fmpy.read_model_description(io.BytesIO(data))
    except Exception as exc:
        raise UserError(f"{ssp}: component source '{source}': cannot read its model description: "
                        f"{str(exc)[:200]}") from None
    return {v.name: v.type for v in md.modelVariables}
