"""The native FMUs by name, for the FMU tests and benchmarks/bench_fmus.py: one list, so a model
added to native_fmus/ is added to both."""

from __future__ import annotations

# Each plaintext model comes before its encrypted twin (the benchmark compares against the twin).
MODELS = [
    "DuffingPlain",
    "DuffingEncrypted",
    "TeleopLocalPlant",
    "TeleopRemotePlant",
    "TeleopControllerPlain",
    "TeleopControllerEncrypted",
]
# Each encrypted FMU and the plaintext model whose equations it computes in ciphertext.
PLAIN_TWIN = {"DuffingEncrypted": "DuffingPlain", "TeleopControllerEncrypted": "TeleopControllerPlain"}
ENCRYPTED = frozenset(PLAIN_TWIN)
