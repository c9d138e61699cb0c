"""The Modelica library EncDyn checked without OpenModelica.

- every .mo file parses with rumoca (the pinned Modelica front end) without any diagnostic;
- every non-partial model and block resolves and flattens: the plain ones all the way to a DAE, the
  ones holding an EncDyn.Cipher.Context up to rumoca's one known limitation (it has no DAE form for
  an ExternalObject parameter; see docs/modelica.md); a broken copy shows the check is not vacuous;
- every external function declares pure or impure, and every function calling an impure one is impure;
- each package.order lists exactly the classes and constants of its package, each file's `within`
  and class name match its place, and every class is documented;
- the constants of EncDyn.Cipher equal cipher.h's;
- the plain models, simulated by rumoca, follow independent references (eqs. (3)-(5) in Python,
  the closed-form plant response, eqs. (8)-(9) evaluated by hand).
"""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import rumoca

from encdyn.paths import REPO_ROOT

MODELICA = REPO_ROOT / "modelica"
LIB = MODELICA / "EncDyn"
CIPHER_H = REPO_ROOT / "cipher_c" / "include" / "cipher.h"
MO_FILES = sorted(LIB.rglob("*.mo"))
CLASS_RE = re.compile(
    r"^(partial\s+)?(?:(pure|impure)\s+)?(package|model|block|class|function|record|connector|type)\s+(\w+)",
    re.M)

# rumoca 0.10.2 flattens a model holding an ExternalObject parameter but cannot build its DAE.
EXTERNAL_OBJECT_LIMIT = re.compile(
    r"failed in ToDae: unsupported Flat semantic owner `function value type`: "
    r"`(Context\.ctx|PublicContext\.pub)` has unsupported type `(Context|PublicContext)`$")
ENCRYPTED = {
    "EncDyn.Plants.DuffingEncrypted", "EncDyn.Controllers.TeleopEncrypted", "EncDyn.FMUs.DuffingEncrypted",
    "EncDyn.FMUs.TeleopControllerEncrypted", "EncDyn.Examples.DuffingComparison",
    "EncDyn.Examples.TeleoperationEncrypted",
    *(f"EncDyn.{package}.{model}" for package in ("Split", "FMUs") for model in (
        "TeleopKeyHolderLocal", "TeleopKeyHolderRemote", "TeleopControllerCloud", "DuffingSensor",
        "DuffingCloudUpdate")),
}


def class_name(path: Path) -> str:
    rel = path.relative_to(MODELICA).with_suffix("")
    return ".".join(rel.parts[:-1] if rel.name == "package" else rel.parts)


def header(path: Path) -> re.Match[str]:
    m = CLASS_RE.search(path.read_text(encoding="utf-8"))
    assert m, f"{path}: no class declaration"
    return m


def simulable() -> list[str]:
    return [class_name(p) for p in MO_FILES
            if header(p).group(3) in ("model", "block") and not header(p).group(1)]


def compile_outcome(session: rumoca.Session, root: Path, name: str) -> str:
    try:
        session.load(root / "EncDyn" / "package.mo", model=name)
    except rumoca.CompileError as e:
        if EXTERNAL_OBJECT_LIMIT.search(str(e)):
            return "external-object-limit"
        return f"error: {e}"
    return "dae"


@pytest.fixture(scope="module")
def session() -> rumoca.Session:
    return rumoca.Session(roots=[str(MODELICA)])


def test_rumoca_is_the_pinned_version() -> None:
    pin = re.search(r'"rumoca==([\d.]+)"', (REPO_ROOT / "pyproject.toml").read_text()).group(1)
    assert rumoca.version() == pin


@pytest.mark.parametrize("path", MO_FILES, ids=lambda p: str(p.relative_to(LIB)))
def test_file_parses_without_diagnostics(path: Path) -> None:
    diagnostics = [f"{d.level} {d.rule}: {d.message} (line {d.line})" for d in rumoca.validate(path)]
    assert diagnostics == []


@pytest.mark.parametrize("name", simulable())
def test_model_resolves(session: rumoca.Session, name: str) -> None:
    expected = "external-object-limit" if name in ENCRYPTED else "dae"
    assert compile_outcome(session, MODELICA, name) == expected


