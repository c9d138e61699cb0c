#!/usr/bin/env python3
"""Generate, from one model description (native_fmus/<Model>/model.json), the FMU's
modelDescription.xml, the C variable table (<Model>_vars.h) and its documentation, so names,
value references and code cannot drift apart.

    gen_model.py build MODEL.json OUTDIR [--fmi3]   modelDescription.xml, <Model>_vars.h, index.html
    gen_model.py docs OUT.md MODEL.json...          the FMU reference (docs/fmus.md)

Every model builds as FMI 2.0 and, with --fmi3, as FMI 3.0 from the same model.json and model.c:
the variables, their names and value references are the same, except that a Ciphertext is one
Binary variable in FMI 3.0 (an Integer array name[1]..name[n] in FMI 2.0, docs/fmu_contract.md).

Standard library only: it runs at build time before any virtualenv exists.
"""

from __future__ import annotations

import html
import json
import re
import sys
import uuid
from pathlib import Path
from typing import Any

# The cipher parameters and diagnostics every encrypted model has (docs/fmu_contract.md).
CIPHER_PARAMETERS: list[dict[str, Any]] = [
    {
        "name": "cipher",
        "type": "String",
        "start": "dyer",
        "description": "cipher backend: a name (dyer, plain, paillier) or a path to a backend library",
    },
    {"name": "lambda", "type": "Integer", "description": "lambda: bits of the secret prime p"},
    {"name": "rho", "type": "Integer", "start": 1, "description": "rho of Dyer's key generation"},
    {"name": "rhoPrime", "type": "Integer", "description": "rho' of Dyer's key generation; nu = rho' - rho"},
    {
        "name": "resolution",
        "type": "Real",
        "start": 0.005,
        "description": "encoder resolution Delta: a value x at scale k is encoded as round(x / Delta^k)",
    },
    {
        "name": "seed",
        "type": "Integer",
        "start": -1,
        "description": ">= 0: reproducible keys and noise from this seed; -1: OS entropy",
    },
    {
        "name": "diagnose",
        "type": "Boolean",
        "start": True,
        "description": "exact overflow diagnosis (test-bed mode: ciphertexts carry their plaintext)",
    },
]
DIAGNOSTICS: list[dict[str, Any]] = [
    {"name": "overflowPlaintext", "description": "decryptions past the plaintext bound kappa/2 (cumulative)"},
    {"name": "overflowNoise", "description": "decryptions past the noise bound p/2 (cumulative)"},
    {"name": "overflowEvents", "description": "overflowPlaintext + overflowNoise"},
    {
        "name": "maxPlaintextBits",
        "description": "bits of the largest plaintext integer (absolute value) seen",
    },
    {
        "name": "maxNoiseBits",
        "description": "bits of the largest centred noisy integer c mod p seen at decryption",
    },
    {
        "name": "unclassifiedDecryptions",
        "description": "decryptions not checked for overflow (verdict unknown: diagnose = false, "
        "or a plaintext past its shadow) (cumulative)",
    },
]

# What the split-key FMUs add (docs/split.md): a key holder takes its secret key from a file
# (or, with no file, derives it from the cipher parameters as the FMUs above do); an evaluator
# has only the public file. Both show the key id; an evaluator counts the calls its public
# context refused.
SPLIT_PARAMETERS: dict[str, list[dict[str, Any]]] = {
    "keyHolder": [
        {
            "name": "keyFile",
            "type": "String",
            "start": "",
            "description": "secret key file (encdyn cipher keygen, mode 0600); empty: derive the key "
            "from cipher, lambda, rho, rhoPrime and seed",
        }
    ],
    "evaluator": [
        {
            "name": "publicFile",
            "type": "String",
            "start": "",
            "description": "public key file KEY.pub (encdyn cipher keygen): the only key material",
        }
    ],
}
SPLIT_OUTPUTS: dict[str, list[dict[str, Any]]] = {
    "keyHolder": [
        {"name": "keyId", "description": "the first 32 bits of the key id, as a signed Integer"},
        {"name": "secretId",
         "description": "the first 32 bits of the secret id (a hash of the key id and the secret values), "
         "as a signed Integer: key holders of one system show the same"},
    ],
    "evaluator": [
        {"name": "keyId",
         "description": "the first 32 bits of the public file's key id, as a signed Integer"},
        {
            "name": "refusedCalls",
            "description": "calls the public context refused (decrypt, encrypt): 0 unless something "
            "tried to use a secret the evaluator does not have (cumulative)",
        },
    ],
}

