"""The hostile corpus: each case crafts its inputs in its own directory, names the `encdyn`
command line to run on them, the exit status expected, the words the message must contain
(the culprit: file, field, option) and, where it matters, what must still hold afterwards
(a FIFO still a FIFO, a marker file never created, no half pair of result files)."""

from __future__ import annotations

import socket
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
    stdout: str | None = None  # a file stdout goes to instead (/dev/full)
    no_stderr: bool = False  # started with stderr closed (`2>&-`)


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

    def _audit_setup(d: Path, kind: str = _kind) -> list[str]:
        _target(d, "findings.json", kind)
        return ["audit", str(mk.EXAMPLES / "duffing_split.json"), "--json", str(d / "findings.json")]
    case(f"audit-json-to-{_kind}", _audit_setup, 2, ("--json", "findings.json", "expected a regular file"),
         after=_after_target("findings.json", _kind), needs_root=_kind == "device")

    def _export_setup(d: Path, kind: str = _kind) -> list[str]:
        g = mk.graph(d)
        _target(d, "x.ssp", kind)
        return ["ssp", "export", str(g), str(d / "x.ssp")]
    case(f"ssp-export-to-{_kind}", _export_setup, 2, ("OUT.ssp", "x.ssp", "expected a regular file"),
         after=_after_target("x.ssp", _kind), needs_root=_kind == "device")

    def _import_setup(d: Path, kind: str = _kind) -> list[str]:
        g = mk.graph(d)
        from encdyn.ssp import export_ssp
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
    from encdyn.ssp import export_ssp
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


# ---- 5./6. graph and spec inputs: limits, non-finite numbers, encodings ---------------------
def _graph_edit(edit: Callable[[dict], None], example: str = "duffing_plain") -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        return ["run", str(mk.graph(d, example, edit=edit)), "--out", str(d / "out")]
    return setup


def _exp(**values: object) -> Callable[[dict], None]:
    def edit(g: dict) -> None:
        g["experiment"].update(values)
    return edit


def _raw_graph(text_of: Callable[[str], str]) -> Callable[[Path], list[str]]:
    """A graph whose JSON text is rewritten (NaN, Infinity, huge integers are no json.dumps output)."""
    def setup(d: Path) -> list[str]:
        g = mk.graph(d)
        g.write_text(text_of(g.read_text()))
        return ["run", str(g), "--out", str(d / "out")]
    return setup


for _example in ("duffing_plain", "duffing_encrypted"):
    case(f"run-step-longer-than-the-run-{_example}", _graph_edit(_exp(step=1e300), _example), 2,
         ("$.experiment.step", "longer than the run"), after=_absent("out"))
case("run-spin-not-a-boolean", _graph_edit(_exp(spin="yes", engine="mosaik")), 2,
     ("$.experiment.spin", "expected boolean", '"yes"'), after=_absent("out"))
case("run-too-many-steps", _graph_edit(_exp(stop=1e12)), 2, ("$.experiment", "communication steps",
                                                             "ENCDYN_MAX_STEPS"), after=_absent("out"))
case("run-nan-step", _raw_graph(lambda t: t.replace('"step": 0.01', '"step": NaN')), 2, ("g.json", "NaN"))
case("run-infinity-stop", _raw_graph(lambda t: t.replace('"stop": 0.1', '"stop": Infinity')), 2,
     ("g.json", "Infinity"))
case("run-5000-digit-integer", _raw_graph(lambda t: t.replace('"stop": 0.1', '"stop": 1' + "0" * 5000)), 2,
     ("g.json",))
case("run-nan-criterion", _raw_graph(lambda t: t.replace('"error_percent": 5.0', '"error_percent": NaN')), 2,
     ("g.json", "NaN"), after=_absent("out"))
case("run-deep-json", lambda d: (d.joinpath("g.json").write_text("[" * 100_000 + "]" * 100_000),
                                 ["run", str(d / "g.json")])[1], 2, ("g.json", "nested"))
case("run-65-levels-json", lambda d: (d.joinpath("g.json").write_text('{"a": ' * 65 + "1" + "}" * 65),
                                      ["run", str(d / "g.json")])[1], 2, ("g.json", "nested"))
case("run-graph-not-utf8", lambda d: (d.joinpath("g.json").write_bytes(b'{"a": "\xff"}'),
                                      ["run", str(d / "g.json")])[1], 2, ("g.json", "UTF-8"))
case("run-graph-too-large", lambda d: (d.joinpath("g.json").write_text(" " * (17 << 20) + "{}"),
                                       ["run", str(d / "g.json")])[1], 2, ("g.json", "ENCDYN_MAX_DATA_BYTES"))
case("run-graph-is-a-directory", lambda d: (d.joinpath("g.json").mkdir(), ["run", str(d / "g.json")])[1], 2,
     ("g.json", "not a regular file"))
case("run-control-character-in-string", lambda d: _set_run(d, "osc.cipher=dy\x01er", "duffing_encrypted"), 2,
     ("--set osc.cipher", "control characters"))

case("run-set-unknown-variable", lambda d: _set_run(d, "osc.lamda=1"), 2,
     ("--set osc.lamda", "not a variable", "parameter of DuffingPlain", "alpha", "x0"))


