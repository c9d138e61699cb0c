"""Master semantics on the tiny test FMUs of tests/fmus: every expected value is derived by
hand from y = k u + c + r t and the schedule."""

from __future__ import annotations

import numpy as np
import pytest
from fmus.build import build_all
from fmus.fixtures import chain_graph, write_graph

from encdyn import fmucache
from encdyn.errors import UserError
from encdyn.fmucache import FmuCache
from encdyn.graph import load_graph
from encdyn.master import simulate
from encdyn.runner import run_graph


@pytest.fixture(scope="module")
def blocks(tmp_path_factory):
    return build_all(tmp_path_factory.mktemp("blocks"))


def _run(graph: dict, cache: FmuCache | None = None):
    result = run_graph(graph, cache=cache)
    return result.table, result.summary


def test_jacobi_delays_each_connection_by_one_step(blocks):
    table, summary = _run(chain_graph(blocks, "jacobi"))
    t = table["time"]
    assert np.allclose(t, 1.0 + 0.1 * np.arange(6))
    assert np.allclose(table["src.y"], t)
    # b holds what src showed one step earlier; c what b showed one step earlier
    assert np.allclose(table["b.y"], [1.0, *t[:-1]])
    assert np.allclose(table["c.y"], 2 * np.array([1.0, 1.0, *t[:-2]]) + 0.5)
    assert summary["pass"] and summary["failure"] is None


@pytest.mark.parametrize("own", [None, "jacobi"])
def test_a_graph_reference_runs_with_its_own_algorithm_when_it_names_one(blocks, tmp_path, own):
    twin = write_graph(tmp_path / "twin.json", chain_graph(blocks, "jacobi"))
    g = chain_graph(blocks, "gauss-seidel")
    g["reference"] = {"graph": str(twin), "map": {"c.y": "c.y"}, **({"algorithm": own} if own else {})}
    table, _ = _run(g)
    t = table["time"]
    # Gauss-Seidel in the order src, b, c passes each value on within the step: c.y = 2 t + 0.5;
    # the Jacobi twin delays it by two steps (as above); by default the twin runs Gauss-Seidel too
    assert np.allclose(table["c.y"], 2 * t + 0.5)
    jacobi = 2 * np.array([1.0, 1.0, *t[:-2]]) + 0.5
    assert np.allclose(table["c.y:ref"], jacobi if own else 2 * t + 0.5)


def test_initial_outputs_propagate_in_dependency_order(blocks):
    # declared consumer-first: the master still initializes src, then b, then c
    g = chain_graph(blocks)
    g["components"] = dict(reversed(list(g["components"].items())))
    table, _ = _run(g)
    assert table["b.y"][0] == 1.0  # src's initial output (t0 = 1), not u's start value 0
    assert table["c.y"][0] == 2 * 1.0 + 0.5


def test_gauss_seidel_passes_values_within_the_step(blocks):
    table, summary = _run(chain_graph(blocks, "gauss-seidel"))
    t = table["time"]
    assert summary["order"] == ["src", "b", "c"]
    assert np.allclose(table["b.y"], t)
    assert np.allclose(table["c.y"], 2 * t + 0.5)


def test_gauss_seidel_follows_a_given_order(blocks):
    # consumers first: each one sees its producer's value from the previous point, as Jacobi
    g = chain_graph(blocks, "gauss-seidel")
    g["experiment"]["order"] = ["c", "b", "src"]
    gs, _ = _run(g)
    jac, _ = _run(chain_graph(blocks, "jacobi"))
    for col in ("src.y", "b.y", "c.y"):
        assert np.array_equal(gs[col], jac[col])


def test_direct_feedthrough_under_both_schemes(blocks):
    # b = TestGain: y follows u at once; Gauss-Seidel passes it on fresh, Jacobi one step late
    gs, _ = _run(chain_graph(blocks, "gauss-seidel", middle="TestGain"))
    t = gs["time"]
    assert np.allclose(gs["c.y"], 2 * t + 0.5)
    jac, _ = _run(chain_graph(blocks, "jacobi", middle="TestGain"))
    assert np.allclose(jac["b.y"], [1.0, *t[:-1]])


def test_typed_parameters_reach_the_fmu(blocks):
    g = chain_graph(blocks)
    g["components"]["b"]["parameters"] = {"enabled": False, "label": "off", "failStatus": 2}
    g["record"] += ["b.n"]
    table, summary = _run(g)
    assert np.all(table["b.y"] == 0.0)  # enabled = false
    assert list(table["b.n"]) == [0, 1, 2, 3, 4, 5]  # Integer output: one per doStep
    assert summary["parameters"]["b.label"] == "off"
    assert summary["parameters"]["b.failStatus"] == 2
    assert summary["parameters"]["c.k"] == 2.0 and summary["parameters"]["b.k"] == 1.0  # default


@pytest.mark.parametrize("status, name", [(3, "Error"), (2, "Discard")])
def test_fmu_failure_stops_the_run_naming_component_time_status_and_log(blocks, status, name):
    g = chain_graph(blocks)
    g["components"]["b"]["parameters"] = {"failTime": 1.25, "failStatus": status}
    result = run_graph(g)
    s = result.summary
    assert s["pass"] is False and s["failure"] == "fmu_error"
    assert f"component 'b' (TestHold): fmi2DoStep returned {name} at t=1.2" in s["message"]
    assert "failing at t=1.2 as asked (failTime=1.25)" in s["message"]  # the FMU's own log line
    assert s["steps_done"] == 2 and len(result.table["time"]) == 3  # up to the last good point
    assert not fmucache._sinks  # every instance was freed


