"""Python binding of the cipher library (cipher_c/include/cipher.h) through ctypes.

A `Context` owns one library context (keys, noise stream, statistics); `Ciphertext` objects
hold a limb array in the layout of cipher.h and the context they belong to, and support
`+`, `-`, `*`. Every negative return of the library raises `CipherError` with the library's
own message. Key material is reachable only through `Context.secret_export` and
`Context.key_text(secret=True)`, which the library allows only for contexts created with
`expose_key=True` (the key generator and its tests).

Keys as files: `Context.from_key_file` makes a key holder's context from a secret key file and a
public context (add, multiply, multiply by an integer; decrypt refused with CIPHER_E_KEY) from a
public one. `Context.pack` / `unpack` convert to and from the wire form, the Integer array that
carries a ciphertext across an FMU boundary.
"""

from __future__ import annotations

import ctypes
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum, IntFlag
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from encdyn.paths import lib_dir

_I32P = ctypes.POINTER(ctypes.c_int32)
_CTX = ctypes.c_void_p

HEADER_LIMBS = 4
ERROR_BYTES = 256
_DIAGNOSE = 0x01
_EXPOSE_KEY = 0x02
_INSECURE = 0x04
_INT64 = (-(1 << 63), (1 << 63) - 1)


# cipher.h numbers its failures CIPHER_E_* -1, -2, ... in the order of this one table, so each value
# follows from the position rather than being restated (tests/test_cipher_abi.py holds the two
# against each other).
_FAILURES = ("PARAM", "BACKEND", "BUFFER", "HEADER", "RANGE", "SCALE", "UNSUPPORTED", "NOMEM", "RANDOM",
             "STATE", "KEY", "KEYFILE", "DEPTH")


class _CodeNames(IntEnum):
    @property
    def c_name(self) -> str:
        return "CIPHER_OK" if self.value == 0 else f"CIPHER_E_{self.name}"


# Return codes of cipher.h (CIPHER_OK and CIPHER_E_*).
Code = _CodeNames("Code", [("OK", 0), *((name, -i) for i, name in enumerate(_FAILURES, start=1))])


class Verdict(IntEnum):
    """How a decryption relates to the exact plaintext (docs/architecture.md, decision 3); UNKNOWN when the
    plaintext is not known (diagnosis off, no shadow, or a saturated shadow)."""

    EXACT = 0
    PLAINTEXT_OVERFLOW = 1
    NOISE_OVERFLOW = 2
    UNKNOWN = 3


class Capability(IntFlag):
    ENCRYPTED = 0x01
    ADD = 0x02
    SUB = 0x04
    MUL = 0x08
    MUL_INT = 0x10
    DIAGNOSE = 0x20
    PUBLIC_ENCRYPT = 0x40
    APPROXIMATE = 0x80


class CipherError(Exception):
    """A failed library call: `code` (negative CIPHER_E_*), its `code_name`, the library's
    `message` and the C `function` that failed."""

    def __init__(self, code: int, message: str, function: str) -> None:
        self.code = code
        self.code_name = Code(code).c_name if code in Code._value2member_map_ else f"code {code}"
        self.message = message
        self.function = function
        super().__init__(f"{function}: {self.code_name}: {message}")


class _Params(ctypes.Structure):
    _fields_ = (
        ("lambda_", ctypes.c_int),
        ("rho", ctypes.c_int),
        ("rho_prime", ctypes.c_int),
        ("resolution", ctypes.c_double),
        ("has_seed", ctypes.c_int),
        ("seed", ctypes.c_uint64),
        ("flags", ctypes.c_uint),
    )


