"""Eqs (3)-(5) of the Duffing case study in Python, independent of the FMUs: the Euler update in
floating point and the encrypted update with exact integers (what any exact decryption gives).
Shared by the Duffing and cipher FMU tests."""

from __future__ import annotations

import math

P = {"alpha": 1.0, "beta": 0.04, "delta": 1.0, "gamma": 0.1, "omega": 1.2, "x0": 1.0, "v0": 0.0, "Ts": 0.01}


def euler(p: dict[str, float], n: int) -> list[tuple[float, float]]:
    x, v, out = p["x0"], p["v0"], []
    for k in range(n):
        t = k * p["Ts"]
        a = p["gamma"] * math.cos(p["omega"] * t) - p["delta"] * v - p["alpha"] * x - p["beta"] * x * x * x
        x, v = x + p["Ts"] * v, v + p["Ts"] * a
        out.append((x, v))
    return out


def encode(y: float, scale: int, res: float) -> int:
    """round(y / res^scale), ties away from zero."""
    z = y / res**scale
    return int(math.copysign(math.floor(abs(z) + 0.5), z))


def quantized(p: dict[str, float], n: int, res: float) -> list[tuple[float, float]]:
    """The encrypted update with exact integers: what any exact decryption must give."""
    g, nd, na, nb, ts = (
        encode(c, 1, res) for c in (p["gamma"], -p["delta"], -p["alpha"], -p["beta"], p["Ts"])
    )
    x, v, out = p["x0"], p["v0"], []
    for k in range(n):
        c = encode(math.cos(p["omega"] * k * p["Ts"]), 1, res)
        a = (
            g * c + nd * encode(v, 1, res) + na * encode(x, 1, res) + nb * encode(x * x * x, 1, res)
        )  # scale 2
        v_next = ts * a + encode(v, 3, res)  # scale 3
        x_next = ts * encode(v, 1, res) + encode(x, 2, res)  # scale 2
        x, v = x_next * res**2, v_next * res**3
        out.append((x, v))
    return out
