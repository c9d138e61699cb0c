"""Facts read from an FMU's model description: its variables, their typed start values,
direct feedthrough, and checking a value a user gives for one of its variables.

The graph loader, the FMU cache, the master, the sweep checks and `encdyn inspect` share these;
none of them needs a graph.
"""

from __future__ import annotations

import json
import math
import zipfile
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from encdyn import limits
from encdyn.errors import UserError, quoted

if TYPE_CHECKING:  # fmpy is imported where used: `encdyn --help` does not need it
    from fmpy.model_description import ModelDescription, ModelVariable

FMI_INT_MIN, FMI_INT_MAX = -(2**31), 2**31 - 1  # fmi2Integer is a C int


def variables_of(md: ModelDescription) -> dict[str, ModelVariable]:
    return {v.name: v for v in md.modelVariables}


def start_value(v: ModelVariable) -> Any:
    """The model description's start value of a variable, typed, or None."""
    if v.start is None:
        return None
    if v.type == "Real":
        return float(v.start)
    if v.type in ("Integer", "Enumeration"):
        return int(v.start)
    if v.type == "Boolean":
        return v.start in ("true", "1")
    return v.start


@cache
def _describe_cached(path: str, mtime_ns: int, size: int) -> ModelDescription:
    from fmpy import read_model_description

    del mtime_ns, size  # part of the cache key only: a rebuilt FMU is read again
    return read_model_description(path)


def describe_fmu(path: Path, where: str = "") -> ModelDescription:
    """The model description of an FMI 2.0 Co-Simulation FMU, or a UserError saying why not."""
    prefix = f"{where}: " if where else ""
    if not path.exists():
        raise UserError(f"{prefix}FMU file '{path}' does not exist (expected a path to an .fmu file)")
    if not path.is_file():
        raise UserError(f"{prefix}'{path}' is not a regular file (expected a path to an .fmu file)")
    if not zipfile.is_zipfile(path):
        raise UserError(f"{prefix}'{path}' is not an FMU (expected a zip archive with modelDescription.xml)")
    limits.archive(path, where)  # a zip bomb is refused before anything is extracted
    st = path.stat()
    try:
        md = _describe_cached(str(path.resolve()), st.st_mtime_ns, st.st_size)
    except Exception as exc:
        raise UserError(f"{prefix}cannot read the model description of '{path}': {str(exc)[:300]}") from None
    if md.fmiVersion != "2.0":
        raise UserError(f"{prefix}'{path}' is an FMI {md.fmiVersion} FMU (expected FMI 2.0 Co-Simulation)")
    if md.coSimulation is None:
        raise UserError(f"{prefix}'{path}' does not support Co-Simulation (expected FMI 2.0 Co-Simulation)")
    return md


def check_binary(path: Path, md: ModelDescription, where: str) -> None:
    """An FMU without a binary for this platform cannot run here: say so, naming the platforms it
    has, before anything is extracted (it was an fmi2Instantiate failure, exit 1, after the run
    had begun). `encdyn inspect` does not ask: describing another platform's FMU is fine."""
    import fmpy

    member = f"binaries/{fmpy.platform}/{md.coSimulation.modelIdentifier}{fmpy.sharedLibraryExtension}"
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    if member in names:
        return
    platforms = sorted({n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2
                        and n.split("/")[1]})
    has = f"it has binaries for: {', '.join(platforms)}" if platforms else "it has no binaries at all"
    raise UserError(f"{where}: '{path}' has no binary for this platform (expected {member} in the archive; "
                    f"{has})")


# The FMI 2.0 Co-Simulation capability flags `encdyn inspect` shows (docs/graph.md says what the
# master does with each): the first two refuse a graph, the others change nothing in a fixed-step
# run that never asks for FMU state and always passes memory callbacks.
CAPABILITIES = ("needsExecutionTool", "canBeInstantiatedOnlyOncePerProcess",
                "canHandleVariableCommunicationStepSize", "canGetAndSetFMUstate",
                "canNotUseMemoryManagementFunctions")


def capabilities(md: ModelDescription) -> dict[str, bool]:
    return {flag: bool(getattr(md.coSimulation, flag)) for flag in CAPABILITIES}


def feedthrough(md: ModelDescription) -> dict[str, set[str]]:
    """For each output, the inputs it depends on directly (FMI 2.0: no dependency list means all)."""
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    out = {}
    for u in md.outputs:
        if u.dependencies is None:
            out[u.variable.name] = set(inputs)
        else:
            out[u.variable.name] = {d.name for d in u.dependencies if d.name in inputs}
    return out


def convert_value(v: ModelVariable, value: Any, where: str, from_text: bool = False) -> Any:
    """Check a value for variable v; with from_text (--set), parse a string by v's type."""
    kind = v.type
    if from_text and isinstance(value, str) and kind != "String":
        value = parse_text(kind, value, where, v.name)
    ok = {
        "Real": isinstance(value, int | float) and not isinstance(value, bool),
        "Integer": isinstance(value, int) and not isinstance(value, bool),
        "Enumeration": isinstance(value, int) and not isinstance(value, bool),
        "Boolean": isinstance(value, bool),
        "String": isinstance(value, str),
    }.get(kind, False)
    if not ok:
        raise UserError(f"{where}: {v.name} is {article(kind)} parameter, got {json.dumps(value)}")
    if kind == "Real":
        value = float(value)
        if not math.isfinite(value):
            raise UserError(f"{where}: {v.name} must be a finite number, got {value}")
    elif kind == "String" and any(ord(ch) < 32 or ord(ch) == 127 for ch in value):
        raise UserError(f"{where}: {v.name} must be text without control characters, got {quoted(value)}")
    elif kind in ("Integer", "Enumeration") and not FMI_INT_MIN <= value <= FMI_INT_MAX:
        # ctypes would silently keep the low 32 bits, so the FMU would run with another value
        raise UserError(f"{where}: {v.name} is a 32-bit {kind} parameter (expected {FMI_INT_MIN} .. "
                        f"{FMI_INT_MAX}), got {value}")
    return value


def parse_text(kind: str, text: str, where: str, name: str) -> Any:
    """A value given as text (--set, an SSP attribute), parsed by its variable's type."""
    try:
        if kind == "Real":
            return float(text)
        if kind in ("Integer", "Enumeration"):
            return int(text)
    except ValueError:
        raise UserError(f"{where}: {name} is {article(kind)} parameter, got '{text}'") from None
    if kind == "Boolean":
        lowered = text.lower()
        if lowered in ("true", "1"):
            return True
        if lowered in ("false", "0"):
            return False
        raise UserError(f"{where}: {name} is a Boolean parameter (true/false), got '{text}'")
    return text


def article(causality: str | None) -> str:
    word = causality or "variable"
    return f"an {word}" if word[0].lower() in "aeiou" else f"a {word}"
