"""The plaintext references against closed-form solutions and hand-derived numbers, and the
teleoperation reference with delays against the plain-controller co-simulation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from encdyn.references import duffing, teleop
from encdyn.runner import run_graph

DUFF = {"alpha": 1.0, "beta": 0.04, "delta": 1.0, "gamma": 0.1, "omega": 1.2, "x0": 1.0, "v0": 0.0,
        "Ts": 0.01}


def test_duffing_continuous_is_the_harmonic_oscillator_without_damping_forcing_or_cubic_term():
    p = {**DUFF, "beta": 0.0, "delta": 0.0, "gamma": 0.0, "alpha": 4.0}
    t = np.linspace(0.0, 5.0, 51)
    ref = duffing.continuous(p, t)
    assert np.allclose(ref["x"], np.cos(2 * t), atol=1e-9)
    assert np.allclose(ref["v"], -2 * np.sin(2 * t), atol=1e-9)


def test_duffing_euler_first_two_updates_by_hand():
    p = {**DUFF, "Ts": 0.1}
    ref = duffing.euler(p, np.array([0.0, 0.1, 0.2]))
    # k=0: a0 = 0.1 cos 0 - 0 - 1 - 0.04 = -0.94; v1 = -0.094; x1 = 1
    # k=1: a1 = 0.1 cos(0.12) + 0.094 - 1 - 0.04; v2 = v1 + 0.1 a1; x2 = 1 + 0.1 v1
    a1 = 0.1 * math.cos(0.12) + 0.094 - 1.0 - 0.04
    assert ref["x"].tolist() == pytest.approx([1.0, 1.0, 1.0 - 0.0094], abs=1e-15)
    assert ref["v"].tolist() == pytest.approx([0.0, -0.094, -0.094 + 0.1 * a1], abs=1e-15)


def test_duffing_euler_converges_to_the_continuous_solution():
    t = np.linspace(0.0, 10.0, 101)
    exact = duffing.continuous(DUFF, t)["x"]
    errs = [np.max(np.abs(duffing.euler({**DUFF, "Ts": ts}, t)["x"] - exact)) for ts in (0.01, 0.001)]
    assert errs[1] < errs[0] / 8  # first order: ten times smaller step, about ten times smaller error


def _plant(**kw):
    base = {"m": 2.0, "b": 0.0, "mu": 0.0, "x0": 0.0, "v0": 0.0, "f_amp": 0.0, "f_start": 0.0, "f_stop": 0.0,
            "x_wall": 10.0, "k_wall": 0.0, "b_wall": 0.0}
    base.update(kw)
    return teleop.make_plant(base, remote="k_wall" in kw)


def test_plant_viscous_response_to_a_held_force():
    p = _plant(b=4.0)
    for k in range(10):
        p.step(0.1 * k, 0.1, 3.0)
    # m v' = tau - b v: v = (tau/b)(1 - exp(-b t/m)), x = (tau/b)(t - (m/b)(1 - exp(-b t/m)))
    e = math.exp(-4.0 * 1.0 / 2.0)
    assert p.v == pytest.approx(0.75 * (1 - e), rel=1e-9)
    assert p.x == pytest.approx(0.75 * (1.0 - 0.5 * (1 - e)), rel=1e-9)


def test_plant_sticks_while_forces_do_not_exceed_friction_and_stops_where_coulomb_says():
    p = _plant(mu=1.0)
    p.step(0.0, 1.0, 0.9)
    assert (p.x, p.v) == (0.0, 0.0)
    q = _plant(mu=1.0, v0=2.0)
    q.step(0.0, 10.0, 0.0)
    # decelerates at mu/m = 0.5 until t = 4, then stays: x = v0^2 / (2 * 0.5) = 4
    assert q.v == 0.0 and q.x == pytest.approx(4.0, rel=1e-9)


def test_operator_force_pulse_and_wall():
    p = _plant(f_amp=2.0, f_start=0.25, f_stop=0.75)
    p.step(0.0, 1.0, 0.0)
    assert p.v == pytest.approx(2.0 * 0.5 / 2.0, rel=1e-9)  # impulse / m
    wall = _plant(x_wall=0.1, k_wall=100.0, b_wall=5.0, b=2.0)
    for k in range(100):
        wall.step(0.1 * k, 0.1, 5.0)
    assert wall.x == pytest.approx(0.1 + 5.0 / 100.0, rel=1e-6)  # spring holds the push at rest
    assert wall.env_force(10.0) == pytest.approx(5.0, rel=1e-5)


def test_controller_equations_8_and_9():
    p = {"mm": 0.8, "ms": 3.0, "mms": 0.5, "mu_m": 0.1, "mu_s": 0.5, "kp": 300.0, "kd": 12.0, "cf": 0.9}
    tm, ts = teleop.controller(p, {"x": 0.1, "v": 0.2, "a": 1.0}, {"x": 0.05, "v": -0.1, "a": -2.0})
    assert tm == pytest.approx(0.3 * 1.0 + 300 * (-0.05) + 12 * (-0.3) + 0.09)
    assert ts == pytest.approx(2.5 * -2.0 + 300 * 0.05 + 12 * 0.3 - 0.45)


def _teleop(built_fmu_dir, repo_root, stop):
    g = json.loads((repo_root / "examples" / "teleop_plain.json").read_text())
    for c in g["components"].values():
        c["fmu"] = str(built_fmu_dir / c["fmu"].rsplit("/", 1)[1])
    g["experiment"]["stop"] = stop
    return g


@pytest.mark.parametrize("defect", [False, True], ids=["eqs-8-9", "seedSignDefect"])
@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_teleop_reference_with_delays_agrees_with_the_plain_cosimulation(built_fmu_dir, repo_root, algorithm,
                                                                         defect):
    # Stated tolerance: 0.1 % L2 at the plants' default internal step (what remains is their
    # fixed-step RK4 against solve_ivp; measured 0.006 % over the example's 4 s).
    g = _teleop(built_fmu_dir, repo_root, 2.0)
    if defect:  # the reference reads the switch from the graph, as it reads every parameter
        g["components"]["controller"]["parameters"]["seedSignDefect"] = True
    run = run_graph(g, algorithm=algorithm)
    delayed = run.summary
    assert delayed["error_l2_percent"] < 0.1
    assert delayed["parameters"]["controller.seedSignDefect"] is defect
    if defect:  # and the switch matters: eqs (8)-(9)'s reference is beyond the tolerance from it
        ref = run_graph(_teleop(built_fmu_dir, repo_root, 2.0), algorithm=algorithm).table["remote.x:ref"]
        gap = np.linalg.norm(run.table["remote.x"] - ref) / np.linalg.norm(ref)
        assert 100 * gap > 0.2  # measured 0.28 % (Gauss-Seidel) and 1.0 % (Jacobi)
    g["reference"]["model"] = "teleop-monolithic"
    mono = run_graph(g, algorithm=algorithm).summary["error_l2_percent"]
    if algorithm == "jacobi":  # Jacobi's one-step delays are a large error of their own
        assert mono > 10 * delayed["error_l2_percent"]
    else:  # plants, then controller: the controller reads fresh values, as the sampled loop does
        assert delayed["order"] == ["local", "remote", "controller"]
        assert mono == pytest.approx(delayed["error_l2_percent"], rel=1e-9)


def test_monolithic_loop_samples_the_controller_at_ts_whatever_the_recording_step():
    local = {"m": 0.8, "b": 1.0, "mu": 0.1, "x0": 0.0, "v0": 0.0, "f_amp": 2.0, "f_start": 0.02,
             "f_stop": 0.3}
    remote = {"m": 3.0, "b": 4.0, "mu": 0.5, "x0": 0.0, "v0": 0.0, "x_wall": 0.2, "k_wall": 2000.0,
              "b_wall": 20.0}
    ctrl = {"mm": 0.8, "ms": 3.0, "mms": 0.5, "mu_m": 0.1, "mu_s": 0.5, "kp": 300.0, "kd": 12.0, "cf": 0.9,
            "Ts": 0.004}
    at_ts = teleop.closed_loop(local, remote, ctrl, 0.004 * np.arange(101))
    finer = teleop.closed_loop(local, remote, ctrl, 0.002 * np.arange(201))
    coarser = teleop.closed_loop(local, remote, ctrl, 0.008 * np.arange(51))
    assert np.max(np.abs(at_ts["xm"])) > 0.01  # the arm moved
    for var in ("xm", "vs", "tau_s"):
        assert np.allclose(finer[var][::2], at_ts[var], rtol=0, atol=1e-9)
        assert np.allclose(coarser[var], at_ts[var][::2], rtol=0, atol=1e-9)
    assert np.array_equal(finer["tau_m"][1::2], finer["tau_m"][::2][:-1])  # held between samples


def test_lag_feeds_the_chosen_paths_the_previous_sample():
    ctrl = {"mm": 1.0, "ms": 2.0, "mms": 0.5, "kp": 300.0, "kd": 12.0, "cf": 0.9, "mu_m": 0.2, "mu_s": 0.3}
    ym, ys = {"x": 0.1, "v": 0.2, "a": 1.5}, {"x": 0.05, "v": -0.1, "a": -2.0}
    ym0, ys0 = {"x": 0.09, "v": 0.3, "a": 1.0}, {"x": 0.04, "v": 0.1, "a": -1.0}
    # tau_m = (mm - mms) am + kp (xs - xm) + kd (vs - vm) + cf mu_m sign(vm), by hand:
    # cross lag: own (m) fresh, other (s) old: 0.5*1.5 + 300*(0.04 - 0.1) + 12*(0.1 - 0.2) + 0.18
    tau_m, tau_s = teleop.lagged(ctrl, (ym, ys), (ym0, ys0), "cross")
    assert tau_m == pytest.approx(0.75 - 18.0 - 1.2 + 0.18)
    # tau_s with its own (s) fresh, the other (m) old: 1.5*(-2) + 300*(0.09 - 0.05) + 12*(0.3 + 0.1) - 0.27
    assert tau_s == pytest.approx(-3.0 + 12.0 + 4.8 - 0.27)
    assert teleop.lagged(ctrl, (ym, ys), (ym0, ys0), "none") == teleop.controller(ctrl, ym, ys)
    assert teleop.lagged(ctrl, (ym, ys), (ym0, ys0), "both") == teleop.controller(ctrl, ym0, ys0)
    own = teleop.lagged(ctrl, (ym, ys), (ym0, ys0), "own")
    assert own == (teleop.controller(ctrl, ym0, ys)[0], teleop.controller(ctrl, ym, ys0)[1])
