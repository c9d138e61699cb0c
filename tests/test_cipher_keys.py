"""Key generation and encryption checked by the pure-Python models: exact key sizes, probable
primes, N = pq, ciphertexts rebuilt from the exposed key and the recovered noise, seeded
reproducibility, and randomised encryption."""

from __future__ import annotations

from math import gcd, lcm

import pytest
from pyref import bridge, dyer
from pyref.numbers import is_probable_prime

from encdyn.cipher import Capability, CipherError, Code, Context

DYER_PARAMS = [(256, 1, 36), (128, 1, 32), (64, 1, 12)]


def _dyer(lam: int, rho: int, rho_prime: int, seed: int | None, **kw: object) -> Context:
    return Context("dyer", lambda_=lam, rho=rho, rho_prime=rho_prime, seed=seed, **kw)


@pytest.mark.parametrize(("lam", "rho", "rho_prime"), DYER_PARAMS)
def test_dyer_key_sizes_primes_and_modulus(built_lib_dir, lam, rho, rho_prime):
    nu, eta = dyer.nu_eta(lam, rho, rho_prime)
    with _dyer(lam, rho, rho_prime, seed=31, expose_key=True) as ctx:
        key = bridge.dyer_key(ctx)
        assert (key.p.bit_length(), key.kappa.bit_length(), key.q.bit_length()) == (lam, nu, eta)
        assert all(is_probable_prime(x) for x in (key.p, key.kappa, key.q))
        assert key.p != key.q
        assert ctx.public_export("N") == key.n
        bits = {w: ctx.key_bits(w) for w in ("p", "kappa", "q", "N", "modulus")}
        assert bits == {
            "p": lam,
            "kappa": nu,
            "q": eta,
            "N": key.n.bit_length(),
            "modulus": key.n.bit_length(),
        }
        v = ctx.value_limbs
        assert 32 * (v - 1) < key.n.bit_length() <= 32 * v
        assert ctx.ct_limbs == 4 + 1 + 2 * v


