"""Seed replication's cost: the whole seed-replicated Fig. 6 map (seed 1 everywhere, 20 seeds
at the edge cells) against the single-seed map, both with 2 workers, in the same run.

    .venv/bin/python benchmarks/bench_replicate.py [--spec examples/studies/fig6.toml]
        [--workers 2] [--keep DIR]

Prints each wall time, the points each ran and the ratio replicated / single. --keep DIR keeps
the replicated sweep's directory (its results.csv is the study's table).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from encdyn.paths import REPO_ROOT
from encdyn.sweep import engine
from encdyn.sweep import spec as specs


def timed(spec: specs.SweepSpec, out: Path, workers: int) -> tuple[float, int]:
    start = time.perf_counter()
    outcome = engine.run_sweep(spec, out, workers=workers, progress=False)
    return time.perf_counter() - start, outcome.ran


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", type=Path, default=REPO_ROOT / "examples" / "studies" / "fig6.toml")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--keep", type=Path, help="keep the replicated sweep's directory here")
    args = ap.parse_args()
    spec = specs.load(args.spec)
    if spec.replicate is None:
        raise SystemExit(f"{args.spec}: no [replicate] table")
    single = replace(spec, replicate=None)  # the graph's own seed (1): the single-seed map
    with tempfile.TemporaryDirectory() as tmp:
        t_single, n_single = timed(single, Path(tmp) / "single", args.workers)
        t_rep, n_rep = timed(spec, Path(tmp) / "replicated", args.workers)
        if args.keep:
            shutil.copytree(Path(tmp) / "replicated", args.keep, dirs_exist_ok=True)
    rep = spec.replicate
    print(f"{spec.name}, {args.workers} workers")
    print(f"single-seed map:        {t_single:8.1f} s  {n_single} points")
    print(f"replicated ({rep.first} seed(s), {rep.seeds} at the edge): {t_rep:8.1f} s  {n_rep} points")
    print(f"ratio replicated / single: {t_rep / t_single:.2f} (points: {n_rep / n_single:.2f})")


if __name__ == "__main__":
    main()