UNITS: dict[str, dict[str, int]] = {
    "s": {"s": 1},
    "m": {"m": 1},
    "kg": {"kg": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad/s": {"rad": 1, "s": -1},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "1/s": {"s": -1},
    "1/s2": {"s": -2},
}
C_TYPES = {"Real": "double", "Integer": "int", "Boolean": "int", "String": "char *"}
FMU_TYPES = {"Real": "FMU_REAL", "Integer": "FMU_INTEGER", "Boolean": "FMU_BOOLEAN", "String": "FMU_STRING",
             "Binary": "FMU_BINARY"}
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String",
              "Binary": "Binary"}
LIMB_BYTES = 4  # a limb of the packed wire form is an int32, little-endian in a Binary value
# The mimeType of a ciphertext Binary (docs/fmu_contract.md): the layout of its bytes. The scheme
# and key are in the value's own header (docs/ciphers.md), fixed by the FMU's parameters and files.
WIRE_MIME_TYPE = "application/x-encdyn-ciphertext; layout=wire-limbs32"
# A calculated parameter (computed at initialization, fixed from then on) is read like an output.
CAUSALITIES = {"parameter": "FMU_PARAMETER", "input": "FMU_INPUT", "output": "FMU_OUTPUT",
               "calculatedParameter": "FMU_OUTPUT"}
COMPUTED = ("output", "calculatedParameter")  # the FMU sets them: no start, initial="calculated"
LOG_CATEGORIES = ["logStatusWarning", "logStatusError", "logAll"]
FLAGS = ("canBeInstantiatedOnlyOncePerProcess", "needsExecutionTool")  # optional, false by default


class DescriptionError(Exception):
    pass


# encryptedFactors: what eq. (1) bounds, as data (no code is run): sums of products of numbers
# and variable names, e.g. "mm - mms", "cf*mu_m", "x*x*x".
FACTOR_TOKEN = re.compile(r"[A-Za-z_]\w*|\d+(?:\.\d+)?")
_ATOM = r"\s*(?:[A-Za-z_]\w*|\d+(?:\.\d+)?)\s*"
_PRODUCT = rf"{_ATOM}(?:\*{_ATOM})*"
FACTOR_SYNTAX = re.compile(rf"\s*-?{_PRODUCT}(?:[+-]{_PRODUCT})*")


