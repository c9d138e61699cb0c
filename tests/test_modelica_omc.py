"""The OpenModelica export path.

Without omc: the omc script that scripts/export_omc.sh generates (encdyn.omc_export) holds the
exact buildModelFMU call of every contract model, after loading the library, and stops omc with its
own messages at the first failure.

With omc (marker `omc`, skipped otherwise): export_omc.sh builds the OpenModelica FMUs, which must
declare the native FMUs' variables and follow their trajectories within the tolerances below.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from encdyn import omc_export
from encdyn.errors import UserError
from encdyn.paths import REPO_ROOT

LIB = REPO_ROOT / "modelica" / "EncDyn"
CONTRACT = ["DuffingPlain", "DuffingEncrypted", "TeleopLocalPlant", "TeleopRemotePlant",
            "TeleopControllerPlain", "TeleopControllerEncrypted", "TeleopKeyHolderLocal",
            "TeleopKeyHolderRemote", "TeleopControllerCloud", "DuffingSensor", "DuffingCloudUpdate"]


def build_call(model: str) -> str:
    return (f'fmu := buildModelFMU(EncDyn.FMUs.{model}, version="2.0", fmuType="cs", '
            f'fileNamePrefix="{model}");')


@pytest.fixture
def script(tmp_path: Path) -> list[str]:
    out = tmp_path / "fmus"
    return omc_export.mos_script(LIB, out, omc_export.contract_models(LIB)).splitlines()


def test_contract_models_come_from_package_order() -> None:
    assert omc_export.contract_models(LIB) == CONTRACT


def test_script_builds_each_contract_model_once_with_the_exact_call(script: list[str]) -> None:
    calls = [line for line in script if "buildModelFMU(" in line]
    assert calls == [build_call(m) for m in CONTRACT]


def test_script_loads_the_library_and_sets_cvode_before_building(script: list[str], tmp_path: Path) -> None:
    first_build = script.index(build_call(CONTRACT[0]))
    load = script.index(f'ok := loadFile("{LIB / "package.mo"}");')
    flags = script.index('ok := setCommandLineOptions("--fmiFlags=s:cvode");')
    cd = script.index(f'cd("{tmp_path / "fmus"}");')
    assert flags < load < cd < first_build


def test_script_stops_with_omc_messages_after_each_failed_call(script: list[str]) -> None:
    for i, line in enumerate(script):
        if line.startswith(("ok := ", "fmu := ")):
            failed = "not ok" if line.startswith("ok") else 'fmu == ""'
            assert script[i + 1:i + 5] == [f"if {failed} then", "  print(getErrorString());", "  exit(1);",
                                           "end if;"], line


def test_paths_are_modelica_string_literals() -> None:
    assert omc_export.modelica_string('/a "b"\\c') == '"/a \\"b\\"\\\\c"'


def test_command_line_writes_the_same_script(tmp_path: Path) -> None:
    target = tmp_path / "export.mos"
    subprocess.run([sys.executable, "-m", "encdyn.omc_export", "script", "--library", str(LIB),
                    "--out", str(tmp_path), "--script", str(target)], check=True, cwd=REPO_ROOT)
    assert target.read_text() == omc_export.mos_script(LIB, tmp_path, CONTRACT)


def test_missing_package_order_is_named(tmp_path: Path) -> None:
    with pytest.raises(UserError, match=r"FMUs/package.order: missing"):
        omc_export.contract_models(tmp_path)


def test_resources_only_copies_the_built_library_and_header(built_lib_dir: Path) -> None:
    subprocess.run(["bash", "scripts/export_omc.sh", "--resources-only"], cwd=REPO_ROOT, check=True,
                   capture_output=True)
    copied = {p.name for p in (LIB / "Resources" / "Library" / "linux64").iterdir()}
    built = {p.name for p in built_lib_dir.iterdir()
             if p.name.startswith(("libcipher", "libgmp", "libsodium"))}
    assert copied == built and {"libcipher.so", "libcipher_dyer.so"} <= copied
    header = (LIB / "Resources" / "Include" / "cipher.h").read_bytes()
    assert header == (REPO_ROOT / "cipher_c" / "include" / "cipher.h").read_bytes()


def rezip_without(src: Path, dst: Path, drop: str) -> None:
    with zipfile.ZipFile(src) as z, zipfile.ZipFile(dst, "w") as out:
        for name in z.namelist():
            if drop not in name:
                out.writestr(z.getinfo(name), z.read(name))


def test_bundle_adds_the_cipher_libraries_and_the_fmu_runs(built_fmu_dir: Path, built_lib_dir: Path,
                                                           tmp_path: Path) -> None:
    # An FMU as omc leaves it: the model binary linking libcipher.so, no backends beside it.
    fmu = tmp_path / "DuffingEncrypted.fmu"
    rezip_without(built_fmu_dir / "DuffingEncrypted.fmu", fmu, "/lib")
    libs = omc_export.bundled_libraries(built_lib_dir)
    omc_export.bundle_fmu(fmu, libs)
    with zipfile.ZipFile(fmu) as z:
        for lib in libs:
            assert z.read(f"binaries/linux64/{lib.name}") == lib.read_bytes()
    result = simulate_fmu(str(fmu), stop_time=0.05, output_interval=0.01, start_values={"seed": 1},
                          output=["x", "overflowEvents"])
    assert result["x"][0] == 1.0 and result["overflowEvents"][-1] == 0


def test_bundled_libraries_are_the_cipher_gmp_and_sodium_ones(tmp_path: Path) -> None:
    for name in ("libcipher.so", "libcipher_dyer.so", "libgmp.so.10", "libsodium.so.23", "DuffingPlain.so"):
        (tmp_path / name).write_bytes(b"")
    assert [p.name for p in omc_export.bundled_libraries(tmp_path)] == [
        "libcipher.so", "libcipher_dyer.so", "libgmp.so.10", "libsodium.so.23"]
    (tmp_path / "libcipher.so").unlink()
    with pytest.raises(UserError, match=r"no libcipher\.so"):
        omc_export.bundled_libraries(tmp_path)


def test_bundle_names_a_file_that_is_not_an_fmu(tmp_path: Path) -> None:
    (tmp_path / "X.fmu").write_text("not a zip")
    cmd = [sys.executable, "-m", "encdyn.omc_export", "bundle", "--libs", str(tmp_path),
           str(tmp_path / "X.fmu")]
    result = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True, check=False)
    assert result.returncode != 0 and "Traceback" not in result.stderr
    assert "no libcipher.so" in result.stderr  # the library directory is checked first
    (tmp_path / "libcipher.so").write_bytes(b"")
    with pytest.raises(UserError, match=r"X\.fmu: not an FMU"):
        omc_export.bundle_fmu(tmp_path / "X.fmu", [])


def test_bundle_refuses_a_binary_that_would_not_find_its_libraries(tmp_path: Path) -> None:
    (tmp_path / "m.c").write_text("int m(void) { return 0; }\n")
    so = tmp_path / "M.so"
    subprocess.run(["gcc", "-shared", "-fPIC", "-o", str(so), str(tmp_path / "m.c")], check=True)
    fmu = tmp_path / "M.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(so, "binaries/linux64/M.so")
    with pytest.raises(UserError, match=r"M.so has no RUNPATH \$ORIGIN"):
        omc_export.bundle_fmu(fmu, [])


def run_export_with_stub_omc(tmp_path: Path, body: str) -> subprocess.CompletedProcess:
    """scripts/export_omc.sh with `omc` replaced by a stub (its plumbing, not OpenModelica)."""
    stub = tmp_path / "bin" / "omc"
    stub.parent.mkdir()
    stub.write_text("#!/usr/bin/env bash\n" + body)
    stub.chmod(0o755)
    env = {**os.environ, "PATH": f"{stub.parent}:{os.environ['PATH']}"}
    return subprocess.run(["bash", "scripts/export_omc.sh", "--out", str(tmp_path / "out")], cwd=REPO_ROOT,
                          env=env, capture_output=True, text=True, check=False)


def test_export_stops_with_omc_messages(tmp_path: Path) -> None:
    result = run_export_with_stub_omc(tmp_path, 'echo "[Context.mo:15:3] Error: from omc"\nexit 1\n')
    assert result.returncode == 1
    assert "[Context.mo:15:3] Error: from omc" in result.stderr and "omc failed" in result.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_export_bundles_what_omc_made_into_out(tmp_path: Path, built_fmu_dir: Path) -> None:
    # The stub checks that it was handed the generated script and leaves FMUs as omc would:
    # model binaries without the cipher libraries beside them.
    stripped = tmp_path / "made"
    stripped.mkdir()
    for model in CONTRACT:
        rezip_without(built_fmu_dir / f"{model}.fmu", stripped / f"{model}.fmu", "/lib")
    body = (f'grep -qF \'{build_call("DuffingPlain")}\' "$1" || exit 3\n'
            f'cp {stripped}/*.fmu .\n')
    result = run_export_with_stub_omc(tmp_path, body)
    assert result.returncode == 0, result.stderr
    for model in CONTRACT:
        with zipfile.ZipFile(tmp_path / "out" / f"{model}.fmu") as z:
            assert "binaries/linux64/libcipher_dyer.so" in z.namelist(), model


def test_export_refuses_a_missing_fmu(tmp_path: Path, built_fmu_dir: Path) -> None:
    body = f"cp {built_fmu_dir}/DuffingPlain.fmu .\n"
    result = run_export_with_stub_omc(tmp_path, body)
    assert result.returncode == 1 and "omc made 1 FMUs, expected 11" in result.stderr


# ---- cross-check with OpenModelica -------------------------------------------------------------

# Tolerances, and why:
# Duffing plain: the same floating-point operations in the same order -> 1e-12.
# Duffing encrypted: the same fixed-point encoding of the same values; decryptions are exact, so
#   only a one-ulp difference of x^3 before rounding to the resolution can differ -> 1e-6.
# Teleoperation: CVODE (OpenModelica) against RK4 at hInt = 1 ms (native), with friction stops
#   handled as events -> 2 mm in position, 2 cm/s in velocity, 0.5 N in the forces, over 4 s.
DUFFING_TOL = {"DuffingPlain": 1e-12, "DuffingEncrypted": 1e-6}
TELEOP_TOL = {"x": 2e-3, "v": 2e-2, "tau": 0.5}
OMC = shutil.which("omc")


START = {"Real": float, "Integer": int, "Boolean": lambda s: str(s).lower() in ("true", "1"), "String": str}


def interface(fmu: Path) -> dict[str, tuple]:
    """The contract part of a model description: an output's start value is not part of it, and
    start values compare as values (exporters write 1 or 1.0)."""
    return {v.name: (v.causality, v.variability, v.type,
                     None if v.causality == "output" or v.start is None else START[v.type](v.start), v.unit)
            for v in read_model_description(str(fmu)).modelVariables
            if v.causality in ("parameter", "input", "output")}


def duffing(fmu: Path) -> np.ndarray:
    return simulate_fmu(str(fmu), stop_time=20.0, output_interval=0.01, start_values={"seed": 3}
                        if "Encrypted" in fmu.name else {}, output=["x", "v"])


def teleop(directory: Path, controller: str, h: float = 0.004, stop: float = 4.0) -> dict[str, np.ndarray]:
    """A Jacobi master over local plant, controller and remote plant (outputs of the previous
    communication point are the inputs of the next step)."""
    names = ["TeleopLocalPlant", controller, "TeleopRemotePlant"]
    md = {n: read_model_description(str(directory / f"{n}.fmu")) for n in names}
    vr = {n: {v.name: v.valueReference for v in md[n].modelVariables} for n in names}
    fmus = {}
    for n in names:
        unzipped = Path(str(directory / f"{n}.fmu") + ".d")
        shutil.rmtree(unzipped, ignore_errors=True)
        shutil.unpack_archive(str(directory / f"{n}.fmu"), unzipped, "zip")
        fmus[n] = FMU2Slave(guid=md[n].guid, unzipDirectory=str(unzipped),
                            modelIdentifier=md[n].coSimulation.modelIdentifier, instanceName=n)
        fmus[n].instantiate()
        fmus[n].setupExperiment(startTime=0.0)
    local, ctrl, remote = (fmus[n] for n in names)

    def get(n: str, var: str) -> float:
        return fmus[n].getReal([vr[n][var]])[0]

    def feed() -> None:
        for side, plant in (("m", "TeleopLocalPlant"), ("s", "TeleopRemotePlant")):
            ctrl.setReal([vr[controller][f"{q}{side}"] for q in "xva"], [get(plant, q) for q in "xva"])

    if "Encrypted" in controller:
        ctrl.setInteger([vr[controller]["seed"]], [3])
    for plant in (local, remote):
        plant.enterInitializationMode()
        plant.exitInitializationMode()
    ctrl.enterInitializationMode()
    feed()
    ctrl.exitInitializationMode()
    rows, t = [], 0.0
    for _ in range(round(stop / h)):
        tau = (get(controller, "tau_m"), get(controller, "tau_s"))
        feed()
        local.setReal([vr["TeleopLocalPlant"]["tau"]], [tau[0]])
        remote.setReal([vr["TeleopRemotePlant"]["tau"]], [tau[1]])
        for f in fmus.values():
            f.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
        rows.append([get("TeleopLocalPlant", "x"), get("TeleopRemotePlant", "x"),
                     get("TeleopLocalPlant", "v"), get("TeleopRemotePlant", "v"), *tau])
    for f in fmus.values():
        f.terminate()
        f.freeInstance()
    data = np.array(rows)
    return {"x": data[:, 0:2], "v": data[:, 2:4], "tau": data[:, 4:6]}


@pytest.mark.omc
@pytest.mark.skipif(OMC is None, reason="OpenModelica (omc) is not installed")
def test_openmodelica_fmus_match_the_native_ones(built_fmu_dir: Path, tmp_path: Path) -> None:
    result = subprocess.run(["bash", "scripts/export_omc.sh", "--out", str(tmp_path)], cwd=REPO_ROOT,
                            capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stdout + result.stderr
    for model in CONTRACT:
        assert interface(tmp_path / f"{model}.fmu") == interface(built_fmu_dir / f"{model}.fmu"), model
    for model, tol in DUFFING_TOL.items():
        ours, native = duffing(tmp_path / f"{model}.fmu"), duffing(built_fmu_dir / f"{model}.fmu")
        np.testing.assert_allclose(ours["time"], native["time"])
        for var in ("x", "v"):
            np.testing.assert_allclose(ours[var], native[var], rtol=0, atol=tol, err_msg=f"{model}.{var}")
    for controller in ("TeleopControllerPlain", "TeleopControllerEncrypted"):
        ours, native = teleop(tmp_path, controller), teleop(built_fmu_dir, controller)
        for key, tol in TELEOP_TOL.items():
            np.testing.assert_allclose(ours[key], native[key], rtol=0, atol=tol,
                                       err_msg=f"{controller}: {key}")
