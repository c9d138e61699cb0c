"""The graph JSON Schema (orchestrator/schemas/graph.schema.json) and its errors in words: one
message naming the JSON path and what was expected."""

from __future__ import annotations

import json
from importlib import resources
from typing import TYPE_CHECKING, Any

from encdyn.errors import QUOTE_LIMIT

if TYPE_CHECKING:  # jsonschema is imported where used: `encdyn --help` does not need it
    import jsonschema


def schema() -> dict[str, Any]:
    return json.loads(resources.files("encdyn").joinpath("schemas/graph.schema.json").read_text())


def _jsonpath(parts: Any) -> str:
    out = "$"
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else f".{p}"
    return out


def _schema_message(err: jsonschema.ValidationError) -> str:
    path = _jsonpath(err.absolute_path)
    v = err.validator
    if v == "required":
        missing = err.message.split("'")[1]
        return f"{path}: missing field '{missing}'"
    if v == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        unknown = sorted(set(err.instance) - set(allowed))
        return f"{path}: unknown field '{unknown[0]}' (expected one of: {', '.join(allowed)})"
    if v == "type":
        return f"{path}: expected {err.validator_value}, got {_shown(err.instance)}"
    if v == "enum":
        allowed = ", ".join(map(str, err.validator_value))
        return f"{path}: expected one of {allowed}, got {_shown(err.instance)}"
    if v == "exclusiveMinimum":
        return f"{path}: expected a number > {err.validator_value}, got {_shown(err.instance)}"
    if v == "pattern":
        what = "HOST:PORT or unix:/PATH" if list(err.absolute_path)[-1:] == ["at"] else _PATTERNS.get(
            err.validator_value, f"text matching {err.validator_value}")
        return f"{path}: expected {what}, got {_shown(err.instance)}"
    return f"{path}: {_cut(err.message)}"


_PATTERNS = {  # what the schema's patterns mean, in words
    r"^[A-Za-z_][A-Za-z0-9_]*\.[^.\s][^\s]*$": "'component.variable'",
    r"^[A-Za-z_][A-Za-z0-9_]*$": "a name of letters, digits and '_' (not starting with a digit)",
}


def _shown(value: Any) -> str:
    """A JSON value in a message, cut to a bounded length (a 500k-entry list is not echoed)."""
    return _cut(json.dumps(value))


def _cut(text: str) -> str:
    return text if len(text) <= QUOTE_LIMIT else f"{text[:QUOTE_LIMIT]}... ({len(text)} characters)"


def first_schema_error(data: dict[str, Any]) -> str | None:
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema())
    errors = sorted(validator.iter_errors(data), key=lambda e: list(map(str, e.absolute_path)))
    if not errors:
        return None
    err = errors[0]
    if err.validator == "oneOf" and err.context:
        # A reference is either a model or a graph: report against the branch the user meant.
        branch = 1 if isinstance(err.instance, dict) and "graph" in err.instance else 0
        sub = [e for e in err.context if e.schema_path[0] == branch]
        if sub:
            return _schema_message(sub[0])
    return _schema_message(err)
