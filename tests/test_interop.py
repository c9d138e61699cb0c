"""FMUs that behave like other tools' FMUs (tests/fmus/stair.c over the native framework): one
that ends its simulation through fmi2Discard + fmi2Terminated, like the Reference-FMUs' Stair,
and ones with capability flags. Each is compared with what `fmpy.simulate_fmu` does with it.

The staircase by hand: counter = 1 + the whole seconds since the start, y = counter; at
counter = stopCount (t = start + stopCount - 1) the FMU ends the simulation."""

from __future__ import annotations

import json
import re

import fmpy
import numpy as np
import pytest
from fmus.build import build_all, build_interop, write_other_version

from encdyn import cli, fmucache
from encdyn.errors import UserError
from encdyn.fmucache import FmuCache
from encdyn.results import read_table
from encdyn.runner import run_graph
from encdyn.sweep import table


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    d = tmp_path_factory.mktemp("interop")
    return {**build_interop(d), **build_all(d)}


def stair_graph(fmus, step=0.2, stop=10.0, algorithm="jacobi", stop_count=None):
    params = {} if stop_count is None else {"stopCount": stop_count}
    return {
        "components": {"stair": {"fmu": str(fmus["TestStair"]), "parameters": params}},
        "experiment": {"start": 0.0, "stop": stop, "step": step, "algorithm": algorithm},
        "record": ["stair.counter", "stair.y"],
        "criteria": {"error_percent": 1.0, "cycle_time_us": 1e6},
    }


def fmpy_run(fmu, step, stop=10.0):
    return fmpy.simulate_fmu(str(fmu), stop_time=stop, output_interval=step)


ENDED_AT_9 = {"component": "stair", "model": "TestStair", "time": 9.0, "final_sample": True,
              "results_end": 9.0}


@pytest.mark.parametrize("step, last", [(0.2, 8.8), (0.4, 8.8), (0.25, 8.75)])
def test_an_fmu_that_terminates_ends_the_run_with_fmpys_results(fmus, step, last):
    # counter reaches 10 at t = 9, inside the step from `last` (0.4, 0.25) or at its end (0.2)
    result = run_graph(stair_graph(fmus, step))
    s, t = result.summary, result.table["time"]
    assert s["ended_by"] == {**ENDED_AT_9, "last_point": last}
    assert (s["pass"], s["failure"], s["message"]) == (True, None, None)
    # the complete steps up to `last`, then the sample at the time the FMU reached, as FMPy's
    assert t[-2] == pytest.approx(last) and t[-1] == 9.0
    assert s["steps_done"] == len(t) - 2 == round(last / step)
    assert np.array_equal(result.table["stair.counter"], 1 + np.floor(t + 1e-9))
    assert not fmucache._sinks  # every instance freed
    ref = fmpy_run(fmus["TestStair"], step)
    assert (ref["time"][-1], ref["counter"][-1]) == (9.0, 10)
    assert np.array_equal(ref["time"], t)
    assert np.array_equal(ref["counter"], result.table["stair.counter"])
    assert np.array_equal(ref["y"], result.table["stair.y"])


def test_the_sample_where_an_fmu_ended_is_judged_against_the_reference(fmus, tmp_path):
    # the run's last sample (t = 9, counter 10, between two communication points) is compared
    # with the reference's; a reference without a sample at 9 is compared up to 8.8
    ref_path = tmp_path / "ref.json"
    ref_path.write_text(json.dumps(stair_graph(fmus, 0.4)))
    g = stair_graph(fmus, 0.4)
    g["reference"] = {"graph": str(ref_path), "map": {"stair.y": "stair.y"}}
    result = run_graph(g)
    assert result.summary["error_l2_percent"] == 0.0 and result.summary["pass"]
    assert result.table["stair.y:ref"][-1] == 10.0 == result.table["stair.y"][-1]
    g["reference"]["graph"] = str(ref_path.with_name("shorter.json"))
    ref_path.with_name("shorter.json").write_text(json.dumps(stair_graph(fmus, 0.4, stop_count=11)))
    again = run_graph(g)  # the reference goes on to 9.2 (counter 10): no value at 9
    assert again.summary["error_l2_percent"] == 0.0 and np.isnan(again.table["stair.y:ref"][-1])


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_every_component_is_terminated_and_freed_when_one_ends_the_run(fmus, algorithm, monkeypatch):
    freed = []
    original = fmucache.Instance.free
    monkeypatch.setattr(fmucache.Instance, "free", lambda self: (freed.append(self.name), original(self)))
    g = stair_graph(fmus, algorithm=algorithm, stop_count=4)  # ends at t = 3
    g["components"]["hold"] = {"fmu": str(fmus["TestHold"]), "parameters": {"k": 2.0}}
    g["connections"] = [{"from": "stair.y", "to": "hold.u"}]
    g["record"].append("hold.y")
    with FmuCache(reuse_instances=True) as cache:
        result = run_graph(g, cache=cache)
        # pooled means released healthy: every fmi2Terminate (then fmi2Reset) returned OK
        assert sorted(pooled(cache)) == ["hold", "stair"] and not freed
    assert sorted(freed) == ["hold", "stair"] and not fmucache._sinks
    s = result.summary
    assert s["ended_by"]["component"] == "stair" and s["ended_by"]["last_point"] == pytest.approx(2.8)
    # hold.y = 2 u: the staircase one step late (Jacobi) or at once (Gauss-Seidel, stair first)
    y = result.table["stair.y"][:-1]
    expected = 2 * (np.concatenate([[1.0], y[:-1]]) if algorithm == "jacobi" else y)
    assert np.array_equal(result.table["hold.y"][:-1], expected)
    # the last row, at t = 3 where stair ended: its values; hold has none there
    assert result.table["time"][-1] == 3.0 and result.table["stair.y"][-1] == 4.0
    assert np.isnan(result.table["hold.y"][-1])


