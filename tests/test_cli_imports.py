"""Start-up cost of the command line: the command modules of the orchestrator import their heavy
dependencies in their handlers, so that parsing arguments and `--help` load only argparse.
A structural check on sys.modules in a fresh interpreter, not a timing."""

from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ("scipy", "matplotlib", "fmpy", "numpy", "jsonschema", "tqdm")
COMMANDS = ("run", "inspect", "ssp", "cipher")

_PROBE = """
import argparse, json, sys
from orchestrator.commands import {modules}
parser = argparse.ArgumentParser(prog="encdyn")
sub = parser.add_subparsers(dest="command")
for module in ({modules},):
    module.register(sub)
args = parser.parse_args(["run", "g.json", "--set", "a.b=1", "--algorithm", "gauss-seidel"])
assert args.func.__module__ == "orchestrator.commands.run"
print(json.dumps(sorted({{m.split(".")[0] for m in sys.modules}})))
"""


def test_parsing_a_command_line_imports_no_heavy_dependency():
    code = _PROBE.format(modules=", ".join(COMMANDS))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = set(json.loads(done.stdout))
    assert "orchestrator" in loaded and "argparse" in loaded  # the probe did import what it checks
    assert sorted(loaded & set(HEAVY)) == []