def _set_run(d: Path, assignment: str, example: str = "duffing_plain") -> list[str]:
    return ["run", str(mk.graph(d, example)), "--out", str(d / "out"), "--set", assignment]


def _fmu_path(value: Callable[[Path], str]) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        def edit(g: dict) -> None:
            g["components"]["osc"]["fmu"] = value(d)
        return ["run", str(mk.graph(d, edit=edit)), "--out", str(d / "out")]
    return setup


case("run-fmu-is-a-directory", _fmu_path(lambda d: (d.joinpath("x.fmu").mkdir(), str(d / "x.fmu"))[1]), 2,
     ("$.components.osc.fmu", "not a regular file"))
case("run-fmu-is-a-device", _fmu_path(lambda d: "/dev/null"), 2,
     ("$.components.osc.fmu", "not a regular file"))


def _bomb(d: Path) -> str:
    """An FMU whose archive holds a member of 2 GiB of zeros (a few MB compressed)."""
    import zipfile
    fmu = d / "bomb.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", "<x/>")
        with z.open("binaries/linux64/big.bin", "w", force_zip64=True) as f:
            chunk = bytes(1 << 24)
            for _ in range(65):
                f.write(chunk)
    return str(fmu)


case("run-fmu-zip-bomb", _fmu_path(_bomb), 2, ("bomb.fmu", "uncompressed size", "ENCDYN_MAX_ARCHIVE_BYTES"))


def _many_entries(d: Path) -> str:
    import zipfile
    fmu = d / "many.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        for i in range(10_001):
            z.writestr(f"e{i}", b"")
    return str(fmu)


def _infinite_default(d: Path) -> list[str]:
    """DuffingPlain whose model description gives x0 the start value 1e999 (inf), left unset."""
    import zipfile
    fmu = mk.fmu_with(d, "DuffingPlain.fmu", "Inf.fmu", lambda xml: xml.replace(
        'description="initial position">\n      <Real start="1.0"/>',
        'description="initial position">\n      <Real start="1e999"/>'))
    assert b"1e999" in zipfile.ZipFile(fmu).read("modelDescription.xml")

    def edit(g: dict) -> None:
        g["components"]["osc"]["fmu"] = str(fmu)
        g["components"]["osc"]["parameters"].pop("x0")
    return ["run", str(mk.graph(d, edit=edit)), "--out", str(d / "out")]


case("run-fmu-start-value-not-finite", _infinite_default, 2,  # it was scipy's traceback, exit 1
     ("Inf.fmu", "parameter 'x0'", "not a finite number"), after=_absent("out"))


def _split_step_of_two_samples(d: Path) -> list[str]:
    """teleop_split stepped at 2 Ts: a key holder makes one round trip per step, so it must refuse."""
    def edit(g: dict) -> None:
        g["experiment"].update(step=0.008, stop=0.096)
        g["reference"]["graph"] = str(mk.EXAMPLES / g["reference"]["graph"])
        g["components"]["cloud"]["parameters"]["publicFile"] = str(mk.EXAMPLES / "keys" / "teleop_split.pub")
    return ["run", str(mk.graph(d, "teleop_split", edit=edit)), "--out", str(d / "out")]


case("run-split-key-holder-step-of-two-sample-times", _split_step_of_two_samples, 1,
     ("component 'site_m'", "is 2 sample times", "h must equal Ts"))


def _sites(sites: dict[str, str], at: dict[str, str] | None = None,
           order: list[str] | None = None) -> Callable[[Path], list[str]]:
    """teleop_plain on the mosaik engine with these sites (and addresses, and step order)."""
    def edit(g: dict) -> None:
        g["experiment"].update(engine="mosaik", algorithm="gauss-seidel")
        if order:
            g["experiment"]["order"] = order
        for name, site in sites.items():
            g["components"][name]["site"] = site
        for name, address in (at or {}).items():
            g["components"][name]["at"] = address
    return _graph_edit(edit, "teleop_plain")


case("run-site-placed-at-two-addresses", _sites({"local": "plants", "remote": "plants"},
                                                 {"local": "127.0.0.1:1"}), 2,
     ("$.components.local.site", "site 'plants'", "'local' at 127.0.0.1:1", "'remote' at none"),
     after=_absent("out"))
case("run-site-named-after-another-component", _sites({"local": "remote"}), 2,
     ("$.components.local.site", "'remote' is the name of a component outside this site"),
     after=_absent("out"))
case("run-sites-that-would-reorder-gauss-seidel",  # controller before the remote plant it reads
     _sites({"local": "x", "controller": "x"}, order=["local", "remote", "controller"]), 2,
     ("$.experiment.order", "local, controller | remote", "remote.x -> controller.xs"), after=_absent("out"))
case("run-at-an-empty-unix-socket-path", _sites({}, {"local": "unix:"}), 2, ("$.components.local.at",),
     after=_absent("out"))
case("run-at-a-unix-socket-path-too-long", _sites({}, {"local": "unix:/" + "s" * 200}), 2,
     ("$.components.local.at", "expected unix:PATH, a socket path of 1..107 bytes without spaces"),
     after=_absent("out"))
