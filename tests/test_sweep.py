"""The sweep engine on small grids with a fake point function (crash, hang, resume, chains,
Dask) and the spec validation. The fake's expected rows are worked out here by hand."""

from __future__ import annotations

import json
from collections import deque
from pathlib import Path

import pytest
from sweep_helpers import FAKE, calls, make_spec

from encdyn.cli import main
from encdyn.errors import UserError
from encdyn.sweep import engine, grid, table
from encdyn.sweep import spec as specs

CORNERS = [(64, 10), (64, 31), (192, 10), (192, 31)]


def by_lambda_nu(rows):
    return {(int(r["c.lambda"]), int(r["c.nu"])): r for r in rows}


def test_crash_and_hang_fail_only_their_point(sweep_dir):
    spec = make_spec(sweep_dir, grid={"c.lambda": [11, 13, 17, 64, 192], "c.nu": [10, 31]})
    out = engine.run_sweep(spec, sweep_dir / "out", workers=2, progress=False)
    rows = by_lambda_nu(table.read(out.table))
    assert len(rows) == out.total == out.ran == 10
    for nu in (10, 31):
        assert rows[(11, nu)]["failure"] == "crash" and "SIGSEGV" in rows[(11, nu)]["reason"]
        assert rows[(13, nu)]["failure"] == "crash" and "SIGABRT" in rows[(13, nu)]["reason"]
        assert rows[(17, nu)]["failure"] == "timeout" and "5 s" in rows[(17, nu)]["reason"]
    # 64 >= 6*10 passes; 64 < 6*31 and 192 >= 186: the fake's rule, worked out by hand
    assert [rows[k]["pass"] for k in CORNERS] == ["true", "false", "true", "true"]
    assert rows[(64, 31)]["failure"] == "noise_overflow" and rows[(64, 31)]["error_l2_percent"] == "80.0"
    assert out.passed == 3


def test_resume_does_not_redo_finished_points(sweep_dir):
    spec = make_spec(sweep_dir, grid={"c.lambda": [64, 128, 192], "c.nu": [10, 20, 30]})
    out = engine.run_sweep(spec, sweep_dir / "out", workers=2, progress=False)
    assert sorted(calls(sweep_dir)) == sorted(p.id for p in grid.expand(spec))
    # a sweep killed after 4 points, in the middle of writing the 5th row
    lines = out.table.read_text().splitlines(keepends=True)
    out.table.write_text("".join(lines[:5]) + lines[5][:7])
    kept = {line.split(",")[0] for line in lines[1:5]}
    (sweep_dir / "calls.log").unlink()
    with pytest.raises(UserError, match="pass --resume"):
        engine.run_sweep(spec, sweep_dir / "out", workers=2, progress=False)
    again = engine.run_sweep(spec, sweep_dir / "out", workers=2, progress=False, resume=True)
    assert (again.skipped, again.ran) == (4, 5)
    assert set(calls(sweep_dir)).isdisjoint(kept) and len(calls(sweep_dir)) == 5
    rows = table.read(out.table)
    assert len(rows) == 9 and len({r["id"] for r in rows}) == 9
    assert by_lambda_nu(rows)[(128, 20)]["pass"] == "true"
    assert by_lambda_nu(rows)[(128, 30)]["pass"] == "false"


def test_a_study_moved_elsewhere_keeps_its_point_ids(tmp_path):
    ids = {}
    for place in ("here", "there"):
        d = tmp_path / place / "study"
        d.mkdir(parents=True)
        (d / "g.json").write_text('{"components": {}}')
        spec = specs.parse({"graph": "g.json", "grid": {"c.lambda": [64, 128]}}, d / "s.toml")
        ids[place] = [p.id for p in grid.expand(spec)]
    assert ids["here"] == ids["there"] and len(set(ids["here"])) == 2
    (tmp_path / "there" / "study" / "g.json").write_text('{"components": {"x": {}}}')  # another graph
    other = specs.parse({"graph": "g.json", "grid": {"c.lambda": [64, 128]}},
                        tmp_path / "there" / "study" / "s.toml")
    assert {p.id for p in grid.expand(other)}.isdisjoint(ids["here"])


def test_continuation_carries_the_end_state(sweep_dir):
    chain = {"param": "c.omega", "values": [1.0, 2.0, 4.0], "carry": {"c.x0": "c.x"},
             "directions": ["up", "down"]}
    spec = make_spec(sweep_dir, fixed={"c.lambda": 64}, continuation=chain)
    out = engine.run_sweep(spec, sweep_dir / "out", workers=2, progress=False)
    rows = table.read(out.table)
    ends = {(r["direction"], float(r["c.omega"])): float(r["end:c.x"]) for r in rows}
    # each run ends at x0 + omega, and x0 is the previous run's end: running sums
    assert ends == {("up", 1.0): 1.0, ("up", 2.0): 3.0, ("up", 4.0): 7.0,
                    ("down", 4.0): 4.0, ("down", 2.0): 6.0, ("down", 1.0): 7.0}



