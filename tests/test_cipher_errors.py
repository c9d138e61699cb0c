"""Bad parameters and malformed ciphertexts raise CipherError with the documented code
(cipher.h) and the library's message; a wrong context is caught in Python before C is called."""

from __future__ import annotations

import math

import pytest
from pyref import bridge, limbs

from encdyn.cipher import CipherError, Code, Context, Verdict


def _dyer(**kw: object) -> Context:
    params = {"lambda_": 128, "rho": 1, "rho_prime": 32, "seed": 51} | kw
    return Context("dyer", **params)


@pytest.fixture(scope="module")
def ctx(built_lib_dir):
    with _dyer() as c:
        yield c


def _raises(code: Code, fn: object, *args: object) -> CipherError:
    with pytest.raises(CipherError) as info:
        fn(*args)
    err = info.value
    assert err.code == code and err.code_name == code.c_name
    assert err.message and err.function
    return err


@pytest.mark.parametrize(
    ("params", "names"),
    [
        ({"rho_prime": 2}, ("nu", "rho")),  # nu = 1 < 2
        ({"rho": 5, "rho_prime": 5}, ("nu", "rho")),  # nu = 0
        ({"lambda_": 16, "rho_prime": 15}, ("eta",)),  # eta = 17 - 16 = 1 < 2
        ({"lambda_": 8, "rho_prime": 4}, ("lambda",)),  # below the smallest supported p
        ({"lambda_": 0}, ("lambda",)),
        ({"resolution": 0.0}, ("resolution",)),
        ({"resolution": -0.1}, ("resolution",)),
        ({"resolution": math.nan}, ("resolution",)),
    ],
)
def test_bad_dyer_parameters_name_the_parameter(built_lib_dir, params, names):
    with pytest.raises(CipherError) as info:
        _dyer(**params)
    err = info.value
    assert err.code == Code.PARAM and err.function == "cipher_create"
    assert any(n in err.message for n in names), err.message


@pytest.mark.parametrize("backend", ["nosuchscheme", "/nonexistent/libcipher_x.so", "bad name"])
def test_unknown_backend(built_lib_dir, backend):
    with pytest.raises(CipherError) as info:
        Context(backend, seed=1)
    assert info.value.code == Code.BACKEND and backend in info.value.message


def test_library_that_is_no_backend(built_lib_dir, tmp_path, monkeypatch):
    junk = tmp_path / "libcipher_junk.so"
    junk.write_text("not a shared library")
    monkeypatch.setenv("ENCDYN_ALLOW_BACKENDS", str(junk))  # a path outside the library's directory
    gmp = next(built_lib_dir.glob("libgmp.so.*"))  # a real shared library, but no backend
    for path, why in ((gmp, "encdyn_cipher_backend"), (junk, "cannot load")):
        with pytest.raises(CipherError) as info:
            Context(path, seed=1)
        assert info.value.code == Code.BACKEND and why in info.value.message


def test_seed_out_of_range(built_lib_dir):
    with pytest.raises(CipherError) as info:
        _dyer(seed=1 << 64)
    assert info.value.code == Code.PARAM and "seed" in info.value.message


def _tampered(ctx: Context, index: int, value: int) -> object:
    ls = ctx.encrypt_integer(3).limbs
    ls[index] = value
    return ctx.ciphertext(ls)


def test_bad_magic(ctx):
    bad = _tampered(ctx, 0, (0x1234 << 16) | ctx.scheme_tag)
    _raises(Code.HEADER, bad.decrypt)
    _raises(Code.HEADER, lambda: bad + ctx.encrypt_integer(1))


def test_unknown_flags_and_negative_length(ctx):
    _raises(Code.HEADER, _tampered(ctx, 3, ctx.encrypt_integer(1).limbs[3] | 0x80).decrypt)
    _raises(Code.HEADER, _tampered(ctx, 2, -1).decrypt)


def test_used_length_larger_than_value_limbs(ctx):
    _raises(Code.HEADER, _tampered(ctx, 2, ctx.value_limbs + 1).decrypt)


def test_buffer_shorter_than_ct_limbs(ctx):
    short = ctx.ciphertext(ctx.encrypt_integer(3).limbs[: ctx.ct_limbs - 1])
    _raises(Code.BUFFER, short.decrypt)
    _raises(Code.BUFFER, lambda: short * 2)


def test_value_not_below_modulus(built_lib_dir):
    with _dyer(expose_key=True) as ctx:
        n = bridge.dyer_key(ctx).n
        ls = ctx.encrypt_integer(3).limbs
        v = ctx.value_limbs
        ls[4 : 4 + v] = limbs.from_int(n, v)
        ls[2] = v
        _raises(Code.RANGE, ctx.ciphertext(ls).decrypt)
        ls[4 : 4 + v] = limbs.from_int(n - 1, v)  # the largest legal value is accepted
        ctx.ciphertext(ls).decrypt_integer()


def test_foreign_scheme_tag(ctx, built_lib_dir):
    with Context("plain", seed=52) as plain:
        foreign = plain.encrypt_integer(3).limbs
    padded = list(foreign) + [0] * max(0, ctx.ct_limbs - len(foreign))
    _raises(Code.HEADER, ctx.ciphertext(padded).decrypt)
    ls = ctx.encrypt_integer(3).limbs
    ls[0] = (limbs.MAGIC << 16) | ((ctx.scheme_tag + 1) & 0xFFFF)
    _raises(Code.HEADER, ctx.ciphertext(ls).decrypt)


