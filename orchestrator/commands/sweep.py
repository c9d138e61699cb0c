"""`encdyn sweep SPEC`: run a sweep spec's grid, write the results table, plot, predict.

The engine (tqdm, numpy, lxml) is imported in the handler: parsing the command line costs only
argparse."""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from encdyn import atomic, paths
from encdyn.errors import UserError
from encdyn.paths import REPO_ROOT
from encdyn.sweep import spec as specs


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
    from encdyn.sweep.engine import META_NAME, TABLE_NAME

    paths.check_out_dir(out, (TABLE_NAME, META_NAME), dirs=("series",))
    if spec.plots and not args.no_plot:
        paths.check_figures(out, spec.name)

    def started(total: int, skipped: int, wave: int) -> None:
        where = f"Dask scheduler {args.scheduler}" if args.scheduler else f"{args.workers} local worker(s)"
        rep = spec.replicate
        if wave == 0 or rep is None:
            seeds = "" if rep is None else "seed 1" if rep.first == 1 else f"seeds 1-{rep.first}"
            first = (f" ({seeds} of every cell; the edge cells' other seeds follow)"
                     if rep and rep.first < rep.seeds else "")
            print(f"sweep {spec.name}: {total} points{first}, {skipped} already finished, on {where}")
        else:  # seed replication's second wave ([replicate], docs/sweeps.md)
            print(f"sweep {spec.name}: the {total // rep.seeds} edge cells over seeds 1-{rep.seeds}: "
                  f"{total} points, {skipped} already finished")

    with _locked(out):  # a second sweep on this --out is refused while this one runs
        lines = run_and_draw(spec, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                             progress=not args.quiet and sys.stderr.isatty(), on_start=started,
                             limit=args.limit, plot=not args.no_plot)
    print("\n".join(lines))
    return 0


def run_and_draw(spec: specs.SweepSpec, out: Path, plot: bool = True, **run: Any) -> list[str]:
    """Run the sweep (the engine writes the table and sweep.json), then draw its figures unless
    told not to; returns the lines that report both."""
    from encdyn.sweep import engine

    outcome = engine.run_sweep(spec, out, **run)
    lines = [f"sweep {spec.name}: ran {outcome.ran} point(s) in {outcome.elapsed_s:.1f} s; "
             f"table {outcome.table}", *outcome.analysis.lines]
    if spec.plots and plot:
        from encdyn import heatmaps
        from encdyn.sweep.labels import column_labels

        report = heatmaps.plot_sweep(spec, engine.finished_rows(spec, out), out, outcome.analysis.predictor,
                                     column_labels(spec))
        engine.record(out, figures=report.figures)
        lines += report.lines
    return lines


LOCK_NAME = ".lock"


@contextlib.contextmanager
def _locked(out: Path) -> Iterator[None]:
    """Hold DIR/.lock for the block; a DIR made only for it (the sweep was refused before any
    point) is removed again."""
    made = not out.exists()
    f = _lock(out)
    try:
        yield
    finally:
        if made and [p.name for p in out.iterdir()] == [LOCK_NAME]:
            (out / LOCK_NAME).unlink()
            out.rmdir()
        f.close()


def _lock(out: Path) -> IO[str]:
    """An exclusive lock on DIR/.lock (flock: released however the holder ends), holding the
    holder's pid; a second sweep, resumed or not, is a UserError naming the holder."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / LOCK_NAME
    atomic.check_target(path, "--out")
    f = open(path, "a+", encoding="utf-8")  # held for the whole sweep, closed by _locked
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.seek(0)
        holder = f.read(100).strip() or "a process that wrote no pid"
        f.close()
        raise UserError(f"--out {out}: another sweep is running there ({path} is held by {holder}); "
                        "wait for it to end, or use another --out") from None
    f.seek(0)
    f.truncate()
    f.write(f"pid {os.getpid()}\n")
    f.flush()
    return f
