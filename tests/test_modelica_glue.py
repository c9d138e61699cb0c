"""EncDyn.Cipher's external C interface, checked without OpenModelica.

1. Each external declaration matches its glue wrapper in Resources/Include/encdyn_modelica.h by the
   Modelica specification's type mapping (section 12.9), argument by argument.
2. Each wrapper calls the cipher.h function of the same role with the arguments in cipher.h's order,
   and checks its return code.
3. The glue header compiles with -Wall -Wextra -Werror against a minimal ModelicaUtilities.h (with
   the printf format checking that OpenModelica's declares) and,
   linked with the built libcipher, encrypts, computes and decrypts to the fixed-point reference,
   and reports every failure through ModelicaFormatError naming the parameter.
"""

from __future__ import annotations

import ctypes
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

from encdyn.paths import REPO_ROOT

LIB = REPO_ROOT / "modelica" / "EncDyn"
GLUE = LIB / "Resources" / "Include" / "encdyn_modelica.h"
CIPHER_H = REPO_ROOT / "cipher_c" / "include" / "cipher.h"

# The cipher.h function each glue wrapper stands for.
ROLE = {
    "encdyn_mo_create": "cipher_create",
    "encdyn_mo_free": "cipher_free",
    "encdyn_mo_encrypt": "cipher_encrypt",
    "encdyn_mo_decrypt": "cipher_decrypt",
    "encdyn_mo_add": "cipher_add",
    "encdyn_mo_sub": "cipher_sub",
    "encdyn_mo_mul": "cipher_mul",
    "encdyn_mo_mul_int": "cipher_mul_int",
    "encdyn_mo_stat": "cipher_stat",
    "encdyn_mo_pack": "cipher_pack",
    "encdyn_mo_unpack": "cipher_unpack",
    "encdyn_mo_public": "cipher_key_load_file",
    "encdyn_mo_key_id": "cipher_key_id",
    "encdyn_mo_secret_id": "cipher_secret_id",
    "encdyn_mo_refused": "cipher_stat",
}
# Wrappers of functions without a return code (cipher_free, cipher_stat).
NO_RETURN_CODE = {"encdyn_mo_free", "encdyn_mo_stat", "encdyn_mo_refused"}
# Wrappers that call their cipher.h function through a glue helper shared with another wrapper
# (encdyn_mo_create loads a secret key file through it).
VIA = {"encdyn_mo_public": "encdyn_mo_load"}

# Modelica specification 12.9.1: scalar types, and arrays passed as pointers.
SCALAR_C = {
    "Integer": "int", "Real": "double", "Boolean": "int", "String": "const char *", "Context": "void *",
    "PublicContext": "void *",
}
ARRAY_C = {("input", "Integer"): "const int *", ("output", "Integer"): "int *"}


@dataclass(frozen=True)
class Formal:
    direction: str  # input or output
    type: str
    array: bool


@dataclass(frozen=True)
class ExternalDecl:
    where: str
    formals: dict[str, Formal]
    result: str | None
    function: str
    args: list[str]


def split_args(text: str) -> list[str]:
    """Top-level comma-separated arguments of a call."""
    args, depth, cur = [], 0, ""
    for ch in text:
        if ch == "," and depth == 0:
            args.append(cur.strip())
            cur = ""
            continue
        depth += ch in "([{"
        depth -= ch in ")]}"
        cur += ch
    return [*args, cur.strip()] if cur.strip() else args


FORMAL = r"^\s*(input|output)\s+([\w.]+)(\([^)]*\))?\s+(\w+)(\[[^]]*\])?"