case("run-at-a-relative-unix-socket-path", _sites({}, {"local": "unix:evaluator.sock"}), 2,
     ("$.components.local.at", "expected HOST:PORT or unix:/PATH"), after=_absent("out"))
case("run-at-a-unix-socket-path-with-a-space", _sites({}, {"local": "unix:/tmp/a b.sock"}), 2,
     ("$.components.local.at", "expected HOST:PORT or unix:/PATH"), after=_absent("out"))


def _listen_over_victim(d: Path) -> list[str]:
    return ["serve", "--fmus", str(d), "--listen", f"unix:{_victim(d)}", "--once"]


def _listen_over_symlink(d: Path) -> list[str]:
    (d / "link.sock").symlink_to(_victim(d))
    return ["serve", "--fmus", str(d), "--listen", f"unix:{d / 'link.sock'}", "--once"]


case("serve-listen-on-a-unix-path-that-is-a-file", _listen_over_victim, 2,
     ("--listen unix:", "victim.txt exists (expected a path where nothing is"), after=_victim_intact)
def _link_and_victim_intact(d: Path) -> None:
    _still("link.sock", "symlink")(d)
    _victim_intact(d)


case("serve-listen-on-a-unix-path-that-is-a-symlink", _listen_over_symlink, 2,
     ("--listen unix:", "link.sock exists"), after=_link_and_victim_intact)
case("serve-listen-on-an-empty-unix-path", lambda d: ["serve", "--fmus", str(d), "--listen", "unix:"], 2,
     ("--listen: expected unix:PATH",))
case("serve-listen-on-a-unix-path-too-long",
     lambda d: ["serve", "--fmus", str(d), "--listen", "unix:/" + "s" * 200], 2,
     ("--listen: expected unix:PATH, a socket path of 1..107 bytes", "(208 characters)"))


def _stale_socket(d: Path) -> list[str]:
    """The socket a killed serve left: bound, never removed."""
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(d / "stale.sock"))
    return ["serve", "--fmus", str(d), "--listen", f"unix:{d / 'stale.sock'}", "--once"]


case("serve-listen-on-a-stale-socket", _stale_socket, 2, ("--listen unix:", "stale.sock exists", "remove it"),
     after=_still("stale.sock", "socket"))
case("serve-fd-a-standard-stream", lambda d: ["serve", "--fd", "1"], 2,
     ("--fd 1: a standard stream or none", "above 2"))
case("serve-listen-on-a-unix-path-with-a-space",
     lambda d: ["serve", "--fmus", str(d), "--listen", f"unix:{d}/a b.sock"], 2,
     ("--listen: expected unix:PATH, a socket path of 1..107 bytes without spaces",),
     after=_absent("a b.sock"))
case("serve-fd-not-open", lambda d: ["serve", "--fd", "99"], 2, ("--fd 99: Bad file descriptor",))
case("serve-listen-on-a-unix-path-in-a-missing-directory",
     lambda d: ["serve", "--fmus", str(d), "--listen", f"unix:{d}/no/such.sock"], 2,
     ("--listen unix:", "cannot listen there: No such file or directory"), after=_absent("no"))
# ---- who may make a serve do what (docs/distributed.md, "Security") --------------------------

case("serve-listen-without-its-repository", lambda d: ["serve", "--listen", "unix:" + str(d / "s.sock")], 2,
     ("--fmus: missing", "loads nothing from outside its repository"), after=_absent("s.sock"))
case("serve-listen-tcp-without-tls", lambda d: ["serve", "--fmus", str(d), "--listen", "127.0.0.1:0"], 2,
     ("--listen 127.0.0.1:0: TCP without TLS", "--insecure-loopback"))
case("serve-insecure-off-loopback",
     lambda d: ["serve", "--fmus", str(d), "--listen", "0.0.0.0:0", "--insecure-loopback"], 2,
     ("--listen 0.0.0.0:0: TCP without TLS", "on a loopback address only"))
case("serve-tls-on-a-unix-socket",
     lambda d: ["serve", "--fmus", str(d), "--listen", "unix:" + str(d / "s.sock"), "--tls", str(d)], 2,
     ("--tls: only for a TCP --listen",), after=_absent("s.sock"))
case("serve-tls-folder-without-certificates", lambda d: ["serve", "--fmus", str(d), "--tls", str(d)], 2,
     ("encdyn serve --tls", "ca.pem is not a file", "encdyn cert issue"))
case("serve-tls-files-not-all-three",
     lambda d: ["serve", "--fmus", str(d), "--tls-cert", str(d / "cert.pem")], 2,
     ("--tls-cert, --tls-key and --tls-ca go together",))


def _not_a_secret(d: Path) -> list[str]:
    (d / "data.txt").write_text("not a key\n")
    return ["serve", "--fmus", str(d), "--listen", "unix:" + str(d / "s.sock"), "--secret", "M=data.txt"]


case("serve-secret-that-is-no-secret-key", _not_a_secret, 2,
     ("--secret M=data.txt", "is not a secret key file in"), after=_absent("s.sock"))
