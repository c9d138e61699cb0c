"""The FMU contract, Modelica side: each model of EncDyn.FMUs declares the same parameters, inputs
and outputs (name, causality, variability, type, start value, unit) as the native FMU of the same
name in build/fmus (docs/fmu_contract.md: one contract for both exporters).

The encrypted update functions combine ciphertexts at matching scales and compute outputs of the
scale, degree, number of terms and of ciphertext products that the native FMUs declare (their
EncryptedOutputs vendor annotation). The plain models, simulated by rumoca, also follow the native
FMUs' trajectories within stated tolerances (the same equations; the encrypted ones need
OpenModelica, see test_modelica_omc.py). The experiment annotations are the native default
experiments.

The Modelica declarations are read from the .mo text (following `extends` with their modifiers),
because rumoca cannot give a DAE for the models holding a cipher context (docs/modelica.md); the
reader is checked against rumoca's own parameter values on the models it can compile.
"""

from __future__ import annotations

import re
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import rumoca
from fmpy import read_model_description, simulate_fmu
from lxml import etree

from encdyn.paths import REPO_ROOT

MODELICA = REPO_ROOT / "modelica"
LIB = MODELICA / "EncDyn"
CONTRACT = (LIB / "FMUs" / "package.order").read_text().split()
SECTION_END = re.compile(r"^\s*(protected|equation|algorithm|initial\s+equation|annotation)\b", re.M)
DECL = re.compile(
    r'^(parameter|input|output)\s+(Real|Integer|Boolean|String)\s+(\w+)\s*(?:\[([\w.]+)\])?\s*(?:\((.*)\))?\s*'
    r'(?:=\s*(.*?))?\s*(?:"[^"]*")?$', re.S)
EXTENDS = re.compile(r"^extends\s+([\w.]+)\s*(?:\((.*)\))?$", re.S)


@dataclass(frozen=True)
class Var:
    causality: str
    variability: str
    type: str
    start: object
    unit: str | None


def split_top(text: str, sep: str) -> list[str]:
    """Split at `sep` outside strings and brackets."""
    parts, cur, depth, in_str = [], "", 0, False
    for i, ch in enumerate(text):
        if ch == '"' and (i == 0 or text[i - 1] != "\\"):
            in_str = not in_str
        elif not in_str:
            depth += ch in "([{"
            depth -= ch in ")]}"
            if ch == sep and depth == 0:
                parts.append(cur.strip())
                cur = ""
                continue
        cur += ch
    return [p for p in [*parts, cur.strip()] if p]


def modifiers(text: str | None) -> dict[str, str]:
    out = {}
    for item in split_top(text or "", ","):
        name, _, value = item.partition("=")
        out[name.strip().removeprefix("each ")] = value.strip()
    return out



def literal(text: str, type_: str) -> object:
    text = text.strip()
    if type_ == "String":
        assert text.startswith('"') and text.endswith('"'), text
        return text[1:-1]
    if type_ == "Boolean":
        return {"true": True, "false": False}[text]
    return int(text) if type_ == "Integer" else float(text)


def class_file(name: str) -> Path:
    return MODELICA.joinpath(*name.split(".")).with_suffix(".mo")


def when_assigned(text: str) -> set[str]:
    """Names assigned inside when-clauses (equations or statements): discrete-time variables."""
    names: set[str] = set()
    for body in re.findall(r"^\s*when\b.*?\bthen(.*?)^\s*end\s+when\s*;", text, re.M | re.S):
        for lhs in re.findall(r"^\s*(\(?[\w\s,]+\)?)\s*:?=", body, re.M):
            names |= set(re.findall(r"\w+", lhs))
    return names


def base_name(name: str, base: str) -> str:
    return base if base.startswith("EncDyn.") else f"{name.rsplit('.', 1)[0]}.{base}"


def constants(name: str) -> dict[str, int]:
    """Integer constants of class `name` and its base classes: the sizes of its ciphertext arrays."""
    text = class_file(name).read_text(encoding="utf-8")
    found = {}
    for base in re.findall(r"^\s*extends\s+([\w.]+)", text, re.M):
        found.update(constants(base_name(name, base)))
    own = re.finditer(r"^\s*constant Integer (\w+) = (\d+)", text, re.M)
    found.update((m.group(1), int(m.group(2))) for m in own)
    return found


