"""Where the built artifacts live, and whether a result directory can be written.

ENCDYN_LIB_DIR and ENCDYN_FMU_DIR override the defaults (the build/ tree of this checkout) so
an installed orchestrator can point elsewhere."""

from __future__ import annotations

import fnmatch
import os
import stat
from pathlib import Path

from encdyn import atomic
from encdyn.errors import UserError

REPO_ROOT = Path(__file__).resolve().parent.parent


def lib_dir() -> Path:
    return Path(os.environ.get("ENCDYN_LIB_DIR", REPO_ROOT / "build" / "lib"))


def fmu_dir() -> Path:
    return Path(os.environ.get("ENCDYN_FMU_DIR", REPO_ROOT / "build" / "fmus"))


def check_out_dir(out_dir: Path, files: tuple[str, ...] = (), dirs: tuple[str, ...] = (),
                  label: str = "--out") -> None:
    """Refuse, before the run rather than after it, an output directory that cannot be made,
    result `files` in it (names or glob patterns) that are not regular files, and `dirs` in it
    (figures/, OUT_fmus) that exist and are not directories of their own: a symlink there is
    refused like one in place of a file, since the command chose that name itself and would write
    through it elsewhere. The output directory a user names is followed, as `cd` would."""
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError(f"{label} {out_dir}: exists and is not a directory (expected a directory)")
    existing = out_dir
    while not existing.exists():  # ends: the current directory and / exist
        existing = existing.parent
    if not existing.is_dir():
        raise UserError(f"{label} {out_dir}: '{existing}' is not a directory (expected a directory path)")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UserError(f"{label} {out_dir}: cannot create files in '{existing}' (permission denied)")
    for name in dirs:
        own_dir(out_dir / name, label)
    for name in files:
        if any(c in name for c in "*?["):  # names known only when written (a figure per facet)
            for entry in sorted(os.listdir(out_dir)) if out_dir.is_dir() else ():
                if fnmatch.fnmatchcase(entry, name):
                    atomic.check_target(out_dir / entry, label)
        else:
            atomic.check_target(out_dir / name, label)


def own_dir(path: Path, label: str) -> None:
    """A directory a command creates and writes into: absent, or a directory that is no symlink."""
    mode = atomic.mode_of(path, label)
    if mode is None or stat.S_ISDIR(mode):
        return
    kind = "a symlink" if stat.S_ISLNK(mode) else "not a directory"
    raise UserError(f"{label} {path}: is {kind} (expected a directory of its own, or nothing, to write "
                    "results into)")


def check_figures(out_dir: Path, stem: str, label: str = "--out") -> None:
    """A sweep's figures go to OUT/figures/STEM-*.png, their names known only as they are drawn:
    figures/ and every file there of that pattern are checked before the sweep or plot starts."""
    import glob

    check_out_dir(out_dir, dirs=("figures",), label=label)
    check_out_dir(out_dir / "figures", (f"{glob.escape(stem)}-*.png",), label=label)
