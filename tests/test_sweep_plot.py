"""Figures and the prediction overlay of a sweep, on a fake measured grid whose agreement with
eq. (1) is worked out by hand."""

from __future__ import annotations

import os
from pathlib import Path
from typing import ClassVar

from sweep_helpers import FAKE, LOG_ENV

from encdyn import heatmaps
from encdyn.bound import bound
from encdyn.sweep import engine, grid, predict
from encdyn.sweep import spec as specs


class Eq1Predictor:
    """eq. (1) with d = 3, n = 4 and nothing else: pass iff R > 0."""

    sources: ClassVar[dict[str, str]] = {"c": "test: d=3, n=4"}

    def predict(self, params, method="eq1"):
        if method != "eq1":
            return None
        b = bound(int(params["c.lambda"]), int(params["c.nu"]), 3, 4)
        return predict.Prediction(not b.R_negative, "noise_overflow" if b.R_negative else None, 0.0,
                                  b.log2_M, b.minimum, b.R_negative)


def test_map_overlay_and_agreement(tmp_path, monkeypatch):
    (tmp_path / "g.json").write_text("{}")
    monkeypatch.setenv(LOG_ENV, str(tmp_path / "calls.log"))
    raw = {"graph": "g.json", "point_function": FAKE,
           "grid": {"c.lambda": [60, 61, 62, 63], "c.nu": [10]},
           "plot": [{"x": "c.nu", "y": "c.lambda", "degree": 3, "lines": ["lambda=6nu"]},
                    {"kind": "curve", "name": "err", "x": "c.lambda", "y": "error_l2_percent"}]}
    spec = specs.parse(raw, tmp_path / "s.toml")
    engine.run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    rows = engine.finished_rows(spec, tmp_path / "out")
    prediction = predict.evaluate(spec, rows, Eq1Predictor())
    # measured (the fake): pass iff lambda >= 6 nu = 60, so all four pass. eq. (1): R > 0 iff
    # 2^(lambda-1) > (5 * 2^18)^3 = 2^(54 + log2 125), i.e. lambda - 1 > 60.97: only 62 and 63.
    assert prediction["eq1"] == {"agreement": 0.5, "points": 4,
                                 "disagree": ["c.lambda=60, c.nu=10", "c.lambda=61, c.nu=10"]}
    assert prediction["bounds"] == {"agreement": None, "points": 0, "disagree": []}
    report = heatmaps.plot_sweep(spec, rows, tmp_path / "out", predictor=Eq1Predictor())
    names = sorted(os.path.basename(f) for f in report.figures)
    assert names == ["s-err.png", "s-error.png", "s-passfail.png"]
    assert all(0 < os.path.getsize(f) < 300_000 for f in report.figures)


def test_a_small_map_shows_only_what_it_draws_and_marks_where_the_prediction_is_wrong(tmp_path, monkeypatch):
    (tmp_path / "g.json").write_text("{}")
    monkeypatch.setenv(LOG_ENV, str(tmp_path / "calls.log"))
    raw = {"graph": "g.json", "point_function": FAKE, "grid": {"c.lambda": [60, 61, 62, 63], "c.nu": [10]},
           "plot": {"x": "c.lambda", "y": "c.nu", "labels": {"c.lambda": "key size"}}}
    spec = specs.parse(raw, tmp_path / "s.toml")
    engine.run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    rows = engine.finished_rows(spec, tmp_path / "out")
    # all four pass (the fake: lambda >= 6 nu); eq. (1) passes only 62 and 63 (the test above), so it
    # is wrong at 60 and 61. One row of cells: no boundary can be drawn, so the legend names none.
    drawing = heatmaps.sweep_figures(spec, rows, tmp_path / "out", Eq1Predictor(),
                                     {"c.lambda": "lambda from the model", "c.nu": "nu from the model"})
    ax = drawing.figures["s-passfail.png"].axes[0]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["pass", "predicted otherwise, eq. (1)"]
    marked = sorted(tuple(p) for c in ax.collections for p in c.get_offsets())
    assert marked == [(0.0, 0.0), (1.0, 0.0)]  # the cells of lambda = 60 and 61
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("key size", "nu from the model")  # the spec's label wins
    evaluated = predict.evaluate(spec, rows, Eq1Predictor())
    assert evaluated["eq1"]["disagree"] == ["c.lambda=60, c.nu=10", "c.lambda=61, c.nu=10"]


def test_points_variants_and_stop_periods(tmp_path):
    (tmp_path / "g.json").write_text("{}")
    (tmp_path / "h.json").write_text("{}")
    raw = {"graph": "g.json", "stop_periods": {"omega": "c.omega", "periods": 3},
           "points": [{"graph": "h.json", "point_function": "m:f"}, {"c.gain": 2.0}],
           "grid": {"c.omega": [1.0, 2.0]}}
    spec = specs.parse(raw, tmp_path / "s.toml")
    points = grid.expand(spec)
    assert len(points) == 4
    assert {(os.path.basename(p.graph), p.function) for p in points} == {("h.json", "m:f"), ("g.json", None)}
    assert "c.gain" in spec.params and "function" in engine.columns(spec)
    task = engine.task(spec, points[0], tmp_path, {})
    assert task.stop_periods == (float(points[0].params["c.omega"]), 3.0)


def test_legend_labels_from_the_spec():
    spec = specs.load(Path(__file__).parents[1] / "examples" / "studies" / "fig7.toml")
    axes = ["graph", "algorithm", "function", "controller.seedSignDefect"]
    row = {"graph": "graphs/teleop_plain.json", "algorithm": "jacobi", "function": "run_model_point",
           "controller.seedSignDefect": "false", "controller.Ts": "0.020"}
    labels = spec.plots[0].labels
    # the three-term label wins over "graph=teleop_plain" and "algorithm=jacobi" (the monolithic
    # loop has no co-simulation schedule); seedSignDefect=false is labelled "" and left out
    assert heatmaps.legend_label(axes, row, labels) == "monolithic plaintext loop (no co-simulation delay)"
    assert heatmaps.legend_label([*axes, "controller.Ts"], {**row, "function": ""}, labels) == \
        "plaintext co-simulation, Jacobi, Ts = 20 ms"  # "" is the default point function, run_point
    defect = {**row, "graph": "graphs/teleop_encrypted.json", "function": "",
              "controller.seedSignDefect": "true"}
    assert heatmaps.legend_label(axes, defect, labels) == \
        "encrypted co-simulation, Jacobi, with the seed code's sign(vm) defect"
    # no labels: the raw values, short column names, empty values left out
    assert heatmaps.legend_label([*axes, "c.resolution"], {**row, "c.resolution": ""}, {}) == \
        "graph=teleop_plain, algorithm=jacobi, function=run_model_point, seedSignDefect=false"
    assert heatmaps._axis_label(spec.plots[0], "controller.Ts") == "step size Ts (s)"
    assert all(p.labels == spec.plots[0].labels for p in spec.plots)  # [labels] serves every figure


def test_plot_labels_add_to_the_spec_labels(tmp_path):
    (tmp_path / "g.json").write_text("{}")
    raw = {"graph": "g.json", "grid": {"c.a": [1], "c.b": [2]},
           "labels": {"c.a": "a", "algorithm = jacobi": "J"},
           "plot": [{"kind": "curve", "x": "c.a", "y": "c.b", "labels": {"c.a": "A", "c.b": "B"}}]}
    assert specs.parse(raw, tmp_path / "s.toml").plots[0].labels == {"c.a": "A", "algorithm=jacobi": "J",
                                                                      "c.b": "B"}
