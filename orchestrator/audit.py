"""The leakage audit of a split system (`encdyn audit`, docs/split.md): run the graph exactly as
given (with the user's --set), record every value that enters or leaves the evaluator, and attack
it (encdyn.attacks): key recovery for the scheme, noise reuse and repeats across everything,
shadows, plaintext inputs, malformed ciphertexts, refused calls.

Each attack gives a `Check` with a finding when it succeeded; the command prints them all and
exits 1 on any finding (a run that fails is one)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from encdyn.attacks import run_all
from encdyn.attacks.evidence import Check, Evidence, Public
from encdyn.attacks.wire import PUBLIC_FILE, REFUSED, TIMING
from encdyn.errors import UserError
from encdyn.fmucache import FmuCache
from encdyn.graph import Graph, VarRef, expand_connection, load_graph
from encdyn.master import simulate
from encdyn.modeldesc import variables_of

DIAGNOSE = "diagnose"
KEY_FILE = "keyFile"  # a key holder's parameter (docs/fmu_contract.md)
_CIPHER_ARGS = {"lambda": "lambda_", "rho": "rho", "rhoPrime": "rho_prime", "resolution": "resolution"}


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


def diagnosing(g: Graph) -> list[str]:
    """The components that run in test-bed mode, as the graph (and --set) leaves them."""
    return [n for n, c in g.components.items() if c.resolved_parameters().get(DIAGNOSE) is True]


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
        fields = dict(line.split(" ", 1) for line in ctx.key_text().splitlines() if " " in line)
        sizes = {k: int(fields[k]) for k in ("lambda", "rho", "rho_prime") if k in fields}
        return Public(path, ctx.scheme, _ciphertext_modulus(ctx), encrypts, sizes)


def _ciphertext_modulus(ctx: Any) -> int | None:
    """What every ciphertext value is below: N for dyer, N² for paillier, plain's capacity; None
    for a scheme whose ciphertexts are no integer (the SEAL schemes' polynomials)."""
    if ctx.scheme == "dyer":
        return int(ctx.public_export("N"))
    if ctx.scheme == "paillier":
        return int(ctx.public_export("N2"))
    if ctx.scheme == "plain":
        return 1 << int(ctx.key_bits("modulus"))
    return None


def key_holders_secret(g: Graph, key_id: str) -> Any:
    """A context with the key holders' secret key (to verify what an attack recovered): from the
    first key holder whose key has the public file's key id, by its keyFile or its seed; None
    when none is reproducible (a key from OS entropy)."""
    from encdyn.cipher import CipherError, Context

    for comp in g.components.values():
        values = comp.resolved_parameters()
        if KEY_FILE not in values:
            continue
        try:
            if values[KEY_FILE]:
                ctx = Context.from_key_file(values[KEY_FILE], want="secret", diagnose=False, expose_key=True)
            elif isinstance(values.get("seed"), int) and values["seed"] >= 0:
                ctx = Context(values["cipher"], seed=values["seed"], diagnose=False, expose_key=True,
                              **{arg: values[p] for p, arg in _CIPHER_ARGS.items()})
            else:
                continue
        except CipherError:
            continue  # the run itself reports a key holder whose key does not load
        if ctx.key_id == key_id:
            return ctx
        ctx.close()
    return None


def observe(g: Graph, evaluator: str, public: Public, cache: FmuCache) -> Evidence | Check:
    """Run g recording both ends of every connection of the evaluator; a failed run is a Check
    with its finding (nothing can be certified)."""
    into = [c for c in g.connections if c.dst.comp == evaluator]
    out = [c for c in g.connections if c.src.comp == evaluator]
    binary = [c for c in into + out if c.binary]
    if binary:  # an audit that did not read them would certify what it never attacked
        raise UserError(f"{g.name}: '{binary[0].src}' -> '{binary[0].dst}' is an FMI 3.0 Binary ciphertext "
                        "connection, which the audit does not read yet (expected the FMI 2.0 graph of "
                        "this system: its Integer limb arrays)")
    extra = [link.src for c in into + out for link in expand_connection(g.components, c)]
    g.record = [*g.record, *(r for r in dict.fromkeys(extra) if r not in g.record)]
    comp = g.components[evaluator]
    refused = [VarRef(evaluator, REFUSED)] if REFUSED in variables_of(comp.md) else []
    trace = simulate(g, cache, refused)
    if trace.error is not None:
        return Check("the graph runs", f"{g.name} as given", f"the audit run failed, so nothing can be "
                     f"certified: {trace.error}")
    col = {name: i for i, name in enumerate(trace.columns)}

    def series(c: Any) -> list[list[int]]:
        idx = [col[str(link.src)] for link in expand_connection(g.components, c)]
        rows = trace.rows[:1] if c.initial else trace.rows  # an initial connection crossed once
        return [[int(row[i]) for i in idx] for row in rows]

    return Evidence(
        entering={c: series(c) for c in into if c.limbs},
        leaving={c: series(c) for c in out if c.limbs},
        scalars_in=[(c, g.components[c.src.comp].variable(c.src.var).type) for c in into if not c.limbs],
        parameters=dict(comp.parameters),
        refused=int(trace.final[str(refused[0])]) if refused else None,
        public=public,
        holds={c: _hold(g, c.src.comp) for c in into + out if c.limbs},
        diagnosing=diagnosing(g),
    )


def _hold(g: Graph, comp: str) -> int:
    """Communication points over which a sampled producer holds one output (1: fresh each point)."""
    ts = g.components[comp].resolved_parameters().get(TIMING)
    return max(1, round(ts / g.step)) if isinstance(ts, float) and ts > g.step else 1


def audit(path: Path, component: str | None = None,
          overrides: dict[str, Any] | None = None) -> tuple[str, list[Check]]:
    """(evaluator, checks) of one graph as it runs: every attack run, clean or with its finding."""
    from encdyn.cipher import Context

    g = load_graph(path, overrides or {})
    evaluator = evaluator_of(g, component)
    public = public_file(evaluator, g.components[evaluator].parameters)
    with FmuCache() as cache:
        ev = observe(g, evaluator, public, cache)
    if isinstance(ev, Check):
        return evaluator, [ev]
    with Context.from_key_file(public.path, want="public", diagnose=False) as pub:
        ev.secret = key_holders_secret(g, pub.key_id)
    try:
        return evaluator, run_all(ev)
    finally:
        if ev.secret is not None:
            ev.secret.close()
