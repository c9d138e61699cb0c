"""Shared measuring helpers of the paper's claims: the Claim record, reading a study's results table
and its rows, and the model facts a claim compares with (eq. (1)'s smallest point, the largest
encoded factor, an output's degree)."""

from __future__ import annotations

import csv
import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from encdyn.bound import bound
from encdyn.errors import UserError
from encdyn.reproduction.facts import model, outputs, study_params
from encdyn.sweep.predict import factor_value
from encdyn.sweep.row import Row

Rows = list[Row]


@dataclass(frozen=True)
class Claim:
    where: str  # figure or section of the paper
    claim: str
    paper: str
    study: str
    measure: Callable[[Rows, Path], tuple[str, str]]  # (rows, data dir) -> (value, explanation)
    formula: str = ""  # the formula the row evaluates, named in its command column


def pct(x: float) -> str:
    """A percentage to three significant figures (a diverged run's error can be 1e7 %)."""
    return f"{x:.3g} %"


def num(text: str) -> float:
    return float(text) if text not in ("", None) else float("nan")


def passed(r: dict[str, str]) -> bool:
    return r["pass"] == "true"


def failure_kind(r: dict[str, str]) -> str:
    if r["failure"] in ("plaintext_overflow", "noise_overflow") and r.get("overflow_first"):
        return r["overflow_first"]
    return r["failure"] or "pass"


def command(study: str) -> str:
    return f"encdyn sweep examples/studies/{study}.toml --out results/studies/{study}"


def study_rows(data: Path, study: str) -> Rows | None:
    """The rows of a study's data table (docs/data/<study>.csv: the columns the claims read, not a
    whole results table), None if it has none."""
    path = data / f"{study}.csv"
    if not path.is_file():
        return None
    try:
        with open(path, newline="", encoding="utf-8") as f:
            return [Row(r) for r in csv.DictReader(f) if None not in r.values()]
    except (csv.Error, UnicodeDecodeError) as exc:
        raise UserError(f"{path}: not a data table ({exc})") from None


def extras(data: Path, study: str) -> dict[str, Any]:
    """A study's numbers beside its rows (docs/data/<study>.json): {} when it has none."""
    path = data / f"{study}.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def duffing_params(study: str, graph_index: int = 0) -> dict[str, Any]:
    return study_params(study, "duffing", graph_index)[1]


def controller_params(study: str) -> tuple[str, dict[str, Any]]:
    return study_params(study, "controller")


def row_of_graph(rows: Rows, stem: str) -> dict[str, str]:
    return next(r for r in rows if Path(r["graph"]).stem == stem)


def eq1_smallest(d: int, n: int, factor: float) -> tuple[int, int]:
    """The smallest (lambda, nu) that eq. (1) admits for a largest encoded factor: the smallest nu
    with L > factor, then the smallest lambda with M > factor at that nu."""
    nu = next(v for v in range(2, 512) if bound(4 * 512, v, d, n).L > factor)
    lam = next(lam for lam in range(2, 8192) if not bound(lam, nu, d, n).R_negative
               and bound(lam, nu, d, n).M > factor)
    return lam, nu


def factors(name: str, p: dict[str, Any]) -> dict[str, float]:
    """The model's encrypted factors (model.json encryptedFactors) that are expressions of its
    parameters alone, at these parameter values."""
    out = {}
    for f in model(name).get("encryptedFactors", []):
        names = [a.strip() for a in re.split(r"[+\-*]", f) if a.strip() and not a.strip()[0].isdigit()]
        if names and all(n in p for n in names):
            out[f] = factor_value(f, p)
    return out


def largest_factor(study: str, comp: str) -> tuple[str, float, float, dict[str, Any]]:
    """(name, value, resolution, output annotation) of the study's largest encoded parameter."""
    name, p = study_params(study, comp)
    facts = factors(name, p)
    big = max(facts, key=lambda k: abs(facts[k]))
    out = max(outputs(name).values(), key=lambda o: o["degree"])
    return big, facts[big], float(p["resolution"]), out


def eq1_at_largest(study: str, comp: str) -> tuple[str, float, float, dict[str, Any], int, int]:
    """largest_factor's four values and the smallest (lambda, nu) eq. (1) admits for that factor."""
    big, value, res, out = largest_factor(study, comp)
    return big, value, res, out, *eq1_smallest(out["degree"], out["terms"], abs(value) / res)


def degree(study: str, comp: str) -> int:
    return largest_factor(study, comp)[3]["degree"]


def nu_floor(bits: int) -> str:
    """The nu a decrypted integer of `bits` bits needs below kappa/2, with kappa a nu-bit prime
    (2^(nu-2) <= kappa/2 < 2^(nu-1)): from bits + 1 it may fit, from bits + 2 it always does."""
    return f"nu >= {bits + 1} (always from {bits + 2})"
