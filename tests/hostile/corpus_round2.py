"""The hostile corpus, second round (issue 24): hangs and unbounded resources, tracebacks where a
one-line error belongs, output paths that are not the command's own, and the culprit named in
each message. Every case is added to corpus.CASES and runs through test_hostile_cli."""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Callable
from pathlib import Path

import inputs as mk
from corpus import _KINDS, _absent, _after_target, _bomb, _many_entries, _spec, _swept, _target, case

# ---- the model description: its size and variable count on every path that reads one --------
_VARIABLE = '<ScalarVariable name="extra{}" valueReference="{}" causality="local"><Real/></ScalarVariable>'


def _many_variables(d: Path) -> Path:
    """DuffingEncrypted with 100,001 variables more (6 MB of XML, 0.5 MB zipped)."""
    extra = "".join(_VARIABLE.format(i, 90_000 + i) for i in range(100_001))
    return mk.fmu_with(
        d,
        "DuffingEncrypted.fmu",
        "many.fmu",
        lambda xml: xml.replace("<ModelVariables>", "<ModelVariables>" + extra),
    )


def _huge_comment(d: Path) -> Path:
    """A model description of 17 MB, a comment of blanks: past ENCDYN_MAX_XML_BYTES."""
    return mk.fmu_with(
        d,
        "DuffingEncrypted.fmu",
        "comment.fmu",
        lambda xml: xml.replace("<ModelVariables>", "<!--" + " " * (17 << 20) + "--><ModelVariables>"),
    )


def _not_xml(d: Path) -> Path:
    return mk.fmu_with(
        d, "DuffingEncrypted.fmu", "broken.fmu", lambda xml: xml.replace("<ModelVariables>", "<<")
    )


def _no_description(d: Path) -> Path:
    fmu = d / "empty.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("binaries/readme.txt", "no model description here")
    return fmu


_FMUS: dict[str, tuple[Callable[[Path], Path | str], tuple[str, ...]]] = {
    "100k-variables": (
        _many_variables,
        ("many.fmu", "more than 100,000 model variables", "ENCDYN_MAX_VARIABLES"),
    ),
    "17MB-description": (
        _huge_comment,
        ("comment.fmu", "size of modelDescription.xml", "ENCDYN_MAX_XML_BYTES"),
    ),
    "10001-entries": (_many_entries, ("many.fmu", "number of archive entries", "ENCDYN_MAX_ARCHIVE_ENTRIES")),
    "1GB-member": (_bomb, ("bomb.fmu", "uncompressed size", "ENCDYN_MAX_ARCHIVE_BYTES")),
    "description-not-xml": (_not_xml, ("broken.fmu", "not well-formed XML")),
    "no-description": (_no_description, ("empty.fmu", "no modelDescription.xml")),
}


def _with_fmu(d: Path, fmu: Path | str) -> Path:
    def edit(g: dict) -> None:
        g["components"]["osc"]["fmu"] = str(fmu)

    return mk.graph(d, "duffing_encrypted", edit=edit)


def _run_with(make: Callable[[Path], Path | str]) -> Callable[[Path], list[str]]:
    return lambda d: ["run", str(_with_fmu(d, make(d))), "--out", str(d / "out")]


def _inspect(make: Callable[[Path], Path | str]) -> Callable[[Path], list[str]]:
    return lambda d: ["inspect", str(make(d))]


def _bound(make: Callable[[Path], Path | str]) -> Callable[[Path], list[str]]:
    return lambda d: ["bound", "--lambda", "256", "--nu", "35", "--fmu", str(make(d)), "--output", "y"]


def _sweep_with(make: Callable[[Path], Path | str]) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        _with_fmu(d, make(d))
        (d / "s.toml").write_text('graph = "g.json"\nstop_time = 0.05\n[grid]\n"osc.x0" = [1.0, 2.0]\n')
        return ["sweep", str(d / "s.toml"), "--out", str(d / "out"), "--workers", "1", "--no-plot"]

    return setup


