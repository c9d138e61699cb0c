"""The teleoperation closed loop as one scipy model, independent of the FMUs.

Plants, eqs (6)-(7): m a = tau + f_m - b v - mu sign(v)  and  m a = tau - f_s - b v - mu sign(v),
integrated by solve_ivp (DOP853, rtol 1e-10) between samples with the input held; Coulomb
friction sticks (v = 0) while the other forces do not exceed mu; the operator force is a pulse
f_amp on [f_start, f_stop); the wall pushes back with k_wall (x - x_wall) + b_wall v (never
pulls) while x > x_wall. Controller, eqs (8)-(9), sampled with a zero-order hold; with the
controller parameter seedSignDefect true, tau_s's friction term takes sign(vm) as the paper's seed
code does (docs/fmu_contract.md).

`delays=None` is the sampled loop without co-simulation: every Ts the controller reads both
plants at that instant and its torques act at once. `lag` ("cross", "own" or "both") delays
some of its inputs by one sample there, to tell the co-simulation's delays apart: "cross" gives
each torque the other plant's outputs of the previous sample (the path local -> controller ->
remote and back), "own" its own plant's (each plant's loop through the controller), "both" all.
`delays="jacobi"` or "gauss-seidel" (with
an order of the roles "local", "controller", "remote") adds exactly the delays of that
co-simulation schedule under the timing of docs/fmu_contract.md: a component steps on the
outputs it was given; the controller shows the torques computed from the inputs held over a
step at the end of that step; the initial torques follow from the plants' initial outputs.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from encdyn.errors import UserError

VARIABLES = ("xm", "vm", "am", "f_m", "xs", "vs", "as", "f_s", "tau_m", "tau_s")
_MAX_EVENTS = 10_000  # per step: a guard against an event loop, never reached in sane models


def _sign(v: float) -> float:
    return (v > 0) - (v < 0)


@dataclass
class Plant:
    m: float
    b: float
    mu: float
    x: float
    v: float
    remote: bool
    f_amp: float = 0.0
    f_start: float = 0.0
    f_stop: float = 0.0
    x_wall: float = math.inf
    k_wall: float = 0.0
    b_wall: float = 0.0

    def external(self, t: float, x: float, v: float, contact: bool, pushing: bool) -> float:
        """Force other than the input and the plant's own damping and friction."""
        if self.remote:
            return -(self.k_wall * (x - self.x_wall) + self.b_wall * v) if contact and pushing else 0.0
        return self.f_amp if self.f_start <= t < self.f_stop else 0.0

    def contact_state(self, x: float, v: float) -> tuple[bool, bool]:
        if not self.remote:
            return False, False
        contact = x > self.x_wall or (x == self.x_wall and v > 0)
        push = self.k_wall * (x - self.x_wall) + self.b_wall * v
        return contact, contact and (push > 0 or (push == 0 and v > 0))

    def env_force(self, t: float) -> float:
        """f_m or f_s as the FMU reports it at time t."""
        contact, pushing = self.contact_state(self.x, self.v)
        f = self.external(t, self.x, self.v, contact, pushing)
        return -f if self.remote else f

    def accel(self, t: float, tau: float) -> float:
        """a at (t, x, v) with input tau; 0 while stuck."""
        contact, pushing = self.contact_state(self.x, self.v)
        f = tau + self.external(t, self.x, self.v, contact, pushing)
        if self.v == 0 and abs(f) <= self.mu:
            return 0.0
        s = _sign(self.v) if self.v != 0 else _sign(f)
        return (f - self.b * self.v - self.mu * s) / self.m

    def outputs(self, t: float, tau: float) -> dict[str, float]:
        return {"x": self.x, "v": self.v, "a": self.accel(t, tau), "f": self.env_force(t)}

    def step(self, t0: float, h: float, tau: float) -> None:
        """Integrate over [t0, t0 + h] with tau held."""
        t1 = t0 + h
        cuts = sorted({t0, t1, *(c for c in (self.f_start, self.f_stop) if t0 < c < t1 and not self.remote)})
        for a, b in itertools.pairwise(cuts):
            self._segment(a, b, tau)

    def _segment(self, t: float, t_end: float, tau: float) -> None:
        # The wall's modes change only where an event says so: deciding them again from a state
        # that sits on a switching surface (to within the root tolerance) could chatter.
        contact, pushing = self.contact_state(self.x, self.v)
        for _ in range(_MAX_EVENTS):
            if t >= t_end:
                return
            f0 = tau + self.external(t, self.x, self.v, contact, pushing)
            if self.v == 0 and abs(f0) <= self.mu:
                return  # stuck: x, v and so all forces stay as they are until the segment ends
            s = _sign(self.v) if self.v != 0 else _sign(f0)

            def rhs(tt: float, y: np.ndarray, s: float = s, contact: bool = contact,
                    pushing: bool = pushing) -> list[float]:
                f = tau + self.external(tt, y[0], y[1], contact, pushing)
                return [y[1], (f - self.b * y[1] - self.mu * s) / self.m]

            events = [_event(lambda tt, y: y[1], -s)]
            if self.remote:
                events.append(_event(lambda tt, y: y[0] - self.x_wall, -1 if contact else 1))
                if contact:
                    events.append(_event(
                        lambda tt, y: self.k_wall * (y[0] - self.x_wall) + self.b_wall * y[1],
                        -1 if pushing else 1))
            sol = solve_ivp(rhs, (t, t_end), [self.x, self.v], method="DOP853", rtol=1e-10, atol=1e-12,
                            events=events)
            if not sol.success:
                raise UserError(f"teleop reference: solve_ivp failed: {sol.message} (parameters with which "
                                "the continuous loop cannot be integrated)")
            self.x, self.v = float(sol.y[0, -1]), float(sol.y[1, -1])
            t = float(sol.t[-1])
            if sol.status != 1:
                continue
            if len(sol.t_events[0]):
                self.v = 0.0  # land exactly on zero so friction is decided anew
            elif len(sol.t_events[1]):
                contact = not contact
                pushing = contact and self.b_wall * self.v >= 0
            else:
                pushing = not pushing
        raise RuntimeError("teleop reference: too many friction/contact events in one step")


