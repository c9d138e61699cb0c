"""The hostile corpus: each case crafts its inputs in its own directory, names the `encdyn`
command line to run on them, the exit status expected, the words the message must contain
(the culprit: file, field, option) and, where it matters, what must still hold afterwards
(a FIFO still a FIFO, a marker file never created, no half pair of result files)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import inputs as mk


@dataclass(frozen=True)
class Case:
    id: str
    setup: Callable[[Path], list[str]]  # creates the inputs in the case directory, returns argv
    code: int
    names: tuple[str, ...]  # each must appear in stderr
    after: Callable[[Path], None] | None = None  # further checks on the case directory
    env: Callable[[Path], dict[str, str]] = field(default=lambda d: {})
    needs_root: bool = False  # mknod of a device


CASES: list[Case] = []


def case(*args, **kwargs) -> None:
    CASES.append(Case(*args, **kwargs))


def _still(rel: str, kind: str) -> Callable[[Path], None]:
    def check(d: Path) -> None:
        assert mk.kind_of(d / rel) == kind, f"{rel} is no longer a {kind}"
    return check


def _absent(*rels: str) -> Callable[[Path], None]:
    def check(d: Path) -> None:
        present = [r for r in rels if (d / r).exists() or (d / r).is_symlink()]
        assert not present, f"created: {present}"
    return check


def _victim(d: Path) -> Path:
    v = d / "victim.txt"
    v.write_text("precious\n")
    return v


def _victim_intact(d: Path) -> None:
    assert (d / "victim.txt").read_text() == "precious\n"


# ---- 1. result paths that are not regular files --------------------------------------------
_KINDS = ("fifo", "dir", "symlink", "device")


def _target(d: Path, rel: str, kind: str) -> None:
    mk.not_regular(d / rel, kind, _victim(d) if kind == "symlink" else None)


def _after_target(rel: str, kind: str) -> Callable[[Path], None]:
    def check(d: Path) -> None:
        _still(rel, kind)(d)
        if kind == "symlink":
            _victim_intact(d)
    return check


for _kind in _KINDS:
    for _file in ("results.csv", "summary.json"):
        def _run_setup(d: Path, kind: str = _kind, name: str = _file) -> list[str]:
            g = mk.graph(d)
            _target(d, f"out/{name}", kind)
            return ["run", str(g), "--out", str(d / "out")]
        case(f"run-{_file}-is-{_kind}", _run_setup, 2, (f"out/{_file}", "expected a regular file"),
             after=_after_target(f"out/{_file}", _kind), needs_root=_kind == "device")

    def _export_setup(d: Path, kind: str = _kind) -> list[str]:
        g = mk.graph(d)
        _target(d, "x.ssp", kind)
        return ["ssp", "export", str(g), str(d / "x.ssp")]
    case(f"ssp-export-to-{_kind}", _export_setup, 2, ("OUT.ssp", "x.ssp", "expected a regular file"),
         after=_after_target("x.ssp", _kind), needs_root=_kind == "device")

    def _import_setup(d: Path, kind: str = _kind) -> list[str]:
        g = mk.graph(d)
        from orchestrator.ssp import export_ssp
        export_ssp(g, d / "x.ssp")
        _target(d, "y.json", kind)
        return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]
    case(f"ssp-import-to-{_kind}", _import_setup, 2, ("OUT.json", "y.json", "expected a regular file"),
         after=_after_target("y.json", _kind), needs_root=_kind == "device")

    def _sweep_setup(d: Path, kind: str = _kind) -> list[str]:
        mk.graph(d)
        (d / "s.toml").write_text('graph = "g.json"\nstop_time = 0.05\n[grid]\n"osc.x0" = [1.0, 2.0]\n')
        _target(d, "out/results.csv", kind)
        return ["sweep", str(d / "s.toml"), "--out", str(d / "out"), "--workers", "1", "--no-plot"]
    case(f"sweep-table-is-{_kind}", _sweep_setup, 2, ("out/results.csv", "expected a regular file"),
         after=_after_target("out/results.csv", _kind), needs_root=_kind == "device")


# ---- 2. backends from a path: never loaded on a data file's word alone -----------------------
def _evil_mark_absent(d: Path) -> None:
    assert not (d / mk.MARK).exists(), "the evil library's constructor ran"


def _set_evil(d: Path) -> list[str]:
    lib = mk.evil_library(d)
    return ["run", str(mk.encrypted(d)), "--out", str(d / "out"), "--set", f"osc.cipher={lib}"]


case("backend-path-by-set", _set_evil, 2, ("--set osc.cipher", "libcipher_evil.so", "--allow-backend"),
     after=_evil_mark_absent)


def _graph_evil(d: Path) -> list[str]:
    lib = mk.evil_library(d)
    return ["run", str(mk.encrypted(d, cipher=str(lib))), "--out", str(d / "out")]


case("backend-path-in-graph", _graph_evil, 2, ("g.json", "$.components.osc.parameters.cipher", "not allowed"),
     after=_evil_mark_absent)


def _graph_relative(d: Path) -> list[str]:
    mk.evil_library(d)
    return ["run", str(mk.encrypted(d, cipher="./libcipher_evil.so")), "--out", str(d / "out")]


case("backend-relative-path-in-graph", _graph_relative, 2, ("$.components.osc.parameters.cipher", "relative"),
     after=_evil_mark_absent)


def _fmu_default_evil(d: Path) -> list[str]:
    lib = mk.evil_library(d)
    fmu = mk.fmu_with(d, "DuffingEncrypted.fmu", "Evil.fmu",
                      lambda xml: xml.replace('<String start="dyer"/>', f'<String start="{lib}"/>'))

    def edit(g: dict) -> None:
        g["components"]["osc"]["fmu"] = str(fmu)
        g["components"]["osc"]["parameters"].pop("cipher")

    return ["run", str(mk.graph(d, "duffing_encrypted", edit=edit)), "--out", str(d / "out")]


case("backend-path-as-fmu-start-value", _fmu_default_evil, 2, ("start value of cipher", "Evil.fmu"),
     after=_evil_mark_absent)


def _sweep_evil(d: Path) -> list[str]:
    lib = mk.evil_library(d)
    mk.encrypted(d)
    grid = f'[grid]\n"osc.cipher" = ["dyer", "{lib}"]\n'
    (d / "s.toml").write_text(f'graph = "g.json"\nstop_time = 0.05\n{grid}')
    return ["sweep", str(d / "s.toml"), "--out", str(d / "out"), "--workers", "1", "--no-plot"]


case("backend-path-in-sweep-grid", _sweep_evil, 2, ("osc.cipher", "not allowed"), after=_evil_mark_absent)


def _ssp_evil(d: Path) -> list[str]:
    lib = mk.evil_library(d)
    from orchestrator.ssp import export_ssp
    g = mk.encrypted(d)
    export_ssp(g, d / "x.ssp")
    mk.rewrite_zip_member(d / "x.ssp", "SystemStructure.ssd",
                          lambda t: t.replace('String value="dyer"', f'String value="{lib}"'))
    return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]


case("backend-path-in-ssp", _ssp_evil, 2, ("x.ssp", "cipher", "not allowed"),
     after=lambda d: (_evil_mark_absent(d), _absent("y.json", "y_fmus")(d)))


def _allowed_copy(d: Path) -> list[str]:
    lib = mk.dyer_copy(d)
    return ["--allow-backend", str(lib), "run", str(mk.encrypted(d)), "--out", str(d / "out"),
            "--set", f"osc.cipher={lib}"]


case("backend-path-allowed-by-option-runs", _allowed_copy, 0, ("",))


def _allowed_env(d: Path) -> list[str]:
    lib = mk.dyer_copy(d)
    return ["run", str(mk.encrypted(d, cipher=str(lib))), "--out", str(d / "out")]


case("backend-path-allowed-by-environment-runs", _allowed_env, 0, ("",),
     env=lambda d: {"ENCDYN_ALLOW_BACKENDS": str(d / "libcipher_mine.so")})


# ---- 7. a write that fails: no half pair, exit 1 naming the OSError ------------------------
def _full_disk_run(d: Path) -> list[str]:
    mk.full_disk_shim(d, "summary.json")  # results.csv is written first, then the disk is full
    return ["run", str(mk.graph(d)), "--out", str(d / "out")]


case("run-disk-full-at-second-file", _full_disk_run, 1, ("summary.json", "No space left on device", "ENOSPC"),
     after=_absent("out/results.csv", "out/summary.json"), env=lambda d: {"LD_PRELOAD": str(d / "full.so")})
