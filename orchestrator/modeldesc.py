"""Facts read from an FMU's model description: its variables, their typed start values,
direct feedthrough, and checking a value a user gives for one of its variables.

The graph loader, the FMU cache, the master, the sweep checks and `encdyn inspect` share these;
none of them needs a graph.
"""

from __future__ import annotations

import io
import json
import stat
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from encdyn import limits, numeric
from encdyn.errors import UserError, cut, quoted

if TYPE_CHECKING:  # fmpy is imported where used: `encdyn --help` does not need it
    from fmpy.model_description import ModelDescription, ModelVariable

FMI_INT_MIN, FMI_INT_MAX = -(2**31), 2**31 - 1  # fmi2Integer is a C int


def variables_of(md: ModelDescription) -> dict[str, ModelVariable]:
    return {v.name: v for v in md.modelVariables}


def start_value(v: ModelVariable) -> Any:
    """The model description's start value of a variable, typed, or None."""
    if v.start is None:
        return None
    kind = exchange_kind(v.type)
    if kind == "Real":
        return float(v.start)
    if kind == "Integer":
        return int(v.start)
    if kind == "Boolean":
        return v.start in ("true", "1")
    return v.start  # a String, or a Binary's start as hex text


def description_xml(fmu: Path | IO[bytes], label: str) -> bytes:
    """The modelDescription.xml of an FMU (a file, or an archive in memory, such as one inside an
    .ssp), within the limits: the archive's entries and size, the XML's size and its number of
    variables. Every reader of a model description comes through here: an FMU holding a 900 MB
    XML comment or a million variables is refused before a parser holds it in memory."""
    limits.archive(fmu, label)
    with zipfile.ZipFile(fmu) as z:
        try:
            data = limits.member(z, "modelDescription.xml", "XML_BYTES", label)
        except KeyError:
            raise UserError(f"{label}: no modelDescription.xml in the archive (expected an FMU)") from None
    check_description(data, label)
    return data


def check_description(data: bytes, label: str) -> None:
    """A model description's size and variable count within the limits (the children of
    ModelVariables, FMI 2.0 and 3.0 alike), counted by a streaming parse that stops at the limit."""
    from lxml import etree

    limits.at_most("XML_BYTES", len(data), f"{label}: size of modelDescription.xml in bytes")
    top = limits.limit("VARIABLES")
    depth, count, inside = 0, 0, False  # inside: within ModelVariables, whose children are counted
    try:
        for event, el in etree.iterparse(io.BytesIO(data), events=("start", "end"), resolve_entities=False,
                                         no_network=True, load_dtd=False):
            if event == "start":
                depth += 1
                inside = inside or (depth == 2 and el.tag == "ModelVariables")
                if inside and depth == 3:
                    count += 1
                    if count > top:
                        raise UserError(f"{label}: modelDescription.xml has more than {top:,} model "
                                        "variables (ENCDYN_MAX_VARIABLES; docs/cli.md, 'Limits')")
                continue
            if depth == 2:
                inside = False
            depth -= 1
            el.clear()
    except etree.XMLSyntaxError as exc:
        raise UserError(f"{label}: modelDescription.xml is not well-formed XML: {str(exc)[:200]}") from None


@cache
def _describe_cached(path: str, mtime_ns: int, size: int) -> ModelDescription:
    from fmpy import read_model_description

    del mtime_ns, size  # part of the cache key only: a rebuilt FMU is read again
    return read_model_description(path)


@cache
def _within_limits(path: str, mtime_ns: int, size: int) -> None:
    """description_xml's checks, once per FMU file (a graph may name one FMU a thousand times);
    a refusal raises, and is not cached."""
    del mtime_ns, size
    description_xml(Path(path), path)


def describe_fmu(path: Path, where: str = "") -> ModelDescription:
    """The model description of an FMI 2.0 or 3.0 Co-Simulation FMU, or a UserError saying why not."""
    prefix = f"{where}: " if where else ""
    shown = quoted(str(path))
    try:
        st = path.stat()
    except OSError as exc:
        why = "does not exist" if isinstance(exc, FileNotFoundError) else f"cannot be read: {exc.strerror}"
        raise UserError(f"{prefix}FMU file {shown} {why} (expected a path to an .fmu file)") from None
    if not stat.S_ISREG(st.st_mode):
        raise UserError(f"{prefix}{shown} is not a regular file (expected a path to an .fmu file)")
    if not zipfile.is_zipfile(path):
        raise UserError(f"{prefix}{shown} is not an FMU (expected a zip archive with modelDescription.xml)")
    try:
        _within_limits(str(path), st.st_mtime_ns, st.st_size)
    except UserError as exc:
        raise UserError(f"{prefix}{exc}") from None
    try:
        md = _describe_cached(str(path.resolve()), st.st_mtime_ns, st.st_size)
    except Exception as exc:
        raise UserError(f"{prefix}cannot read the model description of {shown}: {str(exc)[:300]}") from None
    if md.fmiVersion not in ("2.0", "3.0"):
        raise UserError(f"{prefix}{shown} is an FMI {md.fmiVersion} FMU (expected FMI 2.0 or 3.0 "
                        "Co-Simulation)")
    if md.coSimulation is None:
        raise UserError(f"{prefix}{shown} does not support Co-Simulation (expected FMI 2.0 or 3.0 "
                        "Co-Simulation)")
    if md.fmiVersion == "3.0":
        _fixed_step_only(md, f"{prefix}{shown}")
    return md


