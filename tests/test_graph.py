"""Every validation error of a graph: its message (file, JSON path, what was expected), exit
code 2 from `encdyn run`, and no result files left behind."""

from __future__ import annotations

import copy
import json

import pytest
from fmus.build import build_all
from fmus.fixtures import chain_graph, write_graph

from encdyn import cli
from encdyn.errors import NAMES_LIMIT, UserError, listed
from encdyn.graph import load_graph
from encdyn.references.models import parameters as model_parameters


@pytest.fixture(scope="module")
def blocks(tmp_path_factory):
    return build_all(tmp_path_factory.mktemp("blocks"))


def _del(path):
    def edit(g):
        *head, last = path
        node = g
        for k in head:
            node = node[k]
        del node[last]
    return edit


def _set(path, value):
    def edit(g):
        *head, last = path
        node = g
        for k in head:
            node = node[k]
        node[last] = value
    return edit


def _connect(src, dst):
    return lambda g: g["connections"].append({"from": src, "to": dst})


def _gains_in_a_loop(g):
    fmu = g["components"]["b"]["fmu"].replace("TestHold", "TestGain")
    g["components"]["g1"] = {"fmu": fmu}
    g["components"]["g2"] = {"fmu": fmu}
    g["connections"] += [{"from": "g1.y", "to": "g2.u"}, {"from": "g2.y", "to": "g1.u"}]
    g["experiment"]["algorithm"] = "gauss-seidel"