def load(path: Path, fmi: int = 2) -> dict[str, Any]:
    """Read a model description, expand the cipher block, number the variables (for FMI `fmi`)."""
    model = json.loads(path.read_text())
    name = model["name"]
    variables = expand_ciphertexts(path, model, [dict(v) for v in model["variables"]], fmi)
    if "cipher" in model:
        defaults = model["cipher"]
        params = [dict(v, start=defaults.get(v["name"], v.get("start"))) for v in CIPHER_PARAMETERS]
        first_output = next(i for i, v in enumerate(variables) if v["causality"] == "output")
        variables[first_output:first_output] = [dict(v, causality="parameter") for v in params]
        # Conservatively, the initial diagnostics depend on every parameter and input.
        knowns = [v["name"] for v in variables if v["causality"] not in COMPUTED]
        variables += [
            dict(v, type="Integer", causality="output", variability="discrete", initialDependencies=knowns)
            for v in DIAGNOSTICS
        ]
    role = model.get("split")
    if role is not None:
        if role not in SPLIT_PARAMETERS:
            raise DescriptionError(f"{path}: split must be one of {sorted(SPLIT_PARAMETERS)}")
        first_output = next(i for i, v in enumerate(variables) if v["causality"] == "output")
        split_parameters = [dict(v, causality="parameter") for v in SPLIT_PARAMETERS[role]]
        variables[first_output:first_output] = split_parameters
        knowns = [v["name"] for v in variables if v["causality"] == "parameter"]
        variables += [
            dict(v, type="Integer", causality="output", variability="discrete", initialDependencies=knowns)
            for v in SPLIT_OUTPUTS[role]
        ]
    names = [v["name"] for v in variables]
    parameters = [v["name"] for v in variables if v["causality"] == "parameter"]
    for v in variables:  # computed at initialization from the parameters (and the key)
        if v["causality"] == "calculatedParameter":
            v.setdefault("initialDependencies", parameters)
    for i, v in enumerate(variables):
        v.setdefault("type", "Real")
        v["vr"] = i + 1
        where = f"{path}: variable '{v['name']}'"
        if names.count(v["name"]) != 1:
            raise DescriptionError(f"{where} is declared more than once")
        if v["causality"] not in CAUSALITIES:
            raise DescriptionError(f"{where}: causality must be one of {sorted(CAUSALITIES)}")
        if v["causality"] not in COMPUTED and v.get("start") is None:
            raise DescriptionError(f"{where}: a {v['causality']} needs a start value")
        if v.get("unit") is not None and v["unit"] not in UNITS:
            raise DescriptionError(f"{where}: unit '{v['unit']}' is not one of {sorted(UNITS)}")
        for dep in v.get("initialDependencies", []):
            if dep not in names or variables[names.index(dep)]["causality"] in COMPUTED:
                raise DescriptionError(f"{where}: initial dependency '{dep}' is not a parameter or input")
    model["variables"] = variables
    for factor in model.get("encryptedFactors", []):
        unknown = [t for t in FACTOR_TOKEN.findall(factor) if t[0].isalpha() and t not in names]
        if FACTOR_SYNTAX.fullmatch(factor) is None or unknown:
            raise DescriptionError(f"{path}: encryptedFactors: '{factor}' is not a sum of products of "
                                   f"numbers and variables of the model (unknown: {unknown})")
    twin = model.get("plainTwin")
    if twin is not None and not (path.parent.parent / twin / "model.json").is_file():
        raise DescriptionError(f"{path}: plainTwin '{twin}' is not a model in {path.parent.parent}")
    canonical = json.dumps(model, sort_keys=True)
    namespace = "encdyn:native_fmus:" if fmi == 2 else "encdyn:native_fmus:fmi3:"
    model["guid"] = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, namespace + canonical)) + "}"
    model["fmiVersion"] = fmi
    model.setdefault("canGetAndSetFMUstate", "cipher" not in model and "split" not in model)
    if name != path.parent.name:
        raise DescriptionError(f"{path}: name '{name}' must equal its folder name")
    return model


def expand_ciphertexts(
    path: Path, model: dict[str, Any], variables: list[dict[str, Any]], fmi: int
) -> list[dict[str, Any]]:
    """A variable of type Ciphertext becomes the Integer array name[1]..name[wireLimbs] that
    carries one packed ciphertext (docs/ciphers.md, "The wire form"); inputs start at 0. In FMI 3.0
    it is one Binary variable over the same int array: its bytes, maxSize 4 wireLimbs, empty
    start (no ciphertext yet)."""
    if not any(v.get("type") == "Ciphertext" for v in variables):
        return variables
    n = model.get("wireLimbs")
    if not isinstance(n, int) or n < 5:
        raise DescriptionError(f"{path}: Ciphertext variables need an integer 'wireLimbs' >= 5")
    out = []
    for v in variables:
        if v.get("type") != "Ciphertext":
            out.append(v)
            continue
        if fmi == 3:
            binary = dict(v, type="Binary", array=v["name"], index=1, maxSize=LIMB_BYTES * n)
            if v["causality"] in ("input", "parameter"):
                binary["start"] = ""
            out.append(binary)
            continue
        for i in range(1, n + 1):
            element = dict(v, name=f"{v['name']}[{i}]", type="Integer", array=v["name"], index=i)
            if v["causality"] in ("input", "parameter"):
                element["start"] = 0
            out.append(element)
    return out