def test_a_graph_reference_is_compared_over_the_span_that_ran(fmus, tmp_path):
    ref_path = tmp_path / "ref.json"
    ref_path.write_text(json.dumps(stair_graph(fmus, stop_count=6)))  # ends at t = 5
    g = stair_graph(fmus)
    g["reference"] = {"graph": str(ref_path), "map": {"stair.y": "stair.y"}}
    result = run_graph(g)
    s, table_ = result.summary, result.table
    # the reference has the points up to 5 (its last sample), where it equals the run exactly
    assert s["error_l2_percent"] == 0.0 and s["pass"]
    known = ~np.isnan(table_["stair.y:ref"])
    assert known.sum() == 26 and np.all(known[:26]) and table_["time"][25] == pytest.approx(5.0)
    g["components"]["stair"]["parameters"] = {"stopCount": 5}  # the run ends first (t = 4)
    s = run_graph(g).summary
    assert s["ended_by"]["last_point"] == pytest.approx(3.8) and s["error_l2_percent"] == 0.0


def test_encdyn_run_says_who_ended_the_run_and_what_was_judged(fmus, tmp_path, capsys):
    graph = tmp_path / "stair.json"
    graph.write_text(json.dumps(stair_graph(fmus)))
    out = tmp_path / "out"
    assert cli.main(["run", str(graph), "--out", str(out)]) == 0
    line = capsys.readouterr().out
    assert line.startswith(f"PASS {graph}: ended by component 'stair' at t=9 (fmi2Terminated), "
                           "judged over 0 .. 9 s; no reference")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended_by"]["time"] == 9.0 and summary["steps_done"] == 44
    rows = (out / "results.csv").read_text().splitlines()
    assert len(rows) == 1 + 46 and float(rows[-1].split(",")[0]) == 9.0


def test_a_pooled_instance_runs_again_after_it_ended_a_run(fmus):
    # sweeps keep instances through fmi2Reset: the second run must end at the same point
    with FmuCache(reuse_instances=True) as cache:
        first = run_graph(stair_graph(fmus), cache=cache)
        again = run_graph(stair_graph(fmus, stop_count=3), cache=cache)
        third = run_graph(stair_graph(fmus), cache=cache)
        assert pooled(cache) == ["stair"]
    assert again.summary["ended_by"]["time"] == 2.0
    assert np.array_equal(first.table["stair.counter"], third.table["stair.counter"])


def test_a_sweep_row_for_each_run_an_fmu_ended(fmus, tmp_path):
    graph = tmp_path / "stair.json"
    graph.write_text(json.dumps(stair_graph(fmus)))
    spec = tmp_path / "s.json"
    spec.write_text(json.dumps({"graph": str(graph), "grid": {"stair.stopCount": [3, 10, 20]},
                                "save_series": True}))
    out = tmp_path / "out"
    assert cli.main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--quiet", "--no-plot"]) == 0
    rows = {int(r["stair.stopCount"]): r for r in table.read(out / "results.csv")}
    assert {k: r["pass"] for k, r in rows.items()} == {3: "true", 10: "true", 20: "true"}
    assert "ended by component 'stair' at t=2 (fmi2Terminated), judged over 0 .. 2 s" in rows[3]["reason"]
    assert "at t=9" in rows[10]["reason"]
    assert rows[20]["reason"] == ""  # counter 11 at t = 10: the run reached its stop time
    for count, row in rows.items():  # each point's series is FMPy's over the span that ran
        series = read_table(out / "series" / f"{row['id']}.csv")
        ref = fmpy.simulate_fmu(str(fmus["TestStair"]), stop_time=10.0, output_interval=0.2,
                                start_values={"stopCount": count})
        same = ref[ref["time"] <= series["time"][-1] + 1e-9]
        assert np.array_equal(same["time"], series["time"])
        assert np.array_equal(same["counter"], series["stair.counter"])


