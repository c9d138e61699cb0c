"""Teleoperation FMUs: plants against scipy solve_ivp and closed forms, controllers against
eqs (8)-(9) evaluated in Python, and the closed loop's behaviour at the chosen defaults."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmu_support import Instance, rms, teleop_loop
from scipy.integrate import solve_ivp


def plant_run(fmu, params: dict, taus: list[float], h: float) -> np.ndarray:
    inst = Instance(fmu)
    inst.set(tau=taus[0])
    inst.init(**params)
    rows = [inst.get("x", "v", "a")]
    for tau in taus:
        inst.set(tau=tau)
        inst.step(h)
        rows.append(inst.get("x", "v", "a"))
    inst.close()
    return np.array(rows)


def reference(rhs, y0: tuple[float, float], taus: list[float], h: float) -> np.ndarray:
    """solve_ivp over each step with that step's held tau (piecewise-constant input)."""
    y, rows = np.array(y0, dtype=float), [y0]
    for k, tau in enumerate(taus):
        sol = solve_ivp(
            lambda t, z, tau=tau: [z[1], rhs(t, z[0], z[1], tau)],
            (k * h, (k + 1) * h),
            y,
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
        )
        y = sol.y[:, -1]
        rows.append(tuple(y))
    return np.array(rows)


def test_local_plant_matches_solve_ivp(built_fmu_dir):
    p = {
        "m": 0.8,
        "b": 1.0,
        "mu": 0.1,
        "x0": 0.02,
        "v0": 0.1,
        "hInt": 0.001,
        "f_amp": 2.0,
        "f_start": 0.5,
        "f_stop": 1.5,
    }
    h, taus = 0.01, [0.5 + 0.3 * math.sin(k) for k in range(200)]

    def rhs(t: float, x: float, v: float, tau: float) -> float:  # v > 0 throughout: friction is -mu
        f = p["f_amp"] if p["f_start"] <= t + 1e-12 < p["f_stop"] else 0.0
        return (tau + f - p["b"] * v - p["mu"]) / p["m"]

    got = plant_run(built_fmu_dir / "TeleopLocalPlant.fmu", p, taus, h)
    ref = reference(rhs, (p["x0"], p["v0"]), taus, h)
    assert np.all(got[:, 1] > 0)
    np.testing.assert_allclose(got[:, :2], ref, rtol=0, atol=1e-9)
    acc = [rhs((k + 1) * h, *ref[k + 1], taus[k]) for k in range(len(taus))]
    np.testing.assert_allclose(got[1:, 2], acc, rtol=0, atol=1e-8)


def test_remote_plant_against_the_wall_matches_solve_ivp(built_fmu_dir):
    p = {
        "m": 3.0,
        "b": 4.0,
        "mu": 0.0,
        "x0": 0.0,
        "v0": 0.0,
        "hInt": 0.001,
        "x_wall": 0.05,
        "k_wall": 2000.0,
        "b_wall": 20.0,
    }
    h, taus = 0.01, [3.0 + math.sin(0.1 * k) for k in range(150)]

    def rhs(t: float, x: float, v: float, tau: float) -> float:
        fs = max(0.0, p["k_wall"] * (x - p["x_wall"]) + p["b_wall"] * v) if x > p["x_wall"] else 0.0
        return (tau - fs - p["b"] * v) / p["m"]

    got = plant_run(built_fmu_dir / "TeleopRemotePlant.fmu", p, taus, h)
    ref = reference(rhs, (p["x0"], p["v0"]), taus, h)
    assert got[:, 0].max() > p["x_wall"]  # it reaches the wall
    # The plant cuts its RK4 steps at contact (where b_wall v jumps) and where the force clamps
    # at 0, so it stays fourth order: ~1e-9 at hInt = 1 ms against the wall's 26 rad/s.
    np.testing.assert_allclose(got[:, :2], ref, rtol=0, atol=1e-7)


