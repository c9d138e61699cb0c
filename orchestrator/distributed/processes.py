"""The simulator processes a run starts for its components without an address: one
`encdyn serve --once` each on a Unix socket in a directory of the run's own (mode 0700, removed
with the processes), ready when it prints where it listens. They run in their own session (a
Ctrl-C reaches only the master, which stops them), die with the master (PR_SET_PDEATHSIG), and
are stopped on every path out of the run."""

from __future__ import annotations

import ctypes
import os
import selectors
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from orchestrator.distributed.address import MAX_SOCKET_PATH_BYTES, Address, parse_address
from orchestrator.distributed.serve import READY

_PR_SET_PDEATHSIG = 1
_STOP_WAIT_S = 5.0


def _die_with_parent() -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def _private_directory() -> str:
    """A new directory only this user can enter, short enough for a socket path in it."""
    base = tempfile.gettempdir()
    if len(os.fsencode(base)) > MAX_SOCKET_PATH_BYTES - 40:  # a long TMPDIR: a socket path must fit
        base = "/tmp"
    return tempfile.mkdtemp(prefix="encdyn-run-", dir=base)


class Spawned:
    def __init__(self) -> None:
        self.procs: dict[str, subprocess.Popen[bytes]] = {}
        self.sockets: dict[str, Address] = {}  # where each is to listen
        self.directory: str | None = None

    def start(self, names: list[str]) -> None:
        if names:
            self.directory = _private_directory()
        for i, name in enumerate(names):  # sockets by number: a site's name is the graph's text
            self.sockets[name] = at = Address(path=f"{self.directory}/{i}.sock")
            cmd = [sys.executable, "-m", "orchestrator.cli", "serve", "--listen", str(at), "--once",
                   "--quiet"]
            self.procs[name] = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                                start_new_session=True, preexec_fn=_die_with_parent)

    def addresses(self, timeout: float) -> dict[str, Address | str]:
        """Each component's address, or why its process did not get ready in `timeout` s."""
        out: dict[str, Address | str] = {}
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
        if self.directory is not None:  # with the sockets of processes that had no time to remove them
            shutil.rmtree(self.directory, ignore_errors=True)
            self.directory = None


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
