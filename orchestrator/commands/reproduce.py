"""`encdyn reproduce`: run the paper's studies (optionally) and write docs/reproduction.md."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from orchestrator import reproduce
from orchestrator.errors import UserError
from orchestrator.paths import REPO_ROOT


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
    if args.run:
        from orchestrator.cli import main

        for study in reproduce.STUDIES:
            out = reproduce.RESULTS / study
            if not (out / "sweep.json").is_file():
                spec = REPO_ROOT / "examples" / "studies" / f"{study}.toml"
                rc = main(["sweep", str(spec), "--out", str(out), "--workers", str(args.workers), "--resume"])
                if rc != 0:
                    return rc
    if not any((reproduce.RESULTS / study / "results.csv").is_file() for study in reproduce.STUDIES):
        raise UserError(f"{reproduce.RESULTS}: no study results (run `encdyn reproduce --run`, or the "
                        f"studies one by one); {args.out} is left as it is")
    missing = reproduce.generate(args.out, args.figures)
    done = len(reproduce.CLAIMS) - len(missing)
    print(f"wrote {args.out} ({done} of {len(reproduce.CLAIMS)} claims evaluated)")
    for m in missing:
        print(f"  not reproduced yet: {m}")
    return 0
