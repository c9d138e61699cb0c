"""seal-bfv (Microsoft SEAL's BFV behind the cipher ABI) against exact integer arithmetic and the
`plain` backend: random add/sub/mul/mul_int chains decrypt to exactly plain's integers and scales
while |m| < t/2 and the noise budget lasts (verdict EXACT); past t/2 the verdict is a plaintext
overflow; security below 128 bits is refused unless asked for; ciphertexts round-trip as bytes."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from encdyn.cipher import CipherError, Code, Context, Verdict

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
Expr = Any  # ("x", i) | (op, Expr, Expr) | ("mul_int", Expr, int)
RHO = 40  # t = 2^40
BFV = {"lambda_": 128, "rho": RHO, "rho_prime": 218, "resolution": 0.01}  # N = 8192


@pytest.fixture(scope="module")
def bfv(built_lib_dir) -> Context:
    if not (built_lib_dir / "libcipher_seal-bfv.so").exists():
        pytest.skip("seal-bfv is not built (scripts/setup.sh builds SEAL, ./build_fmus.sh the backends)")
    return Context("seal-bfv", seed=7, **BFV)


@pytest.fixture(scope="module")
def plain(built_lib_dir) -> Context:
    return Context("plain", lambda_=0, rho=0, rho_prime=0, resolution=0.01)


@st.composite
def chains(draw: st.DrawFn) -> tuple[list[int], Expr]:
    inputs = draw(st.lists(st.integers(-(2**12), 2**12), min_size=1, max_size=3))
    leaf = st.tuples(st.just("x"), st.integers(0, len(inputs) - 1))

    def extend(children: st.SearchStrategy) -> st.SearchStrategy:
        return st.one_of(
            st.tuples(st.sampled_from(["add", "sub", "mul"]), children, children),
            st.tuples(st.just("mul_int"), children, st.integers(-50, 50)),
        )

    return inputs, draw(st.recursive(leaf, extend, max_leaves=4))


def depth(expr: Expr) -> int:
    if expr[0] == "x":
        return 0
    if expr[0] == "mul_int":
        return depth(expr[1])
    return max(depth(expr[1]), depth(expr[2])) + (expr[0] == "mul")


def evaluate(expr: Expr, leaves: list, ops: dict[str, Callable]) -> Any:
    if expr[0] == "x":
        return leaves[expr[1]]
    if expr[0] == "mul_int":
        return ops["mul_int"](evaluate(expr[1], leaves, ops), expr[2])
    return ops[expr[0]](evaluate(expr[1], leaves, ops), evaluate(expr[2], leaves, ops))


OPS: dict[str, Callable] = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "mul_int": lambda a, v: a * v,
}
@SETTINGS
@given(chains())
def test_bfv_equals_plain_while_nothing_overflows(bfv, plain, chain):
    inputs, expr = chain
    if depth(expr) > 2:
        return  # depth 2 is what N = 8192 at t = 2^40 holds (the BFV bound)
    # every input at scale 0, so that any sum is of equal scales: scales are the dispatcher's
    exact = evaluate(expr, inputs, OPS)
    got, verdict = evaluate(expr, [bfv.encrypt_integer(m, 0) for m in inputs], OPS).decrypt_integer()
    want, _ = evaluate(expr, [plain.encrypt_integer(m, 0) for m in inputs], OPS).decrypt_integer()
    assert want == exact
    if 2 * abs(exact) < 2**RHO:
        assert (got, verdict) == (exact, Verdict.EXACT)
    else:
        assert verdict == Verdict.PLAINTEXT_OVERFLOW
        assert (got - exact) % 2**RHO == 0  # BFV computed m mod t exactly: only the range was lost


def test_bfv_decrypts_to_plain_values(bfv, plain):
    """The same fixed-point values, bit for bit, at every scale a product takes."""
    for x, y in ((1.25, -0.37), (-3.0, 0.01), (0.0, 2.5)):
        for ctx in (bfv, plain):
            r = ctx.encrypt(x) * ctx.encrypt(y) + ctx.encrypt(x, scale=2)
            r = r * ctx.encrypt(y)
            if ctx is bfv:
                got = r.decrypt_verdict()
            else:
                want = r.decrypt_verdict()
        assert got == want
        assert got[1] == Verdict.EXACT


def test_plaintext_overflow_is_classified(bfv):
    big = bfv.encrypt_integer(2**20)
    m, verdict = (big * big).decrypt_integer()  # 2^40 = t: wraps to 0
    assert (m, verdict) == (0, Verdict.PLAINTEXT_OVERFLOW)


def test_security_below_128_bits_refused(built_lib_dir, bfv):
    with pytest.raises(CipherError) as e:
        Context("seal-bfv", lambda_=80, rho=20, rho_prime=109, resolution=1.0, seed=1)
    assert e.value.code == Code.PARAM and "lambda = 80" in e.value.message
    with pytest.raises(CipherError) as e:
        Context("seal-bfv", lambda_=128, rho=20, rho_prime=1000, resolution=1.0, seed=1)
    assert "HomomorphicEncryption.org" in e.value.message
    weak = Context("seal-bfv", lambda_=80, rho=16, rho_prime=60, resolution=1.0, seed=1, insecure=True)
    assert weak.encrypt_integer(-99).decrypt_integer() == (-99, Verdict.EXACT)


@pytest.mark.parametrize("backend", ["dyer", "seal-bfv"])
def test_bytes_round_trip(built_lib_dir, bfv, backend):
    ctx = bfv if backend == "seal-bfv" else Context("dyer", lambda_=128, rho=1, rho_prime=36, seed=3)
    ct = ctx.encrypt_integer(-12345, scale=2)
    data = ctx.serialize(ct)
    assert len(data) % 4 == 0 and len(data) <= ctx.max_bytes
    back = ctx.deserialize(data)
    assert back.decrypt_integer() == (-12345, Verdict.EXACT) and back.scale == 2
    with pytest.raises(CipherError) as e:
        ctx.deserialize(data[:-1])
    assert e.value.code == Code.HEADER


def test_cipher_info_reports_the_ring_and_sizes(bfv, capsys):
    from encdyn import cli

    assert cli.main(["cipher", "info", "--scheme", "seal-bfv", "--lambda", "128", "--rho", "32",
                     "--rho-prime", "218", "--seed", "1", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    lat = info["lattice"]
    assert (lat["security"], lat["N"], lat["q_bits"]) == (128, 8192, 218)
    # two polynomials of N coefficients in each of the 4 data primes, 8 bytes each, + header
    assert lat["ciphertext_bytes"] == 4 * (4 + 5) + 2 * 8192 * 4 * 8
    assert info["security"]["level_bits"] == 128
    assert cli.main(["cipher", "info", "--scheme", "seal-bfv", "--lambda", "80", "--rho", "20",
                     "--rho-prime", "109"]) == 2
    assert "lambda = 80" in capsys.readouterr().err


def test_key_files_carry_a_working_evaluator(bfv, tmp_path, capsys):
    """encdyn cipher keygen for seal-bfv: the public file (public and relinearization keys) gives
    an evaluator that multiplies; the secret file decrypts what it computed."""
    from encdyn import cli

    key = tmp_path / "k"
    assert cli.main(["cipher", "keygen", "--scheme", "seal-bfv", "--lambda", "128", "--rho", "22",
                     "--rho-prime", "109", "--resolution", "0.01", "--out", str(key)]) == 0
    assert oct(key.stat().st_mode & 0o777) == "0o600"
    evaluator = Context.from_key_file(key.with_name("k.pub"), want="public")
    holder = Context.from_key_file(key, want="secret")
    assert evaluator.is_public and evaluator.key_id == holder.key_id
    product = evaluator.encrypt(1.5) * evaluator.encrypt(-0.25) + evaluator.encrypt(0.1, scale=2)
    assert holder.ciphertext(product.limbs).decrypt_verdict() == (150 * -25 * 1e-4 + 0.1, Verdict.EXACT)
    with pytest.raises(CipherError) as e:
        product.decrypt()
    assert e.value.code == Code.KEY