def test_dyer_encryptions_rebuilt_by_model(built_lib_dir):
    with _dyer(128, 1, 32, seed=32, expose_key=True) as ctx:
        key = bridge.dyer_key(ctx)
        noises = set()
        for m in (0, 1, -1, 12345, -(key.kappa // 2), key.kappa // 2):
            ct = ctx.encrypt_integer(m)
            c = bridge.decode(ct).value
            assert c < key.n
            s, r = key.noise_of(c, m)
            assert 0 <= s < key.kappa and 0 <= r < key.q
            assert key.encrypt(m, s, r) == c
            assert key.decrypt(c) == m == ct.decrypt_integer()[0]
            noises.add((s, r))
        assert len(noises) == 6  # fresh noise every time


def test_paillier_key_and_encryptions_rebuilt_by_model(built_lib_dir):
    with Context("paillier", lambda_=512, seed=33, expose_key=True) as ctx:
        key = bridge.paillier_key(ctx)
        assert is_probable_prime(key.p) and is_probable_prime(key.q) and key.p != key.q
        assert key.n.bit_length() == 512 == ctx.key_bits("N")
        assert ctx.public_export("N") == key.n and ctx.public_export("N2") == key.n2
        assert ctx.key_bits("N2") == key.n2.bit_length() == ctx.key_bits("modulus")
        assert ctx.secret_export("lambda") in (key.lam, (key.p - 1) * (key.q - 1))
        for m in (0, 7, -7, key.n // 2):
            c = bridge.decode(ctx.encrypt_integer(m)).value
            r = key.noise_of(c, m)
            assert gcd(r, key.n) == 1 and key.encrypt(m, r) == c
            assert key.decrypt(c) == m
        assert lcm(key.p - 1, key.q - 1) == key.lam


def _transcript(ctx: Context) -> list[bytes]:
    a, b = ctx.encrypt(1.25), ctx.encrypt_integer(-77, 1)
    return [x.limbs.tobytes() for x in (a, b, a * b, a - b * 5)]


@pytest.mark.parametrize("backend", ["dyer", "paillier"])
def test_seed_reproduces_keys_and_ciphertexts(built_lib_dir, backend):
    lam = 128 if backend == "dyer" else 512
    kw = {"lambda_": lam, "rho": 1, "rho_prime": 32, "expose_key": True}
    with Context(backend, seed=34, **kw) as a, Context(backend, seed=34, **kw) as b:
        with Context(backend, seed=35, **kw) as other:
            assert a.secret_export("p") == b.secret_export("p") != other.secret_export("p")
            assert a.public_export("N") == b.public_export("N") != other.public_export("N")
            if backend == "dyer":
                assert _transcript(a) == _transcript(b) != _transcript(other)
            else:  # no ct x ct: a linear transcript
                ta = [a.encrypt_integer(m).limbs.tobytes() for m in (3, -3)]
                assert ta == [b.encrypt_integer(m).limbs.tobytes() for m in (3, -3)]


def test_no_seed_draws_fresh_keys(built_lib_dir):
    with _dyer(128, 1, 32, None, expose_key=True) as a, _dyer(128, 1, 32, None, expose_key=True) as b:
        assert a.secret_export("p") != b.secret_export("p")


@pytest.mark.parametrize(("backend", "lam"), [("dyer", 128), ("paillier", 512)])
def test_two_encryptions_of_one_value_differ(built_lib_dir, backend, lam):
    with Context(backend, lambda_=lam, rho=1, rho_prime=32, seed=36) as ctx:
        a, b = ctx.encrypt(0.75), ctx.encrypt(0.75)
        assert a.limbs.tobytes() != b.limbs.tobytes()
        assert a.decrypt_integer() == b.decrypt_integer()


def test_plain_is_deterministic_and_not_encrypted(built_lib_dir):
    with Context("plain", seed=37) as ctx:
        assert Capability.ENCRYPTED not in ctx.capabilities
        assert ctx.encrypt(0.75).limbs.tobytes() == ctx.encrypt(0.75).limbs.tobytes()


def test_capabilities(built_lib_dir):
    arith = Capability.ADD | Capability.SUB | Capability.MUL_INT
    with _dyer(128, 1, 32, 38) as d, Context("paillier", lambda_=512, seed=38) as p:
        assert d.capabilities & (arith | Capability.MUL | Capability.ENCRYPTED | Capability.DIAGNOSE) == (
            arith | Capability.MUL | Capability.ENCRYPTED | Capability.DIAGNOSE
        )
        assert Capability.ENCRYPTED in p.capabilities and arith in p.capabilities
        assert Capability.MUL not in p.capabilities
        assert (d.scheme, p.scheme) == ("dyer", "paillier") and d.scheme_tag != p.scheme_tag


def test_restart_behaves_like_a_fresh_context(built_lib_dir):
    with _dyer(128, 1, 32, 39) as used, _dyer(128, 1, 32, 39, resolution=0.01) as fresh:
        _transcript(used)
        used.restart(0.01)
        assert used.resolution == 0.01 and used.stats().encryptions == 0
        assert _transcript(used) == _transcript(fresh)


def test_secret_export_refused_without_expose_key(built_lib_dir):
    with _dyer(128, 1, 32, 40) as ctx:
        for which in ("p", "kappa", "q"):
            with pytest.raises(CipherError) as info:
                ctx.secret_export(which)
            assert info.value.code == Code.STATE and info.value.message


def test_backend_by_path_and_on_search_path(built_lib_dir, tmp_path, monkeypatch):
    kw = {"lambda_": 128, "rho": 1, "rho_prime": 32, "seed": 41, "expose_key": True}
    with Context("dyer", **kw) as by_name, Context(built_lib_dir / "libcipher_dyer.so", **kw) as by_path:
        assert by_path.scheme == "dyer"
        assert by_path.secret_export("p") == by_name.secret_export("p")
        assert _transcript(by_path) == _transcript(by_name)
    (tmp_path / "libcipher_mydyer.so").symlink_to(built_lib_dir / "libcipher_dyer.so")
    monkeypatch.setenv("ENCDYN_CIPHER_PATH", f"/nonexistent:{tmp_path}")
    with Context("mydyer", **kw) as found:
        assert found.scheme == "dyer" and found.ct_limbs == by_name.ct_limbs


def test_dyer_noise_ranges_are_exactly_those_of_eq_14(built_lib_dir):
    # lambda=16, rho=9, rho'=13: kappa is a 4-bit prime and q a 3-bit prime, so a few hundred
    # encryptions show every s in [0, kappa) and every r in [0, q), and nothing outside.
    with _dyer(16, 9, 13, seed=42, expose_key=True) as ctx:
        key = bridge.dyer_key(ctx)
        assert (key.kappa.bit_length(), key.q.bit_length()) == dyer.nu_eta(16, 9, 13)
        seen_s: dict[int, int] = {}
        seen_r: dict[int, int] = {}
        draws = 600
        for i in range(draws):
            m = i % 3 - 1
            s, r = key.noise_of(bridge.decode(ctx.encrypt_integer(m)).value, m)
            seen_s[s] = seen_s.get(s, 0) + 1
            seen_r[r] = seen_r.get(r, 0) + 1
        assert sorted(seen_s) == list(range(key.kappa)) and sorted(seen_r) == list(range(key.q))
        # roughly uniform: every value within a factor 2 of its expected count
        for seen, size in ((seen_s, key.kappa), (seen_r, key.q)):
            assert all(draws / size / 2 < n < 2 * draws / size for n in seen.values())
