"""Every case of the hostile corpus through the real command line (`encdyn ...` in a child
process): the expected exit status, a message naming the culprit, no traceback, a one-line
message for a user error, and no file outside the case's directory created or changed
(temporary folders too: the child's TMPDIR is inside the case directory, and must be empty
when it ends), within bounds of CPU time and memory measured for the command and its children."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import threading
from pathlib import Path

import corpus_round2  # noqa: F401  # adds the second round's cases to CASES
import pytest
from corpus import CASES, Case

from encdyn.paths import REPO_ROOT

ENCDYN = str(Path(sys.executable).with_name("encdyn"))
_SKIP = {".git", ".venv", "__pycache__", ".pytest_cache", ".hypothesis", ".ruff_cache", "asan"}
MESSAGE_LIMIT = 1000  # characters of a user error's message
# What docs/cli.md ("Limits") promises a refused input costs at most, with a margin so that a slow,
# shared machine cannot fail a case: CPU time (not wall time) and peak memory of the command.
CPU_LIMIT_S = 120
MEMORY_LIMIT_KB = 2 << 20  # 2 GiB
WALL_LIMIT_S = 600


def snapshot(root: Path) -> dict[str, tuple[int, int, int]]:
    """(type and mode, size, mtime) of every file under root, but caches and the venv."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [n for n in dirnames if n not in _SKIP]
        for name in filenames + dirnames:
            p = os.path.join(dirpath, name)
            st = os.lstat(p)
            out[p] = (st.st_mode, st.st_size if not os.path.isdir(p) else 0, st.st_mtime_ns if not
                      os.path.isdir(p) else 0)
    return out


def run_case(c: Case, d: Path, logs: Path) -> tuple[subprocess.CompletedProcess[str], resource.struct_rusage]:
    """Run the case's command; its exit status, stderr, and its resource usage (os.wait4: the
    child with the processes it waited for)."""
    tmp = d / "tmp"
    tmp.mkdir()
    argv = c.setup(d)
    env = {k: v for k, v in os.environ.items() if k != "ENCDYN_ALLOW_BACKENDS"}
    env.update(TMPDIR=str(tmp), HOME=str(d), **c.env(d))
    err_path = logs / "stderr"
    with open(c.stdout or logs / "stdout", "w") as out, open(err_path, "w") as err:
        proc = subprocess.Popen([ENCDYN, *argv], cwd=d, env=env, stdout=out, stderr=err,
                                preexec_fn=(lambda: os.close(2)) if c.no_stderr else None)  # `2>&-`
        killer = threading.Timer(WALL_LIMIT_S, proc.kill)  # a hang fails the case, never the suite
        killer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        finally:
            killer.cancel()
    proc.returncode = os.waitstatus_to_exitcode(status)
    return subprocess.CompletedProcess(argv, proc.returncode, "", err_path.read_text()), usage


@pytest.mark.parametrize("c", CASES, ids=[c.id for c in CASES])
def test_hostile_case(c: Case, tmp_path: Path) -> None:
    if c.needs_root and os.geteuid() != 0:
        pytest.skip("making a device node needs root")
    d = tmp_path / "case"
    d.mkdir()
    before = snapshot(REPO_ROOT)
    logs = tmp_path / "logs"
    logs.mkdir()
    done, usage = run_case(c, d, logs)
    err = done.stderr
    assert done.returncode == c.code, f"exit {done.returncode}, stderr:\n{err[-3000:]}"
    cpu = usage.ru_utime + usage.ru_stime
    assert cpu <= CPU_LIMIT_S, f"{cpu:.1f} s of CPU (limit {CPU_LIMIT_S} s)"
    assert usage.ru_maxrss <= MEMORY_LIMIT_KB, f"{usage.ru_maxrss} KB of memory (limit {MEMORY_LIMIT_KB} KB)"
    assert "Traceback" not in err, err[-3000:]
    for name in c.names:
        assert name in err, f"{name!r} not in the message: {err[-2000:]}"
    if c.code == 2 and not c.no_stderr:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and len(lines[0]) <= MESSAGE_LIMIT, err[:3000]
    assert snapshot(REPO_ROOT) == before, "a file outside the case directory was created or changed"
    assert list((d / "tmp").iterdir()) == [], "temporary files left behind"
    if c.after:
        c.after(d)
