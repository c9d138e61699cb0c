"""Figures of a sweep: pass/fail maps coloured by failure kind, with the predicted boundary
(eq. (1), encdyn.sweep.predict), the paper's empirical lines and security-level contours;
error and cycle-time maps. PNGs kept small (< 300 KB).

This module only draws: the rows come from the results table (encdyn.sweep.engine.finished_rows),
the predictor from the analysis (encdyn.sweep.predict.analyse), and what a drawing cannot do is
raised, not hidden. sweep_figures returns matplotlib Figures (made without pyplot, so no backend
is chosen or changed: a notebook shows them inline); plot_sweep writes them as PNG files."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from encdyn.figfile import save_png
from encdyn.sweep.predict import METHODS, PointPredictor, predict_row, wants_prediction
from encdyn.sweep.row import NOT_RUN, Row, matches, number, same
from encdyn.sweep.spec import PlotSpec, SweepSpec

# Cell categories: pass, the failure kinds of summary.json, then the engine's own.
KINDS = ("pass", "plaintext_overflow", "noise_overflow", "error_above_tolerance",
         "cycle_time_above_tolerance", "nothing_compared", "fmu_error", "crash", "timeout", "error")
COLOURS = ("#4caf50", "#ff9800", "#d32f2f", "#7b1fa2", "#1976d2", "#00838f", "#616161", "#212121", "#9e9e9e",
           "#bdbdbd")
LABELS = ("pass", "plaintext overflow (L side)", "noise overflow (R side)", "error above tolerance",
          "cycle time above tolerance", "nothing compared", "FMU error", "worker crash", "timeout",
          "point error")
DPI = 90
STYLES = ("-", "--", "-.", ":")  # lines that coincide stay visible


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
    figures: list[str] = field(default_factory=list)  # the files written
    lines: list[str] = field(default_factory=list)


@dataclass
class Drawing:
    figures: dict[str, Figure] = field(default_factory=dict)  # by file name, e.g. "fig6-passfail.png"
    lines: list[str] = field(default_factory=list)  # what could not be drawn, and why


def _cell_kind(rows: list[Row]) -> str:
    """A cell passes only if every repeat passed; else the first failure kind among them (for
    an overflow, the kind that came first: summary.json's overflow_first)."""
    for r in rows:
        if not r.passed:
            return r.kind if r.kind in KINDS else "error"
    return "pass"


def _axis_kind(name: str) -> str:
    return name.rpartition(".")[2]


def _nu_of(name: str, value: float, row: Row) -> float:
    """nu of a row whose axis is nu itself or rho' (nu = rho' - rho, rho from the row or 1)."""
    if _axis_kind(name) == "nu":
        return value
    comp = name.rpartition(".")[0]
    return value - number(row.get(f"{comp}.rho", "1") or "1")


def sweep_figures(spec: SweepSpec, rows: list[Row], sweep_dir: Path | None = None,
                  predictor: PointPredictor | None = None,
                  axis_labels: dict[str, str] | None = None) -> Drawing:
    """The figures of a finished (or partial) sweep's rows as the spec's [plot] tables ask, the
    predicted boundary on the maps that ask for one when a predictor is given. Series plots read
    the saved series of `sweep_dir` (none without it). `axis_labels` (encdyn.sweep.labels) name
    the columns the spec's labels leave unnamed."""
    out = Drawing()
    if not rows:
        out.lines.append("no finished points to plot")
        return out
    for given in spec.plots:
        plot = _with_labels(given, axis_labels or {})
        chosen = [r for r in rows if matches(r, plot.where)]
        name = f"{spec.name}-{plot.name}.png"
        if plot.kind == "map":
            out.figures.update(_maps(spec, plot, chosen, predictor if wants_prediction(plot) else None))
        elif plot.kind == "curve":
            out.figures[name] = _curve(spec, plot, chosen)
        else:
            series = _series(spec, plot, chosen, Path(sweep_dir) / "series" if sweep_dir else None)
            if series is None:
                out.lines.append(f"plot {plot.name}: no saved series (set save_series = true)")
            else:
                out.figures[name] = series
    return out


def plot_sweep(spec: SweepSpec, rows: list[Row], sweep_dir: Path, predictor: PointPredictor | None = None,
               axis_labels: dict[str, str] | None = None) -> PlotReport:
    """Write the figures of sweep_figures into sweep_dir/figures/; returns what was written."""
    drawing = sweep_figures(spec, rows, sweep_dir, predictor, axis_labels)
    report = PlotReport(lines=list(drawing.lines))
    fig_dir = Path(sweep_dir) / "figures"
    if drawing.figures:
        fig_dir.mkdir(parents=True, exist_ok=True)
    for name, fig in drawing.figures.items():
        report.figures.append(str(save_png(fig, fig_dir / name, dpi=DPI, bbox_inches="tight")))
    report.lines += [f"figure {f}" for f in report.figures]
    return report


def _maps(spec: SweepSpec, plot: PlotSpec, rows: list[Row],
          predictor: PointPredictor | None) -> dict[str, Figure]:
    out: dict[str, Figure | None] = {}
    for label, frows in _facets(spec, plot, rows).items():
        stem = spec.name + (f"-{label}" if label else "")
        grid = _Grid(plot, frows)
        out[f"{stem}-passfail.png"] = _passfail(spec, grid, predictor)
        if spec.replicate is not None:
            out[f"{stem}-passprob.png"] = _pass_probability(spec, grid, stem)
        out[f"{stem}-error.png"] = _value_map(grid, "error_l2_percent", "L2 error (%)", stem, log=True)
        out[f"{stem}-tau.png"] = _value_map(grid, "tau_median_us", "median cycle time τ (µs)", stem)
    return {name: fig for name, fig in out.items() if fig is not None}


def _shown(axis: str, row: dict[str, str]) -> str:
    value = row.get(axis, "")
    if axis == "function":  # the default point function runs the co-simulation
        return value or "run_point"
    return Path(value).stem if axis == "graph" else value


def _varying(spec: SweepSpec, rows: list[Row], skip: tuple[str, ...]) -> list[str]:
    """The axes that take more than one value among these rows (the others say nothing)."""
    return [a for a in spec.axes if a not in skip and a != "repeat" and len({r.get(a) for r in rows}) > 1]


def legend_label(axes: list[str], row: dict[str, str], labels: dict[str, str]) -> str:
    """The legend label of a row: its values on these axes, where the spec's labels name a value
    (or a combination, which wins over its parts) in words; empty values say nothing."""
    left, parts = list(axes), []
    for key, text in sorted(labels.items(), key=lambda kv: -kv[0].count("=")):
        cols = [_column_of(term, row) for term in key.split(", ")] if "=" in key else [None]
        if None in cols or not set(cols) & set(left):
            continue
        parts.append((min(axes.index(c) for c in cols if c in left), text))
        left = [a for a in left if a not in cols]
    parts += [(axes.index(a), f"{a.rpartition('.')[2]}={_shown(a, row)}") for a in left if _shown(a, row)]
    return ", ".join(text for _, text in sorted(parts) if text)


def _column_of(term: str, row: dict[str, str]) -> str | None:
    """The column a 'column=value' term names (full or short name) if the row has that value."""
    col, _, value = term.partition("=")
    return next((c for c in dict.fromkeys([*row, "function"])
                 if col in (c, c.rpartition(".")[2]) and same(_shown(c, row), value)), None)


def _with_labels(plot: PlotSpec, axis_labels: dict[str, str]) -> PlotSpec:
    """The plot with an axis label for each column its labels leave unnamed (full or short name)."""
    extra = {c: text for c, text in axis_labels.items()
             if c not in plot.labels and c.rpartition(".")[2] not in plot.labels}
    return replace(plot, labels={**plot.labels, **extra}) if extra else plot


def _axis_label(plot: PlotSpec, column: str) -> str:
    return plot.labels.get(column) or plot.labels.get(column.rpartition(".")[2]) or column


def _verdict(row: Row) -> str:
    kind = _cell_kind([row])
    return "pass" if kind == "pass" else f"fail: {LABELS[KINDS.index(kind)]}"


def _legend_below(ax: Any, handles: list[Any], offset: float) -> None:
    """The legend under the axes (off the data), in two columns when the labels are short."""
    wide = max(len(h.get_label()) for h in handles) > 45
    ax.legend(handles=handles, fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, offset),
              ncol=1 if wide else 2, frameon=False)


