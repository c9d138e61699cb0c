"""The paper's claims, each with the study that measures it and how: where in the paper, what it
says, the paper's value, and a measure from the study's results table to EncDyn's value and the
explanation of any difference. Data for docs/reproduction.md (encdyn.reproduction.document), apart from
writing the document.

Each claim reads the results table of its study (results/studies/<fig>/results.csv, written by
`encdyn sweep examples/studies/<fig>.toml --out results/studies/<fig>`); a study that has not
run yet is reported as "not reproduced yet", never guessed. Every number of the document comes
from those tables or from encdyn.reproduction.facts (the paper's numbers, the seed code's
facts, the FMUs' model.json and the studies' specs and graphs); a row that evaluates a formula
names it in its command column. The measures live in one module per figure (fig4 ... fig9) over
the shared helpers of measure and cells."""

from __future__ import annotations

from encdyn.reproduction.cells import (
    prediction,
)
from encdyn.reproduction.facts import PAPER, spec
from encdyn.reproduction.fig4 import (
    fig4_encrypted,
    fig4_jumps,
    fig4_overhang,
)
from encdyn.reproduction.fig5 import (
    fig5_error,
    fig5_failure,
    fig5_seed,
    fig5_seed_failure,
)
from encdyn.reproduction.fig6 import (
    fig6_line,
    fig6_monotone,
    fig6_reencrypt,
    fig6_seed_smallest,
    fig6_sides,
    fig6_smallest,
    sub_bands,
    summary_rule,
)
from encdyn.reproduction.fig7 import (
    eqs_8_9,
    fig7_cosim,
    fig7_delay,
    fig7_encrypted,
    fig7_monolithic,
    fig7_sign_defect,
    ms,
)
from encdyn.reproduction.fig8 import (
    fig8_line,
    fig8_seed,
    fig8_smallest,
    fig8_vs_fig6,
    teleop_seed_workspace,
)
from encdyn.reproduction.fig9 import (
    fig9_sides,
)
from encdyn.reproduction.measure import (
    Claim,
)

STUDIES = ("fig4", "fig4_hardening", "fig5", "fig5_seed", "fig6", "fig6_seed", "fig6_reencrypt", "fig7",
           "fig8", "fig8_seed", "teleop_seed", "fig9")


def _pair(key: str) -> str:
    lam, nu = PAPER[key]
    return f"nu = {nu}, lambda = {lam}"


