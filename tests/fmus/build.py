"""Builds the test FMUs of tests/fmus/testblock.c with gcc into a directory (test fixture helper).

TestHold and TestGain share the C source; TestGain declares that y depends on u directly.
TestLimbs4 and TestLimbs3 are TestHold with Integer arrays w[1..L] in and z[1..L] out (L = 4, 3),
shaped as ciphertexts cross FMU boundaries, and an Integer parameter stride (z = w + stride n).
`write_model_exchange_only` makes an archive that is an FMU but not Co-Simulation.
"""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import fmpy

HERE = Path(__file__).resolve().parent
FMI_HEADERS = Path(fmpy.__file__).parent / "c-code"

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
    ins = tuple((f"w[{i}]", "input", "discrete", "Integer", "0") for i in range(1, limbs + 1))
    outs = tuple((f"z[{i}]", "output", "discrete", "Integer", None) for i in range(1, limbs + 1))
    return (*ins, *outs, ("stride", "parameter", "fixed", "Integer", "1"))


def _model_description(name: str, feedthrough: bool, interface: str, limbs: int = 0) -> str:
    deps = "1" if feedthrough else ""
    table = _VARIABLE_TABLE + _limb_table(limbs)
    variables = "\n".join(_variable(vr, *v) for vr, v in enumerate(table))
    # ModelStructure indices are 1-based positions in ModelVariables
    limb_outputs = [len(_VARIABLE_TABLE) + limbs + i for i in range(1, limbs + 1)]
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
    subprocess.run(
        ["gcc", "-std=c11", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC",
         f"-I{FMI_HEADERS}", *flags, str(HERE / "testblock.c"), "-o", str(so)],
        check=True, capture_output=True, text=True,
    )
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
