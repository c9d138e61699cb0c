"""What the wire itself gives away: the graph's test-bed mode, plaintext inputs, diagnostic
shadows, malformed ciphertexts (judged by the cipher library's own cipher_unpack) and calls the
evaluator's public context refused."""

from __future__ import annotations

from encdyn import limbs
from encdyn.attacks.evidence import Check, Evidence

PUBLIC_FILE = "publicFile"  # the evaluator's one cipher parameter (docs/fmu_contract.md)
REFUSED = "refusedCalls"  # its output: calls its public context refused (encrypt, decrypt)
TIMING = "Ts"  # a public parameter: when it samples, not what


def graph_as_run(ev: Evidence) -> Check:
    check = Check("no component runs in test-bed mode (diagnose = true)", "the graph as given, with --set")
    if ev.diagnosing:
        check.finding = (f"{', '.join(f'{n}.diagnose' for n in ev.diagnosing)} = true: its ciphertexts carry "
                         "their plaintext as a shadow to whoever receives them")
    return check


def only_ciphertexts(ev: Evidence) -> Check:
    check = Check("only ciphertexts and the public file reached it",
                  f"{len(ev.entering)} ciphertext inputs, parameters {', '.join(ev.parameters) or 'none'}")
    if ev.scalars_in:
        c, kind = ev.scalars_in[0]
        check.finding = (f"input '{c.dst}' is fed '{c.src}', {'an' if kind[0] in 'AEIOU' else 'a'} {kind}, "
                         "not a ciphertext: that signal reaches the evaluator in the clear")
    elif other := [k for k in ev.parameters if k not in (PUBLIC_FILE, TIMING)]:
        check.finding = (f"parameter '{other[0]}' = {ev.parameters[other[0]]!r} is set on it (expected only "
                         f"{PUBLIC_FILE} and {TIMING}: a value it computes with must come as a ciphertext)")
    elif not ev.public.encrypts:
        check.finding = f"the public file {ev.public.path} is of a scheme that does not encrypt (plain)"
    return check


def shadows(ev: Evidence) -> Check:
    seen = list(ev.all_seen())
    check = Check("no ciphertext carries a diagnostic shadow", f"{len(seen)} ciphertexts in and out")
    shadowed = [s for s in seen if limbs.is_diagnostic(s.wire)]
    if shadowed:
        first = shadowed[0]
        check.finding = (f"{len(shadowed)} ciphertexts carry the diagnostic flag, the first "
                         f"{first.direction} on {first.where}: its shadow holds the plaintext")
    return check


def well_formed(ev: Evidence) -> Check:
    from encdyn.cipher import CipherError, Context

    seen = list(ev.all_seen())
    check = Check("every Integer is part of a well-formed ciphertext of the public key (cipher_unpack)",
                  f"{len(seen)} ciphertexts in and out, of the public file's {ev.public.scheme} key")
    with Context.from_key_file(ev.public.path, want="public", diagnose=False) as ctx:
        for s in seen:
            try:
                ctx.unpack(s.wire)
            except CipherError as exc:
                check.finding = f"{s.direction} on {s.where}: {exc.message}"
                return check
    return check


def refused(ev: Evidence) -> Check:
    check = Check("no encrypt or decrypt attempted on its public context", f"output {REFUSED}")
    if ev.refused is None:
        check.finding = f"it has no output {REFUSED}, so its refused calls cannot be counted"
    elif ev.refused:
        check.finding = (f"its public context refused {ev.refused} calls (encrypt or decrypt, which need "
                         "the secret key)")
    return check