def declared(name: str, mods: dict[str, str] | None = None) -> tuple[dict[str, Var], set[str]]:
    """Public parameters/inputs/outputs of class `name` and the names its equations assign in
    when-clauses, with `extends` followed and modifiers applied."""
    text = class_file(name).read_text(encoding="utf-8")
    body = text.split("\n", 2)[2]  # after `within ...;` and the class header
    public = body[: SECTION_END.search(body).start()]
    found: dict[str, Var] = {}
    discrete = when_assigned(text)
    for stmt in split_top(public, ";"):
        if m := EXTENDS.match(stmt):
            inherited, assigned = declared(base_name(name, m.group(1)), modifiers(m.group(2)))
            found.update(inherited)
            discrete |= assigned
            continue
        m = DECL.match(stmt)
        assert m, f"{class_file(name)}: cannot read the declaration '{stmt}'"
        causality, type_, var, size, attrs, binding = m.groups()
        attrs_ = modifiers(attrs)
        if causality == "parameter" and attrs_.get("fixed") == "false":  # computed by an initial algorithm
            causality = "calculatedParameter"
        # Outputs are calculated (FMI initial="calculated"): their start is not part of the contract.
        value = {"parameter": binding, "input": attrs_.get("start"), "output": None,
                 "calculatedParameter": None}[causality]
        if value is not None and (each := re.fullmatch(r"fill\((.+),\s*\w+\)", value)):
            value = each.group(1)  # an array parameter c[n] = fill(x, n): each element starts at x
        decl = Var(causality, "", type_, None if value is None else literal(value, type_),
                   literal(attrs_["unit"], "String") if "unit" in attrs_ else None)
        # An array c[n] is exported as the scalar variables c[1]..c[n] (a ciphertext on a wire).
        n = None if size is None else constants(name)[size]
        names = [var] if n is None else [f"{var}[{i}]" for i in range(1, n + 1)]
        found.update(dict.fromkeys(names, decl))
    for var, value in (mods or {}).items():
        assert found[var].causality == "parameter", f"{name}: modifier {var} is not a parameter"
        found[var] = Var("parameter", "", found[var].type, literal(value, found[var].type), found[var].unit)
    return found, discrete


def modelica_interface(model: str) -> dict[str, Var]:
    found, discrete = declared(f"EncDyn.FMUs.{model}")
    out = {}
    for var, v in found.items():
        if v.causality in ("parameter", "calculatedParameter"):
            variability = "fixed"
        elif v.type != "Real" or var.split("[")[0] in discrete:
            variability = "discrete"
        else:
            variability = "continuous"
        out[var] = Var(v.causality, variability, v.type, v.start, v.unit)
    return out


def native_interface(fmu: Path) -> dict[str, Var]:
    out = {}
    for v in read_model_description(str(fmu)).modelVariables:
        if v.causality not in ("parameter", "calculatedParameter", "input", "output"):
            continue
        computed = v.causality in ("output", "calculatedParameter")
        start = None if computed or v.start is None else literal(
            f'"{v.start}"' if v.type == "String" else str(v.start), v.type)
        out[v.name] = Var(v.causality, v.variability, v.type, start, v.unit)
    return out


def contract_table(heading: str) -> list[str]:
    """The model names of the table under `heading` in docs/fmu_contract.md."""
    text = (REPO_ROOT / "docs" / "fmu_contract.md").read_text()
    section = text[text.index(f"\n{heading}\n"):]
    table = re.search(r"^\| FMU \|.*?\n(?:\|.*\n)*", section, re.M).group(0)
    return re.findall(r"^\| `(\w+)` \|", table, re.M)


def test_contract_models_are_the_models_of_the_contract() -> None:
    monolithic, split = contract_table("## Models"), contract_table("## Split-key models")
    assert len(monolithic) == 6 and len(split) == 5
    assert sorted(CONTRACT) == sorted(monolithic + split)


@pytest.mark.parametrize("model", CONTRACT)
def test_fmu_model_declares_the_native_variables(model: str, built_fmu_dir: Path) -> None:
    fmu = built_fmu_dir / f"{model}.fmu"
    assert fmu.is_file(), f"{fmu} is missing: the native exporter must build every contract model"
    native, ours = native_interface(fmu), modelica_interface(model)
    assert sorted(ours) == sorted(native), f"{model}: variable names differ"
    diffs = {n: (ours[n], native[n]) for n in native if ours[n] != native[n]}
    assert diffs == {}, f"{model}: (EncDyn.FMUs, native) differ"