def test_grid_order_and_nu(tmp_path):
    (tmp_path / "g.json").write_text("{}")
    spec = specs.parse({"graph": "g.json", "grid": {"c.resolution": [0.01, 0.005], "c.lambda": [128, 256],
                                                    "c.nu": {"start": 30, "stop": 32, "step": 2}}},
                       tmp_path / "s.toml")
    points = grid.expand(spec)
    assert len(points) == 8
    keys = [p.key_group() for p in points]
    assert all(keys[i] == keys[i + 1] for i in range(0, 8, 2))  # both resolutions of one key in a row
    assert grid.overrides({"c.nu": 35, "c.rho": 2, "c.lambda": 256}) == {"c.rhoPrime": 37, "c.rho": 2,
                                                                        "c.lambda": 256}
    assert grid.overrides({"c.nu": 35}) == {"c.rhoPrime": 36}


def test_dask_local_cluster(sweep_dir):
    distributed = pytest.importorskip("distributed")
    spec = make_spec(sweep_dir, grid={"c.lambda": [13, 64, 192], "c.nu": [10, 31]})
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        out = engine.run_sweep(spec, sweep_dir / "out", scheduler=cluster.scheduler_address, progress=False)
    rows = by_lambda_nu(table.read(out.table))
    assert len(rows) == 6
    assert rows[(13, 10)]["failure"] == "crash" and "SIGABRT" in rows[(13, 10)]["reason"]
    assert [rows[k]["pass"] for k in CORNERS] == ["true", "false", "true", "true"]


@pytest.mark.parametrize(("text", "message"), [
    ('grid = {"c.lambda" = [1]}', "key 'graph': expected the base graph"),
    ('graph = "nope.json"', "key 'graph': expected an existing graph file"),
    ('graph = "g.json"\ngrid = {"lambda" = [1]}', "key 'grid.lambda': expected a parameter name"),
    ('graph = "g.json"\ngrid = {"c.lambda" = 5}', "key 'grid.c.lambda': expected a list of values"),
    ('graph = "g.json"\ngrid = {"c.nu" = {start = 1, stop = 3}}', "exactly one of step or num"),
    ('graph = "g.json"\nalgorithm = "euler"', "key 'algorithm': expected one of"),
    ('graph = "g.json"\ntimeout = -1', "key 'timeout': expected a number > 0, got -1"),
    ('graph = "g.json"\nbogus = 1', "key '(top level).bogus': expected one of"),
    ('graph = "g.json"\n[criteria]\nerror = 5', "key 'criteria.error': expected one of"),
    ('graph = "g.json"\n[metrics.a]\nvar = "c.x"\nop = "mean"', "key 'metrics.a.op': expected one of"),
    ('graph = "g.json"\ngrid = [', "not valid TOML"),
    ('graph = "g.json"\n[labels]\n"graph=g, =x" = "a"',
     "key 'labels.graph=g, =x': expected a column name, or 'column=value' terms"),
    ('graph = "g.json"\nstep_from = "c.Tss"\ngrid = {"c.Ts" = [1]}',
     "key 'step_from': expected a parameter the spec sets (c.Ts), got 'c.Tss'"),
    ('graph = "g.json"\nstop_periods = {omega = "c.w", periods = 2}\n'
     '[[points]]\n"c.w" = 1\n[[points]]\n"c.a" = 1',
     "key 'stop_periods.omega': expected a parameter every point sets"),
    ('graph = "g.json"\ngrid = {"c.nu" = [1]}\n[plot]\nx = "c.nu"\ny = "c.lamda"',
     "key 'plot.y': expected a column of the results table (c.nu, graph, algorithm"),
    ('graph = "g.json"\ngrid = {"c.nu" = [1], "c.lamda" = [2]}\n[plot]\nx = "c.nu"\ny = "c.lambda"',
     "elapsed_s; closest: 'c.lamda'), got 'c.lambda'"),
    ('graph = "g.json"\ngrid = {"c.nu" = [1]}\n[[plot]]\nkind = "curve"\nx = "c.nu"\ny = "pass"\n'
     'where = {"c.Ts" = [1]}', "key 'plot[0].where.c.Ts': expected a column of the results table"),
    ('graph = "g.json"\n[plot]\nx = "c.a"\ny = "c.b"\nlabels = { "c.a" = 1 }',
     "key 'plot.labels.c.a': expected a string (the label), got 1"),
])
def test_spec_errors_exit_2(tmp_path, capsys, text, message):
    (tmp_path / "g.json").write_text("{}")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_json_spec_and_cli(sweep_dir, capsys):
    path = sweep_dir / "s.json"
    raw = {"graph": "g.json", "point_function": FAKE, "grid": {"c.lambda": [64], "c.nu": [10]}}
    path.write_text(json.dumps(raw))
    assert main(["sweep", str(path), "--out", str(sweep_dir / "out"), "--workers", "1"]) == 0
    assert "point/s" not in capsys.readouterr().err  # a progress bar only on a terminal, as encdyn run's
    meta = json.loads((sweep_dir / "out" / "sweep.json").read_text())
    assert (meta["points"], meta["ran"]) == (1, 1)
    assert table.read(sweep_dir / "out" / "results.csv")[0]["pass"] == "true"



