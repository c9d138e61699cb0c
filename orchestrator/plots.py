"""Figures of one run in the manner of the paper's: each recorded variable over time against its
reference, and phase plots (x against v of a component) against the reference.

The functions return matplotlib Figures made without pyplot, so importing or calling them
chooses no backend (a notebook shows them inline); plot_run writes them as PNG files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from encdyn.figfile import save_png
from encdyn.runner import REF_SUFFIX


def time_series(table: dict[str, np.ndarray], title: str) -> Figure:
    names = [n for n in table if n != "time" and not n.endswith(REF_SUFFIX)]
    fig = Figure(figsize=(8, 1.8 * len(names) + 1))
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)
    t = table["time"]
    for ax, name in zip(axes[:, 0], names, strict=True):
        ax.plot(t, table[name], label="co-simulation", lw=1.2)
        if name + REF_SUFFIX in table:
            ax.plot(t, table[name + REF_SUFFIX], "--", label="reference", lw=1.0)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0, 0].set_title(title)
    axes[0, 0].legend(loc="upper right", fontsize="small")
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def phase_pairs(table: dict[str, np.ndarray]) -> list[tuple[str, str]]:
    """(comp.x, comp.v) for every component with both recorded."""
    comps = {n.rpartition(".")[0] for n in table if n.endswith(".x")}
    return sorted((f"{c}.x", f"{c}.v") for c in comps if f"{c}.v" in table)


def phase(table: dict[str, np.ndarray], x: str, v: str, title: str) -> Figure:
    fig = Figure(figsize=(5, 5))
    ax = fig.subplots()
    ax.plot(table[x], table[v], label="co-simulation", lw=1.2)
    if x + REF_SUFFIX in table and v + REF_SUFFIX in table:
        ax.plot(table[x + REF_SUFFIX], table[v + REF_SUFFIX], "--", label="reference", lw=1.0)
    ax.set_xlabel(x)
    ax.set_ylabel(v)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig


def run_figures(table: dict[str, np.ndarray], title: str) -> dict[str, Figure]:
    """A run's figures by file name: time_series.png and phase_<comp>.png."""
    out = {"time_series.png": time_series(table, title)}
    for x, v in phase_pairs(table):
        comp = x.rpartition(".")[0]
        out[f"phase_{comp}.png"] = phase(table, x, v, f"{title}: {comp}")
    return out


def plot_run(table: dict[str, np.ndarray], title: str, out_dir: Path) -> list[Path]:
    return [save_png(fig, Path(out_dir) / name, dpi=120) for name, fig in run_figures(table, title).items()]