def test_ciphertext_of_another_key(ctx):
    with _dyer(seed=53) as other:
        stranger = ctx.ciphertext(other.encrypt_integer(3).limbs)
    err = _raises(Code.HEADER, stranger.decrypt)
    _raises(Code.HEADER, lambda: stranger + ctx.encrypt_integer(1))
    assert "key" in err.message


def test_mixing_contexts_caught_before_c(ctx):
    with _dyer() as twin:
        before = ctx.stats().additions
        err = _raises(Code.HEADER, lambda: ctx.encrypt_integer(1) + twin.encrypt_integer(1))
        assert err.function == "cipher_add" and "two different contexts" in err.message
        assert ctx.stats().additions == before == twin.stats().additions
        with pytest.raises(TypeError):
            ctx.encrypt_integer(1) + 1  # a plaintext constant must be encrypted at a scale


def test_different_scales_do_not_add(ctx):
    _raises(Code.SCALE, lambda: ctx.encrypt(0.5, 1) + ctx.encrypt(0.5, 2))
    _raises(Code.SCALE, lambda: ctx.encrypt(0.5, 1) - ctx.encrypt(0.5, 1) * ctx.encrypt(1.0, 1))


def test_paillier_ct_times_ct_unsupported(built_lib_dir):
    with Context("paillier", lambda_=512, seed=54) as p:
        a = p.encrypt_integer(2)
        _raises(Code.UNSUPPORTED, lambda: a * a)
        assert (a * 3).decrypt_integer()[0] == 6


def test_unencodable_values(ctx, built_lib_dir):
    _raises(Code.RANGE, ctx.encrypt, math.inf)
    _raises(Code.RANGE, ctx.encrypt, math.nan)
    _raises(Code.PARAM, ctx.encrypt, 1.0, -1)  # scale exponent below 0
    with Context("plain", seed=55) as plain:  # plain holds |m| < 2^capacity exactly, no more
        cap = plain.key_bits("modulus")
        assert plain.encrypt_integer(-(1 << cap) + 1).decrypt_integer()[0] == -(1 << cap) + 1
        _raises(Code.RANGE, plain.encrypt_integer, 1 << cap)
        big = plain.encrypt_integer(1 << (cap - 1))
        _raises(Code.RANGE, lambda: big + big)


def test_dyer_encrypts_an_overflowing_plaintext_and_says_so(ctx):
    # Not an error: the test bed encrypts it and the diagnosis reports the L side of eq. (1).
    assert ctx.encrypt_integer(1 << 100).decrypt_integer()[1] is Verdict.PLAINTEXT_OVERFLOW
    # Past the shadow's 32 V bits even the encryption's m is not kept: no verdict is claimed.
    assert 600 > 32 * ctx.value_limbs
    assert ctx.encrypt_integer(1 << 600).decrypt_integer()[1] is Verdict.UNKNOWN


def test_bad_shadow_length(ctx):
    _raises(Code.HEADER, _tampered(ctx, 4 + ctx.value_limbs, ctx.value_limbs + 1).decrypt)


def test_closed_context(built_lib_dir):
    c = _dyer()
    a = c.encrypt_integer(1)
    c.close()
    _raises(Code.STATE, a.decrypt)


def test_paillier_value_that_is_no_ciphertext(built_lib_dir):
    with Context("paillier", lambda_=512, seed=56, expose_key=True) as p:
        key = bridge.paillier_key(p)
        v = p.value_limbs
        for value in (0, key.p, key.q * 7):  # not units modulo N^2: no encryption gives them
            ls = p.encrypt_integer(1).limbs
            ls[4 : 4 + v] = limbs.from_int(value, v)
            ls[2] = v
            _raises(Code.RANGE, p.ciphertext(ls).decrypt)


def test_exact_encoding_refuses_m_past_both_2_1024_and_the_modulus(built_lib_dir):
    # pow(0.5, 1100) is 0 in double, so these take the exact encoding path; x / 0.5^1100 is
    # x * 2^1100 exactly. cipher.h: CIPHER_E_RANGE once |m| reaches both 2^1024 and the modulus.
    below, above = 2.0**-77, 1.5 * 2.0**-76  # m = 2^1023 and m = 1.5 * 2^1024
    with _dyer(resolution=0.5) as small:  # a modulus of about 512 bits
        assert small.key_bits("modulus") < 1024
        # accepted (|m| < 2^1024); m outgrows the shadow, so no verdict is claimed
        assert small.encrypt(below, 1100).decrypt_integer()[1] is Verdict.UNKNOWN
        err = _raises(Code.RANGE, small.encrypt, above, 1100)
        assert "too large to encode" in err.message
    with Context("paillier", lambda_=1024, resolution=0.5, seed=57) as big:  # modulus N^2: 2048 bits
        n = big.public_export("N")
        m = 3 << 1023
        centred = m % n - (n if m % n > n // 2 else 0)
        assert big.encrypt(above, 1100).decrypt_integer()[0] == centred