case("serve-secret-outside-its-repository",
     lambda d: ["serve", "--fmus", str(d), "--listen", "unix:" + str(d / "s.sock"), "--secret",
                "M=/etc/passwd"], 2, ("--secret M=/etc/passwd", "is not a secret key file in"),
     after=_absent("s.sock"))


def _second_ca(d: Path) -> list[str]:
    from encdyn.distributed.tls import init_ca

    init_ca(d / "pki")
    (d / "before").write_bytes((d / "pki" / "ca-key.pem").read_bytes())
    return ["cert", "init", str(d / "pki")]


def _ca_key_unchanged(d: Path) -> None:
    assert (d / "pki" / "ca-key.pem").read_bytes() == (d / "before").read_bytes()
    assert (d / "pki" / "ca-key.pem").stat().st_mode & 0o777 == 0o600


case("cert-init-over-a-ca", _second_ca, 2, ("pki/ca.pem exists", "never overwritten"),
     after=_ca_key_unchanged)
case("cert-issue-without-a-ca", lambda d: ["cert", "issue", "s", "--ca", str(d)], 2,
     ("encdyn cert issue s: --ca", "no CA there"), after=_absent("s"))
case("cert-issue-a-name-with-a-slash", lambda d: ["cert", "issue", "../s", "--ca", str(d)], 2,
     ("expected a name for a folder (no '/')",))


def _plain(edit_plain: dict, engine: str = "mosaik",
           at: str | None = "127.0.0.1:1") -> Callable[[Path], list[str]]:
    """teleop_plain with its controller an ordinary mosaik simulator, edited."""
    def edit(g: dict) -> None:
        g["experiment"]["engine"] = engine
        g["components"]["controller"] = {
            "mosaik": {"model": "Controller", "inputs": ["xm", "vm", "am", "xs", "vs", "as"],
                       "outputs": ["tau_m", "tau_s"], "initial": {"tau_m": 0.0, "tau_s": 0.0}, **edit_plain},
            **({"at": at} if at else {})}
        g.pop("reference", None)
    return _graph_edit(edit, "teleop_plain")


case("run-plain-mosaik-simulator-without-an-address", _plain({}, at=None), 2,
     ("$.components.controller", "'mosaik' without 'at'"), after=_absent("out"))
case("run-plain-mosaik-simulator-on-the-local-engine", _plain({}, engine="local"), 2,
     ("$.components.controller.mosaik", "runs only on the mosaik engine"), after=_absent("out"))
case("run-plain-mosaik-simulator-without-initial-outputs", _plain({"initial": {"tau_m": 0.0}}), 2,
     ("$.components.controller.mosaik.initial", "no value for output 'tau_s'"), after=_absent("out"))
case("run-plain-mosaik-simulator-off-loopback", _plain({}, at="192.0.2.1:5678"), 2,
     ("$.components.controller.at: 192.0.2.1:5678 is reached over TCP without TLS",), after=_absent("out"))

case("run-over-tcp-off-loopback-without-tls", _sites({}, {"controller": "192.0.2.1:7001"}), 2,
     ("$.components.controller.at: 192.0.2.1:7001 is reached over TCP without TLS", "experiment.tls"),
     after=_absent("out"))

case("run-site-name-not-an-identifier", _sites({"local": "a b"}), 2, ("$.components.local.site",),
     after=_absent("out"))


def _no_binary_here(d: Path) -> str:
    """DuffingPlain with its binaries moved to another platform's folder (an FMU built on Windows)."""
    import zipfile
    src, fmu = mk.fmu_dir() / "DuffingPlain.fmu", d / "win.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(fmu, "w") as zout:
        for item in zin.infolist():
            name = item.filename.replace("binaries/linux64/", "binaries/win64/")
            zout.writestr(name, zin.read(item.filename))
    return str(fmu)


case("run-fmu-without-a-binary-for-this-platform", _fmu_path(_no_binary_here), 2,
     ("$.components.osc.fmu", "win.fmu", "no binary for this platform", "win64"), after=_absent("out"))
case("run-fmu-too-many-entries", _fmu_path(_many_entries), 2, ("many.fmu", "number of archive entries"))


def _spec(text: str, name: str = "s.toml") -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        mk.graph(d)
        (d / name).write_text(text)
        return ["sweep", str(d / name), "--out", str(d / "out"), "--workers", "1", "--no-plot"]
    return setup


case("sweep-axis-of-a-billion-values",
     _spec('graph = "g.json"\n[grid]\n"osc.x0" = {start = 0, stop = 1, num = 1000000000}\n'),
     2, ("s.toml", "grid.osc.x0", "ENCDYN_MAX_GRID_POINTS"))
case("sweep-grid-product-too-large",
     _spec('graph = "g.json"\n[grid]\n"osc.x0" = {start = 0, stop = 1, num = 1000}\n'
                                            '"osc.v0" = {start = 0, stop = 1, num = 1000}\n'),
     2, ("s.toml", "number of points", "ENCDYN_MAX_GRID_POINTS"))
case("sweep-point-function-from-the-spec",  # it imported os and called os.system(task) in every worker
     _spec('graph = "g.json"\npoint_function = "os:system"\n[grid]\n"osc.x0" = [1.0]\n'),
     2, ("s.toml", "point_function", "not allowed", "--allow-point-function"), after=_absent("out"))