# name: (restype, argtypes) for every function of cipher.h.
_SIGNATURES: dict[str, tuple[Any, tuple[Any, ...]]] = {
    "cipher_strerror": (ctypes.c_char_p, (ctypes.c_int,)),
    "cipher_header_limbs": (ctypes.c_int, ()),
    "cipher_error_bytes": (ctypes.c_int, ()),
    "cipher_create": (
        ctypes.c_int,
        (ctypes.POINTER(_CTX), ctypes.c_char_p, ctypes.POINTER(_Params), ctypes.c_char_p, ctypes.c_size_t),
    ),
    "cipher_free": (None, (_CTX,)),
    "cipher_restart": (ctypes.c_int, (_CTX, ctypes.c_double)),
    "cipher_noise_stream": (ctypes.c_int, (_CTX, ctypes.c_char_p)),
    "cipher_last_error": (ctypes.c_char_p, (_CTX,)),
    "cipher_scheme_name": (ctypes.c_char_p, (_CTX,)),
    "cipher_scheme_tag": (ctypes.c_int, (_CTX,)),
    "cipher_capabilities": (ctypes.c_uint, (_CTX,)),
    "cipher_key_bits": (ctypes.c_int, (_CTX, ctypes.c_char_p)),
    "cipher_value_limbs": (ctypes.c_int, (_CTX,)),
    "cipher_ct_limbs": (ctypes.c_int, (_CTX,)),
    "cipher_decimal_bytes": (ctypes.c_int, (_CTX,)),
    "cipher_resolution": (ctypes.c_double, (_CTX,)),
    "cipher_encrypt": (ctypes.c_int, (_CTX, ctypes.c_double, ctypes.c_int, _I32P, ctypes.c_int)),
    "cipher_encrypt_integer": (ctypes.c_int, (_CTX, ctypes.c_char_p, ctypes.c_int, _I32P, ctypes.c_int)),
    "cipher_decrypt": (
        ctypes.c_int,
        (_CTX, _I32P, ctypes.c_int, ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)),
    ),
    "cipher_decrypt_integer": (
        ctypes.c_int,
        (
            _CTX,
            _I32P,
            ctypes.c_int,
            ctypes.c_char_p,
            ctypes.c_size_t,
            ctypes.POINTER(ctypes.c_int),
            ctypes.POINTER(ctypes.c_int),
        ),
    ),
    "cipher_add": (ctypes.c_int, (_CTX, _I32P, _I32P, _I32P, ctypes.c_int)),
    "cipher_sub": (ctypes.c_int, (_CTX, _I32P, _I32P, _I32P, ctypes.c_int)),
    "cipher_mul": (ctypes.c_int, (_CTX, _I32P, _I32P, _I32P, ctypes.c_int)),
    "cipher_mul_int": (ctypes.c_int, (_CTX, _I32P, ctypes.c_int64, _I32P, ctypes.c_int)),
    "cipher_stat": (ctypes.c_int64, (_CTX, ctypes.c_int)),
    "cipher_stats_reset": (None, (_CTX,)),
    "cipher_public_export": (ctypes.c_int, (_CTX, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t)),
    "cipher_secret_export": (ctypes.c_int, (_CTX, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t)),
    "cipher_key_export": (ctypes.c_int, (_CTX, ctypes.c_int, ctypes.c_char_p, ctypes.c_size_t)),
    "cipher_key_text_bytes": (ctypes.c_int, (_CTX,)),
    "cipher_key_load": (
        ctypes.c_int,
        (
            ctypes.POINTER(_CTX),
            ctypes.c_char_p,
            ctypes.c_size_t,
            ctypes.c_int,
            ctypes.c_uint,
            ctypes.c_char_p,
            ctypes.c_char_p,
            ctypes.c_size_t,
        ),
    ),
    "cipher_key_load_file": (
        ctypes.c_int,
        (
            ctypes.POINTER(_CTX),
            ctypes.c_char_p,
            ctypes.c_int,
            ctypes.c_uint,
            ctypes.c_char_p,
            ctypes.c_size_t,
        ),
    ),
    "cipher_key_id": (ctypes.c_int, (_CTX, ctypes.c_char_p, ctypes.c_size_t)),
    "cipher_secret_id": (ctypes.c_int, (_CTX, ctypes.c_char_p, ctypes.c_size_t)),
    "cipher_is_public": (ctypes.c_int, (_CTX,)),
    "cipher_wire_limbs": (ctypes.c_int, (_CTX,)),
    "cipher_pack": (ctypes.c_int, (_CTX, _I32P, ctypes.c_int, _I32P, ctypes.c_int)),
    "cipher_unpack": (ctypes.c_int, (_CTX, _I32P, ctypes.c_int, _I32P, ctypes.c_int)),
    "cipher_ct_max_bytes": (ctypes.c_size_t, (_CTX,)),
    "cipher_ct_serialize": (
        ctypes.c_int,
        (_CTX, _I32P, ctypes.c_int, ctypes.c_char_p, ctypes.c_size_t, ctypes.POINTER(ctypes.c_size_t)),
    ),
    "cipher_ct_deserialize": (ctypes.c_int, (_CTX, ctypes.c_char_p, ctypes.c_size_t, _I32P, ctypes.c_int)),
}

