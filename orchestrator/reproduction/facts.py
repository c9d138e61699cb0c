"""What docs/reproduction.md compares against, apart from the result tables: the paper's numbers,
the facts measured from the seed authors' code, and the model facts (each FMU's model.json, each
study's spec and graph). Every number of the document comes from here or from a results table."""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path
from typing import Any

from encdyn.paths import REPO_ROOT
from encdyn.sweep import spec as specs

STUDY_DIR = REPO_ROOT / "examples" / "studies"
MODEL_DIR = REPO_ROOT / "native_fmus"

# The paper's numbers (the claims the studies test).
PAPER: dict[str, Any] = {
    "fig5_error_percent": 6.93,
    "fig6_smallest": (192, 32),  # (lambda, nu)
    "fig6_ratio": 6,  # lambda ~ 6 nu
    "fig7_monolithic_s": 0.020,
    "fig7_cosim_s": 0.005,
    "fig7_delay_steps": 4,
    "fig7_encrypted_s": (0.004, 0.020),  # works, fails
    "fig7_rate_hz": 200,
    "fig8_smallest": (125, 31),
    "fig8_ratio": 4,
    "fig8_lower_percent": 33,
    "fig9_switch_nu": 36,
    "fig9_lambda": 256,
}

# Measured from the seed authors' implementation (their DLL_Generation/Duffing/Dyer.cpp;
# DuffingEncrypted's seedProfile computes its step): its table of primes (kappa and p) starts at
# 31 bits; its 31-bit prime, the one a nu = 31 run gets; Ts encoded at scale 2 in the velocity
# update (v decrypted at scale 4) and at scale 1 in the position update (x at scale 2); decoding
# through a 32-bit int (static_cast<int> of a Boost 1.78 cpp_int, which saturates).
SEED: dict[str, Any] = {"prime_floor_bits": 31, "prime_31": 1239222013, "ts_scale": 2, "ts_x_scale": 1,
                        "v_scale": 4, "x_scale": 2, "decode_bits": 32}
# Measured from their teleoperation controller (DLL_Generation/Teleoperation_System/Dyer.cpp,
# FMU/Teleoperation_System/tele_input.py; TeleopControllerEncrypted's seedProfile): every factor
# at scale 1 and both forces decoded at scale 2 through a 32-bit int; the mass gains formed as
# Enc(m) + Enc(-mms), so 7 monomials per force; the same table of primes; its FMU run at
# bit_length = 128, rho = 1, rho_ = 32, delta = 0.01, 4 s, output every 5 ms. Its gains and masses
# are in binary Simulink files and were not read.
SEED_TELEOP: dict[str, Any] = {"tau_scale": 2, "terms": 7, "prime_floor_bits": 31, "decode_bits": 32,
                               "key": (128, 1, 32), "resolution": 0.01, "step_s": 0.005, "stop_s": 4.0}


@cache
def spec(study: str) -> specs.SweepSpec:
    return specs.load(STUDY_DIR / f"{study}.toml")


@cache
def model(name: str) -> dict[str, Any]:
    return json.loads((MODEL_DIR / name / "model.json").read_text())


def outputs(name: str) -> dict[str, dict[str, Any]]:
    """An FMU's encryptedOutputs annotation by output name (degree, scale, terms)."""
    return {o["name"]: o for o in model(name).get("encryptedOutputs", [])}


@cache
def graph(path: Path) -> dict[str, Any]:
    return json.loads(Path(path).read_text())


def component(path: Path, comp: str) -> tuple[str, dict[str, Any]]:
    """(model name, parameter values) of a graph's component: the FMU's defaults under the
    graph's values."""
    c = graph(path)["components"][comp]
    name = Path(c["fmu"]).stem
    defaults = {v["name"]: v.get("start") for v in model(name)["variables"] if v["causality"] == "parameter"}
    return name, {**defaults, **model(name).get("cipher", {}), **c.get("parameters", {})}


def study_params(study: str, comp: str, graph_index: int = 0) -> tuple[str, dict[str, Any]]:
    """A study's component: its base graph's values with the spec's [fixed] on top."""
    s = spec(study)
    name, params = component(s.graph[graph_index], comp)
    params.update({k.partition(".")[2]: v for k, v in s.fixed.items() if k.partition(".")[0] == comp})
    return name, params


def encoded(value: float, resolution: float, scale: int = 1) -> int:
    """round(value / resolution^scale), ties away from zero (the cipher library's encoding)."""
    z = value / resolution**scale
    return int(math.copysign(math.floor(abs(z) + 0.5), z))