def modelica_externals() -> list[ExternalDecl]:
    decls = []
    for path in sorted(LIB.rglob("*.mo")):
        text = path.read_text(encoding="utf-8")
        for m in re.finditer(r"function\s+(\w+)(.*?)\bend\s+\1\s*;", text, re.S):
            body = m.group(2)
            ext = re.search(r'external\s+"C"\s+(?:(\w+)\s*=\s*)?(\w+)\s*\((.*?)\)\s*annotation', body, re.S)
            if not ext:
                continue
            formals = {
                f.group(4): Formal(f.group(1), f.group(2).split(".")[-1], f.group(5) is not None)
                for f in re.finditer(FORMAL, body, re.M)
            }
            decls.append(ExternalDecl(f"{path.relative_to(LIB)}:{m.group(1)}", formals, ext.group(1),
                                      ext.group(2), split_args(ext.group(3))))
    return decls


def c_functions(text: str, prefix: str) -> dict[str, tuple[str, list[tuple[str, str]], str]]:
    """name -> (return type, [(param type, param name)], body) of the C functions named prefix*."""
    out = {}
    pattern = rf"^(?:static inline|CIPHER_API)\s+([\w\s*]+?)\s*\b({prefix}\w*)\s*\(([^)]*)\)\s*(;|\{{)"
    for m in re.finditer(pattern, text, re.M):
        params = []
        for p in split_args(m.group(3)):
            if p == "void":
                continue
            pm = re.fullmatch(r"(.*?)(\w+)", p.strip())
            assert pm, f"{m.group(2)}: cannot read parameter '{p}'"
            params.append((norm(pm.group(1)), pm.group(2)))
        body = ""
        if m.group(4) == "{":
            depth, i = 1, m.end()
            while depth:
                depth += {"{": 1, "}": -1}.get(text[i], 0)
                i += 1
            body = text[m.end():i - 1]
        out[m.group(2)] = (norm(m.group(1)), params, body)
    return out


def norm(ctype: str) -> str:
    return re.sub(r"\s+", " ", ctype.replace("*", " * ")).strip().replace("* *", "**")


def expected_c_type(decl: ExternalDecl, arg: str) -> str:
    if re.fullmatch(r"size\(\s*\w+\s*,\s*\d+\s*\)", arg):
        return "int"
    formal = decl.formals.get(arg)
    assert formal is not None, f"{decl.where}: external argument '{arg}' is not a formal parameter"
    if formal.array:
        return norm(ARRAY_C[formal.direction, formal.type])
    c = norm(SCALAR_C[formal.type])
    # An output scalar in the argument list is passed by address.
    return norm(c + " *") if formal.direction == "output" else c


GLUE_FUNCTIONS = c_functions(GLUE.read_text(encoding="utf-8"), "encdyn_mo_")
CIPHER_FUNCTIONS = c_functions(CIPHER_H.read_text(encoding="utf-8"), "cipher_")
EXTERNALS = modelica_externals()


def test_every_glue_wrapper_is_used_and_every_external_has_a_wrapper() -> None:
    used = {d.function for d in EXTERNALS}
    assert used == set(ROLE), f"external functions {sorted(used)} vs glue wrappers {sorted(ROLE)}"
    assert used <= set(GLUE_FUNCTIONS)


@pytest.mark.parametrize("decl", EXTERNALS, ids=lambda d: d.where)
def test_external_declaration_matches_glue_prototype(decl: ExternalDecl) -> None:
    ret, params, _ = GLUE_FUNCTIONS[decl.function]
    assert [expected_c_type(decl, a) for a in decl.args] == [t for t, _ in params], (
        f"{decl.where}: argument types of {decl.function}")
    expected_ret = "void" if decl.result is None else norm(SCALAR_C[decl.formals[decl.result].type])
    assert ret == expected_ret, f"{decl.where}: return type of {decl.function}"


