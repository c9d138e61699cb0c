"""DuffingPlain and DuffingEncrypted against independent Python versions of eqs (3)-(5)."""

from __future__ import annotations

import math

import pytest
from duffing_reference import P, encode, euler, quantized
from fmu_support import Instance, call_fails


def run(fmu, steps: int, h: float, **params) -> tuple[list[tuple[float, float]], Instance]:
    inst = Instance(fmu)
    inst.init(**params)
    out = []
    for _ in range(steps):
        inst.step(h)
        out.append(tuple(inst.get("x", "v")))
    return out, inst


def test_plain_matches_python_euler(built_fmu_dir):
    p = dict(P, omega=1.7, x0=0.5, v0=-0.3, Ts=0.02)
    got, inst = run(
        built_fmu_dir / "DuffingPlain.fmu", 500, 0.02, **{k: p[k] for k in ("omega", "x0", "v0", "Ts")}
    )
    inst.close()
    for (x, v), (xr, vr) in zip(got, euler(p, 500), strict=True):
        assert abs(x - xr) <= 1e-12 and abs(v - vr) <= 1e-12


def test_steps_of_several_updates_equal_single_updates(built_fmu_dir):
    fmu = built_fmu_dir / "DuffingPlain.fmu"
    single, a = run(fmu, 100, 0.01)
    multi, b = run(fmu, 20, 0.05)
    a.close(), b.close()
    assert multi == single[4::5]


def test_encrypted_with_plain_backend_is_the_quantized_computation(built_fmu_dir):
    got, inst = run(built_fmu_dir / "DuffingEncrypted.fmu", 1000, 0.01, cipher="plain")
    assert inst.get("overflowEvents") == [0]
    inst.close()
    assert got == quantized(P, 1000, 0.005)


def test_encrypted_with_coarser_resolution_is_the_quantized_computation(built_fmu_dir):
    got, inst = run(
        built_fmu_dir / "DuffingEncrypted.fmu", 300, 0.02, cipher="plain", resolution=0.01, Ts=0.02
    )
    inst.close()
    assert got == quantized(dict(P, Ts=0.02), 300, 0.01)


# Tolerance of the encrypted run against DuffingPlain at the defaults: the quantization of x, v,
# x^3 and cos at resolution 0.005 moves the trajectory by well under one resolution step.
TOLERANCE = 0.002


def test_dyer_at_defaults_decrypts_exactly_and_stays_near_plain(built_fmu_dir):
    enc, inst = run(built_fmu_dir / "DuffingEncrypted.fmu", 200, 0.1, seed=11)
    diag = dict(
        zip(("overflowEvents", "maxNoiseBits"), inst.get("overflowEvents", "maxNoiseBits"), strict=True)
    )
    inst.close()
    assert diag["overflowEvents"] == 0 and diag["maxNoiseBits"] > 0  # really ciphertexts, never overflowing
    assert enc == quantized(P, 2000, 0.005)[9::10]
    plain, ref = run(built_fmu_dir / "DuffingPlain.fmu", 200, 0.1)
    ref.close()
    assert (
        max(abs(a - b) for e, p in zip(enc, plain, strict=True) for a, b in zip(e, p, strict=True))
        < TOLERANCE
    )


def test_dyer_past_the_noise_bound_reports_noise_overflow(built_fmu_dir):
    lam, rho, rho_prime, res = 128, 1, 36, 0.005
    nu = rho_prime - rho
    # Fresh noise is about kappa^2 = 2^(2 nu); a degree-d product about 2^(2 nu d). Both outputs
    # (d = 2 and 3) pass p/2 = 2^(lambda - 1); their plaintexts (< 2^23) stay far below kappa/2.
    assert 2 * nu * 2 > lam - 1 and math.log2(abs(encode(1.0, 3, res)) * 4) < nu - 1
    inst = Instance(built_fmu_dir / "DuffingEncrypted.fmu")
    inst.init(seed=5, **{"lambda": lam, "rhoPrime": rho_prime})
    inst.step(0.01)
    noise, plain, events = inst.get("overflowNoise", "overflowPlaintext", "overflowEvents")
    inst.close()
    assert (noise, plain, events) == (2, 0, 2)


OVERFLOWS = ("overflowPlaintext", "overflowNoise", "overflowEvents")


