"""Ciphertext wiring: an FMU's ciphertext variables (the Integer limbs name[1]..name[n]) and a
connection as the scalar links it moves, one per limb; connections given limb by limb grouped
into whole ciphertext connections, with the messages when they do not add up; and the rules of
FMI 3.0 Binary ciphertext connections (Binary to Binary, one layout, one scheme, one key)."""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import TYPE_CHECKING

from encdyn.errors import UserError
from encdyn.graph.model import Ciphertext, Component, Connection, Graph, ScalarLink, VarRef
from encdyn.modeldesc import article, binary_variables, variables_of

if TYPE_CHECKING:  # fmpy is imported where used: `encdyn --help` does not need it
    from fmpy.model_description import ModelDescription, ModelVariable

_ELEMENT = re.compile(r"^(.+)\[([1-9][0-9]*)\]$")
# The mimeType of EncDyn's ciphertext Binary variables (native_fmus/tools/gen_model.py): the wire
# form's int32 limbs, little endian (docs/ciphers.md); the scheme and key are in its header.
WIRE_LAYOUT = "application/x-encdyn-ciphertext; layout=wire-limbs32"
KEY_FILES = ("keyFile", "publicFile")  # the split FMUs' key parameters (docs/fmu_contract.md)
_KEY_HEADER_BYTES = 4096  # scheme and key_id are in a key file's first lines (docs/split.md)


def expand_connection(components: dict[str, Component], c: Connection) -> list[ScalarLink]:
    """A connection as the scalar variables it moves: one link, or one per ciphertext limb."""
    src, dst = components[c.src.comp], components[c.dst.comp]
    if not c.limbs:
        return [ScalarLink(c.src, c.dst, src.variable(c.src.var).valueReference,
                           dst.variable(c.dst.var).valueReference)]
    pairs = zip(src.ciphertexts[c.src.var].limbs, dst.ciphertexts[c.dst.var].limbs, strict=True)
    return [ScalarLink(VarRef(c.src.comp, a.name), VarRef(c.dst.comp, b.name), a.valueReference,
                       b.valueReference) for a, b in pairs]



def scalar_links(g: Graph) -> list[ScalarLink]:
    """Every scalar variable a graph's connections move, each ciphertext limb by limb."""
    return [link for c in g.connections for link in expand_connection(g.components, c)]


def ciphertexts_of(md: ModelDescription) -> dict[str, Ciphertext]:
    """The Integer arrays name[1]..name[n] of one causality, complete, as ciphertext variables."""
    found: dict[str, dict[int, ModelVariable]] = {}
    for v in md.modelVariables:
        m = _ELEMENT.match(v.name)
        if m and v.type == "Integer":
            found.setdefault(m.group(1), {})[int(m.group(2))] = v
    out = {}
    for name, elements in found.items():
        limbs = tuple(elements.get(i) for i in range(1, len(elements) + 1))
        if all(limbs) and len({v.causality for v in elements.values()}) == 1 and name not in variables_of(md):
            out[name] = Ciphertext(name, limbs[0].causality, limbs)  # type: ignore[union-attr, arg-type]
    return out


def limb_of(ciphertexts: dict[str, Ciphertext], var: str) -> tuple[Ciphertext, int] | None:
    """(ciphertext, 1-based index) when `var` is one limb of one of these ciphertext variables."""
    m = _ELEMENT.match(var)
    ct = ciphertexts.get(m.group(1)) if m else None
    return (ct, int(m.group(2))) if ct and m else None


def variable_names(comp_md: ModelDescription) -> list[str]:
    """An FMU's variable names with each ciphertext as one entry, name[1..n]."""
    cts = ciphertexts_of(comp_md)
    out = []
    for v in comp_md.modelVariables:
        limb = limb_of(cts, v.name)
        if limb is None:
            out.append(v.name)
        elif limb[1] == 1:
            out.append(f"{limb[0].name}[1..{len(limb[0].limbs)}]")
    return out



def whole_ciphertexts(comps: dict[str, Component], limbs: dict[int, Connection],
                      fail: Callable[[str, str], UserError]) -> list[Connection]:
    """Connections given limb by limb must connect every limb of one ciphertext to the same
    limb of another (what an SSP file, which has no arrays, holds): they become one connection.
    `fail(json_path, what)` makes the error."""
    groups: dict[tuple[VarRef, VarRef], list[int]] = {}
    for i, c in limbs.items():
        s = limb_of(comps[c.src.comp].ciphertexts, c.src.var)
        d = limb_of(comps[c.dst.comp].ciphertexts, c.dst.var)
        whole = (VarRef(c.src.comp, s[0].name) if s else c.src,
                 VarRef(c.dst.comp, d[0].name) if d else c.dst)
        if not (s and d and s[1] == d[1] and len(s[0].limbs) == len(d[0].limbs)):
            raise fail(f"$.connections[{i}]", _partial(c, whole, s, d))
        groups.setdefault(whole, []).append(i)
    out = []
    for (src, dst), where in groups.items():
        n = len(comps[src.comp].ciphertexts[src.var].limbs)
        if len(where) != n:
            raise fail(f"$.connections[{where[0]}]", f"'{src}' -> '{dst}' is connected in "
                       f"{len(where)} of its {n} limbs (expected every limb, best as one "
                       f"connection: \"from\": \"{src}\", \"to\": \"{dst}\")")
        out.append(Connection(src, dst, n))
    return out