KEY_PUBLIC = 1
KEY_SECRET = 2
KEY_ID_CHARS = 32


def library_path() -> Path:
    return lib_dir() / "libcipher.so"


@cache
def _lib() -> ctypes.CDLL:
    path = library_path()
    if not path.exists():
        raise CipherError(
            Code.BACKEND, f"{path} not found: build the cipher library with scripts/build.sh", "load"
        )
    lib = ctypes.CDLL(str(path))
    for name, (restype, argtypes) in _SIGNATURES.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes
    return lib


def strerror(code: int) -> str:
    return (_lib().cipher_strerror(code) or b"").decode()


@dataclass(frozen=True)
class Stats:
    """Per-context statistics, one field per CIPHER_STAT_* in the order of cipher.h."""

    encryptions: int
    decryptions: int
    additions: int
    multiplications: int
    int_multiplications: int
    exact: int
    plaintext_overflows: int
    noise_overflows: int
    max_plaintext_bits: int
    max_noise_bits: int
    unclassified: int
    refused: int  # calls a public context refused with CIPHER_E_KEY
    min_precision_bits: int  # approximate schemes: fewest bits of precision seen (0: none)

    @property
    def overflows(self) -> int:
        return self.plaintext_overflows + self.noise_overflows


_STAT_FIELDS = tuple(Stats.__dataclass_fields__)


def _ptr(a: np.ndarray) -> Any:
    return a.ctypes.data_as(_I32P)


def _flags(diagnose: bool, expose_key: bool, insecure: bool = False) -> int:
    flags = (_DIAGNOSE, diagnose), (_EXPOSE_KEY, expose_key), (_INSECURE, insecure)
    return sum(bit for bit, on in flags if on)


def _want(kind: str | None) -> int:
    return {None: 0, "public": KEY_PUBLIC, "secret": KEY_SECRET}[kind]


