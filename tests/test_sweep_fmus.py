"""The sweep engine and the predictor on the real encrypted Duffing FMU. Expected verdicts are
worked out by hand from the scheme's bounds (comments), not taken from a previous run."""

from __future__ import annotations

import ctypes
import json
import math

import pytest

from encdyn.cli import main
from encdyn.errors import UserError
from encdyn.graph import load
from encdyn.paths import REPO_ROOT
from encdyn.sweep import engine, labels, point, predict, table
from encdyn.sweep import spec as specs
from encdyn.sweep.task import PointTask

GRAPH = REPO_ROOT / "examples" / "studies" / "graphs" / "duffing_encrypted.json"
# (lambda, nu) -> expected failure. Delta = 0.005; v leaves the FMU at scale 3, |v| <= 0.6, so
# |m| <= 0.6 / 0.005^3 ~ 2^22.2; a degree-3 product of fresh ciphertexts carries noise ~ kappa^6.
EXPECTED = {
    (256, 35): None,  # 2^22 < kappa/2 ~ 2^33; noise 2^(6*35) = 2^210 < p/2 = 2^254
    (128, 35): "noise_overflow",  # noise 2^210 > p/2 = 2^126
    (256, 16): "plaintext_overflow",  # |m| ~ 2^22 > kappa/2 ~ 2^14
}


def crashing_point(data):
    """The real point, then a segfault: the worker dies after its FMU ran."""
    point.run_point(data)
    ctypes.string_at(0)


def counting_point(task):
    row = point.run_point(task)
    row["reason"] = f"extractions={point.worker_cache().extractions}"
    return row


def small_spec(tmp_path, **extra):
    raw = {"graph": str(GRAPH), "stop_time": 2.0, "timeout": 60,
           "points": [{"duffing.lambda": lam, "duffing.nu": nu} for lam, nu in EXPECTED], **extra}
    return specs.parse(raw, tmp_path / "s.toml")


def test_real_fmu_sweep_with_a_crashing_point(built_fmu_dir, tmp_path):
    spec = small_spec(tmp_path)
    crash = specs.Variant({"duffing.lambda": 256, "duffing.nu": 30}, None, None, f"{__name__}:crashing_point")
    spec = specs.SweepSpec(**{**vars(spec), "points": (*spec.points, crash)})
    out = engine.run_sweep(spec, tmp_path / "out", workers=2, progress=False)
    rows = table.read(out.table)
    assert len(rows) == 4
    by = {(int(r["duffing.lambda"]), int(r["duffing.nu"])): r for r in rows}
    assert by[(256, 30)]["failure"] == "crash" and "SIGSEGV" in by[(256, 30)]["reason"]
    for key, failure in EXPECTED.items():
        r = by[key]
        assert r["pass"] == ("true" if failure is None else "false"), (key, r["reason"])
        assert (r["overflow_first"] or None) == failure, key
    good = by[(256, 35)]
    assert float(good["error_l2_percent"]) < 1.0
    assert good["unclassified_decryptions"] == "0"  # diagnosis on: every decryption was classified
    assert int(good["modulus_bits"]) == 256 * 256 // 36  # floor(lambda^2 / rho')


def test_one_extraction_per_worker_and_resume(built_fmu_dir, tmp_path):
    spec = small_spec(tmp_path, point_function=f"{__name__}:counting_point")
    first = engine.run_sweep(spec, tmp_path / "out", workers=1, progress=False, limit=1)
    assert first.ran == 1
    done = table.read(first.table)[0]
    again = engine.run_sweep(spec, tmp_path / "out", workers=1, progress=False, resume=True)
    assert (again.skipped, again.ran) == (1, 2)
    rows = table.read(again.table)
    assert rows[0] == done  # the finished point was kept, not redone
    assert [r["reason"] for r in rows[1:]] == ["extractions=1", "extractions=1"]  # one worker, one unzip


def test_predictor_on_the_measured_grid(built_fmu_dir, tmp_path):
    p = predict.build(GRAPH)
    (comp,) = p.components
    assert (comp.poly.degree, comp.poly.terms, comp.poly.source) == (3, 5, "modelDescription.xml")
    # the largest encrypted factor is alpha = delta = 1 (and x0 = 1): F = 1 / 0.005 = 200
    pred = p.predict({"duffing.lambda": 256, "duffing.nu": 35})
    assert pred.log2_factor == pytest.approx(math.log2(200))
    # eq. (1) at lambda=256, nu=35, d=3, n=5: L = 2^(34/3)/6 = 430 > 200, R > 0: pass
    assert pred.passed and pred.minimum == "L"
    # lambda=128: R = 2^(127/3)/6 - 2^68 < 0: the R side, no value can be evaluated
    assert p.predict({"duffing.lambda": 128, "duffing.nu": 35}).failure == "noise_overflow"
    # nu=16: L = 2^5/6 = 5.3 < 200
    assert p.predict({"duffing.lambda": 256, "duffing.nu": 16}).failure == "plaintext_overflow"
    # the decryption bounds: v at scale 3 is ~2^22 (>= nu - 2 = 14 at nu = 16); its noise is below
    # 5 * 2^(6 nu) = 2^212.3 at nu = 35, past p/2 = 2^126 at lambda = 128 but not 2^254 at 256
    for (lam, nu), failure in EXPECTED.items():
        assert p.predict({"duffing.lambda": lam, "duffing.nu": nu}, method="bounds").failure == failure
    measured = {k: v is None for k, v in EXPECTED.items()}
    pairs = [(p.predict({"duffing.lambda": lam, "duffing.nu": nu}).passed, ok)
             for (lam, nu), ok in measured.items()]
    assert predict.agreement(pairs) == 1.0


