"""The leakage audit of a split system (`encdyn audit`, docs/split.md): run the graph in the
deployed mode (every `diagnose` parameter false), record every value that enters or leaves the
evaluator, and check that only well-formed, fresh ciphertexts and the public file reached it
and that it never tried to encrypt or decrypt.

Each check is a `Check` with a finding (None when clean); the command prints them all and exits 1
on any finding."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from encdyn import limbs
from encdyn.errors import UserError
from encdyn.fmucache import FmuCache
from encdyn.graph import Connection, Graph, VarRef, expand_connection, load_graph
from encdyn.master import simulate
from encdyn.modeldesc import variables_of

PUBLIC_FILE = "publicFile"  # the evaluator's one cipher parameter (docs/fmu_contract.md)
REFUSED = "refusedCalls"  # its output: calls its public context refused (encrypt, decrypt)
TIMING = "Ts"  # a public parameter: when it samples, not what
DIAGNOSE = "diagnose"


@dataclass
class Check:
    name: str
    checked: str  # what was looked at, for the report
    finding: str | None = None


@dataclass
class Observed:
    """What crossed the evaluator's boundary during the run."""

    entering: dict[Connection, list[list[int]]]  # ciphertext connections in: limbs at each point
    leaving: dict[Connection, list[list[int]]]  # ciphertext connections out
    scalars_in: list[tuple[Connection, str]]  # non-ciphertext connections in, with the source type
    parameters: dict[str, Any]  # what the graph set on the evaluator
    refused: int | None  # the evaluator's refused-call count at the end, None if it has none
    holds: dict[Connection, int] = field(default_factory=dict)  # points a producer holds one sample


@dataclass(frozen=True)
class Public:
    """What the public file says, as far as the audit needs it."""

    path: Path
    modulus: int
    tag: int
    encrypts: bool  # the scheme hides plaintexts (plain does not)


def evaluator_of(g: Graph, name: str | None) -> str:
    if name is not None:
        if name not in g.components:
            raise UserError(f"--component {name}: no component '{name}' in {g.name} "
                            f"(components: {', '.join(g.components)})")
        return name
    found = [n for n, c in g.components.items() if PUBLIC_FILE in variables_of(c.md)]
    if len(found) != 1:
        what = "no component has" if not found else f"{', '.join(found)} all have"
        raise UserError(f"{g.name}: {what} a parameter {PUBLIC_FILE} (an evaluator): name the evaluator "
                        "with --component NAME")
    return found[0]


def deployed(path: Path, overrides: dict[str, Any]) -> Graph:
    """The graph with every diagnose parameter false (nothing travels with its shadow), then the
    user's overrides (a configuration to audit other than the deployed one)."""
    g = load_graph(path, overrides)
    off = {f"{n}.{DIAGNOSE}": False for n, c in g.components.items()
           if (v := variables_of(c.md).get(DIAGNOSE)) is not None and v.causality == "parameter"
           and v.type == "Boolean"}
    return load_graph(path, {**off, **overrides})


def observe(g: Graph, evaluator: str, cache: FmuCache) -> Observed:
    """Run g recording both ends of every connection of the evaluator."""
    into = [c for c in g.connections if c.dst.comp == evaluator]
    out = [c for c in g.connections if c.src.comp == evaluator]
    extra = [link.src for c in into + out for link in expand_connection(g.components, c)]
    g.record = [*g.record, *(r for r in dict.fromkeys(extra) if r not in g.record)]
    comp = g.components[evaluator]
    refused = [VarRef(evaluator, REFUSED)] if REFUSED in variables_of(comp.md) else []
    trace = simulate(g, cache, refused)
    if trace.error is not None:
        raise UserError(f"{g.name}: the audit run failed, so nothing can be certified: {trace.error}")
    col = {name: i for i, name in enumerate(trace.columns)}

    def series(c: Connection) -> list[list[int]]:
        idx = [col[str(link.src)] for link in expand_connection(g.components, c)]
        return [[int(row[i]) for i in idx] for row in trace.rows]

    return Observed(
        entering={c: series(c) for c in into if c.limbs},
        leaving={c: series(c) for c in out if c.limbs},
        scalars_in=[(c, g.components[c.src.comp].variable(c.src.var).type) for c in into if not c.limbs],
        parameters=dict(comp.parameters),
        refused=int(trace.final[str(refused[0])]) if refused else None,
        holds={c: _hold(g, c.src.comp) for c in into if c.limbs},
    )


def _hold(g: Graph, comp: str) -> int:
    """Communication points over which a sampled producer holds one output (1: fresh each point)."""
    ts = g.components[comp].resolved_parameters().get(TIMING)
    return max(1, round(ts / g.step)) if isinstance(ts, float) and ts > g.step else 1


