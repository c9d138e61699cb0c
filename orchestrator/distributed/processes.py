"""The simulator processes a run starts for its components without an address: one
`encdyn serve --once` each on an ephemeral loopback port, ready when it prints where it
listens. They run in their own session (a Ctrl-C reaches only the master, which stops them),
die with the master (PR_SET_PDEATHSIG), and are stopped on every path out of the run."""

from __future__ import annotations

import ctypes
import os
import selectors
import signal
import subprocess
import sys
import time

from orchestrator.distributed.serve import READY, parse_address

_PR_SET_PDEATHSIG = 1
_STOP_WAIT_S = 5.0


def _die_with_parent() -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


class Spawned:
    def __init__(self) -> None:
        self.procs: dict[str, subprocess.Popen[bytes]] = {}

    def start(self, names: list[str]) -> None:
        cmd = [sys.executable, "-m", "orchestrator.cli", "serve", "--listen", "127.0.0.1:0", "--once",
               "--quiet"]
        for name in names:
            self.procs[name] = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                                start_new_session=True, preexec_fn=_die_with_parent)

    def addresses(self, timeout: float) -> dict[str, tuple[str, int] | str]:
        """Each component's (host, port), or why its process did not get ready in `timeout` s."""
        out: dict[str, tuple[str, int] | str] = {}
        deadline = time.monotonic() + timeout
        for name, proc in self.procs.items():
            assert proc.stdout is not None
            line = Lines(proc.stdout.fileno()).next(deadline)
            if line.startswith(READY):
                out[name] = parse_address(line[len(READY):].split()[0], "serve")
            elif proc.poll() is not None:
                out[name] = f"its simulator process exited with status {proc.returncode} before listening"
            else:
                out[name] = f"its simulator process was not listening after {timeout:g} s"
        return out

    def pid(self, name: str) -> int:
        return self.procs[name].pid

    def stop(self) -> None:
        """SIGTERM, then SIGKILL what is still there (a stopped or hung process) after a grace."""
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        for proc in self.procs.values():
            try:
                proc.wait(_STOP_WAIT_S)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            if proc.stdout is not None:
                proc.stdout.close()
        self.procs.clear()


class Lines:
    """The lines of a pipe, each waited for until a deadline (no line then: "")."""

    def __init__(self, fd: int) -> None:
        self.fd, self.buffer = fd, b""

    def next(self, deadline: float) -> str:
        with selectors.DefaultSelector() as sel:
            sel.register(self.fd, selectors.EVENT_READ)
            while b"\n" not in self.buffer:
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(left):
                    return ""
                chunk = os.read(self.fd, 4096)
                if not chunk:
                    return ""
                self.buffer += chunk
        line, _, self.buffer = self.buffer.partition(b"\n")
        return line.decode("utf-8", "replace")
