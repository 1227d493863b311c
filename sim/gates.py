"""End-of-run quality gates and the run summary.

Every gate is measured: :func:`gate_results` returns, per gate, the measured ``value``, the
``limit`` it is held to and ``passed`` (arrays over the ensemble axis); ``yachtsim run``
prints both and ``--json`` carries them under ``gate_values``. :func:`evaluate_gates` keeps
the plain name -> pass/fail view.

Distance lost: :func:`yachtsim.sim.losses.distance_lost` from the first manoeuvre event (or
t = 0) to the end of the run, against sailing on at the entry state's velocity made good
along the reference direction (the wind axis; the entry course on a reach). With a steady
start the entry velocity is the steady state's own velocity over ground (leeway included),
the same state the run starts from; otherwise ``V_polar |cos(TWA_0)|`` (``V_polar`` the
steady speed at the initial TWA). Time lost = distance lost / that rate; boat lengths use LOA.

Gates (``[gates]`` in a scenario; the table with every definition is in ``docs/sim.md``).
Speeds are signed (negative astern, ``docs/conventions.md``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.sim import losses
from yachtsim.sim.kinematics import wrap_pi
from yachtsim.sim.losses import REACH_LIMIT_RAD, reference_direction

#: the TWA band (deg) around the target in which a tack counts as done (``tack_within_s``)
TACK_BAND_DEG = 5.0
#: the TWA band (deg) in which the boat counts as settled (``settle_within_s``) and on its
#: target while its speed recovers (``speed_recovered_pct``)
SETTLE_BAND_DEG = 2.0
RECOVER_BAND_DEG = 3.0
#: abs(TWA) on the new side after head to wind that shows the boat has borne away onto it
NEW_TACK_TWA_DEG = 20.0

STEERING_EVENTS = ("tack", "gybe", "bear_away", "luff_up", "course")


def _unwrap_deg(a: NDArray) -> NDArray:
    return np.unwrap(a * DEG, axis=0) / DEG


def distance_lost(setup, rec: dict[str, NDArray]) -> dict[str, NDArray]:
    """The run's loss (:func:`yachtsim.sim.losses.distance_lost`) from the first manoeuvre
    event (or t = 0) to the end of the run (see the module docstring)."""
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


def target_twa_deg(setup) -> NDArray:
    """The TWA (deg, signed, wrapped) the run steers for at its end, per member: the one the
    autopilot holds; steered otherwise (a prescribed rudder) the target of the scenario's
    first tack, gybe or course change (the mirror of the initial TWA unless it gives one);
    else NaN (heading mode, a fixed rudder)."""
    sim = setup.sim
    ap = sim.autopilot
    on = (ap.mode == 0) & (sim.cs.mode == 0)
    out = np.where(on, wrap_pi(ap.target) / DEG, np.nan)
    m = next((m for m in setup.scenario.manoeuvres if m["type"] in STEERING_EVENTS), None)
    if m is not None and not on.all():
        twa0 = setup.twa0_rad / DEG
        mag = np.abs(twa0) if m.get("twa_deg") is None else abs(float(m["twa_deg"]))
        side = np.sign(twa0) * (-1.0 if m["type"] in ("tack", "gybe") else 1.0)
        out = np.where(on, out, side * mag)
    return out


def _first_steering_time(setup) -> NDArray | None:
    """Per member: the time of the first tack / gybe / course change (autopilot event, or the
    scenario's manoeuvre under a prescribed rudder), None without one."""
    for ev in setup.sim.events:
        if ev.type in STEERING_EVENTS:
            return np.broadcast_to(np.asarray(ev.t_s, float), (setup.sim.n,))
    m = next((m for m in setup.scenario.manoeuvres if m["type"] in STEERING_EVENTS), None)
    if m is None:
        return None
    return np.full(setup.sim.n, float(m["t_s"]))


def _gate(value: Any, limit: Any, passed: Any, kind: str) -> dict[str, Any]:
    return {"value": value, "limit": limit, "passed": np.asarray(passed, bool), "kind": kind}


def gate_results(setup, rec: dict[str, NDArray]) -> dict[str, dict[str, Any]]:
    """name -> ``{"value", "limit", "passed", "kind"}``; ``value`` and ``passed`` are (n,)
    arrays (two-valued gates: (n, 2)), ``limit`` a number, a pair or True; ``kind`` is
    ``max`` (passes when value <= limit), ``min`` (value >= limit), ``range``, ``bool`` or
    ``pct_within`` (speed recovered: [pct, s])."""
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
    tgt = target_twa_deg(setup)
    out: dict[str, dict[str, Any]] = {}
    if "tack_within_s" in g:
        # settled on the new tack: within TACK_BAND_DEG of the mirrored initial TWA from some
        # time on to the end of the run (passing through the band while overshooting does not
        # count)
        lim = float(g["tack_within_s"])
        target = -twa0
        inside = (np.sign(twa) == np.sign(target)) & (np.abs(twa - target) <= TACK_BAND_DEG)
        t_in = _settled_from(t, inside & after)
        val = t_in - tm
        out["tack_within_s"] = _gate(val, lim, val <= lim, "max")
    if g.get("head_to_wind"):
        out["head_to_wind"] = _gate(_head_to_wind(twa, after), True, _head_to_wind(twa, after),
                                    "bool")
    if "peak_heel_max_deg" in g:
        lim = float(g["peak_heel_max_deg"])
        val = np.max(np.abs(heel), axis=0)
        out["peak_heel_max_deg"] = _gate(val, lim, val <= lim, "max")
    if "speed_recovered_pct" in g:
        pct = float(g["speed_recovered_pct"])
        within = float(g["speed_recovered_within_s"])
        masked = np.where(after, spd, np.inf)
        imin = np.argmin(masked, axis=0)
        on_target = np.where(np.isfinite(tgt)[None, :],
                             np.abs(wrap_pi((twa - tgt[None, :]) * DEG) / DEG)
                             <= RECOVER_BAND_DEG, True)
        window = (np.arange(t.size)[:, None] >= imin[None, :]) & after & \
            (t[:, None] <= tm[None, :] + within) & on_target
        ratio = 100.0 * spd / np.where(polar_kn > 0, polar_kn, np.nan)[None, :]
        best = np.nanmax(np.where(window, ratio, -np.inf), axis=0)
        ok_rows = window & (ratio >= pct)
        t_rec = np.where(ok_rows.any(axis=0), t[np.argmax(ok_rows, axis=0)] - tm, np.inf)
        val = np.stack([np.where(np.isfinite(best), best, np.nan), t_rec], axis=1)
        out["speed_recovered"] = _gate(val, [pct, within], t_rec <= within, "pct_within")
    if "speed_hold_pct" in g:
        lim = float(g["speed_hold_pct"])
        val = np.max(np.abs(spd / spd[0:1] - 1.0), axis=0) * 100.0
        out["speed_hold_pct"] = _gate(val, lim, val <= lim, "max")
    if "heel_hold_deg" in g:
        lim = float(g["heel_hold_deg"])
        val = np.max(np.abs(heel - heel[0:1]), axis=0)
        out["heel_hold_deg"] = _gate(val, lim, val <= lim, "max")
    turn = np.abs(_unwrap_deg(rec["heading_deg"])[-1] - rec["heading_deg"][0])
    if "turn_min_deg" in g:
        lim = float(g["turn_min_deg"])
        out["turn_min_deg"] = _gate(turn, lim, turn >= lim, "min")
    if "turn_max_deg" in g:
        lim = float(g["turn_max_deg"])
        out["turn_max_deg"] = _gate(turn, lim, turn <= lim, "max")
    if "min_speed_below_kn" in g:
        lim = float(g["min_speed_below_kn"])
        val = np.min(spd, axis=0)
        out["min_speed_below_kn"] = _gate(val, lim, val <= lim, "max")
    if "final_speed_below_kn" in g:
        lim = float(g["final_speed_below_kn"])
        val = spd[-1].copy()
        out["final_speed_below_kn"] = _gate(val, lim, val <= lim, "max")
    if "sternway_max_kn" in g:
        lim = float(g["sternway_max_kn"])
        val = np.maximum(-np.min(spd, axis=0), 0.0)
        out["sternway_max_kn"] = _gate(val, lim, val <= lim, "max")
    if "final_twa_max_deg" in g:
        lim = float(g["final_twa_max_deg"])
        val = np.abs(twa[-1])
        out["final_twa_max_deg"] = _gate(val, lim, val <= lim, "max")
    if "twa_range_deg" in g:
        lo, hi = (float(x) for x in g["twa_range_deg"])
        a = np.where(after, np.abs(twa), np.nan)
        val = np.stack([np.nanmin(a, axis=0), np.nanmax(a, axis=0)], axis=1)
        out["twa_range_deg"] = _gate(val, [lo, hi], (val[:, 0] >= lo - 1e-9)
                                     & (val[:, 1] <= hi + 1e-9), "range")
    if "zigzag_overshoot_max_deg" in g:
        lim = float(g["zigzag_overshoot_max_deg"])
        val = _zigzag_overshoot(setup, t, twa)
        out["zigzag_overshoot_max_deg"] = _gate(val, lim, val <= lim, "max")
    if "overshoot_max_deg" in g or "settle_within_s" in g:
        ov, st = _overshoot_settle(setup, rec, tgt)
        if "overshoot_max_deg" in g:
            lim = float(g["overshoot_max_deg"])
            out["overshoot_max_deg"] = _gate(ov, lim, ov <= lim, "max")
        if "settle_within_s" in g:
            lim = float(g["settle_within_s"])
            out["settle_within_s"] = _gate(st, lim, st <= lim, "max")
    if "distance_lost_max_m" in g:
        lim = float(g["distance_lost_max_m"])
        val = np.asarray(distance_lost(setup, rec)["distance_lost_m"], float)
        out["distance_lost_max_m"] = _gate(val, lim, val <= lim, "max")
    if "mean_speed_min_kn" in g:
        lim = float(g["mean_speed_min_kn"])
        val = np.mean(spd, axis=0)
        out["mean_speed_min_kn"] = _gate(val, lim, val >= lim, "min")
    for v in out.values():
        v["passed"] = np.broadcast_to(v["passed"], (n,)).copy()
    return out


def _settled_from(t: NDArray, inside: NDArray) -> NDArray:
    """Per column: the first time from which ``inside`` holds to the end (inf if never)."""
    rows = np.arange(t.size)[:, None]
    last_out = np.max(np.where(~inside, rows, -1), axis=0)
    ok = last_out < t.size - 1
    return np.where(ok, t[np.minimum(last_out + 1, t.size - 1)], np.inf)


def _head_to_wind(twa: NDArray, after: NDArray) -> NDArray:
    """Through head to wind onto the other tack: the TWA changes sign with abs(TWA) < 90 away
    from the side it had when the manoeuvre started and then reaches NEW_TACK_TWA_DEG on the
    new side before changing sign again (luffing through and falling back does not count)."""
    n = twa.shape[1]
    ok = np.zeros(n, dtype=bool)
    for j in range(n):  # a few crossings per member; plain loop over the ensemble
        a = twa[:, j]
        m = after[:, j]
        s = np.sign(a)
        start = int(np.argmax(m))
        old = s[start] if s[start] != 0 else 1.0
        cross = np.flatnonzero((s[1:] != s[:-1]) & (np.abs(a[1:]) < 90) & (np.abs(a[:-1]) < 90)
                               & m[1:] & (s[1:] == -old))
        for c in cross:
            side = s[c + 1]
            seg = a[c + 1:]
            flip = np.flatnonzero(np.sign(seg) != side)
            seg = seg[: flip[0]] if flip.size else seg
            if np.any(side * seg >= NEW_TACK_TWA_DEG):
                ok[j] = True
                break
    return ok


def _overshoot_settle(setup, rec: dict[str, NDArray], tgt: NDArray
                      ) -> tuple[NDArray, NDArray]:
    """Overshoot past the target TWA and settle time of the first steering manoeuvre
    (:func:`yachtsim.sim.manoeuvre_metrics.manoeuvre_metrics`), per member."""
    from yachtsim.sim.manoeuvre_metrics import manoeuvre_metrics

    t_ev = _first_steering_time(setup)
    n = rec["t_s"].shape[1]
    ov = np.full(n, np.inf)
    st = np.full(n, np.inf)
    if t_ev is None:
        return ov, st
    t = rec["t_s"][:, 0]
    for j in range(n):
        if not np.isfinite(tgt[j]):
            continue
        m = manoeuvre_metrics(t, rec["heading_deg"][:, j], rec["twa_deg"][:, j],
                              rec["speed_kn"][:, j], rec["heel_deg"][:, j],
                              rec["rudder_deg"][:, j], rec["north_m"][:, j],
                              rec["east_m"][:, j], rec["vn_ms"][:, j], rec["ve_ms"][:, j],
                              rec["twd_deg"][:, j], float(t_ev[j]),
                              setup.dyn.hp.loa_m, target_twa_deg=float(tgt[j]),
                              band_deg=SETTLE_BAND_DEG)
        ov[j] = np.inf if np.isnan(m["overshoot_deg"]) else m["overshoot_deg"]
        st[j] = np.inf if np.isnan(m["settle_s"]) else m["settle_s"]
    return ov, st


def _zigzag_overshoot(setup, t: NDArray, twa: NDArray) -> NDArray:
    """Largest overshoot (deg) of abs(TWA) past the zig-zag's switching angles over the
    zig-zag; infinite (JSON null) for a member whose trace does not show every cycle (the
    switching angles reached alternately, 2 x cycles times: counted on the track, so a
    prescribed rudder is measured the same way)."""
    m = next((m for m in setup.scenario.manoeuvres if m["type"] == "zigzag"), None)
    n = twa.shape[1]
    out = np.full(n, np.inf)
    if m is None:
        return out
    lo, hi = float(m.get("twa_low_deg", 40.0)), float(m.get("twa_high_deg", 50.0))
    cycles = int(m.get("cycles", 5))
    t0 = float(m["t_s"])
    for j in range(n):
        a = np.abs(twa[t >= t0, j])
        want_low, count, end = True, 0, a.size
        for k, v in enumerate(a):
            if (want_low and v <= lo) or (not want_low and v >= hi):
                count += 1
                want_low = not want_low
                if count == 2 * cycles:
                    end = k + 1
                    # the swing after the last switch belongs to the zig-zag too
                    nxt = np.flatnonzero(np.diff(np.sign(np.diff(a[k:]))) != 0)
                    end = k + 2 + int(nxt[0]) if nxt.size else a.size
                    break
        if count >= 2 * cycles:
            seg = a[:end]
            out[j] = max(float(lo - np.min(seg)), float(np.max(seg) - hi), 0.0)
    return out


def _plain(v: Any) -> Any:
    a = np.asarray(v)
    if a.dtype.kind == "b":
        return bool(a) if a.ndim == 0 else [bool(x) for x in a]
    if a.dtype.kind in "fiu":
        return float(a) if a.ndim == 0 else [float(x) for x in a]
    return v


def member_gate_values(results: dict[str, dict[str, Any]], i: int) -> dict[str, dict[str, Any]]:
    """The gate values of ensemble member ``i`` as plain JSON-ready records
    ``{"value": number, bool or [a, b], "limit": ..., "passed": bool}``."""
    return {k: {"value": _plain(np.asarray(v["value"])[i]), "limit": _plain(v["limit"]),
                "passed": bool(np.asarray(v["passed"])[i]), "kind": v["kind"]}
            for k, v in results.items()}


def worst_member(res: dict[str, Any]) -> int:
    """Index of the member that decides a gate: the first failing one (the worst value for
    ``max`` / ``min`` gates), else the one closest to failing."""
    val = np.asarray(res["value"], float)
    passed = np.asarray(res["passed"], bool)
    if res["kind"] in ("max", "min") and val.ndim == 1:
        v = np.where(np.isnan(val), np.inf if res["kind"] == "max" else -np.inf, val)
        return int(np.argmax(v) if res["kind"] == "max" else np.argmin(v))
    if res["kind"] == "pct_within" and val.ndim == 2:
        return int(np.argmax(np.where(np.isnan(val[:, 1]), np.inf, val[:, 1])))
    bad = np.flatnonzero(~passed)
    return int(bad[0]) if bad.size else 0


def gate_values_json(results: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """The run's gate values as JSON-ready records (``yachtsim run --json`` ``gate_values``):
    for one boat its values; for an ensemble the deciding member's value (see
    :func:`worst_member`), ``passed`` when every member passes, and ``pass_fraction``."""
    out: dict[str, dict[str, Any]] = {}
    for k, v in results.items():
        passed = np.asarray(v["passed"], bool)
        i = worst_member(v)
        rec = member_gate_values({k: v}, i)[k]
        rec["passed"] = bool(passed.all())
        if passed.size > 1:
            rec["member"] = i
            rec["pass_fraction"] = float(passed.mean())
        out[k] = rec
    return out


def evaluate_gates(setup, rec: dict[str, NDArray],
                   results: dict[str, dict[str, Any]] | None = None) -> dict[str, NDArray]:
    """name -> (n,) bool: the pass/fail view of :func:`gate_results`."""
    res = gate_results(setup, rec) if results is None else results
    return {k: v["passed"] for k, v in res.items()}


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
        "initial_twa_deg": setup.twa0_rad / DEG,  # from the heading
        # the same angle from the water track (heading + leeway): what a course-based
        # polar or a GPS-based TWA uses
        "initial_track_twa_deg": wrap_pi((setup.twa0_rad / DEG - rec["leeway_deg"][0])
                                         * DEG) / DEG,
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