def test_friction_sticks_and_stops(built_fmu_dir):
    fmu = built_fmu_dir / "TeleopLocalPlant.fmu"
    m, b, mu = 0.8, 1.0, 0.1
    stuck = plant_run(fmu, {"m": m, "b": b, "mu": mu, "x0": 0.3, "f_amp": 0.0}, [0.09, -0.09] * 20, 0.01)
    assert np.all(stuck == [0.3, 0.0, 0.0])  # |tau| <= mu at rest: no motion at all
    v0 = 0.5  # coasting with tau = 0: m v' = -b v - mu until v = 0, then it stays
    stop = plant_run(fmu, {"m": m, "b": b, "mu": mu, "v0": v0, "f_amp": 0.0}, [0.0] * 200, 0.01)
    t_stop = m / b * math.log((v0 + mu / b) / (mu / b))
    x_stop = m / b * (v0 + mu / b) * (1 - math.exp(-b * t_stop / m)) - mu / b * t_stop
    assert stop[-1, 1] == 0.0 and stop[-1, 2] == 0.0
    assert stop[-1, 0] == pytest.approx(x_stop, abs=1e-9)  # the stop instant is located
    after = math.ceil(t_stop / 0.01) + 1
    assert np.all(stop[after:, 0] == stop[-1, 0])


def test_operator_force_profile(built_fmu_dir):
    inst = Instance(built_fmu_dir / "TeleopLocalPlant.fmu")
    inst.init(f_amp=3.0, f_start=0.02, f_stop=0.05)
    seen = [inst.get("f_m")[0]]
    for _ in range(8):
        inst.step(0.01)
        seen.append(inst.get("f_m")[0])
    inst.close()
    assert seen == [0.0, 0.0, 3.0, 3.0, 3.0, 0.0, 0.0, 0.0, 0.0]


CTRL = {"mm": 0.8, "ms": 3.0, "mms": 0.5, "mu_m": 0.1, "mu_s": 0.5, "kp": 300.0, "kd": 12.0, "cf": 0.9}
SIGNALS = ("xm", "vm", "am", "xs", "vs", "as")


def sign(v: float) -> int:
    return (v > 0) - (v < 0)


def eqs_8_9(c: dict, s: dict, seed_sign_defect: bool = False) -> tuple[float, float]:
    """Eqs (8)-(9); with seed_sign_defect, tau_s's friction term from sign(vm) as the seed code has it."""
    v_friction_s = s["vm"] if seed_sign_defect else s["vs"]
    tau_m = (
        (c["mm"] - c["mms"]) * s["am"]
        + c["kp"] * (s["xs"] - s["xm"])
        + c["kd"] * (s["vs"] - s["vm"])
        + c["cf"] * c["mu_m"] * sign(s["vm"])
    )
    tau_s = (
        (c["ms"] - c["mms"]) * s["as"]
        + c["kp"] * (s["xm"] - s["xs"])
        + c["kd"] * (s["vm"] - s["vs"])
        + c["cf"] * c["mu_s"] * sign(v_friction_s)
    )
    return tau_m, tau_s


def quantized_8_9(c: dict, s: dict, res: float, seed_sign_defect: bool = False) -> tuple[float, float]:
    def q(y: float) -> int:  # scale 1, ties away from zero
        z = y / res
        return int(math.copysign(math.floor(abs(z) + 0.5), z))

    gm, gs, kp, kd = q(c["mm"] - c["mms"]), q(c["ms"] - c["mms"]), q(c["kp"]), q(c["kd"])
    fm, fs = q(c["cf"] * c["mu_m"]), q(c["cf"] * c["mu_s"])
    x = {k: q(s[k]) for k in SIGNALS}
    sm, ss = q(sign(s["vm"])), q(sign(s["vm" if seed_sign_defect else "vs"]))
    tau_m = gm * x["am"] + kp * (x["xs"] - x["xm"]) + kd * (x["vs"] - x["vm"]) + fm * sm
    tau_s = gs * x["as"] + kp * (x["xm"] - x["xs"]) + kd * (x["vm"] - x["vs"]) + fs * ss
    return tau_m * res**2, tau_s * res**2


def signal_sequence(n: int) -> list[dict[str, float]]:
    rng = np.random.default_rng(8)
    seq = [{k: float(rng.normal(scale=0.3)) for k in SIGNALS} for _ in range(n)]
    seq[3]["vm"] = 0.0  # sign(0) = 0
    seq[5]["vs"] = 0.0
    return seq


