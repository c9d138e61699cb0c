"""The audit's attacks on what crossed an evaluator's boundary, fed real Dyer ciphertexts of the
cipher library (in the wire form: header and value limbs, cipher.h) and hand-made defects. The
references: the pure-Python decoder of tests/pyref for the value, the key the library generated
(secret_export) for what the lattice attack recovers, and the plaintexts encrypted here."""

from __future__ import annotations

import pytest
from pyref.limbs import decode, from_int

from encdyn import limbs
from encdyn.attacks import lattice, reuse, run_all, wire
from encdyn.attacks.evidence import Evidence, Public
from encdyn.cipher import Context
from encdyn.graph import Connection, VarRef

SIGNAL = Connection(VarRef("site", "cx"), VarRef("cloud", "cx"), 0)
GAIN = Connection(VarRef("site", "ck"), VarRef("cloud", "ck"), 0)
OUT = Connection(VarRef("cloud", "tau"), VarRef("site", "tau"), 0)
LAMBDA, RHO, RHO_PRIME = 64, 1, 16


@pytest.fixture(scope="module")
def key(tmp_path_factory):
    """A seeded key, its public file (what the evaluator has) and the seed's secret context."""
    ctx = Context("dyer", lambda_=LAMBDA, rho=RHO, rho_prime=RHO_PRIME, seed=3, diagnose=False,
                  expose_key=True)
    pub = tmp_path_factory.mktemp("key") / "k.pub"
    pub.write_text(ctx.key_text())
    yield ctx, pub
    ctx.close()


def wire_of(ctx, x: float) -> list[int]:
    return [int(v) for v in ctx.encrypt(x, 1).limbs[: limbs.HEADER_LIMBS + ctx.value_limbs]]


def evidence(key, series_in, series_out=None, **kw) -> Evidence:
    ctx, pub = key
    public = Public(pub, "dyer", ctx.public_export("N"), True,
                    {"lambda": LAMBDA, "rho": RHO, "rho_prime": RHO_PRIME})
    base = dict(entering={SIGNAL: series_in}, leaving={OUT: series_out or []}, scalars_in=[],
                parameters={"publicFile": str(pub), "Ts": 0.004}, refused=0, public=public)
    return Evidence(**{**base, **kw})


def finding(attack, ev) -> str | None:
    return attack(ev).finding


def test_fresh_dyer_ciphertexts_pass_every_generic_attack(key):
    ctx, _ = key
    series = [wire_of(ctx, 0.1 * k) for k in range(20)] + [wire_of(ctx, 0.5) for _ in range(5)]
    assert limbs.value(series[0]) == decode(series[0], ctx.value_limbs).value < ctx.public_export("N")
    checks = run_all(evidence(key, series, [wire_of(ctx, 0.7) for _ in range(3)]))
    assert [c.finding for c in checks[:-1]] == [None] * (len(checks) - 1)  # the last: the key attack


def test_a_ciphertext_anywhere_twice_is_a_repeat(key):
    ctx, _ = key
    series = [wire_of(ctx, 0.1 * k) for k in range(5)]
    other = [wire_of(ctx, 0.2) for _ in range(5)]
    other[3] = list(series[2])  # on another signal, at another point
    f = finding(reuse.repeats, evidence(key, series, entering={SIGNAL: series, GAIN: other}))
    assert f == ("1 pair of equal ciphertexts: 'site.cx' at point 2 = 'site.ck' at point 3: the encryption "
                 "is not fresh, equal plaintexts show as equal")