@pytest.mark.parametrize(("file", "old", "new", "message"), [
    ("Plants/DuffingEncrypted.mo", "cos(omega*(t0 + k*Ts))", "cos(omega*(t0 + kk*Ts))",
     "unresolved component reference: 'kk'"),
    ("Controllers/teleopForceEncrypted.mo", "encrypt(ctx, xOwn, 1)", "encrypt(ctx, xOwn)",
     "input `scale` has no argument and no default"),
])
def test_resolution_errors_in_encrypted_models_are_caught(tmp_path: Path, file: str, old: str, new: str,
                                                           message: str) -> None:
    shutil.copytree(LIB, tmp_path / "EncDyn")
    broken = tmp_path / "EncDyn" / file
    text = broken.read_text()
    assert old in text
    broken.write_text(text.replace(old, new))
    name = "EncDyn." + file.replace("/", ".").removesuffix(".mo")
    if name.split(".")[-1][0].islower():  # a function: compile a model that calls it
        name = "EncDyn.FMUs.TeleopControllerEncrypted"
    outcome = compile_outcome(rumoca.Session(roots=[str(tmp_path)]), tmp_path, name)
    assert outcome.startswith("error:") and message in outcome


FUNCTION_RE = re.compile(r"^\s*(?:(pure|impure)\s+)?function\s+(\w+)(.*?)^\s*end\s+\2\s*;", re.M | re.S)


def functions() -> dict[str, tuple[str | None, str]]:
    """Qualified function name -> (pure/impure/None, body text)."""
    out = {}
    for path in MO_FILES:
        text = path.read_text(encoding="utf-8")
        owner = class_name(path)
        for m in FUNCTION_RE.finditer(text):
            qualified = owner if owner.endswith("." + m.group(2)) else f"{owner}.{m.group(2)}"
            out[qualified] = (m.group(1), m.group(3))
    return out


FUNCTIONS = functions()
EXTERNAL = {n for n, (_, body) in FUNCTIONS.items() if re.search(r'\bexternal\s+"C"', body)}


def test_every_external_function_declares_its_purity() -> None:
    assert EXTERNAL, "no external functions found"
    undeclared = sorted(n for n in EXTERNAL if FUNCTIONS[n][0] is None)
    assert undeclared == []


def test_purity_decisions() -> None:
    # Every function taking the context changes its statistics (docs/modelica.md, Purity).
    impure = {n.split(".")[-1] for n in EXTERNAL if FUNCTIONS[n][0] == "impure"}
    assert impure == {
        "constructor", "destructor", "encrypt", "decrypt", "add", "sub", "mul", "mulInt", "stat"}
    assert FUNCTIONS["EncDyn.Cipher.scaleOf"][0] == "pure"
    # The wire conversions only check and copy limbs and the key id never changes: no randomness,
    # no statistics. The evaluator's operations are deterministic and change only statistics no
    # model reports (the one it reports, refusals, none of them can cause).
    pure = {n for n in EXTERNAL if FUNCTIONS[n][0] == "pure"}
    wire = {f"EncDyn.Cipher.{p}{f}" for p in ("", "Evaluator.") for f in ("pack", "unpack", "keyId")}
    evaluator = {f"EncDyn.Cipher.Evaluator.{f}" for f in ("add", "sub", "mul", "mulInt", "refusedCalls")}
    # The secret id, like the key id, is fixed when the key is read.
    assert pure == wire | evaluator | {"EncDyn.Cipher.secretId"}


def test_evaluator_functions_take_only_the_public_context() -> None:
    # A model holding only a PublicContext can call nothing that needs the secret key.
    evaluator = {n: body for n, (_, body) in FUNCTIONS.items() if n.startswith("EncDyn.Cipher.Evaluator.")}
    assert evaluator, "no functions in EncDyn.Cipher.Evaluator"
    for name, body in evaluator.items():
        contexts = re.findall(r"^\s*input\s+([\w.]*Context)\s+\w+", body, re.M)
        assert contexts in ([], ["PublicContext"]), f"{name} takes {contexts}"
        assert not re.search(r"\bencdyn_mo_(encrypt|decrypt|create)\b", body), name