case("sweep-spec-not-utf8", lambda d: (d.joinpath("s.toml").write_bytes(b'graph = "\xff"\n'),
                                       ["sweep", str(d / "s.toml")])[1], 2, ("s.toml", "UTF-8"))
case("sweep-spec-deep-json", lambda d: (d.joinpath("s.json").write_text("[" * 100_000 + "]" * 100_000),
                                        ["sweep", str(d / "s.json")])[1], 2, ("s.json", "nested"))
case("sweep-spec-deep-toml", lambda d: (d.joinpath("s.toml").write_text("a = " + "[" * 10**5 + "]" * 10**5),
                                        ["sweep", str(d / "s.toml")])[1], 2, ("s.toml", "nested"))


def _locked_sweep(d: Path) -> list[str]:
    """A second sweep on an --out whose lock another process holds (here: the test itself)."""
    import fcntl
    argv = _spec('graph = "g.json"\nstop_time = 0.05\n[grid]\n"osc.x0" = [1.0, 2.0]\n')(d)
    (d / "out").mkdir()
    holder = open(d / "out" / ".lock", "a+")
    holder.write("pid 4242\n")
    holder.flush()
    fcntl.flock(holder, fcntl.LOCK_EX)
    _HELD.append(holder)
    return [*argv, "--resume"]


_HELD: list = []
case("sweep-second-on-one-out", _locked_sweep, 2, ("out", "another sweep", "pid 4242"),
     after=lambda d: (_absent("out/results.csv")(d), [h.close() for h in _HELD]))

# ---- bound ------------------------------------------------------------------------------
for _opt, _value, _key in (("--degree", "1000000000", "BOUND_DEGREE"), ("--lambda", "10000000", "BOUND_BITS"),
                           ("--nu", "10000000", "BOUND_BITS"), ("--terms", str(10**15), "BOUND_TERMS")):
    def _bound(d: Path, opt: str = _opt, value: str = _value) -> list[str]:
        args = {"--lambda": "256", "--nu": "35", "--degree": "3", "--terms": "2", opt: value}
        return ["bound", *[x for kv in args.items() for x in kv]]
    case(f"bound-huge{_opt}", _bound, 2, (_opt, f"ENCDYN_MAX_{_key}"))
case("bound-bfv-huge-degree", lambda d: ["bound", "--scheme", "seal-bfv", "--lambda", "128", "--rho", "20",
     "--rho-prime", "109", "--degree", "1000000000", "--terms", "1"], 2,
     ("--degree", "ENCDYN_MAX_BOUND_DEGREE"))
case("bound-bfv-without-rho", lambda d: ["bound", "--scheme", "seal-bfv", "--lambda", "128", "--degree", "2",
     "--terms", "1"], 2, ("--scheme seal-bfv", "--rho"))
case("bound-bfv-insecure-lambda", lambda d: ["bound", "--scheme", "seal-bfv", "--lambda", "80", "--rho",
     "20", "--rho-prime", "109", "--degree", "2", "--terms", "1"], 2,
     ("lambda = 80", "128, 192 or 256"))
case("cipher-info-seal-modulus-too-big", lambda d: ["cipher", "info", "--scheme", "seal-bfv", "--lambda",
     "128", "--rho", "20", "--rho-prime", "1000"], 2, ("rho_prime = 1000", "HomomorphicEncryption.org"))


# ---- 3. SSP import ----------------------------------------------------------------------
def _two_sources(d: Path) -> list[str]:
    """An .ssp whose two components come from a/Duffing.fmu and b/Duffing.fmu (other FMUs)."""
    import zipfile

    from encdyn.paths import fmu_dir
    from encdyn.ssp import export_ssp
    enc = mk.encrypted(d)
    export_ssp(enc, d / "x.ssp")
    mk.rewrite_zip_member(d / "x.ssp", "SystemStructure.ssd",
                          lambda t: t.replace("resources/DuffingEncrypted.fmu", "a/Duffing.fmu"))
    with zipfile.ZipFile(d / "x.ssp", "a") as z:
        z.write(fmu_dir() / "DuffingEncrypted.fmu", "a/Duffing.fmu")
        z.write(fmu_dir() / "DuffingPlain.fmu", "b/Duffing.fmu")
    return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]


def _keeps_encrypted(d: Path) -> None:
    import json
    import zipfile
    g = json.loads((d / "y.json").read_text())
    fmu = d / g["components"]["osc"]["fmu"]
    with zipfile.ZipFile(fmu) as z:
        assert 'modelName="DuffingEncrypted"' in z.read("modelDescription.xml").decode()


case("ssp-import-two-sources-one-name", _two_sources, 0, ("",), after=_keeps_encrypted)


def _existing_kept(d: Path) -> list[str]:
    from encdyn.ssp import export_ssp
    export_ssp(mk.graph(d), d / "x.ssp")
    (d / "y_fmus").mkdir()
    (d / "y_fmus" / "mine.txt").write_text("keep me\n")
    (d / "y_fmus" / "DuffingPlain.fmu").write_text("not this archive's\n")
    return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]