def public_file(evaluator: str, parameters: dict[str, Any]) -> Public:
    from encdyn.cipher import Capability, CipherError, Context

    given = parameters.get(PUBLIC_FILE)
    if not given:
        raise UserError(f"component '{evaluator}': no {PUBLIC_FILE} set (expected the public key file "
                        "the evaluator computes with)")
    path = Path(given)  # absolute: the graph loader resolves *File parameters
    try:
        ctx = Context.from_key_file(path, want="public", diagnose=False)
    except CipherError as exc:
        raise UserError(f"component '{evaluator}': {PUBLIC_FILE} '{given}': {exc}") from None
    with ctx:
        encrypts = bool(ctx.capabilities & Capability.ENCRYPTED)
        return Public(path, _ciphertext_modulus(ctx), ctx.scheme_tag, encrypts)


def _ciphertext_modulus(ctx: Any) -> int:
    """What every ciphertext value is below: N for dyer, N² for paillier, plain's capacity."""
    if ctx.scheme == "dyer":
        return int(ctx.public_export("N"))
    if ctx.scheme == "paillier":
        return int(ctx.public_export("N2"))
    return 1 << int(ctx.key_bits("modulus"))


def checks(obs: Observed, public: Public) -> list[Check]:
    return [_only_ciphertexts(obs, public), _well_formed(obs, public), _fresh(obs), _refused(obs)]


def _only_ciphertexts(obs: Observed, public: Public) -> Check:
    check = Check("only ciphertexts and the public file reached it",
                  f"{len(obs.entering)} ciphertext inputs, parameters {', '.join(obs.parameters) or 'none'}")
    if obs.scalars_in:
        c, kind = obs.scalars_in[0]
        check.finding = (f"input '{c.dst}' is fed '{c.src}', {'an' if kind[0] in 'AEIOU' else 'a'} {kind}, "
                         "not a ciphertext: that signal reaches the evaluator in the clear")
    elif other := [k for k in obs.parameters if k not in (PUBLIC_FILE, TIMING)]:
        check.finding = (f"parameter '{other[0]}' = {obs.parameters[other[0]]!r} is set on it (expected only "
                         f"{PUBLIC_FILE} and {TIMING}: a value it computes with must come as a ciphertext)")
    elif not public.encrypts:
        check.finding = f"the public file {public.path} is of a scheme that does not encrypt (plain)"
    return check


def _well_formed(obs: Observed, public: Public) -> Check:
    n = sum(len(v) for v in obs.entering.values()) + sum(len(v) for v in obs.leaving.values())
    check = Check("every Integer is part of a well-formed ciphertext below N, without diagnostic flag",
                  f"{n} ciphertexts in and out, N of {public.modulus.bit_length()} bits")
    for direction, signals in (("entering", obs.entering), ("leaving", obs.leaving)):
        for c, series in signals.items():
            for k, ct in enumerate(series):
                why = limbs.defect(ct, public.modulus, public.tag)
                if why:
                    check.finding = f"{direction} on '{c.src}' -> '{c.dst}' at point {k}: {why}"
                    return check
    return check


def _fresh(obs: Observed) -> Check:
    check = Check("no ciphertext of one signal repeats across steps", f"{len(obs.entering)} signals")
    for c, series in obs.entering.items():
        seen: dict[tuple[int, ...], int] = {}
        hold = obs.holds.get(c, 1)
        for k in range(0, len(series), hold):  # one point per sample of the producer
            key = tuple(series[k])
            if key in seen:
                check.finding = (f"'{c.src}' -> '{c.dst}' sent the same ciphertext at points {seen[key]} and "
                                 f"{k}: its encryption is not randomized, equal plaintexts show as equal")
                return check
            seen[key] = k
    return check


def _refused(obs: Observed) -> Check:
    check = Check("no encrypt or decrypt attempted on its public context", f"output {REFUSED}")
    if obs.refused is None:
        check.finding = f"it has no output {REFUSED}, so its refused calls cannot be counted"
    elif obs.refused:
        check.finding = (f"its public context refused {obs.refused} calls (encrypt or decrypt, which need "
                         "the secret key)")
    return check


def audit(path: Path, component: str | None = None,
          overrides: dict[str, Any] | None = None) -> tuple[str, list[Check]]:
    """(evaluator, checks) of one graph: every check run, clean or with its finding."""
    g = deployed(path, overrides or {})
    evaluator = evaluator_of(g, component)
    public = public_file(evaluator, g.components[evaluator].parameters)
    with FmuCache() as cache:
        obs = observe(g, evaluator, cache)
    return evaluator, checks(obs, public)