CASES = {
    "missing field": (_del(["experiment"]), ["$: missing field 'experiment'"]),
    "missing nested field": (_del(["experiment", "step"]), ["$.experiment: missing field 'step'"]),
    "unknown field": (_set(["experiment", "stepsize"], 0.1),
                      ["$.experiment: unknown field 'stepsize'",
                       "expected one of: algorithm, call_timeout, engine, order, spin, start"]),
    "wrong type": (_set(["experiment", "stop"], "10"), ["$.experiment.stop: expected number, got \"10\""]),
    "spin not a boolean": (_set(["experiment", "spin"], "yes"),
                           ["$.experiment.spin: expected boolean, got \"yes\""]),
    "non-positive step": (_set(["experiment", "step"], 0),
                          ["$.experiment.step: expected a number > 0, got 0"]),
    "negative step": (_set(["experiment", "step"], -0.1), ["$.experiment.step: expected a number > 0"]),
    "bad algorithm": (_set(["experiment", "algorithm"], "newton"),
                      ["$.experiment.algorithm: expected one of jacobi, gauss-seidel"]),
    "missing fmu": (_set(["components", "b", "fmu"], "nowhere/Missing.fmu"),
                    ["$.components.b.fmu: FMU file", "Missing.fmu' does not exist"]),
    "not co-simulation": (lambda g: g["components"]["b"].update(fmu=g["components"]["b"]["fmu"].replace(
        "TestHold", "OnlyME")), ["$.components.b.fmu:", "does not support Co-Simulation (expected FMI 2.0"]),
    "unknown variable": (_set(["connections", 1, "to"], "c.w"),
                         ["$.connections[1].to: unknown variable 'w' of component 'c'"]),
    "unknown component": (_set(["record", 0], "nobody.y"), ["$.record[0]: unknown component 'nobody'"]),
    "incompatible types": (_set(["connections", 0, "from"], "src.n"),
                           ["$.connections[0]: 'src.n' is Integer but 'b.u' is Real"]),
    "output to output": (_set(["connections", 0, "to"], "b.y"),
                         ["$.connections[0].to: 'b.y' is an output (expected an input)"]),
    "from an input": (_set(["connections", 0, "from"], "c.u"),
                      ["$.connections[0].from: 'c.u' is an input (expected an output, or a calculated "
                       "parameter into a parameter)"]),
    "input fed twice": (_connect("src.y", "c.u"),
                        ["$.connections[2].to: input 'c.u' is already fed by $.connections[1]"]),
    "value on a non-parameter": (_set(["components", "b", "parameters"], {"y": 1.0}),
                                 ["$.components.b.parameters.y: 'y' of TestHold is an output "
                                  "(expected a parameter)"]),
    "value of the wrong type": (_set(["components", "b", "parameters"], {"k": "fast"}),
                                ["$.components.b.parameters.k: k is a Real parameter, got \"fast\""]),
    "integer out of 32 bits": (_set(["components", "b", "parameters"], {"failStatus": -(2**31) - 1}),
                               ["$.components.b.parameters.failStatus: failStatus is a 32-bit Integer "
                                "parameter (expected -2147483648 .. 2147483647), got -2147483649"]),
    "feedthrough cycle under gauss-seidel": (_gains_in_a_loop, [
        "$.experiment.algorithm: Gauss-Seidel cannot order a direct-feedthrough cycle",
        "g1.u -> g1.y -> g2.u -> g2.y -> g1.u"]),
    "order not a permutation": (_set(["experiment", "order"], ["src", "b"]),
                                ["$.experiment.order: expected each component exactly once"]),
    "string recorded": (_set(["record", 0], "b.label"),
                        ["$.record[0]: 'b.label' is a String (expected a Real, Integer, Boolean"]),
    "bad variable reference": (_set(["record", 0], "noDot"), ["$.record[0]: expected 'component.variable'"]),
    "reference on an unrecorded variable": (
        _set(["reference"], {"model": "duffing-euler", "map": {"c.u": "x"}}),
        ["$.reference.map.c.u: 'c.u' is compared but not recorded"]),
    "reference parameter of an unknown component": (
        _set(["reference"], {"model": "duffing-euler", "map": {"c.y": "x"}, "parameters": {"cc.k": 1.0}}),
        ["$.reference.parameters.cc.k: unknown component 'cc' (components: src, b, c)"]),
    "reference parameter misspelt": (
        _set(["reference"], {"model": "duffing-euler", "map": {"c.y": "x"}, "parameters": {"c.kk": 1.0}}),
        ["$.reference.parameters.c.kk: 'kk' is not a parameter of component 'c'"]),
    "bare reference parameter unknown": (
        _set(["reference"], {"model": "duffing-euler", "map": {"c.y": "x"}, "parameters": {"Ts": 0.1}}),
        ["$.reference.parameters.Ts: 'Ts' is not a parameter of any component"]),
    "reference parameter of the wrong type": (
        _set(["reference"], {"model": "duffing-euler", "map": {"c.y": "x"}, "parameters": {"c.enabled": 1}}),
        ["$.reference.parameters.c.enabled: enabled is a Boolean parameter, got 1"]),
    "bare reference parameter of the wrong type": (
        _set(["reference"], {"model": "duffing-euler", "map": {"c.y": "x"}, "parameters": {"k": "fast"}}),
        ["$.reference.parameters.k: k is a Real parameter, got \"fast\""]),
    "reference model unknown": (_set(["reference"], {"model": "lorenz", "map": {"c.y": "x"}}),
                                ["$.reference.model: expected one of duffing-continuous"]),
    "reference graph missing": (_set(["reference"], {"graph": "twin.json"}),
                                ["$.reference.graph: reference graph", "twin.json' does not exist"]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_each_validation_error_names_file_path_and_expectation(blocks, tmp_path, capsys, case):
    edit, expected = CASES[case]
    g = copy.deepcopy(chain_graph(blocks))
    edit(g)
    path = write_graph(tmp_path / "graph.json", g)
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"encdyn run: error: {path}: ")
    for piece in expected:
        assert piece in err
    assert "Traceback" not in err
    assert not out.exists()


def test_reference_parameters_take_the_fmu_variables_types(blocks, tmp_path):
    g = chain_graph(blocks)
    g["reference"] = {"model": "duffing-euler", "map": {"c.y": "x"},
                      "parameters": {"c.enabled": False, "c.label": "ref", "c.failStatus": 2, "k": 3}}
    graph = load_graph(write_graph(tmp_path / "graph.json", g))
    # the same types as component parameters: Boolean, String, Integer as given, a Real as a float
    assert graph.reference["parameters"] == {"c.enabled": False, "c.label": "ref", "c.failStatus": 2,
                                             "k": 3.0}
    assert isinstance(graph.reference["parameters"]["k"], float)
    # a reference model sees them over the component's own values (c.k stays the graph's 2.0 but
    # the bare k applies to every component, so 3.0)
    p = model_parameters(graph, "c", ("enabled", "label", "k"))
    assert (p["enabled"], p["label"], p["failStatus"], p["k"], p["c"]) == (False, "ref", 2, 3.0, 0.5)


def test_invalid_json_names_line_and_column(tmp_path, capsys):
    path = tmp_path / "broken.json"
    path.write_text('{"components": {\n  "a": }\n}')
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert f"{path}: line 2 column 8: invalid JSON" in capsys.readouterr().err


def test_a_duplicate_key_is_a_user_error(blocks, tmp_path, capsys):
    text = json.dumps(chain_graph(blocks))
    b = json.dumps(chain_graph(blocks)["components"]["b"])
    path = tmp_path / "graph.json"
    path.write_text(text.replace('"components": {', f'"components": {{"b": {b}, ', 1))
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"encdyn run: error: {path}: duplicate key 'b' in one JSON object")
    assert not (tmp_path / "out").exists()


