"""docs/reproduction.md from a small synthetic Fig. 6 table whose claims are worked out by hand."""

from __future__ import annotations

import csv

from orchestrator import reproduce

# pass iff lambda >= 6 nu; above that nu a noise overflow first, except at (132, 23), where the
# plaintext bound is crossed first: every lambda has failing points above its largest working nu
GRID = [(lam, nu) for lam in (120, 126, 132) for nu in (20, 21, 22, 23)]
PLAINTEXT_FIRST = (132, 23)


def test_claims_from_a_synthetic_table(tmp_path):
    study = tmp_path / "results" / "fig6"
    study.mkdir(parents=True)
    with open(study / "results.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "graph", "duffing.lambda", "duffing.nu", "pass", "failure", "overflow_first"])
        for i, (lam, nu) in enumerate(GRID):
            ok = lam >= 6 * nu
            first = "plaintext_overflow" if (lam, nu) == PLAINTEXT_FIRST else "noise_overflow"
            w.writerow([i, "g.json", lam, nu, "true" if ok else "false", "" if ok else "plaintext_overflow",
                        "" if ok else first])
    doc = tmp_path / "docs" / "reproduction.md"
    missing = reproduce.generate(doc, tmp_path / "docs" / "figures", results=tmp_path / "results")
    text = doc.read_text()
    # working: (120, 20), (126, 20..21), (132, 20..22): the smallest lambda is 120 (nu = 20)
    assert "smallest lambda that works: 120 (at nu = 20); smallest nu: 20 (at lambda = 120)" in text
    # the largest lambda with a noise overflow first, plus one step (6), over nu: nu = 21: 126/21,
    # nu = 22: 132/22, nu = 23: 132/23 (132 is plaintext first there); nu = 20 has none
    assert "lambda/nu at the noise boundary: 6.00 (median over 3 values of nu)" in text
    # nu >= lambda/6: 4 points at lambda 120, 3 at 126, 2 at 132; all but the boundary ones fail
    assert "6 of 9 points with nu >= lambda/6 fail" in text
    # above the largest working nu each lambda fails, 120 and 126 by noise first; 132's one point
    # above (nu = 23) by the plaintext bound first, so it does not count
    assert "2 of 3 values of lambda with a working nu fail by noise overflow above" in text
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