def _ssp_with(make: Callable[[Path], Path | str]) -> Callable[[Path], list[str]]:
    """An .ssp whose component's source is the crafted FMU (an archive inside the archive)."""

    def setup(d: Path) -> list[str]:
        from encdyn.ssp import export_ssp

        export_ssp(mk.graph(d), d / "x.ssp")
        mk.rewrite_zip_member(
            d / "x.ssp",
            "SystemStructure.ssd",
            lambda t: t.replace("resources/DuffingPlain.fmu", "resources/crafted.fmu"),
        )
        with zipfile.ZipFile(d / "x.ssp", "a") as z:
            z.write(make(d), "resources/crafted.fmu")
        return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]

    return setup


for _label, (_make, _words) in _FMUS.items():
    for _cmd, _setup in (
        ("run", _run_with),
        ("inspect", _inspect),
        ("bound-fmu", _bound),
        ("sweep", _sweep_with),
    ):
        case(f"{_cmd}-fmu-{_label}", _setup(_make), 2, _words, after=_absent("out"))
for _label in ("100k-variables", "17MB-description", "description-not-xml", "no-description"):
    _make, _words = _FMUS[_label]
    case(
        f"ssp-import-source-{_label}",
        _ssp_with(_make),
        2,
        ("x.ssp", "resources/crafted.fmu", *_words[1:]),
        after=_absent("y.json", "y_fmus"),
    )


def _low_limit(name: str, value: int) -> Callable[[Path], dict[str, str]]:
    return lambda d: {f"ENCDYN_MAX_{name}": str(value)}


case(
    "inspect-fmu-variables-over-a-lowered-limit",
    lambda d: ["inspect", str(mk.fmu_dir() / "DuffingPlain.fmu")],
    2,
    ("DuffingPlain.fmu", "more than 3 model variables", "ENCDYN_MAX_VARIABLES"),
    env=_low_limit("VARIABLES", 3),
)
case(
    "run-fmu-description-over-a-lowered-limit",
    _run_with(lambda d: mk.fmu_dir() / "DuffingEncrypted.fmu"),
    2,
    ("$.components.osc.fmu", "size of modelDescription.xml", "ENCDYN_MAX_XML_BYTES"),
    env=_low_limit("XML_BYTES", 1000),
    after=_absent("out"),
)
case(
    "inspect-fmu-within-a-raised-limit",
    _inspect(_many_variables),
    0,
    ("",),
    env=_low_limit("VARIABLES", 200_000),
)


# ---- components: a bounded count, and an ordering that is not cubic in them -------------------
def _chain(n: int, name: str = "chain.json") -> Callable[[Path], list[str]]:
    """n plants in a ring, each one's position the next one's force (gauss-seidel: ordered)."""

    def setup(d: Path) -> list[str]:
        fmu = str(mk.fmu_dir() / "TeleopLocalPlant.fmu")
        g = {
            "components": {f"c{i}": {"fmu": fmu} for i in range(n)},
            "connections": [{"from": f"c{i}.x", "to": f"c{(i + 1) % n}.tau"} for i in range(n)],
            "experiment": {"start": 0.0, "stop": 0.01, "step": 0.001, "algorithm": "gauss-seidel"},
            "record": ["c0.x"],
            "criteria": {"error_percent": 5.0, "cycle_time_us": 1e6},
        }
        (d / name).write_text(json.dumps(g))
        return ["inspect", str(d / name)]

    return setup


def _run_chain(n: int) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        return ["run", _chain(n)(d)[1], "--out", str(d / "out")]

    return setup


case(
    "inspect-graph-of-1001-components",
    _chain(1001),
    2,
    ("chain.json", "$.components: number of components", "ENCDYN_MAX_COMPONENTS"),
)
case(
    "run-graph-of-2000-components",
    _run_chain(2000),
    2,
    ("chain.json", "number of components", "ENCDYN_MAX_COMPONENTS"),
    after=_absent("out"),
)
case("inspect-graph-of-1000-components-in-a-ring", _chain(1000), 0, ("",))  # was minutes: cubic ordering
case("run-graph-of-300-components-in-a-ring", _run_chain(300), 0, ("",))