class Context:
    """One cipher context: a backend (name or path to a backend library), its keys, its noise
    stream and its statistics. Use as a context manager, or call `close()`.

    `seed` makes keys and noise reproducible (OS entropy when None); `diagnose` turns on the
    test-bed mode in which every decryption is classified; `expose_key` allows
    `secret_export` and is for tests only."""

    def __init__(
        self,
        backend: str | Path,
        *,
        lambda_: int = 256,
        rho: int = 1,
        rho_prime: int = 36,
        resolution: float = 0.005,
        seed: int | None = None,
        diagnose: bool = True,
        expose_key: bool = False,
        insecure: bool = False,
    ) -> None:
        self._lock = threading.Lock()
        self._handle: int | None = None
        if seed is not None and not 0 <= seed < 1 << 64:
            raise CipherError(Code.PARAM, f"seed must be in [0, 2^64), got {seed}", "Context")
        for name, value in (("lambda", lambda_), ("rho", rho), ("rho_prime", rho_prime)):
            if not -(1 << 31) <= value < 1 << 31:
                raise CipherError(Code.PARAM, f"{name} must fit a C int, got {value}", "Context")
        params = _Params(
            lambda_,
            rho,
            rho_prime,
            float(resolution),
            int(seed is not None),
            seed or 0,
            _flags(diagnose, expose_key, insecure),
        )
        handle = _CTX()
        err = ctypes.create_string_buffer(ERROR_BYTES)
        rc = _lib().cipher_create(ctypes.byref(handle), str(backend).encode(), params, err, ERROR_BYTES)
        if rc < 0:
            raise CipherError(rc, err.value.decode() or strerror(rc), "cipher_create")
        self._adopt(handle.value, diagnose)

    def _adopt(self, handle: int, diagnose: bool) -> None:
        self._handle = handle
        self.diagnose = diagnose
        self.value_limbs: int = _lib().cipher_value_limbs(self._handle)
        self.ct_limbs: int = _lib().cipher_ct_limbs(self._handle)
        self.wire_limbs: int = _lib().cipher_wire_limbs(self._handle)
        self.decimal_bytes: int = _lib().cipher_decimal_bytes(self._handle)
        self.scheme: str = _lib().cipher_scheme_name(self._handle).decode()
        self.scheme_tag: int = _lib().cipher_scheme_tag(self._handle)
        self.capabilities = Capability(_lib().cipher_capabilities(self._handle))
        self.is_public: bool = _lib().cipher_is_public(self._handle) == 1
        buf = ctypes.create_string_buffer(KEY_ID_CHARS + 1)
        _lib().cipher_key_id(self._handle, buf, len(buf))
        self.key_id: str = buf.value.decode()
        secret = ctypes.create_string_buffer(KEY_ID_CHARS + 1)
        has_secret = _lib().cipher_secret_id(self._handle, secret, len(secret)) == 0
        # a hash of the secret part, not the secret: key holders of one system compare it
        self.secret_id: str | None = secret.value.decode() if has_secret else None

    @classmethod
    def from_key_file(
        cls,
        path: str | Path,
        *,
        want: str | None = None,
        diagnose: bool = True,
        expose_key: bool = False,
    ) -> Context:
        """A key holder's context from a secret key file, a public context from a public one.
        `want` ("public" or "secret") requires that kind. The library checks the format, the
        checksum, the key id and (secret files) that the mode is 0600 or 0400; CipherError
        (CIPHER_E_KEYFILE) names the file and what is wrong."""
        return cls._loaded(
            "cipher_key_load_file", diagnose, str(path).encode(), _want(want), _flags(diagnose, expose_key)
        )

    @classmethod
    def from_key_text(
        cls, text: str, *, source: str = "key", want: str | None = None, diagnose: bool = True
    ) -> Context:
        """Like from_key_file, for key text held in memory (no mode to check)."""
        data = text.encode()
        flags = _flags(diagnose, False)
        return cls._loaded("cipher_key_load", diagnose, data, len(data), _want(want), flags, source.encode())

    @classmethod
    def _loaded(cls, fn: str, diagnose: bool, *args: Any) -> Context:
        handle = _CTX()
        err = ctypes.create_string_buffer(ERROR_BYTES)
        rc = getattr(_lib(), fn)(ctypes.byref(handle), *args, err, ERROR_BYTES)
        if rc < 0:
            raise CipherError(rc, err.value.decode() or strerror(rc), fn)
        ctx = cls.__new__(cls)
        ctx._lock = threading.Lock()
        ctx._adopt(handle.value, diagnose)
        return ctx

    # ---- lifecycle ----------------------------------------------------------
    def close(self) -> None:
        with self._lock:
            if self._handle is not None:
                _lib().cipher_free(self._handle)
                self._handle = None

    def __enter__(self) -> Context:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        if getattr(self, "_handle", None) is not None:
            self.close()

    def _query(self, name: str, *args: Any) -> Any:
        """Call a library function on this context under its lock (a context must not be used
        by two threads at once) and return what it returns."""
        with self._lock:
            if self._handle is None:
                raise CipherError(Code.STATE, "the context is closed", name)
            return getattr(_lib(), name)(self._handle, *args)

    def _call(self, name: str, *args: Any) -> int:
        """Like _query, for functions returning a code: a negative one raises CipherError with
        the context's message (read under the same lock, so it is this call's message)."""
        with self._lock:
            if self._handle is None:
                raise CipherError(Code.STATE, "the context is closed", name)
            rc = getattr(_lib(), name)(self._handle, *args)
            if rc < 0:
                msg = (_lib().cipher_last_error(self._handle) or b"").decode()
                raise CipherError(rc, msg or strerror(rc), name)
            return rc

    def restart(self, resolution: float) -> None:
        """Same key, fresh noise stream and statistics, new encoder resolution."""
        self._call("cipher_restart", float(resolution))

    def noise_stream(self, stream: str) -> None:
        """Draw the noise from the seed's stream named `stream` (a key holder's instance name),
        so that two contexts of one seed never share a draw (cipher.h)."""
        self._call("cipher_noise_stream", stream.encode())

    # ---- queries ------------------------------------------------------------
    @property
    def resolution(self) -> float:
        return float(self._query("cipher_resolution"))

    def key_bits(self, which: str) -> int:
        """Bits of a key value by name: dyer "p" "kappa" "q" "N"; paillier "N" "N2"; "modulus"."""
        bits = int(self._query("cipher_key_bits", which.encode()))
        if bits < 0:
            raise CipherError(
                bits, f"scheme {self.scheme} has no key value named {which!r}", "cipher_key_bits"
            )
        return bits

    def stats(self) -> Stats:
        return Stats(*(int(self._query("cipher_stat", i)) for i in range(len(_STAT_FIELDS))))

    def reset_stats(self) -> None:
        self._query("cipher_stats_reset")

    def _export(self, fn: str, which: str) -> int:
        buf = ctypes.create_string_buffer(self.decimal_bytes)
        self._call(fn, which.encode(), buf, len(buf))
        return int(buf.value.decode())

    def public_export(self, which: str) -> int:
        """A public value ("N", paillier also "N2")."""
        return self._export("cipher_public_export", which)

    def secret_export(self, which: str) -> int:
        """A secret key value; the library refuses (CIPHER_E_STATE) unless expose_key=True.
        For tests of the key generator only: never log or store the result."""
        return self._export("cipher_secret_export", which)

    def key_text(self, *, secret: bool = False) -> str:
        """The key file text: the public part, or (expose_key contexts only) the secret key.
        Written only by `encdyn cipher keygen`, to a 0600 file; never log it."""
        buf = ctypes.create_string_buffer(int(self._query("cipher_key_text_bytes")))
        self._call("cipher_key_export", KEY_SECRET if secret else KEY_PUBLIC, buf, len(buf))
        return buf.value.decode()

    # ---- the wire form ------------------------------------------------------
    def pack(self, ct: Ciphertext, wire_limbs: int) -> np.ndarray:
        """The wire array of `wire_limbs` Integers that carries ct across an FMU boundary."""
        out = np.zeros(wire_limbs, dtype=np.int32)
        self._call("cipher_pack", _ptr(ct._ct), ct._n(), _ptr(out), out.size)
        return out

    def unpack(self, wire: Sequence[int] | np.ndarray) -> Ciphertext:
        """The ciphertext a wire array carries; CipherError when it is not a well-formed
        ciphertext of this key (header, lengths, nonzero padding, value range)."""
        w = np.array(wire, dtype=np.int32)
        out = self._new()
        self._call("cipher_unpack", _ptr(w), w.size, _ptr(out), out.size)
        return Ciphertext(self, out)

    # ---- bytes (FMI 3.0 Binary) ----------------------------------------------
    @property
    def max_bytes(self) -> int:
        """The most bytes any ciphertext of this key takes (an FMI 3.0 Binary's maxSize)."""
        return int(self._query("cipher_ct_max_bytes"))

    def serialize(self, ct: Ciphertext) -> bytes:
        """The ciphertext's wire form as bytes, as long as it needs."""
        buf = ctypes.create_string_buffer(self.max_bytes)
        used = ctypes.c_size_t(0)
        self._call("cipher_ct_serialize", _ptr(ct._ct), ct._n(), buf, len(buf), ctypes.byref(used))
        return buf.raw[: used.value]

    def deserialize(self, data: bytes) -> Ciphertext:
        """The ciphertext of `data`; CipherError when it is not one of this key."""
        out = self._new()
        self._call("cipher_ct_deserialize", bytes(data), len(data), _ptr(out), out.size)
        return Ciphertext(self, out)

    # ---- encryption ---------------------------------------------------------
    def _new(self) -> np.ndarray:
        return np.zeros(self.ct_limbs, dtype=np.int32)

    def encrypt(self, x: float, scale: int = 1) -> Ciphertext:
        """Encode x as m = round(x / resolution^scale) and encrypt it."""
        out = self._new()
        self._call("cipher_encrypt", float(x), scale, _ptr(out), out.size)
        return Ciphertext(self, out)

    def encrypt_integer(self, m: int, scale: int = 0) -> Ciphertext:
        """Encrypt the exact integer m; the ciphertext then stands for m * resolution^scale."""
        out = self._new()
        self._call("cipher_encrypt_integer", str(int(m)).encode(), scale, _ptr(out), out.size)
        return Ciphertext(self, out)

    def ciphertext(self, limbs: Sequence[int] | np.ndarray) -> Ciphertext:
        """Wrap limbs received from elsewhere (an FMU output, a file). Not checked here: the
        library checks header, length and range on every use."""
        return Ciphertext(self, np.array(limbs, dtype=np.int32))


