"""`encdyn reproduce`: write docs/reproduction.md from the committed tables in docs/data/, or first
run the paper's studies and write those tables (--studies)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from encdyn import paths
from encdyn.commands.sweep import run_and_draw
from encdyn.errors import UserError
from encdyn.paths import REPO_ROOT
from encdyn.sweep import spec as specs


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "reproduce", help="write docs/reproduction.md: the paper's claims beside EncDyn's results",
        description="Reads the studies' tables in docs/data/ and writes the document. With --studies it "
        "first runs the studies whose results are missing in results/studies/<fig>/ (`encdyn sweep "
        "examples/studies/<fig>.toml --out results/studies/<fig>`), writes docs/data/ from their results "
        "and copies and draws the figures.",
    )
    p.add_argument("--studies", action="store_true",
                   help="run the missing studies and write docs/data/ and the figures from their results")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="workers for --studies")
    p.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "reproduction.md")
    p.add_argument("--figures", type=Path, default=REPO_ROOT / "docs" / "figures")
    p.add_argument("--data", type=Path, default=REPO_ROOT / "docs" / "data", help="the studies' tables")
    p.set_defaults(func=_run)


def _studies(args: argparse.Namespace) -> None:
    from encdyn.reproduction import data, document, figures
    from encdyn.reproduction.claims import STUDIES
    from encdyn.sweep.engine import META_NAME

    for study in STUDIES:
        out = document.RESULTS / study
        if not (out / META_NAME).is_file():
            spec = specs.load(REPO_ROOT / "examples" / "studies" / f"{study}.toml")
            paths.check_out_dir(out, (META_NAME,))
            print("\n".join(run_and_draw(spec, out, workers=args.workers, resume=True,
                                         progress=sys.stderr.isatty())))
    written = data.export(document.RESULTS, args.data)
    if not written:
        raise UserError(f"{document.RESULTS}: no study results; {args.data} is left as it is")
    document.copy_figures(document.RESULTS, args.figures)
    figures.fig7_forced(args.data, args.figures)
    print(f"wrote {len(written)} tables in {args.data}")


def _run(args: argparse.Namespace) -> int:
    if args.workers < 1:
        raise UserError(f"--workers: expected an integer >= 1, got {args.workers}")
    if args.studies:
        _studies(args)
    from encdyn.reproduction import document  # numpy and the engine: not for parsing the command line
    from encdyn.reproduction.claims import CLAIMS, STUDIES

    if not any((args.data / f"{study}.csv").is_file() for study in STUDIES):
        raise UserError(f"{args.data}: no study tables (run `encdyn reproduce --studies`); {args.out} is "
                        "left as it is")
    missing = document.generate(args.out, args.figures, args.data)
    print(f"wrote {args.out} ({len(CLAIMS) - len(missing)} of {len(CLAIMS)} claims evaluated)")
    for m in missing:
        print(f"  not reproduced yet: {m}")
    return 0