def _ssp_two_names(d: Path) -> list[str]:
    """An .ssp with two Components named 'osc': a dict kept the last one silently."""
    import re

    from encdyn.ssp import export_ssp

    export_ssp(mk.graph(d), d / "x.ssp")

    def twice(t: str) -> str:
        m = re.search(r"<ssd:Component .*?</ssd:Component>", t, re.S)
        assert m
        return t.replace(m.group(0), m.group(0) * 2)

    mk.rewrite_zip_member(d / "x.ssp", "SystemStructure.ssd", twice)
    return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]


case(
    "ssp-import-two-components-of-one-name",
    _ssp_two_names,
    2,
    ("x.ssp", "two components are named 'osc'"),
    after=_absent("y.json", "y_fmus"),
)


# ---- numbers: overflow, float resolution and timeouts, one named error each -------------------
def _raw_experiment(key: str, text: str, example: str = "duffing_plain") -> Callable[[Path], list[str]]:
    """A graph whose experiment's `key` is written as `text` (an integer json.dumps never makes)."""

    def setup(d: Path) -> list[str]:
        g = mk.graph(d, example)
        data = json.loads(g.read_text())
        data["experiment"][key] = "@@"
        g.write_text(json.dumps(data).replace('"@@"', text))
        return ["run", str(g), "--out", str(d / "out")]

    return setup


_HUGE = "1" + "0" * 400
for _key in ("start", "stop", "step"):
    case(
        f"run-{_key}-an-integer-of-401-digits",
        _raw_experiment(_key, _HUGE),
        2,
        ("g.json", f"$.experiment.{_key}", "401 digits", "beyond the range of a float"),
        after=_absent("out"),
    )
case(
    "run-stop-minus-start-beyond-the-float-range",
    lambda d: [
        "run",
        str(mk.graph(d, edit=lambda g: g["experiment"].update(start=-1.7e308, stop=1.7e308, step=1e306))),
        "--out",
        str(d / "out"),
    ],
    2,
    ("g.json", "$.experiment", "stop - start", "beyond the range of a float"),
    after=_absent("out"),
)
case(
    "run-criterion-an-integer-of-401-digits",
    lambda d: _raw_criterion(d),
    2,
    ("g.json", "$.criteria.error_percent", "401 digits"),
    after=_absent("out"),
)


def _raw_criterion(d: Path) -> list[str]:
    g = mk.graph(d)
    g.write_text(g.read_text().replace('"error_percent": 5.0', f'"error_percent": {_HUGE}'))
    return ["run", str(g), "--out", str(d / "out")]


def _raw_parameter(d: Path) -> list[str]:
    g = mk.graph(d)
    g.write_text(g.read_text().replace('"x0": 1.0', f'"x0": {_HUGE}'))
    return ["run", str(g), "--out", str(d / "out")]


case(
    "run-real-parameter-an-integer-of-401-digits",
    _raw_parameter,
    2,
    ("g.json", "$.components.osc.parameters.x0", "401 digits"),
    after=_absent("out"),
)
case(
    "run-set-real-parameter-past-the-float-range",
    lambda d: _set(d, "osc.x0=1e400"),
    2,
    ("--set osc.x0", "finite number"),
    after=_absent("out"),
)


def _set(d: Path, assignment: str, example: str = "duffing_plain") -> list[str]:
    return ["run", str(mk.graph(d, example)), "--out", str(d / "out"), "--set", assignment]


def _times(
    start: float, stop: float, step: float, example: str = "duffing_plain"
) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        g = mk.graph(d, example, edit=lambda g: g["experiment"].update(start=start, stop=stop, step=step))
        return ["run", str(g), "--out", str(d / "out")]

    return setup


for _example in ("duffing_plain", "duffing_encrypted"):
    # a step below the float spacing of start: scipy's "t_eval not properly sorted"
    case(
        f"run-step-below-the-float-resolution-{_example}",
        _times(1e16, 1e16 + 10, 0.01, _example),
        2,
        ("g.json", "$.experiment.step", "below the resolution", "2 apart"),
        after=_absent("out"),
    )
