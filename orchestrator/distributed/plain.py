"""Ordinary mosaik API-v3 simulators in an EncDyn world (docs/distributed.md, "Ordinary mosaik
simulators"): a component `"mosaik": {"model": M, "inputs": [...], "outputs": [...],
"initial": {...}}` with `"at": "HOST:PORT"` is a simulator written with mosaik_api_v3 alone,
listening there (`python sim.py -r HOST:PORT`). The graph declares its interface (every value a
Real) and its outputs before its first step (FMI's initial outputs, which mosaik's API has not);
the run creates one entity of model M with the component's parameters, steps it every macro
step and reads its outputs with get_data: mosaik's protocol as mosaik_api_v3 documents it."""

from __future__ import annotations

from typing import Any

from fmpy.model_description import CoSimulation, ModelDescription, ModelVariable

PLAIN = "mosaik"  # the component field


def is_plain(spec: dict[str, Any]) -> bool:
    return PLAIN in spec


def plain_description(name: str, spec: dict[str, Any]) -> ModelDescription:
    """A model description for the graph's checks: the declared inputs and outputs as Reals,
    the parameters as the types of their values."""
    plain = spec[PLAIN]
    md = ModelDescription()
    md.fmiVersion, md.modelName, md.guid = "2.0", f"mosaik:{plain['model']}", f"mosaik:{name}"
    md.coSimulation = CoSimulation()
    md.coSimulation.modelIdentifier = plain["model"]
    kinds = {bool: "Boolean", int: "Real", float: "Real", str: "String"}
    declared = [(n, "Real", "input") for n in plain.get("inputs", [])]
    declared += [(n, "Real", "output") for n in plain.get("outputs", [])]
    declared += [(n, kinds[type(v)], "parameter") for n, v in spec.get("parameters", {}).items()]
    for ref, (n, kind, causality) in enumerate(declared):
        variable = ModelVariable(name=n, valueReference=ref, type=kind, causality=causality,
                                 variability="fixed" if causality == "parameter" else "discrete")
        md.modelVariables.append(variable)
    return md


def initial_outputs(spec: dict[str, Any]) -> dict[str, float]:
    plain = spec[PLAIN]
    return {n: float(plain.get("initial", {}).get(n, 0.0)) for n in plain.get("outputs", [])}