@pytest.mark.parametrize(("diagnose", "unclassified_per_update"), [(False, 2), (True, 0)])
def test_unclassified_decryptions_count_what_diagnosis_did_not_check(built_fmu_dir, diagnose,
                                                                      unclassified_per_update):
    # Each update decrypts v and x once. Without diagnosis none is classified (the overflow
    # counters stay 0 though nothing was checked); with it, at the defaults, every one is.
    steps = 50
    got, inst = run(built_fmu_dir / "DuffingEncrypted.fmu", steps, 0.01, seed=3, diagnose=diagnose)
    counts = dict(zip((*OVERFLOWS, "unclassifiedDecryptions"),
                      inst.get(*OVERFLOWS, "unclassifiedDecryptions"), strict=True))
    inst.close()
    assert counts == {"overflowPlaintext": 0, "overflowNoise": 0, "overflowEvents": 0,
                      "unclassifiedDecryptions": unclassified_per_update * steps}
    assert got == quantized(P, steps, 0.005)  # the decryptions were exact either way


def test_noise_overflow_without_diagnosis_is_unclassified_not_zero_events(built_fmu_dir):
    # The parameters of test_dyer_past_the_noise_bound_reports_noise_overflow: both decryptions
    # of the step overflow the noise bound, but with diagnose = false they are only unclassified.
    inst = Instance(built_fmu_dir / "DuffingEncrypted.fmu")
    inst.init(seed=5, diagnose=False, **{"lambda": 128, "rhoPrime": 36})
    inst.step(0.01)
    got = inst.get(*OVERFLOWS, "unclassifiedDecryptions")
    inst.close()
    assert got == [0, 0, 0, 2]


def test_step_not_a_multiple_of_ts_is_an_error(built_fmu_dir):
    inst = Instance(built_fmu_dir / "DuffingEncrypted.fmu")
    inst.init(cipher="plain")
    assert call_fails(inst.step, 0.025)
    assert "h = 0.025 is not a whole multiple of the sample time Ts = 0.01" in inst.messages()
    inst.close()


@pytest.mark.parametrize("h", [0.01, 0.03])
def test_plain_and_encrypted_step_alike(built_fmu_dir, h):
    plain, a = run(built_fmu_dir / "DuffingPlain.fmu", 30, h)
    enc, b = run(built_fmu_dir / "DuffingEncrypted.fmu", 30, h, cipher="plain", resolution=1e-4)
    a.close(), b.close()
    assert max(abs(p[0] - e[0]) for p, e in zip(plain, enc, strict=True)) < 1e-3


@pytest.mark.parametrize("name, params", [("DuffingPlain", {}), ("DuffingEncrypted", {"cipher": "plain"})])
def test_non_positive_ts_is_refused_at_initialization(built_fmu_dir, name, params):
    inst = Instance(built_fmu_dir / f"{name}.fmu")
    assert call_fails(inst.init, Ts=0.0, **params)
    assert "parameter Ts = 0: the sample time must be > 0" in inst.messages()
    inst.close()


INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1


def int32(m: int, decode32: int) -> int:
    """m through the seed code's 32-bit int: unchanged when it fits; else saturated at the bounds
    (decode32 = 1, Boost's static_cast<int>) or wrapped modulo 2^32 (decode32 = 2)."""
    if decode32 == 0 or INT32_MIN <= m <= INT32_MAX:
        return m
    if decode32 == 1:
        return max(INT32_MIN, min(INT32_MAX, m))
    return (m - INT32_MIN) % 2**32 + INT32_MIN


def seed_step(p: dict[str, float], n: int, res: float, decode32: int = 0) -> list[tuple[float, float]]:
    """The seed authors' step with exact integers: Ts at scale 2 in the v update (v at scale 4) and
    at scale 1 in the x update (x at scale 2), the forcing gamma sin(omega t + omega pi/2)
    quantized in plaintext and multiplied by Enc(1); each result decoded through int32()."""
    nd, na, nb = (encode(c, 1, res) for c in (-p["delta"], -p["alpha"], -p["beta"]))
    ts2, ts1, one = encode(p["Ts"], 2, res), encode(p["Ts"], 1, res), encode(1.0, 1, res)
    x, v, out = p["x0"], p["v0"], []
    for k in range(n):
        t = k * p["Ts"]
        f = encode(p["gamma"] * math.sin(p["omega"] * t + p["omega"] * math.pi / 2), 1, res)
        a = f * one + nd * encode(v, 1, res) + na * encode(x, 1, res) + nb * encode(x * x * x, 1, res)
        v_next = ts2 * a + encode(v, 4, res)  # scale 4
        x_next = ts1 * encode(v, 1, res) + encode(x, 2, res)  # scale 2
        x, v = int32(x_next, decode32) * res**2, int32(v_next, decode32) * res**4
        out.append((x, v))
    return out