case(
    "run-step-near-the-float-resolution",
    _times(1e12, 1e12 + 1, 0.0001),
    2,
    ("$.experiment.step", "below the resolution"),
    after=_absent("out"),
)
# times near the float maximum: the reference's cos(omega t) overflowed to a math domain error
case(
    "run-times-near-the-float-maximum",
    _times(1.7e308, 1.79e308, 1e306),
    2,
    ("g.json", "$.reference", "duffing-continuous reference", "math domain error"),
    after=_absent("out"),
)
case(
    "run-times-near-the-float-maximum-euler-reference",
    lambda d: [
        "run",
        str(
            mk.graph(
                d,
                edit=lambda g: (
                    g["experiment"].update(start=1.7e308, stop=1.79e308, step=1e306),
                    g["reference"].update(model="duffing-euler"),
                ),
            )
        ),
        "--out",
        str(d / "out"),
    ],
    2,
    ("$.reference", "duffing-euler reference"),
    after=_absent("out"),
)


def _sweep_spec(extra: str) -> Callable[[Path], list[str]]:
    return _spec(f'graph = "g.json"\n{extra}\n[grid]\n"osc.x0" = [1.0, 2.0]\n')


def _nothing_in_out(d: Path) -> None:
    assert not (d / "out").exists() or sorted(p.name for p in (d / "out").iterdir()) == [], sorted(
        p.name for p in (d / "out").iterdir()
    )


for _label, _line, _words in (
    ("timeout-1e308", "timeout = 1e308", ("key 'timeout'", "at most", "got 1e+308")),
    ("timeout-1e10", "timeout = 1e10", ("key 'timeout'", "at most")),
    ("timeout-an-integer-of-401-digits", f"timeout = {_HUGE}", ("key 'timeout'", "401 digits")),
    ("timeout-inf", "timeout = inf", ("key 'timeout'", "finite")),
    ("stop-time-1e300", "stop_time = 1e300", ("key 'stop_time'", "communication steps", "ENCDYN_MAX_STEPS")),
    ("stop-time-an-integer-of-401-digits", f"stop_time = {_HUGE}", ("key 'stop_time'", "401 digits")),
    ("stop-time-before-the-start", "stop_time = -1.0", ("key 'stop_time'", "number > 0")),
    ("stop-time-not-a-multiple-of-the-step", "stop_time = 0.0555", ("key 'stop_time'", "divides")),
    (
        "criterion-an-integer-of-401-digits",
        f"[criteria]\nerror_percent = {_HUGE}",
        ("criteria.error_percent", "401 digits"),
    ),
):
    case(f"sweep-{_label}", _sweep_spec(_line), 2, ("s.toml", *_words), after=_nothing_in_out)
case(
    "sweep-grid-value-an-integer-of-401-digits",
    _spec(f'graph = "g.json"\n[grid]\n"osc.x0" = [{_HUGE}]\n'),
    2,
    ("s.toml", "osc.x0", "401 digits"),
    after=_nothing_in_out,
)
case(
    "sweep-stop-time-near-the-float-resolution",
    _spec('graph = "g.json"\nstop_time = 1e14\n[grid]\n"osc.x0" = [1.0]\n'),
    2,
    ("s.toml", "key 'stop_time'", "ENCDYN_MAX_STEPS"),
    after=_nothing_in_out,
)


# ---- paths: too long, empty, not the command's own ------------------------------------------
_LONG = "/tmp/" + "a" * 5000 + ".fmu"
case(
    "run-fmu-path-of-5000-characters",
    _run_with(lambda d: _LONG),
    2,
    ("$.components.osc.fmu", "File name too long", "(5011 characters)"),
    after=_absent("out"),
)
case(
    "run-fmu-path-of-300-directories",
    _run_with(lambda d: "/" + "/".join(["d" * 20] * 300) + "/x.fmu"),
    2,
    ("$.components.osc.fmu", "File name too long"),
    after=_absent("out"),
)
case("inspect-path-of-5000-characters", lambda d: ["inspect", _LONG], 2, ("File name too long",))
case("bound-fmu-path-of-5000-characters", _bound(lambda d: _LONG), 2, ("--fmu", "File name too long"))
case(
    "sweep-fmu-path-of-5000-characters",
    _sweep_with(lambda d: _LONG),
    2,
    ("$.components.osc.fmu", "File name too long"),
    after=_absent("out"),
)
for _out in ("", ".", "./"):
    case(
        f"keygen-out-{_out or 'empty'}",
        lambda d, o=_out: ["cipher", "keygen", "--scheme", "dyer", "--seed", "1", "--out", o],
        2,
        ("--out", "expected the path of a key file"),
        after=_absent(".pub"),
    )


