"""`encdyn audit GRAPH [--component NAME] [--set COMP.PARAM=VALUE]`: the leakage audit of a split
system (docs/split.md). Exit 0 when every check is clean, 1 with the findings, 2 on bad input."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("audit", help="check what reaches the keyless evaluator of a split system",
                              description="Run a split system with diagnose = false, record every value "
                              "that enters or leaves the evaluator and check that only well-formed, fresh "
                              "ciphertexts and the public file reached it and that it never tried to "
                              "encrypt or decrypt. Exit code 0: clean, 1: a finding, 2: bad input.")
    p.add_argument("graph", type=Path, help="graph JSON file")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="COMP.PARAM=VALUE",
                   help="override a parameter, over diagnose = false (repeatable)")
    p.add_argument("--component", metavar="NAME",
                   help="the evaluator (default: the one component with a publicFile parameter)")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from encdyn.audit import audit
    from encdyn.commands.run import parse_sets

    sets = parse_sets(args.sets)
    evaluator, checks = audit(args.graph, args.component, sets)
    mode = "diagnose = false everywhere" + (f", then {', '.join(args.sets)}" if sets else "")
    print(f"audit {args.graph}: evaluator '{evaluator}', {mode}")
    for c in checks:
        if c.finding is None:
            print(f"  clean  {c.name} ({c.checked})")
        else:
            print(f"  FOUND  {c.name}: {c.finding}")
    found = [c for c in checks if c.finding is not None]
    print(f"{len(found)} finding{'s' if len(found) != 1 else ''}" if found else "clean")
    return 1 if found else 0