@pytest.mark.parametrize("model", CONTRACT)
def test_experiment_annotation_is_the_native_default_experiment(model: str, built_fmu_dir: Path) -> None:
    text = class_file(f"EncDyn.FMUs.{model}").read_text(encoding="utf-8")
    ours = modifiers(re.search(r"experiment\((.*?)\)", text).group(1))
    native = read_model_description(str(built_fmu_dir / f"{model}.fmu")).defaultExperiment
    assert {k: float(v) for k, v in ours.items()} == {"StartTime": float(native.startTime),
                                                      "StopTime": float(native.stopTime),
                                                      "Interval": float(native.stepSize)}


@pytest.mark.parametrize("model", ["DuffingPlain", "TeleopLocalPlant", "TeleopRemotePlant",
                                   "TeleopControllerPlain"])
def test_declaration_reader_agrees_with_rumoca(model: str) -> None:
    compiled = rumoca.Session(roots=[str(MODELICA)]).load(LIB / "package.mo", model=f"EncDyn.FMUs.{model}")
    ours = {n: v.start for n, v in modelica_interface(model).items() if v.causality == "parameter"}
    theirs = {p.name: p.value for p in compiled.parameters if p.name in ours}
    assert theirs == ours
    inputs = {n for n, v in modelica_interface(model).items() if v.causality == "input"}
    assert set(compiled.inputs.names) == inputs


# ---- behaviour: the plain Modelica models (simulated by rumoca) against the native FMUs ------

# (model, modifiers, stop time, tolerance on each output): the same equations, rumoca's variable-
# step solver at rtol = atol = 1e-10 against the native FMUs. Duffing and the controller are
# discrete (the same floating-point operations: measured 0); the plants integrate with a fixed-step
# RK4 (hInt = 1 ms), whose error the tolerances bound: measured 1.3e-9 m, 1.6e-9 m/s, 2.0e-9 m/s^2
# for the local plant; 2.2e-9, 4.5e-8, 1.5e-6 and 4.5e-6 N into the wall (k_wall = 2000 N/m, the
# stiffest part); in free motion with a stick-slip switch of the friction, the RK4 step's timing of
# the switch dominates (2.2e-5, 1.3e-4, 2.9e-3).
RUMOCA = rumoca.SimConfig(rtol=1e-10, atol=1e-10)
BEHAVIOUR = [
    ("DuffingPlain", {"omega": 2.0, "x0": 0.5}, 5.0, {"x": 1e-15, "v": 1e-15}),
    ("TeleopControllerPlain", {"xm": 0.1, "vm": 0.2, "am": 1.5, "xs": 0.05, "vs": -0.1, "as": -2.0}, 0.1,
     {"tau_m": 1e-12, "tau_s": 1e-12}),
    ("TeleopLocalPlant", {"tau": 0.0}, 6.0, {"x": 1e-8, "v": 1e-8, "a": 1e-8}),
    ("TeleopRemotePlant", {"tau": 10.0}, 4.0, {"x": 1e-8, "v": 1e-7, "a": 5e-6, "f_s": 1e-5}),
    ("TeleopRemotePlant", {"tau": 0.3, "v0": 0.5}, 4.0, {"x": 5e-5, "v": 3e-4, "a": 6e-3}),
]


@pytest.mark.parametrize(("model", "values", "stop", "tolerances"), BEHAVIOUR,
                         ids=[f"{b[0]}-{i}" for i, b in enumerate(BEHAVIOUR)])
def test_plain_model_follows_the_native_fmu(model: str, values: dict[str, float], stop: float,
                                            tolerances: dict[str, float], built_fmu_dir: Path) -> None:
    mods = ", ".join(f"{k}={v!r}" for k, v in values.items())
    step = 0.01 if model.startswith("Duffing") else 0.004
    ours = rumoca.Session(roots=[str(MODELICA)]).loads(
        f"model W EncDyn.FMUs.{model} m({mods}); end W;", model="W").simulate(t=(0, stop), dt=step,
                                                                             config=RUMOCA)
    native = simulate_fmu(str(built_fmu_dir / f"{model}.fmu"), stop_time=stop, output_interval=step,
                          start_values=values, output=list(tolerances))
    times = np.asarray(ours.time)
    # After an event rumoca keeps the value before and after it: take the last one at each time.
    last = np.searchsorted(times, native["time"] + 1e-9) - 1
    for var, tol in tolerances.items():
        np.testing.assert_allclose(np.asarray(ours[f"m.{var}"])[last], native[var], rtol=0, atol=tol,
                                   err_msg=f"{model}.{var}")