def _import_into(kind: str) -> Callable[[Path], list[str]]:
    """ssp import where OUT_fmus (y_fmus) is already something that is not a directory of its own."""

    def setup(d: Path) -> list[str]:
        from encdyn.ssp import export_ssp

        export_ssp(mk.graph(d), d / "x.ssp")
        if kind == "file":
            (d / "y_fmus").write_text("precious\n")
        elif kind == "symlink-to-a-directory":
            (d / "elsewhere").mkdir()
            (d / "y_fmus").symlink_to(d / "elsewhere")
        else:
            mk.not_regular(d / "y_fmus", kind, d / "victim.txt")
        return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]

    return setup


def _import_left_alone(kind: str) -> Callable[[Path], None]:
    def check(d: Path) -> None:
        _absent("y.json")(d)
        if kind == "symlink-to-a-directory":
            assert list((d / "elsewhere").iterdir()) == [], "wrote through the symlink"
        else:
            assert mk.kind_of(d / "y_fmus") == {"file": "file"}.get(kind, kind)

    return check


for _kind in ("file", "fifo", "symlink-to-a-directory"):
    case(
        f"ssp-import-out-fmus-is-a-{_kind}",
        _import_into(_kind),
        2,
        ("OUT.json", "y_fmus"),
        after=_import_left_alone(_kind),
    )


def _relative_import(d: Path) -> list[str]:
    """ssp import to a relative OUT.json in a subdirectory (the staged FMUs were looked for in sub/sub/)."""
    from encdyn.ssp import export_ssp

    (d / "sub").mkdir()
    export_ssp(mk.graph(d), d / "sub" / "x.ssp")
    return ["ssp", "import", "sub/x.ssp", "sub/y.json"]


def _imported(d: Path) -> None:
    g = json.loads((d / "sub" / "y.json").read_text())
    assert (d / "sub" / g["components"]["osc"]["fmu"]).is_file()


case("ssp-import-to-a-relative-path-in-a-subdirectory", _relative_import, 0, ("",), after=_imported)


def _figure_spec(d: Path) -> list[str]:
    argv = _spec(
        'graph = "g.json"\nstop_time = 0.05\n[grid]\n"osc.x0" = [1.0, 2.0]\n'
        '[plot]\nkind = "curve"\nx = "osc.x0"\ny = "error_l2_percent"\n'
    )(d)
    argv.remove("--no-plot")
    return argv


def _sweep_figure_is(kind: str) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        argv = _figure_spec(d)
        _target(d, "out/figures/s-curve.png", kind)
        return argv

    return setup


def _no_point_ran(after: Callable[[Path], None]) -> Callable[[Path], None]:
    def check(d: Path) -> None:
        after(d)
        _absent("out/results.csv", "out/sweep.json")(d)

    return check


for _kind in _KINDS:  # refused before the sweep, not after every point ran (docs/cli.md)
    case(
        f"sweep-figure-is-{_kind}-before-any-point",
        _sweep_figure_is(_kind),
        2,
        ("s-curve.png", "expected a regular file"),
        after=_no_point_ran(_after_target("out/figures/s-curve.png", _kind)),
        needs_root=_kind == "device",
    )


def _own_dir_is(sub: str, kind: str, command: str) -> Callable[[Path], list[str]]:
    """A sweep (or a plot of a finished one) whose out/<sub> is a symlink to a directory or a file."""

    def setup(d: Path) -> list[str]:
        if command == "plot":
            _swept(d)
            import shutil

            shutil.rmtree(d / "out" / sub, ignore_errors=True)
            argv = ["plot", str(d / "out")]
        else:
            argv = (
                _figure_spec(d)
                if sub == "figures"
                else _spec(
                    'graph = "g.json"\nstop_time = 0.05\nsave_series = true\n[grid]\n"osc.x0" = [1.0]\n'
                )(d)
            )
        (d / "out").mkdir(exist_ok=True)
        if kind == "symlink":
            (d / "elsewhere").mkdir()
            (d / "out" / sub).symlink_to(d / "elsewhere")
        else:
            (d / "out" / sub).write_text("precious\n")
        return argv

    return setup