def _mine_intact(d: Path) -> None:
    assert (d / "y_fmus" / "mine.txt").read_text() == "keep me\n"
    assert (d / "y_fmus" / "DuffingPlain.fmu").read_text() == "not this archive's\n"
    assert sorted(p.name for p in d.iterdir() if p.name.startswith(".")) == []
    _absent("y.json")(d)


case("ssp-import-never-replaces-existing-files", _existing_kept, 2,
     ("y_fmus/DuffingPlain.fmu", "never replaces"),
     after=_mine_intact)


def _bad_annotation(text: str) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        import re

        from encdyn.ssp import export_ssp
        export_ssp(mk.graph(d), d / "x.ssp")
        mk.rewrite_zip_member(d / "x.ssp", "SystemStructure.ssd",
                              lambda t: re.sub(r"(<encdyn:graph[^>]*>)[^<]*(</encdyn:graph>)",
                                               rf"\g<1>{text}\g<2>", t))
        return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]
    return setup


def _nothing_left(d: Path) -> None:
    _absent("y.json", "y_fmus")(d)
    assert [p.name for p in d.iterdir() if p.name.startswith(".")] == []


for _label, _text in (("a-list", "[1, 2]"), ("not-json", "{oops"), ("a-number", "42"),
                      ("experiment-a-string", '{"experiment": "fast"}'),
                      ("record-an-object", '{"record": {}}')):
    case(f"ssp-import-annotation-{_label}", _bad_annotation(_text), 2, ("x.ssp", "annotation"),
         after=_nothing_left)


def _bad_fmu_inside(d: Path) -> list[str]:
    from encdyn.ssp import export_ssp
    export_ssp(mk.graph(d), d / "x.ssp")
    import zipfile
    mk.rewrite_zip_member(d / "x.ssp", "SystemStructure.ssd",
                          lambda t: t.replace("resources/DuffingPlain.fmu", "resources/junk.fmu"))
    with zipfile.ZipFile(d / "x.ssp", "a") as z:
        z.writestr("resources/junk.fmu", b"not a zip")
    return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]


case("ssp-import-component-that-is-no-fmu", _bad_fmu_inside, 2, ("x.ssp", "junk.fmu"), after=_nothing_left)


def _bad_stop(d: Path) -> list[str]:
    from encdyn.ssp import export_ssp
    export_ssp(mk.graph(d), d / "x.ssp")
    mk.rewrite_zip_member(d / "x.ssp", "SystemStructure.ssd",
                          lambda t: t.replace('stopTime="0.1"', 'stopTime="soon"'))
    return ["ssp", "import", str(d / "x.ssp"), str(d / "y.json")]


case("ssp-import-stop-time-not-a-number", _bad_stop, 2, ("x.ssp", "stopTime"), after=_nothing_left)


def _resumed_with(change: str) -> Callable[[Path], list[str]]:
    """A finished two-point sweep, resumed with a spec that differs in `change` only."""
    def setup(d: Path) -> list[str]:
        import subprocess
        import sys
        spec = 'graph = "g.json"\nstop_time = 0.05\ntimeout = 60\n[grid]\n"osc.x0" = [1.0, 2.0]\n'
        argv = _spec(spec)(d)
        first = subprocess.run([str(Path(sys.executable).with_name("encdyn")), *argv], cwd=d,
                               capture_output=True, text=True, env={**_env(), "TMPDIR": str(d / "tmp")})
        assert first.returncode == 0, first.stderr
        old, new = change.split(" -> ")
        (d / "s.toml").write_text(spec.replace(old, new))
        return [*argv, "--resume"]
    return setup


def _env() -> dict[str, str]:
    import os
    return {k: v for k, v in os.environ.items() if k != "ENCDYN_ALLOW_BACKENDS"}


def _rows_run_twice(d: Path) -> None:
    from encdyn.sweep import table
    rows = table.read(d / "out" / "results.csv")
    assert len(rows) == 4, rows  # two stale rows kept, two new ones: nothing reused


for _what, _change in (("stop-time", "stop_time = 0.05 -> stop_time = 0.1"),
                       ("timeout", "timeout = 60 -> timeout = 61"),
                       ("criteria", "[grid] -> [criteria]\nerror_percent = 1.0\n[grid]")):
    case(f"sweep-resume-with-changed-{_what}", _resumed_with(_change), 0, ("",), after=_rows_run_twice)


def _resumed_graph_changed(d: Path) -> list[str]:
    argv = _resumed_with("osc.x0 -> osc.x0")(d)
    data = (d / "g.json").read_text()
    (d / "g.json").write_text(data.replace('"gamma": 0.1', '"gamma": 0.2'))
    return argv


case("sweep-resume-with-changed-graph-content", _resumed_graph_changed, 0, ("",), after=_rows_run_twice)


# ---- 11. cipher parameters the library refuses: exit 2 before any FMU starts ---------------
for _assign, _word in (("osc.lambda=30", "rho' = 36 outside"), ("osc.rhoPrime=2", "nu"),
                       ("osc.resolution=0", "resolution"), ("osc.cipher=nosuch", "nosuch")):
    case(f"run-cipher-parameters-refused-{_assign.split('.')[1].split('=')[0]}",
         lambda d, a=_assign: _set_run(d, a, "duffing_encrypted"), 2,
         ("component 'osc'", "cipher parameters", _word), after=_absent("out"))


