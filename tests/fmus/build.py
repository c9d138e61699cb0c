"""Builds the test FMUs of tests/fmus with gcc into a directory (test fixture helper).

TestHold and TestGain (testblock.c) share the C source; TestGain declares that y depends on u
directly. TestLimbs4 and TestLimbs3 are TestHold with Integer arrays w[1..L] in and z[1..L] out
(L = 4, 3), shaped as ciphertexts cross FMU boundaries, and an Integer parameter stride
(z = w + stride n). `write_model_exchange_only` makes an archive that is an FMU but not
Co-Simulation. `build_interop` builds stair.c over the native framework (native_fmus/framework)
under three names that behave like other tools' FMUs: TestStair ends its simulation through
fmi2Discard + fmi2Terminated, TestOnce claims canBeInstantiatedOnlyOncePerProcess, TestTool
needsExecutionTool.
"""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import fmpy

from encdyn.paths import REPO_ROOT

HERE = Path(__file__).resolve().parent
FMI_HEADERS = Path(fmpy.__file__).parent / "c-code"
FRAMEWORK = REPO_ROOT / "native_fmus" / "framework"
GEN_MODEL = REPO_ROOT / "native_fmus" / "tools" / "gen_model.py"
_GCC = ["gcc", "-std=c11", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC"]

# name, causality, variability, type, start (None: initial="calculated"); the value reference is
# the position, as testblock.c numbers them
_VARIABLE_TABLE = (
    ("u", "input", "continuous", "Real", "0"),
    ("y", "output", "continuous", "Real", None),
    ("k", "parameter", "fixed", "Real", "1"),
    ("c", "parameter", "fixed", "Real", "0"),
    ("r", "parameter", "fixed", "Real", "0"),
    ("failTime", "parameter", "fixed", "Real", "1e300"),
    ("failStatus", "parameter", "fixed", "Integer", "3"),
    ("n", "output", "discrete", "Integer", None),
    ("label", "parameter", "fixed", "String", "none"),
    ("enabled", "parameter", "fixed", "Boolean", "true"),
)


def _variable(vr: int, name: str, causality: str, variability: str, kind: str, start: str | None) -> str:
    initial = ' initial="calculated"' if start is None else ""
    value = f"<{kind}/>" if start is None else f'<{kind} start="{start}"/>'
    return (f'    <ScalarVariable name="{name}" valueReference="{vr}" causality="{causality}" '
            f'variability="{variability}"{initial}>\n      {value}</ScalarVariable>')


def _limb_table(limbs: int) -> tuple[tuple[str, str, str, str, str | None], ...]:
    if not limbs:
        return ()
    ins = tuple((f"w[{i}]", "input", "discrete", "Integer", "0") for i in range(1, limbs + 1))
    outs = tuple((f"z[{i}]", "output", "discrete", "Integer", None) for i in range(1, limbs + 1))
    return (*ins, *outs, ("stride", "parameter", "fixed", "Integer", "1"),
            ("key", "parameter", "fixed", "Integer", "0"), ("keyId", "output", "discrete", "Integer", None),
            ("publicFile", "parameter", "fixed", "String", ""))


def _model_description(name: str, feedthrough: bool, interface: str, limbs: int = 0) -> str:
    deps = "1" if feedthrough else ""
    table = _VARIABLE_TABLE + _limb_table(limbs)
    variables = "\n".join(_variable(vr, *v) for vr, v in enumerate(table))
    # ModelStructure indices are 1-based positions in ModelVariables
    limb_outputs = [len(_VARIABLE_TABLE) + limbs + i for i in range(1, limbs + 1)]
    limb_outputs += [len(_VARIABLE_TABLE) + 2 * limbs + 3] if limbs else []  # keyId
    unknowns = "".join(f'\n      <Unknown index="{i}" dependencies=""/>' for i in limb_outputs)
    initial = "".join(f'\n      <Unknown index="{i}"/>' for i in limb_outputs)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="{{encdyn-test-{name}}}"
    variableNamingConvention="structured" numberOfEventIndicators="0">
  {interface}
  <ModelVariables>
{variables}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="{deps}"/>
      <Unknown index="8" dependencies=""/>{unknowns}
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="8"/>{initial}
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def build_block(out_dir: Path, name: str, feedthrough: bool, limbs: int = 0) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    so = out_dir / f"{name}.so"
    flags = ["-DFEEDTHROUGH"] if feedthrough else []
    flags += [f"-DLIMBS={limbs}"] if limbs else []
    subprocess.run([*_GCC, f"-I{FMI_HEADERS}", *flags, str(HERE / "testblock.c"), "-o", str(so)],
                   check=True, capture_output=True, text=True)
    interface = (f'<CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true" '
                 'canBeInstantiatedOnlyOncePerProcess="false"/>')
    fmu = out_dir / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", _model_description(name, feedthrough, interface, limbs))
        z.write(so, f"binaries/linux64/{name}.so")
    so.unlink()
    return fmu


def write_model_exchange_only(out_dir: Path) -> Path:
    fmu = out_dir / "OnlyME.fmu"
    interface = '<ModelExchange modelIdentifier="OnlyME"/>'
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", _model_description("OnlyME", False, interface))
    return fmu


def build_all(out_dir: Path) -> dict[str, Path]:
    return {
        "TestHold": build_block(out_dir, "TestHold", feedthrough=False),
        "TestGain": build_block(out_dir, "TestGain", feedthrough=True),
        "TestLimbs4": build_block(out_dir, "TestLimbs4", feedthrough=False, limbs=4),
        "TestLimbs3": build_block(out_dir, "TestLimbs3", feedthrough=False, limbs=3),
        "OnlyME": write_model_exchange_only(out_dir),
    }


def build_native(out_dir: Path, name: str, flags: tuple[str, ...] = ()) -> Path:
    """stair.c as the FMU `name` with the given capability flags set to true, generated and
    compiled as native_fmus/ builds its models (the model description from a model.json)."""
    work = out_dir / name
    work.mkdir(parents=True, exist_ok=True)
    model = json.loads((HERE / "stair.json").read_text())
    model.update(name=name, **dict.fromkeys(flags, True))
    (work / "model.json").write_text(json.dumps(model))
    subprocess.run([sys.executable, str(GEN_MODEL), "build", str(work / "model.json"), str(work)],
                   check=True, capture_output=True, text=True)
    so = work / f"{name}.so"
    subprocess.run([*_GCC, f"-I{FRAMEWORK}", f"-I{work}", f'-DVARS_H="{name}_vars.h"',
                    str(HERE / "stair.c"), str(FRAMEWORK / "fmu.c"), "-o", str(so), "-lm"],
                   check=True, capture_output=True, text=True)
    fmu = out_dir / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(work / "modelDescription.xml", "modelDescription.xml")
        z.write(so, f"binaries/linux64/{name}.so")
    return fmu


def build_interop(out_dir: Path) -> dict[str, Path]:
    return {
        "TestStair": build_native(out_dir, "TestStair"),
        "TestOnce": build_native(out_dir, "TestOnce", ("canBeInstantiatedOnlyOncePerProcess",)),
        "TestTool": build_native(out_dir, "TestTool", ("needsExecutionTool",)),
    }


_XML_HEAD = '<?xml version="1.0" encoding="UTF-8"?>\n'
_OTHER_VERSIONS = {
    "1.0": """<fmiModelDescription fmiVersion="1.0" modelName="Fmi1" modelIdentifier="Fmi1"
    guid="{encdyn-test-fmi1}" numberOfContinuousStates="0" numberOfEventIndicators="0">
  <ModelVariables><ScalarVariable name="y" valueReference="0" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <Implementation><CoSimulation_StandAlone><Capabilities/></CoSimulation_StandAlone></Implementation>
</fmiModelDescription>""",
    "3.0": """<fmiModelDescription fmiVersion="3.0" modelName="Fmi3" instantiationToken="{encdyn-test-fmi3}">
  <CoSimulation modelIdentifier="Fmi3"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="y" valueReference="1" causality="output"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="1"/></ModelStructure>
</fmiModelDescription>""",
}


def write_other_version(out_dir: Path, version: str) -> Path:
    """A Co-Simulation FMU archive of FMI `version` (1.0 or 3.0): a model description only."""
    fmu = out_dir / f"Fmi{version[0]}.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", _XML_HEAD + _OTHER_VERSIONS[version])
    return fmu