def _fixed_step_only(md: ModelDescription, where: str) -> None:
    """What the masters run of FMI 3.0: fixed-step Co-Simulation of scalars and Binary values,
    never entering event mode (every CS FMU allows that). Clocks need event mode, and array
    variables a per-element exchange neither master has: refused, naming the first."""
    for v in md.modelVariables:
        if v.type == "Clock" or v.clocks:
            what = "a Clock" if v.type == "Clock" else "clocked"
            raise UserError(f"{where}: variable '{v.name}' is {what} "
                            "(expected an FMU without clocks: EncDyn runs FMI 3.0 as fixed-step "
                            "Co-Simulation without event mode)")
        if v.dimensions:
            raise UserError(f"{where}: variable '{v.name}' is an array (expected scalar and Binary "
                            "variables: EncDyn's masters exchange no FMI 3.0 arrays)")


# The FMI 3.0 types and the FMI 2.0 family each travels as in the masters (docs/graph.md).
FMI3_KINDS = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "String": "String",
              "Binary": "Binary"}


def exchange_kind(fmi_type: str) -> str:
    """The get/set family a variable type travels in: an Enumeration as an Integer, FMI 3.0's
    Float64 and Int32 as FMI 2.0's Real and Integer (so the two versions connect); other FMI 3.0
    types (Float32, Int8, ...) keep their name, which no family accepts."""
    if fmi_type == "Enumeration":
        return "Integer"
    return FMI3_KINDS.get(fmi_type, fmi_type)


@dataclass(frozen=True)
class BinaryVariable:
    """What FMPy's model description leaves out of an FMI 3.0 Binary variable."""

    mime_type: str
    max_size: int | None  # None: the FMU sets no bound


@cache
def _binaries_cached(path: str, mtime_ns: int, size: int) -> dict[str, BinaryVariable]:
    del mtime_ns, size
    root = ET.fromstring(description_xml(Path(path), path))  # within the limits
    out = {}
    for v in root.iter("Binary"):
        size_text = v.get("maxSize")
        out[v.get("name", "")] = BinaryVariable(v.get("mimeType", "application/octet-stream"),
                                                int(size_text) if size_text and size_text.isdigit() else None)
    return out


def binary_variables(path: Path, md: ModelDescription) -> dict[str, BinaryVariable]:
    """The Binary variables of an FMU (none in FMI 2.0), by name, with mimeType and maxSize."""
    if md.fmiVersion != "3.0":
        return {}
    st = path.stat()
    return _binaries_cached(str(path.resolve()), st.st_mtime_ns, st.st_size)


def check_binary(path: Path, md: ModelDescription, where: str) -> None:
    """An FMU without a binary for this platform cannot run here: say so, naming the platforms it
    has, before anything is extracted (it was an fmi2Instantiate failure, exit 1, after the run
    had begun). `encdyn inspect` does not ask: describing another platform's FMU is fine."""
    import fmpy

    platform = fmpy.platform_tuple if md.fmiVersion == "3.0" else fmpy.platform
    member = f"binaries/{platform}/{md.coSimulation.modelIdentifier}{fmpy.sharedLibraryExtension}"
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
    return {flag: bool(getattr(md.coSimulation, flag, False)) for flag in CAPABILITIES}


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
    kind = "Enumeration" if v.type == "Enumeration" else exchange_kind(v.type)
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
        raise UserError(f"{where}: {v.name} is {article(kind)} parameter, got {cut(json.dumps(value))}")
    if kind == "Real":
        value = numeric.finite(value, f"{where}: {v.name}")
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
        raise UserError(f"{where}: {name} is {article(kind)} parameter, got {quoted(text)}") from None
    if kind == "Boolean":
        lowered = text.lower()
        if lowered in ("true", "1"):
            return True
        if lowered in ("false", "0"):
            return False
        raise UserError(f"{where}: {name} is a Boolean parameter (true/false), got {quoted(text)}")
    return text


def article(causality: str | None) -> str:
    word = causality or "variable"
    return f"an {word}" if word[0].lower() in "aeiou" else f"a {word}"
