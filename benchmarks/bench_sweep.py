"""Sweep throughput: the engine with 1 and 2 workers against a serial loop of `encdyn run`
subprocesses (the baseline, measured in the same run), on N points spread over a sweep spec's
grid (default the Fig. 6 grid); optionally the wall time of the whole spec with 2 workers.

    .venv/bin/python benchmarks/bench_sweep.py [--spec examples/studies/fig6.toml]
        [--points 40] [--repeats 3] [--full]

Prints the median points per minute of each mode and its ratio to the baseline.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from encdyn.paths import REPO_ROOT
from encdyn.sweep import engine, grid
from encdyn.sweep import spec as specs
from encdyn.sweep.point import task_graph


def serial_loop(spec, points, tmp):
    """One `encdyn run` subprocess per point, on a graph file with the spec's stop time."""
    tmp.mkdir(parents=True)
    start = time.perf_counter()
    for i, p in enumerate(points):
        task = engine.task(spec, p, tmp, {})
        graph = tmp / f"graph-{i}.json"
        graph.write_text(json.dumps(task_graph(task)))
        sets = [f"--set={k}={v}" for k, v in task.overrides.items()]
        algo = ["--algorithm", p.algorithm] if p.algorithm else []
        done = subprocess.run([sys.executable, "-m", "encdyn.cli", "run", str(graph), *sets, *algo,
                               "--out", str(tmp / f"run-{i}")], check=False, capture_output=True, text=True)
        if done.returncode not in (0, 1):  # 0 pass, 1 fail: both are a run; 2 is bad input
            raise RuntimeError(f"encdyn run failed: {done.stderr}")
    return time.perf_counter() - start


def engine_run(spec, workers, tmp, tag, points=None):
    """The engine on `points` (a sub-grid: the spec with those points as [[points]]) or the whole spec."""
    if points is not None:
        variants = tuple(specs.Variant(dict(p.params)) for p in points)
        spec = replace(spec, grid={}, fixed={}, points=variants)
    start = time.perf_counter()
    engine.run_sweep(spec, tmp / tag, workers=workers, progress=False)
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", type=Path, default=REPO_ROOT / "examples" / "studies" / "fig6.toml")
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--full", action="store_true", help="also time the whole spec with 2 workers")
    args = ap.parse_args()
    spec = specs.load(args.spec)
    every = grid.expand(spec)
    stride = max(1, len(every) // args.points)
    points = every[::stride][: args.points]  # spread over the grid: cheap and costly points alike
    n = len(points)
    serial = "serial `encdyn run` loop"
    times: dict[str, list[float]] = {serial: [], "engine, 1 worker": [], "engine, 2 workers": []}
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as d:
        tmp = Path(d)
        for r in range(args.repeats):
            times[serial].append(serial_loop(spec, points, tmp / f"serial{r}"))
            times["engine, 1 worker"].append(engine_run(spec, 1, tmp, f"w1-{r}", points))
            times["engine, 2 workers"].append(engine_run(spec, 2, tmp, f"w2-{r}", points))
        full = engine_run(spec, 2, tmp, "full") if args.full else None
    base = statistics.median(times[serial])
    print(f"spec {args.spec.name}, {n} points spread over the grid, median of {args.repeats} runs")
    print("| mode | median wall (s) | points/min | ratio to serial |\n| --- | --- | --- | --- |")
    for mode, ts in times.items():
        med = statistics.median(ts)
        print(f"| {mode} | {med:.2f} | {60 * n / med:.1f} | {base / med:.2f} |")
    if full is not None:
        total = len(grid.expand(spec))
        print(f"\nwhole {args.spec.name} ({total} points, 2 workers): {full:.1f} s wall")


if __name__ == "__main__":
    main()
