"""Result files of a run: results.csv (time, recorded variables, the reference beside each
compared one) and summary.json, each written whole or not at all (encdyn.atomic)."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from encdyn import atomic

RESULTS = "results.csv"
SUMMARY = "summary.json"


def table_csv(table: dict[str, np.ndarray]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    names = list(table)
    w.writerow(names)
    for row in zip(*(table[n] for n in names), strict=True):
        w.writerow([repr(float(v)) for v in row])
    return buf.getvalue()


def summary_json(summary: dict[str, Any]) -> str:
    return json.dumps(summary, indent=2, allow_nan=False) + "\n"


def write_run(out_dir: Path, summary: dict[str, Any], table: dict[str, np.ndarray]) -> list[Path]:
    """Write both files or neither: both are rendered, then staged, before either replaces
    an old one (a full disk leaves no results.csv of one run beside the summary of another)."""
    texts = {Path(out_dir) / RESULTS: table_csv(table), Path(out_dir) / SUMMARY: summary_json(summary)}
    atomic.write_all({path: text.encode("utf-8") for path, text in texts.items()})
    return list(texts)


def read_table(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float).reshape(-1, len(rows[0]))
    return {name: data[:, i] for i, name in enumerate(header)}