def _event(fn: object, direction: float) -> object:
    fn.terminal = True  # type: ignore[attr-defined]
    fn.direction = direction  # type: ignore[attr-defined]
    return fn


def controller(p: Mapping[str, float], ym: Mapping[str, float],
               ys: Mapping[str, float]) -> tuple[float, float]:
    """Eqs (8)-(9) with cf the friction-compensation factor (0.9 in the paper)."""
    v_friction_s = ym["v"] if p.get("seedSignDefect") else ys["v"]
    tau_m = ((p["mm"] - p["mms"]) * ym["a"] + p["kp"] * (ys["x"] - ym["x"]) + p["kd"] * (ys["v"] - ym["v"])
             + p["cf"] * p["mu_m"] * _sign(ym["v"]))
    tau_s = ((p["ms"] - p["mms"]) * ys["a"] + p["kp"] * (ym["x"] - ys["x"]) + p["kd"] * (ym["v"] - ys["v"])
             + p["cf"] * p["mu_s"] * _sign(v_friction_s))
    return tau_m, tau_s


def make_plant(p: Mapping[str, float], remote: bool) -> Plant:
    common = {k: float(p[k]) for k in ("m", "b", "mu")}
    extra = ({k: float(p[k]) for k in ("x_wall", "k_wall", "b_wall")} if remote
             else {k: float(p[k]) for k in ("f_amp", "f_start", "f_stop")})
    return Plant(x=float(p["x0"]), v=float(p["v0"]), remote=remote, **common, **extra)


def closed_loop(
    local: Mapping[str, float],
    remote: Mapping[str, float],
    ctrl: Mapping[str, float],
    times: np.ndarray,
    delays: str | None = None,
    order: Sequence[str] = ("local", "controller", "remote"),
    lag: str = "none",
) -> dict[str, np.ndarray]:
    """The loop sampled at `times` (equally spaced, h); see the module docstring for `delays`
    and `lag` (monolithic loop only)."""
    pm, ps = make_plant(local, False), make_plant(remote, True)
    out: dict[str, list[float]] = {k: [] for k in VARIABLES}
    if delays is None:
        _monolithic(ctrl, pm, ps, [float(t) for t in times], out, lag)
        return {k: np.array(v) for k, v in out.items()}
    h = float(times[1] - times[0])
    # initial outputs: the plants' accelerations with their inputs' start value 0
    tau = controller(ctrl, pm.outputs(times[0], 0.0), ps.outputs(times[0], 0.0))
    held = (0.0, 0.0)  # the input each plant integrated its last step with (for its output a)
    for k, t in enumerate(times):
        _sample(out, pm, ps, float(t), held, tau)
        if k == len(times) - 1:
            break
        tau, held = _cosim_step(ctrl, pm, ps, float(t), h, tau, held, delays, order)
    return {k: np.array(v) for k, v in out.items()}