def _curve(spec: SweepSpec, plot: PlotSpec, rows: list[Row]) -> Figure:
    lines: dict[str, list[tuple[float, float, bool]]] = {}
    axes = _varying(spec, rows, (plot.x,))
    for r in rows:
        lines.setdefault(legend_label(axes, r, plot.labels), []).append(
            (r.number(plot.x), r.number(plot.y), r.passed))
    fig = Figure(figsize=(7.5, 4.8))
    ax = fig.subplots()
    for i, (label, pts) in enumerate(lines.items()):
        pts.sort(key=lambda p: p[0])
        (line,) = ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=3, lw=1.2,
                          ls=STYLES[i % len(STYLES)], label=label or _axis_label(plot, plot.y))
        failed = [p for p in pts if not p[2]]
        ax.plot([p[0] for p in failed], [p[1] for p in failed], ls="none", marker="x", ms=7,
                color=line.get_color())
    ax.set_xlabel(_axis_label(plot, plot.x))
    ax.set_ylabel(_axis_label(plot, plot.y))
    ax.set_xscale("log" if plot.log_x else "linear")
    ax.set_yscale("log" if plot.log_y else "linear")
    ax.grid(alpha=0.3)
    failed = [Line2D([], [], ls="none", marker="x", ms=7, color="black", label="failed run")]
    _legend_below(ax, ax.get_legend_handles_labels()[0] + failed * any(not r.passed for r in rows),
                  -0.14)
    ax.set_title(plot.title or f"{spec.name}: {plot.y} against {plot.x}", fontsize=10)
    fig.tight_layout()
    return fig


