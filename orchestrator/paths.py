"""Where the built artifacts live. ENCDYN_LIB_DIR and ENCDYN_FMU_DIR override the defaults
(the build/ tree of this checkout) so an installed orchestrator can point elsewhere."""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent


def lib_dir() -> Path:
    return Path(os.environ.get("ENCDYN_LIB_DIR", REPO_ROOT / "build" / "lib"))


def fmu_dir() -> Path:
    return Path(os.environ.get("ENCDYN_FMU_DIR", REPO_ROOT / "build" / "fmus"))