def json_spec(d: Path, grid: dict[str, list[int]]) -> Path:
    path = d / "s.json"
    path.write_text(json.dumps({"graph": "g.json", "point_function": FAKE, "grid": grid}))
    return path

@pytest.mark.parametrize("limit", ["0", "-1"])
def test_a_limit_below_one_is_refused(sweep_dir, capsys, limit):
    # --limit -1 ran all points but the last (a Python slice) and 0 none, both with exit 0
    path = json_spec(sweep_dir, {"c.lambda": [64, 128], "c.nu": [10]})
    assert main(["sweep", str(path), "--out", str(sweep_dir / "out"), "--quiet", "--limit", limit]) == 2
    assert f"--limit: expected an integer >= 1, got {limit}" in capsys.readouterr().err
    assert not (sweep_dir / "out").exists() and calls(sweep_dir) == []


@pytest.mark.parametrize("below", ["", "sub"])
def test_an_out_that_is_a_file_is_refused(sweep_dir, capsys, below):
    # it was a FileExistsError traceback from the results table's mkdir
    path = json_spec(sweep_dir, {"c.lambda": [64], "c.nu": [10]})
    (sweep_dir / "f").write_text("keep")
    out = sweep_dir / "f" / below if below else sweep_dir / "f"
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"--out {out}:" in err and "not a directory" in err and "Traceback" not in err
    assert (sweep_dir / "f").read_text() == "keep" and calls(sweep_dir) == []

def test_a_worker_that_cannot_start_fails_its_points(sweep_dir):
    spec = make_spec(sweep_dir, point_function="no_such_module_xyz:point", grid={"c.lambda": [64, 128]})
    out = engine.run_sweep(spec, sweep_dir / "out", workers=1, progress=False)
    rows = table.read(out.table)
    assert len(rows) == 2 and all(r["failure"] == "crash" for r in rows)
    assert all("did not start" in r["reason"] and "No module named 'no_such_module_xyz'" in r["reason"]
               for r in rows)


def test_a_free_worker_takes_a_key_no_other_worker_holds():
    def pt(lam, res):
        return grid.Point(f"{lam}-{res}", "g.json", None, {"c.lambda": lam, "c.resolution": res})

    ready = deque([pt(128, 0.01), pt(128, 0.02), pt(256, 0.01), pt(256, 0.02)])
    held = ready[0].key_group()
    first = engine._take(ready, None, set())
    assert first.id == "128-0.01"
    # another worker holds lambda = 128: the free one starts on lambda = 256, not on 128 again
    assert engine._take(ready, None, {held}).id == "256-0.01"
    # a worker whose last key was 128 keeps it
    assert engine._take(ready, held, set()).id == "128-0.02"


@pytest.mark.parametrize("where", ["top", "points"])
def test_a_spec_names_no_code_of_its_own(sweep_dir, capsys, monkeypatch, where):
    # a spec is data: point_function = "os:system" imported os and called system(task) in every worker
    monkeypatch.delenv("ENCDYN_ALLOW_POINT_FUNCTIONS")
    raw = {"graph": "g.json", "grid": {"c.lambda": [64]}}
    if where == "top":
        raw["point_function"] = "os:system"
    else:
        raw["points"] = [{"point_function": "os:system"}]
    path = sweep_dir / "s.json"
    path.write_text(json.dumps(raw))
    assert main(["sweep", str(path), "--out", str(sweep_dir / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    key = "point_function" if where == "top" else "points[0].point_function"
    assert f"s.json: key '{key}'" in err and "'os:system' is not allowed" in err
    assert "--allow-point-function" in err and "Traceback" not in err
    assert not (sweep_dir / "out").exists()


def test_allow_point_function_lets_the_person_running_the_command_choose(sweep_dir, capsys, monkeypatch):
    monkeypatch.delenv("ENCDYN_ALLOW_POINT_FUNCTIONS")
    path = sweep_dir / "s.json"
    path.write_text(json.dumps({"graph": "g.json", "point_function": FAKE,
                                "grid": {"c.lambda": [64], "c.nu": [10]}}))
    assert main(["--allow-point-function", FAKE, "sweep", str(path), "--out", str(sweep_dir / "out"),
                 "--quiet", "--no-plot"]) == 0
    rows = table.read(sweep_dir / "out" / "results.csv")
    assert [r["pass"] for r in rows] == ["true"]  # 64 >= 6 * 10: the fake point's own verdict
    assert calls(sweep_dir) != []