def fmt_start(v: dict[str, Any]) -> str:
    s = v["start"]
    if v["type"] == "Boolean":
        return "true" if s else "false"
    if v["type"] == "Real":
        return repr(float(s))
    return str(s)


def variability(v: dict[str, Any], model: dict[str, Any]) -> str:
    if v["causality"] in ("parameter", "calculatedParameter"):
        return "fixed"
    if v["type"] != "Real":
        return "discrete"
    return v.get("variability", "continuous" if v["causality"] == "input" else model["outputVariability"])



def variable_attributes(v: dict[str, Any], model: dict[str, Any]) -> str:
    """The attributes FMI 2.0's ScalarVariable and FMI 3.0's typed variables share."""
    q = html.escape
    attrs = (
        f'name="{q(v["name"])}" valueReference="{v["vr"]}" causality="{v["causality"]}"'
        f' variability="{variability(v, model)}"'
    )
    if v["causality"] in COMPUTED:
        attrs += ' initial="calculated"'
    elif v["causality"] == "parameter":
        attrs += ' initial="exact"'
    return attrs + f' description="{q(v["description"])}"'


def model_description(model: dict[str, Any]) -> str:
    q = html.escape
    index = {v["name"]: v["vr"] for v in model["variables"]}
    state = "true" if model["canGetAndSetFMUstate"] else "false"
    # Capability flags a model may claim (tests/fmus builds FMUs that behave like other tools' ones).
    flags = "".join(f' {k}="true"' for k in FLAGS if model.get(k))
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<fmiModelDescription fmiVersion="2.0" modelName="{q(model["name"])}" guid="{model["guid"]}"',
        f'  description="{q(model["description"])}" generationTool="EncDyn native_fmus"',
        '  variableNamingConvention="flat" numberOfEventIndicators="0">',
        f'  <CoSimulation modelIdentifier="{q(model["name"])}"'
        f' canHandleVariableCommunicationStepSize="true"{flags}',
        f'    canGetAndSetFMUstate="{state}" canSerializeFMUstate="{state}"'
        ' providesDirectionalDerivative="false"/>',
    ]
    out += common_elements(model, 2)
    out.append("  <ModelVariables>")
    for v in model["variables"]:
        attrs = variable_attributes(v, model)
        type_attrs = f' unit="{q(v["unit"])}"' if v.get("unit") else ""
        if v["causality"] not in COMPUTED:
            type_attrs += f' start="{q(fmt_start(v))}"'
        out.append(f"    <ScalarVariable {attrs}>")
        out.append(f"      <{v['type']}{type_attrs}/>")
        out.append("    </ScalarVariable>")
    out.append("  </ModelVariables>")
    out += ["  <ModelStructure>", "    <Outputs>"]
    outputs = [v for v in model["variables"] if v["causality"] == "output"]
    # No direct feedthrough: no output depends on an input at the same communication point.
    out += [f'      <Unknown index="{v["vr"]}" dependencies=""/>' for v in outputs]
    out += ["    </Outputs>", "    <InitialUnknowns>"]
    for v in initial_unknowns(model):
        deps = " ".join(str(i) for i in sorted(index[d] for d in v.get("initialDependencies", [])))
        out.append(f'      <Unknown index="{v["vr"]}" dependencies="{deps}"/>')
    out += ["    </InitialUnknowns>", "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(out)


def unit_definitions(model: dict[str, Any]) -> list[str]:
    used_units = sorted({v["unit"] for v in model["variables"] if v.get("unit")})
    if not used_units:
        return []
    out = ["  <UnitDefinitions>"]
    for u in used_units:
        exps = " ".join(f'{k}="{e}"' for k, e in UNITS[u].items())
        out.append(f'    <Unit name="{html.escape(u)}"><BaseUnit {exps}/></Unit>')
    return [*out, "  </UnitDefinitions>"]


def common_elements(model: dict[str, Any], fmi: int) -> list[str]:
    """What both versions write alike between the interface element and the variables: units,
    log categories, the default experiment (and in FMI 2.0 EncDyn's vendor annotation)."""
    out = [*unit_definitions(model), "  <LogCategories>"]
    out += [f'    <Category name="{c}"/>' for c in LOG_CATEGORIES]
    out.append("  </LogCategories>")
    exp = model["defaultExperiment"]
    out.append(
        f'  <DefaultExperiment startTime="{exp["startTime"]}" stopTime="{exp["stopTime"]}"'
        f' stepSize="{exp["stepSize"]}"/>'
    )
    if "encryptedOutputs" in model and fmi == 2:
        out += ["  <VendorAnnotations>", '    <Tool name="EncDyn">', *encrypted_outputs(model, "      "),
                "    </Tool>", "  </VendorAnnotations>"]
    return out


def encrypted_outputs(model: dict[str, Any], indent: str) -> list[str]:
    """EncDyn's annotation (orchestrator/annotation.py reads it): FMI 2.0 puts it in
    VendorAnnotations/Tool, FMI 3.0 in Annotations/Annotation after the model structure."""
    q = html.escape
    twin = f' plainTwin="{q(model["plainTwin"])}"' if "plainTwin" in model else ""
    out = [f"{indent}<EncryptedOutputs{twin}>"]
    for e in model["encryptedOutputs"]:
        out.append(
            f'{indent}  <Output name="{q(e["name"])}" degree="{e["degree"]}" scale="{e["scale"]}"'
            f' terms="{e["terms"]}" products="{e["products"]}"'
            f' expression="{q(e["expression"])}"/>'
        )
    # FMI 2.0 allows one element in a Tool annotation: the factors go inside it too
    out += [f'{indent}  <Factor expression="{q(f)}"/>' for f in model.get("encryptedFactors", [])]
    return [*out, f"{indent}</EncryptedOutputs>"]


def model_description3(model: dict[str, Any]) -> str:
    """The FMI 3.0 Co-Simulation model description (no event mode, no clocks): the FMI 2.0
    variables with FMI 3.0 types, the independent variable time (vr 0), ciphertexts as Binary."""
    q = html.escape
    index = {v["name"]: v["vr"] for v in model["variables"]}
    state = "true" if model["canGetAndSetFMUstate"] else "false"
    flags = "".join(f' {k}="true"' for k in FLAGS if model.get(k))
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<fmiModelDescription fmiVersion="3.0" modelName="{q(model["name"])}"'
        f' instantiationToken="{model["guid"]}"',
        f'  description="{q(model["description"])}" generationTool="EncDyn native_fmus"',
        '  variableNamingConvention="flat">',
        f'  <CoSimulation modelIdentifier="{q(model["name"])}"'
        f' canHandleVariableCommunicationStepSize="true"{flags}',
        f'    canGetAndSetFMUState="{state}" canSerializeFMUState="{state}"'
        ' providesDirectionalDerivatives="false" providesAdjointDerivatives="false"',
        '    hasEventMode="false" canReturnEarlyAfterIntermediateUpdate="false"/>',
    ]
    out += common_elements(model, 3)
    out.append("  <ModelVariables>")
    out.append('    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"'
               ' description="simulation time"/>')
    for v in model["variables"]:
        kind = FMI3_TYPES[v["type"]]
        attrs = variable_attributes(v, model)
        if v.get("unit"):
            attrs += f' unit="{q(v["unit"])}"'
        if kind == "Binary":
            attrs += f' mimeType="{q(WIRE_MIME_TYPE)}" maxSize="{v["maxSize"]}"'
        has_start = v["causality"] not in COMPUTED
        if kind in ("String", "Binary"):  # FMI 3.0: their start values are <Start> elements
            start = f'<Start value="{q(fmt_start(v))}"/>' if has_start else ""
            out.append(f"    <{kind} {attrs}>{start}</{kind}>" if start else f"    <{kind} {attrs}/>")
        else:
            start = f' start="{q(fmt_start(v))}"' if has_start else ""
            out.append(f"    <{kind} {attrs}{start}/>")
    out.append("  </ModelVariables>")
    out.append("  <ModelStructure>")
    outputs = [v for v in model["variables"] if v["causality"] == "output"]
    # No direct feedthrough: no output depends on an input at the same communication point.
    out += [f'    <Output valueReference="{v["vr"]}" dependencies=""/>' for v in outputs]
    for v in initial_unknowns(model):
        deps = " ".join(str(i) for i in sorted(index[d] for d in v.get("initialDependencies", [])))
        out.append(f'    <InitialUnknown valueReference="{v["vr"]}" dependencies="{deps}"/>')
    out.append("  </ModelStructure>")
    if "encryptedOutputs" in model:
        out += ["  <Annotations>", '    <Annotation type="EncDyn">', *encrypted_outputs(model, "      "),
                "    </Annotation>", "  </Annotations>"]
    out += ["</fmiModelDescription>", ""]
    return "\n".join(out)


