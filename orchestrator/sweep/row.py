"""A finished point as the results table holds it: text cells by column, with the typed views
every reader needs (did it pass, how did it fail, a cell as a number) defined once."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

OVERFLOWS = ("plaintext_overflow", "noise_overflow")
# failures that say nothing about the cipher's bounds: the point did not run to a verdict
NOT_RUN = ("crash", "timeout", "error", "fmu_error")


def number(text: str | None) -> float:
    """A cell as a float; NaN for an empty or non-numeric cell."""
    try:
        return float(text) if text else math.nan
    except ValueError:
        return math.nan


@dataclass(frozen=True)
class Row(Mapping[str, str]):
    cells: dict[str, str]

    def __getitem__(self, column: str) -> str:
        return self.cells[column]

    def __iter__(self) -> Iterator[str]:
        return iter(self.cells)

    def __len__(self) -> int:
        return len(self.cells)

    @property
    def id(self) -> str:
        return self.cells["id"]

    @property
    def passed(self) -> bool:
        return self.cells["pass"] == "true"

    @property
    def failure(self) -> str:
        return self.cells.get("failure", "")

    @property
    def kind(self) -> str:
        """"pass", or the failure kind; for an overflow, the kind that came first."""
        if self.passed:
            return "pass"
        if self.failure in OVERFLOWS and self.cells.get("overflow_first"):
            return self.cells["overflow_first"]
        return self.failure or "error"

    def number(self, column: str) -> float:
        return number(self.cells.get(column))


def same(a: str, b: str) -> bool:
    """Two cells hold the same value (numbers compared as numbers: 0.010 is 0.01)."""
    fa, fb = number(a), number(b)
    return a == b or (fa == fa and fb == fb and math.isclose(fa, fb, rel_tol=1e-9))


def matches(row: Mapping[str, str], where: dict[str, tuple[str, ...]]) -> bool:
    """The row has one of the listed values in each listed column (a figure's `where`)."""
    return all(any(same(row.get(k, ""), v) for v in values) for k, values in where.items())
