"""`encdyn reproduce`: run the paper's studies (optionally) and write docs/reproduction.md."""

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
        description="Reads results/studies/<fig>/ (from `encdyn sweep examples/studies/<fig>.toml --out "
        "results/studies/<fig>`), or runs the missing studies first with --run, and writes the "
        "document with its figures.",
    )
    p.add_argument("--run", action="store_true", help="run the studies whose results are missing")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="workers for --run")
    p.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "reproduction.md")
    p.add_argument("--figures", type=Path, default=REPO_ROOT / "docs" / "figures")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from encdyn.reproduction import (
        document as reproduce,  # numpy and the engine: not for parsing the command line
    )
    from encdyn.reproduction.claims import CLAIMS, STUDIES
    from encdyn.sweep.engine import META_NAME

    if args.workers < 1:
        raise UserError(f"--workers: expected an integer >= 1, got {args.workers}")
    if args.run:
        for study in STUDIES:
            out = reproduce.RESULTS / study
            if not (out / META_NAME).is_file():
                spec = specs.load(REPO_ROOT / "examples" / "studies" / f"{study}.toml")
                paths.check_out_dir(out, (META_NAME,))
                print("\n".join(run_and_draw(spec, out, workers=args.workers, resume=True,
                                             progress=sys.stderr.isatty())))
    if not any((reproduce.RESULTS / study / "results.csv").is_file() for study in STUDIES):
        raise UserError(f"{reproduce.RESULTS}: no study results (run `encdyn reproduce --run`, or the "
                        f"studies one by one); {args.out} is left as it is")
    missing = reproduce.generate(args.out, args.figures)
    done = len(CLAIMS) - len(missing)
    print(f"wrote {args.out} ({done} of {len(CLAIMS)} claims evaluated)")
    for m in missing:
        print(f"  not reproduced yet: {m}")
    return 0
