"""An `encdyn serve` a test owns, for the distributed tests and the hostile corpus."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from encdyn.distributed.processes import Lines
from encdyn.distributed.serve import READY

READY_S = 60.0  # bound on a serve's start (imports on a loaded machine)


class Serve:
    """An `encdyn serve` the test owns: started, waited for, stopped (SIGTERM) and reaped."""

    def __init__(self, *args: str, listen: str = "127.0.0.1:0") -> None:
        cmd = [sys.executable, "-m", "encdyn.cli", "serve", "--listen", listen, *args]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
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