def test_prepared_graph_takes_whole_periods(built_fmu_dir):
    # omega = pi: one period is 2 s, three are 6 s (600 steps of 10 ms)
    g = point.prepared_graph(GRAPH, stop_periods=(math.pi, 3.0))
    assert g["experiment"]["stop"] == pytest.approx(6.0, abs=1e-12)
    assert g["components"]["duffing"]["fmu"].startswith("/")


def test_a_point_loads_its_graph_once_and_records_the_counters(built_fmu_dir, monkeypatch):
    loads = []
    real = load._Loader.load

    def counted(self, *args):
        loads.append(self.name)
        return real(self, *args)

    monkeypatch.setattr(load._Loader, "load", counted)
    task = PointTask(id="p", function="encdyn.sweep.point:run_point", graph=str(GRAPH), algorithm=None,
                     overrides={"duffing.lambda": 256, "duffing.rhoPrime": 36}, stop_time=0.5)
    g = point.point_graph(task)
    assert {"duffing.overflowPlaintext", "duffing.overflowNoise"} <= {str(r) for r in g.record}
    assert g.components["duffing"].parameters["rhoPrime"] == 36 and g.stop == 0.5
    loads.clear()
    monkeypatch.setattr(point, "_cache", None)  # a worker's cache of its own, closed here: no instance
    try:                                        # outlives the test (test_master counts them)
        row = point.run_point(task)
    finally:
        point.worker_cache().close()
    assert len(loads) == 1  # the model reference needs no graph of its own
    assert row["pass"] and row["overflow_plaintext"] == 0 and row["overflow_noise"] == 0


def test_axis_labels_come_from_the_model_descriptions(built_fmu_dir):
    spec = specs.parse({"graph": str(GRAPH), "grid": {"duffing.lambda": [128], "duffing.nu": [30],
                                                      "duffing.resolution": [0.005]}}, REPO_ROOT / "s.toml")
    assert labels.column_labels(spec) == {
        "duffing.lambda": "lambda: bits of the secret prime p (duffing.lambda)",  # whole: short enough
        "duffing.nu": "nu = rho' - rho, bits (duffing.nu)",  # not a variable: nu = rhoPrime - rho
        "duffing.resolution": "encoder resolution Delta (duffing.resolution)",  # up to its ':'
    }


def test_whole_steps_round_the_stop_time_to_the_step(built_fmu_dir):
    # the graph runs 20 s: the nearest whole number of steps is 667 of 0.03 s (20.01 s), 286 of 0.07 s
    for step, n in ((0.03, 667), (0.07, 286)):
        g = point.prepared_graph(GRAPH, step=step, whole_steps=True)
        assert g["experiment"]["stop"] == pytest.approx(n * step, abs=1e-12)
    assert point.prepared_graph(GRAPH, step=0.03)["experiment"]["stop"] == 20.0  # not asked: unchanged
    raw = {"graph": str(GRAPH), "whole_steps": True}
    assert specs.parse(raw, REPO_ROOT / "s.toml").whole_steps
    with pytest.raises(UserError, match="key 'whole_steps': expected true or false"):
        specs.parse({**raw, "whole_steps": 1}, REPO_ROOT / "s.toml")


@pytest.mark.parametrize("params, message", [
    ({"duffing.lamda": [128]},
     "parameter 'duffing.lamda': 'lamda' is not a parameter of component 'duffing'"),
    ({"osc.lambda": [128]}, "parameter 'osc.lambda': no component 'osc'"),
    ({"duffing.lambda": ["a", 192]}, "parameter 'duffing.lambda': lambda is an Integer parameter, got 'a'"),
    ({"duffing.nu": [24.5]}, "parameter 'duffing.nu': nu = rho' - rho is an integer, got 24.5"),
    ({"duffing.x": [1.0]}, "'x' is not a parameter of component 'duffing'"),
])
def test_a_bad_grid_parameter_fails_the_sweep_before_any_point(built_fmu_dir, tmp_path, capsys,
                                                               params, message):
    # before: every point ran into the same error row, then the figures died on the missing column
    grid = {"duffing.lambda": [128], "duffing.nu": [24], **params}
    spec = tmp_path / "s.json"
    spec.write_text(json.dumps({"graph": str(GRAPH), "stop_time": 0.1, "grid": grid,
                                "plot": {"x": "duffing.nu", "y": "duffing.lambda"}}))
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err and str(spec) in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("extra, key", [
    ({"metrics": {"amp": {"var": "duffing.xx", "op": "rms"}}}, "metrics.amp.var"),
    ({"continuation": {"param": "duffing.omega", "values": [1.0, 1.2], "carry": {"duffing.x0": "duffing.X"}}},
     "continuation.carry.duffing.x0"),
])
def test_a_metric_of_an_unrecorded_variable_fails_the_sweep_before_any_point(built_fmu_dir, tmp_path, capsys,
                                                                             extra, key):
    # before: every point failed with "error: KeyError: 'duffing.xx'"
    spec = tmp_path / "s.json"
    grid = {"duffing.nu": [24]}
    spec.write_text(json.dumps({"graph": str(GRAPH), "stop_time": 0.1, "grid": grid, **extra}))
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{spec}: key '{key}': expected a variable" in err and "Traceback" not in err
    assert "(duffing.overflowNoise, duffing.overflowPlaintext, duffing.v, duffing.x)" in err
    assert not (tmp_path / "out").exists()