def test_a_binary_file_given_as_the_graph_is_a_user_error(blocks, tmp_path, capsys):
    fmu = blocks["TestHold"]  # a zip archive: not UTF-8 text
    assert cli.main(["run", str(fmu), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"encdyn run: error: {fmu}: byte ") and "expected a graph JSON file" in err
    assert "Traceback" not in err and not (tmp_path / "out").exists()


@pytest.mark.parametrize("setting, expected", [
    ("b.k=fast", "--set b.k: k is a Real parameter, got 'fast'"),
    ("b.y=1", "--set b.y: 'y' of component 'b' is an output (expected a parameter of "),
    ("b.kk=1", "--set b.kk: 'kk' of component 'b' is not a variable (expected a parameter of "),
    ("zz.k=1", "--set zz.k: no component 'zz'"),
    ("b.k", "--set b.k: expected COMP.PARAM=VALUE"),
    ("b.failStatus=2.5", "--set b.failStatus: failStatus is an Integer parameter, got '2.5'"),
    # 2**32 + 2 would reach the FMU as 2 (ctypes keeps the low 32 bits)
    ("b.failStatus=4294967298", "--set b.failStatus: failStatus is a 32-bit Integer parameter "
     "(expected -2147483648 .. 2147483647), got 4294967298"),
])
def test_bad_overrides_are_user_errors(blocks, tmp_path, capsys, setting, expected):
    path = write_graph(tmp_path / "graph.json", chain_graph(blocks))
    assert cli.main(["run", str(path), "--set", setting, "--out", str(tmp_path / "out")]) == 2
    assert expected in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_list_of_names_in_a_message_is_bounded():
    names = [f"p{i}" for i in range(100)]
    assert listed(names) == ", ".join(names[:NAMES_LIMIT]) + f", ... ({100 - NAMES_LIMIT} more)"
    assert listed(names[:3]) == "p0, p1, p2" and listed([]) == "none"


def test_an_override_without_a_parameter_name_says_so(blocks):
    # run_graph's overrides (sweeps) skip the CLI's parsing: 'b' exists, the name is what is missing
    with pytest.raises(UserError, match=r"^--set b\.: expected COMP\.PARAM \(a component and one"):
        load_graph(chain_graph(blocks), {"b.": 1.0})


def test_output_directory_must_be_a_directory(blocks, tmp_path, capsys):
    path = write_graph(tmp_path / "graph.json", chain_graph(blocks))
    (tmp_path / "file").write_text("")
    assert cli.main(["run", str(path), "--out", str(tmp_path / "file")]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err
    # below a file: refused before the run (it used to fail writing the results, with a traceback)
    sub = tmp_path / "file" / "sub"
    assert cli.main(["run", str(path), "--out", str(sub)]) == 2
    assert f"--out {sub}: '{sub.parent}' is not a directory" in capsys.readouterr().err
    assert cli.main(["run", str(tmp_path / "missing.json")]) == 2
    assert "missing.json: cannot read it: No such file" in capsys.readouterr().err


def test_fmu_paths_are_relative_to_the_graph_file(blocks, tmp_path):
    g = chain_graph(blocks)
    for comp in g["components"].values():
        comp["fmu"] = f"../{blocks['TestHold'].parent.name}/{comp['fmu'].rsplit('/', 1)[1]}"
    sub = blocks["TestHold"].parent.parent / "graphs"
    sub.mkdir(exist_ok=True)
    graph = load_graph(write_graph(sub / "g.json", g))
    assert graph.components["b"].fmu == blocks["TestHold"].resolve()


def test_overrides_are_typed_and_recorded(blocks):
    graph = load_graph(chain_graph(blocks), {"b.k": "3", "b.enabled": "false", "b.failStatus": "2"})
    assert graph.components["b"].parameters == {"k": 3.0, "enabled": False, "failStatus": 2}
    assert graph.data["components"]["b"]["parameters"]["k"] == 3.0


def test_schema_ships_in_the_package():
    from encdyn.graph import schema

    s = schema()
    assert s["properties"]["experiment"]["properties"]["step"]["exclusiveMinimum"] == 0
    json.dumps(s)


def _sampled(fmu_dir, model, step, ts=None):
    params = {} if ts is None else {"Ts": ts}
    return {
        "components": {"m": {"fmu": str(fmu_dir / f"{model}.fmu"), "parameters": params}},
        "experiment": {"stop": 0.12, "step": step},
        "record": ["m.Ts"],
        "criteria": {"error_percent": 1.0, "cycle_time_us": 1e6},
    }


@pytest.mark.parametrize("model, step, ts, sets", [
    ("DuffingPlain", 0.01, 0.01, ["m.Ts=0.003"]),  # the override is what is checked
    ("DuffingEncrypted", 0.01, 0.02, []),  # a step shorter than Ts
    ("DuffingPlain", 0.015, None, []),  # the FMU's default Ts = 0.01
    ("TeleopControllerPlain", 0.004, None, ["m.Ts=0.003"]),
    ("TeleopControllerEncrypted", 0.01, 0.004, []),
    ("DuffingPlain", 0.01, 0.0, []),
])
def test_a_sampled_model_needs_a_step_that_is_a_multiple_of_its_ts(built_fmu_dir, tmp_path, capsys,
                                                                   model, step, ts, sets):
    path = write_graph(tmp_path / "graph.json", _sampled(built_fmu_dir, model, step, ts))
    out = tmp_path / "out"
    argv = ["run", str(path), "--out", str(out)] + [a for s in sets for a in ("--set", s)]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    used = float(sets[0].split("=")[1]) if sets else (0.01 if ts is None and model.startswith("Duffing")
                                                      else ts)
    assert err.startswith(f"encdyn run: error: {path}: $.experiment.step: component 'm' ({model}) ")
    assert f"Ts = {used:g}" in err and f"got step {step:g}" in err
    assert "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("model, step, ts", [
    ("DuffingPlain", 0.03, 0.01),  # 0.03 / 0.01 = 2.9999999999999996: three updates per step
    ("DuffingEncrypted", 0.02, None),
    ("TeleopControllerPlain", 0.004, 0.001),
])
def test_a_whole_multiple_of_ts_is_accepted(built_fmu_dir, model, step, ts):
    g = load_graph(_sampled(built_fmu_dir, model, step, ts))
    assert g.step == step
