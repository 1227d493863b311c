"""Figures of one manoeuvre on plain arrays (a simulated run or a recorded track).

:func:`manoeuvre_metrics` is used by the simulator's gates (``sim/gates.py``), replay and the
manoeuvre table (:mod:`yachtsim.sim.manoeuvre_table`, which runs the simulator).

Definitions (``docs/sim.md``, "Manoeuvre table"):

* **heading change time**: from the first time the heading has turned 10 % of the total
  change to the first time it has turned 90 % (the total is the change from the entry heading
  to the mean heading of the last 5 s of the window);
* **minimum speed**: the lowest signed speed through the water after the manoeuvre starts,
  in % of the entry speed;
* **distance and time lost**: :func:`yachtsim.sim.losses.distance_lost` from the manoeuvre
  start to the end of the window, against sailing on at the entry velocity over ground
  along the reference direction (the wind axis; the course on a reach);
* **peak heel above steady**: the largest abs(heel) after the start minus the entry abs(heel);
* **peak rudder**: the largest abs(rudder angle) after the start;
* **overshoot**: how far the TWA goes past the new target in the direction of the turn
  (0 when it never passes it); the target is the mirror of the entry TWA unless given;
* **settle time**: from the first time the TWA reaches the target band (``band_deg``, 2 deg)
  to the last time it is outside it (0 when it stays inside once reached).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from yachtsim.forces.constants import DEG
from yachtsim.sim.losses import distance_lost, reference_direction


def _a(x: ArrayLike) -> np.ndarray:
    return np.asarray(x, dtype=float).reshape(-1)


def manoeuvre_metrics(t_s: ArrayLike, heading_deg: ArrayLike, twa_deg: ArrayLike,
                      speed_kn: ArrayLike, heel_deg: ArrayLike, rudder_deg: ArrayLike,
                      north_m: ArrayLike, east_m: ArrayLike, vn_ms: ArrayLike,
                      ve_ms: ArrayLike, twd_deg: ArrayLike, t_manoeuvre_s: float,
                      loa_m: float, target_twa_deg: float | None = None,
                      band_deg: float = 2.0) -> dict[str, float]:
    """Figures of one manoeuvre starting at ``t_manoeuvre_s`` (one boat, 1-D arrays of equal
    length, the track from before the start to the end of the window). Returns a dict of
    floats (NaN where a figure does not exist, e.g. the target is never reached)."""
    t = _a(t_s)
    hd = np.unwrap(_a(heading_deg) * DEG) / DEG
    twa = np.unwrap(_a(twa_deg) * DEG) / DEG
    spd, heel, rud = _a(speed_kn), _a(heel_deg), _a(rudder_deg)
    i0 = int(np.clip(np.searchsorted(t, t_manoeuvre_s - 1e-9), 0, t.size - 1))
    after = np.arange(t.size) >= i0
    tail = t >= t[-1] - 5.0
    turn = float(np.mean(hd[tail]) - hd[i0])
    frac = (hd - hd[i0]) / turn if abs(turn) > 1e-9 else np.zeros_like(hd)

    def first(mask: np.ndarray) -> float:
        idx = np.flatnonzero(mask & after)
        return float(t[idx[0]]) if idx.size else float("nan")

    t10, t90 = first(frac >= 0.1), first(frac >= 0.9)
    twa0 = float(twa[i0])
    if target_twa_deg is None:
        target = -twa0  # the other tack / gybe at the mirrored angle
    else:
        target = float(target_twa_deg)
    # the unwrapped target on the side the turn goes to (a gybe from +150 goes to +210)
    fin = float(np.mean(twa[tail]))
    target_u = target + 360.0 * np.round((fin - target) / 360.0)
    sgn = 1.0 if target_u >= twa0 else -1.0
    past = (twa - target_u) * sgn
    reached = after & (past >= -band_deg)
    overshoot = float(max(0.0, np.max(past[after]))) if reached.any() else float("nan")
    if reached.any():
        ir = int(np.flatnonzero(reached)[0])
        outside = np.flatnonzero((np.abs(twa - target_u) > band_deg) & (np.arange(t.size) >= ir))
        settle = float(t[outside[-1]] - t[ir]) if outside.size else 0.0
        t_reach = float(t[ir])
    else:
        settle, t_reach = float("nan"), float("nan")
    entry_speed = float(spd[i0])
    twd0 = float(_a(twd_deg)[i0]) * DEG
    vn, ve = _a(vn_ms), _a(ve_ms)
    course = float(np.arctan2(ve[i0], vn[i0]))
    d = float(reference_direction(twd0, twa0 * DEG, course))
    rate = float(vn[i0] * np.cos(d) + ve[i0] * np.sin(d))
    lost = distance_lost(_a(north_m), _a(east_m), t, i0, t.size - 1, d, rate, loa_m)
    return {
        "entry_twa_deg": twa0, "entry_speed_kn": entry_speed, "target_twa_deg": target,
        "turn_deg": turn,
        "heading_change_s": t90 - t10,
        "min_speed_pct": 100.0 * float(np.min(spd[after])) / entry_speed
        if entry_speed > 0 else float("nan"),
        "distance_lost_m": float(lost["distance_lost_m"]),
        "distance_lost_boat_lengths": float(lost["distance_lost_boat_lengths"]),
        "time_lost_s": float(lost["time_lost_s"]),
        "peak_heel_above_steady_deg": float(np.max(np.abs(heel[after])) - abs(heel[i0])),
        "peak_rudder_deg": float(np.max(np.abs(rud[after]))),
        "overshoot_deg": overshoot,
        "settle_s": settle,
        "reach_target_s": t_reach - t_manoeuvre_s,
        "final_twa_deg": float(_a(twa_deg)[-1]),
        "final_speed_pct": 100.0 * float(np.mean(spd[tail])) / entry_speed
        if entry_speed > 0 else float("nan"),
    }