def initial_unknowns(model: dict[str, Any]) -> list[dict[str, Any]]:
    """What initialization computes, in value reference order: the outputs and the calculated
    parameters."""
    return [v for v in model["variables"] if v["causality"] in COMPUTED]


def c_string(s: str) -> str:
    return json.dumps(s)  # a JSON string literal is a valid C string literal for ASCII text


def c_header(model: dict[str, Any]) -> str:
    name = model["name"]
    out = [
        f"/* Generated by native_fmus/tools/gen_model.py from {name}/model.json: do not edit. */",
        f"#ifndef {name.upper()}_VARS_H",
        f"#define {name.upper()}_VARS_H",
        "",
        "#include <stddef.h>",
        "",
        '#include "fmu.h"',
        "",
        f"#define MODEL_NAME {c_string(name)}",
        f"#define MODEL_GUID {c_string(model['guid'])}",
        "",
        "typedef struct ModelVars {",
    ]
    wire = model.get("wireLimbs", 0)
    out += [
        f"    int {v['array']}[{wire}];" if "array" in v else f"    {C_TYPES[v['type']]} {v['name']};"
        for v in model["variables"]
        if v.get("index", 1) == 1
    ]
    out += ["} ModelVars;", "", f"#define WIRE_LIMBS {wire}", "", "enum {"]
    firsts = [v for v in model["variables"] if v.get("index", 1) == 1]
    out += [f"    VR_{v.get('array', v['name'])} = {v['vr']}," for v in firsts]
    out += ["};", "", "static const FmuVar model_variables[] = {"]
    for v in model["variables"]:
        real = fmt_start(v) if v["type"] == "Real" and "start" in v else "0.0"
        integer = int(v["start"]) if v["type"] in ("Integer", "Boolean") and "start" in v else 0
        string = c_string(v["start"]) if v["type"] == "String" else "NULL"
        max_size = v.get("maxSize", 0)
        offset = (
            f"offsetof(ModelVars, {v['array']}) + {v['index'] - 1} * sizeof(int)"
            if "array" in v
            else f"offsetof(ModelVars, {v['name']})"
        )
        out.append(
            f"    {{{c_string(v['name'])}, {v['vr']}, {FMU_TYPES[v['type']]}, "
            f"{CAUSALITIES[v['causality']]}, {offset}, "
            f"{real}, {integer}, {string}, {max_size}}},"
        )
    out += [
        "};",
        "#define MODEL_N_VARIABLES (sizeof model_variables / sizeof model_variables[0])",
        "",
        "/* The FmuModel fields that follow from the model description; model.c adds its own. */",
        "#define FMU_MODEL_DESCRIPTION \\",
        "    .name = MODEL_NAME, .guid = MODEL_GUID, .vars = model_variables,"
        " .n_vars = MODEL_N_VARIABLES, \\",
        f"    .vars_size = sizeof(ModelVars), .private_is_plain = {int(bool(model['canGetAndSetFMUstate']))}",
        "",
        "#endif",
        "",
    ]
    return "\n".join(out)