@pytest.mark.parametrize("wrapper", sorted(ROLE))
def test_glue_wrapper_calls_cipher_h_in_order_and_checks_it(wrapper: str) -> None:
    body = GLUE_FUNCTIONS[wrapper][2]
    target = ROLE[wrapper]
    if wrapper in VIA:
        assert re.search(rf"\breturn {VIA[wrapper]}\(", body), f"{wrapper} must call {VIA[wrapper]}"
        body = GLUE_FUNCTIONS[VIA[wrapper]][2]
    call = re.search(rf"\b{target}\s*\((.*?)\)\s*;", body, re.S)
    assert call, f"{wrapper} does not call {target}"
    # Strip casts and address-of: what remains names the variable passed.
    passed = [re.sub(r"^\([^)]*\)\s*|^&", "", a).strip() for a in split_args(call.group(1))]
    assert passed == [name for _, name in CIPHER_FUNCTIONS[target][1]], f"{wrapper}: arguments of {target}"
    if wrapper not in NO_RETURN_CODE:
        assert re.search(rf"int rc = {target}\(", body) and "rc != CIPHER_OK" in body, (
            f"{wrapper} must check the return code of {target}")
        assert "ModelicaFormatError" in body or "encdyn_mo_fail(" in body


ANNOTATION = ('annotation (Include="#include \\"encdyn_modelica.h\\"", Library={"cipher"},\n'
              '      IncludeDirectory="modelica://EncDyn/Resources/Include",\n'
              '      LibraryDirectory="modelica://EncDyn/Resources/Library");')


def test_every_external_function_has_the_include_and_library_annotation() -> None:
    # With an Include annotation OpenModelica emits no prototype of its own for the external
    # function, which is what lets the glue define its wrappers static inline.
    for path in sorted(LIB.rglob("*.mo")):
        text = path.read_text(encoding="utf-8")
        externals = len(re.findall(r'\bexternal\s+"C"', text))
        assert text.count(ANNOTATION) == externals, path


def test_glue_cipher_h_functions_exist() -> None:
    assert set(ROLE.values()) <= set(CIPHER_FUNCTIONS)


# ---- the glue compiled and run against the built library -------------------------------------

STUB_HEADER = """
#ifndef MODELICA_UTILITIES_H
#define MODELICA_UTILITIES_H
void ModelicaFormatError(const char *string, ...) __attribute__((noreturn, format(printf, 1, 2)));
#endif
"""

HARNESS = r"""
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include "encdyn_modelica.h"

static jmp_buf jump;
static char message[1024];

void ModelicaFormatError(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    longjmp(jump, 1);
}

const char *h_message(void) { return message; }
#define TRY(stmt) do { message[0] = '\0'; if (setjmp(jump)) return -1; stmt; return 0; } while (0)

int h_create(const char *name, int lambda, int rho, int rhoPrime, double res, int seed, int diag,
             const char *keyFile, int cap, void **out) {
    TRY(*out = encdyn_mo_create(name, lambda, rho, rhoPrime, res, seed, diag, keyFile, cap));
}
int h_public(const char *publicFile, int cap, void **out) { TRY(*out = encdyn_mo_public(publicFile, cap)); }
int h_pack(void *ctx, const int *ct, int n, int *wire, int wn) { TRY(encdyn_mo_pack(ctx, ct, n, wire, wn)); }
int h_unpack(void *ctx, const int *wire, int wn, int *ct, int n) {
    TRY(encdyn_mo_unpack(ctx, wire, wn, ct, n));
}
int h_key_id(void *ctx, int *id) { TRY(*id = encdyn_mo_key_id(ctx)); }
int h_refused(void *ctx) { return encdyn_mo_refused(ctx); }
void h_free(void *ctx) { encdyn_mo_free(ctx); }
int h_encrypt(void *ctx, double x, int scale, int *ct, int n) {
    TRY(encdyn_mo_encrypt(ctx, x, scale, ct, n));
}
int h_decrypt(void *ctx, const int *ct, int n, double *x, int *verdict) {
    TRY(*x = encdyn_mo_decrypt(ctx, ct, n, verdict));
}
int h_add(void *ctx, const int *a, const int *b, int *out, int n) { TRY(encdyn_mo_add(ctx, a, b, out, n)); }
int h_sub(void *ctx, const int *a, const int *b, int *out, int n) { TRY(encdyn_mo_sub(ctx, a, b, out, n)); }
int h_mul(void *ctx, const int *a, const int *b, int *out, int n) { TRY(encdyn_mo_mul(ctx, a, b, out, n)); }
int h_mul_int(void *ctx, const int *a, int v, int *out, int n) { TRY(encdyn_mo_mul_int(ctx, a, v, out, n)); }
int h_stat(void *ctx, int which, int *value) { TRY(*value = encdyn_mo_stat(ctx, which)); }
const char *h_backend(const char *name, char *buf, int len) {
    return encdyn_mo_backend(name, buf, (size_t)len);
}
"""

