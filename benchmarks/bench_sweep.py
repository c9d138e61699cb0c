"""Sweep throughput: the engine with 1 and 2 workers against a serial loop of `encdyn run`
subprocesses (the baseline, measured in the same run), on the first N points of a sweep spec
(default the Fig. 6 grid); optionally the wall time of the whole spec with 2 workers.

    .venv/bin/python benchmarks/bench_sweep.py [--spec examples/studies/fig6.toml]
        [--points 12] [--repeats 3] [--full]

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
from pathlib import Path

from orchestrator.paths import REPO_ROOT
from orchestrator.sweep import engine, grid
from orchestrator.sweep import spec as specs
from orchestrator.sweep.point import prepared_graph


def serial_loop(spec, points, tmp):
    """One `encdyn run` subprocess per point, on a graph file with the spec's stop time."""
    start = time.perf_counter()
    for i, p in enumerate(points):
        data = engine.payload(spec, p, tmp, {})
        graph = tmp / f"graph-{i}.json"
        graph.write_text(json.dumps(prepared_graph(data)))
        sets = [f"--set={k}={v}" for k, v in data["overrides"].items()]
        algo = ["--algorithm", p.algorithm] if p.algorithm else []
        subprocess.run([sys.executable, "-m", "orchestrator.cli", "run", str(graph), *sets, *algo,
                        "--out", str(tmp / f"run-{i}")], check=False, capture_output=True)
    return time.perf_counter() - start


def engine_run(spec, n, workers, tmp, tag):
    start = time.perf_counter()
    engine.run_sweep(spec, tmp / tag, workers=workers, progress=False, limit=n)
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", type=Path, default=REPO_ROOT / "examples" / "studies" / "fig6.toml")
    ap.add_argument("--points", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--full", action="store_true", help="also time the whole spec with 2 workers")
    args = ap.parse_args()
    spec = specs.load(args.spec)
    points = grid.expand(spec)[: args.points]
    n = len(points)
    serial = "serial `encdyn run` loop"
    times: dict[str, list[float]] = {serial: [], "engine, 1 worker": [], "engine, 2 workers": []}
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as d:
        tmp = Path(d)
        for r in range(args.repeats):
            times[serial].append(serial_loop(spec, points, tmp / f"serial{r}"))
            times["engine, 1 worker"].append(engine_run(spec, n, 1, tmp, f"w1-{r}"))
            times["engine, 2 workers"].append(engine_run(spec, n, 2, tmp, f"w2-{r}"))
        full = engine_run(spec, None, 2, tmp, "full") if args.full else None
    base = statistics.median(times[serial])
    print(f"spec {args.spec.name}, first {n} points, median of {args.repeats} runs")
    print("| mode | median wall (s) | points/min | ratio to serial |\n| --- | --- | --- | --- |")
    for mode, ts in times.items():
        med = statistics.median(ts)
        print(f"| {mode} | {med:.2f} | {60 * n / med:.1f} | {base / med:.2f} |")
    if full is not None:
        total = len(grid.expand(spec))
        print(f"\nwhole {args.spec.name} ({total} points, 2 workers): {full:.1f} s wall")


if __name__ == "__main__":
    main()