def _series(spec: SweepSpec, plot: PlotSpec, rows: list[Row], series_dir: Path | None) -> Figure | None:
    """The saved series of these rows (None when none was saved)."""
    from encdyn.results import read_table

    files = [(r, series_dir / f"{r['id']}.csv") for r in rows] if series_dir else []
    runs = [(r, read_table(f)) for r, f in files if f.is_file()]
    if not runs:
        return None
    n = len(plot.vars)
    shown = _varying(spec, [r for r, _ in runs], ())
    fig = Figure(figsize=(10, 2.8 * n))
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)
    for ax, var in zip(axes[:, 0], plot.vars, strict=True):
        ref = next((t for _, t in runs if f"{var}:ref" in t), None)
        if ref is not None:
            ax.plot(ref["time"], ref[f"{var}:ref"], color="black", lw=2.2, alpha=0.35, label="reference")
        for i, (r, t) in enumerate(runs):  # a run keeps its colour and style in every panel
            if var in t:
                ax.plot(t["time"], t[var], lw=1.1, color=f"C{i % 10}", ls=STYLES[i % len(STYLES)],
                        label=f"{legend_label(shown, r, plot.labels)} ({_verdict(r)})")
        ax.set_ylabel(_axis_label(plot, var))
        ax.grid(alpha=0.3)
        arrays = [t[var] for _, t in runs if var in t] + ([ref[f"{var}:ref"]] if ref else [])
        low, high = _robust_limits(arrays)
        ax.set_ylim(low, high)
    _legend_below(axes[-1, 0], axes[0, 0].get_legend_handles_labels()[0], -0.25)
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].set_title(plot.title or f"{spec.name}: trajectories", fontsize=10)
    fig.tight_layout()
    return fig


def _robust_limits(arrays: list[np.ndarray]) -> tuple[float, float]:
    """Axis limits from the reference-like runs: a diverging run must not flatten the others."""
    spans = [(float(np.nanmin(a)), float(np.nanmax(a))) for a in arrays if np.isfinite(a).any()]
    low, high = np.median([s[0] for s in spans]), np.median([s[1] for s in spans])
    pad = 0.25 * (high - low or 1.0)
    return low - pad, high + pad


def _facets(spec: SweepSpec, plot: PlotSpec, rows: list[Row]) -> dict[str, list[Row]]:
    """One figure per combination of the varying columns other than x, y and repeat."""
    others = [a for a in spec.axes if a not in (plot.x, plot.y, "repeat")]
    out: dict[str, list[Row]] = {}
    for r in rows:
        label = "_".join(f"{a.rpartition('.')[2]}{_shown(a, r)}" for a in others)
        out.setdefault(label, []).append(r)
    return out