N_LIMBS = 517  # EncDyn.Cipher.nLimbs (test_modelica_library checks the constant)
DELTA = 0.005
Ct = ctypes.c_int * N_LIMBS


class Glue:
    """The compiled harness: each call raises GlueError with the ModelicaFormatError text."""

    def __init__(self, path: Path) -> None:
        self.dll = ctypes.CDLL(str(path))
        self.dll.h_message.restype = ctypes.c_char_p
        self.dll.h_create.argtypes = [ctypes.c_char_p, *[ctypes.c_int] * 3, ctypes.c_double,
                                      *[ctypes.c_int] * 2, ctypes.c_char_p, ctypes.c_int,
                                      ctypes.POINTER(ctypes.c_void_p)]
        self.dll.h_public.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p)]
        self.dll.h_key_id.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_int)]
        self.dll.h_refused.argtypes = [ctypes.c_void_p]
        for op in ("h_pack", "h_unpack"):
            getattr(self.dll, op).argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p,
                                              ctypes.c_int]
        self.dll.h_free.argtypes = [ctypes.c_void_p]
        self.dll.h_encrypt.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_int, Ct, ctypes.c_int]
        self.dll.h_decrypt.argtypes = [ctypes.c_void_p, Ct, ctypes.c_int, ctypes.POINTER(ctypes.c_double),
                                       ctypes.POINTER(ctypes.c_int)]
        for op in ("h_add", "h_sub", "h_mul"):
            getattr(self.dll, op).argtypes = [ctypes.c_void_p, Ct, Ct, Ct, ctypes.c_int]
        self.dll.h_mul_int.argtypes = [ctypes.c_void_p, Ct, ctypes.c_int, Ct, ctypes.c_int]
        self.dll.h_stat.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_int)]
        self.dll.h_backend.restype = ctypes.c_char_p
        self.dll.h_backend.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_int]

    def check(self, rc: int) -> None:
        if rc != 0:
            raise GlueError(self.dll.h_message().decode())

    def create(self, name: str, lambda_: int = 128, rho: int = 1, rho_prime: int = 32, seed: int = 7,
               capacity: int = N_LIMBS, key_file: str = "", diagnose: bool = True,
               resolution: float = DELTA) -> int:
        ctx = ctypes.c_void_p()
        self.check(self.dll.h_create(name.encode(), lambda_, rho, rho_prime, resolution, seed, diagnose,
                                     key_file.encode(), capacity, ctypes.byref(ctx)))
        return ctx.value

    def public(self, path: str, capacity: int = N_LIMBS) -> int:
        ctx = ctypes.c_void_p()
        self.check(self.dll.h_public(path.encode(), capacity, ctypes.byref(ctx)))
        return ctx.value

    def key_id(self, ctx: int) -> int:
        value = ctypes.c_int()
        self.check(self.dll.h_key_id(ctx, ctypes.byref(value)))
        return value.value

    def pack(self, ctx: int, ct: ctypes.Array, wire_limbs: int) -> ctypes.Array:
        wire = (ctypes.c_int * wire_limbs)()
        self.check(self.dll.h_pack(ctx, ct, N_LIMBS, wire, wire_limbs))
        return wire

    def unpack(self, ctx: int, wire: ctypes.Array) -> ctypes.Array:
        ct = Ct()
        self.check(self.dll.h_unpack(ctx, wire, len(wire), ct, N_LIMBS))
        return ct

    def encrypt(self, ctx: int, x: float, scale: int) -> ctypes.Array:
        ct = Ct()
        self.check(self.dll.h_encrypt(ctx, x, scale, ct, N_LIMBS))
        return ct

    def decrypt(self, ctx: int, ct: ctypes.Array) -> tuple[float, int]:
        x, verdict = ctypes.c_double(), ctypes.c_int()
        self.check(self.dll.h_decrypt(ctx, ct, N_LIMBS, ctypes.byref(x), ctypes.byref(verdict)))
        return x.value, verdict.value

    def binop(self, op: str, ctx: int, a: ctypes.Array, b: ctypes.Array) -> ctypes.Array:
        out = Ct()
        self.check(getattr(self.dll, f"h_{op}")(ctx, a, b, out, N_LIMBS))
        return out

    def mul_int(self, ctx: int, a: ctypes.Array, v: int) -> ctypes.Array:
        out = Ct()
        self.check(self.dll.h_mul_int(ctx, a, v, out, N_LIMBS))
        return out

    def stat(self, ctx: int, which: int) -> int:
        value = ctypes.c_int()
        self.check(self.dll.h_stat(ctx, which, ctypes.byref(value)))
        return value.value


