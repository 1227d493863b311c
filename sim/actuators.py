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


_TABLES: dict[tuple[int, float], tuple] = {}


def _table(specs: dict[str, ActuatorSpec], dt: float) -> tuple:
    key = (id(specs), dt)
    tab = _TABLES.get(key)
    if tab is None or tab[0] is not specs:
        names = tuple(n for n in NAMES if n in specs)
        lo = np.array([specs[n].lo for n in names])[:, None]
        hi = np.array([specs[n].hi for n in names])[:, None]
        rates = [np.asarray(specs[n].rate, float) * dt for n in names]
        if all(r.ndim == 0 for r in rates):
            lim = np.array(rates)[:, None]
        else:  # a rate per ensemble member ([ensemble] rudder_rate_deg_s): (k, n)
            width = max(r.size for r in rates)
            lim = np.stack([np.broadcast_to(r, (width,)) for r in rates])
        k = np.array([1.0 - math.exp(-dt / specs[n].lag_s) if specs[n].lag_s > 0 else 1.0
                      for n in names])[:, None]
        tab = (specs, names, lo, hi, lim, k)
        _TABLES[key] = tab
    return tab


def advance(specs: dict[str, ActuatorSpec], act: dict[str, NDArray],
            cmd: dict[str, NDArray], dt: float) -> dict[str, NDArray]:
    """Actuator values after ``dt`` given the commands (new dict; ``sail_set`` is copied).

    All actuators are advanced together as one (k, n) array."""
    _, names, lo, hi, lim, k = _table(specs, dt)
    names = tuple(nm for nm in names if nm in act)
    if len(names) != lo.shape[0]:  # a partial actuator set (tests): slow path
        out: dict[str, NDArray] = {}
        for name, a in act.items():
            if name == "sail_set":
                out[name] = np.asarray(cmd.get(name, a))
                continue
            s = specs[name]
            c = np.clip(cmd.get(name, a), s.lo, s.hi)
            kk = 1.0 - math.exp(-dt / s.lag_s) if s.lag_s > 0 else 1.0
            da = np.clip((c - a) * kk, -np.asarray(s.rate) * dt, np.asarray(s.rate) * dt)
            out[name] = np.clip(a + da, s.lo, s.hi)
        return out
    a = np.array([act[nm] for nm in names], dtype=float)
    c = np.array([cmd.get(nm, act[nm]) for nm in names], dtype=float)
    c = np.minimum(np.maximum(c, lo), hi)
    da = np.minimum(np.maximum((c - a) * k, -lim), lim)
    new = np.minimum(np.maximum(a + da, lo), hi)
    out = {nm: new[i] for i, nm in enumerate(names)}
    if "sail_set" in act:
        out["sail_set"] = np.asarray(cmd.get("sail_set", act["sail_set"]))
    return out
