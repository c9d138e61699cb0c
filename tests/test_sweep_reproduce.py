"""docs/reproduction.md from a small synthetic Fig. 6 table whose claims are worked out by hand."""

from __future__ import annotations

import csv

from orchestrator import reproduce

# pass iff lambda >= 6 nu; below, a noise overflow first
GRID = [(lam, nu) for lam in (120, 126, 132) for nu in (20, 21)]


def test_claims_from_a_synthetic_table(tmp_path):
    study = tmp_path / "results" / "fig6"
    study.mkdir(parents=True)
    with open(study / "results.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "graph", "duffing.lambda", "duffing.nu", "pass", "failure", "overflow_first"])
        for i, (lam, nu) in enumerate(GRID):
            ok = lam >= 6 * nu
            w.writerow([i, "g.json", lam, nu, "true" if ok else "false", "" if ok else "plaintext_overflow",
                        "" if ok else "noise_overflow"])
    doc = tmp_path / "docs" / "reproduction.md"
    missing = reproduce.generate(doc, tmp_path / "docs" / "figures", results=tmp_path / "results")
    text = doc.read_text()
    # only (120, 21) fails: the smallest working lambda is 120 (nu = 20), the smallest nu 20
    assert "smallest lambda that works: 120 (at nu = 20); smallest nu: 20 (at lambda = 120)" in text
    # nu = 21: the largest noisy lambda is 120, one step (6) above it works: 126 / 21 = 6.00
    assert "lambda/nu at the noise boundary: 6.00 (median over 1 values of nu)" in text
    # nu >= lambda/6 holds at (120, 20), (120, 21), (126, 21); one of them fails
    assert "1 of 3 points with nu >= lambda/6 fail" in text
    # above the largest working nu: (120, 21), a noise overflow by its first kind (the summary
    # says plaintext); 126 and 132 have nothing above
    assert "3 of 3 values of lambda with a working nu fail by noise overflow above" in text
    assert "Fig. 4: hardening: the frequency response overhangs to the high-frequency side" in missing
    assert "Fig. 6: smallest working security parameters" not in missing
    assert "## Not reproduced yet" in text and "not reproduced yet (study not run)" in text


def test_no_results_leaves_the_document_alone(tmp_path, monkeypatch, capsys):
    from orchestrator.cli import main

    monkeypatch.setattr(reproduce, "RESULTS", tmp_path / "nothing")
    doc = tmp_path / "reproduction.md"
    doc.write_text("committed")
    assert main(["reproduce", "--out", str(doc), "--figures", str(tmp_path / "f")]) == 2
    assert "no study results" in capsys.readouterr().err and doc.read_text() == "committed"
