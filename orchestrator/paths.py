"""Where the built artifacts live, and whether a result directory can be written.

ENCDYN_LIB_DIR and ENCDYN_FMU_DIR override the defaults (the build/ tree of this checkout) so
an installed orchestrator can point elsewhere."""

from __future__ import annotations

import os
from pathlib import Path

from encdyn import atomic
from encdyn.errors import UserError

REPO_ROOT = Path(__file__).resolve().parent.parent


def lib_dir() -> Path:
    return Path(os.environ.get("ENCDYN_LIB_DIR", REPO_ROOT / "build" / "lib"))


def fmu_dir() -> Path:
    return Path(os.environ.get("ENCDYN_FMU_DIR", REPO_ROOT / "build" / "fmus"))


def check_out_dir(out_dir: Path, files: tuple[str, ...] = ()) -> None:
    """Refuse, before the run rather than after it, an output directory that cannot be made,
    and result `files` in it that are not regular files."""
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError(f"--out {out_dir}: exists and is not a directory (expected a directory)")
    existing = out_dir
    while not existing.exists():  # ends: the current directory and / exist
        existing = existing.parent
    if not existing.is_dir():
        raise UserError(f"--out {out_dir}: '{existing}' is not a directory (expected a directory path)")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UserError(f"--out {out_dir}: cannot create files in '{existing}' (permission denied)")
    for name in files:
        atomic.check_target(out_dir / name, "--out")
