"""`encdyn plot DIR`: redraw the figures of a sweep directory (also from a partial sweep)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from encdyn import limits, paths
from encdyn.errors import UserError
from encdyn.sweep import spec as specs


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "plot", help="redraw a sweep's figures (maps, curves, series) without running it",
        description="Reads DIR/results.csv and the spec named in DIR/sweep.json (or --spec) and "
        "writes DIR/figures/*.png as the spec's [plot] tables ask: pass/fail by failure kind with "
        "the prediction of eq. (1), the paper's lines and security contours, error and cycle-time "
        "maps; curves; saved time series. Legends and axes use the spec's labels (docs/sweeps.md).",
    )
    p.add_argument("dir", type=Path, help="a sweep output directory")
    p.add_argument("--spec", type=Path, help="the sweep spec (default: the one in DIR/sweep.json)")
    p.set_defaults(func=_run)


def spec_of(out_dir: Path, given: Path | None) -> specs.SweepSpec:
    if given is not None:
        return specs.load(given)
    meta_path = out_dir / "sweep.json"
    if not meta_path.is_file():
        raise UserError(f"{meta_path}: not found (expected a sweep directory, or pass --spec)")
    try:
        meta = json.loads(limits.text_file(meta_path, "a sweep's sweep.json"))
        return specs.load(Path(meta["spec"]))
    except (json.JSONDecodeError, KeyError, TypeError):
        raise UserError(f"{meta_path}: expected a JSON object with key 'spec'") from None


def _run(args: argparse.Namespace) -> int:
    from encdyn.sweep.engine import TABLE_NAME, finished_rows, record

    if not (args.dir / TABLE_NAME).is_file():
        raise UserError(f"{args.dir / TABLE_NAME}: not found (expected a sweep output directory)")
    spec = spec_of(args.dir, args.spec)
    if not spec.plots:
        raise UserError(f"{spec.path}: key 'plot': expected a [plot] table (or [[plot]] tables) to draw")
    paths.check_figures(args.dir, spec.name, "DIR")
    from encdyn import heatmaps  # matplotlib: after the checks, which need none of it
    from encdyn.sweep.labels import column_labels
    from encdyn.sweep.predict import analyse

    rows = finished_rows(spec, args.dir)
    analysis = analyse(spec, rows)
    report = heatmaps.plot_sweep(spec, rows, args.dir, analysis.predictor, column_labels(spec))
    record(args.dir, figures=report.figures, prediction=analysis.prediction)  # keep sweep.json current
    for line in [*analysis.lines, *report.lines]:
        print(line)
    return 0
