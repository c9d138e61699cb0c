"""The FMI 3.0 twins of the native FMUs (<Model>_fmi3.fmu, built from the same model.json and
model.c): FMI validation, the same variables as the FMI 2.0 FMU (a ciphertext one Binary of
4 wireLimbs bytes instead of wireLimbs Integers), trajectories under FMPy's own simulate_fmu equal
to the FMI 2.0 twin's bit for bit, Binary values checked against maxSize, and what FMI 3.0 offers
that these FMUs refuse (event mode), with the refusal named."""

from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu
from fmu_helpers import ENCRYPTED, MODELS, SPLIT_MODELS
from fmu_support import valgrind_driver

ALL = MODELS + SPLIT_MODELS
MIME = "application/x-encdyn-ciphertext; layout=wire-limbs32"


def twin(d, name: str):
    return d / f"{name}.fmu", d / f"{name}_fmi3.fmu"


@pytest.mark.parametrize("name", ALL)
def test_validates(built_fmu_dir, name):
    assert validate_fmu(str(built_fmu_dir / f"{name}_fmi3.fmu")) == []


def binaries(fmu) -> dict[str, dict[str, str]]:
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return {v.get("name"): dict(v.attrib) for v in root.iter("Binary")}


@pytest.mark.parametrize("name", ALL)
def test_same_variables_a_ciphertext_is_one_binary(built_fmu_dir, name):
    fmi2, fmi3 = (read_model_description(str(p)) for p in twin(built_fmu_dir, name))
    assert fmi3.fmiVersion == "3.0" and fmi3.modelName == fmi2.modelName == name
    assert fmi3.coSimulation is not None and fmi3.modelExchange is None
    limbs: dict[str, int] = {}
    expected = {}
    for v in fmi2.modelVariables:
        if v.name.endswith("]"):
            array = v.name.split("[")[0]
            limbs[array] = limbs.get(array, 0) + 1
            expected[array] = (v.causality, "Binary")
        else:
            expected[v.name] = (v.causality, {"Real": "Float64", "Integer": "Int32"}.get(v.type, v.type))
    got = {v.name: (v.causality, v.type) for v in fmi3.modelVariables if v.causality != "independent"}
    assert got == expected
    shown = binaries(twin(built_fmu_dir, name)[1])
    assert {n: (b["mimeType"], int(b["maxSize"])) for n, b in shown.items()} == {
        n: (MIME, 4 * k) for n, k in limbs.items()}


@pytest.mark.parametrize("name", MODELS)
def test_fmpy_simulates_the_twins_bit_for_bit(built_fmu_dir, name):
    start = {"seed": 7} if name in ENCRYPTED else {}
    a, b = (simulate_fmu(str(p), start_values=start) for p in twin(built_fmu_dir, name))
    assert a.dtype.names == b.dtype.names and len(a) == len(b) > 100
    for column in a.dtype.names:
        assert np.array_equal(a[column], b[column]), column


class Slave3:
    """One FMI 3.0 instance through FMPy, its log kept."""

    def __init__(self, fmu, event_mode: bool = False, log: list[str] | None = None) -> None:
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log: list[str] = [] if log is None else log
        self.slave = FMU3Slave(guid=self.md.guid, unzipDirectory=extract(str(fmu)),
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="t")
        self.slave.instantiate(eventModeUsed=event_mode,
                               logMessage=lambda env, status, category, message: self.log.append(
                                   message.decode()))


def test_a_binary_larger_than_its_max_size_is_refused_naming_it(built_fmu_dir, repo_root):
    s = Slave3(built_fmu_dir / "TeleopControllerCloud_fmi3.fmu")
    s.slave.setString([s.vr["publicFile"]], [str(repo_root / "examples/keys/teleop_split.pub")])
    s.slave.enterInitializationMode(startTime=0.0)
    with pytest.raises(FMICallException):
        s.slave.setBinary([s.vr["cxm"]], [bytes(89)])
    assert any("'cxm' got a value of 89 bytes, more than its maxSize of 88 bytes" in m for m in s.log)
    # a shorter value is the ciphertext without its trailing zeros: set, then read back the same
    s.slave.setBinary([s.vr["cxm"]], [b""])
    s.slave.exitInitializationMode()
    assert s.slave.getBinary([s.vr["ctau_m"]]) == [b""]  # nothing has arrived: the outputs stay empty
    s.slave.terminate()
    s.slave.freeInstance()


def test_event_mode_is_refused_with_its_reason(built_fmu_dir):
    log: list[str] = []
    with pytest.raises(Exception, match="Failed to instantiate"):
        Slave3(built_fmu_dir / "DuffingPlain_fmi3.fmu", event_mode=True, log=log)
    assert log == ["fmi3InstantiateCoSimulation: event mode is not supported (hasEventMode=false): "
                   "instantiate with eventModeUsed = false"]


def test_what_these_fmus_lack_is_refused_naming_it(built_fmu_dir):
    s = Slave3(built_fmu_dir / "DuffingPlain_fmi3.fmu")
    s.slave.enterInitializationMode(startTime=0.0)
    s.slave.exitInitializationMode()
    with pytest.raises(FMICallException):
        s.slave.getFloat32([s.vr["x"]])
    with pytest.raises(FMICallException):
        s.slave.enterEventMode()
    assert "fmi3GetFloat32: unknown value reference" in s.log[0] and "no Float32 variable" in s.log[0]
    assert "fmi3EnterEventMode is not supported: Co-Simulation without event mode" in s.log[1]
    s.slave.terminate()
    s.slave.freeInstance()


@pytest.mark.parametrize(("name", "public", "steps"), [
    ("DuffingPlain", False, 100), ("TeleopControllerEncrypted", False, 20),
    ("TeleopKeyHolderLocal", False, 0), ("TeleopControllerCloud", True, 5)])
def test_fmi3_life_cycles_leak_nothing(built_fmu_dir, built_lib_dir, repo_root, name, public, steps):
    """fmu_driver through the FMI 3.0 functions under valgrind: three instantiate-to-free cycles, a
    key holder without a step (nothing to decrypt), an evaluator stepping on empty inputs."""
    params = {"publicFile": str(repo_root / "examples" / "keys" / "teleop_split.pub")} if public else {}
    h = read_model_description(str(built_fmu_dir / f"{name}_fmi3.fmu")).defaultExperiment.stepSize
    out = valgrind_driver(built_fmu_dir, built_lib_dir, repo_root, f"{name}_fmi3", params,
                          "--cycles", "3", "--steps", str(steps), "--h", str(h))
    assert out.strip() == '{"cycles": 3}'
