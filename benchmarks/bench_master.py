"""Master benchmark (run on demand: .venv/bin/python benchmarks/bench_master.py [--repeats N]).

1. Orchestrator overhead per macro step per component, (macro step - sum of doSteps) / n,
   against the component's own doStep time (ratio), for each example system.
2. The encrypted teleoperation macro step (3 FMUs) at lambda=128, rho'=32 against 60 us.
3. A single-FMU run (DuffingPlain, 2000 steps) against fmpy.simulate_fmu on the same unpacked
   FMU, whole run wall time (ratio).
Every figure is a median over the steps of a run, then over repeated runs, all measured here.
"""

from __future__ import annotations

import argparse
import statistics
import time

import fmpy
import numpy as np

from orchestrator.fmucache import FmuCache
from orchestrator.graph import load_graph
from orchestrator.master import simulate
from orchestrator.paths import REPO_ROOT

EXAMPLES = REPO_ROOT / "examples"
TARGET_US = 60.0


def step_profile(name: str, cache: FmuCache, repeats: int) -> dict[str, float]:
    graph = load_graph(EXAMPLES / f"{name}.json")
    macro, own, overhead = [], [], []
    for _ in range(repeats):
        tr = simulate(graph, cache)
        steps = np.asarray(tr.macro_ns, float)
        comps = np.array([tr.component_ns[n] for n in graph.components], float)
        macro.append(np.median(steps) / 1e3)
        own.append(np.median(comps.mean(axis=0)) / 1e3)
        overhead.append(np.median((steps - comps.sum(axis=0)) / len(graph.components)) / 1e3)
    m, o, over = (statistics.median(x) for x in (macro, own, overhead))
    return {"components": len(graph.components), "macro_us": m, "dostep_us": o, "overhead_us": over,
            "ratio": over / o}


def versus_fmpy(cache: FmuCache, repeats: int) -> tuple[float, float]:
    graph = load_graph(EXAMPLES / "duffing_plain.json")
    comp = graph.components["osc"]
    unzipped = str(cache.unpacked(comp.fmu).unzipdir)
    ours, theirs = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate(graph, cache)
        ours.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        fmpy.simulate_fmu(unzipped, start_time=graph.start, stop_time=graph.stop, output_interval=graph.step,
                          start_values=comp.parameters, output=["x", "v"], fmi_type="CoSimulation")
        theirs.append(time.perf_counter() - t0)
    return statistics.median(ours) * 1e3, statistics.median(theirs) * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    with FmuCache() as cache:
        print("| system | components | macro step (us) | doStep per component (us) | "
              "overhead per component (us) | overhead / doStep |")
        print("| --- | --- | --- | --- | --- | --- |")
        rows = {}
        for name in ("duffing_plain", "duffing_encrypted", "teleop_plain", "teleop_encrypted"):
            r = rows[name] = step_profile(name, cache, args.repeats)
            print(f"| {name} | {r['components']} | {r['macro_us']:.2f} | {r['dostep_us']:.2f} | "
                  f"{r['overhead_us']:.2f} | {r['ratio']:.2f} |")
        tele = rows["teleop_encrypted"]["macro_us"]
        print(f"\nencrypted teleoperation macro step (lambda=128, rho'=32): {tele:.1f} us median, "
              f"target {TARGET_US:.0f} us: {tele / TARGET_US:.2f} x target "
              f"({'met' if tele <= TARGET_US else 'missed'})")
        ours, theirs = versus_fmpy(cache, args.repeats)
        print(f"DuffingPlain 2000 steps: encdyn master {ours:.1f} ms, fmpy.simulate_fmu {theirs:.1f} ms, "
              f"ratio {ours / theirs:.2f}")


if __name__ == "__main__":
    main()
