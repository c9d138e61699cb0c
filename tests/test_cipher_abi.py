"""The binding covers cipher.h exactly: every exported function has a ctypes signature, and the
codes, verdicts, capabilities, statistics and parameter struct match the header's definitions,
so a change to the header that the binding misses fails here."""

from __future__ import annotations

import ctypes
import re
from dataclasses import fields

import pytest

from encdyn import cipher


@pytest.fixture(scope="module")
def header(repo_root) -> str:
    return (repo_root / "cipher_c" / "include" / "cipher.h").read_text()


def _defines(text: str, prefix: str) -> dict[str, int]:
    found = re.findall(rf"#define {prefix}(\w+)\s+\(?(-?(?:0x)?[0-9a-fA-F]+)\)?", text)
    return {name: int(value, 0) for name, value in found}


def test_every_function_has_a_signature(header):
    declared = set(re.findall(r"CIPHER_API[^;(]*?\b(cipher_\w+)\s*\(", header))
    assert declared == set(cipher._SIGNATURES)


def test_codes_verdicts_capabilities(header):
    assert {f"E_{c.name}": c.value for c in cipher.Code if c is not cipher.Code.OK} == _defines(
        header, "CIPHER_(?=E_)"
    )
    assert {c.name: c.value for c in cipher.Verdict} == _defines(header, "CIPHER_VERDICT_")
    assert {c.name: c.value for c in cipher.Capability} == _defines(header, "CIPHER_CAP_")


def test_statistics_order(header):
    stats = _defines(header, "CIPHER_STAT_")
    count = stats.pop("COUNT")
    assert [name.lower() for name, _ in sorted(stats.items(), key=lambda kv: kv[1])] == [
        f.name for f in fields(cipher.Stats)
    ]
    assert count == len(fields(cipher.Stats))


def test_sizes_and_flags(header, built_lib_dir):
    consts = _defines(header, "CIPHER_")
    assert consts["HEADER_LIMBS"] == cipher.HEADER_LIMBS == cipher._lib().cipher_header_limbs()
    assert consts["ERROR_BYTES"] == cipher.ERROR_BYTES == cipher._lib().cipher_error_bytes()
    assert (consts["DIAGNOSE"], consts["EXPOSE_KEY"], consts["INSECURE"]) == (
        cipher._DIAGNOSE,
        cipher._EXPOSE_KEY,
        cipher._INSECURE,
    )


def test_params_struct(header):
    body = re.search(r"typedef struct cipher_params \{(.*?)\} cipher_params;", header, re.S).group(1)
    declared = re.findall(r"^\s*(\w+(?: \w+)?)\s+(\w+);", body, re.M)
    c_types = {
        "int": ctypes.c_int,
        "double": ctypes.c_double,
        "uint64_t": ctypes.c_uint64,
        "unsigned": ctypes.c_uint,
    }
    ours = [(name.rstrip("_"), t) for name, t in cipher._Params._fields_]
    assert ours == [(name, c_types[t]) for t, name in declared]


def test_strerror_names_every_code(built_lib_dir):
    texts = {cipher.strerror(c) for c in cipher.Code}
    assert len(texts) == len(cipher.Code) and all(texts)
