"""Actuator dynamics: first-order lag followed by a rate limit and position limits.

Each actuator ``a`` follows its command ``c`` as ``a_dot = clip((c - a) / tau, -rate, rate)``,
advanced exactly for the lag over one step (``a + (c - a)(1 - exp(-dt/tau))``) and then
rate-limited (``|da| <= rate dt``), and clipped to its range. Defaults (per boat, SI):

(table in ``docs/sim.md``)

A rate or lag can be changed per scenario (``[actuators]``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat
from yachtsim.forces.constants import DEG
from yachtsim.forces.jit import njit

NAMES = ("rudder", "tab", "flat", "reef", "crew", "sheet", "cant")


@dataclass(frozen=True)
class ActuatorSpec:
    lo: float
    hi: float
    rate: float | NDArray  # per second (an (n,) array: one per ensemble member)
    lag_s: float


def default_specs(boat: Boat) -> dict[str, ActuatorSpec]:
    r = boat.rudder
    rmax = (r.max_angle_deg if r else 35.0) * DEG
    rrate = (r.rate_deg_s if r else 20.0) * DEG
    rlag = r.lag_s if r else 0.1
    tmax = (boat.trim_tab.max_angle_deg if boat.trim_tab else 0.0) * DEG
    cmax = (boat.keel.max_cant_deg if boat.keel else 0.0) * DEG
    return {
        "rudder": ActuatorSpec(-rmax, rmax, rrate, rlag),
        "tab": ActuatorSpec(-tmax, tmax, 10.0 * DEG, 0.2),
        "flat": ActuatorSpec(0.1, 1.0, 0.1, 0.5),
        "reef": ActuatorSpec(0.0, 1.0, 0.1, 0.5),
        "crew": ActuatorSpec(-1.0, 1.0, 0.4, 0.5),
        "sheet": ActuatorSpec(0.0, 1.0, 0.5, 0.2),
        "cant": ActuatorSpec(-cmax, cmax, 3.0 * DEG, 0.5),
    }


def with_overrides(specs: dict[str, ActuatorSpec], over: dict[str, dict[str, float]]
                   ) -> dict[str, ActuatorSpec]:
    out = dict(specs)
    for name, kw in over.items():
        out[name] = replace(out[name], **kw)
    return out


def advance(specs: dict[str, ActuatorSpec], act: dict[str, NDArray],
            cmd: dict[str, NDArray], dt: float) -> dict[str, NDArray]:
    """Actuator values after ``dt`` given the commands (new dict; ``sail_set`` is copied):
    :func:`follow1` element by element (the simulator's step calls :func:`advance1`)."""
    out: dict[str, NDArray] = {}
    for name, a in act.items():
        if name == "sail_set":
            out[name] = np.asarray(cmd.get(name, a))
            continue
        if name not in specs:
            continue
        s = specs[name]
        a = np.asarray(a, dtype=float)
        c = np.broadcast_to(np.asarray(cmd.get(name, a), dtype=float), a.shape)
        lim = np.broadcast_to(np.asarray(s.rate, dtype=float) * dt, a.shape)
        k = 1.0 - math.exp(-dt / s.lag_s) if s.lag_s > 0 else 1.0
        out[name] = np.array([follow1(s.lo, s.hi, float(li), k, float(ai), float(ci))
                              for ai, ci, li in zip(a.reshape(-1), c.reshape(-1),
                                                    lim.reshape(-1), strict=True)]
                             ).reshape(a.shape)
    return out


def spec_rows(specs: dict[str, ActuatorSpec], dt: float, n: int) -> NDArray:
    """(n, 7, 4): per member and actuator (:data:`NAMES`) lo, hi, the rate limit per step and
    the lag factor ``1 - exp(-dt / tau)``, for :func:`advance1`."""
    out = np.empty((n, len(NAMES), 4))
    for j, nm in enumerate(NAMES):
        s = specs[nm]
        out[:, j, 0] = s.lo
        out[:, j, 1] = s.hi
        out[:, j, 2] = np.broadcast_to(np.asarray(s.rate, float) * dt, (n,))
        out[:, j, 3] = 1.0 - math.exp(-dt / s.lag_s) if s.lag_s > 0 else 1.0
    return out


@njit
def follow1(lo: float, hi: float, lim: float, k: float, a: float, c: float) -> float:
    """One actuator after one step (module docstring): the command clipped to the range, the
    lag's exact step ``(c - a) k`` (``k = 1 - exp(-dt / tau)``) limited to ``lim`` (rate x dt),
    the result clipped to the range. Compiled."""
    c = min(max(c, lo), hi)
    da = min(max((c - a) * k, -lim), lim)
    return min(max(a + da, lo), hi)


@njit
def advance1(spec: NDArray, a: NDArray, c: NDArray, out: NDArray) -> None:
    """One step of every actuator of one member: ``a`` the values, ``c`` the commands,
    ``spec`` its :func:`spec_rows` (7, 4); into ``out``. Compiled."""
    for j in range(spec.shape[0]):
        out[j] = follow1(spec[j, 0], spec[j, 1], spec[j, 2], spec[j, 3], a[j], c[j])