class Ciphertext:
    """An immutable limb array of one context. Arithmetic returns new ciphertexts."""

    __slots__ = ("_ct", "context")

    def __init__(self, context: Context, limbs: np.ndarray) -> None:
        self.context = context
        self._ct = limbs
        self._ct.setflags(write=False)

    @property
    def limbs(self) -> np.ndarray:
        return self._ct.copy()

    @property
    def scale(self) -> int:
        return int(self._ct[1])

    def _n(self) -> int:
        return int(self._ct.size)

    def _binary(self, fn: str, other: Ciphertext) -> Ciphertext:
        if not isinstance(other, Ciphertext):
            raise TypeError(f"{fn}: expected a Ciphertext, got {type(other).__name__}")
        if other.context is not self.context:
            raise CipherError(Code.HEADER, "the operands are ciphertexts of two different contexts", fn)
        n = min(self._n(), other._n())
        out = np.zeros(max(n, 0), dtype=np.int32)
        self.context._call(fn, _ptr(self._ct), _ptr(other._ct), _ptr(out), n)
        return Ciphertext(self.context, out)

    def __add__(self, other: Ciphertext) -> Ciphertext:
        return self._binary("cipher_add", other)

    def __sub__(self, other: Ciphertext) -> Ciphertext:
        return self._binary("cipher_sub", other)

    def __mul__(self, other: Ciphertext | int) -> Ciphertext:
        if isinstance(other, Ciphertext):
            return self._binary("cipher_mul", other)
        if isinstance(other, (int, np.integer)) and not isinstance(other, bool):
            return self.mul_int(int(other))
        return NotImplemented

    def __rmul__(self, other: int) -> Ciphertext:
        return self.__mul__(other)

    def __neg__(self) -> Ciphertext:
        return self.mul_int(-1)

    def mul_int(self, v: int) -> Ciphertext:
        """Multiply by a plaintext integer (int64); the scale is unchanged."""
        if not _INT64[0] <= v <= _INT64[1]:
            raise CipherError(Code.PARAM, f"integer factor {v} does not fit int64", "cipher_mul_int")
        out = np.zeros(self._n(), dtype=np.int32)
        self.context._call("cipher_mul_int", _ptr(self._ct), v, _ptr(out), out.size)
        return Ciphertext(self.context, out)

    def decrypt_verdict(self) -> tuple[float, Verdict]:
        """m * resolution^scale, and the verdict (UNKNOWN when the true plaintext is not known)."""
        x = ctypes.c_double()
        verdict = ctypes.c_int()
        self.context._call(
            "cipher_decrypt", _ptr(self._ct), self._n(), ctypes.byref(x), ctypes.byref(verdict)
        )
        return x.value, Verdict(verdict.value)

    def decrypt(self) -> float:
        return self.decrypt_verdict()[0]

    def decrypt_integer(self) -> tuple[int, Verdict]:
        """The exact decrypted integer m and the verdict."""
        buf = ctypes.create_string_buffer(self.context.decimal_bytes)
        verdict = ctypes.c_int()
        self.context._call(
            "cipher_decrypt_integer", _ptr(self._ct), self._n(), buf, len(buf), None, ctypes.byref(verdict)
        )
        return int(buf.value.decode()), Verdict(verdict.value)

    def __repr__(self) -> str:
        return f"<Ciphertext {self.context.scheme} scale={self.scale} limbs={self._n()}>"
