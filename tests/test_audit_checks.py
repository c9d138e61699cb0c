"""The audit's checks on what crossed an evaluator's boundary, fed real Dyer ciphertexts of the
cipher library (in the wire form: header and value limbs, cipher.h) and hand-made defects; the
reference for N and the value is the pure-Python decoder of tests/pyref."""

from __future__ import annotations

from pathlib import Path

import pytest
from pyref.limbs import decode, from_int

from encdyn import limbs
from encdyn.audit import Observed, Public, checks
from encdyn.cipher import Context
from encdyn.graph import Connection, VarRef

SIGNAL = Connection(VarRef("site", "cx"), VarRef("cloud", "cx"), 0)
OUT = Connection(VarRef("cloud", "tau"), VarRef("site", "tau"), 0)


@pytest.fixture(scope="module")
def ctx():
    with Context("dyer", lambda_=64, rho=1, rho_prime=16, seed=3, diagnose=False) as c:
        yield c


def wire(ctx, x: float, diagnose_ctx=None) -> list[int]:
    c = (diagnose_ctx or ctx).encrypt(x, 1)
    return [int(v) for v in c.limbs[: limbs.HEADER_LIMBS + ctx.value_limbs]]


def public(ctx) -> Public:
    return Public(path=Path("k.pub"), modulus=ctx.public_export("N"), tag=ctx.scheme_tag, encrypts=True)


def observed(series_in, series_out=None, **kw) -> Observed:
    base = dict(entering={SIGNAL: series_in}, leaving={OUT: series_out or []}, scalars_in=[],
                parameters={"publicFile": "k.pub", "Ts": 0.004}, refused=0)
    return Observed(**{**base, **kw})


def findings(obs, ctx) -> dict[str, str | None]:
    return {c.name.split()[0] + " " + c.name.split()[1]: c.finding for c in checks(obs, public(ctx))}


def test_fresh_dyer_ciphertexts_are_clean(ctx):
    series = [wire(ctx, 0.1 * k) for k in range(20)] + [wire(ctx, 0.5) for _ in range(5)]
    ct = series[0]
    assert limbs.value(ct) == decode(ct, ctx.value_limbs).value < ctx.public_export("N")
    assert all(f is None for f in findings(observed(series, series[:3]), ctx).values())


def test_a_repeated_ciphertext_is_a_finding(ctx):
    series = [wire(ctx, 0.1 * k) for k in range(5)]
    series.append(list(series[2]))
    f = findings(observed(series), ctx)["no ciphertext"]
    assert f == ("'site.cx' -> 'cloud.cx' sent the same ciphertext at points 2 and 5: its encryption "
                 "is not randomized, equal plaintexts show as equal")


def test_a_producer_holding_its_sample_is_no_repeat(ctx):
    fresh = [wire(ctx, 0.25) for _ in range(4)]
    held = [fresh[k // 3] for k in range(12)]  # sampled every 3 points
    assert findings(observed(held, holds={SIGNAL: 3}), ctx)["no ciphertext"] is None
    assert findings(observed(held), ctx)["no ciphertext"].startswith(
        "'site.cx' -> 'cloud.cx' sent the same ciphertext at points 0 and 1")


def test_a_diagnostic_ciphertext_is_a_finding(ctx):
    with Context("dyer", lambda_=64, rho=1, rho_prime=16, seed=3, diagnose=True) as diag:
        shadowed = [int(v) for v in diag.encrypt(0.3, 1).limbs]
    assert decode(shadowed, diag.value_limbs).shadow == 60  # 0.3 / 0.005: the plaintext rides along
    f = findings(observed([wire(ctx, 0.1), shadowed]), ctx)["every Integer"]
    assert f == ("entering on 'site.cx' -> 'cloud.cx' at point 1: it carries the diagnostic flag: its "
                 "shadow holds the plaintext")


def _value_n(ct: list[int], n: int) -> list[int]:
    v = len(ct) - limbs.HEADER_LIMBS
    return [*ct[:2], v, ct[3], *from_int(n, v)]  # every value limb used, value exactly N


MALFORMED = {
    "no magic": (lambda ct, n: [0, *ct[1:]], "limb 1 is 0, not the ciphertext magic 0x4544"),
    "foreign scheme": (lambda ct, n: [ct[0] + 1, *ct[1:]],
                       "scheme tag 3 (expected 2, the public file's scheme)"),
    "value N": (_value_n, "its value has"),
    "padding": (lambda ct, n: [*ct, 7], "past its value is 7, not 0"),
    "used count": (lambda ct, n: [*ct[:2], len(ct), *ct[3:]], "used value limbs in an array of"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_a_malformed_ciphertext_leaving_is_a_finding_naming_why(ctx, case):
    edit, expected = MALFORMED[case]
    ct = wire(ctx, 0.2)
    f = findings(observed([ct], [ct, edit(list(ct), ctx.public_export("N"))]), ctx)["every Integer"]
    assert f.startswith("leaving on 'cloud.tau' -> 'site.tau' at point 1: ")
    assert expected in f


def test_a_plaintext_input_or_parameter_or_refused_call_is_a_finding(ctx):
    series = [wire(ctx, 0.1 * k) for k in range(3)]
    scalar = Connection(VarRef("site", "x"), VarRef("cloud", "xm"), 0)
    f = findings(observed(series, scalars_in=[(scalar, "Real")]), ctx)["only ciphertexts"]
    assert f == ("input 'cloud.xm' is fed 'site.x', a Real, not a ciphertext: that signal reaches the "
                 "evaluator in the clear")
    f = findings(observed(series, parameters={"publicFile": "k.pub", "K": 2.0}), ctx)["only ciphertexts"]
    assert f.startswith("parameter 'K' = 2.0 is set on it")
    assert findings(observed(series, refused=2), ctx)["no encrypt"] == (
        "its public context refused 2 calls (encrypt or decrypt, which need the secret key)")
    no_counter = findings(observed(series, refused=None), ctx)["no encrypt"]
    assert no_counter.startswith("it has no output refusedCalls")
