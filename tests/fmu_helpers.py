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