class GlueError(Exception):
    pass


@pytest.fixture(scope="module")
def glue(built_lib_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Glue:
    d = tmp_path_factory.mktemp("glue")
    (d / "ModelicaUtilities.h").write_text(STUB_HEADER)
    (d / "harness.c").write_text(HARNESS)
    # The glue copied away from Resources/Include, which may hold an older cipher.h that its
    # #include "cipher.h" would find first (the including file's directory comes before -I).
    shutil.copy(GLUE, d / GLUE.name)
    so = d / "harness.so"
    cmd = ["gcc", "-std=c11", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC", "-o", str(so),
           str(d / "harness.c"), f"-I{d}", f"-I{CIPHER_H.parent}",
           f"-L{built_lib_dir}", "-lcipher", f"-Wl,-rpath,{built_lib_dir}"]
    result = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert result.returncode == 0, f"the glue header does not compile cleanly:\n{result.stderr}"
    return Glue(so)


def m_of(x: float) -> int:
    """cipher.h's encoding at scale 1: round(x / Delta), ties away from zero."""
    q = abs(x) / DELTA
    return int(q + 0.5) * (1 if x >= 0 else -1)


@pytest.mark.parametrize("backend", ["plain", "dyer"])
def test_glue_computes_the_fixed_point_reference(glue: Glue, backend: str) -> None:
    ctx = glue.create(backend)
    try:
        a, b = 1.234, -0.5678
        ca, cb = glue.encrypt(ctx, a, 1), glue.encrypt(ctx, b, 1)
        assert glue.decrypt(ctx, glue.binop("mul", ctx, ca, cb)) == pytest.approx(
            (m_of(a) * m_of(b) * DELTA**2, 0), rel=1e-12)
        assert glue.decrypt(ctx, glue.binop("add", ctx, ca, cb))[0] == pytest.approx(
            (m_of(a) + m_of(b)) * DELTA, rel=1e-12)
        assert glue.decrypt(ctx, glue.binop("sub", ctx, ca, cb))[0] == pytest.approx(
            (m_of(a) - m_of(b)) * DELTA, rel=1e-12)
        assert glue.decrypt(ctx, glue.mul_int(ctx, ca, -7))[0] == pytest.approx(
            -7 * m_of(a) * DELTA, rel=1e-12)
        assert glue.stat(ctx, 0) == 2  # CIPHER_STAT_ENCRYPTIONS
        assert glue.stat(ctx, 1) == 4  # CIPHER_STAT_DECRYPTIONS
        assert glue.stat(ctx, 5) == 4  # CIPHER_STAT_EXACT
        assert glue.stat(ctx, 8) == abs(m_of(a) * m_of(b)).bit_length()  # CIPHER_STAT_MAX_PLAINTEXT_BITS
    finally:
        glue.dll.h_free(ctx)


def test_seeded_context_is_the_same_each_time_it_is_constructed(glue: Glue) -> None:
    # OpenModelica may run an ExternalObject constructor more than once.
    first, second = glue.create("dyer", seed=11), glue.create("dyer", seed=11)
    try:
        assert list(glue.encrypt(first, 0.75, 1)) == list(glue.encrypt(second, 0.75, 1))
    finally:
        glue.dll.h_free(first)
        glue.dll.h_free(second)


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({"lambda_": -5}, "lambda"),
    ({"seed": -2}, "parameter seed = -2"),
    ({"capacity": 10}, "EncDyn.Cipher.nLimbs is 10"),
])
def test_constructor_failures_name_the_parameter(glue: Glue, kwargs: dict, expected: str) -> None:
    with pytest.raises(GlueError, match=re.escape(expected)) as info:
        glue.create("dyer", **kwargs)
    assert str(info.value).startswith("EncDyn.Cipher.Context: ")


