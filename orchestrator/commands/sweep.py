"""`encdyn sweep SPEC`: run a sweep spec's grid, write the results table, plot, predict."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from orchestrator import atomic
from orchestrator.commands.run import check_out_dir
from orchestrator.errors import UserError
from orchestrator.paths import REPO_ROOT
from orchestrator.sweep import engine
from orchestrator.sweep import spec as specs


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "sweep", help="run a parameter sweep (grid over lambda, nu, Delta, Ts, ...) from a spec",
        description="Runs every point of a sweep spec (TOML or JSON, see docs/sweeps.md) in worker "
        "processes, appends each finished point to DIR/results.csv, then writes the figures.",
    )
    p.add_argument("spec", type=Path, help="sweep spec (.toml or .json)")
    p.add_argument("--out", type=Path, help="output directory (default results/sweeps/<name>)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="local worker processes (default: the number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the points on this Dask scheduler")
    p.add_argument("--resume", action="store_true", help="continue DIR/results.csv, skipping finished points")
    p.add_argument("--limit", type=int, metavar="N", help="run only the first N points (in run order)")
    p.add_argument("--no-plot", action="store_true", help="do not write figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)


def default_out(spec: specs.SweepSpec) -> Path:
    return REPO_ROOT / "results" / "sweeps" / spec.name


def _run(args: argparse.Namespace) -> int:
    if args.workers < 1:
        raise UserError(f"--workers: expected an integer >= 1, got {args.workers}")
    if args.limit is not None and args.limit < 1:  # a slice [:-1] would silently drop the last point
        raise UserError(f"--limit: expected an integer >= 1, got {args.limit}")
    spec = specs.load(args.spec)
    out = args.out or default_out(spec)
    check_out_dir(out)

    def started(total: int, skipped: int) -> None:
        where = f"Dask scheduler {args.scheduler}" if args.scheduler else f"{args.workers} local worker(s)"
        print(f"sweep {spec.name}: {total} points, {skipped} already finished, on {where}")

    outcome = engine.run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler,
                               resume=args.resume, progress=not args.quiet and sys.stderr.isatty(),
                               on_start=started,
                               limit=args.limit)
    meta = {
        "spec": str(spec.path), "name": spec.name, "table": engine.TABLE_NAME,
        "points": outcome.total, "skipped": outcome.skipped, "ran": outcome.ran,
        "elapsed_s": round(outcome.elapsed_s, 3), "workers": None if args.scheduler else args.workers,
        "scheduler": args.scheduler, "columns": engine.columns(spec),
    }
    lines = [f"sweep {spec.name}: ran {outcome.ran} point(s) in {outcome.elapsed_s:.1f} s; "
             f"table {outcome.table}"]
    if spec.plots and not args.no_plot:
        from orchestrator import heatmaps

        report = heatmaps.plot_sweep(spec, out)
        meta["figures"] = report.figures
        meta["prediction"] = report.prediction
        lines += report.lines
    atomic.write_text(out / "sweep.json", json.dumps(meta, indent=2) + "\n")  # before any output
    print("\n".join(lines))
    return 0
