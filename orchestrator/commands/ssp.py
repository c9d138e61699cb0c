"""`encdyn ssp export GRAPH OUT.ssp` and `encdyn ssp import IN.ssp OUT.json`."""

from __future__ import annotations

import argparse
from pathlib import Path

from encdyn import atomic
from encdyn.errors import UserError


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("ssp", help="export a graph as SSP 1.0, or import an .ssp as a graph",
                              description="SSP 1.0 interoperability (docs/graph.md, 'SSP').")
    sub = p.add_subparsers(dest="ssp_command", required=True, metavar="ACTION")
    e = sub.add_parser("export", help="write GRAPH as an .ssp with its FMUs and parameter values")
    e.add_argument("graph", type=Path)
    e.add_argument("out", type=Path, metavar="OUT.ssp")
    e.set_defaults(func=_export)
    i = sub.add_parser("import", help="write an .ssp as a graph JSON (FMUs into OUT's directory)")
    i.add_argument("ssp", type=Path, metavar="IN.ssp")
    i.add_argument("out", type=Path, metavar="OUT.json")
    i.add_argument("--step", type=float, help="communication step, for an .ssp without EncDyn annotation")
    i.set_defaults(func=_import)


def _export(args: argparse.Namespace) -> int:
    from encdyn.ssp import export_ssp

    atomic.check_target(args.out, "OUT.ssp")  # before the archive is built, not after
    print(f"wrote {export_ssp(args.graph, args.out)}")
    return 0


def _import(args: argparse.Namespace) -> int:
    from encdyn.ssp import import_ssp

    if not args.ssp.is_file():
        raise UserError(f"{args.ssp}: no such file (expected an .ssp archive)")
    atomic.check_target(args.out, "OUT.json")
    if args.step is not None and not args.step > 0:
        raise UserError(f"--step: expected a number > 0, got {args.step}")
    print(f"wrote {import_ssp(args.ssp, args.out, args.step)}")
    return 0