def _elsewhere_empty(d: Path) -> None:
    assert not (d / "elsewhere").exists() or list((d / "elsewhere").iterdir()) == [], "wrote through it"


for _sub, _cmd in (("figures", "sweep"), ("series", "sweep"), ("figures", "plot")):
    for _kind in ("symlink", "file"):
        case(
            f"{_cmd}-{_sub}-dir-is-a-{_kind}",
            _own_dir_is(_sub, _kind, _cmd),
            2,
            (f"out/{_sub}", "a symlink" if _kind == "symlink" else "not a directory"),
            after=_elsewhere_empty,
        )


def _run_plot_over(name: str, kind: str) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        g = mk.graph(d)
        _target(d, f"out/{name}", kind)
        return ["run", str(g), "--out", str(d / "out"), "--plot"]

    return setup


for _name in ("time_series.png", "phase_osc.png"):
    for _kind in ("fifo", "symlink", "dir"):
        case(
            f"run-plot-{_name.split('.')[0]}-is-{_kind}",
            _run_plot_over(_name, _kind),
            2,
            (f"out/{_name}", "expected a regular file"),
            after=lambda d, n=_name, k=_kind: (
                _after_target(f"out/{n}", k)(d),
                _absent("out/results.csv", "out/summary.json")(d),
            ),
        )


# ---- FIFOs where a regular file is read ------------------------------------------------------
def _fifo(d: Path, name: str) -> Path:
    os.mkfifo(d / name)
    return d / name


case(
    "cipher-info-on-a-fifo",
    lambda d: ["cipher", "info", str(_fifo(d, "k.pub"))],
    2,
    ("k.pub", "not a regular file"),
    after=lambda d: _still_fifo(d, "k.pub"),
)


def _still_fifo(d: Path, name: str) -> None:
    assert mk.kind_of(d / name) == "fifo"


def _split_with(kind: str) -> Callable[[Path], list[str]]:
    """duffing_split whose keyless evaluator's publicFile is a FIFO or a directory: the FMU's open()
    of the FIFO blocked the run inside fmi2EnterInitializationMode, where SIGTERM was lost."""

    def setup(d: Path) -> list[str]:
        target = d / "k.pub"
        os.mkfifo(target) if kind == "fifo" else target.mkdir()

        def edit(g: dict) -> None:
            g["components"]["cloud"]["parameters"]["publicFile"] = str(target)
            g["reference"]["graph"] = str(mk.EXAMPLES / g["reference"]["graph"])

        return ["run", str(mk.graph(d, "duffing_split", edit=edit)), "--out", str(d / "out")]

    return setup


for _kind in ("fifo", "dir"):
    case(
        f"run-public-key-file-is-a-{_kind}",
        _split_with(_kind),
        2,
        ("$.components.cloud.parameters.publicFile", "k.pub", "not a regular file"),
        after=_absent("out"),
    )


def _set_public_fifo(d: Path) -> list[str]:
    def edit(g: dict) -> None:
        g["reference"]["graph"] = str(mk.EXAMPLES / g["reference"]["graph"])
        g["components"]["cloud"]["parameters"]["publicFile"] = str(mk.EXAMPLES / "keys" / "duffing_split.pub")

    return [
        "run",
        str(mk.graph(d, "duffing_split", edit=edit)),
        "--out",
        str(d / "out"),
        "--set",
        f"cloud.publicFile={_fifo(d, 'k.pub')}",
    ]


case(
    "run-set-public-key-file-to-a-fifo",
    _set_public_fifo,
    2,
    ("$.components.cloud.parameters.publicFile", "not a regular file"),
    after=_absent("out"),
)


# ---- a results table that is not one ---------------------------------------------------------
def _plot_table(data: bytes) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        _swept(d)
        (d / "out" / "results.csv").write_bytes(data)
        return ["plot", str(d / "out")]

    return setup


