"""`encdyn audit GRAPH [--component NAME] [--set COMP.PARAM=VALUE] [--json FILE]`: the leakage
audit of a split system (docs/split.md). Exit 0 when no attack succeeded and nothing leaked, 1
with the findings (a run that fails is one), 2 on bad input."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("audit", help="attack what reaches the keyless evaluator of a split system",
                              description="Run a split system exactly as given (with --set), record every "
                              "value that enters or leaves the evaluator and attack it: key recovery (Dyer: "
                              "lattice reduction), noise reuse and repeats across all ciphertexts, "
                              "diagnostic "
                              "shadows, plaintext inputs, malformed ciphertexts, refused calls. Exit code 0: "
                              "nothing found, 1: a finding, 2: bad input.")
    p.add_argument("graph", type=Path, help="graph JSON file")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="COMP.PARAM=VALUE",
                   help="override a parameter (repeatable); the audit runs the graph with it")
    p.add_argument("--component", metavar="NAME",
                   help="the evaluator (default: the one component with a publicFile parameter)")
    p.add_argument("--json", type=Path, metavar="FILE",
                   help="also write the checks and findings to FILE")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from encdyn import atomic
    from encdyn.audit import audit
    from encdyn.commands.run import parse_sets

    sets = parse_sets(args.sets)
    if args.json is not None:
        atomic.check_target(args.json, "--json")
    evaluator, checks = audit(args.graph, args.component, sets)
    mode = "the graph as given" + (f", with {', '.join(args.sets)}" if sets else "")
    print(f"audit {args.graph}: evaluator '{evaluator}', {mode}")
    for c in checks:
        if c.finding is None:
            print(f"  clean  {c.name} ({c.checked})")
        else:
            print(f"  FOUND  {c.name}: {c.finding}")
    found = [c for c in checks if c.finding is not None]
    print(f"{len(found)} finding{'s' if len(found) != 1 else ''}" if found else "clean")
    if args.json is not None:
        report = {"graph": str(args.graph), "evaluator": evaluator, "sets": args.sets,
                  "findings": len(found), "checks": [c.as_json() for c in checks]}
        atomic.write_text(args.json, json.dumps(report, indent=2) + "\n")
    return 1 if found else 0