def test_an_fmu_needing_an_execution_tool_is_refused(fmus, tmp_path, capsys):
    # FMPy runs it (it does not look at the flag): the staircase, as TestStair's
    ours = fmpy_run(fmus["TestTool"], 0.5, stop=3.0)
    assert list(ours["counter"]) == [1, 1, 2, 2, 3, 3, 4]
    g = stair_graph(fmus, step=0.5, stop=3.0)
    g["components"]["stair"]["fmu"] = str(fmus["TestTool"])
    graph = tmp_path / "tool.json"
    graph.write_text(json.dumps(g))
    assert cli.main(["run", str(graph), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{graph}: $.components.stair.fmu: TestTool ('{fmus['TestTool']}') needs an execution tool " \
           '(needsExecutionTool="true"' in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "out").exists()


def test_two_components_of_a_once_per_process_fmu_are_refused_naming_both(fmus, tmp_path, capsys):
    g = stair_graph(fmus)
    g["components"] = {"a": {"fmu": str(fmus["TestOnce"])}, "b": {"fmu": str(fmus["TestOnce"])}}
    g["record"] = ["a.y", "b.y"]
    graph = tmp_path / "once.json"
    graph.write_text(json.dumps(g))
    assert cli.main(["run", str(graph), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert ("$.components.b.fmu: components 'a' and 'b' are both TestOnce, which can be instantiated "
            'only once per process (canBeInstantiatedOnlyOncePerProcess="true")') in err
    assert not (tmp_path / "out").exists()
    # a copy of the file is the same FMU (the same GUID)
    copy = tmp_path / "copy.fmu"
    copy.write_bytes(fmus["TestOnce"].read_bytes())
    g["components"]["b"]["fmu"] = str(copy)
    with pytest.raises(UserError, match="components 'a' and 'b' are both TestOnce"):
        run_graph(g)


def test_the_mosaik_engine_runs_each_once_per_process_component_in_a_process_of_its_own(fmus):
    g = stair_graph(fmus)
    g["components"] = {"a": {"fmu": str(fmus["TestOnce"])},
                       "b": {"fmu": str(fmus["TestOnce"]), "parameters": {"stopCount": 5}}}
    g["record"] = ["a.counter", "b.counter"]
    result = run_graph(g, engine="mosaik")
    s, t = result.summary, result.table["time"]
    assert s["ended_by"]["component"] == "b" and s["ended_by"]["time"] == 4.0  # b stops first
    ref = fmpy_run(fmus["TestOnce"], 0.2)
    same = ref[ref["time"] <= t[-1] + 1e-9]
    assert np.array_equal(same["counter"][:-1], result.table["a.counter"][:-1])  # a: none at b's end
    assert np.isnan(result.table["a.counter"][-1])
    assert np.array_equal(same["counter"], result.table["b.counter"])  # equal up to 4
    g["components"]["a"]["at"] = g["components"]["b"]["at"] = "127.0.0.1:1"  # one serve: refused
    with pytest.raises(UserError, match=re.escape("both would run in one process, the serve at 127.0.0.1:1")):
        run_graph(g, engine="mosaik")


def test_one_component_of_a_once_per_process_fmu_runs_as_under_fmpy(fmus):
    g = stair_graph(fmus)
    g["components"]["stair"]["fmu"] = str(fmus["TestOnce"])
    g["components"]["hold"] = {"fmu": str(fmus["TestHold"])}  # other FMUs beside it are fine
    g["connections"] = [{"from": "stair.y", "to": "hold.u"}]
    result = run_graph(g)
    ref = fmpy_run(fmus["TestOnce"], 0.2)
    same = ref[ref["time"] <= result.table["time"][-1] + 1e-9]
    assert np.array_equal(same["counter"], result.table["stair.counter"])
    assert result.summary["ended_by"]["model"] == "TestOnce"


def pooled(cache):
    return [name for (_, name), insts in cache._pool.items() if insts]


def test_a_sweep_frees_a_pooled_once_per_process_instance_before_another_name_needs_one(fmus, monkeypatch):
    freed = []
    original = fmucache.Instance.free
    monkeypatch.setattr(fmucache.Instance, "free", lambda self: (freed.append(self.name), original(self)))
    g = stair_graph(fmus, stop=2.0)
    g["components"]["stair"]["fmu"] = str(fmus["TestOnce"])
    other = {**g, "components": {"other": g["components"]["stair"]}, "record": ["other.y"]}
    with FmuCache(reuse_instances=True) as cache:
        run_graph(g, cache=cache)
        assert pooled(cache) == ["stair"] and not freed
        run_graph(other, cache=cache)  # 'stair' is freed before 'other' is instantiated
        assert freed == ["stair"] and pooled(cache) == ["other"]


@pytest.mark.parametrize("name, flags", [
    ("TestStair", {"needsExecutionTool": False, "canBeInstantiatedOnlyOncePerProcess": False}),
    ("TestOnce", {"needsExecutionTool": False, "canBeInstantiatedOnlyOncePerProcess": True}),
    ("TestTool", {"needsExecutionTool": True, "canBeInstantiatedOnlyOncePerProcess": False}),
])
def test_inspect_shows_the_capability_flags(fmus, capsys, name, flags):
    expected = {**flags, "canHandleVariableCommunicationStepSize": True, "canGetAndSetFMUstate": True,
                "canNotUseMemoryManagementFunctions": False}  # what gen_model.py writes for stair.json
    assert cli.main(["inspect", "--json", str(fmus[name])]) == 0
    assert json.loads(capsys.readouterr().out)["capabilities"] == expected
    assert cli.main(["inspect", str(fmus[name])]) == 0
    text = capsys.readouterr().out
    for flag, value in expected.items():
        assert f"  {flag}: {json.dumps(value)}" in text
    assert ("(a graph with it is refused)" in text) == flags["needsExecutionTool"]
    once = flags["canBeInstantiatedOnlyOncePerProcess"]
    assert ("(at most one component of it per process)" in text) == once


def test_inspect_shows_flags_a_model_description_declares_false(fmus, capsys):
    # TestHold's model description says canBeInstantiatedOnlyOncePerProcess="false" and nothing of
    # FMU state: FMI 2.0's default is false
    assert cli.main(["inspect", "--json", str(fmus["TestHold"])]) == 0
    caps = json.loads(capsys.readouterr().out)["capabilities"]
    assert caps == {"needsExecutionTool": False, "canBeInstantiatedOnlyOncePerProcess": False,
                    "canHandleVariableCommunicationStepSize": True, "canGetAndSetFMUstate": False,
                    "canNotUseMemoryManagementFunctions": False}


def test_fmi_1_fmus_stay_refused(fmus, tmp_path, capsys):
    fmu = write_other_version(tmp_path, "1.0")
    expected = f"'{fmu}' is an FMI 1.0 FMU (expected FMI 2.0 or 3.0 Co-Simulation)"
    assert cli.main(["inspect", str(fmu)]) == 2
    assert expected in capsys.readouterr().err
    g = stair_graph(fmus)
    g["components"]["stair"]["fmu"] = str(fmu)
    with pytest.raises(UserError, match=re.escape(expected)):
        run_graph(g)


def test_an_fmi_3_fmu_is_described_and_its_missing_binary_named(fmus, tmp_path, capsys):
    """FMI 3.0 Co-Simulation runs (tests/test_fmi3_run.py); a description without a binary is
    shown by inspect and refused by a run, naming FMI 3.0's platform folder."""
    fmu = write_other_version(tmp_path, "3.0")
    assert cli.main(["inspect", str(fmu)]) == 0
    assert "(FMI 3.0 Co-Simulation)" in capsys.readouterr().out
    g = stair_graph(fmus)
    g["components"]["stair"]["fmu"] = str(fmu)
    with pytest.raises(UserError, match=r"has no binary for this platform \(expected binaries/x86_64-linux/"):
        run_graph(g)


def test_a_run_ended_in_its_first_step_has_nothing_compared_and_does_not_pass(fmus, tmp_path):
    # stopCount 2 ends the run at t = 1, inside the first step (0 .. 2): only t0 was recorded,
    # so the reference checked nothing; this was a PASS with error 0
    ref_path = tmp_path / "ref.json"
    ref_path.write_text(json.dumps(stair_graph(fmus, step=2.0)))
    g = stair_graph(fmus, step=2.0, stop_count=2)
    g["reference"] = {"graph": str(ref_path), "map": {"stair.y": "stair.y"}}
    s = run_graph(g).summary
    assert s["ended_by"]["last_point"] == 0.0 and s["steps_done"] == 0
    assert (s["pass"], s["failure"], s["error_l2_percent"]) == (False, "nothing_compared", None)
    g["components"]["stair"]["parameters"] = {"stopCount": 4}  # ends at t = 3: t0 and t = 2 compared
    s = run_graph(g).summary
    assert s["ended_by"]["last_point"] == 2.0
    assert (s["pass"], s["failure"], s["error_l2_percent"]) == (True, None, 0.0)
