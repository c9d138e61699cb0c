"""The key-file format of docs/split.md ("Key files") read in Python: fields in order, the key
id (BLAKE2b-128 over the public part), a secret file's secret id (over the key id and the secret
values) and the checksum (BLAKE2b-128 over everything before the check line), so the tests can
check the C writer and reader against an independent reading and build foreign or tampered files
with valid checksums."""

from __future__ import annotations

import hashlib

KEY_ID_LABEL = b"encdyn/cipher/v1/key-id\n"
CHECK_LABEL = b"encdyn/cipher/v1/key-check\n"
SECRET_ID_LABEL = b"encdyn/cipher/v2/secret-id\n"
PUBLIC_VALUES = {"dyer": ["N"], "paillier": ["N"], "plain": []}
SECRET_VALUES = {"dyer": ["p", "kappa", "q"], "paillier": ["p", "q"], "plain": []}
PUBLIC_FIELDS = ["scheme", "lambda", "rho", "rho_prime", "resolution", "limbs"]


def _blake(label: bytes, data: bytes) -> str:
    return hashlib.blake2b(label + data, digest_size=16).hexdigest()


def fields(text: str) -> list[tuple[str, str]]:
    return [tuple(line.split(" ", 1)) for line in text.splitlines()]  # type: ignore[misc]


def public_part(text: str) -> str:
    """The lines the key id hashes: scheme .. the public values."""
    rows = fields(text)
    scheme = dict(rows)["scheme"]
    names = PUBLIC_FIELDS + PUBLIC_VALUES[scheme]
    return "".join(f"{k} {v}\n" for k, v in rows if k in names)


def key_id(text: str) -> str:
    return _blake(KEY_ID_LABEL, public_part(text).encode())


def secret_id(text: str) -> str:
    """BLAKE2b-128 of the key id line and the secret values' lines (format version 2)."""
    rows = fields(text)
    scheme = dict(rows)["scheme"]
    body = f"key_id {dict(rows)['key_id']}\n" + "".join(f"{k} {v}\n" for k, v in rows
                                                       if k in SECRET_VALUES[scheme])
    return _blake(SECRET_ID_LABEL, body.encode())


def checksum(text: str) -> str:
    body = text[: text.index("check ")]
    return _blake(CHECK_LABEL, body.encode())


def with_field(text: str, name: str, value: str) -> str:
    """text with field `name` set to value and the checksum recomputed (a consistent forgery)."""
    rows = [(k, value if k == name else v) for k, v in fields(text) if k != "check"]
    body = "".join(f"{k} {v}\n" for k, v in rows)
    return body + f"check {_blake(CHECK_LABEL, body.encode())}\n"


def with_secret(text: str, name: str, value: str) -> str:
    """A secret file with secret value `name` changed, its secret id and checksum recomputed: a
    consistent file of another secret under the same public part."""
    forged = with_field(text, name, value)
    return with_field(forged, "secret_id", secret_id(forged))


def as_version_1(text: str) -> str:
    """The same key as a version 1 file (no secret id line)."""
    rows = [(k, "1" if k == "encdyn-key" else v) for k, v in fields(text) if k not in ("check", "secret_id")]
    body = "".join(f"{k} {v}\n" for k, v in rows)
    return body + f"check {_blake(CHECK_LABEL, body.encode())}\n"