def test_unknown_backend_is_named(glue: Glue) -> None:
    with pytest.raises(GlueError, match="nosuchcipher"):
        glue.create("nosuchcipher")


def test_operation_failures_report_the_library_message(glue: Glue) -> None:
    ctx = glue.create("dyer")
    try:
        with pytest.raises(GlueError, match=r"^EncDyn\.Cipher\.add: .*scale"):
            glue.binop("add", ctx, glue.encrypt(ctx, 1.0, 1), glue.encrypt(ctx, 1.0, 2))
        with pytest.raises(GlueError, match=r"^EncDyn\.Cipher\.stat: which = 99"):
            glue.stat(ctx, 99)
    finally:
        glue.dll.h_free(ctx)


def test_bare_backend_name_prefers_the_binary_directory(glue: Glue, built_lib_dir: Path) -> None:
    here = Path(glue.dll._name).parent
    buf = ctypes.create_string_buffer(4096)
    assert glue.dll.h_backend(b"plain", buf, len(buf)) == b"plain"
    shutil.copy(built_lib_dir / "libcipher_plain.so", here / "libcipher_plain.so")
    assert glue.dll.h_backend(b"plain", buf, len(buf)) == str(here / "libcipher_plain.so").encode()
    assert glue.dll.h_backend(b"./lib/x.so", buf, len(buf)) == b"./lib/x.so"


# ---- split keys: key files, the public context and the wire form ------------------------------

STAT_REFUSED = 11  # CIPHER_STAT_REFUSED (test_modelica_library checks the constant)


@dataclass(frozen=True)
class KeyFiles:
    secret: Path
    public: Path
    wire_limbs: int  # the `limbs` line: 4 + value limbs, the wire array without shadow
    value_limbs: int
    key_id: str  # hex


def write_key(directory: Path, backend: str, seed: int) -> KeyFiles:
    """A seeded key written as encdyn cipher keygen does: KEY (0600) and KEY.pub."""
    from encdyn.cipher import Context

    with Context(backend, lambda_=128, rho_prime=32, resolution=DELTA, seed=seed, expose_key=True) as ctx:
        secret, public = directory / f"{backend}-{seed}.key", directory / f"{backend}-{seed}.key.pub"
        secret.touch(mode=0o600)
        secret.write_text(ctx.key_text(secret=True))
        public.write_text(ctx.key_text())
        return KeyFiles(secret, public, ctx.wire_limbs, ctx.value_limbs, ctx.key_id)


