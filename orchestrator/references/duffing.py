"""Duffing references, independent of the FMUs: eq. (2) integrated by scipy at tight
tolerances, and the forward-Euler update of eqs (3)-(5) in plain floating point. Both follow
the FMU's seedProfile: its forcing is gamma sin(omega t + omega pi/2) instead of gamma cos(omega t)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np
from scipy.integrate import solve_ivp

from encdyn.errors import UserError

PARAMETERS = ("alpha", "beta", "delta", "gamma", "omega", "x0", "v0")


def forcing(p: Mapping[str, float]) -> Callable[[float], float]:
    """F(t): gamma cos(omega t), eq. (2), or the seed code's Simulink sine block with phase
    omega pi/2 (seedProfile)."""
    gamma, omega = float(p["gamma"]), float(p["omega"])
    if p.get("seedProfile"):
        return lambda t: gamma * math.sin(omega * t + omega * math.pi / 2)
    return lambda t: gamma * math.cos(omega * t)


def continuous(p: Mapping[str, float], times: np.ndarray) -> dict[str, np.ndarray]:
    """x'' + delta x' + alpha x + beta x^3 = F(t), sampled at `times`."""
    alpha, beta, delta = (float(p[k]) for k in ("alpha", "beta", "delta"))
    f = forcing(p)

    def rhs(t: float, s: np.ndarray) -> list[float]:
        x, v = s
        return [v, f(t) - delta * v - alpha * x - beta * x**3]

    with np.errstate(over="ignore", invalid="ignore"):  # a diverging start fails below, by name
        sol = solve_ivp(rhs, (times[0], times[-1]), [float(p["x0"]), float(p["v0"])], method="DOP853",
                        t_eval=times, rtol=1e-10, atol=1e-12)
    if not sol.success:
        raise UserError(f"duffing-continuous reference: solve_ivp failed: {sol.message} (parameters "
                        "with which the continuous equation cannot be integrated)")
    return {"x": sol.y[0], "v": sol.y[1]}


def euler(p: Mapping[str, float], times: np.ndarray) -> dict[str, np.ndarray]:
    """Eqs (3)-(5): a_k = F(t_k) - delta v_k - alpha x_k - beta x_k^3,
    v_{k+1} = v_k + Ts a_k, x_{k+1} = x_k + Ts v_k, with t_k = t_0 + k Ts; sampled at `times`
    (every time must be a whole number of Ts after t_0)."""
    alpha, beta, delta, ts = (float(p[k]) for k in ("alpha", "beta", "delta", "Ts"))
    f = forcing(p)
    t0 = float(times[0])
    ks = [round((t - t0) / ts) for t in times]
    x, v = float(p["x0"]), float(p["v0"])
    xs, vs = [], []
    k = 0
    for target in ks:
        while k < target:
            a = f(t0 + k * ts) - delta * v - alpha * x - beta * x * x * x
            x, v = x + ts * v, v + ts * a
            k += 1
        xs.append(x)
        vs.append(v)
    return {"x": np.array(xs), "v": np.array(vs)}
