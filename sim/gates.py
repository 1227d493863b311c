"""End-of-run quality gates and the run summary (distance and time lost vs polar speed).

Distance lost: from the first manoeuvre event (or t = 0) to the end, the ideal progress is
the steady initial velocity over ground (leeway included) projected on the wind axis
(``V_polar |cos(TWA_0)|`` when the start is not steady) times T (upwind when
abs(TWA_0) < 90 deg, downwind otherwise) when the start is within 80 deg of the wind
axis, else ``V_polar T`` along the initial course; the loss is the ideal minus the progress
actually made along that direction.
``V_polar`` is the steady speed of the initial state (the simulator's own equilibrium,
refined from the VPP ``balanced`` solution); time lost = distance lost / ideal rate.
Boat lengths use LOA.

Gates (``[gates]`` in a scenario):

(table in ``docs/sim.md``)
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.sim import losses
from yachtsim.sim.losses import REACH_LIMIT_RAD, reference_direction


def _unwrap_deg(a: NDArray) -> NDArray:
    return np.unwrap(a * DEG, axis=0) / DEG


def distance_lost(setup, rec: dict[str, NDArray]) -> dict[str, NDArray]:
    """The run's loss (:func:`yachtsim.sim.losses.distance_lost`) from the first manoeuvre
    event (or t = 0) to the end of the run. ``V_polar`` is the steady speed of the initial
    state; with a steady start the entry rate is the steady velocity over ground (leeway
    included) along the reference direction."""
    t = rec["t_s"][:, 0]
    tm = np.nan_to_num(setup.manoeuvre_t_s, nan=0.0)
    i0 = np.clip(np.searchsorted(t, tm - 1e-9), 0, t.size - 1)
    idx = np.arange(rec["north_m"].shape[1])
    twa0 = setup.twa0_rad
    twd = rec["twd_deg"][i0, idx] * DEG
    d = reference_direction(twd, twa0, rec["heading_deg"][0] * DEG)
    along_axis = np.abs(np.abs(twa0) - np.pi / 2) > np.pi / 2 - REACH_LIMIT_RAD
    rate = setup.polar_speed_ms * np.where(along_axis, np.abs(np.cos(twa0)), 1.0)
    if setup.info is not None:  # steady start: the steady track over ground (leeway included)
        v0 = rec["vn_ms"][0] * np.cos(d) + rec["ve_ms"][0] * np.sin(d)
        rate = np.where(np.isfinite(v0), v0, rate)
    out = losses.distance_lost(rec["north_m"], rec["east_m"], t, i0, t.size - 1, d, rate,
                               setup.dyn.hp.loa_m)
    out.pop("progress_m")
    out["reference_rate_ms"] = rate
    return out


def evaluate_gates(setup, rec: dict[str, NDArray]) -> dict[str, Any]:
    g = setup.scenario.section("gates")
    if not g or not rec:
        return {}
    t = rec["t_s"][:, 0]
    twa = rec["twa_deg"]
    heel = rec["heel_deg"]
    spd = rec["speed_kn"]
    n = twa.shape[1]
    tm = np.nan_to_num(setup.manoeuvre_t_s, nan=0.0)
    after = t[:, None] >= tm[None, :] - 1e-9
    twa0 = setup.twa0_rad / DEG
    polar_kn = setup.polar_speed_ms / KNOT
    out: dict[str, NDArray] = {}
    if "tack_within_s" in g:
        target = -twa0
        done = after & (np.sign(twa) == np.sign(target)) & (np.abs(twa - target) <= 5.0)
        first = np.where(done.any(axis=0), t[np.argmax(done, axis=0)], np.inf)
        out["tack_within_s"] = (first - tm) <= float(g["tack_within_s"])
    if g.get("head_to_wind"):
        s = np.sign(twa)
        cross = (s[1:] != s[:-1]) & (np.abs(twa[1:]) < 90) & (np.abs(twa[:-1]) < 90)
        out["head_to_wind"] = cross.any(axis=0)
    if "peak_heel_max_deg" in g:
        out["peak_heel_max_deg"] = np.max(np.abs(heel), axis=0) <= float(g["peak_heel_max_deg"])
    if "speed_recovered_pct" in g:
        frac = float(g["speed_recovered_pct"]) / 100.0
        within = float(g["speed_recovered_within_s"])
        masked = np.where(after, spd, np.inf)
        imin = np.argmin(masked, axis=0)
        ok = np.zeros(n, dtype=bool)
        for_after = (np.arange(t.size)[:, None] >= imin[None, :]) & after & \
            (t[:, None] <= tm[None, :] + within)
        ok = np.any(for_after & (spd >= frac * polar_kn[None, :]), axis=0)
        out["speed_recovered"] = ok
    if "speed_hold_pct" in g:
        dev = np.max(np.abs(spd / spd[0:1] - 1.0), axis=0) * 100.0
        out["speed_hold_pct"] = dev <= float(g["speed_hold_pct"])
    if "heel_hold_deg" in g:
        out["heel_hold_deg"] = np.max(np.abs(heel - heel[0:1]), axis=0) <= float(g["heel_hold_deg"])
    turn = np.abs(_unwrap_deg(rec["heading_deg"])[-1] - rec["heading_deg"][0])
    if "turn_min_deg" in g:
        out["turn_min_deg"] = turn >= float(g["turn_min_deg"])
    if "turn_max_deg" in g:
        out["turn_max_deg"] = turn <= float(g["turn_max_deg"])
    if "min_speed_below_kn" in g:
        out["min_speed_below_kn"] = np.min(spd, axis=0) <= float(g["min_speed_below_kn"])
    if "final_speed_below_kn" in g:
        out["final_speed_below_kn"] = spd[-1] <= float(g["final_speed_below_kn"])
    if "twa_range_deg" in g:
        lo, hi = g["twa_range_deg"]
        a = np.where(after, np.abs(twa), np.nan)
        out["twa_range_deg"] = (np.nanmin(a, axis=0) <= lo + 1e-9) & \
            (np.nanmax(a, axis=0) >= hi - 1e-9)
    if "distance_lost_max_m" in g:
        out["distance_lost_max_m"] = distance_lost(setup, rec)["distance_lost_m"] <= float(
            g["distance_lost_max_m"])
    if "mean_speed_min_kn" in g:
        out["mean_speed_min_kn"] = np.mean(spd, axis=0) >= float(g["mean_speed_min_kn"])
    return out


def summarise(setup, rec: dict[str, NDArray]) -> dict[str, Any]:
    t = rec["t_s"][:, 0]
    spd = rec["speed_kn"]
    dn = np.diff(rec["north_m"], axis=0)
    de = np.diff(rec["east_m"], axis=0)
    dist = np.sum(np.hypot(dn, de), axis=0)
    dl = distance_lost(setup, rec)
    tm = setup.manoeuvre_t_s
    out = {
        "duration_s": float(t[-1] - t[0]),
        "distance_m": dist,
        "mean_speed_kn": np.mean(spd, axis=0),
        "min_speed_kn": np.min(spd, axis=0),
        "final_speed_kn": spd[-1],
        "peak_heel_deg": np.max(np.abs(rec["heel_deg"]), axis=0),
        "polar_speed_kn": setup.polar_speed_ms / KNOT,
        "initial_twa_deg": setup.twa0_rad / DEG,
        "final_twa_deg": rec["twa_deg"][-1],
        "manoeuvre_t_s": tm,
        "distance_lost_m": dl["distance_lost_m"],
        "distance_lost_boat_lengths": dl["distance_lost_boat_lengths"],
        "time_lost_s": dl["time_lost_s"],
        "peak_rudder_deg": np.max(np.abs(rec["rudder_deg"]), axis=0),
        "peak_yaw_rate_deg_s": np.max(np.abs(rec["yaw_rate_deg_s"]), axis=0),
    }
    if setup.info is not None:
        out["initial_state"] = setup.info.source
        out["vpp_speed_kn"] = setup.info.vpp_speed_ms / KNOT
        out["vpp_heel_deg"] = setup.info.vpp_heel_rad / DEG
    return out
