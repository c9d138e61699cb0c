"""`encdyn inspect FMU_OR_GRAPH`: the variables, parameters and defaults of an FMU, or a graph
as it resolves (FMU files, every parameter value, order, reference, criteria)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from encdyn.errors import UserError
from encdyn.graph import Graph, ciphertexts_of, limb_of, load_graph
from encdyn.modeldesc import binary_variables, capabilities, describe_fmu, feedthrough, start_value

# What a capability flag that is true means for a graph (docs/graph.md, "Capability flags").
_FLAG_NOTES = {
    "needsExecutionTool": "a graph with it is refused",
    "canBeInstantiatedOnlyOncePerProcess": "at most one component of it per process",
}


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("inspect", help="show an FMU's variables or a resolved graph",
                              description="Show the variables, parameters and defaults of an FMU, "
                              "or a system graph as it resolves.")
    p.add_argument("path", type=Path, metavar="FMU_OR_GRAPH")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=main)


def fmu_info(path: Path) -> dict[str, Any]:
    md = describe_fmu(path)
    direct = feedthrough(md)
    cts = ciphertexts_of(md)
    binaries = binary_variables(path, md)
    return {
        "fmu": str(path),
        "model": md.modelName,
        "fmiVersion": md.fmiVersion,
        "description": md.description,
        "generationTool": md.generationTool,
        "capabilities": capabilities(md),
        "variables": [
            {"name": v.name, "causality": v.causality, "variability": v.variability, "type": v.type,
             "start": start_value(v), "unit": v.unit, "description": v.description,
             **({"direct_feedthrough": sorted(direct.get(v.name, ()))} if v.causality == "output" else {}),
             **({"mimeType": binaries[v.name].mime_type, "maxSize": binaries[v.name].max_size}
                if v.name in binaries else {})}
            for v in md.modelVariables if not limb_of(cts, v.name)
        ],
        "ciphertexts": [{"name": c.name, "causality": c.causality, "limbs": len(c.limbs),
                         "description": c.limbs[0].description} for c in cts.values()],
    }



def graph_info(g: Graph) -> dict[str, Any]:
    ref = dict(g.reference) if g.reference else None
    if ref and "graph" in ref:
        ref["graph"] = str(ref["graph"])
    return {
        "graph": g.name,
        "components": {
            n: {"fmu": str(c.fmu), "model": c.md.modelName,
                "parameters": {k: {"value": v, "set": k in c.parameters}
                               for k, v in c.resolved_parameters().items()}}
            for n, c in g.components.items()
        },
        "connections": [{"from": str(c.src), "to": str(c.dst), **({"limbs": c.limbs} if c.limbs else {}),
                         **({"binary": True} if c.binary else {})} for c in g.connections],
        "experiment": {"start": g.start, "stop": g.stop, "step": g.step, "steps": g.n_steps(),
                       "algorithm": g.algorithm, "order": g.order},
        "record": [str(r) for r in g.record],
        "reference": ref,
        "criteria": g.criteria,
    }


def _text_fmu(info: dict[str, Any]) -> str:
    lines = [f"{info['model']} (FMI {info['fmiVersion']} Co-Simulation) {info['fmu']}"]
    if info["description"]:
        lines.append(f"  {info['description']}")
    lines.append("capabilities:")
    for flag, value in info["capabilities"].items():
        note = f"  ({_FLAG_NOTES[flag]})" if value and flag in _FLAG_NOTES else ""
        lines.append(f"  {flag}: {json.dumps(value)}{note}")
    for causality in ("parameter", "input", "output", "local"):
        vs = [v for v in info["variables"] if v["causality"] == causality]
        cts = [c for c in info["ciphertexts"] if c["causality"] == causality]
        if not vs and not cts:
            continue
        lines.append(f"{causality}s:")
        for v in vs:
            start = "" if v["start"] is None else f" = {json.dumps(v['start'])}"
            unit = f" [{v['unit']}]" if v["unit"] else ""
            ft = ""
            if v.get("direct_feedthrough"):
                ft = f" (direct feedthrough from {', '.join(v['direct_feedthrough'])})"
            desc = f"  -- {v['description']}" if v["description"] else ""
            kind = v["type"]
            if "maxSize" in v:  # a Binary: its bound and layout, never its start bytes
                start = ""
                size = "no maxSize" if v["maxSize"] is None else f"maxSize {v['maxSize']} bytes"
                kind = f"Binary ({size}, {v['mimeType']})"
            lines.append(f"  {v['name']}: {kind}{start}{unit}{ft}{desc}")
        for c in cts:
            desc = f"  -- {c['description']}" if c["description"] else ""
            lines.append(f"  {c['name']}: ciphertext, {c['limbs']} Integer limbs "
                         f"{c['name']}[1]..{c['name']}[{c['limbs']}]{desc}")
    return "\n".join(lines)


def _text_graph(info: dict[str, Any]) -> str:
    e = info["experiment"]
    lines = [f"graph {info['graph']}", "components:"]
    for n, c in info["components"].items():
        lines.append(f"  {n}: {c['model']} ({c['fmu']})")
        for k, p in c["parameters"].items():
            mark = "" if p["set"] else "  (default)"
            lines.append(f"    {k} = {json.dumps(p['value'])}{mark}")
    lines.append("connections:")
    lines += [f"  {c['from']} -> {c['to']}" + (f" (ciphertext, {c['limbs']} limbs)" if "limbs" in c else "")
              + (" (Binary)" if c.get("binary") else "") for c in info["connections"]] or ["  (none)"]
    lines.append(f"experiment: {e['start']:g} .. {e['stop']:g} s, step {e['step']:g} s ({e['steps']} steps), "
                 f"{e['algorithm']}, order {' -> '.join(e['order'])}")
    lines.append(f"record: {', '.join(info['record'])}")
    lines.append(f"reference: {json.dumps(info['reference'])}")
    lines.append(f"criteria: error <= {info['criteria']['error_percent']:g} %, "
                 f"cycle time <= {info['criteria']['cycle_time_us']:g} us")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    path: Path = args.path
    if path.suffix.lower() == ".fmu":
        info, text = fmu_info(path), _text_fmu
    elif path.suffix.lower() == ".json":
        info, text = graph_info(load_graph(path)), _text_graph
    else:
        raise UserError(f"{path}: expected an .fmu file or a graph .json file")
    print(json.dumps(info, indent=2) if args.json else text(info))
    return 0