def controller_run(fmu, seq: list[dict[str, float]], **params) -> tuple[list[tuple[float, float]], Instance]:
    inst = Instance(fmu)
    inst.set(**seq[0])
    inst.init(**params)
    out = [tuple(inst.get("tau_m", "tau_s"))]
    for s in seq[1:]:
        inst.set(**s)
        inst.step(0.004)
        out.append(tuple(inst.get("tau_m", "tau_s")))
    return out, inst


def test_signal_sequence_tells_the_sign_defect_apart():
    # Otherwise the seedSignDefect cases below could not fail: sign(vm) != sign(vs) at some samples.
    seq = signal_sequence(40)
    assert sum(sign(s["vm"]) != sign(s["vs"]) for s in seq) >= 10
    assert any(eqs_8_9(CTRL, s, True)[1] != eqs_8_9(CTRL, s)[1] for s in seq)


# None: the FMU's default (false); True/False: set explicitly.
SIGN_DEFECT = [None, False, True]


@pytest.mark.parametrize("defect", SIGN_DEFECT)
def test_plain_controller_is_eqs_8_9(built_fmu_dir, defect):
    seq = signal_sequence(40)
    c = dict(CTRL, kp=250.0, cf=0.8)
    extra = {} if defect is None else {"seedSignDefect": defect}
    got, inst = controller_run(built_fmu_dir / "TeleopControllerPlain.fmu", seq, kp=250.0, cf=0.8, **extra)
    inst.close()
    np.testing.assert_allclose(got, [eqs_8_9(c, s, bool(defect)) for s in seq], rtol=1e-14, atol=1e-12)


@pytest.mark.parametrize("defect", SIGN_DEFECT)
def test_encrypted_controller_with_plain_backend_is_the_quantized_computation(built_fmu_dir, defect):
    seq = signal_sequence(40)
    extra = {} if defect is None else {"seedSignDefect": defect}
    got, inst = controller_run(built_fmu_dir / "TeleopControllerEncrypted.fmu", seq, cipher="plain", **extra)
    inst.close()
    assert got == [quantized_8_9(CTRL, s, 0.005, bool(defect)) for s in seq]


def test_encrypted_controller_with_dyer_decrypts_exactly(built_fmu_dir):
    seq = signal_sequence(40)
    got, inst = controller_run(built_fmu_dir / "TeleopControllerEncrypted.fmu", seq, seed=2)
    events, noise_bits = inst.get("overflowEvents", "maxNoiseBits")
    inst.close()
    assert events == 0 and noise_bits > 0
    assert got == [quantized_8_9(CTRL, s, 0.005) for s in seq]
    # Quantization error of scale-1 signals, bounded term by term (resolution 0.005).
    bound = 0.0025 * (2.5 + 2 * 300 + 2 * 12 + 0.45) + 0.0025 * 2 * 1.0 + 0.0025**2 * 8
    plain = [eqs_8_9(CTRL, s) for s in seq]
    assert max(abs(a - b) for g, p in zip(got, plain, strict=True) for a, b in zip(g, p, strict=True)) < bound


@pytest.mark.parametrize(("diagnose", "unclassified_per_evaluation"), [(False, 2), (True, 0)])
def test_encrypted_controller_counts_unclassified_decryptions(built_fmu_dir, diagnose,
                                                              unclassified_per_evaluation):
    # One evaluation at initialization and one per step, each decrypting tau_m and tau_s.
    seq = signal_sequence(40)
    fmu = built_fmu_dir / "TeleopControllerEncrypted.fmu"
    got, inst = controller_run(fmu, seq, seed=2, diagnose=diagnose)
    events, unclassified = inst.get("overflowEvents", "unclassifiedDecryptions")
    inst.close()
    assert (events, unclassified) == (0, unclassified_per_evaluation * len(seq))
    assert got == [quantized_8_9(CTRL, s, 0.005) for s in seq]


def test_loop_tracks_without_delay_at_20ms_and_with_jacobi_only_at_4ms(built_fmu_dir):
    gs20 = teleop_loop(built_fmu_dir, 0.02, "gauss-seidel")
    jac20 = teleop_loop(built_fmu_dir, 0.02, "jacobi")
    jac4 = teleop_loop(built_fmu_dir, 0.004, "jacobi")
    for good in (gs20, jac4):
        assert rms(good["xm"] - good["xs"]) < 0.01  # tracks within 1 cm rms
        assert good["xs"].max() > 0.2  # free motion up to the wall at 0.2 m, then contact
        assert good["xs"].max() < 0.22
    assert np.abs(jac20["xm"]).max() > 1.0  # the Jacobi delays at 20 ms destabilize the loop


