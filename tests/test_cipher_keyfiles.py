"""Key files and public contexts: `encdyn cipher keygen` writes a 0600 secret file and a public
file whose fields, key id and checksum match an independent reading (pyref.keyfile) and the
generator's key; loading checks mode, truncation, checksum and key id with named errors; a
public context refuses decrypt (and Dyer's encrypt) with CIPHER_E_KEY and counts the refusals;
and public-context arithmetic decrypts to what the pure-Python model computes."""

from __future__ import annotations

import os
import stat

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyref import bridge, keyfile

from encdyn.cipher import CipherError, Code, Context
from encdyn.cli import main

KEYGEN = ["cipher", "keygen", "--lambda", "256", "--rho", "1", "--rho-prime", "36", "--seed", "9"]


@pytest.fixture(scope="module")
def dyer_files(tmp_path_factory, built_lib_dir):
    key = tmp_path_factory.mktemp("keys") / "site.key"
    assert main([*KEYGEN, "--scheme", "dyer", "--out", str(key)]) == 0
    return key, key.with_name("site.key.pub")


def test_keygen_files_match_the_generator_and_the_format(dyer_files, capsys):
    key, pub = dyer_files
    assert stat.S_IMODE(key.stat().st_mode) == 0o600
    text, public = key.read_text(), pub.read_text()
    with Context("dyer", lambda_=256, rho=1, rho_prime=36, seed=9, expose_key=True) as twin:
        model = bridge.dyer_key(twin)
        rows = dict(keyfile.fields(text))
        assert [k for k, _ in keyfile.fields(public)] == [
            "encdyn-key",
            "kind",
            *keyfile.PUBLIC_FIELDS,
            "N",
            "key_id",
            "check",
        ]
        assert (int(rows["p"]), int(rows["kappa"]), int(rows["q"])) == (model.p, model.kappa, model.q)
        assert int(rows["N"]) == model.n and rows["limbs"] == str(4 + twin.value_limbs)
        assert rows["key_id"] == keyfile.key_id(text) == keyfile.key_id(public) == twin.key_id
        # the secret part's own check: after the secret values, in secret files only
        assert [k for k, _ in keyfile.fields(text)][-5:] == ["p", "kappa", "q", "secret_id", "check"]
        assert rows["secret_id"] == keyfile.secret_id(text) == twin.secret_id
        assert rows["encdyn-key"] == "2" and "secret_id" not in dict(keyfile.fields(public))
        assert rows["check"] == keyfile.checksum(text)
        assert dict(keyfile.fields(public))["check"] == keyfile.checksum(public)
    # the secret values never reach the output, and info of the public file shows the key id
    out = capsys.readouterr().out
    assert rows["p"] not in out and rows["q"] not in out
    assert main(["cipher", "info", str(pub)]) == 0
    assert rows["key_id"] in capsys.readouterr().out


def test_keygen_never_overwrites(dyer_files, capsys):
    key, pub = dyer_files
    before = key.read_bytes(), pub.read_bytes()
    assert main([*KEYGEN, "--scheme", "dyer", "--out", str(key)]) == 2
    assert "exists" in capsys.readouterr().err
    assert (key.read_bytes(), pub.read_bytes()) == before


def test_round_trips_give_the_same_key(dyer_files):
    key, pub = dyer_files
    with Context.from_key_file(key, want="secret") as holder, Context.from_key_file(pub) as ev:
        assert not holder.is_public and ev.is_public and holder.key_id == ev.key_id
        ct = ev.unpack(holder.pack(holder.encrypt(-1.5), holder.wire_limbs))
        back = holder.unpack(ev.pack(ct * 3, holder.wire_limbs))
        assert back.decrypt() == -4.5


def _swap_lines(text: str, a: str, b: str) -> str:
    lines = text.splitlines(keepends=True)
    i, j = (next(n for n, line in enumerate(lines) if line.startswith(p)) for p in (a, b))
    lines[i], lines[j] = lines[j], lines[i]
    return "".join(lines)


def _load_error(path, **kw) -> CipherError:
    with pytest.raises(CipherError) as exc:
        Context.from_key_file(path, **kw)
    return exc.value


def test_bad_files_get_named_errors(dyer_files, tmp_path):
    key, pub = dyer_files
    text = key.read_text()

    def write(name: str, content: str, mode: int = 0o600):
        path = tmp_path / name
        path.write_text(content)
        os.chmod(path, mode)
        return path

    cases = {
        "wrong_mode": (write("wrong_mode", text, 0o644), "mode 0644"),
        "truncated": (write("truncated", text[: len(text) - 40]), "truncated"),
        "tampered": (write("tampered", text.replace("rho 1\n", "rho 2\n")), "checksum mismatch"),
        # a consistent forgery: a foreign key id with a correct checksum
        "foreign": (write("foreign", keyfile.with_field(text, "key_id", "0" * 32)), "does not match"),
        # a changed p with the checksum recomputed: no longer a key of N
        "forged_p": (write("forged_p", keyfile.with_field(text, "p", "7")), "not a valid dyer key"),
        # secret lines out of order: the message names the field found, never its value
        "reordered": (write("reordered", _swap_lines(text, "p ", "kappa ")), "expected 'p', found 'kappa'"),
    }
    secrets = [v for k, v in keyfile.fields(text) if k in keyfile.SECRET_VALUES["dyer"]]
    for name, (path, words) in cases.items():
        err = _load_error(path)
        assert err.code == Code.KEYFILE, name
        assert str(path) in err.message and words in err.message, (name, err.message)
        assert not any(v[:8] in err.message for v in secrets), name
    assert "public file" in _load_error(key, want="public").message
    assert "secret key file is needed" in _load_error(pub, want="secret").message