for _label, _data, _word in (
    ("garbage", b"lorem ipsum\ndolor sit amet\n", "lacks id"),
    ("header-without-results", b"id,graph\nabc,g.json\n", "lacks pass"),
    ("nul-bytes", b"id,pass\x00\n\x00\x00\n", "results.csv"),
    ("one-field-of-200k", b"id," + b"x" * 200_000 + b"\n", "results.csv"),
    ("binary", bytes(range(1, 128)) * 10 + b"\n", "results.csv"),
):
    case(f"plot-results-table-{_label}", _plot_table(_data), 2, ("results.csv", _word))


# ---- standard streams ------------------------------------------------------------------------
for _argv_of, _label in (
    (lambda d: ["cipher", "info", "--seed", "1"], "cipher-info"),
    (lambda d: ["inspect", str(mk.fmu_dir() / "DuffingPlain.fmu")], "inspect"),
    (lambda d: ["bound", "--lambda", "256", "--nu", "35", "--degree", "3", "--terms", "2"], "bound"),
    (lambda d: ["run", str(mk.graph(d)), "--out", str(d / "out")], "run"),
):
    case(
        f"{_label}-stdout-on-dev-full",
        _argv_of,
        1,
        ("cannot write its output", "No space left on device", "ENOSPC"),
        stdout="/dev/full",
    )


def _results_written(d: Path) -> None:
    summary = json.loads((d / "out" / "summary.json").read_text())
    assert summary["pass"] is True and (d / "out" / "results.csv").is_file()


case(
    "run-with-stderr-closed",
    lambda d: ["run", str(mk.graph(d)), "--out", str(d / "out")],
    0,
    (),
    no_stderr=True,
    after=_results_written,
)
case(
    "run-with-stderr-closed-and-a-bad-graph",
    lambda d: ["run", str(d / "missing.json")],
    2,
    (),
    no_stderr=True,
)


# ---- long values are quoted in part -----------------------------------------------------------
_LONG_VALUE = "x" * 100_000
for _label, _assignment, _example, _words in (
    (
        "value",
        f"osc.x0={_LONG_VALUE}",
        "duffing_plain",
        ("--set osc.x0", "x0 is a Real parameter", "(100002 characters)"),
    ),
    ("name", f"osc.{_LONG_VALUE}=1", "duffing_plain", ("--set osc.", "characters)", "is not a variable")),
    ("component", f"{_LONG_VALUE}.x0=1", "duffing_plain", ("--set ", "characters)", "no component")),
    ("without-equals", _LONG_VALUE, "duffing_plain", ("--set ", "characters)", "expected COMP.PARAM=VALUE")),
    (
        "boolean",
        f"osc.diagnose={_LONG_VALUE}",
        "duffing_encrypted",
        ("--set osc.diagnose", "Boolean", "characters)"),
    ),
):
    case(
        f"run-set-{_label}-of-100k-characters",
        lambda d, a=_assignment, e=_example: _set(d, a, e),
        2,
        _words,
        after=_absent("out"),
    )
case(
    "sweep-grid-value-of-100k-characters",
    _spec(f'graph = "g.json"\n[grid]\n"osc.x0" = ["{_LONG_VALUE}"]\n'),
    2,
    ("s.toml", "osc.x0", "characters)"),
    after=_nothing_in_out,
)


# every command given a path too long for any system call: one line, the path cut (exit 2)
_LONG_STEM = "/tmp/" + "b" * 5000
for _label, _argv in (
    ("ssp-import", ["ssp", "import", _LONG_STEM + ".ssp", "y.json"]),
    ("ssp-export", ["ssp", "export", _LONG_STEM + ".json", "x.ssp"]),
    ("sweep", ["sweep", _LONG_STEM + ".toml"]),
    ("plot", ["plot", _LONG_STEM]),
    ("run", ["run", _LONG_STEM + ".json"]),
    ("inspect-graph", ["inspect", _LONG_STEM + ".json"]),
    ("cipher-info", ["cipher", "info", _LONG_STEM + ".pub"]),
    ("run-out", None),
):
    case(
        f"{_label}-path-of-5000-characters",
        (lambda d, a=_argv: a) if _argv else (lambda d: ["run", str(mk.graph(d)), "--out", _LONG_STEM]),
        2,
        ("bbbb", "characters)"),
    )
