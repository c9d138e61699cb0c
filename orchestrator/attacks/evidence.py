"""What an evaluator saw, as the attacks read it (docs/split.md)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from encdyn import limbs
from encdyn.graph import Connection


@dataclass
class Check:
    name: str
    checked: str  # what was looked at and what it cost, for the report
    finding: str | None = None

    def as_json(self) -> dict[str, Any]:
        return {"check": self.name, "checked": self.checked, "finding": self.finding}


@dataclass(frozen=True)
class Public:
    """What the public file says, as far as the attacks need it."""

    path: Path
    scheme: str
    modulus: int | None  # every ciphertext value is below it (dyer N, paillier N²); None: no integer
    encrypts: bool  # the scheme hides plaintexts (plain does not)
    sizes: dict[str, int] = field(default_factory=dict)  # the file's public sizes: lambda, rho, rho_prime


@dataclass(frozen=True)
class Seen:
    """One ciphertext at one communication point of one connection."""

    direction: str  # "entering" or "leaving" the evaluator
    connection: Connection
    point: int
    wire: tuple[int, ...]

    @property
    def where(self) -> str:
        return f"'{self.connection.src}' at point {self.point}"

    @property
    def value(self) -> int:
        return limbs.value(self.wire)


@dataclass
class Evidence:
    """What crossed the evaluator's boundary during the run, and what the graph says about it."""

    entering: dict[Connection, list[list[int]]]  # ciphertext connections in: limbs at each point
    leaving: dict[Connection, list[list[int]]]  # ciphertext connections out
    scalars_in: list[tuple[Connection, str]]  # non-ciphertext connections in, with the source type
    parameters: dict[str, Any]  # what the graph set on the evaluator
    refused: int | None  # the evaluator's refused-call count at the end, None if it has none
    public: Public
    holds: dict[Connection, int] = field(default_factory=dict)  # points a producer holds one sample
    diagnosing: list[str] = field(default_factory=list)  # components that run with diagnose = true
    secret: Any = None  # the key holders' own context (secret key), to verify a recovery; or None

    def all_seen(self) -> Iterator[Seen]:
        for direction, signals in (("entering", self.entering), ("leaving", self.leaving)):
            for c, series in signals.items():
                for k, ct in enumerate(series):
                    yield Seen(direction, c, k, tuple(ct))

    def emissions(self) -> Iterator[Seen]:
        """Every ciphertext once per sample of its producer (a producer sampled every h points
        holds one ciphertext over h points: that is one emission, not h)."""
        for s in self.all_seen():
            if s.point % self.holds.get(s.connection, 1) == 0:
                yield s