def test_a_producer_holding_its_sample_is_no_repeat(key):
    ctx, _ = key
    fresh = [wire_of(ctx, 0.25) for _ in range(4)]
    held = [fresh[k // 3] for k in range(12)]  # sampled every 3 points
    assert finding(reuse.repeats, evidence(key, held, holds={SIGNAL: 3})) is None
    assert finding(reuse.repeats, evidence(key, held)).startswith("8 pairs of equal ciphertexts")


def test_two_contexts_of_one_seed_share_noise_unless_each_has_its_stream(key):
    # the split teleoperation's two key holders, both seeded 1 (one key): as cipher_create
    # leaves them, their j-th encryptions share (s, r), so c_a - c_b = m_a - m_b exactly
    def holder(stream: str | None) -> Context:
        c = Context("dyer", lambda_=LAMBDA, rho=RHO, rho_prime=RHO_PRIME, seed=3, diagnose=False)
        if stream is not None:
            c.noise_stream(stream)
        return c

    xs, ks = [0.1 * k for k in range(6)], [1.5] * 6
    for streams, shared in (((None, None), True), (("keyholder/site_m", "keyholder/site_s"), False)):
        with holder(streams[0]) as a, holder(streams[1]) as b:
            signal = [wire_of(a, x) for x in xs]
            ev = evidence(key, signal, entering={SIGNAL: signal, GAIN: [wire_of(b, k) for k in ks]})
        f = finding(reuse.noise_reuse, ev)
        if shared:
            # point k of both signals: Enc(1.5) - Enc(0.1 k), 300 - 20 k in units of 0.005
            assert f.startswith("6 pairs of ciphertexts differ by little: ")
            _, pairs = reuse._pairs(ev, ev.public.modulus, 1 << 128)
            expected = [(k, k, 300 - 20 * k) for k in range(6)]
            assert sorted((b.point, a.point, d) for a, b, d in pairs) == expected
            assert all((a.connection, b.connection) == (SIGNAL, GAIN) for a, b, _ in pairs)
        else:
            assert f is None


def test_the_lattice_attack_recovers_the_library_key_and_decrypts(key):
    ctx, _ = key
    xs = [0.05 * k - 0.3 for k in range(12)]
    series = [wire_of(ctx, x) for x in xs]
    gain = [wire_of(ctx, 2.5) for _ in range(4)]  # a constant plaintext: the gcd gives kappa
    d = lattice.Dyer(ctx.public_export("N"), LAMBDA, RHO, RHO_PRIME)
    got = lattice.recover(d, [limbs.value(c) for c in series],
                          [[limbs.value(c) for c in s] for s in (series, gain)])
    assert (got.p, got.kappa) == (ctx.secret_export("p"), ctx.secret_export("kappa"))
    assert got.ciphertexts == lattice.ciphertexts_needed(d)
    decrypted = [lattice.decrypt(got.p, got.kappa, limbs.value(c)) for c in series]
    assert decrypted == [round(x / 0.005) for x in xs]


def test_the_key_recovery_check_reports_and_verifies(key):
    ctx, _ = key
    series = [wire_of(ctx, 0.05 * k) for k in range(12)]
    gain = [wire_of(ctx, 2.5) for _ in range(4)]
    ev = evidence(key, series, entering={SIGNAL: series, GAIN: gain}, secret=ctx)
    check = run_all(ev)[-1]
    d = lattice.Dyer(ctx.public_export("N"), LAMBDA, RHO, RHO_PRIME)
    t = lattice.ciphertexts_needed(d)
    assert check.finding.startswith(f"key recovered from {t} ciphertexts in ")
    assert check.finding.endswith(f"(lattice of dimension {t + 1} from {t} ciphertexts): N = p·q, κ of "
                                  f"{RHO_PRIME - RHO} bits; p and κ are the key holders'; all 16 recorded "
                                  "ciphertexts decrypt to what the key holders encrypted")


def test_too_few_ciphertexts_for_the_lattice_is_no_finding(key):
    ctx, _ = key
    ev = evidence(key, [wire_of(ctx, 0.1)])
    check = run_all(ev)[-1]
    assert check.finding is None and check.checked.endswith(", 1 seen")


def test_a_diagnostic_ciphertext_is_a_finding(key):
    with Context("dyer", lambda_=LAMBDA, rho=RHO, rho_prime=RHO_PRIME, seed=3, diagnose=True) as diag:
        shadowed = [int(v) for v in diag.encrypt(0.3, 1).limbs]
    assert decode(shadowed, diag.value_limbs).shadow == 60  # 0.3 / 0.005: the plaintext rides along
    f = finding(wire.shadows, evidence(key, [wire_of(key[0], 0.1), shadowed]))
    assert f == ("1 ciphertexts carry the diagnostic flag, the first entering on 'site.cx' at point 1: its "
                 "shadow holds the plaintext")
    diagnosing = evidence(key, [], diagnosing=["site_m", "site_s"])
    assert finding(wire.graph_as_run, diagnosing) == (
        "site_m.diagnose, site_s.diagnose = true: its ciphertexts carry their plaintext as a shadow to "
        "whoever receives them")


def _value_n(ct: list[int], n: int) -> list[int]:
    v = len(ct) - limbs.HEADER_LIMBS
    return [*ct[:2], v, ct[3], *from_int(n, v)]  # every value limb used, value exactly N


# what the library's cipher_unpack says (codec.c), including what a Python twin missed
MALFORMED = {
    "no magic": (lambda ct, n: [0, *ct[1:]], "bad magic 0x0000 in ct[0] (expected 0x4544)"),
    "foreign scheme": (lambda ct, n: [ct[0] + 1, *ct[1:]], "foreign scheme tag 3 in ct[0] (this context: 2)"),
    "value N": (_value_n, "-bit ciphertext modulus"),
    "padding": (lambda ct, n: [*ct, 7], "past the ciphertext"),
    "used count": (lambda ct, n: [*ct[:2], len(ct), *ct[3:]], "used length"),
    "fingerprint": (lambda ct, n: [*ct[:3], ct[3] ^ 0x100, *ct[4:]], "foreign key fingerprint"),
    "negative flag": (lambda ct, n: [*ct[:3], ct[3] | 0x04, *ct[4:]],
                      "negative flag on a scheme with a modulus"),
    "scale": (lambda ct, n: [ct[0], 9999, *ct[2:]], "scale 9999 in ct[1] outside"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_a_malformed_ciphertext_leaving_is_a_finding_naming_why(key, case):
    ctx, _ = key
    edit, expected = MALFORMED[case]
    ct = wire_of(ctx, 0.2)
    f = finding(wire.well_formed, evidence(key, [ct], [ct, edit(list(ct), ctx.public_export("N"))]))
    assert f.startswith("leaving on 'cloud.tau' at point 1: ")
    assert expected in f


def test_a_plaintext_input_or_parameter_or_refused_call_is_a_finding(key):
    ctx, _ = key
    series = [wire_of(ctx, 0.1 * k) for k in range(3)]
    scalar = Connection(VarRef("site", "x"), VarRef("cloud", "xm"), 0)
    f = finding(wire.only_ciphertexts, evidence(key, series, scalars_in=[(scalar, "Real")]))
    assert f == ("input 'cloud.xm' is fed 'site.x', a Real, not a ciphertext: that signal reaches the "
                 "evaluator in the clear")
    f = finding(wire.only_ciphertexts, evidence(key, series, parameters={"publicFile": "k.pub", "K": 2.0}))
    assert f.startswith("parameter 'K' = 2.0 is set on it")
    assert finding(wire.refused, evidence(key, series, refused=2)) == (
        "its public context refused 2 calls (encrypt or decrypt, which need the secret key)")
    no_counter = finding(wire.refused, evidence(key, series, refused=None))
    assert no_counter.startswith("it has no output refusedCalls")


def test_the_attack_size_follows_the_gaussian_heuristic():
    # t > eta / (lambda - 2 nu - 1), plus the slack: teleop (7 + slack) and Duffing (9 + slack)
    teleop = lattice.Dyer(1, 128, 1, 32)
    duffing = lattice.Dyer(1, 256, 1, 36)
    assert (teleop.eta, teleop.nu) == (384, 31)
    assert lattice.ciphertexts_needed(teleop) == 384 // 65 + 1 + lattice.SLACK
    assert (duffing.eta, lattice.ciphertexts_needed(duffing)) == (1564, 1564 // 185 + 1 + lattice.SLACK)
    assert lattice.ciphertexts_needed(lattice.Dyer(1, 64, 1, 33)) is None  # noise 2^64 >= p


def test_a_named_noise_stream_is_reproducible_and_survives_a_restart():
    def draws(stream: str | None, restart: bool = False) -> list[bytes]:
        with Context("dyer", lambda_=LAMBDA, rho=RHO, rho_prime=RHO_PRIME, seed=3, diagnose=False) as c:
            if stream is not None:
                c.noise_stream(stream)
            if restart:
                c.encrypt(0.1)
                c.restart(0.005)
            return [c.encrypt(0.1).limbs.tobytes() for _ in range(3)]

    assert draws("keyholder/site_m") == draws("keyholder/site_m") == draws("keyholder/site_m", restart=True)
    assert draws(None) == draws("")  # the default stream: what cipher_create draws (golden tests)
    assert not set(draws("keyholder/site_m")) & set(draws("keyholder/site_s"))
    assert not set(draws("keyholder/site_m")) & set(draws(None))


def test_the_docs_table_is_the_benchmarks_and_its_sizes_are_the_audits(repo_root):
    # benchmarks/bench_dyer_lattice.py --docs docs/ciphers.md writes the table between its markers;
    # its deterministic columns follow from lambda at rho = 1, rho' = 36 as the audit computes them
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench", repo_root / "benchmarks" / "bench_dyer_lattice.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    text = (repo_root / "docs" / "ciphers.md").read_text()
    table = text.split(bench.BEGIN + "\n", 1)[1].split(bench.END, 1)[0].splitlines()[2:]
    rows = [[cell.strip() for cell in line.strip("|").split("|")] for line in table]
    assert [int(r[0]) for r in rows] == list(bench.LAMBDAS)  # every lambda the script measures
    for lam, eta, t, dim, _, recovered, keys, _ in rows:
        d = lattice.Dyer(1, int(lam), bench.RHO, bench.RHO_PRIME)
        need = lattice.ciphertexts_needed(d)
        assert (int(eta), int(t), int(dim)) == (d.eta, need, need + 1)
        assert recovered == f"5/{bench.KEYS}"
        assert keys == ("library" if d.eta <= bench.LIBRARY_MAX_ETA else "q not prime")
