"""Sizes a user controls, bounded before any work starts (docs/cli.md, "Limits").

Each limit is a UserError (exit 2) that names the file or option, the size found and the
limit, instead of a run that exhausts memory or time. The values are far above anything the
examples and studies need; ENCDYN_MAX_<NAME> (e.g. ENCDYN_MAX_STEPS) raises one for a
deliberate large run."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path
from typing import IO, Any

from encdyn.errors import UserError

_DEFAULTS = {
    "STEPS": 10_000_000,  # communication steps of one run (the master keeps every step's row)
    "GRID_POINTS": 100_000,  # points of one sweep, counted before the grid is built
    "BOUND_DEGREE": 256,  # encdyn bound: the exact sign of R needs ((n+1) 2^(2(nu-1)))^d
    "BOUND_TERMS": 10**12,
    "BOUND_BITS": 65_536,  # encdyn bound: lambda and nu
    "ARCHIVE_ENTRIES": 10_000,  # files in one FMU or .ssp
    "ARCHIVE_BYTES": 1 << 30,  # their uncompressed size together
    "XML_BYTES": 16 << 20,  # modelDescription.xml, SystemStructure.ssd
    "VARIABLES": 100_000,  # model variables of one model description (FMPy's reader keeps each)
    "COMPONENTS": 1_000,  # components of one graph or SSP (each is described and checked)
    "DATA_BYTES": 16 << 20,  # a graph JSON, a sweep spec (JSON or TOML)
    "DEPTH": 64,  # nesting of JSON/TOML objects and arrays
    "SERVE_CONNECTIONS": 32,  # connections an `encdyn serve` holds at once (in their handshake too)
    "SERVE_IDLE_S": 600,  # seconds a serve's connection may send nothing before it is closed
    "SERVE_REQUEST_BYTES": 8 << 20,  # one request to a serve (a site's init is some kB)
}


def limit(name: str) -> int:
    """The limit `name` (a key of _DEFAULTS), raised by ENCDYN_MAX_<name> when that is set."""
    text = os.environ.get(f"ENCDYN_MAX_{name}")
    if text is None:
        return _DEFAULTS[name]
    try:
        value = int(text)
    except ValueError:
        raise UserError(f"ENCDYN_MAX_{name}: expected an integer, got {text[:40]!r}") from None
    if value < 1:
        raise UserError(f"ENCDYN_MAX_{name}: expected an integer >= 1, got {value}")
    return value


def at_most(name: str, value: int | float, what: str) -> None:
    """Refuse value > limit(name); `what` names it (file and field, or option)."""
    top = limit(name)
    if value > top:
        raise UserError(f"{what}: {value:.6g} is over the limit of {top:,} (ENCDYN_MAX_{name}; "
                        "docs/cli.md, 'Limits')")


def archive(source: Path | IO[bytes], label: str) -> None:
    """An FMU or .ssp (a file, or an archive in memory, named by `label`): entry count and
    uncompressed size within the limits (a zip bomb is refused before anything is extracted)."""
    try:
        with zipfile.ZipFile(source) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, OSError) as exc:
        # the OSError's reason, not its file name again (a path of 5000 characters)
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)[:200]
        raise UserError(f"{label}: not a readable zip archive: {why}") from None
    at_most("ARCHIVE_ENTRIES", len(infos), f"{label}: number of archive entries")
    at_most("ARCHIVE_BYTES", sum(i.file_size for i in infos), f"{label}: uncompressed size in bytes")


def member(z: zipfile.ZipFile, name: str, limit_name: str, what: str) -> bytes:
    """One archive member, refused above its limit before it is decompressed."""
    info = z.getinfo(name)
    at_most(limit_name, info.file_size, f"{what}: size of {name} in bytes")
    return z.read(info)


def depth(data: Any, what: str) -> None:
    """Refuse JSON/TOML nested deeper than limit('DEPTH'), without recursion."""
    top = limit("DEPTH")
    stack = [(data, 1)]
    while stack:
        value, level = stack.pop()
        if isinstance(value, dict | list):
            if level > top:
                raise UserError(f"{what}: nested more than {top} levels deep (ENCDYN_MAX_DEPTH; "
                                "docs/cli.md, 'Limits')")
            stack.extend((v, level + 1) for v in (value.values() if isinstance(value, dict) else value))


def text_file(path: Path, what: str) -> str:
    """A data file's text: size within the limit, UTF-8, or a UserError naming the file."""
    try:
        size = path.stat().st_size
        if not path.is_file():
            raise UserError(f"{path}: is not a regular file (expected {what})")
        at_most("DATA_BYTES", size, f"{path}: size in bytes")
        data = path.read_bytes()
    except OSError as exc:
        raise UserError(f"{path}: cannot read it: {exc.strerror} (expected {what})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"{path}: byte {exc.start} is not UTF-8 text (expected {what})") from None