def test_public_context_refuses_and_counts(dyer_files, built_lib_dir):
    _, pub = dyer_files
    with Context.from_key_file(pub) as ev, Context("dyer", seed=9, rho_prime=36) as holder:
        ct = ev.unpack(holder.pack(holder.encrypt(0.5), holder.wire_limbs))
        for call, op in (
            (ct.decrypt, "decrypt"),
            (lambda: ev.encrypt(1.0), "encrypt"),
            (lambda: ev.key_text(secret=True), "key_export"),
        ):
            with pytest.raises(CipherError) as exc:
                call()
            assert exc.value.code == Code.KEY and op in exc.value.message
        assert ev.stats().refused == 3 and holder.stats().refused == 0


def test_paillier_public_context_encrypts(tmp_path, built_lib_dir):
    key = tmp_path / "p.key"
    assert (
        main(
            ["cipher", "keygen", "--scheme", "paillier", "--lambda", "512", "--seed", "4", "--out", str(key)]
        )
        == 0
    )
    with Context.from_key_file(key.with_name("p.key.pub")) as ev, Context.from_key_file(key) as holder:
        assert holder.unpack(ev.pack(ev.encrypt(2.25) * -2, 200)).decrypt() == -4.5
        with pytest.raises(CipherError) as exc:
            ev.encrypt(1.0).decrypt()
        assert exc.value.code == Code.KEY and ev.stats().refused == 1


@pytest.fixture(scope="module")
def split_pair(built_lib_dir):
    gen = Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=21, expose_key=True)
    holder = Context.from_key_text(gen.key_text(secret=True), want="secret")
    ev = Context.from_key_text(gen.key_text(), want="public")
    yield bridge.dyer_key(gen), holder, ev
    for c in (gen, holder, ev):
        c.close()


small = st.integers(min_value=-(1 << 12), max_value=1 << 12)


@settings(max_examples=40, deadline=None)
@given(small, small, small)
def test_public_arithmetic_matches_the_model(split_pair, a, b, k):
    model, holder, ev = split_pair
    ca, cb = (ev.unpack(holder.pack(holder.encrypt_integer(v, 1), holder.wire_limbs)) for v in (a, b))
    got = {"add": ca + cb, "mul": ca * cb, "mul_int": ca * k}
    want = {"add": a + b, "mul": a * b, "mul_int": a * k}
    for name, ct in got.items():
        # the evaluator's ciphertext values are the model's operations on the inputs' values
        va, vb = (bridge.decode(c).value for c in (ca, cb))
        expected_value = {"add": model.add(va, vb), "mul": model.mul(va, vb), "mul_int": model.mul_int(va, k)}
        assert bridge.decode(ct).value == expected_value[name]
        assert model.decrypt(bridge.decode(ct).value) == want[name]
        m, _ = holder.unpack(ev.pack(ct, holder.ct_limbs)).decrypt_integer()
        assert m == want[name]


def test_the_secret_id_binds_the_secret_part(dyer_files, tmp_path):
    key, pub = dyer_files
    text = key.read_text()
    with Context("dyer", lambda_=256, rho=1, rho_prime=36, seed=10, expose_key=True) as other:
        kappa = str(other.secret_export("kappa"))  # another 35-bit prime: a valid key of the same N
    forged = tmp_path / "forged.key"
    forged.write_text(keyfile.with_secret(text, "kappa", kappa))
    os.chmod(forged, 0o600)
    with Context.from_key_file(key) as a, Context.from_key_file(forged) as b, \
            Context.from_key_file(pub) as ev:
        assert a.key_id == b.key_id == ev.key_id  # the public parts agree
        assert a.secret_id != b.secret_id and ev.secret_id is None
    # an edited secret id (checksum recomputed) is named; a version 1 file still loads, same key
    edited = tmp_path / "edited.key"
    edited.write_text(keyfile.with_field(text, "secret_id", "0" * 32))
    os.chmod(edited, 0o600)
    assert "secret id 00000000000000000000000000000000 does not match the key's secret part" in \
        _load_error(edited).message
    old = tmp_path / "v1.key"
    old.write_text(keyfile.as_version_1(text))
    os.chmod(old, 0o600)
    with Context.from_key_file(old) as v1, Context.from_key_file(key) as v2:
        assert v1.secret_id == v2.secret_id == keyfile.secret_id(text)