def _sample(out: dict[str, list[float]], pm: Plant, ps: Plant, t: float, held: tuple[float, float],
            tau: tuple[float, float]) -> None:
    for prefix, plant, u in (("m", pm, held[0]), ("s", ps, held[1])):
        o = plant.outputs(t, u)
        out[f"x{prefix}"].append(o["x"])
        out[f"v{prefix}"].append(o["v"])
        out["am" if prefix == "m" else "as"].append(o["a"])
        out[f"f_{prefix}"].append(o["f"])
    out["tau_m"].append(tau[0])
    out["tau_s"].append(tau[1])


def lagged(ctrl: Mapping[str, float], fresh: tuple[Mapping[str, float], Mapping[str, float]],
           old: tuple[Mapping[str, float], Mapping[str, float]], lag: str) -> tuple[float, float]:
    """Eqs (8)-(9) with the cross path, the own loops or both fed the previous sample's outputs."""
    own, cross = lag in ("own", "both"), lag in ("cross", "both")
    (ym, ys), (ym_old, ys_old) = fresh, old
    tau_m = controller(ctrl, ym_old if own else ym, ys_old if cross else ys)[0]
    tau_s = controller(ctrl, ym_old if cross else ym, ys_old if own else ys)[1]
    return tau_m, tau_s


def _monolithic(ctrl: Mapping[str, float], pm: Plant, ps: Plant, times: list[float],
                out: dict[str, list[float]], lag: str = "none") -> None:
    """Controller samples at t0 + j Ts, whatever the recording step; torques act at once and are
    held to the next sample; `tau_*` recorded at t are the torques acting from t on."""
    t0, ts = times[0], float(ctrl["Ts"])
    held = (0.0, 0.0)  # the plants' inputs start at 0
    tau = held
    previous: list[tuple[dict[str, float], dict[str, float]]] = []  # the last sample's outputs

    def sample(t: float) -> tuple[float, float]:
        fresh = (pm.outputs(t, held[0]), ps.outputs(t, held[1]))
        old = previous[0] if previous else fresh
        previous[:] = [fresh]
        return lagged(ctrl, fresh, old, lag)

    for k, t in enumerate(times):
        if abs(t0 + round((t - t0) / ts) * ts - t) <= 1e-9 * ts:
            tau = sample(t)
        _sample(out, pm, ps, t, held, tau)
        if k == len(times) - 1:
            return
        t_next = times[k + 1]
        j = math.floor((t - t0) / ts + 1e-9) + 1
        inner = []
        while t0 + j * ts < t_next - 1e-9 * ts:
            inner.append(t0 + j * ts)
            j += 1
        for a, b in itertools.pairwise([t, *inner, t_next]):
            if a in inner:
                tau = sample(a)
            pm.step(a, b - a, tau[0])
            ps.step(a, b - a, tau[1])
            held = tau


def _cosim_step(ctrl: Mapping[str, float], pm: Plant, ps: Plant, t: float, h: float,
                tau: tuple[float, float], held: tuple[float, float], delays: str,
                order: Sequence[str]) -> tuple[tuple[float, float], tuple[float, float]]:
    ym, ys = pm.outputs(t, held[0]), ps.outputs(t, held[1])
    if delays == "jacobi":
        new_tau = controller(ctrl, ym, ys)
        pm.step(t, h, tau[0])
        ps.step(t, h, tau[1])
        return new_tau, tau
    new_held = list(held)
    for role in order:
        if role == "local":
            pm.step(t, h, tau[0])
            new_held[0] = tau[0]
            ym = pm.outputs(t + h, tau[0])
        elif role == "remote":
            ps.step(t, h, tau[1])
            new_held[1] = tau[1]
            ys = ps.outputs(t + h, tau[1])
        else:
            tau = controller(ctrl, ym, ys)
    return tau, (new_held[0], new_held[1])
