"""Master benchmark (run on demand: .venv/bin/python benchmarks/bench_master.py [--repeats N]).

1. Orchestrator overhead per macro step per component, (macro step - sum of doSteps) / n,
   against the component's own doStep time (ratio), for each example system.
2. The encrypted teleoperation macro step (3 FMUs) at lambda=128, rho'=32 against 60 us.
3. A single-FMU run (DuffingPlain, 2000 steps) against fmpy.simulate_fmu on the same unpacked
   FMU, whole run wall time (ratio).
4. The split systems (docs/split.md): the teleop_split macro step against teleop_encrypted's,
   measured in alternation here (target: at most 1.5x), and each split system's ciphertext bytes
   per macro step, FMI 2.0 limb arrays and FMI 3.0 Binary values (measured), against the floor:
   the ciphertexts that must cross per step (the signals; the gains cross once, at
   initialization) x the serialized size of one, 4 (4 + ceil(bits(N)/32)) bytes, header and
   value as cipher_ct_serialize makes them (target: 1.15x).
5. With --lattice STEPS instead: the four SEAL examples at 128 bits (examples/*_bfv.json,
   *_ckks.json), their median macro step over the first STEPS steps against the sample time.
Every figure is a median over the steps of a run, then over repeated runs, all measured here.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import fmpy
import numpy as np

from encdyn.fmucache import FmuCache
from encdyn.graph import load_graph
from encdyn.master import simulate
from encdyn.paths import REPO_ROOT

EXAMPLES = REPO_ROOT / "examples"
TARGET_US = 60.0
SPLIT_TARGET = 1.5  # teleop_split / teleop_encrypted macro step
BYTES_TARGET = 1.15  # wire bytes / the floor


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


# The SEAL examples against their sample times (the real-time question of issue 20).
LATTICE = {"teleop_bfv": 4.0, "teleop_ckks": 4.0, "duffing_bfv": 10.0, "duffing_ckks": 10.0}


def lattice_step_ms(name: str, cache: FmuCache, steps: int) -> tuple[float, float]:
    """Median macro step (ms, wall clock) of the first `steps` steps of a SEAL example (a full run
    takes minutes), and this process's CPU time per step (ms, key generation included), which a
    loaded machine inflates far less; the operator's force from t = 0 so that the teleoperation
    torques are not zero."""
    g = json.loads((EXAMPLES / f"{name}.json").read_text())
    for comp in g["components"].values():
        comp["fmu"] = str((EXAMPLES / comp["fmu"]).resolve())
    g["experiment"]["stop"] = steps * g["experiment"]["step"]
    g.pop("reference")  # only the timing is measured here
    overrides = {"local.f_start": 0.0} if "local" in g["components"] else None
    cpu = time.process_time()
    tr = simulate(load_graph(g, overrides), cache)
    cpu_ms = (time.process_time() - cpu) * 1e3 / steps
    return float(np.median(np.asarray(tr.macro_ns, float))) / 1e6, cpu_ms


def split_versus_monolithic(cache: FmuCache, repeats: int) -> dict[str, tuple[float, float]]:
    """{"split", "mono"}: median macro step and sum of the median doSteps (us) of teleop_split
    and teleop_encrypted, their runs alternating."""
    split, mono = load_graph(EXAMPLES / "teleop_split.json"), load_graph(EXAMPLES / "teleop_encrypted.json")
    runs: dict[str, list[tuple[float, float]]] = {"split": [], "mono": []}
    for _ in range(repeats):
        for key, graph in (("split", split), ("mono", mono)):
            tr = simulate(graph, cache)
            own = sum(float(np.median(ns)) for ns in tr.component_ns.values())
            runs[key].append((float(np.median(tr.macro_ns)) / 1e3, own / 1e3))
    return {k: (statistics.median([m for m, _ in v]), statistics.median([o for _, o in v]))
            for k, v in runs.items()}


def bytes_versus_floor(name: str, cache: FmuCache) -> tuple[float, int]:
    """(bytes per macro step on the wire, the floor): the floor counts each ciphertext crossing
    in a step as the serialized size of a fresh one, header and ceil(bits(N)/32) value limbs, N
    read from the evaluator's public file. A Binary graph's bytes are measured by a run."""
    from encdyn.audit import PUBLIC_FILE, evaluator_of
    from encdyn.cipher import Context
    from encdyn.limbs import HEADER_LIMBS

    graph = load_graph(EXAMPLES / f"{name}.json")
    comp = graph.components[evaluator_of(graph, None)]
    with Context.from_key_file(comp.parameters[PUBLIC_FILE], want="public") as ctx:
        n_bytes = 4 * (HEADER_LIMBS + -(-ctx.key_bits("N") // 32))
    crossing = [c for c in graph.connections if (c.limbs or c.binary) and not c.initial]
    if any(c.binary for c in crossing):
        tr = simulate(graph, cache)
        assert tr.binary_bytes is not None
        return tr.binary_bytes / len(tr.macro_ns), len(crossing) * n_bytes
    return graph.ciphertext_bytes_per_step(), len(crossing) * n_bytes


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
    ap.add_argument("--lattice", type=int, default=0, metavar="STEPS",
                    help="only the four SEAL examples, over their first STEPS macro steps")
    args = ap.parse_args()
    if args.lattice:
        with FmuCache() as cache:
            print("| system (128 bits) | macro step (ms) | CPU per step (ms) | sample time (ms) "
                  "| CPU per step / sample time |")
            print("| --- | --- | --- | --- | --- |")
            for name, sample in LATTICE.items():
                ms, cpu = lattice_step_ms(name, cache, args.lattice)
                print(f"| {name} | {ms:.1f} | {cpu:.1f} | {sample:.0f} | {cpu / sample:.1f} |")
        return
    with FmuCache() as cache:
        print("| system | components | macro step (us) | doStep per component (us) | "
              "overhead per component (us) | overhead / doStep |")
        print("| --- | --- | --- | --- | --- | --- |")
        rows = {}
        systems = ("duffing_plain", "duffing_encrypted", "duffing_split", "duffing_split_fmi3",
                   "teleop_plain", "teleop_encrypted", "teleop_split", "teleop_split_fmi3")
        for name in systems:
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
        r = split_versus_monolithic(cache, args.repeats)
        (split, split_own), (mono, mono_own) = r["split"], r["mono"]
        met = "met" if split / mono <= SPLIT_TARGET else "missed"
        print(f"\nteleop_split macro step {split:.1f} us, teleop_encrypted {mono:.1f} us (same run): "
              f"ratio {split / mono:.2f}, target {SPLIT_TARGET} ({met}); the doSteps alone "
              f"{split_own:.1f} us (5 FMUs) and {mono_own:.1f} us (3 FMUs), ratio {split_own / mono_own:.2f}")
        print("| split system | ciphertext bytes per macro step | floor | ratio |")
        print("| --- | --- | --- | --- |")
        for name in ("teleop_split", "teleop_split_fmi3", "duffing_split", "duffing_split_fmi3"):
            wire, floor = bytes_versus_floor(name, cache)
            print(f"| {name} | {wire:.1f} | {floor} | {wire / floor:.3f} "
                  f"({'met' if wire / floor <= BYTES_TARGET else 'missed'} {BYTES_TARGET}) |")


if __name__ == "__main__":
    main()