def variable_rows(model: dict[str, Any]) -> list[list[str]]:
    """One row per variable; a ciphertext array as one row name[1..n] with its vr range."""
    rows = []
    wire = model.get("wireLimbs", 0)
    for v in model["variables"]:
        if v.get("index", 1) != 1:
            continue
        start = fmt_start(v) if v["causality"] not in COMPUTED else ""
        name, vr = v["name"], str(v["vr"])
        kind = v["type"]
        if kind == "Binary":
            kind = f"Binary (maxSize {v['maxSize']})"
        elif "array" in v:
            name, vr = f"{v['array']}[1..{wire}]", f"{v['vr']}..{v['vr'] + wire - 1}"
        rows.append(
            [
                f"`{name}`",
                vr,
                v["causality"],
                variability(v, model),
                kind,
                f"`{start}`" if start else "",
                v.get("unit", ""),
                v["description"],
            ]
        )
    return rows


def markdown(model: dict[str, Any]) -> str:
    out = [f"## {model['name']}", "", model["description"], ""]
    out += [line for para in model["documentation"] for line in (para, "")]
    state = "yes" if model["canGetAndSetFMUstate"] else "no"
    out += [
        f"GUID `{model['guid']}`; FMU state (get/set/serialize): {state}; default experiment: "
        + ", ".join(f"{k} {v}" for k, v in model["defaultExperiment"].items())
        + ".",
        "",
    ]
    head = ["name", "vr", "causality", "variability", "type", "start", "unit", "description"]
    out += ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in variable_rows(model)]
    if "encryptedOutputs" in model:
        out += [
            "",
            "Encrypted outputs (also in the model description, VendorAnnotations/Tool EncDyn):",
            "",
            "| output | degree | scale | terms | products | expression |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        out += [
            f"| `{e['name']}` | {e['degree']} | {e['scale']} | {e['terms']} | {e['products']} |"
            f" `{e['expression']}` |"
            for e in model["encryptedOutputs"]
        ]
    return "\n".join(out) + "\n"