CLAIMS = (
    Claim("Fig. 4", "hardening: the frequency response overhangs to the high-frequency side", "overhang",
          "fig4", fig4_overhang, "harmonic balance 3 beta A^2 / (8 omega0) on the measured amplitude"),
    Claim("Fig. 4", "encrypted response (lambda=256, rho=1, nu=35, Delta=0.005) follows the plaintext one",
          "same curve", "fig4", fig4_encrypted),
    Claim("Fig. 4 (check)", "the same continuation at delta = 0.1, gamma = 0.5 shows the overhang and "
          "its jumps", "(not in the paper)", "fig4_hardening", fig4_jumps),
    Claim("Fig. 5b", "L2 error of the encrypted Duffing run, Delta = 0.005, Ts = 10 ms",
          f"{PAPER['fig5_error_percent']} %", "fig5", fig5_error),
    Claim("Fig. 5c", "Delta = 0.004 fails", "failure", "fig5", fig5_failure),
    Claim("Fig. 5b (seed profile)", "the same error with the seed code's scales and phase-shifted forcing, "
          "and with the seed's saved workspace", f"{PAPER['fig5_error_percent']} %", "fig5_seed", fig5_seed,
          "L2 error over the first seconds of the saved series (encdyn.metrics.l2_error_percent)"),
    Claim("Fig. 5c (seed profile)", "Delta = 0.004 fails, with the seed code's encoding and its 32-bit "
          "decode", "failure", "fig5_seed", fig5_seed_failure),
    Claim("Fig. 6", "smallest working security parameters", _pair("fig6_smallest"), "fig6", fig6_smallest,
          "eq. (1) (encdyn.bound) beside the measured cells"),
    Claim("Fig. 6", "pass/fail boundary", f"lambda ~ {PAPER['fig6_ratio']} nu", "fig6", fig6_line),
    Claim("Fig. 6", "for a constant lambda, increasing nu leads to overflow", "yes", "fig6", fig6_monotone),
    Claim("Fig. 6", "the L argument dominates and R = M", "L dominates", "fig6", fig6_sides,
          "eq. (1) at the paper's point (encdyn.bound), the cell's runs beside it"),
    Claim("Fig. 6", "pass/fail predicted without running the grid", "(not in the paper)", "fig6",
          prediction("fig6")),
    Claim("Fig. 6 (seed profile)", "smallest working parameters and boundary with the seed code's scales "
          "and prime floor", f"{_pair('fig6_smallest')}; lambda ~ {PAPER['fig6_ratio']} nu", "fig6_seed",
          fig6_seed_smallest),
    Claim("Fig. 6 (check)", "parameters encrypted afresh at every update (reencryptParameters) against once "
          "per run", "(not in the paper)", "fig6_reencrypt", fig6_reencrypt),
    Claim("Fig. 7a", "largest step of the plaintext (monolithic, Simulink) model",
          ms(PAPER["fig7_monolithic_s"]), "fig7", eqs_8_9(fig7_monolithic)),
    Claim("Fig. 7", "largest step of the FMU co-simulation", ms(PAPER["fig7_cosim_s"]), "fig7",
          eqs_8_9(fig7_cosim)),
    Claim("Sec. IV-B", f"the drop from {ms(PAPER['fig7_monolithic_s'])} to {ms(PAPER['fig7_cosim_s'])} "
          "is the "
          f"co-simulation's {PAPER['fig7_delay_steps']}-step loop delay", f"{PAPER['fig7_delay_steps']}-step "
          "delay", "fig7", eqs_8_9(fig7_delay)),
    Claim("Figs. 7b-c", "encrypted (lambda=128, rho'=32, Delta=0.005): Ts = 4 ms works, 20 ms fails; "
          "refresh rate", f"works / fails; > {PAPER['fig7_rate_hz']} Hz", "fig7", eqs_8_9(fig7_encrypted)),
    Claim("Fig. 7 (check)", "the seed code's remote friction term from sign(vm) instead of sign(vs), "
          "encrypted, Jacobi", "(not in the paper)", "fig7", fig7_sign_defect),
    Claim("Fig. 8", "smallest working security parameters (teleoperation)", _pair("fig8_smallest"), "fig8",
          fig8_smallest, "eq. (1) (encdyn.bound) beside the measured cells"),
    Claim("Fig. 8", "pass/fail boundary (teleoperation)", f"lambda ~ {PAPER['fig8_ratio']} nu", "fig8",
          fig8_line),
    Claim("Fig. 8", "smallest lambda lower than Duffing's", f"about {PAPER['fig8_lower_percent']} % lower",
          "fig8", fig8_vs_fig6),
    Claim("Fig. 8", "pass/fail predicted without running the grid", "(not in the paper)", "fig8",
          prediction("fig8")),
    Claim("Fig. 8 (seed profile)", "the map with the seed code's controller and prime floor starts at the "
          "paper's point", _pair("fig8_smallest"), "fig8_seed", fig8_seed),
    Claim("Fig. 8 (seed workspace)", "the seed's own teleoperation run (lambda = 128, rho' = 32, "
          "Delta = 0.01, Ts = 5 ms)", "(not in the paper)", "teleop_seed", teleop_seed_workspace),
    Claim("Fig. 9", f"lambda = {PAPER['fig9_lambda']}: below nu = {PAPER['fig9_switch_nu']} R dominates "
          "and L = M; above, L dominates and R = M", f"switch at nu = {PAPER['fig9_switch_nu']}", "fig9",
          fig9_sides,
          "eq. (1) over nu (encdyn.bound) beside the measured cells"),
    Claim("Fig. 9", "pass/fail predicted without running the grid", "(not in the paper)", "fig9",
          prediction("fig9")),
    Claim("Sec. IV", "nu >= lambda/(2d) fails", "fails", "fig6", summary_rule),
    Claim("Sec. IV", "lambda/(3d) <= nu <= lambda/(2d): L dominates and R = M; nu <= lambda/(3d): R "
          "dominates and L = M", "observed pattern", "fig6", sub_bands, "eq. (1) per cell (encdyn.bound)"),
)


def seeds_note() -> str:
    """What seeds the studies ran with, from their specs."""
    rep = {s: spec(s).replicate for s in STUDIES}
    full = sorted({(r.seeds, r.first) for r in rep.values() if r is not None})
    text = "Runs are seeded (keys and noise from ChaCha20), so they are reproducible: one seed per run"
    if full:
        parts = [f"seeds 1-{n} at the edge cells and {f} elsewhere" for n, f in full]
        text += (f"; {', '.join(s for s, r in rep.items() if r is not None)} replicate each cell over "
                 f"{' or '.join(parts)} (docs/sweeps.md, Seed replication)")
    return text + "."