class _Grid:
    def __init__(self, plot: PlotSpec, rows: list[Row]) -> None:
        self.plot = plot
        self.xs = sorted({r.number(plot.x) for r in rows})
        self.ys = sorted({r.number(plot.y) for r in rows})
        self.cells: dict[tuple[float, float], list[Row]] = {}
        for r in rows:
            self.cells.setdefault((r.number(plot.x), r.number(plot.y)), []).append(r)

    def array(self, fn: Callable[[list[Row]], float]) -> np.ndarray:
        a = np.full((len(self.ys), len(self.xs)), np.nan)
        for (x, y), rows in self.cells.items():
            a[self.ys.index(y), self.xs.index(x)] = fn(rows)
        return a

    def axes(self, ax: Any) -> None:
        rotation = 90 if len(self.xs) > 12 else 0
        ax.set_xticks(range(len(self.xs)), [f"{v:g}" for v in self.xs], rotation=rotation)
        ax.set_yticks(range(len(self.ys)), [f"{v:g}" for v in self.ys])
        ax.set_xlabel(_axis_label(self.plot, self.plot.x))
        ax.set_ylabel(_axis_label(self.plot, self.plot.y))

    def coord(self, values: list[float], v: np.ndarray) -> np.ndarray:
        """Data values -> cell-index coordinates (linear interpolation between cell centres)."""
        return np.interp(v, values, np.arange(len(values)), left=np.nan, right=np.nan)


def _passfail(spec: SweepSpec, grid: _Grid, predictor: PointPredictor | None) -> Figure:
    plot = grid.plot
    kinds = grid.array(lambda rows: KINDS.index(_cell_kind(rows)))
    fig = Figure(figsize=(7.5, 5.2))
    ax = fig.subplots()
    cmap = ListedColormap(COLOURS)
    norm = BoundaryNorm(np.arange(len(KINDS) + 1) - 0.5, len(KINDS))
    ax.imshow(kinds, origin="lower", cmap=cmap, norm=norm, aspect="auto", interpolation="nearest")
    grid.axes(ax)
    present = sorted({int(k) for k in kinds[np.isfinite(kinds)]})
    handles = [Patch(color=COLOURS[k], label=LABELS[k]) for k in present]
    if spec.replicate is not None:
        handles += _mark_single_draws(ax, grid, spec.replicate.seeds, spec.replicate.first)
    _overlay_prediction(grid, predictor, ax, handles)
    _overlay_lines(spec, grid, ax, handles)
    _overlay_security(grid, ax, handles)
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(plot.title or f"{spec.name}: pass/fail by failure kind", fontsize=10)
    fig.tight_layout()
    return fig


def single_draw_cells(cells: dict[tuple[float, float], list[Row]], seeds: int) -> list[tuple[float, float]]:
    """The cells that ran fewer than the full count of seeds (off the edge): their colour on the
    pass-probability map is one draw, not a probability, so the map marks them."""
    return sorted(k for k, rows in cells.items() if len(rows) < seeds)


def _mark_single_draws(ax: Any, grid: _Grid, seeds: int, first: int) -> list[Any]:
    """A dot on each cell that ran fewer than `seeds` seeds; its legend handle, or none."""
    few = [(grid.xs.index(x), grid.ys.index(y)) for x, y in single_draw_cells(grid.cells, seeds)]
    if not few:
        return []
    return [ax.scatter(*zip(*few, strict=True), s=6, c="black", marker="o",
                       label=f"{first} seed(s) only (off the edge): one draw, not a probability")]