# ---- plot ---------------------------------------------------------------------------------
_PLOT_SPEC = ('graph = "g.json"\nstop_time = 0.05\n[grid]\n"osc.x0" = [1.0, 2.0]\n'
              '[plot]\nkind = "curve"\nx = "osc.x0"\ny = "error_l2_percent"\n')


def _swept(d: Path) -> None:
    """A finished two-point sweep in d/out, with its figure."""
    import subprocess
    import sys
    argv = _spec(_PLOT_SPEC)(d)
    argv.remove("--no-plot")
    done = subprocess.run([str(Path(sys.executable).with_name("encdyn")), *argv], cwd=d, capture_output=True,
                          text=True, env={**_env(), "TMPDIR": str(d / "tmp")})
    assert done.returncode == 0, done.stderr


def _plot_over(kind: str) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        _swept(d)
        fig = d / "out" / "figures" / "s-curve.png"
        fig.unlink()
        _target(d, "out/figures/s-curve.png", kind)
        return ["plot", str(d / "out")]
    return setup


for _kind in _KINDS:
    case(f"plot-figure-is-{_kind}", _plot_over(_kind), 2, ("s-curve.png", "expected a regular file"),
         after=_after_target("out/figures/s-curve.png", _kind), needs_root=_kind == "device")


def _plot_with(name: str, data: bytes) -> Callable[[Path], list[str]]:
    """A finished sweep whose file `name` was then replaced by `data`, redrawn."""
    def setup(d: Path) -> list[str]:
        _swept(d)
        (d / "out" / name).write_bytes(data)
        return ["plot", str(d / "out")]
    return setup


case("plot-table-not-utf8", _plot_with("results.csv", b"id,graph\n\xff\xfe,x\n"), 2, ("results.csv", "UTF-8"))
case("plot-sweep-json-not-utf8", _plot_with("sweep.json", b'{"spec": "\xff"}'), 2, ("sweep.json", "UTF-8"))
case("plot-sweep-json-a-list", _plot_with("sweep.json", b'["s.toml"]'), 2, ("sweep.json", "'spec'"))
case("plot-no-sweep-dir", lambda d: ["plot", str(d / "nowhere")], 2, ("nowhere",))

# ---- inspect ------------------------------------------------------------------------------
case("inspect-directory", lambda d: ["inspect", str(d)], 2, ("expected an .fmu file",))
case("inspect-device", lambda d: ["inspect", "/dev/null"], 2, ("/dev/null",))
case("inspect-zip-bomb", lambda d: ["inspect", _bomb(d)], 2, ("bomb.fmu", "ENCDYN_MAX_ARCHIVE_BYTES"))
case("inspect-too-many-entries", lambda d: ["inspect", _many_entries(d)], 2, ("many.fmu", "archive entries"))
case("inspect-deep-graph", lambda d: (d.joinpath("g.json").write_text("[" * 100_000 + "]" * 100_000),
                                      ["inspect", str(d / "g.json")])[1], 2, ("g.json", "nested"))
case("inspect-graph-not-utf8", lambda d: (d.joinpath("g.json").write_bytes(b'{"\xff": 1}'),
                                          ["inspect", str(d / "g.json")])[1], 2, ("g.json", "UTF-8"))
case("inspect-backend-path-in-graph",
     lambda d: ["inspect", str(mk.encrypted(d, cipher=str(mk.evil_library(d))))], 2,
     ("$.components.osc.parameters.cipher", "not allowed"), after=_evil_mark_absent)

# ---- cipher info and keygen ---------------------------------------------------------------
for _args, _word in ((["--lambda", "30"], "rho'"), (["--rho-prime", "2"], "nu"),
                     (["--resolution", "nan"], "resolution"),
                     (["--seed", "-1"], "seed"), (["--lambda", str(10**30)], "lambda"),
                     (["--scheme", "nosuch"], "nosuch"), (["--scheme", "bad name"], "bad name")):
    case(f"cipher-info-{'-'.join(a.strip('-') for a in _args)[:40]}",
         lambda d, a=_args: ["cipher", "info", *a], 2, (_word,))


def _keygen_to(kind: str) -> Callable[[Path], list[str]]:
    def setup(d: Path) -> list[str]:
        _target(d, "k.key", kind)
        return ["cipher", "keygen", "--scheme", "dyer", "--seed", "1", "--out", str(d / "k.key")]
    return setup


for _kind in _KINDS:
    case(f"keygen-to-{_kind}", _keygen_to(_kind), 2, ("k.key",), after=_after_target("k.key", _kind),
         needs_root=_kind == "device")


def _keygen_existing_pub(d: Path) -> list[str]:
    _victim(d).rename(d / "k.key.pub")
    return ["cipher", "keygen", "--scheme", "dyer", "--seed", "1", "--out", str(d / "k.key")]


case("keygen-public-file-exists", _keygen_existing_pub, 2, ("k.key",),
     after=lambda d: (_absent("k.key")(d), _still("k.key.pub", "file")(d)))
