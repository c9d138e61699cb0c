"""An `encdyn serve` a test owns, for the distributed tests and the hostile corpus."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from encdyn.distributed.processes import Lines
from encdyn.distributed.serve import READY
from encdyn.paths import fmu_dir

READY_S = 60.0  # bound on a serve's start (imports on a loaded machine)
EXAMPLES = ("duffing_plain", "duffing_encrypted", "teleop_plain", "teleop_encrypted")


def copy_examples(repo_root: Path, fmu_dir: Path, dest: Path) -> dict[str, Path]:
    """The examples with absolute FMU paths and short runs of 200 steps (teleoperation: to 0.8 s, the
    operator's force starts at 0.5 s)."""
    out = {}
    for name in EXAMPLES:
        g = json.loads((repo_root / "examples" / f"{name}.json").read_text())
        for c in g["components"].values():
            c["fmu"] = str(fmu_dir / Path(c["fmu"]).name)
        g["experiment"]["stop"] = g["experiment"].get("start", 0.0) + 200 * g["experiment"]["step"]
        g["criteria"]["cycle_time_us"] = 1e6  # verdicts on the error alone: timings are not asserted
        out[name] = dest / f"{name}.json"
        out[name].write_text(json.dumps(g))
    return out


def moving(table: dict) -> bool:
    """Some recorded column changes: a comparison of two runs says something."""
    return any(float(values.max()) != float(values.min()) for col, values in table.items() if col != "time")


class Serve:
    """An `encdyn serve` the test owns: started, waited for, stopped (SIGTERM) and reaped."""

    def __init__(self, *args: str, listen: str = "127.0.0.1:0", tls: Path | None = None,
                 env: dict[str, str] | None = None) -> None:
        """`args` without --fmus: the built FMUs are its repository; over TCP without `tls` (the
        folder of its certificate), --insecure-loopback."""
        repository = [] if "--fmus" in args else ["--fmus", str(fmu_dir())]
        secure = ["--tls", str(tls)] if tls else [] if listen.startswith("unix:") else ["--insecure-loopback"]
        cmd = [sys.executable, "-m", "encdyn.cli", "serve", "--listen", listen, *repository, *secure, *args]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     env={**os.environ, **(env or {})})
        assert self.proc.stdout is not None
        line = Lines(self.proc.stdout.fileno()).next(time.monotonic() + READY_S)
        if not line.startswith(READY):
            self.stop()
            pytest.fail(f"encdyn serve did not get ready: {line!r}")
        self.address = line[len(READY):].split()[0]

    def stop(self) -> tuple[int, str]:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGCONT)  # a test may have stopped it
            self.proc.terminate()
        _, err = self.proc.communicate(timeout=30)
        return self.proc.returncode, err.decode()

    def __enter__(self) -> Serve:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.communicate(timeout=30)