def _describe(ref: VarRef, limbs: int, kind: str) -> str:
    return f"'{ref}' is a ciphertext of {limbs} Integer limbs" if limbs else f"'{ref}' is {article(kind)}"


def mismatch(src: VarRef, sn: int, stype: str, dst: VarRef, dn: int, dtype: str) -> str:
    if sn and dn:
        return (f"'{src}' is a ciphertext of {sn} Integer limbs but '{dst}' one of {dn} (expected "
                "ciphertexts of the same length: the FMUs were built for different key sizes)")
    return (f"{_describe(src, sn, stype)} but {_describe(dst, dn, dtype)} (expected a ciphertext on "
            "both ends or on neither)")


def _partial(c: Connection, whole: tuple[VarRef, VarRef], s: tuple[Ciphertext, int] | None,
             d: tuple[Ciphertext, int] | None) -> str:
    """Why a connection of single limbs is not part of a whole ciphertext connection."""
    head = f"'{c.src}' -> '{c.dst}'"
    if not (s and d):
        return (f"{head} connects one limb of a ciphertext ('{whole[0] if s else whole[1]}') with a scalar "
                "(expected ciphertext to ciphertext, every limb: \"from\": \"comp.name\" without [i])")
    if len(s[0].limbs) != len(d[0].limbs):
        return (f"{head}: '{whole[0]}' is a ciphertext of {len(s[0].limbs)} Integer limbs but '{whole[1]}' "
                f"one of {len(d[0].limbs)} (expected ciphertexts of the same length)")
    return f"{head} connects limb {s[1]} to limb {d[1]} (expected each limb to the same limb)"


def binary_wire(comps: dict[str, Component], src: tuple[VarRef, str, int], dst: tuple[VarRef, str, int],
                fail: Callable[[str], UserError]) -> None:
    """A connection with a Binary end (each end: ref, type, limbs): Binary to Binary only, of one
    mimeType, and between components of one scheme and key where their parameters say which
    (a key file's scheme and key id; else the cipher parameter). `fail(what)` makes the error,
    which names both ends."""
    (s, stype, sn), (d, dtype, dn) = src, dst
    if stype != "Binary" or dtype != "Binary":
        raise fail(f"{_describe_end(s, stype, sn)} but {_describe_end(d, dtype, dn)} (expected Binary to "
                   "Binary: a Binary ciphertext connects only to a Binary input)")
    sm = binary_variables(comps[s.comp].fmu, comps[s.comp].md)[s.var].mime_type
    dm = binary_variables(comps[d.comp].fmu, comps[d.comp].md)[d.var].mime_type
    if sm != dm:
        raise fail(f"'{s}' is a Binary of mimeType '{sm}' but '{d}' one of '{dm}' (expected the same "
                   "mimeType on both ends: one layout of the bytes)")
    ks, kd = key_of(comps[s.comp]), key_of(comps[d.comp])
    if ks is None or kd is None:
        return
    if ks[0] != kd[0]:
        raise fail(f"'{s}' carries {ks[0]} ciphertexts ({ks[2]}) but '{d}' takes {kd[0]} ones ({kd[2]}) "
                   "(expected one scheme on both ends)")
    if ks[1] and kd[1] and ks[1] != kd[1]:
        raise fail(f"'{s}' carries ciphertexts of key {ks[1]} ({ks[2]}) but '{d}' holds key {kd[1]} "
                   f"({kd[2]}) (expected one key on both ends: the key holders' key file and the "
                   "evaluator's public file of it)")


def _describe_end(ref: VarRef, kind: str, limbs: int) -> str:
    if kind == "Binary":
        return f"'{ref}' is a Binary ciphertext"
    return _describe(ref, limbs, kind)


def key_of(comp: Component) -> tuple[str, str | None, str] | None:
    """(scheme, key id or None, where that was read) of a component's ciphertexts, as its
    parameters fix them: a key file's header (keyFile, publicFile), else the cipher parameter (the
    key id then comes from the seed: the master compares keyId at initialization); None when
    neither says (a file that cannot be read is for the FMU to report)."""
    values = comp.resolved_parameters()
    for pname in KEY_FILES:
        path = values.get(pname)
        if isinstance(path, str) and path:
            header = _key_header(path)
            if header is not None and "scheme" in header:
                return header["scheme"], header.get("key_id"), f"{pname} {path}"
    cipher = values.get("cipher")
    if isinstance(cipher, str) and cipher and "/" not in cipher:
        return cipher, None, f"cipher = {cipher}"
    return None


def _key_header(path: str) -> dict[str, str] | None:
    """The `scheme` and `key_id` lines of a key file; nothing past them is read (a secret file's
    key material comes later)."""
    try:
        with open(path, "rb") as f:
            head = f.read(_KEY_HEADER_BYTES).decode("utf-8", "replace")
    except OSError:
        return None
    out = {}
    for line in head.splitlines():
        key, _, value = line.partition(" ")
        if key in ("scheme", "key_id"):
            out[key] = value.strip()
        if key == "key_id":
            break
    return out
