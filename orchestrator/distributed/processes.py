"""The simulator processes a run starts for its components without an address: one
`encdyn serve --fd N` each, on its end of a socket pair whose other end the run keeps (nothing
listens, so nobody else can connect, and no socket file is left), ready when it prints its
first line. They run in their own session (a Ctrl-C reaches only the master, which stops them),
die with the master (PR_SET_PDEATHSIG), and are stopped on every path out of the run."""

from __future__ import annotations

import contextlib
import ctypes
import os
import selectors
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

from encdyn.distributed.address import Address
from encdyn.distributed.serve import READY

_PR_SET_PDEATHSIG = 1
_STOP_WAIT_S = 5.0


def _die_with_parent() -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


class Spawned:
    def __init__(self) -> None:
        self.procs: dict[str, subprocess.Popen[bytes]] = {}
        self.ends: dict[str, socket.socket] = {}  # the run's end of each one's connection
        self.tmp: str | None = None  # their TMPDIR (their unpacked FMUs), removed when they are gone

    def start(self, names: list[str]) -> None:
        if names:
            self.tmp = tempfile.mkdtemp(prefix="encdyn-sims-")
        env = {**os.environ, "TMPDIR": self.tmp or ""}
        for name in names:
            self.ends[name], theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
            with theirs:  # the child's now: this process keeps no copy
                cmd = [sys.executable, "-m", "encdyn.cli", "serve", "--fd", str(theirs.fileno()),
                       "--quiet"]
                self.procs[name] = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                                    pass_fds=(theirs.fileno(),), start_new_session=True,
                                                    preexec_fn=_die_with_parent, env=env)

    def not_ready(self, timeout: float) -> dict[str, str]:
        """Why each process that did not get ready within `timeout` s did not (none: all did)."""
        out: dict[str, str] = {}
        deadline = time.monotonic() + timeout
        for name, proc in self.procs.items():
            assert proc.stdout is not None
            if Lines(proc.stdout.fileno()).next(deadline).startswith(READY):
                continue
            with contextlib.suppress(subprocess.TimeoutExpired):  # its output ended: it is exiting
                proc.wait(max(0.0, deadline - time.monotonic()))
            if proc.poll() is not None:
                out[name] = f"its simulator process exited with status {proc.returncode} before serving"
            else:
                out[name] = f"its simulator process was not serving after {timeout:g} s"
        return out

    def address(self, name: str) -> Address:
        return Address(pair=self.ends[name], pid=self.procs[name].pid)

    def stop(self) -> None:
        """SIGTERM (and SIGCONT: a stopped process acts on it only once continued), then SIGKILL
        what is still there (a hung process) after a grace; then their temporary folder goes."""
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
                proc.send_signal(signal.SIGCONT)
        for proc in self.procs.values():
            try:
                proc.wait(_STOP_WAIT_S)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            if proc.stdout is not None:
                proc.stdout.close()
        self.procs.clear()
        for end in self.ends.values():  # those no connection took over (a connection closes its own)
            end.close()
        self.ends.clear()
        if self.tmp is not None:  # what a killed one could not remove
            shutil.rmtree(self.tmp, ignore_errors=True)
            self.tmp = None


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