def test_encrypted_loop_works_at_4ms(built_fmu_dir):
    run = teleop_loop(
        built_fmu_dir, 0.004, "jacobi", "TeleopControllerEncrypted", controller_params={"seed": 4}
    )
    assert run["overflowEvents"] == 0
    assert rms(run["xm"] - run["xs"]) < 0.01 and run["xs"].max() > 0.2


def seed_8_9(c: dict, s: dict, res: float) -> tuple[int, int]:
    """The seed code's integers of tau_m and tau_s at scale 2: the mass gains formed as
    q(mm) + q(-mms) and q(ms) + q(-mms) (each mass encoded on its own), tau_s's sign from vm."""
    def q(y: float) -> int:
        z = y / res
        return int(math.copysign(math.floor(abs(z) + 0.5), z))

    gm, gs = q(c["mm"]) + q(-c["mms"]), q(c["ms"]) + q(-c["mms"])
    kp, kd, fm, fs = q(c["kp"]), q(c["kd"]), q(c["cf"] * c["mu_m"]), q(c["cf"] * c["mu_s"])
    x = {k: q(s[k]) for k in SIGNALS}
    tau_m = gm * x["am"] + kp * (x["xs"] - x["xm"]) + kd * (x["vs"] - x["vm"]) + fm * q(sign(s["vm"]))
    tau_s = gs * x["as"] + kp * (x["xm"] - x["xs"]) + kd * (x["vm"] - x["vs"]) + fs * q(sign(s["vm"]))
    return tau_m, tau_s


# masses that are not multiples of the resolution, so that q(mm) + q(-mms) != q(mm - mms)
ODD_MASSES = {"mm": 0.8049, "ms": 3.0049, "mms": 0.4951}


def test_seed_profile_forms_the_mass_gains_in_ciphertext(built_fmu_dir):
    seq = signal_sequence(40)
    c = dict(CTRL, **ODD_MASSES)
    got, inst = controller_run(built_fmu_dir / "TeleopControllerEncrypted.fmu", seq, cipher="plain",
                               seedProfile=True, seedSignDefect=True, resolution=0.01, **ODD_MASSES)
    inst.close()
    want = [tuple(m * 0.01**2 for m in seed_8_9(c, s, 0.01)) for s in seq]
    assert got == want and want != [quantized_8_9(c, s, 0.01, True) for s in seq]


def test_seed_profile_with_dyer_decrypts_the_seed_integers(built_fmu_dir):
    seq = signal_sequence(40)
    got, inst = controller_run(built_fmu_dir / "TeleopControllerEncrypted.fmu", seq, seed=5, seedProfile=True,
                               seedSignDefect=True, resolution=0.01, **{"lambda": 128, "rhoPrime": 32})
    events = inst.get("overflowEvents")
    inst.close()
    assert events == [0]
    assert got == [tuple(m * 0.01**2 for m in seed_8_9(CTRL, s, 0.01)) for s in seq]


@pytest.mark.parametrize("decode32", [0, 1, 2])
def test_teleop_decode32_on_a_force_above_int32_max(built_fmu_dir, decode32):
    # kp = 1e5 and xs - xm = 1 m: tau_m = 1e5 N, the integer 4e9 at scale 2 (Delta = 0.005), above
    # INT32_MAX (tau > 53.7 kN): saturated to INT32_MAX or wrapped to 4e9 - 2^32
    s = {"xm": 0.0, "vm": 0.0, "am": 0.0, "xs": 1.0, "vs": 0.0, "as": 0.0}
    got, inst = controller_run(built_fmu_dir / "TeleopControllerEncrypted.fmu", [s], cipher="plain",
                               kp=1e5, decode32=decode32)
    inst.close()
    m = quantized_8_9(dict(CTRL, kp=1e5), s, 0.005)
    ints = [round(t / 0.005**2) for t in m]
    assert ints[0] > 2**31 - 1 and ints[1] < -(2**31)
    want = {0: ints, 1: [2**31 - 1, -(2**31)], 2: [(i + 2**31) % 2**32 - 2**31 for i in ints]}[decode32]
    assert list(got[0]) == [i * 0.005**2 for i in want]

