"""Duffing references, independent of the FMUs: eq. (2) integrated by scipy at tight
tolerances, and the forward-Euler update of eqs (3)-(5) in plain floating point."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from scipy.integrate import solve_ivp

PARAMETERS = ("alpha", "beta", "delta", "gamma", "omega", "x0", "v0")


def continuous(p: Mapping[str, float], times: np.ndarray) -> dict[str, np.ndarray]:
    """x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t), sampled at `times`."""
    alpha, beta, delta, gamma, omega = (float(p[k]) for k in ("alpha", "beta", "delta", "gamma", "omega"))

    def rhs(t: float, s: np.ndarray) -> list[float]:
        x, v = s
        return [v, gamma * math.cos(omega * t) - delta * v - alpha * x - beta * x**3]

    sol = solve_ivp(rhs, (times[0], times[-1]), [float(p["x0"]), float(p["v0"])], method="DOP853",
                    t_eval=times, rtol=1e-10, atol=1e-12)
    if not sol.success:
        raise RuntimeError(f"duffing-continuous reference: solve_ivp failed: {sol.message}")
    return {"x": sol.y[0], "v": sol.y[1]}


def euler(p: Mapping[str, float], times: np.ndarray) -> dict[str, np.ndarray]:
    """Eqs (3)-(5): a_k = gamma cos(omega t_k) - delta v_k - alpha x_k - beta x_k^3,
    v_{k+1} = v_k + Ts a_k, x_{k+1} = x_k + Ts v_k, with t_k = t_0 + k Ts; sampled at `times`
    (every time must be a whole number of Ts after t_0)."""
    alpha, beta, delta, gamma, omega, ts = (
        float(p[k]) for k in ("alpha", "beta", "delta", "gamma", "omega", "Ts"))
    t0 = float(times[0])
    ks = [round((t - t0) / ts) for t in times]
    x, v = float(p["x0"]), float(p["v0"])
    xs, vs = [], []
    k = 0
    for target in ks:
        while k < target:
            a = gamma * math.cos(omega * (t0 + k * ts)) - delta * v - alpha * x - beta * x * x * x
            x, v = x + ts * v, v + ts * a
            k += 1
        xs.append(x)
        vs.append(v)
    return {"x": np.array(xs), "v": np.array(vs)}
