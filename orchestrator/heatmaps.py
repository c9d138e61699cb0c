"""Figures of a sweep: pass/fail maps coloured by failure kind, with the predicted boundary
(eq. (1), orchestrator.predict), the paper's empirical lines and security-level contours;
error and cycle-time maps. matplotlib with the Agg backend; PNGs kept small (< 300 KB)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.patches import Patch

from orchestrator.sweep import engine, table
from orchestrator.sweep.spec import PlotSpec, SweepSpec

# Cell categories: pass, the failure kinds of summary.json, then the engine's own.
KINDS = ("pass", "plaintext_overflow", "noise_overflow", "error_above_tolerance",
         "cycle_time_above_tolerance", "fmu_error", "crash", "timeout", "error")
COLOURS = ("#4caf50", "#ff9800", "#d32f2f", "#7b1fa2", "#1976d2", "#616161", "#212121", "#9e9e9e", "#bdbdbd")
LABELS = ("pass", "plaintext overflow (L side)", "noise overflow (R side)", "error above tolerance",
          "cycle time above tolerance", "FMU error", "worker crash", "timeout", "point error")
DPI = 90


def empirical_lines(degree: int | None) -> dict[str, Callable[[np.ndarray], np.ndarray]]:
    """The paper's lines, as lambda as a function of nu."""
    lines: dict[str, Callable[[np.ndarray], np.ndarray]] = {
        "lambda=6nu": lambda nu: 6 * nu,  # Duffing, Fig. 6
        "lambda=4nu": lambda nu: 4 * nu,  # teleoperation, Fig. 8
    }
    if degree:
        lines["nu=lambda/(2d)"] = lambda nu: 2 * degree * nu  # fails above (Sec. IV summary)
        lines["nu=lambda/(3d)"] = lambda nu: 3 * degree * nu  # R dominates below
    return lines


@dataclass
class PlotReport:
    figures: list[str] = field(default_factory=list)
    prediction: dict[str, Any] | None = None
    lines: list[str] = field(default_factory=list)