def index_html(model: dict[str, Any]) -> str:
    q = html.escape
    head = ["name", "vr", "causality", "variability", "type", "start", "unit", "description"]
    rows = "\n".join(
        "<tr>" + "".join(f"<td>{q(c.strip('`'))}</td>" for c in r) + "</tr>" for r in variable_rows(model)
    )
    paras = "\n".join(f"<p>{q(p)}</p>" for p in model["documentation"])
    return (
        f'<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>{q(model["name"])}</title></head>\n'
        f"<body><h1>{q(model['name'])}</h1>\n<p>{q(model['description'])}</p>\n{paras}\n"
        '<table border="1"><tr>' + "".join(f"<th>{h}</th>" for h in head) + f"</tr>\n{rows}\n</table>\n"
        "</body></html>\n"
    )


def write_if_changed(path: Path, text: str) -> None:
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def main(argv: list[str]) -> int:
    try:
        if len(argv) in (3, 4) and argv[0] == "build" and argv[3:] in ([], ["--fmi3"]):
            fmi = 3 if argv[3:] else 2
            model = load(Path(argv[1]), fmi)
            out = Path(argv[2])
            out.mkdir(parents=True, exist_ok=True)
            describe = model_description3 if fmi == 3 else model_description
            write_if_changed(out / "modelDescription.xml", describe(model))
            write_if_changed(out / f"{model['name']}_vars.h", c_header(model))
            write_if_changed(out / "index.html", index_html(model))
            return 0
        if len(argv) >= 3 and argv[0] == "docs":
            models = [load(Path(p)) for p in argv[2:]]
            intro = Path(__file__).with_name("fmus_intro.md").read_text()
            text = intro + "\n" + "\n".join(markdown(m) for m in models)
            write_if_changed(Path(argv[1]), text)
            return 0
    except (DescriptionError, KeyError, json.JSONDecodeError, OSError) as e:
        print(f"gen_model.py: {e}", file=sys.stderr)
        return 1
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
