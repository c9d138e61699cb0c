"""The model tables of docs/fmu_contract.md from the models' own model.json files: per model its
role (model.json "role", else its description), parameters, inputs and outputs. An encrypted
model lists what it adds to its plain twin, then the cipher parameters and the diagnostics the
generator inserts (gen_model.py); a split-key model (docs/split.md) its ciphertext variables as
`name[]` and its key file, public file, keyId and refusedCalls as the generator adds them.

    python3 native_fmus/tools/contract_table.py docs/fmu_contract.md native_fmus/*/model.json

rewrites the tables under "## Models" and "## Split-key models" in place;
tests/test_fmu_validation.py checks that they are current and that each FMU has exactly the
variables of its row."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gen_model import CIPHER_PARAMETERS, SPLIT_OUTPUTS, SPLIT_PARAMETERS

HEAD = "| FMU | role | parameters | inputs | outputs |\n| --- | --- | --- | --- | --- |\n"
INSERTED = {v["name"] for v in CIPHER_PARAMETERS}  # what the generator adds to an encrypted model
HEADINGS = ("## Models", "## Split-key models")


def _names(model: dict[str, Any], causality: str) -> list[str]:
    return [v["name"] + ("[]" if v.get("type") == "Ciphertext" else "") for v in model["variables"]
            if v["causality"] == causality]


def _cell(names: list[str]) -> str:
    return f"`{' '.join(names)}`" if names else ""


def _row(model: dict[str, Any], cells: list[str]) -> str:
    role = model.get("role", model["description"])
    return "|" + "|".join(f" {c} " if c else " " for c in [f"`{model['name']}`", role, *cells]) + "|"


def row(model: dict[str, Any], twin: dict[str, Any] | None) -> str:
    params, inputs, outputs = (_names(model, c) for c in ("parameter", "input", "output"))
    if twin is not None:  # the twin's parameters, its own, the cipher block
        own = [p for p in params if p not in _names(twin, "parameter") and p not in INSERTED]
        return _row(model, [f"+ {_cell(own)} + cipher parameters" if own else "+ cipher parameters",
                            _cell(inputs), f"{_cell(outputs)} + diagnostics"])
    return _row(model, [_cell(params), _cell(inputs), _cell(outputs)])


def split_row(model: dict[str, Any]) -> str:
    params, inputs, outputs = (_names(model, c) for c in ("parameter", "input", "output"))
    added = [v["name"] for v in SPLIT_PARAMETERS[model["split"]]]
    outputs += [v["name"] for v in SPLIT_OUTPUTS[model["split"]]]
    calculated = _names(model, "calculatedParameter")  # computed once, at initialization
    more = f"; calculated parameters {_cell(calculated)}" if calculated else ""
    if "cipher" in model:  # a key holder: the cipher parameters, then its key file
        cells = [f"{_cell(params)} + cipher parameters + {_cell(added)}", _cell(inputs),
                 f"{_cell(outputs)} + diagnostics{more}"]
    else:
        cells = [_cell(params + added), _cell(inputs), _cell(outputs) + more]
    return _row(model, cells)


def table(models: list[dict[str, Any]]) -> str:
    """The Models table: by name, each encrypted model right after its plain twin."""
    by_name = {m["name"]: m for m in models if "split" not in m}
    ordered = sorted(by_name.values(), key=lambda m: (m.get("plainTwin", m["name"]), "plainTwin" in m))
    return HEAD + "".join(row(m, by_name.get(m.get("plainTwin", ""))) + "\n" for m in ordered)


def split_table(models: list[dict[str, Any]], order: list[str]) -> str:
    """The Split-key models table: the models in `order` (the document's), any other after them."""
    split = {m["name"]: m for m in models if "split" in m}
    names = [n for n in order if n in split] + sorted(set(split) - set(order))
    return HEAD + "".join(split_row(split[n]) + "\n" for n in names)


def _table_span(doc: str, heading: str) -> tuple[int, int]:
    """Where the table under `heading` starts and ends in the document."""
    at = doc.find(f"\n{heading}\n")
    start = doc.find(HEAD, at)
    if at < 0 or start < 0:
        raise ValueError(f"expected the heading '{heading}' and a table with the header {HEAD!r} under it")
    end = start
    while end < len(doc) and doc.startswith("|", end):
        end = doc.find("\n", end) + 1 or len(doc)
    return start, end


def rows_of(doc: str, heading: str) -> list[str]:
    start, end = _table_span(doc, heading)
    return [line.split("`")[1] for line in doc[start:end].splitlines()[2:]]


def generated(doc: str, models: list[dict[str, Any]]) -> str:
    """The document with both tables generated from the models."""
    tables = {HEADINGS[0]: table(models), HEADINGS[1]: split_table(models, rows_of(doc, HEADINGS[1]))}
    for heading, text in tables.items():
        start, end = _table_span(doc, heading)
        doc = doc[:start] + text + doc[end:]
    return doc


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    doc = Path(argv[0])
    models = [json.loads(Path(p).read_text()) for p in argv[1:]]
    text = generated(doc.read_text(), models)
    if text != doc.read_text():
        doc.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
