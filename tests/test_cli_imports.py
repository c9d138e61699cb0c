"""Start-up cost of the command line: the command modules of the orchestrator import their heavy
dependencies in their handlers, so that building the real `encdyn` parser (every subcommand,
as `encdyn --help` does) and parsing a command line load only argparse.
A structural check on sys.modules in a fresh interpreter, not a timing."""

from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ("scipy", "matplotlib", "fmpy", "numpy", "jsonschema", "tqdm", "lxml", "distributed")

_PROBE = """
import json, sys
from encdyn.cli import build_parser
parser = build_parser()
args = parser.parse_args(["run", "g.json", "--set", "a.b=1", "--algorithm", "gauss-seidel"])
assert args.func.__module__ == "encdyn.commands.run"
commands = next(a for a in parser._actions if a.dest == "command").choices
print(json.dumps({"modules": sorted({m.split(".")[0] for m in sys.modules}), "commands": sorted(commands)}))
"""


def test_building_the_real_parser_imports_no_heavy_dependency():
    done = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, check=True)
    got = json.loads(done.stdout)
    loaded = set(got["modules"])
    # the probe built the whole command line, not a part of it
    assert {"run", "sweep", "reproduce", "plot", "bound", "inspect", "ssp", "cipher"} <= set(got["commands"])
    assert "encdyn" in loaded and "argparse" in loaded
    assert sorted(loaded & set(HEAVY)) == []