@pytest.mark.parametrize("res, ts", [(0.005, 0.01), (0.0043, 0.01)])
def test_seed_profile_with_plain_backend_is_the_seed_step(built_fmu_dir, res, ts):
    got, inst = run(built_fmu_dir / "DuffingEncrypted.fmu", 800, ts, cipher="plain", seedProfile=True,
                    resolution=res, Ts=ts)
    inst.close()
    want = seed_step(dict(P, Ts=ts), 800, res)
    assert got == want and got != quantized(dict(P, Ts=ts), 800, res)  # exact, and really another step


def test_seed_profile_position_update_takes_ts_at_scale_1(built_fmu_dir):
    # at Delta = 0.004, Ts = 0.01 is 625 Delta^2 exactly but round(2.5) = 3 Delta = 0.012 at scale 1:
    # the seed's x update advances x by 0.012 v per step, its v update by 0.01 a
    got, inst = run(built_fmu_dir / "DuffingEncrypted.fmu", 1, 0.01, cipher="plain", seedProfile=True,
                    resolution=0.004, v0=0.5)
    inst.close()
    assert got[0][0] == (encode(0.01, 1, 0.004) * encode(0.5, 1, 0.004) + encode(1.0, 2, 0.004)) * 0.004**2
    assert got[0][0] == pytest.approx(1.0 + 0.012 * 0.5, abs=1e-12)


@pytest.mark.parametrize("decode32", [0, 1, 2])
@pytest.mark.parametrize("cipher", ["plain", "dyer"])
def test_decode32_on_a_velocity_above_int32_max(built_fmu_dir, cipher, decode32):
    # v0 = 1.5 at Delta = 0.005: the first v_next, 1.4756..., is the integer 2.36e9 at scale 4, above
    # INT32_MAX = 2.147e9 (|v| > 1.342): saturated to 1.342 or wrapped to -1.32 (2.36e9 - 2^32)
    p = dict(P, v0=1.5)
    got, inst = run(built_fmu_dir / "DuffingEncrypted.fmu", 5, 0.01, cipher=cipher, seed=3, seedProfile=True,
                    v0=1.5, decode32=decode32)
    events = inst.get("overflowEvents")
    inst.close()
    exact = seed_step(p, 5, 0.005)
    assert round(exact[0][1] / 0.005**4) > INT32_MAX  # the constructed value
    assert events == [0] and got == seed_step(p, 5, 0.005, decode32)
    first_v = {0: exact[0][1], 1: INT32_MAX * 0.005**4, 2: (round(exact[0][1] / 0.005**4) - 2**32) * 0.005**4}
    assert got[0][1] == first_v[decode32]


def test_decode32_outside_its_modes_is_refused(built_fmu_dir):
    inst = Instance(built_fmu_dir / "DuffingEncrypted.fmu")
    assert call_fails(inst.init, cipher="plain", decode32=3)
    assert "parameter decode32 = 3: expected 0 (exact), 1 (int32, saturating" in inst.messages()
    inst.close()


def test_seed_profile_with_dyer_decrypts_the_seed_step(built_fmu_dir):
    got, inst = run(built_fmu_dir / "DuffingEncrypted.fmu", 200, 0.01, seed=4, seedProfile=True)
    events = inst.get("overflowEvents")
    inst.close()
    assert events == [0] and got == seed_step(P, 200, 0.005)


def test_seed_profile_plain_fmu_follows_the_sine_forcing(built_fmu_dir):
    got, inst = run(built_fmu_dir / "DuffingPlain.fmu", 300, 0.01, seedProfile=True)
    inst.close()
    x, v = P["x0"], P["v0"]
    for k, (gx, gv) in enumerate(got):
        t = k * P["Ts"]
        a = P["gamma"] * math.sin(P["omega"] * t + P["omega"] * math.pi / 2) - P["delta"] * v \
            - P["alpha"] * x - P["beta"] * x * x * x
        x, v = x + P["Ts"] * v, v + P["Ts"] * a
        assert (gx, gv) == (x, v)


@pytest.mark.parametrize("profile", [False, True])
def test_reencrypted_parameters_decrypt_to_the_same_step(built_fmu_dir, profile):
    # fresh encryptions of exact parameter encodings change the noise, never the decrypted value
    steps = 150
    got, inst = run(built_fmu_dir / "DuffingEncrypted.fmu", steps, 0.01, seed=6, seedProfile=profile,
                    reencryptParameters=True)
    events = inst.get("overflowEvents")
    inst.close()
    want = seed_step(P, steps, 0.005) if profile else quantized(P, steps, 0.005)
    assert events == [0] and got == want