def test_no_plot_keeps_the_prediction(built_fmu_dir, tmp_path):
    """The engine records the prediction in sweep.json; --no-plot only leaves out the figures."""
    from encdyn.cli import main

    raw = {"graph": str(GRAPH), "stop_time": 2.0, "timeout": 60,
           "points": [{"duffing.lambda": lam, "duffing.nu": nu} for lam, nu in EXPECTED],
           "plot": {"x": "duffing.nu", "y": "duffing.lambda"}}
    spec = tmp_path / "s.json"
    spec.write_text(json.dumps(raw))
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--no-plot", "--quiet"]) == 0
    meta = json.loads((out / "sweep.json").read_text())
    # both methods predict all three measured verdicts (test_predictor_on_the_measured_grid)
    assert meta["prediction"]["eq1"] == {"agreement": 1.0, "points": 3, "disagree": []}
    assert meta["prediction"]["bounds"] == {"agreement": 1.0, "points": 3, "disagree": []}
    assert "figures" not in meta and not (out / "figures").exists()


def test_a_split_graphs_key_files_are_found_from_any_working_directory(tmp_path, monkeypatch):
    # the evaluator's publicFile is relative to its graph (examples/keys/), a value the spec gives
    # is relative to the spec: neither to where the sweep was started
    (tmp_path / "study" / "keys").mkdir(parents=True)
    pub = REPO_ROOT / "examples" / "keys" / "duffing_split.pub"
    (tmp_path / "study" / "keys" / "mine.pub").write_bytes(pub.read_bytes())
    graph = str(REPO_ROOT / "examples" / "duffing_split.json")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    raw = {"graph": graph, "stop_time": 0.1, "grid": {"cloud.publicFile": ["keys/mine.pub"]}}
    for i, given in enumerate(({"graph": graph, "stop_time": 0.1, "grid": {"sensor.Ts": [0.01]}}, raw)):
        spec = specs.parse(given, tmp_path / "study" / "s.toml")
        out = engine.run_sweep(spec, tmp_path / "study" / f"out{i}", workers=1, progress=False)
        rows = table.read(out.table)
        assert [(r["pass"], r["failure"]) for r in rows] == [("true", "")], rows[0]["reason"]


def test_sigterm_stops_a_sweep_and_its_workers_as_ctrl_c_does(tmp_path):
    import contextlib
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    from encdyn.distributed.processes import Lines

    (tmp_path / "tmp").mkdir()
    spec = tmp_path / "s.toml"  # far more points than the test waits for
    spec.write_text(f'graph = "{GRAPH}"\nstop_time = 20.0\n[grid]\n"duffing.lambda" = [192, 256]\n'
                    '"duffing.nu" = { start = 16, stop = 50, step = 1 }\n')
    cmd = [sys.executable, "-m", "encdyn.cli", "sweep", str(spec), "--out", str(tmp_path / "out"),
           "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            env={**os.environ, "TMPDIR": str(tmp_path / "tmp")})
    assert proc.stdout is not None
    lines, deadline = Lines(proc.stdout.fileno()), time.monotonic() + 120
    while " points, " not in (line := lines.next(deadline)):
        assert line, "the sweep did not start"
    table = tmp_path / "out" / "results.csv"
    while time.monotonic() < deadline:  # a row: both workers have started (the second before it)
        with contextlib.suppress(OSError):
            if len(table.read_text().splitlines()) > 1:
                break
    workers = {int(pid) for task in Path(f"/proc/{proc.pid}/task").iterdir()
               for pid in (task / "children").read_text().split()}
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 143 and b"encdyn sweep: terminated" in out
    assert len(workers) >= 2 and all(not Path(f"/proc/{pid}").exists()  # or dead, not yet reaped
                                     or Path(f"/proc/{pid}/stat").read_text().split()[2] == "Z"
                                     for pid in workers)
    assert list((tmp_path / "tmp").iterdir()) == []  # their unpacked FMUs: removed
