"""The seed code's facts that docs/reproduction.md quotes (encdyn.reproduction.facts SEED and
SEED_TELEOP) against what the seed profiles of the running FMUs do: the decoding scales read off
their outputs, the smallest key they accept, the bound of their 32-bit decode."""

from __future__ import annotations

import math

import pytest
from fmu_support import Instance, call_fails

from encdyn.reproduction.facts import SEED, SEED_TELEOP

RES = 0.005
# a resolution 1/RES_ODD of which is no integer: Ts = 0.01 is then no multiple of a power of it, so
# an output at scale k is no multiple of RES_ODD^(k - 1)
RES_ODD = 0.0043


def scale_of(values: list[float], res: float) -> int:
    """The smallest k with every value an integer multiple of res^k: the scale it was decoded at."""
    return next(k for k in range(1, 9) if all(abs(v / res**k - round(v / res**k)) < 1e-3 for v in values))


def duffing_outputs(fmu, steps: int, **params) -> list[tuple[float, float]]:
    inst = Instance(fmu)
    inst.init(cipher="plain", seedProfile=True, **params)
    out = []
    for _ in range(steps):
        inst.step(0.01)
        out.append(tuple(inst.get("x", "v")))
    inst.close()
    return out


def smallest_accepted_nu(fmu) -> int:
    for nu in range(28, 40):
        inst = Instance(fmu)
        refused = call_fails(inst.init, seed=1, seedProfile=True, rhoPrime=nu + 1)
        inst.close()
        if not refused:
            return nu
    raise AssertionError("no nu accepted")


def test_duffing_seed_scales_are_the_documented_ones(built_fmu_dir):
    out = duffing_outputs(built_fmu_dir / "DuffingEncrypted.fmu", 200, resolution=RES_ODD)
    x_scale, v_scale = scale_of([x for x, _ in out], RES_ODD), scale_of([v for _, v in out], RES_ODD)
    assert (x_scale, v_scale) == (SEED["x_scale"], SEED["v_scale"])
    # v_next = Ts a + v with a at scale 2, x_next = Ts v + x with v at scale 1
    assert (v_scale - 2, x_scale - 1) == (SEED["ts_scale"], SEED["ts_x_scale"])


@pytest.mark.parametrize("model, facts", [("DuffingEncrypted", SEED),
                                          ("TeleopControllerEncrypted", SEED_TELEOP)])
def test_seed_prime_floor_is_the_documented_one(built_fmu_dir, model, facts):
    assert smallest_accepted_nu(built_fmu_dir / f"{model}.fmu") == facts["prime_floor_bits"]


def test_seed_decode_bound_is_the_documented_one(built_fmu_dir):
    # a velocity beyond the 32-bit bound decodes to the bound itself: 2^(bits - 1) - 1 at scale 4
    v = duffing_outputs(built_fmu_dir / "DuffingEncrypted.fmu", 1, v0=1.5, decode32=1)[0][1]
    assert math.log2(round(v / RES ** SEED["v_scale"]) + 1) + 1 == SEED["decode_bits"]


def test_teleop_seed_scale_is_the_documented_one(built_fmu_dir):
    inst = Instance(built_fmu_dir / "TeleopControllerEncrypted.fmu")
    res = SEED_TELEOP["resolution"]
    inst.set(xm=0.0123, vm=-0.0456, am=0.789, xs=0.0321, vs=0.0654, **{"as": -0.987})
    inst.init(cipher="plain", seedProfile=True, seedSignDefect=True, resolution=res)
    taus = list(inst.get("tau_m", "tau_s"))
    for xm in (0.05, 0.11, 0.17):
        inst.set(xm=xm)
        inst.step(0.004)
        taus += inst.get("tau_m", "tau_s")
    inst.close()
    assert scale_of(taus, res) == SEED_TELEOP["tau_scale"]
