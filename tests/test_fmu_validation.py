"""The six native FMUs: FMI validation, a plain run under FMPy, agreement with the contract and
the generated reference, call-order checks, and FMU state for the plain models."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from fmu_helpers import ENCRYPTED, MODELS, PLAIN_TWIN, held_inputs, model_json
from fmu_support import Instance, call_fails, monomials

from encdyn.annotation import read_annotation

CIPHER_PARAMS = {"cipher", "lambda", "rho", "rhoPrime", "resolution", "seed", "diagnose"}
DIAGNOSTICS = {"overflowPlaintext", "overflowNoise", "overflowEvents", "maxPlaintextBits", "maxNoiseBits",
               "unclassifiedDecryptions"}


@pytest.mark.parametrize("name", MODELS)
def test_validates_and_simulates(built_fmu_dir, name):
    fmu = built_fmu_dir / f"{name}.fmu"
    assert validate_fmu(str(fmu)) == []
    result = simulate_fmu(str(fmu), start_values={"seed": 7} if name in ENCRYPTED else {})
    md = read_model_description(str(fmu))
    assert result["time"][-1] == pytest.approx(float(md.defaultExperiment.stopTime))
    for v in md.modelVariables:
        if v.causality == "output" and v.type == "Real":
            assert all(abs(result[v.name]) < 1e3), v.name


def contract_table(repo_root: Path) -> dict[str, dict[str, set[str]]]:
    """The Models table of docs/fmu_contract.md: FMU -> parameters, inputs, outputs."""
    text = (repo_root / "docs" / "fmu_contract.md").read_text()
    models = text.split("\n## Models\n", 1)[1].split("\n#", 1)[0]
    rows = {}
    for line in models.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and re.fullmatch(r"`\w+`", cells[0]):
            names = [set(re.findall(r"`([^`]+)`", c)[0].split()) if "`" in c else set() for c in cells[2:]]
            rows[cells[0].strip("`")] = dict(zip(("parameter", "input", "output"), names, strict=True))
    return rows


CONTRACT_TOOL = "python3 native_fmus/tools/contract_table.py docs/fmu_contract.md native_fmus/*/model.json"


def test_the_contract_table_is_generated_and_current(repo_root, tmp_path):
    doc = tmp_path / "fmu_contract.md"
    doc.write_text((repo_root / "docs" / "fmu_contract.md").read_text())
    models = sorted(str(p) for p in (repo_root / "native_fmus").glob("*/model.json"))
    subprocess.run([sys.executable, str(repo_root / "native_fmus" / "tools" / "contract_table.py"), str(doc),
                    *models], check=True)
    assert doc.read_text() == (repo_root / "docs" / "fmu_contract.md").read_text(), \
        f"docs/fmu_contract.md: its model tables are stale (run {CONTRACT_TOOL})"


@pytest.mark.parametrize("name", MODELS)
def test_variables_are_the_contract(built_fmu_dir, repo_root, name):
    table = contract_table(repo_root)
    if name not in table:
        pytest.fail(f"{name}: no row in the Models table of docs/fmu_contract.md (run {CONTRACT_TOOL})")
    expected = table[name]
    if name in PLAIN_TWIN:  # "+ [own] + cipher parameters": the twin's, its own, the cipher block
        twin = table[PLAIN_TWIN[name]]["parameter"]
        expected["parameter"] = twin | expected["parameter"] | CIPHER_PARAMS
        expected["output"] |= DIAGNOSTICS
    md = read_model_description(str(built_fmu_dir / f"{name}.fmu"))
    for causality, names in expected.items():
        assert {v.name for v in md.modelVariables if v.causality == causality} == names, causality


@pytest.mark.parametrize("name", MODELS)
def test_model_structure_has_no_direct_feedthrough(built_fmu_dir, name):
    md = read_model_description(str(built_fmu_dir / f"{name}.fmu"))
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert [u.variable for u in md.outputs] == outputs
    assert all(u.dependencies == [] for u in md.outputs)
    assert [u.variable for u in md.initialUnknowns] == outputs
    state = name not in ENCRYPTED
    assert md.coSimulation.canGetAndSetFMUstate is state and md.coSimulation.canSerializeFMUstate is state


def _largest_bits(fmu, values):
    r = simulate_fmu(str(fmu), stop_time=0.2, start_values={"seed": 1, **values},
                     output=["maxPlaintextBits", "maxNoiseBits"])
    return int(r["maxPlaintextBits"][-1]), int(r["maxNoiseBits"][-1])


@pytest.mark.parametrize("name", sorted(ENCRYPTED))
def test_annotated_scale_and_degree_are_what_the_model_computes(built_fmu_dir, name):
    """The largest scale and degree the annotation declares, measured on the running model: with
    the plain backend, halving the resolution adds `scale` bits to the largest decrypted integer
    (|y| / Delta^scale); with dyer, one more bit of nu adds 2 * degree bits of noise (a degree-d
    product of fresh ciphertexts carries about kappa^(2d))."""
    fmu = built_fmu_dir / f"{name}.fmu"
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    outputs = root.findall("./VendorAnnotations/Tool[@name='EncDyn']/EncryptedOutputs/Output")
    assert outputs
    held = held_inputs(name)
    hint = (f"{name}: if inputs at 0 leave terms of its outputs at zero, hold them at values that "
            f"exercise every term: tests.heldInputs in {model_json(name)} (held now: {held or 'none'})")
    coarse = _largest_bits(fmu, {**held, "cipher": "plain", "resolution": 0.01})[0]
    fine = _largest_bits(fmu, {**held, "cipher": "plain", "resolution": 0.01 / 2**4})[0]
    scale = max(int(o.get("scale")) for o in outputs)
    assert fine - coarse == 4 * scale, f"halving the resolution 4 times added {fine - coarse} bits, " \
        f"expected 4 x scale {scale}. {hint}"
    low = _largest_bits(fmu, {**held, "cipher": "dyer", "lambda": 256, "rhoPrime": 25})[1]
    high = _largest_bits(fmu, {**held, "cipher": "dyer", "lambda": 256, "rhoPrime": 37})[1]
    degree = max(int(o.get("degree")) for o in outputs)
    assert round((high - low) / (2 * 12)) == degree, f"12 more bits of nu added {high - low} bits of " \
        f"noise, expected 2 x 12 x degree {degree}. {hint}"


# Powers of two: an output m resolution^scale is then exact in double at both resolutions.
COARSE, FINE = 2.0**-4, 2.0**-5


def _one_update(fmu: Path, names: list[str], values: dict[str, object]) -> list[float]:
    inst = Instance(fmu)
    try:
        inst.init(**values)
        inst.step(inst.get("Ts")[0])
        return inst.get(*names)
    finally:
        inst.close()


def _degree_scale_terms(coarse: float, fine: float) -> tuple[int, int, int]:
    """An output of the monomials backend at the two resolutions: halving the resolution
    multiplies it by 2^scale, and m = output / resolution^scale is the integer it decrypted."""
    scale = math.log2(coarse / fine)
    assert scale == int(scale) and scale >= 0, (coarse, fine)
    m = coarse / COARSE**scale
    assert m == int(m) and 0 < m < 2**53, m  # an exact integer, not a plaintext value
    degree, terms = monomials(int(m))
    return degree, int(scale), terms


@pytest.mark.parametrize("name", sorted(ENCRYPTED))
def test_annotated_degree_scale_and_terms_of_each_output_are_what_the_model_computes(
        built_fmu_dir, monomials_backend, monkeypatch, name):
    """Per decrypted output, run one update of the FMU with the monomials backend, which counts
    instead of encrypting (tests/backends/monomials.c): its degree, scale and number of terms
    come from the operations model.c performs, not from model.json."""
    monkeypatch.setenv("ENCDYN_CIPHER_PATH", str(monomials_backend))
    fmu = built_fmu_dir / f"{name}.fmu"
    annotated = {o.name: (o.degree, o.scale, o.terms) for o in read_annotation(fmu).outputs}
    assert annotated
    names = sorted(annotated)
    runs = [_one_update(fmu, names, {"cipher": "monomials", "diagnose": False, "resolution": r})
            for r in (COARSE, FINE)]
    measured = {n: _degree_scale_terms(c, f) for n, c, f in zip(names, *runs, strict=True)}
    assert measured == annotated


def test_encrypted_fmus_carry_the_cipher_library(built_fmu_dir):
    for name in ENCRYPTED:
        with zipfile.ZipFile(built_fmu_dir / f"{name}.fmu") as z:
            files = set(z.namelist())
        for lib in ("libcipher.so", "libcipher_dyer.so", "libcipher_plain.so", "libcipher_paillier.so"):
            assert f"binaries/linux64/{lib}" in files
        assert any(f.startswith("binaries/linux64/libgmp.so.") for f in files)
        assert any(f.startswith("binaries/linux64/libsodium.so.") for f in files)


def test_reference_doc_is_generated_and_current(repo_root, tmp_path):
    models = sorted(str(p) for p in (repo_root / "native_fmus").glob("*/model.json"))
    out = tmp_path / "fmus.md"
    gen = repo_root / "native_fmus" / "tools" / "gen_model.py"
    subprocess.run([sys.executable, str(gen), "docs", str(out), *models], check=True)
    assert out.read_text() == (repo_root / "docs" / "fmus.md").read_text(), "regenerate docs/fmus.md"


def test_call_order_and_variable_access_are_checked(built_fmu_dir):
    inst = Instance(built_fmu_dir / "DuffingPlain.fmu")
    try:
        assert call_fails(inst.slave.doStep, 0.0, 0.01)
        assert "fmi2DoStep must not be called in state 'instantiated'" in inst.messages()
        inst.init()
        assert call_fails(inst.set, alpha=2.0)
        assert "parameter 'alpha' cannot be set in state 'step complete'" in inst.messages()
        assert call_fails(inst.set, x=1.0)
        assert "'x' is an output and cannot be set" in inst.messages()
        assert call_fails(inst.slave.getInteger, [1])
        assert "value reference 1 is the Real variable 'alpha', not a Integer" in inst.messages()
        assert call_fails(inst.slave.doStep, 0.0, 0.015)
        assert "h = 0.015" in inst.messages() and "Ts = 0.01" in inst.messages()
    finally:
        inst.close()


@pytest.mark.parametrize("name", ["DuffingPlain", "DuffingEncrypted", "TeleopControllerPlain"])
def test_step_needing_too_many_updates_is_an_error_naming_ts_and_h(built_fmu_dir, name):
    # h / Ts = 1e298 updates: beyond the documented 1e9 per doStep (and beyond a long).
    inst = Instance(built_fmu_dir / f"{name}.fmu")
    try:
        inst.init(Ts=1e-300, **({"cipher": "plain"} if name in ENCRYPTED else {}))
        assert call_fails(inst.step, 0.01)
        log = inst.messages()
        assert "h = 0.01" in log and "Ts = 1e-300" in log and "more than the 1000000000 allowed" in log, log
    finally:
        inst.close()


def test_bad_plant_parameter_is_named(built_fmu_dir):
    inst = Instance(built_fmu_dir / "TeleopRemotePlant.fmu")
    try:
        assert call_fails(inst.init, hInt=0.0)
        assert "parameter hInt = 0 must be > 0" in inst.messages()
    finally:
        inst.close()


@pytest.mark.parametrize("name", ["TeleopLocalPlant", "TeleopRemotePlant"])
def test_step_needing_too_many_internal_steps_is_an_error_naming_hint(built_fmu_dir, name):
    # h / hInt = 1e297 RK4 steps: beyond the documented 1e9 per doStep (it ran one RK4 step).
    inst = Instance(built_fmu_dir / f"{name}.fmu")
    try:
        inst.init(hInt=1e-300)
        assert call_fails(inst.step, 0.001)
        log = inst.messages()
        assert "parameter hInt = 1e-300" in log and "h = 0.001" in log and "1000000000" in log, log
    finally:
        inst.close()


@pytest.mark.parametrize(
    "name", ["DuffingPlain", "TeleopLocalPlant", "TeleopRemotePlant", "TeleopControllerPlain"]
)
def test_fmu_state_round_trips(built_fmu_dir, name):
    inst = Instance(built_fmu_dir / f"{name}.fmu")
    md = inst.md
    h = float(md.defaultExperiment.stepSize)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    try:
        inst.init()

        def run(n: int) -> list[list[float]]:
            rows = []
            for k in range(n):
                inst.set(**{u: 0.3 * (k % 3) - 0.2 for u in inputs})
                inst.step(h)
                rows.append(inst.get(*outputs))
            return rows

        run(150)
        saved, t_saved = inst.slave.getFMUstate(), inst.time
        first = run(200)
        inst.slave.setFMUstate(saved)
        inst.time = t_saved
        assert run(200) == first
        blob = inst.slave.serializeFMUstate(saved)
        restored = inst.slave.deSerializeFMUstate(blob)
        inst.slave.setFMUstate(restored)
        inst.time = t_saved
        assert run(200) == first
        inst.slave.freeFMUstate(saved)
        inst.slave.freeFMUstate(restored)
    finally:
        inst.close()


def test_deserialize_refuses_a_state_field_that_is_not_one_known_state(built_fmu_dir):
    # The serialized header starts {uint32 magic, uint32 state}; the state is one bit of FmuState
    # (1 instantiated ... 32 error). A blob claiming several states would let every call pass.
    inst = Instance(built_fmu_dir / "DuffingPlain.fmu")
    try:
        inst.init()
        saved = inst.slave.getFMUstate()
        blob = bytes(inst.slave.serializeFMUstate(saved))
        assert int.from_bytes(blob[4:8], "little") == 4  # step complete
        for bad in (0, 3, 0x24, 0x3F, 0x40, 0x80000004):
            crafted = blob[:4] + bad.to_bytes(4, "little") + blob[8:]
            assert call_fails(inst.slave.deSerializeFMUstate, crafted), hex(bad)
            assert "are not a serialized state of DuffingPlain" in inst.messages()
        restored = inst.slave.deSerializeFMUstate(blob[:4] + (16).to_bytes(4, "little") + blob[8:])
        inst.slave.setFMUstate(restored)  # a single known state is accepted: now terminated
        assert call_fails(inst.step, 0.01)
        assert "fmi2DoStep must not be called in state 'terminated'" in inst.messages()
        inst.slave.freeFMUstate(saved)
        inst.slave.freeFMUstate(restored)
    finally:
        inst.close()


def test_encrypted_fmu_refuses_state(built_fmu_dir):
    inst = Instance(built_fmu_dir / "DuffingEncrypted.fmu")
    try:
        inst.init(cipher="plain")
        assert call_fails(inst.slave.getFMUstate)
        assert 'canGetAndSetFMUstate="false"' in inst.messages()
    finally:
        inst.close()
