"""One sweep worker: a child process that runs points one after another.

The parent talks to it over two pipes (not stdin/stdout: FMUs may print) with length-prefixed
pickles. Because the worker is a plain subprocess, a point that segfaults or hangs takes only
this process with it; the parent sees EOF or a missed deadline, kills it and starts another.
A worker lives across points, so the FMU cache of the point function (one extraction, reused
instances and keys) lives across points too. A plain subprocess (not multiprocessing) can also
be started from inside a daemonic Dask worker.

Each point's PointTask names its point function ("module:function"), resolved once per worker.
Parent side: `Worker`. Child side: `python -m encdyn.sweep.worker READ_FD WRITE_FD`.
"""

from __future__ import annotations

import importlib
import os
import pickle
import select
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import traceback
from collections.abc import Callable
from typing import Any

from encdyn.sweep.task import PointTask

_LEN = struct.Struct(">Q")
STARTUP_TIMEOUT_S = 120.0
PointFunction = Callable[[PointTask], dict[str, Any]]


class WorkerDied(Exception):
    """The worker process ended (crash) or was killed (timeout) while running a point."""


def _send(fd: int, obj: object) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    os.write(fd, _LEN.pack(len(data)))
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _recv(fd: int) -> object:
    header = _read_exact(fd, _LEN.size)
    return pickle.loads(_read_exact(fd, _LEN.unpack(header)[0]))


def _read_exact(fd: int, n: int) -> bytes:
    chunks = []
    while n:
        chunk = os.read(fd, min(n, 1 << 20))
        if not chunk:
            raise EOFError
        chunks.append(chunk)
        n -= len(chunk)
    return b"".join(chunks)


def resolve(name: str) -> PointFunction:
    module, _, qual = name.partition(":")
    obj: Any = importlib.import_module(module)
    for part in qual.split("."):
        obj = getattr(obj, part)
    return obj


class Worker:
    """Parent-side handle of one worker process (started lazily, restarted after a death)."""

    def __init__(self, sys_path: list[str] | None = None, preload: tuple[str, ...] = ()) -> None:
        self.preload = preload  # point functions imported before the worker reports ready
        self.sys_path = list(sys.path if sys_path is None else sys_path)
        self.proc: subprocess.Popen[bytes] | None = None
        self.deadline = 0.0
        self.point: Any = None  # what the worker is running (opaque to the worker handle)
        self.key: object = None  # key group of the last point (for affinity)
        self._stderr: Any = None
        self._tmpdir = ""

    @property
    def fileno(self) -> int:
        return self._rfd

    @property
    def busy(self) -> bool:
        return self.point is not None

    def _start(self) -> None:
        p2c_r, p2c_w = os.pipe()
        c2p_r, c2p_w = os.pipe()
        self._stderr = tempfile.TemporaryFile()
        # the worker's temporary files (its FMU extractions) live in a folder of the parent's,
        # removed in kill(): a worker killed at a timeout, or by a crash, cannot clean up itself
        self._tmpdir = tempfile.mkdtemp(prefix="encdyn-worker-")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "encdyn.sweep.worker", str(p2c_r), str(c2p_w)],
            pass_fds=(p2c_r, c2p_w), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=self._stderr, env={**os.environ, "PYTHONPATH": os.pathsep.join(self.sys_path),
                                      "TMPDIR": self._tmpdir},
        )
        os.close(p2c_r)
        os.close(c2p_w)
        self._wfd, self._rfd = p2c_w, c2p_r
        self.key = None
        # the imports happen before any point's clock starts: a slow start is not a timeout
        _send(self._wfd, {"sys_path": self.sys_path, "preload": list(self.preload)})
        ready, _, _ = select.select([self._rfd], [], [], STARTUP_TIMEOUT_S)
        try:
            if not ready or _recv(self._rfd) != "ready":
                raise EOFError
        except (EOFError, OSError):
            raise WorkerDied(self._death_reason(starting=True)) from None

    def submit(self, task: PointTask, timeout: float, point: object, key: object) -> None:
        if self.proc is None:
            self._start()
        try:
            _send(self._wfd, task)
        except OSError:  # died between points: start afresh and send again
            self.kill()
            self._start()
            _send(self._wfd, task)
        self.deadline = time.monotonic() + timeout
        self.point, self.key = point, key

    def collect(self) -> dict[str, Any]:
        """Read the result of the running point (call when `fileno` is readable)."""
        try:
            reply = _recv(self._rfd)
        except (EOFError, OSError):
            raise WorkerDied(self._death_reason()) from None
        finally:
            self.point = None
        assert isinstance(reply, dict)
        return reply

    def expire(self, timeout: float) -> str:
        self.point = None
        self.kill()
        return f"timeout: the point ran longer than {timeout:g} s and was killed"

    def run(self, task: PointTask, timeout: float) -> dict[str, Any]:
        """Run one point and wait for it (the Dask path: one point at a time per worker)."""
        self.submit(task, timeout, point=True, key=None)
        ready, _, _ = select.select([self._rfd], [], [], max(0.0, self.deadline - time.monotonic()))
        if not ready:
            raise WorkerDied(self.expire(timeout))
        return self.collect()

    def _death_reason(self, starting: bool = False) -> str:
        assert self.proc is not None
        try:
            code = self.proc.wait(timeout=1 if starting else 10)
        except subprocess.TimeoutExpired:
            code = None
        how = "closed its pipe" if code is None else (
            f"was killed by {signal.Signals(-code).name}" if code < 0 else f"exited with status {code}")
        tail = ""
        if self._stderr is not None:
            self._stderr.seek(0)
            lines = self._stderr.read().decode(errors="replace").strip().splitlines()
            tail = f"; last stderr: {lines[-1][:300]}" if lines else ""
        self.kill()
        if starting:
            return f"crash: the worker process did not start ({how}){tail}"
        return f"crash: the worker process {how}{tail}"

    def kill(self) -> None:
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait()
            for fd in (self._wfd, self._rfd):
                try:
                    os.close(fd)
                except OSError:
                    pass
            self._stderr.close()
            shutil.rmtree(self._tmpdir, ignore_errors=True)
            self.proc = None

    def close(self) -> None:
        """Ask the worker to exit (closing its caches), then make sure it has."""
        if self.proc is not None and self.proc.poll() is None:
            try:
                _send(self._wfd, None)
                self.proc.wait(timeout=30)
            except (OSError, subprocess.TimeoutExpired):
                pass
        self.kill()


def _child(rfd: int, wfd: int) -> None:
    init = _recv(rfd)
    assert isinstance(init, dict)
    sys.path[:0] = [p for p in init["sys_path"] if p not in sys.path]
    functions: dict[str, PointFunction] = {name: resolve(name) for name in init["preload"]}
    _send(wfd, "ready")
    while True:
        try:
            task = _recv(rfd)
        except EOFError:
            return
        if task is None:
            return
        assert isinstance(task, PointTask)
        try:
            name = task.function
            function = functions.get(name) or functions.setdefault(name, resolve(name))
            reply = {"ok": True, "row": function(task)}
        except Exception as exc:  # a failing point, not a failing worker
            reply = {"ok": False, "reason": f"error: {type(exc).__name__}: {exc}",
                     "traceback": traceback.format_exc(limit=8)}
        _send(wfd, reply)


if __name__ == "__main__":
    _child(int(sys.argv[1]), int(sys.argv[2]))
