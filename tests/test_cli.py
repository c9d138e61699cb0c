"""The CLI shell: a closed output pipe (`encdyn ... | head`) ends quietly, without a traceback."""

from __future__ import annotations

import subprocess
import sys


def test_a_closed_stdout_pipe_ends_quietly():
    cmd = [sys.executable, "-m", "orchestrator.cli", "cipher", "info", "--scheme", "plain", "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # no reader is left: the command's first write fails with EPIPE
    err = proc.stderr.read()
    assert proc.wait() == 141
    assert "Traceback" not in err and err == ""
