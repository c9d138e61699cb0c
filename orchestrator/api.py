"""The Python interface of EncDyn (docs/api.md), exported at the top of the package: load and
run a graph on either engine, sweep a spec, evaluate eq. (1), inspect an FMU, draw figures.

Each function is the one the command line uses underneath. None writes a file unless it is
given a place to write (a sweep's output directory, save_figures); bad input is a UserError
with the same one-line message the command line prints."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # numpy, matplotlib and FMPy are imported when a function is called
    from matplotlib.figure import Figure

    from encdyn.bound import Bound
    from encdyn.runner import RunResult
    from encdyn.sweep.engine import SweepOutcome
    from encdyn.sweep.row import Row
    from encdyn.sweep.spec import SweepSpec


def load_spec(spec: SweepSpec | Path | str) -> SweepSpec:
    """A sweep spec (TOML or JSON, docs/sweeps.md), validated; a SweepSpec is returned as is."""
    from encdyn.sweep import spec as specs

    return spec if isinstance(spec, specs.SweepSpec) else specs.load(Path(spec))


def run_sweep(spec: SweepSpec | Path | str, out_dir: Path | str, workers: int | None = None,
              limit: int | None = None, resume: bool = False, scheduler: str | None = None,
              progress: bool = False) -> SweepOutcome:
    """Run a sweep into out_dir (results.csv, sweep.json; the figures are sweep_figures'):
    `workers` local processes (default: one per core) or a Dask `scheduler` address; the first
    `limit` points only; with `resume`, the points out_dir has finished are not run again."""
    from encdyn import paths
    from encdyn.sweep import engine

    paths.check_out_dir(Path(out_dir), (engine.TABLE_NAME, engine.META_NAME))
    return engine.run_sweep(load_spec(spec), Path(out_dir), workers=workers, scheduler=scheduler,
                            resume=resume, progress=progress, limit=limit)


def sweep_rows(spec: SweepSpec | Path | str, out_dir: Path | str) -> list[Row]:
    """The finished rows of a sweep's results table, in the spec's order (each a dict of the
    table's columns with typed views: row.passed, row.kind, row.number(column))."""
    from encdyn.sweep.engine import finished_rows

    return finished_rows(load_spec(spec), Path(out_dir))


def sweep_figures(spec: SweepSpec | Path | str, out_dir: Path | str,
                  predict: bool = True) -> dict[str, Figure]:
    """The figures of a (finished or partial) sweep as its spec's [plot] tables ask, by file
    name; with `predict`, the maps that ask for it show the prediction (one plaintext run)."""
    from encdyn import heatmaps
    from encdyn.sweep.engine import finished_rows
    from encdyn.sweep.labels import column_labels
    from encdyn.sweep.predict import analyse

    s = load_spec(spec)
    rows = finished_rows(s, Path(out_dir))
    predictor = analyse(s, rows).predictor if predict else None
    return heatmaps.sweep_figures(s, rows, Path(out_dir), predictor, column_labels(s)).figures


def run_figures(result: RunResult, title: str | None = None) -> dict[str, Figure]:
    """The figures of one run (encdyn.run_graph's result) by file name: every recorded variable
    over time against its reference, and a phase plot per component with x and v."""
    from encdyn.plots import run_figures as figures

    return figures(result.table, title or result.graph.name)


def save_figures(figures: dict[str, Figure], folder: Path | str) -> list[Path]:
    """Write figures (by file name) as PNG files into folder, each atomically."""
    from encdyn.figfile import save_png

    Path(folder).mkdir(parents=True, exist_ok=True)
    return [save_png(fig, Path(folder) / name, dpi=120, bbox_inches="tight") for name, fig in figures.items()]


def eq1_bound(lam: int, nu: int, degree: int, terms: int) -> Bound:
    """Eq. (1) of the paper for a key (lambda, nu = rho' - rho) and a polynomial of this degree
    and number of terms: L, R, their minimum M (log2 fields too), and a note on R <= 0."""
    from encdyn.bound import bound

    return bound(lam, nu, degree, terms)


def inspect_fmu(fmu: Path | str) -> dict[str, Any]:
    """What `encdyn inspect FMU --json` prints: the model, its capabilities, every variable
    (causality, type, start value, unit, description) and its ciphertext variables."""
    from encdyn.commands.inspect import fmu_info

    return fmu_info(Path(fmu))
