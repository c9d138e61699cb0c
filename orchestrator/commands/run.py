"""`encdyn run GRAPH`: run a system graph, compare with its reference, write the results.

The runner (numpy, scipy, fmpy) and tqdm are imported in the handler, so that parsing the
command line and `--help` cost only argparse."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from encdyn import paths
from encdyn.errors import UserError, cut
from encdyn.graph import ALGORITHMS, ENGINES, load_graph

if TYPE_CHECKING:
    from encdyn.runner import RunResult

_LONG_RUN_S = 1.0  # the progress bar appears only when a run takes longer than this


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("run", help="run a system graph and compare it with its reference",
                              description="Run a system graph (docs/graph.md) with the co-simulation master, "
                              "compare it with its plaintext reference and check its pass criteria. "
                              "Exit code 0: pass, 1: fail, 2: bad input.")
    p.add_argument("graph", type=Path, help="graph JSON file")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="COMP.PARAM=VALUE",
                   help="override a parameter (repeatable)")
    p.add_argument("--out", type=Path, help="output directory (default: results/<graph name>)")
    p.add_argument("--algorithm", choices=ALGORITHMS, help="override the graph's master algorithm")
    p.add_argument("--engine", choices=ENGINES, help="override the graph's engine: local (in-process, the "
                   "default) or mosaik (each component a simulator process; docs/distributed.md)")
    p.add_argument("--plot", action="store_true", help="also write PNG figures")
    p.set_defaults(func=main)


def parse_sets(sets: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in sets:
        key, eq, value = item.partition("=")
        if not eq or "." not in key or not key.split(".", 1)[1]:
            raise UserError(f"--set {cut(item)}: expected COMP.PARAM=VALUE")
        out[key.strip()] = value.strip()
    return out


def one_line(result: RunResult, out_dir: Path) -> str:
    from encdyn.results import SUMMARY
    from encdyn.termination import ended_text

    s = result.summary
    verdict = "PASS" if s["pass"] else f"FAIL ({s['failure']})"
    err = s["error_l2_percent"]
    if s["steps_done"] == 0:
        err_text = "no step completed, nothing compared"
    elif s["reference"] is None:
        err_text = "no reference"
    elif err is None:
        err_text = "error inf"
    else:
        err_text = f"error {err:.4g} % (<= {s['criteria']['error_percent']:g})"
    tau = s["cycle_time_us"]["median"]
    tau_text = "" if tau is None else f", cycle {tau:.1f} us (<= {s['criteria']['cycle_time_us']:g})"
    ended = ended_text(s)
    ended = "" if ended is None else f"{ended}; "
    return (f"{verdict} {result.graph.name}: {ended}{err_text}, overflow events "
            f"{s['overflow_events']['total']}{unclassified_text(s)}{tau_text}{ciphertext_text(s)}; "
            f"{out_dir / SUMMARY}")


def ciphertext_text(s: dict[str, Any]) -> str:
    """What crossed FMU boundaries as ciphertexts, and whether their shadows showed plaintext."""
    n = s["ciphertext_bytes_per_step"]
    binary = s.get("binary_bytes_per_step")
    if n == 0 and binary is None:
        return ""
    shown = " (diagnostic: the shadows carried plaintext across)" if s["diagnostic_ciphertexts"] else ""
    if binary is not None:  # measured: each Binary value is as long as its ciphertext
        mean = f"{n + binary:.1f}".removesuffix(".0")
        return f", ciphertexts {mean} B/step as Binary{shown}"
    return f", ciphertexts {n} B/step{shown}"


def unclassified_text(s: dict[str, Any]) -> str:
    """Next to the overflow events, how many decryptions were not checked at all, so that
    "overflow events 0" of a run without diagnosis is not read as "no overflow"."""
    n = s["unclassified_decryptions"]
    if n == 0:
        return ""
    off = any(k.rpartition(".")[2] == "diagnose" and v is False for k, v in s["parameters"].items())
    return f" ({n} decryptions unclassified: {'diagnosis off' if off else 'not checked for overflow'})"


class _ToStderr(logging.Handler):
    def emit(self, record: logging.LogRecord) -> None:
        print(f"encdyn run: {record.getMessage()}", file=sys.stderr, flush=True)


def show_placement() -> None:
    """The mosaik engine says on stderr where each component runs (its address, the pid of a
    simulator process the run started) and when all are up."""
    logger = logging.getLogger("encdyn.distributed")
    if not any(isinstance(h, _ToStderr) for h in logger.handlers):
        logger.addHandler(_ToStderr())
    logger.setLevel(logging.INFO)


def main(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from encdyn import keycheck
    from encdyn.results import write_run
    from encdyn.runner import run_graph

    overrides = parse_sets(args.sets)
    # every check before anything runs
    graph = load_graph(args.graph, overrides, args.algorithm, engine=args.engine)
    keycheck.check(graph)
    out_dir = args.out or Path("results") / args.graph.stem
    from encdyn.results import RESULTS, SUMMARY

    figures = ("time_series.png", "phase_*.png") if args.plot else ()
    paths.check_out_dir(out_dir, (RESULTS, SUMMARY, *figures))
    if graph.engine == "mosaik":
        show_placement()
    with tqdm(total=graph.n_steps(), file=sys.stderr, unit="step", delay=_LONG_RUN_S, leave=False,
              disable=not sys.stderr.isatty()) as bar:
        def progress(done: int) -> None:
            bar.update(done - bar.n)

        result = run_graph(args.graph, overrides, args.algorithm, progress=progress, engine=args.engine)
    write_run(out_dir, result.summary, result.table)
    if args.plot:
        from encdyn.plots import plot_run

        plot_run(result.table, args.graph.stem, out_dir)
    if result.message:
        print(f"encdyn run: {result.message}", file=sys.stderr)
    print(one_line(result, out_dir))
    return 0 if result.summary["pass"] else 1
