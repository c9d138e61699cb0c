"""Which point function a sweep spec may name (docs/sweeps.md, "Point functions").

A spec is data, and data never makes the program load code: it names one of the bundled point
functions. Any other `module:function` is code the person running the command must have chosen:
its workers import it only when it is listed in ENCDYN_ALLOW_POINT_FUNCTIONS (comma-separated)
or given with `encdyn --allow-point-function NAME`, which adds it there for the sweep's workers."""

from __future__ import annotations

import os

from encdyn.errors import UserError, quoted

ALLOW_ENV = "ENCDYN_ALLOW_POINT_FUNCTIONS"
DEFAULT = "encdyn.sweep.point:run_point"
BUNDLED = (DEFAULT, "encdyn.sweep.point:run_model_point")


def allowed() -> set[str]:
    return {n.strip() for n in os.environ.get(ALLOW_ENV, "").split(",") if n.strip()}


def allow(name: str) -> None:
    """Allow one point function for this process and its children (the sweep's workers)."""
    if name not in allowed():
        os.environ[ALLOW_ENV] = ",".join([*sorted(allowed()), name])


def check(value: str, where: str) -> str:
    """`value` when a spec may name it; a UserError naming `where` (file and key) otherwise."""
    if value in BUNDLED or value in allowed():
        return value
    raise UserError(f"{where}: point function {quoted(value, 200)} is not allowed: a sweep spec names a "
                    f"bundled point function ({', '.join(BUNDLED)}); to run another one, the person "
                    f"running the command must allow it with `encdyn --allow-point-function NAME` "
                    f"or {ALLOW_ENV}")
