"""A fake point function for the sweep tests (crash, abort, hang, or pass iff lambda >= 6 nu),
the log of the points it ran, and a spec around it. The worker processes import it by name."""

from __future__ import annotations

import ctypes
import os
import threading
from pathlib import Path

from encdyn.sweep import spec as specs

FAKE = "sweep_helpers:fake_point"
LOG_ENV = "ENCDYN_TEST_SWEEP_LOG"
# Every point function the tests name: allowed for each test by conftest (and nothing else is)
TEST_POINT_FUNCTIONS = (FAKE, "test_sweep_replicate:seeded_point", "test_sweep_fmus:counting_point",
                        "no_such_module_xyz:point", "m:f")


def fake_point(task):
    """lambda 11: segfault; 13: abort; 17: hang; else pass iff lambda >= 6 nu (nu from rhoPrime)."""
    o = task.overrides
    with open(os.environ[LOG_ENV], "a") as f:
        f.write(f"{os.getpid()} {task.id}\n")
    lam = o["c.lambda"]
    if lam == 11:
        ctypes.string_at(0)
    if lam == 13:
        os.abort()
    if lam == 17:
        threading.Event().wait()
    if "c.x0" in o or task.end_vars:
        return {"pass": True, "end:c.x": o.get("c.x0", 0.0) + o["c.omega"]}
    nu = o["c.rhoPrime"] - o.get("c.rho", 1)
    ok = lam >= 6 * nu
    return {"pass": ok, "failure": None if ok else "noise_overflow", "error_l2_percent": 0.5 if ok else 80.0}


def calls(d: Path) -> list[str]:
    log = d / "calls.log"
    return [line.split()[1] for line in log.read_text().splitlines()] if log.exists() else []


def make_spec(d: Path, **raw):
    raw = {"graph": "g.json", "point_function": FAKE, "timeout": 5, **raw}
    return specs.parse(raw, d / "s.toml")
