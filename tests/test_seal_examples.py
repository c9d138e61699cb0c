"""The four lattice examples (examples/{duffing,teleop}_{bfv,ckks}.json) run the same FMUs as the
Dyer examples with only the cipher swapped, at 128-bit security: over a short horizon each passes
its criteria with no overflow, and its trajectory equals the Dyer example's bit for bit (both
decrypt exactly to the same fixed-point values; CKKS's through the grid). The full horizons are
what `encdyn run` runs; they cost minutes on a lattice cipher (README, 'Performance')."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from encdyn.runner import run_graph

# A short horizon, and for teleoperation the operator's force from t = 0 so that it moves.
CASES = {
    "duffing": ("duffing_encrypted.json", 0.05, {}, ("osc.x", "osc.v")),
    "teleop": (
        "teleop_encrypted.json", 0.06, {"local.f_start": 0.0}, ("local.x", "remote.x", "controller.tau_m")
    ),
}


def _graph(repo_root: Path, name: str, stop: float) -> dict:
    examples = repo_root / "examples"
    g = json.loads((examples / name).read_text())
    for comp in g["components"].values():
        comp["fmu"] = str((examples / comp["fmu"]).resolve())
    if "graph" in g["reference"]:
        g["reference"]["graph"] = str(examples / g["reference"]["graph"])
    g["experiment"]["stop"] = stop
    return g


@pytest.mark.parametrize("scheme", ["bfv", "ckks"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_lattice_example_passes_and_equals_dyer(repo_root, built_fmu_dir, built_lib_dir, case, scheme):
    if not (built_lib_dir / f"libcipher_seal-{scheme}.so").exists():
        pytest.skip(f"seal-{scheme} is not built (scripts/setup.sh builds SEAL)")
    dyer_name, stop, overrides, compared = CASES[case]
    lattice = run_graph(_graph(repo_root, f"{case}_{scheme}.json", stop), overrides)
    dyer = run_graph(_graph(repo_root, dyer_name, stop), overrides)
    s = lattice.summary
    assert s["pass"], s["failure"]
    assert s["overflow_events"]["total"] == 0 and s["unclassified_decryptions"] == 0
    assert s["parameters"][f"{'osc' if case == 'duffing' else 'controller'}.lambda"] == 128
    assert dyer.summary["pass"]
    for var in compared:
        assert np.array_equal(lattice.table[var], dyer.table[var]), var
    assert np.ptp(lattice.table[compared[0]]) > 0  # the system moved