def test_every_instance_is_freed_on_success_and_failure(blocks, monkeypatch):
    freed = []
    original = fmucache.Instance.free
    monkeypatch.setattr(fmucache.Instance, "free", lambda self: (freed.append(self.name), original(self)))
    _run(chain_graph(blocks))
    assert sorted(freed) == ["b", "c", "src"]
    g = chain_graph(blocks)
    g["components"]["c"]["parameters"]["failTime"] = 1.05
    freed.clear()
    _run(g)
    assert sorted(freed) == ["b", "c", "src"]


def test_each_fmu_file_is_extracted_once(blocks):
    with FmuCache() as cache:
        graph = load_graph(chain_graph(blocks, middle="TestGain"))  # src and c share TestHold
        simulate(graph, cache)
        simulate(graph, cache)
        assert cache.extractions == 2


def test_cache_reuses_instances_through_reset_and_drops_failed_ones(blocks):
    with FmuCache(reuse_instances=True) as cache:
        first, _ = _run(chain_graph(blocks), cache)
        pooled = {k[1]: list(v) for k, v in cache._pool.items()}
        assert sorted(pooled) == ["b", "c", "src"]
        again, _ = _run(chain_graph(blocks), cache)
        assert {k[1]: list(v) for k, v in cache._pool.items()} == pooled  # the same instances
        for col in first:
            assert np.array_equal(first[col], again[col])
        g = chain_graph(blocks)
        g["components"]["b"]["parameters"] = {"failTime": 1.05}
        _, s = _run(g, cache)
        assert s["failure"] == "fmu_error"
        assert not cache._pool[(blocks["TestHold"].resolve(), "b")]


def test_timings_are_recorded_per_step_and_component(blocks):
    _, s = _run(chain_graph(blocks))
    assert set(s["component_step_us"]) == {"src", "b", "c"}
    tau = s["cycle_time_us"]
    assert 0 < tau["median"] <= tau["p99"] <= tau["max"]


def test_fmu_log_lines_still_arrive_after_fmpy_simulate_fmu(blocks):
    # FMPy's logger proxy is process-wide; simulate_fmu points it at FMPy's own logger, and a
    # pooled instance keeps the callbacks it was instantiated with
    import fmpy

    g = chain_graph(blocks)
    with FmuCache(reuse_instances=True) as cache:
        _run(g, cache)
        fmpy.simulate_fmu(str(blocks["TestHold"]), stop_time=0.1, output_interval=0.1,
                          logger=lambda *a: None)  # without reclaiming, a call into a freed thunk
        g["components"]["b"]["parameters"] = {"failTime": 1.05}
        assert "failing at t=1 as asked" in run_graph(g, cache=cache).summary["message"]


def test_a_graph_reference_runs_the_twin_with_the_shared_overrides(blocks, tmp_path):
    twin = chain_graph(blocks)
    twin["components"]["c"]["parameters"]["c"] = 0.0  # differs from the graph under test: 2 u vs 2 u + 0.5
    write_graph(tmp_path / "twin.json", twin)
    g = chain_graph(blocks)
    g["reference"] = {"graph": "twin.json", "map": {"c.y": "c.y"}}
    path = write_graph(tmp_path / "graph.json", g)
    result = run_graph(path, {"b.k": 3.0})  # b.k exists in the twin too: both runs use it
    table = result.table
    assert np.allclose(table["c.y"] - table["c.y:ref"], 0.5)
    assert np.allclose(table["c.y:ref"][2:], 2 * 3.0 * table["time"][:-2])
    ref = table["c.y:ref"]
    expected = 100 * np.linalg.norm(np.full(len(ref), 0.5)) / np.linalg.norm(ref)
    assert result.summary["error_l2_percent"] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("reference, expected", [
    ({"graph": "twin.json", "map": {"c.y": "b.y"}}, "$.reference.map: 'b.y' is not recorded by"),
    ({"model": "duffing-euler", "map": {"c.y": "x"}}, "$.reference.components.oscillator: expected the"),
])
def test_a_bad_reference_is_reported_before_anything_runs(blocks, tmp_path, reference, expected):
    twin = chain_graph(blocks)
    twin["record"] = ["c.y"]
    write_graph(tmp_path / "twin.json", twin)
    g = chain_graph(blocks)
    g["reference"] = reference
    path = write_graph(tmp_path / "graph.json", g)
    steps: list[int] = []
    with FmuCache() as cache, pytest.raises(UserError) as err:
        run_graph(path, cache=cache, progress=steps.append)
    assert expected in str(err.value)
    assert cache.extractions == 0 and steps == []  # neither graph ran


def test_after_fmi2fatal_no_instance_of_that_fmu_is_called_again(blocks, monkeypatch):
    # FMI 2.0: after Fatal no function of any instance of the FMU may be called, not even
    # fmi2FreeInstance; the other FMUs' instances are freed as usual
    freed = []
    original = fmucache.Instance.free
    monkeypatch.setattr(fmucache.Instance, "free", lambda self: (freed.append(self.name), original(self)))
    g = chain_graph(blocks, middle="TestGain")
    g["components"]["b"]["parameters"] = {"failTime": 1.25, "failStatus": 4}
    with FmuCache(reuse_instances=True) as cache:
        s = run_graph(g, cache=cache).summary
        assert s["failure"] == "fmu_error" and "fmi2DoStep returned Fatal at t=1.2" in s["message"]
        assert sorted(freed) == ["c", "src"]  # the failed run's other instances: freed, not pooled
        extractions = cache.extractions
        again = run_graph(chain_graph(blocks, middle="TestGain"), cache=cache)  # a fresh copy of TestGain
        assert cache.extractions == extractions + 1 and again.summary["pass"]
    assert sorted(freed) == ["b", "c", "c", "src", "src"]  # b of the second run; never the first b