def called(owner: str, body: str) -> set[str]:
    """The library functions a function body calls, by qualified name: through its imports, written
    out (EncDyn....), or else in its own package."""
    imports = {n.strip(): f"{package}.{n.strip()}" for package, names in
               re.findall(r"^\s*import\s+([\w.]+)\.\{([^}]*)\}\s*;", body, re.M) for n in names.split(",")}
    package = owner.rsplit(".", 1)[0]
    refs = re.findall(r"\b([\w.]+)\s*\(", body)
    qualified = {imports.get(r, r if r.startswith("EncDyn.") else f"{package}.{r}") for r in refs}
    return qualified & set(FUNCTIONS)


def test_functions_calling_impure_functions_are_impure() -> None:
    assert called("EncDyn.Split.duffingUpdateCloud", FUNCTIONS["EncDyn.Split.duffingUpdateCloud"][1]) >= {
        "EncDyn.Cipher.Evaluator.add", "EncDyn.Cipher.Evaluator.mul", "EncDyn.Cipher.Evaluator.unpack"}
    for name, (purity, body) in FUNCTIONS.items():
        calls = {c for c in called(name, body) if FUNCTIONS[c][0] == "impure"}
        if calls and name not in EXTERNAL:
            assert purity == "impure", f"{name} calls impure {sorted(calls)} but is not declared impure"


def package_dirs() -> list[Path]:
    return sorted(p.parent for p in LIB.rglob("package.mo"))


@pytest.mark.parametrize("directory", package_dirs(), ids=lambda p: str(p.relative_to(MODELICA)))
def test_package_order_lists_exactly_the_classes_and_constants(directory: Path) -> None:
    listed = (directory / "package.order").read_text().split()
    files = {p.stem for p in directory.glob("*.mo") if p.name != "package.mo"}
    subpackages = {p.parent.name for p in directory.glob("*/package.mo")}
    constants = set(re.findall(r"^\s*constant\s+\w+\s+(\w+)", (directory / "package.mo").read_text(), re.M))
    assert len(listed) == len(set(listed))
    assert set(listed) == files | subpackages | constants