# What rumoca 0.10.2 cannot run, with its own message (docs/modelica.md lists the same): the
# closed plain loop is compared with the plain co-simulation only once rumoca can simulate it.
NOT_RUN_BY_RUMOCA = {
    "EncDyn.Examples.TeleoperationPlain": "unsupported checked DAE semantics: a discrete initial value "
    "reads a coordinate (Algebraic) whose initialization value is not proven independent of discrete "
    "values",
}


@pytest.mark.parametrize("model", sorted(NOT_RUN_BY_RUMOCA))
def test_what_rumoca_cannot_simulate_is_what_the_docs_list(model: str) -> None:
    session = rumoca.Session(roots=[str(MODELICA)]).loads(f"model W {model} p; end W;", model="W")
    with pytest.raises(rumoca.SimulationError) as refused:
        session.simulate(t=(0, 0.1), dt=0.004)
    assert NOT_RUN_BY_RUMOCA[model] in str(refused.value)
    docs = " ".join((REPO_ROOT / "docs" / "modelica.md").read_text(encoding="utf-8").split())
    assert model in docs and NOT_RUN_BY_RUMOCA[model] in docs


# ---- the encrypted formulation: scales and structure against the native FMUs -----------------

@dataclass(frozen=True)
class Enc:
    """What a ciphertext expression computes: scale k, degree, monomials, ciphertext products."""

    scale: int
    degree: int
    terms: int
    products: int


def call_parts(expr: str) -> tuple[str, list[str]]:
    m = re.fullmatch(r"\s*([\w.]+)\s*\((.*)\)\s*", expr, re.S)
    assert m, f"not a call: {expr}"
    return m.group(1).split(".")[-1], split_top(m.group(2), ",")


def evaluate(expr: str, env: dict[str, Enc]) -> Enc:
    """Follow encrypt/add/sub/mul through an expression, checking that add and sub see equal scales."""
    if re.fullmatch(r"\s*\w+\s*", expr):
        return env[expr.strip()]
    if m := re.fullmatch(r"\s*if\s+\w+\s+then\s+(\w+)\s+else\s+(\w+)\s*", expr):
        either = {env[m.group(1)], env[m.group(2)]}
        assert len(either) == 1, f"the branches of {expr} differ: {either}"
        return either.pop()
    name, args = call_parts(expr)
    if name == "encrypt":
        return Enc(int(args[2]), 1, 1, 0)
    if name == "unpack":  # a ciphertext received from a key holder
        return evaluate(args[1], env)
    a, b = evaluate(args[1], env), evaluate(args[2], env)
    if name == "mul":
        return Enc(a.scale + b.scale, a.degree + b.degree, a.terms * b.terms, a.products + b.products + 1)
    assert name in ("add", "sub"), name
    assert a.scale == b.scale, f"{name} of scales {a.scale} and {b.scale} in {expr}"
    return Enc(a.scale, max(a.degree, b.degree), a.terms + b.terms, a.products + b.products)


def computed(function: str, final: str, received: dict[str, Enc] | None = None) -> dict[str, Enc]:
    """Output name -> what a ciphertext function hands to `final` (decrypt, or pack for an
    evaluator) for it, from the ciphertexts it encrypts or `received`."""
    text = class_file(function).read_text(encoding="utf-8")
    env = dict(received or {})
    # ciphertext inputs documented at scale 1 are the parameters, fresh encryptions
    env.update({name: Enc(1, 1, 1, 0) for name in
                re.findall(r"^\s*input Integer (\w+)\[nLimbs\] \"[^\"]*scale 1\";", text, re.M)
                if name not in env})
    for name, expr in re.findall(r'^\s*Integer (\w+)\[nLimbs\] = (.*?)\s*(?:"[^"]*")?;', text, re.M | re.S):
        env[name] = evaluate(expr, env)
    body = text[text.index("\nalgorithm\n"):text.index("  annotation (")]
    out = {}
    for stmt in split_top(body.replace("algorithm", "", 1), ";"):
        lhs, _, rhs = stmt.partition(":=")
        name, args = call_parts(rhs)
        if name == final:
            out[re.findall(r"\w+", lhs)[0]] = evaluate(args[1], env)
        else:
            env[lhs.strip()] = evaluate(rhs, env)
    return out


