"""The Models table of docs/fmu_contract.md from the models' own model.json files: per model its
role (model.json "role", else its description), parameters, inputs and outputs; an encrypted
model lists what it adds to its plain twin, then the cipher parameters and the diagnostics the
generator inserts (gen_model.py). The split-key models are documented in docs/split.md.

    python3 native_fmus/tools/contract_table.py docs/fmu_contract.md native_fmus/*/model.json

rewrites the table in place; tests/test_fmu_validation.py checks that it is current and that each
FMU has exactly the variables of its row."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gen_model import CIPHER_PARAMETERS

HEAD = "| FMU | role | parameters | inputs | outputs |\n| --- | --- | --- | --- | --- |\n"
INSERTED = {v["name"] for v in CIPHER_PARAMETERS}  # what the generator adds to an encrypted model


def _names(model: dict[str, Any], causality: str) -> list[str]:
    return [v["name"] for v in model["variables"] if v["causality"] == causality]


def _cell(names: list[str]) -> str:
    return f"`{' '.join(names)}`" if names else ""


def row(model: dict[str, Any], twin: dict[str, Any] | None) -> str:
    role = model.get("role", model["description"])
    params, inputs, outputs = (_names(model, c) for c in ("parameter", "input", "output"))
    if twin is not None:  # the twin's parameters, its own, the cipher block
        own = [p for p in params if p not in _names(twin, "parameter") and p not in INSERTED]
        cells = [f"+ {_cell(own)} + cipher parameters" if own else "+ cipher parameters",
                 _cell(inputs), f"{_cell(outputs)} + diagnostics"]
    else:
        cells = [_cell(params), _cell(inputs), _cell(outputs)]
    return "|" + "|".join(f" {c} " if c else " " for c in [f"`{model['name']}`", role, *cells]) + "|"


def table(models: list[dict[str, Any]]) -> str:
    """The rows by name, each encrypted model right after its plain twin."""
    by_name = {m["name"]: m for m in models if "split" not in m}
    ordered = sorted(by_name.values(), key=lambda m: (m.get("plainTwin", m["name"]), "plainTwin" in m))
    return HEAD + "".join(row(m, by_name.get(m.get("plainTwin", ""))) + "\n" for m in ordered)


def replaced(doc: str, new_table: str) -> str:
    """The document with the table under '## Models' replaced."""
    head, _, rest = doc.partition("\n## Models\n")
    if not rest.startswith(HEAD):
        raise ValueError("expected the heading '## Models' followed by the table's header")
    lines = rest.splitlines(keepends=True)
    end = next((i for i, line in enumerate(lines) if not line.startswith("|")), len(lines))
    return f"{head}\n## Models\n{new_table}{''.join(lines[end:])}"


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    doc = Path(argv[0])
    models = [json.loads(Path(p).read_text()) for p in argv[1:]]
    text = replaced(doc.read_text(), table(models))
    if text != doc.read_text():
        doc.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
