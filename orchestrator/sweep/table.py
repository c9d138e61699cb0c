"""The results table: one CSV row per finished point, appended and fsync'ed as points finish.

A killed sweep loses nothing that finished; a partial last line (the kill came mid-write) is
ignored, and truncated away, on resume. The header is fixed when the table is created; resuming
with a spec that gives other columns is refused rather than mixing two layouts.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Any

from encdyn import atomic
from encdyn.errors import UserError
from encdyn.sweep.row import Row

# Result columns after the parameter columns, in this order.
RESULT_COLUMNS = (
    "pass", "failure", "reason", "error_l2_percent",
    "overflow_plaintext", "overflow_noise", "overflow_total", "overflow_first",
    "max_plaintext_bits", "max_noise_bits", "unclassified_decryptions",
    "tau_median_us", "tau_p99_us", "tau_max_us",
    "modulus_bits", "security_bits", "elapsed_s",
)


class ResultsTable:
    def __init__(self, path: Path, columns: list[str]) -> None:
        self.path = Path(path)
        self.columns = columns
        self.rows: dict[str, Row] = {}
        self._f: io.TextIOWrapper | None = None

    def open(self, resume: bool) -> dict[str, Row]:
        """Open for appending; with resume, return the finished rows by point id."""
        atomic.check_target(self.path)  # appending to a FIFO would block, to a symlink write elsewhere
        if self.path.exists() and resume:
            self._load()
        elif self.path.exists() and self.path.stat().st_size:
            raise UserError(f"{self.path} exists: pass --resume to continue that sweep, or another --out")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        new = not self.path.exists() or self.path.stat().st_size == 0
        self._f = open(self.path, "a", newline="", encoding="utf-8")
        if new:
            self._write_line(self.columns)
        return dict(self.rows)

    def _load(self) -> None:
        data = self.path.read_bytes()
        complete = data[: data.rfind(b"\n") + 1]  # drop a partial last line
        if len(complete) != len(data):
            with open(self.path, "r+b") as f:
                f.truncate(len(complete))
                os.fsync(f.fileno())
        reader = csv.reader(io.StringIO(_text(self.path, complete)))
        header = next(reader, None)
        if header is None:
            return
        if header != self.columns:
            raise UserError(
                f"{self.path}: its columns {header} differ from this spec's {self.columns}; "
                "resume only with the spec that started the sweep, or use another --out"
            )
        for line in reader:
            if len(line) == len(header):
                row = Row(dict(zip(header, line, strict=True)))
                self.rows[row.id] = row

    def _write_line(self, values: list[Any]) -> None:
        assert self._f is not None
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(values)
        self._f.write(buf.getvalue())
        self._f.flush()
        os.fsync(self._f.fileno())

    def append(self, row: dict[str, Any]) -> None:
        self._write_line([_cell(row.get(c)) for c in self.columns])
        self.rows[str(row["id"])] = Row({c: _cell(row.get(c)) for c in self.columns})

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None


def _text(path: Path, data: bytes) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"{path}: byte {exc.start} is not UTF-8 text (expected a results table)") from None


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def read(path: Path) -> list[Row]:
    """All complete rows of a results table."""
    data = Path(path).read_bytes()
    complete = _text(path, data[: data.rfind(b"\n") + 1])
    reader = csv.DictReader(io.StringIO(complete))
    try:
        missing = [c for c in ("id", *RESULT_COLUMNS) if c not in (reader.fieldnames or ())]
        if missing and complete:
            raise UserError(f"{path}: expected a sweep's results table (a header with id, ..., "
                            f"{', '.join(RESULT_COLUMNS)}), its header lacks {', '.join(missing)}")
        return [Row(row) for row in reader if None not in row.values()]
    except csv.Error as exc:  # a field over csv's size limit, a NUL byte
        raise UserError(f"{path}: line {reader.line_num}: {exc} (expected a sweep's results table)") from None
