"""docs/reproduction.md is rebuilt from the committed tables in docs/data/, and its rows follow those
tables: altered tables give altered text in the Fig. 5c, Fig. 7 and Fig. 8 rows."""

from __future__ import annotations

import csv
import math
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np

from encdyn.reproduction import data, document
from encdyn.reproduction.data import DATA
from encdyn.sweep.table import RESULT_COLUMNS


def test_document_is_rebuilt_from_the_committed_tables():
    text, missing = document.render(DATA, document.FIGURES, document.DOC.parent)
    assert missing == []
    assert text == document.DOC.read_text(), "regenerate it: encdyn reproduce"


def altered(tmp_path: Path, study: str, edit: Callable[[dict[str, str]], None]) -> str:
    """The document's text from a copy of docs/data/ whose `study` table has `edit` applied to
    every row."""
    data = tmp_path / "data"
    shutil.copytree(DATA, data)
    path = data / f"{study}.csv"
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        edit(r)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return document.render(data, document.FIGURES, document.DOC.parent)[0]


def row_of(text: str, where: str) -> str:
    return next(line for line in text.splitlines() if line.startswith(f"| {where} |"))


def test_fig5c_seed_row_follows_its_table(tmp_path):
    def edit(r):
        if r["duffing.decode32"] == "2":
            r.update({"pass": "false", "failure": "noise_overflow", "overflow_first": "noise_overflow",
                      "error_l2_percent": "55.5", "overflow_total": "7"})

    before = row_of(document.DOC.read_text(), "Fig. 5c (seed profile)")
    after = row_of(altered(tmp_path, "fig5_seed", edit), "Fig. 5c (seed profile)")
    assert "through a wrapping 32-bit int: fails: noise_overflow (55.5 % error, 7 overflow events)" in after
    assert after != before


def test_fig7_rows_follow_their_table(tmp_path):
    # the monolithic loop within the tolerance over the forced phase up to 30 ms, beyond it not
    def edit(r):
        if r["function"].endswith("run_model_point") and r["graph"].endswith("teleop_plain.json"):
            r["error_forced_l2_percent"] = "1.0" if float(r["controller.Ts"]) <= 0.030 + 1e-12 else "50.0"

    text = altered(tmp_path, "fig7", edit)
    assert "30 ms over the forced phase" in row_of(text, "Fig. 7a")
    assert "against the forced-phase limit 30 ms" in text


def test_fig8_seed_row_follows_its_table(tmp_path):
    # at nu = 31 every cell from lambda = 120 on passes for every seed, every cell below fails
    def edit(r):
        if r["controller.nu"] == "31":
            ok = int(r["controller.lambda"]) >= 120
            r.update({"pass": "true" if ok else "false", "failure": "" if ok else "noise_overflow",
                      "overflow_first": "" if ok else "noise_overflow"})

    text = altered(tmp_path, "fig8_seed", edit)
    assert "There its smallest working lambda is 120" in text
    assert "does not support the reading of the paper's (125, 31)" in text


def test_lag_steps_finds_a_known_delay():
    # a smooth pulse and the same pulse 3 samples later (sampled at half the controller step)
    t = np.arange(0, 4, 0.002)
    lead = np.exp(-((t - 1.5) / 0.2) ** 2)
    follow = np.exp(-((t - 1.5 - 3 * 0.002) / 0.2) ** 2)
    assert abs(data.lag_steps(lead, follow, 0.002, 0.004) - 1.5) < 0.01
    assert abs(data.lag_steps(follow, lead, 0.002, 0.004) + 1.5) < 0.01
    # a pulse 10 steps later is beyond the 4 steps searched: no minimum inside the window
    later = np.exp(-((t - 1.5 - 20 * 0.002) / 0.2) ** 2)
    assert math.isnan(data.lag_steps(lead, later, 0.002, 0.004))


def test_export_keeps_the_claims_columns_and_reduces_the_series(tmp_path):
    # one fig5 run: a results row with columns the claims do not read, and its saved series
    study = tmp_path / "results" / "fig5"
    (study / "series").mkdir(parents=True)
    cells = {"pass": "true", "error_l2_percent": "0.07", "elapsed_s": "1.5", "max_plaintext_bits": "23"}
    header = ["id", "graph", "duffing.resolution", *RESULT_COLUMNS]
    values = ["abc", "graphs/duffing_encrypted.json", "0.005", *(cells.get(c, "") for c in RESULT_COLUMNS)]
    (study / "results.csv").write_text(",".join(header) + "\n" + ",".join(values) + "\n")
    v = [0.0, 0.3, -0.55, 0.2]
    (study / "series" / "abc.csv").write_text(
        "time,duffing.x,duffing.x:ref,duffing.v,duffing.v:ref\n"
        + "".join(f"{0.01 * k},1,1,{x},{x}\n" for k, x in enumerate(v)))
    written = data.export(tmp_path / "results", tmp_path / "data")
    assert written == [tmp_path / "data" / "fig5.csv"]
    with open(written[0], newline="") as f:
        (row,) = list(csv.DictReader(f))
    assert "reason" not in row and "elapsed_s" not in row and "id" not in row
    assert row["error_l2_percent"] == "0.07" and row["max_plaintext_bits"] == "23"
    assert float(row["v_max_abs"]) == 0.55