def native_encrypted_outputs(fmu: Path) -> dict[str, Enc]:
    with zipfile.ZipFile(fmu) as z:
        root = etree.fromstring(z.read("modelDescription.xml"))
    return {o.get("name"): Enc(int(o.get("scale")), int(o.get("degree")), int(o.get("terms")),
                               int(o.get("products"))) for o in root.iter("Output")}


@pytest.mark.parametrize(("model", "function", "outputs"), [
    ("DuffingEncrypted", "EncDyn.Plants.duffingUpdateEncrypted", {"v": "vNext", "x": "xNext"}),
    ("TeleopControllerEncrypted", "EncDyn.Controllers.teleopForceEncrypted",
     {"tau_m": "tau", "tau_s": "tau"}),
])
def test_encrypted_formulation_matches_the_native_fmu(model: str, function: str, outputs: dict[str, str],
                                                      built_fmu_dir: Path) -> None:
    native = native_encrypted_outputs(built_fmu_dir / f"{model}.fmu")
    ours = computed(function, "decrypt")
    assert {out: ours[var] for out, var in outputs.items()} == native


# ---- the split systems: what the key holders send, what the evaluators compute -----------------

def sent(model: str) -> dict[str, Enc]:
    """Wire variable -> the fresh ciphertext a key holder sends there (encryptToWire at its scale)."""
    text = class_file(f"EncDyn.Split.{model}").read_text(encoding="utf-8")
    found = re.findall(r"^\s*(\w+) := EncDyn\.Cipher\.encryptToWire\(ctx, .*, (\d+), [\w.]+\);", text, re.M)
    assert found, f"{model} sends nothing"
    return {wire: Enc(int(scale), 1, 1, 0) for wire, scale in found}


@pytest.mark.parametrize(("evaluator", "function", "holders"), [
    ("TeleopControllerCloud", "EncDyn.Split.teleopControllerCloud",
     ["TeleopKeyHolderLocal", "TeleopKeyHolderRemote"]),
    ("DuffingCloudUpdate", "EncDyn.Split.duffingUpdateCloud", ["DuffingSensor"]),
])
def test_split_formulation_matches_the_native_fmu(evaluator: str, function: str, holders: list[str],
                                                  built_fmu_dir: Path) -> None:
    # The evaluator computes, from what the key holders send at their scales, outputs of the scale,
    # degree, terms and products the native evaluator declares; every ciphertext sent is used.
    received = {wire: enc for holder in holders for wire, enc in sent(holder).items()}
    # (its ciphertext inputs, and its ciphertext parameters: the gains, set once at initialization)
    inputs = {v.split("[")[0] for v, d in modelica_interface(evaluator).items()
              if d.causality == "input" or (d.causality == "parameter" and "[" in v)}
    assert set(received) == inputs, f"{evaluator}: inputs vs what the key holders send"
    native = native_encrypted_outputs(built_fmu_dir / f"{evaluator}.fmu")
    assert computed(function, "pack", received) == native


@pytest.mark.parametrize("model", ["TeleopControllerCloud", "DuffingCloudUpdate"])
def test_evaluator_holds_no_key_no_seed_and_no_option_that_needs_one(model: str) -> None:
    params = {n: v for n, v in modelica_interface(model).items() if v.causality == "parameter"}
    key_options = {"cipher", "lambda", "rho", "rhoPrime", "resolution", "seed", "diagnose", "keyFile"}
    assert not key_options & set(params), f"{model} has {sorted(key_options & set(params))}"
    assert [n for n, v in params.items() if v.type == "String"] == ["publicFile"]
    # No Context (the key holder's type) anywhere in it or in what it extends or calls.
    text = class_file(f"EncDyn.Split.{model}").read_text(encoding="utf-8")
    assert "extends EncDyn.Cipher.Evaluator.PartialEvaluator;" in text
    for name in [f"EncDyn.Split.{model}", "EncDyn.Cipher.Evaluator.PartialEvaluator",
                 "EncDyn.Split.teleopControllerCloud", "EncDyn.Split.duffingUpdateCloud"]:
        source = class_file(name).read_text(encoding="utf-8")
        assert not re.search(r"\bCipher\.(Context|encrypt|decrypt|encryptToWire|decryptFromWire)\b|\bctx\b",
                             source), name