@pytest.mark.parametrize(("backend", "diagnose"), [("plain", False), ("dyer", False), ("dyer", True)])
def test_split_computation_through_the_wire_is_the_fixed_point_reference(
        glue: Glue, tmp_path: Path, backend: str, diagnose: bool) -> None:
    keys = write_key(tmp_path, backend, seed=5)
    # A diagnostic ciphertext needs room for its shadow on the wire (1 + value limbs more).
    wire_limbs = keys.wire_limbs + (1 + keys.value_limbs if diagnose else 0)
    holder = glue.create(backend, seed=-1, key_file=str(keys.secret), diagnose=diagnose)
    evaluator = glue.public(str(keys.public))
    try:
        a, b, c = 0.731, -1.25, 0.04
        wires = [glue.pack(holder, glue.encrypt(holder, x, 1), wire_limbs) for x in (a, b)]
        assert [bool(w[3] & 1) for w in wires] == [diagnose] * 2  # CIPHER_CT_SHADOW: plaintext on the wire
        ca, cb = (glue.unpack(evaluator, w) for w in wires)
        # a b + 3 c, with c encrypted at scale 2 by the key holder
        cc = glue.unpack(evaluator, glue.pack(holder, glue.encrypt(holder, c, 2), wire_limbs))
        product = glue.binop("mul", evaluator, ca, cb)
        result = glue.binop("add", evaluator, product, glue.mul_int(evaluator, cc, 3))
        x, verdict = glue.decrypt(holder, glue.unpack(holder, glue.pack(evaluator, result, wire_limbs)))
        m_c = int(abs(c) / DELTA**2 + 0.5)
        assert x == pytest.approx((m_of(a) * m_of(b) + 3 * m_c) * DELTA**2, rel=1e-12)
        # plain is exact by construction; dyer is classified only with its shadow on the wire
        assert verdict == (0 if backend == "plain" or diagnose else 3)
        assert glue.stat(evaluator, 3) == 1 and glue.stat(evaluator, 4) == 1  # one product, one by 3
        assert glue.stat(evaluator, 0) == glue.stat(evaluator, 1) == 0  # no encryption, no decryption
    finally:
        glue.dll.h_free(holder)
        glue.dll.h_free(evaluator)


def test_public_context_refuses_decrypt_and_dyer_encrypt(glue: Glue, tmp_path: Path) -> None:
    keys = write_key(tmp_path, "dyer", seed=6)
    holder, evaluator = glue.create("dyer", key_file=str(keys.secret)), glue.public(str(keys.public))
    try:
        ct = glue.unpack(evaluator, glue.pack(holder, glue.encrypt(holder, 1.5, 1), keys.wire_limbs))
        with pytest.raises(GlueError, match=r"^EncDyn\.Cipher\.decrypt: .*public context"):
            glue.decrypt(evaluator, ct)
        with pytest.raises(GlueError, match=r"^EncDyn\.Cipher\.encrypt: .*public context"):
            glue.encrypt(evaluator, 1.5, 1)
        assert glue.stat(evaluator, STAT_REFUSED) == glue.dll.h_refused(evaluator) == 2
        assert glue.dll.h_refused(holder) == 0
    finally:
        glue.dll.h_free(holder)
        glue.dll.h_free(evaluator)


def test_key_holders_of_one_key_file_share_the_key(glue: Glue, tmp_path: Path) -> None:
    # Two key holders (local and remote site) load the same file: each decrypts the other's.
    keys = write_key(tmp_path, "dyer", seed=8)
    local, remote = (glue.create("dyer", seed=-1, key_file=str(keys.secret)) for _ in range(2))
    try:
        wire = glue.pack(local, glue.encrypt(local, -0.42, 1), keys.wire_limbs)
        x = glue.decrypt(remote, glue.unpack(remote, wire))[0]
        assert x == pytest.approx(m_of(-0.42) * DELTA, rel=1e-12)
    finally:
        glue.dll.h_free(local)
        glue.dll.h_free(remote)


def test_ciphertext_of_another_key_is_refused_on_unpack(glue: Glue, tmp_path: Path) -> None:
    ours, theirs = write_key(tmp_path, "dyer", seed=9), write_key(tmp_path, "dyer", seed=10)
    foreign, evaluator = glue.create("dyer", key_file=str(theirs.secret)), glue.public(str(ours.public))
    try:
        wire = glue.pack(foreign, glue.encrypt(foreign, 1.0, 1), theirs.wire_limbs)
        with pytest.raises(GlueError, match=r"^EncDyn\.Cipher\.unpack: .*fingerprint"):
            glue.unpack(evaluator, wire)
    finally:
        glue.dll.h_free(foreign)
        glue.dll.h_free(evaluator)