def _num(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def _cell_kind(rows: list[dict[str, str]]) -> str:
    """A cell passes only if every repeat passed; else the first failure kind among them."""
    for r in rows:
        if r["pass"] != "true":
            return r["failure"] if r["failure"] in KINDS else "error"
    return "pass"


def _axis_kind(name: str) -> str:
    return name.rpartition(".")[2]


def _nu_of(name: str, value: float, row: dict[str, str]) -> float:
    """nu of a row whose axis is nu itself or rho' (nu = rho' - rho, rho from the row or 1)."""
    if _axis_kind(name) == "nu":
        return value
    comp = name.rpartition(".")[0]
    return value - _num(row.get(f"{comp}.rho", "1") or "1")


def plot_sweep(spec: SweepSpec, out_dir: Path, predictor: Any = None) -> PlotReport:
    """Write the figures of a finished (or partial) sweep; returns what was written."""
    assert spec.plot is not None
    rows = table.read(Path(out_dir) / engine.TABLE_NAME)
    report = PlotReport()
    if not rows:
        report.lines.append("no finished points to plot")
        return report
    if predictor is None and spec.plot.x and _wants_prediction(spec.plot):
        predictor = _build_predictor(spec, report)
    fig_dir = Path(out_dir) / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    facets = _facets(spec, rows)
    pairs: list[tuple[bool, bool]] = []
    for label, frows in facets.items():
        stem = spec.name + (f"-{label}" if label else "")
        grid = _Grid(spec.plot, frows)
        pairs += _passfail(spec, grid, predictor, fig_dir / f"{stem}-passfail.png", report)
        _value_map(grid, "error_l2_percent", "L2 error (%)", fig_dir / f"{stem}-error.png", report, log=True)
        _value_map(grid, "tau_median_us", "median cycle time τ (µs)", fig_dir / f"{stem}-tau.png", report)
    if predictor is not None:
        from orchestrator.predict import agreement

        share = agreement(pairs)
        report.prediction = {"agreement": share, "points": len(pairs), "sources": predictor.sources}
        if share is not None:
            report.lines.append(f"prediction (eq. (1)) agrees with the measurement on {share:.0%} "
                                f"of {len(pairs)} grid points")
    report.lines += [f"figure {f}" for f in report.figures]
    return report


def _wants_prediction(plot: PlotSpec) -> bool:
    return {_axis_kind(plot.x), _axis_kind(plot.y)} & {"lambda", "nu", "rhoPrime", "resolution"} != set()


def _build_predictor(spec: SweepSpec, report: PlotReport) -> Any:
    from orchestrator import predict

    try:
        p = predict.build(spec.graph[-1])
    except Exception as exc:  # a prediction is an extra: the measured map is still drawn
        report.lines.append(f"no prediction: {type(exc).__name__}: {exc}")
        return None
    if not p.components:
        report.lines.append("no prediction: no encrypted component with a known polynomial")
        return None
    for name, text in p.sources.items():
        report.lines.append(f"prediction for {name}: {text}")
    return p


def _facets(spec: SweepSpec, rows: list[dict[str, str]]) -> dict[str, list[dict[str, str]]]:
    """One figure per combination of the varying columns other than x, y and repeat."""
    plot = spec.plot
    assert plot is not None
    others = [a for a in spec.axes if a not in (plot.x, plot.y, "repeat")]
    out: dict[str, list[dict[str, str]]] = {}
    for r in rows:
        label = "_".join(f"{a.rpartition('.')[2]}{Path(r.get(a, '')).stem}" for a in others)
        out.setdefault(label, []).append(r)
    return out


class _Grid:
    def __init__(self, plot: PlotSpec, rows: list[dict[str, str]]) -> None:
        self.plot = plot
        self.xs = sorted({_num(r[plot.x]) for r in rows})
        self.ys = sorted({_num(r[plot.y]) for r in rows})
        self.cells: dict[tuple[float, float], list[dict[str, str]]] = {}
        for r in rows:
            self.cells.setdefault((_num(r[plot.x]), _num(r[plot.y])), []).append(r)

    def array(self, fn: Callable[[list[dict[str, str]]], float]) -> np.ndarray:
        a = np.full((len(self.ys), len(self.xs)), np.nan)
        for (x, y), rows in self.cells.items():
            a[self.ys.index(y), self.xs.index(x)] = fn(rows)
        return a

    def axes(self, ax: Any) -> None:
        rotation = 90 if len(self.xs) > 12 else 0
        ax.set_xticks(range(len(self.xs)), [f"{v:g}" for v in self.xs], rotation=rotation)
        ax.set_yticks(range(len(self.ys)), [f"{v:g}" for v in self.ys])
        ax.set_xlabel(self.plot.x)
        ax.set_ylabel(self.plot.y)

    def coord(self, values: list[float], v: np.ndarray) -> np.ndarray:
        """Data values -> cell-index coordinates (linear interpolation between cell centres)."""
        return np.interp(v, values, np.arange(len(values)), left=np.nan, right=np.nan)


def _passfail(spec: SweepSpec, grid: _Grid, predictor: Any, path: Path,
              report: PlotReport) -> list[tuple[bool, bool]]:
    plot = grid.plot
    kinds = grid.array(lambda rows: KINDS.index(_cell_kind(rows)))
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    cmap = ListedColormap(COLOURS)
    norm = BoundaryNorm(np.arange(len(KINDS) + 1) - 0.5, len(KINDS))
    ax.imshow(kinds, origin="lower", cmap=cmap, norm=norm, aspect="auto", interpolation="nearest")
    grid.axes(ax)
    present = sorted({int(k) for k in kinds[np.isfinite(kinds)]})
    handles = [Patch(color=COLOURS[k], label=LABELS[k]) for k in present]
    pairs = _overlay_prediction(grid, predictor, ax, handles)
    _overlay_lines(spec, grid, ax, handles)
    _overlay_security(grid, ax)
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(plot.title or f"{spec.name}: pass/fail by failure kind", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    report.figures.append(str(path))
    return pairs


def _overlay_prediction(grid: _Grid, predictor: Any, ax: Any, handles: list[Any]) -> list[tuple[bool, bool]]:
    if predictor is None:
        return []
    pairs: list[tuple[bool, bool]] = []

    def predicted(rows: list[dict[str, str]]) -> float:
        r = rows[0]
        params = {k: _num(v) if k.count(".") == 1 and _num(v) == _num(v) else v for k, v in r.items()}
        pred = predictor.predict(params)
        if pred is None:
            return math.nan
        for row in rows:
            if row["failure"] not in ("crash", "timeout", "error", "fmu_error"):
                pairs.append((pred.passed, row["pass"] == "true"))
        return 1.0 if pred.passed else 0.0

    pred = grid.array(predicted)
    if np.isfinite(pred).any() and 0 < np.nanmax(pred) and np.nanmin(pred) < 1:
        ax.contour(np.arange(len(grid.xs)), np.arange(len(grid.ys)), pred, levels=[0.5],
                   colors="black", linewidths=2.0, linestyles="--")
    handles.append(plt.Line2D([], [], color="black", lw=2, ls="--", label="predicted boundary, eq. (1)"))
    return pairs


def _overlay_lines(spec: SweepSpec, grid: _Grid, ax: Any, handles: list[Any]) -> None:
    plot = grid.plot
    kx, ky = _axis_kind(plot.x), _axis_kind(plot.y)
    if {kx, ky} - {"nu", "rhoPrime", "lambda"} or kx == ky:
        return
    nu_axis = plot.x if kx != "lambda" else plot.y
    any_row = next(iter(grid.cells.values()))[0]
    nu_vals = grid.xs if nu_axis == plot.x else grid.ys
    nus = np.linspace(min(nu_vals), max(nu_vals), 200)
    styles = ("-", "-.", ":", (0, (5, 1)))
    lines = empirical_lines(plot.degree)
    for i, name in enumerate(plot.lines):
        if name not in lines:
            continue
        nu_true = np.array([_nu_of(nu_axis, v, any_row) for v in nus])
        lam = lines[name](nu_true)
        cx = grid.coord(grid.xs, nus if nu_axis == plot.x else lam)
        cy = grid.coord(grid.ys, lam if nu_axis == plot.x else nus)
        ax.plot(cx, cy, color="white", lw=1.6, ls=styles[i % len(styles)])
        handles.append(plt.Line2D([], [], color="grey", lw=1.6, ls=styles[i % len(styles)],
                                  label=f"paper: {name}"))


def _overlay_security(grid: _Grid, ax: Any) -> None:
    sec = grid.array(lambda rows: _num(rows[0].get("security_bits", "")))
    if np.isfinite(sec).sum() < 4 or np.nanmax(sec) - np.nanmin(sec) < 1:
        return
    levels = np.unique(np.round(np.linspace(np.nanmin(sec), np.nanmax(sec), 6)[1:-1]))
    cs = ax.contour(np.arange(len(grid.xs)), np.arange(len(grid.ys)), sec, levels=levels,
                    colors="#00bcd4", linewidths=0.9)
    ax.clabel(cs, fmt=lambda v: f"{v:.0f} bit", fontsize=7)


def _value_map(grid: _Grid, column: str, label: str, path: Path, report: PlotReport,
               log: bool = False) -> None:
    values = grid.array(lambda rows: float(np.nanmedian([_num(r.get(column, "")) for r in rows]))
                        if any(r.get(column) for r in rows) else math.nan)
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    shown = np.log10(np.clip(values, 1e-6, None)) if log else values
    im = ax.imshow(shown, origin="lower", aspect="auto", cmap="viridis", interpolation="nearest")
    fig.colorbar(im, ax=ax, label=f"log10 {label}" if log else label)
    grid.axes(ax)
    ax.set_title(label, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    report.figures.append(str(path))