@pytest.mark.parametrize("path", MO_FILES, ids=lambda p: str(p.relative_to(LIB)))
def test_file_place_name_and_documentation(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    qualified = class_name(path)
    within = ".".join(qualified.split(".")[:-1])
    assert text.startswith(f"within {within};\n" if within else "within;\n")
    assert header(path).group(4) == qualified.split(".")[-1]
    assert re.search(rf"^end {header(path).group(4)};\s*$", text, re.M)
    assert 'Documentation(info="<html>' in text


def cipher_h_defines() -> dict[str, int]:
    return {m.group(1): int(m.group(2)) for m in
            re.finditer(r"^#define (CIPHER_\w+) \(?(-?\d+)\)?", CIPHER_H.read_text(), re.M)}


def test_cipher_constants_equal_cipher_h() -> None:
    text = (LIB / "Cipher" / "package.mo").read_text()
    constants = {m.group(1): int(m.group(2)) for m in
                 re.finditer(r"constant Integer (\w+) = (-?\d+)", text)}
    defines = cipher_h_defines()
    named = {k: v for k, v in constants.items() if k.startswith(("STAT_", "VERDICT_"))}
    # every statistic and verdict of cipher.h has its constant, with the same value
    wanted = {k.removeprefix("CIPHER_"): v for k, v in defines.items()
              if k.startswith(("CIPHER_STAT_", "CIPHER_VERDICT_")) and k != "CIPHER_STAT_COUNT"}
    assert named == wanted
    # 4 header limbs, V = 256 value limbs (8192 bits), the shadow count and V shadow limbs.
    assert constants["nLimbs"] == defines["CIPHER_HEADER_LIMBS"] + 2 * 256 + 1


# ---- behaviour of the plain models, simulated by rumoca ---------------------------------------

def simulate(session: rumoca.Session, source: str, stop: float, dt: float) -> rumoca.Result:
    return session.loads(source, model="W").simulate(t=(0, stop), dt=dt)


def at(result: rumoca.Result, name: str, t: float) -> float:
    times = np.asarray(result.time)
    # The last sample at time t (an event at t leaves two samples; take the one after it).
    i = int(np.flatnonzero(np.isclose(times, t, atol=1e-9))[-1])
    return float(np.asarray(result[name])[i])


def test_duffing_follows_eqs_3_to_5(session: rumoca.Session) -> None:
    r = simulate(session, "model W EncDyn.FMUs.DuffingPlain d(omega=2.0, x0=0.5, v0=-0.3); end W;", 3, 0.01)
    x, v, ts = 0.5, -0.3, 0.01
    for k in range(300):
        a = 0.1 * math.cos(2.0 * k * ts) - 1 * v - 1 * x - 0.04 * x**3
        x, v = x + ts * v, v + ts * a
        if (k + 1) % 50 == 0:
            t = (k + 1) * ts
            assert at(r, "d.x", t) == pytest.approx(x, abs=1e-12), t
            assert at(r, "d.v", t) == pytest.approx(v, abs=1e-12), t


def test_local_plant_slips_then_sticks(session: rumoca.Session) -> None:
    # Defaults: m = 0.8, b = 1, mu = 0.1, pushed with 2 N on [0.5, 2.5): m v' = 2 - v - 0.1.
    r = simulate(session, "model W EncDyn.FMUs.TeleopLocalPlant p(tau=0); end W;", 6, 0.004)
    v_end_push = 1.9 * (1 - math.exp(-2.0 / 0.8))
    assert at(r, "p.x", 0.4) == 0 and at(r, "p.v", 0.4) == 0
    assert at(r, "p.v", 2.5) == pytest.approx(v_end_push, rel=1e-4)
    t_stop = 2.5 + 0.8 * math.log((v_end_push + 0.1) / 0.1)  # m v' = -v - 0.1 reaches v = 0
    assert at(r, "p.v", 3.5) == pytest.approx((v_end_push + 0.1) * math.exp(-1.0 / 0.8) - 0.1, rel=1e-4)
    assert t_stop < 5.0
    assert at(r, "p.v", 5.5) == 0 and at(r, "p.a", 5.5) == 0  # stuck: |tau + f_m| = 0 <= mu
    assert at(r, "p.f_m", 1.0) == 2 and at(r, "p.f_m", 3.0) == 0


def test_remote_plant_rests_against_the_wall_which_never_pulls(session: rumoca.Session) -> None:
    # Pushed with 10 N into the wall at 0.2 m (k = 2000 N/m): it comes to rest where
    # |10 - f_s| <= mu = 0.5.
    r = simulate(session, "model W EncDyn.FMUs.TeleopRemotePlant p(tau=10); end W;", 4, 0.004)
    x_end = at(r, "p.x", 4.0)
    assert 0.2 + 9.5 / 2000 - 1e-6 <= x_end <= 0.2 + 10.5 / 2000 + 1e-6
    assert min(np.asarray(r["p.f_s"])) >= 0


def test_controller_evaluates_eqs_8_9_at_initialization_and_holds(session: rumoca.Session) -> None:
    source = ("model W EncDyn.FMUs.TeleopControllerPlain c(xm=0.1, vm=0.2, am=1.5, xs=0.05, vs=-0.1, as=-2);"
              " end W;")
    r = simulate(session, source, 0.02, 0.001)
    tau_m = (0.8 - 0.5) * 1.5 + 300 * (0.05 - 0.1) + 12 * (-0.1 - 0.2) + 0.9 * 0.1 * 1
    tau_s = (3 - 0.5) * -2 + 300 * (0.1 - 0.05) + 12 * (0.2 + 0.1) + 0.9 * 0.5 * -1
    for t in (0.0, 0.004, 0.02):
        assert at(r, "c.tau_m", t) == pytest.approx(tau_m, abs=1e-12)
        assert at(r, "c.tau_s", t) == pytest.approx(tau_s, abs=1e-12)


def test_the_documented_example_model_resolves(session: rumoca.Session) -> None:
    doc = (REPO_ROOT / "docs" / "modelica.md").read_text(encoding="utf-8")
    source = re.search(r"```modelica\n(.*?)```", doc, re.S).group(1)
    name = re.match(r"model (\w+)", source).group(1)
    with pytest.raises(rumoca.CompileError, match=EXTERNAL_OBJECT_LIMIT):
        session.loads(source, model=name)
