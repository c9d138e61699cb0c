"""Ciphertext wiring: an FMU's ciphertext variables (the Integer limbs name[1]..name[n]) and a
connection as the scalar links it moves, one per limb; connections given limb by limb grouped
into whole ciphertext connections, with the messages when they do not add up."""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import TYPE_CHECKING

from encdyn.errors import UserError
from encdyn.graph.model import Ciphertext, Component, Connection, Graph, ScalarLink, VarRef
from encdyn.modeldesc import article, variables_of

if TYPE_CHECKING:  # fmpy is imported where used: `encdyn --help` does not need it
    from fmpy.model_description import ModelDescription, ModelVariable

_ELEMENT = re.compile(r"^(.+)\[([1-9][0-9]*)\]$")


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