case("keygen-bad-parameters", lambda d: ["cipher", "keygen", "--scheme", "dyer", "--lambda", "30", "--out",
                                         str(d / "k.key")], 2, ("rho'",), after=_absent("k.key", "k.key.pub"))


# ---- 9. a worker killed at its timeout leaves no temporary folder (the harness checks TMPDIR) --
def _timed_out_rows(d: Path) -> None:
    from encdyn.sweep import table
    rows = table.read(d / "out" / "results.csv")
    assert [r["failure"] for r in rows] == ["timeout"], rows


def _long_point(d: Path) -> list[str]:
    """One point that outlives its timeout while running its FMU (no reference to compute first)."""
    argv = _spec('graph = "g.json"\nstop_time = 20000.0\ntimeout = 4\n[grid]\n"osc.x0" = [1.0]\n')(d)
    mk.graph(d, edit=lambda g: g.pop("reference"))
    return argv


case("sweep-worker-killed-at-timeout", _long_point, 0, ("",), after=_timed_out_rows)


# ---- 7./11. more user errors with bounded messages naming the culprit ----------------------
case("run-reference-cannot-be-integrated", lambda d: _set_run(d, "osc.x0=1e200"), 2,
     ("g.json", "$.reference", "solve_ivp failed"), after=_absent("out"))
case("run-record-of-500k-entries-not-echoed",
     _graph_edit(lambda g: g.update(record=["osc.x", 5] * 250_000)), 2,
     ("g.json", "$.record", "characters)"))
case("run-component-name-with-a-space",
     _graph_edit(lambda g: g.update(components={"my osc": g["components"]["osc"]})), 2,
     ("$.components", "a name of letters", "my osc"))


# ---- 12. Binary ciphertext wires (FMI 3.0): Binary to Binary, one scheme, one key -----------
def _binary_split(edit: Callable[[dict], None]) -> Callable[[Path], list[str]]:
    """teleop_split_fmi3.json in d (its public file made absolute, no reference), then `edit`."""
    def setup(d: Path) -> list[str]:
        def change(g: dict) -> None:
            g.pop("reference")
            public = mk.EXAMPLES / "keys" / "teleop_split.pub"
            g["components"]["cloud"]["parameters"]["publicFile"] = str(public)
            edit(g)
        return ["run", str(mk.graph(d, "teleop_split_fmi3", edit=change)), "--out", str(d / "out")]
    return setup


def _connect(g: dict, src: str, dst: str) -> None:
    g["connections"] = [c for c in g["connections"] if c["to"] != dst] + [{"from": src, "to": dst}]


def _other_key(g: dict, d: Path) -> None:
    from encdyn import cli

    assert cli.main(["cipher", "keygen", "--scheme", "dyer", "--lambda", "128", "--rho-prime", "32",
                     "--seed", "5", "--out", str(d / "other.key")]) == 0
    g["components"]["site_m"]["parameters"]["keyFile"] = str(d / "other.key")


def _binary_other_key(d: Path) -> list[str]:
    return _binary_split(lambda g: _other_key(g, d))(d)


case("binary-wired-to-a-float", _binary_split(lambda g: _connect(g, "site_m.cxm", "local.tau")), 2,
     ("g.json", "$.connections", "'site_m.cxm' is a Binary ciphertext", "'local.tau' is a Float64",
      "expected Binary to Binary"), after=_absent("out"))
case("binary-wired-to-integer-limbs",
     _binary_split(lambda g: g["components"]["cloud"].update(
         fmu=str(mk.fmu_dir() / "TeleopControllerCloud.fmu"))),
     2, ("'site_m.cxm' is a Binary ciphertext", "'cloud.cxm' is a ciphertext of 22 Integer limbs"),
     after=_absent("out"))
case("binary-wired-across-schemes",
     _binary_split(lambda g: g["components"]["site_m"]["parameters"].update(cipher="plain")), 2,
     ("'site_m.cxm' carries plain ciphertexts (cipher = plain)", "'cloud.cxm' takes dyer ones",
      "publicFile"), after=_absent("out"))
case("binary-wired-across-keys", _binary_other_key, 2,
     ("'site_m.cxm' carries ciphertexts of key", "'cloud.cxm' holds key 7d64190b9df4ae96a1bae058f1d639c4",
      "keyFile"), after=_absent("out"))
case("calculated-parameter-wired-to-an-input",
     _binary_split(lambda g: _connect(g, "site_m.cgm", "cloud.cxm")), 2,
     ("$.connections", "'cloud.cxm' is an input", "expected a parameter: from a calculated parameter"),
     after=_absent("out"))


# ---- reproduce: the committed tables are data, read as such --------------------------------
def _reproduce_table_not_csv(d: Path) -> list[str]:
    """A data table that is no text (not UTF-8): one line naming the file, and no document."""
    (d / "data").mkdir()
    (d / "data" / "fig6.csv").write_bytes(b"graph,duffing.lambda,pass\n\xff\xfe,64,true\n")
    return ["reproduce", "--data", str(d / "data"), "--out", str(d / "doc.md"),
            "--figures", str(d / "figures")]


case("reproduce-data-table-not-csv", _reproduce_table_not_csv, 2, ("fig6.csv", "not a data table"),
     after=_absent("doc.md"))
