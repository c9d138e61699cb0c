"""The CLI shell: a closed output pipe (`encdyn ... | head`) ends quietly, without a traceback;
an unknown option is reported by the subcommand it was given to."""

from __future__ import annotations

import subprocess
import sys

import pytest

from encdyn.cli import main


def test_a_closed_stdout_pipe_ends_quietly():
    cmd = [sys.executable, "-m", "encdyn.cli", "cipher", "info", "--scheme", "plain", "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # no reader is left: the command's first write fails with EPIPE
    err = proc.stderr.read()
    assert proc.wait() == 141
    assert "Traceback" not in err and err == ""


@pytest.mark.parametrize(("argv", "prog"), [
    (["bound", "--lambda", "192", "--nu", "32", "--degree", "3", "--terms", "5", "--bogus"], "encdyn bound"),
    (["cipher", "info", "--bogus"], "encdyn cipher info"),
    (["ssp", "export", "g.json", "o.ssp", "--bogus"], "encdyn ssp export"),
])
def test_an_unknown_option_names_its_subcommand(capsys, argv, prog):
    # argparse reported it as "encdyn: error:" under the top-level usage, hiding the right options
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"usage: {prog} " in err and f"{prog}: error: unrecognized arguments: --bogus" in err