def test_wire_array_too_short_is_refused_on_pack(glue: Glue, tmp_path: Path) -> None:
    keys = write_key(tmp_path, "dyer", seed=11)
    holder = glue.create("dyer", key_file=str(keys.secret), diagnose=False)
    try:
        with pytest.raises(GlueError, match=r"^EncDyn\.Cipher\.pack: .*wn = 5"):
            glue.pack(holder, glue.encrypt(holder, 1.0, 1), 5)
    finally:
        glue.dll.h_free(holder)


@pytest.mark.parametrize(("which", "file", "expected"), [
    ("Context", "public", "the secret key file is needed"),
    ("Evaluator.PublicContext", "secret", "only the public file"),
    ("Context", "missing", "cannot open"),
    ("Evaluator.PublicContext", "missing", "cannot open"),
    ("Evaluator.PublicContext", "empty", "publicFile is empty"),
    ("Context", "readable", "mode 0644"),
])
def test_key_file_failures_name_the_class_and_the_file(glue: Glue, tmp_path: Path, which: str, file: str,
                                                       expected: str) -> None:
    keys = write_key(tmp_path, "dyer", seed=12)
    path = {"public": keys.public, "secret": keys.secret, "missing": tmp_path / "none.key",
            "readable": keys.secret, "empty": ""}[file]
    if file == "readable":
        path.chmod(0o644)
    with pytest.raises(GlueError) as info:
        glue.create("dyer", key_file=str(path)) if which == "Context" else glue.public(str(path))
    message = str(info.value)
    assert message.startswith(f"EncDyn.Cipher.{which}: ") and str(path) in message and expected in message


def test_key_file_too_large_for_the_capacity_is_named(glue: Glue, tmp_path: Path) -> None:
    keys = write_key(tmp_path, "dyer", seed=13)
    expected = (rf'^EncDyn\.Cipher\.Evaluator\.PublicContext: key file "{re.escape(str(keys.public))}" '
                r"needs \d+ limbs per ciphertext, EncDyn\.Cipher\.nLimbs is 10")
    with pytest.raises(GlueError, match=expected):
        glue.public(str(keys.public), capacity=10)


def test_key_id_is_the_first_32_bits_of_the_key_id_as_a_signed_integer(glue: Glue, tmp_path: Path) -> None:
    ids = []
    for seed in (14, 15, 16):
        keys = write_key(tmp_path, "dyer", seed=seed)
        holder, evaluator = glue.create("dyer", key_file=str(keys.secret)), glue.public(str(keys.public))
        try:
            first = int(keys.key_id[:8], 16)
            expected = first - (1 << 32) if first >= 1 << 31 else first
            assert glue.key_id(holder) == glue.key_id(evaluator) == expected
            ids.append(expected)
        finally:
            glue.dll.h_free(holder)
            glue.dll.h_free(evaluator)
    assert len(set(ids)) == 3


@pytest.mark.parametrize(("cipher", "resolution"), [("plain", DELTA), ("dyer", 0.01)])
def test_key_file_must_match_the_cipher_and_resolution_parameters(glue: Glue, tmp_path: Path, cipher: str,
                                                                  resolution: float) -> None:
    # As the native key holders: the file decides the key, the parameters must say what it holds.
    keys = write_key(tmp_path, "dyer", seed=17)
    with pytest.raises(GlueError) as info:
        glue.create(cipher, key_file=str(keys.secret), resolution=resolution)
    assert str(info.value) == (
        f"EncDyn.Cipher.Context: keyFile {keys.secret} holds a dyer key at resolution 0.0050000000000000001, "
        f'but cipher = "{cipher}" and resolution = {resolution:.17g}: set them as in the key file')
