"""Figures of docs/reproduction.md drawn from its tables (docs/data/) rather than by a sweep: Fig. 7's
error against Ts over the whole run and over the forced phase, with the arms' final positions."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from encdyn.figfile import save_png
from encdyn.reproduction.data import forced_until
from encdyn.reproduction.measure import num, study_rows

# (function, graph stem, algorithm, label, line width) of the plaintext loops of Fig. 7, eqs (8)-(9);
# the monolithic loop drawn wide, so that a loop lying on it (Gauss-Seidel) stays visible
LOOPS = (("run_model_point", "teleop_plain", "jacobi", "monolithic loop", 4.0),
         ("", "teleop_plain", "jacobi", "co-simulation, Jacobi", 1.5),
         ("", "teleop_plain", "gauss-seidel", "co-simulation, Gauss-Seidel", 1.5))


def fig7_forced(data: Path, figures: Path) -> Path | None:
    """docs/figures/fig7-forced.png: per loop, the L2 error against Ts over the whole run (solid) and
    over the forced phase (dashed), and the local arm's final position against the reference's."""
    rows = study_rows(data, "fig7")
    if rows is None:
        return None
    fig = Figure(figsize=(7.5, 7.0))
    ax, bx = fig.subplots(2, 1, sharex=True)
    ref = None
    for function, graph, algorithm, label, lw in LOOPS:
        mine = sorted((r for r in rows if r["function"] == function and Path(r["graph"]).stem == graph
                       and r["algorithm"] == algorithm and r.get("controller.seedSignDefect") != "true"
                       and r.get("error_forced_l2_percent")), key=lambda r: num(r["controller.Ts"]))
        ts = [1000 * num(r["controller.Ts"]) for r in mine]
        line, = ax.plot(ts, [num(r["error_l2_percent"]) for r in mine], "-o", ms=3, lw=lw, alpha=0.8,
                        label=f"{label}: whole run")
        ax.plot(ts, [num(r["error_forced_l2_percent"]) for r in mine], "--", lw=lw, alpha=0.8,
                color=line.get_color(), label=f"{label}: t <= {forced_until():g} s")
        keep = [r for r in mine if num(r["error_l2_percent"]) < 100]  # a diverged run has no rest position
        bx.plot([1000 * num(r["controller.Ts"]) for r in keep], [num(r["local.x_end"]) for r in keep], "-o",
                ms=3, lw=lw, alpha=0.8, color=line.get_color(), label=label)
        ref = ref if ref is not None or not mine else num(mine[0]["local.x_end_ref"])
    ax.axhline(10, color="grey", lw=0.8, ls=":", label="tolerance 10 %")
    ax.set_yscale("log")
    ax.set_ylim(0.1, 1000)
    ax.set_ylabel("L2 error against the 1 ms monolithic loop (%)")
    ax.legend(fontsize=7)
    if ref is not None:
        bx.axhline(ref, color="grey", lw=0.8, ls=":", label="reference (1 ms monolithic)")
    bx.set_ylabel("final local position xm (m)")
    bx.set_xlabel("step size Ts (ms)")
    bx.legend(fontsize=7)
    ax.set_title("Fig. 7: error over the whole run and over the forced phase; where the arms stop",
                 fontsize=10)
    fig.tight_layout()
    figures.mkdir(parents=True, exist_ok=True)
    return save_png(fig, figures / "fig7-forced.png", dpi=110)