def _pass_probability(spec: SweepSpec, grid: _Grid, stem: str) -> Figure:
    """The pass fraction of each cell over its seeds; cells whose seeds disagree show k/n."""
    assert spec.replicate is not None
    frac = grid.array(lambda rows: sum(r.passed for r in rows) / len(rows))
    fig = Figure(figsize=(7.5, 5.2))
    ax = fig.subplots()
    im = ax.imshow(frac, origin="lower", cmap="RdYlGn", vmin=0, vmax=1, aspect="auto",
                   interpolation="nearest")
    fig.colorbar(im, ax=ax, label="pass fraction over the cell's seeds")
    for (x, y), rows in grid.cells.items():
        k = sum(r.passed for r in rows)
        if 0 < k < len(rows):
            ax.text(grid.xs.index(x), grid.ys.index(y), f"{k}/{len(rows)}", ha="center", va="center",
                    fontsize=5.5)
    rep = spec.replicate
    marks = _mark_single_draws(ax, grid, rep.seeds, rep.first)
    if marks:
        ax.legend(handles=marks, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    grid.axes(ax)
    ax.set_title(f"{stem}: pass probability ({rep.seeds} seeds at the edge, {rep.first} elsewhere)",
                 fontsize=10)
    fig.tight_layout()
    return fig


STYLE_OF_METHOD = {"eq1": "--", "bounds": ":"}  # the predicted boundaries' line styles
MARK_OF_METHOD = {"eq1": "x", "bounds": "+"}  # and the marks of the cells where they are wrong


def _predicted(predictor: PointPredictor, rows: list[Row], method: str) -> bool | None:
    pred = predict_row(predictor, rows[0], method)
    return None if pred is None else pred.passed


def _disagrees(predictor: PointPredictor, rows: list[Row], method: str) -> bool:
    """The method predicts the cell otherwise than its runs that reached a verdict came out."""
    judged = [r for r in rows if r.failure not in NOT_RUN]
    pred = _predicted(predictor, rows, method)
    return bool(judged) and pred is not None and pred != all(r.passed for r in judged)


def _overlay_prediction(grid: _Grid, predictor: PointPredictor | None, ax: Any, handles: list[Any]) -> None:
    """Each method's predicted boundary, in the legend when one is drawn, and a mark on each
    cell where the method disagrees with the runs, in the legend when there is one."""
    if predictor is None:
        return
    for method, label in METHODS.items():
        pred = grid.array(lambda rows, m=method: math.nan if (p := _predicted(predictor, rows, m)) is None
                          else float(p))
        style = STYLE_OF_METHOD[method]
        if min(pred.shape) >= 2 and np.isfinite(pred).any() and 0 < np.nanmax(pred) and np.nanmin(pred) < 1:
            ax.contour(np.arange(len(grid.xs)), np.arange(len(grid.ys)), pred, levels=[0.5],
                       colors="black", linewidths=2.0, linestyles=style)
            handles.append(Line2D([], [], color="black", lw=2, ls=style, label=f"predicted, {label}"))
        wrong = [k for k, rows in grid.cells.items() if _disagrees(predictor, rows, method)]
        if wrong:
            mark = MARK_OF_METHOD[method]
            ax.scatter([grid.xs.index(x) for x, _ in wrong], [grid.ys.index(y) for _, y in wrong], s=70,
                       marker=mark, c="black", linewidths=1.5)
            handles.append(Line2D([], [], ls="none", marker=mark, ms=8, color="black",
                                  label=f"predicted otherwise, {label}"))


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
        handles.append(Line2D([], [], color="grey", lw=1.6, ls=styles[i % len(styles)],
                                  label=f"paper: {name}"))


def _overlay_security(grid: _Grid, ax: Any, handles: list[Any]) -> None:
    sec = grid.array(lambda rows: rows[0].number("security_bits"))
    if min(sec.shape) < 2 or np.isfinite(sec).sum() < 4 or np.nanmax(sec) - np.nanmin(sec) < 1:
        return
    levels = np.unique(np.round(np.linspace(np.nanmin(sec), np.nanmax(sec), 6)[1:-1]))
    cs = ax.contour(np.arange(len(grid.xs)), np.arange(len(grid.ys)), sec, levels=levels,
                    colors="#0d47a1", linewidths=1.0, linestyles="-.")
    ax.clabel(cs, fmt=lambda v: f"{v:.0f} bit", fontsize=8, colors="black")
    handles.append(Line2D([], [], color="#0d47a1", lw=1.0, ls="-.",
                              label="security level (bits, encdyn.security)"))


def _value_map(grid: _Grid, column: str, label: str, stem: str, log: bool = False) -> Figure | None:
    values = grid.array(lambda rows: float(np.nanmedian([r.number(column) for r in rows]))
                        if any(r.get(column) for r in rows) else math.nan)
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return None
    fig = Figure(figsize=(6.5, 4.8))
    ax = fig.subplots()
    shown = np.log10(np.clip(values, 1e-6, None)) if log else values
    im = ax.imshow(shown, origin="lower", aspect="auto", cmap="viridis", interpolation="nearest")
    fig.colorbar(im, ax=ax, label=f"log10 {label}" if log else label)
    grid.axes(ax)
    ax.set_title(f"{stem}: {label}", fontsize=10)  # which study, when shown beside the others
    fig.tight_layout()
    return fig
