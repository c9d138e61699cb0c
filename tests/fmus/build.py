"""Builds the test FMUs of tests/fmus/testblock.c with gcc into a directory (test fixture helper).

TestHold and TestGain share the C source; TestGain declares that y depends on u directly.
`write_model_exchange_only` makes an archive that is an FMU but not Co-Simulation.
"""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import fmpy

HERE = Path(__file__).resolve().parent
FMI_HEADERS = Path(fmpy.__file__).parent / "c-code"

_VARIABLES = """\
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous">
      <Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous"
      initial="calculated">
      <Real/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed">
      <Real start="1"/></ScalarVariable>
    <ScalarVariable name="c" valueReference="3" causality="parameter" variability="fixed">
      <Real start="0"/></ScalarVariable>
    <ScalarVariable name="r" valueReference="4" causality="parameter" variability="fixed">
      <Real start="0"/></ScalarVariable>
    <ScalarVariable name="failTime" valueReference="5" causality="parameter" variability="fixed">
      <Real start="1e300"/></ScalarVariable>
    <ScalarVariable name="failStatus" valueReference="6" causality="parameter" variability="fixed">
      <Integer start="3"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="7" causality="output" variability="discrete"
      initial="calculated">
      <Integer/></ScalarVariable>
    <ScalarVariable name="label" valueReference="8" causality="parameter" variability="fixed">
      <String start="none"/></ScalarVariable>
    <ScalarVariable name="enabled" valueReference="9" causality="parameter" variability="fixed">
      <Boolean start="true"/></ScalarVariable>"""


def _model_description(name: str, feedthrough: bool, interface: str) -> str:
    deps = "1" if feedthrough else ""
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="{{encdyn-test-{name}}}"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  {interface}
  <ModelVariables>
{_VARIABLES}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="{deps}"/>
      <Unknown index="8" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="8"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def build_block(out_dir: Path, name: str, feedthrough: bool) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    so = out_dir / f"{name}.so"
    flags = ["-DFEEDTHROUGH"] if feedthrough else []
    subprocess.run(
        ["gcc", "-std=c11", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC",
         f"-I{FMI_HEADERS}", *flags, str(HERE / "testblock.c"), "-o", str(so)],
        check=True, capture_output=True, text=True,
    )
    interface = (f'<CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true" '
                 'canBeInstantiatedOnlyOncePerProcess="false"/>')
    fmu = out_dir / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", _model_description(name, feedthrough, interface))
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
        "OnlyME": write_model_exchange_only(out_dir),
    }
