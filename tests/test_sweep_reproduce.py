"""docs/reproduction.md from small synthetic Fig. 6 tables whose claims are worked out by hand,
and how its numbers follow the tables."""

from __future__ import annotations

import csv

from encdyn.reproduction import document as reproduce

# pass iff lambda >= 6 nu; above that nu a noise overflow first, except at (132, 23), where the
# plaintext bound is crossed first. 20 seeds per cell (the Fig. 6 spec's [replicate]: a cell works
# when its lower Wilson bound is >= 0.8, i.e. 20 of 20 pass)
GRID = [(lam, nu) for lam in (120, 126, 132) for nu in (20, 21, 22, 23)]
PLAINTEXT_FIRST = (132, 23)
COLUMNS = ["id", "graph", "duffing.lambda", "duffing.nu", "duffing.seed", "pass", "failure", "overflow_first",
           "max_plaintext_bits"]


def write_fig6(data, passes: dict[tuple[int, int], int], bits: int) -> None:
    data.mkdir(parents=True, exist_ok=True)
    with open(data / "fig6.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for lam, nu in GRID:
            first = "plaintext_overflow" if (lam, nu) == PLAINTEXT_FIRST else "noise_overflow"
            for seed in range(1, 21):
                ok = seed <= passes.get((lam, nu), 20 if lam >= 6 * nu else 0)
                w.writerow([f"{lam}-{nu}-{seed}", "g.json", lam, nu, seed, "true" if ok else "false",
                            "" if ok else "plaintext_overflow",
                            "" if ok else first,
                            bits if ok else ""])


def generate(tmp_path) -> tuple[str, list[str]]:
    doc = tmp_path / "docs" / "reproduction.md"
    missing = reproduce.generate(doc, tmp_path / "docs" / "figures", data=tmp_path / "data")
    return doc.read_text(), missing


def test_claims_from_a_synthetic_table(tmp_path):
    write_fig6(tmp_path / "data", {(126, 21): 17}, 22)
    text, missing = generate(tmp_path)
    # every cell but (120, 21) and (126, 21) has 20 of 20: lower Wilson bound 20/(20 + 1.96^2) = 0.84
    assert ("smallest lambda that works: 120 at nu = 20, 20/20 (95 % Wilson [0.84, 1.00]); smallest nu: 20 "
            "at lambda = 120, 20/20 (95 % Wilson [0.84, 1.00])") in text
    # nu = 21: 120 fails (noise), 126 passes 17 of 20 (does not work), 132 works: 132/21 = 6.29;
    # nu = 22: 132/22 = 6.00; nu = 20 works everywhere, nu = 23 nowhere: the upper median of two
    assert "lambda/nu at the noise boundary: 6.29 (median over 2 values of nu)" in text
    # nu >= lambda/6: 4 cells at lambda 120, 3 at 126, 2 at 132; (120, 20), (132, 22) work
    assert "7 of 9 cells with nu >= lambda/6 do not work" in text
    # 22-bit outputs: below kappa/2 (2^(nu-2) to 2^(nu-1)) from nu = 23, always from 24
    assert "so nu >= 23 (always from 24)" in text
    # above the largest working nu nothing works; 132's cell above (nu = 23) fails by the plaintext
    # bound first, so 132 does not count
    assert "2 of 3 values of lambda with a working nu have no working cell above" in text
    assert "Fig. 4: hardening: the frequency response overhangs to the high-frequency side" in missing
    assert "Fig. 6: smallest working security parameters" not in missing
    assert "## Not reproduced yet" in text and "not reproduced yet (study not run)" in text
    # a row that evaluates a formula names it
    assert "formula: eq. (1) (encdyn.bound) beside the measured cells; data: `encdyn sweep" in text


def test_the_numbers_follow_the_tables(tmp_path):
    write_fig6(tmp_path / "data", {(126, 21): 17}, 22)
    before, _ = generate(tmp_path)
    # (126, 21) now passes for every seed, (120, 20) for 19 of 20; the outputs grow to 25 bits
    write_fig6(tmp_path / "data", {(120, 20): 19}, 25)
    after, _ = generate(tmp_path)
    assert "lambda/nu at the noise boundary: 6.29 (median over 2 values" in before
    # nu = 20 now from 126 (6.30), nu = 21 from 126 (6.00), nu = 22 from 132 (6.00): median 6.00
    assert "lambda/nu at the noise boundary: 6.00 (median over 3 values of nu)" in after
    # (120, 20): 19/20 has a lower bound 0.76 < 0.8, so the smallest working cell is (126, 20)
    assert "smallest lambda that works: 126 at nu = 20, 20/20" in after
    assert "a seed passes from lambda = 120 on (nu = 20: 19/20 (95 % Wilson [0.76, 0.99]))" in after
    assert "so nu >= 26 (always from 27)" in after and "so nu >= 23" not in after
    assert "7 of 9 cells with nu >= lambda/6 do not work" in after  # (120, 20) now, (126, 21) no more


def test_no_tables_leave_the_document_alone(tmp_path, capsys):
    from encdyn.cli import main

    doc = tmp_path / "reproduction.md"
    doc.write_text("committed")
    assert main(["reproduce", "--out", str(doc), "--figures", str(tmp_path / "f"), "--data",
                 str(tmp_path / "nothing")]) == 2
    assert "no study tables" in capsys.readouterr().err and doc.read_text() == "committed"
