"""docs/writing_a_model.md followed as written: its four files (LagPlain and LagEncrypted) are
taken from the page into a temporary native_fmus/ tree, generated, compiled over the framework
as the build does (gcc -Wall -Wextra -Werror), packaged, and checked as step 4 says: FMI
validation, the plain model against the lag computed in Python, the encrypted one against its
plain twin within the quantization bound, the annotation and the contract row generated from
the model.json files."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from encdyn.annotation import read_annotation

FILE = re.compile(r"^`native_fmus/(\w+)/(model\.json|model\.c)`:\n\n```\w+\n(.*?)\n```$", re.S | re.M)
GCC = ["gcc", "-std=c11", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC", "-fvisibility=hidden"]


@pytest.fixture(scope="module")
def guide_fmus(repo_root, built_lib_dir, tmp_path_factory):
    """The page's models built into FMUs in a temporary tree: {name: fmu path}."""
    tree = tmp_path_factory.mktemp("guide")
    files = FILE.findall((repo_root / "docs" / "writing_a_model.md").read_text())
    assert sorted((m, f) for m, f, _ in files) == [
        (m, f) for m in ("LagEncrypted", "LagPlain") for f in ("model.c", "model.json")]
    for model, name, text in files:
        (tree / "native_fmus" / model).mkdir(parents=True, exist_ok=True)
        (tree / "native_fmus" / model / name).write_text(text + "\n")
    native = repo_root / "native_fmus"
    (tree / "build").mkdir()
    (tree / "build" / "lib").symlink_to(built_lib_dir)
    sys.path.insert(0, str(native / "tools"))
    try:
        from package import package
    finally:
        sys.path.remove(str(native / "tools"))
    out = tree / "fmus"
    out.mkdir()
    fmus = {}
    for model in ("LagPlain", "LagEncrypted"):
        src, made = tree / "native_fmus" / model, tree / "build" / "native_fmus" / model
        gen = native / "tools" / "gen_model.py"
        subprocess.run([sys.executable, str(gen), "build", str(src / "model.json"), str(made)], check=True)
        description = json.loads((src / "model.json").read_text())
        extra = [str(native / "framework" / s) for s in description.get("sources", [])]
        cipher = [f"-I{repo_root / 'cipher_c' / 'include'}", f"-L{built_lib_dir}", "-lcipher", "-ldl",
                  "-Wl,-rpath,$ORIGIN"] if "cipher" in description else []
        subprocess.run([*GCC, f"-I{native / 'framework'}", f"-I{made}", str(src / "model.c"),
                        str(native / "framework" / "fmu.c"), *extra, *cipher,
                        "-o", str(made / f"{model}.so"), "-lm"], check=True)
        package(src / "model.json", tree / "build", out, 2)
        fmus[model] = out / f"{model}.fmu"
    return fmus


def test_the_guide_models_validate(guide_fmus):
    for fmu in guide_fmus.values():
        assert validate_fmu(str(fmu)) == []


def test_the_plain_lag_is_the_lag(guide_fmus):
    r = simulate_fmu(str(guide_fmus["LagPlain"]))  # a = 0.1, u = 1 held: y_k = 1 - 0.9^k
    k = np.arange(len(r["time"]))
    assert np.max(np.abs(r["y"] - (1 - 0.9**k))) < 1e-12
    assert r["time"][-1] == pytest.approx(1.0)


def test_the_encrypted_lag_follows_its_plain_twin(guide_fmus):
    plain = simulate_fmu(str(guide_fmus["LagPlain"]))
    enc = simulate_fmu(str(guide_fmus["LagEncrypted"]), start_values={"seed": 1})
    # a = 0.1, 1 - a = 0.9 and u = 1 are multiples of Delta = 0.005 and the products are exact at
    # scale 2, so only y's encryption at scale 1 rounds (|error| <= Delta/2 per update); through
    # y <- 0.9 y + ... the errors add up to at most 0.9 (Delta/2) / (1 - 0.9) = 0.0225
    gap = np.max(np.abs(enc["y"] - plain["y"]))
    assert 0 < gap <= 0.0225
    assert enc["overflowEvents"][-1] == 0 and enc["maxNoiseBits"][-1] > 0  # it ran in ciphertext


def test_the_guide_annotation_and_contract_row_come_from_its_model_json(guide_fmus, repo_root):
    annotated = read_annotation(guide_fmus["LagEncrypted"])
    assert [(o.name, o.degree, o.scale, o.terms) for o in annotated.outputs] == [("y", 2, 2, 2)]
    sys.path.insert(0, str(repo_root / "native_fmus" / "tools"))
    try:
        from contract_table import table
    finally:
        sys.path.remove(str(repo_root / "native_fmus" / "tools"))
    tree = guide_fmus["LagPlain"].parents[1] / "native_fmus"
    rows = table([json.loads(p.read_text()) for p in sorted(tree.glob("*/model.json"))]).splitlines()[2:]
    assert rows == [
        "| `LagPlain` | A first-order lag sampled at Ts: y <- y + a (u - y) at every sample | `a Ts` | `u` "
        "| `y` |",
        "| `LagEncrypted` | LagPlain's update in ciphertext: y <- (1 - a) y + a u, a and the signals "
        "encrypted | + cipher parameters | `u` | `y` + diagnostics |",
    ]
    md = read_model_description(str(guide_fmus["LagEncrypted"]))
    params = {v.name for v in md.modelVariables if v.causality == "parameter"}
    assert params == {"a", "Ts", "cipher", "lambda", "rho", "rhoPrime", "resolution", "seed", "diagnose"}
