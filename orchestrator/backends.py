"""Which cipher backend a data file may select (docs/cli.md, "Cipher backends").

Graphs, SSPs, sweep specs, `--set` and FMU start values select a bundled backend by name
(`dyer`, `plain`, `paillier`, or a name found on ENCDYN_CIPHER_PATH). A backend library given
by path is native code the person running the command must have chosen: it is loaded only
when its absolute path is listed in ENCDYN_ALLOW_BACKENDS (or given with `encdyn
--allow-backend PATH`, which adds it there). A relative path is never resolved against the
current directory. The cipher library enforces the same rule (cipher_c/src/cipher.c), so this
check only makes the refusal an exit 2 naming the field before any FMU starts."""

from __future__ import annotations

import os
import re
from pathlib import Path

from encdyn.errors import UserError, quoted

ALLOW_ENV = "ENCDYN_ALLOW_BACKENDS"
CIPHER_PARAMETER = "cipher"  # the String parameter of the encrypted models that names the backend
_NAME = re.compile(r"[A-Za-z0-9_-]+")


def allowed() -> set[Path]:
    """The backend libraries the person running the command allowed by path, resolved."""
    return {Path(p).resolve() for p in os.environ.get(ALLOW_ENV, "").split(":") if p.startswith("/")}


def allow(path: Path | str) -> Path:
    """Allow one backend library by path for this process and its children (sweep workers)."""
    full = Path(path).resolve()
    if not full.is_file():
        raise UserError(f"--allow-backend {path}: no such file (expected a backend library)")
    listed = [p for p in os.environ.get(ALLOW_ENV, "").split(":") if p]
    os.environ[ALLOW_ENV] = ":".join([*listed, str(full)])
    return full


def check(value: str, where: str) -> None:
    """Refuse a backend a data file may not select. `where` names the file and field."""
    if "/" not in value:
        if not _NAME.fullmatch(value):
            raise UserError(f"{where}: backend {quoted(value, 400)} is no backend name (expected letters, "
                            "digits, '_' or '-', e.g. dyer, plain, paillier)")
        return
    if not value.startswith("/"):
        raise UserError(f"{where}: backend path {quoted(value, 400)} is relative: relative backend paths are "
                        "not resolved against the current directory (expected a bundled backend name)")
    if Path(value).resolve() not in allowed():
        raise UserError(f"{where}: backend library {quoted(value, 400)} is not allowed: a data file selects "
                        f"bundled backends by name; to load a library by path, the person running the "
                        f"command must allow it with `encdyn --allow-backend PATH` or {ALLOW_ENV}")
