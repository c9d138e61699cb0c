"""Time per doStep of every native FMU at its default parameters, under FMPy and in a C loop
(build/bin/fmu_driver over the extracted binary), and the share of the encrypted FMUs' time spent
in the cipher library.

    .venv/bin/python benchmarks/bench_fmus.py [--steps N]

Baselines measured in the same run: each encrypted FMU against its plaintext twin (the time
beyond the twin's is the cipher library's: encoding, ciphertext arithmetic, decryption) and
against itself with cipher=plain (the part due to encryption proper rather than fixed-point
bookkeeping). Medians over the steps; the FMPy column includes FMPy's ctypes call overhead.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
from fmu_helpers import ENCRYPTED, MODELS, PLAIN_TWIN  # noqa: E402

from encdyn.paths import fmu_dir, lib_dir  # noqa: E402

SEED = {"seed": 1}
# Inputs held for the whole run, so the plants keep moving (an arm at rest sticks and its step costs
# next to nothing; the remote arm's wall is moved out of reach for that) and the controllers see
# nonzero signals.
SIGNALS = {"xm": 0.1, "vm": 0.2, "am": 0.5, "xs": 0.05, "vs": 0.1, "as": 0.3}
INPUTS = {
    "TeleopLocalPlant": {"tau": 1.0},
    "TeleopRemotePlant": {"tau": 1.0, "x_wall": 1e3},
    "TeleopControllerPlain": SIGNALS,
    "TeleopControllerEncrypted": SIGNALS,
}


def fmpy_median_us(unzipdir: str, steps: int, params: dict[str, object]) -> float:
    md = read_model_description(unzipdir)
    vrs = {v.name: v for v in md.modelVariables}
    h = float(md.defaultExperiment.stepSize)
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="bench",
    )
    fmu.instantiate()
    for name, value in params.items():
        v = vrs[name]
        {"Integer": fmu.setInteger, "String": fmu.setString, "Real": fmu.setReal}[v.type](
            [v.valueReference], [value]
        )
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    times = []
    for k in range(steps):
        t0 = time.perf_counter_ns()
        fmu.doStep(k * h, h)
        times.append((time.perf_counter_ns() - t0) / 1e3)
    fmu.terminate()
    fmu.freeInstance()
    return statistics.median(times)


def c_median_us(unzipdir: str, steps: int, params: dict[str, object]) -> float:
    md = read_model_description(unzipdir)
    vrs = {v.name: v for v in md.modelVariables}
    lib = Path(unzipdir, "binaries", "linux64", f"{md.coSimulation.modelIdentifier}.so")
    cmd = [
        str(lib_dir().parent / "bin" / "fmu_driver"),
        str(lib),
        md.guid,
        "--steps",
        str(steps),
        "--h",
        md.defaultExperiment.stepSize,
    ]
    for name, value in params.items():
        kind = {"Integer": "--int", "String": "--string", "Real": "--real"}[vrs[name].type]
        cmd += [kind, f"{vrs[name].valueReference}={value}"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return float(json.loads(out)["median_us"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="doSteps per measurement (default 2000)")
    args = parser.parse_args()
    dirs = {m: extract(str(fmu_dir() / f"{m}.fmu")) for m in MODELS}
    rows = {}
    for m in MODELS:
        params = {**(SEED if m in ENCRYPTED else {}), **INPUTS.get(m, {})}
        rows[m] = {
            "fmpy": fmpy_median_us(dirs[m], args.steps, params),
            "c": c_median_us(dirs[m], args.steps, params),
        }
        if m in PLAIN_TWIN:
            rows[m]["c_plain_backend"] = c_median_us(dirs[m], args.steps, {**params, "cipher": "plain"})
    print(f"Median time per doStep at the default parameters ({args.steps} steps each; µs)\n")
    print("| FMU | FMPy | C loop | FMPy / C | C vs plaintext twin | in cipher library | encryption share |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for m, r in rows.items():
        cells = [m, f"{r['fmpy']:.2f}", f"{r['c']:.2f}", f"{r['fmpy'] / r['c']:.1f}"]
        if m in PLAIN_TWIN:
            twin = rows[PLAIN_TWIN[m]]["c"]
            cells += [
                f"{r['c'] / twin:.0f}x",
                f"{1 - twin / r['c']:.1%}",
                f"{1 - r['c_plain_backend'] / r['c']:.1%}",
            ]
        else:
            cells += ["", "", ""]
        print("| " + " | ".join(cells) + " |")
    print(
        "\n'in cipher library': 1 - t(plaintext twin) / t(encrypted), both in the C loop; 'encryption share':"
        " 1 - t(cipher=plain) / t(cipher=dyer), the part a non-encrypting fixed-point backend does not pay."
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
