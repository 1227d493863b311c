"""Boat against boat: two estimated logs on one UTC timeline and one local frame.

At each time both are on the water (every ``step_s``), the distance apart and the lead of
the own boat along the wind: the opponent-to-own vector projected on the own leg's axis
(towards the wind on an upwind leg, away from it downwind, along the leg's mean course on a
reach or otherwise): + = the own boat is ahead. Per own leg: the lead at its start and end
and the gain (end minus start). The wind axis is the leg's own circular-mean TWD.
Times inside a gap of either log (more than `MAX_GAP_S`, or 3 sampling intervals) are left
out (NaN): a straight line across a gap is not where the boat was.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from yachtsim.sim.estimation.kalman import EstimatedState
from yachtsim.sim.estimation.legs import Leg

MAX_GAP_S = 30.0


def _axis(leg: Leg) -> float:
    if leg.kind == "upwind" and math.isfinite(leg.twd_deg):
        return math.radians(leg.twd_deg)
    if leg.kind == "downwind" and math.isfinite(leg.twd_deg):
        return math.radians(leg.twd_deg) + math.pi
    return math.radians(leg.mean_cog_deg)


def boat_against_boat(own: EstimatedState, opp: EstimatedState, legs: Sequence[Leg],
                      opp_shift_s: float, step_s: float = 10.0) -> dict:
    """``opp_shift_s``: the opponent's times plus this are on the own log's timeline; both
    estimates share the own log's local frame. Returns ``series`` (t_s, distance_apart_m,
    lead_m arrays) and ``table`` (one row per own leg both boats sail), and ``overlap_s``."""
    t_o = opp.t_s + opp_shift_s
    lo, hi = max(own.t_s[0], t_o[0]), min(own.t_s[-1], t_o[-1])
    empty = {"series": {"t_s": np.zeros(0), "distance_apart_m": np.zeros(0),
                        "lead_m": np.zeros(0)}, "table": [], "overlap_s": 0.0}
    if hi <= lo:
        return empty
    t = np.arange(lo, hi + 1e-9, step_s)
    n1, e1 = np.interp(t, own.t_s, own.north_m), np.interp(t, own.t_s, own.east_m)
    n2, e2 = np.interp(t, t_o, opp.north_m), np.interp(t, t_o, opp.east_m)
    # no comparison across a gap in either log (a straight line is not where a boat was)
    for tt in (own.t_s, t_o):
        k = np.clip(np.searchsorted(tt, t), 1, tt.size - 1)
        near = np.minimum(np.abs(tt[k] - t), np.abs(tt[k - 1] - t))
        d = np.diff(tt)
        gap = max(MAX_GAP_S, 3.0 * float(np.median(d))) if d.size else MAX_GAP_S
        bad = (near > gap / 2) | ((tt[k] - tt[k - 1]) > gap)
        n1[bad] = np.nan
    dn, de = n1 - n2, e1 - e2
    apart = np.hypot(dn, de)
    lead = np.full(t.size, np.nan)
    table = []
    for lg in legs:
        m = (t >= lg.t_start_s) & (t <= lg.t_end_s)
        a = _axis(lg)
        lead[m] = dn[m] * math.cos(a) + de[m] * math.sin(a)
        idx = np.flatnonzero(m & np.isfinite(dn))
        if idx.size == 0:
            continue
        table.append({"leg": lg.kind, "t_start_s": float(t[idx[0]]),
                      "duration_s": float(t[idx[-1]] - t[idx[0]]),
                      "lead_start_m": float(lead[idx[0]]), "lead_end_m": float(lead[idx[-1]]),
                      "gained_m": float(lead[idx[-1]] - lead[idx[0]]),
                      "distance_apart_m": float(apart[idx[-1]])})
    return {"series": {"t_s": t, "distance_apart_m": apart, "lead_m": lead}, "table": table,
            "overlap_s": float(hi - lo)}
