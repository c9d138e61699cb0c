"""The native FMUs by name, for the FMU tests and benchmarks/bench_fmus.py, read from the models'
own model.json files: a model added to native_fmus/ is in both without being listed anywhere."""

from __future__ import annotations

import json
from pathlib import Path

_MODELS = Path(__file__).resolve().parents[1] / "native_fmus"
_DESCRIPTIONS = {p.parent.name: json.loads(p.read_text()) for p in sorted(_MODELS.glob("*/model.json"))}

# The split-key FMUs (key holders and keyless evaluators, model.json "split"): they need a key file
# and a peer to step, so test_fmu_split.py checks them rather than the tests over MODELS.
SPLIT_MODELS = [name for name, d in _DESCRIPTIONS.items() if "split" in d]
SPLIT_EVALUATORS = [name for name, d in _DESCRIPTIONS.items() if d.get("split") == "evaluator"]
_ALONE = {name: d for name, d in _DESCRIPTIONS.items() if "split" not in d}

# Each encrypted FMU and the plaintext model whose equations it computes in ciphertext.
PLAIN_TWIN = {name: d["plainTwin"] for name, d in _ALONE.items() if "plainTwin" in d}
ENCRYPTED = frozenset(name for name, d in _ALONE.items() if "cipher" in d)
# Each plaintext model comes before its encrypted twin (the benchmark compares against the twin).
MODELS = sorted(_ALONE, key=lambda n: (PLAIN_TWIN.get(n, n), n in ENCRYPTED))


def model_json(name: str) -> str:
    return f"native_fmus/{name}/model.json"


def held_inputs(name: str) -> dict[str, float]:
    """Inputs held at values that exercise every term of a model (model.json tests.heldInputs):
    a controller whose inputs stay at 0 leaves terms at zero that the annotation counts."""
    return dict(_DESCRIPTIONS[name].get("tests", {}).get("heldInputs", {}))


def leak_run(name: str) -> tuple[str, int, dict[str, object]]:
    """(model, life cycles, parameters) of its valgrind run (model.json tests.leakRun): by default
    1,000 cycles, an encrypted model on the plain backend (the FMU's own context and buffer
    handling without key generation each time)."""
    run = _DESCRIPTIONS[name].get("tests", {}).get("leakRun", {})
    default = {"cipher": "plain"} if name in ENCRYPTED else {}
    return name, int(run.get("cycles", 1000)), dict(run.get("parameters", default))


# and the lattice backends, whose ciphertexts are SEAL objects behind the same ABI (N = 4096; two
# cycles: the driver reports timings instead of the cycle count for one)
SEAL_LEAK_RUNS = [
    ("TeleopControllerEncrypted", 2, {"cipher": scheme, "lambda": 128, "rho": rho, "rhoPrime": 109})
    for scheme, rho in (("seal-bfv", 22), ("seal-ckks", 28))
]
LEAK_RUNS = [leak_run(name) for name in MODELS] + SEAL_LEAK_RUNS
