"""Legs of a recorded (estimated) track: upwind, reach, downwind, motoring, pre-start and
post-finish, with the numbers a coach's leg table shows.

Each sample gets one label, in this order of precedence:

1. **motoring** (`motoring_mask`): the engine runs (a logged rpm above `ENGINE_ON_RPM`), or
   the boat moves in a way sails cannot make it: at least `MOTOR_MIN_SPEED_KN` and either
   pointing closer than `MOTOR_MAX_TWA_DEG` to the wind, or faster than the wind allows:
   above 1.3 x the polar target + 0.5 kn when a polar is given, else above
   1.1 x TWS + 0.5 kn (0.9 x TWS + 0.5 with the wind aft of 110 deg). Decided on a 60 s
   running vote; runs shorter than 60 s (engine) or `MOTOR_WIND_MIN_S` (the wind rules: a
   tack seen through a wind clock that is off looks like pointing at speed) are dropped. A
   log with a zero rpm is never motoring; a log without wind or rpm cannot show motoring (a
   note says so).
2. **prestart** / **postfinish**: before the start and after the finish (`race_window`):
   ``gun_s`` / ``finish_s`` when given; else, with ``start_line`` (two local (north, east)
   points), the first crossing of the line towards the wind after which the boat sails on for
   a minute; else heuristics: races start upwind, so the race starts at the first upwind
   stretch of `RACE_MIN_S` (not motoring, mostly at 40 % of the log's median sailing speed
   or more), when what comes before it is at least `PRESTART_MIN_S` long and has a course
   reversal (150 deg within a minute) or is slow (under 60 % of the race's median speed);
   a race that starts off the wind needs --gun. It finishes where
   such sailing last ends if what follows is at least `POSTFINISH_MIN_S` of motoring,
   drifting (under 1 kn) or turning. The heuristics are named in the result (``how``).
3. **upwind** (|TWA| < 70 deg), **reach** (70-125), **downwind** (> 125), from the slow
   wind (`manoeuvres.detection_twa`); a drifting boat (under `DRIFT_SPEED_KN`, or in less
   wind than `DRIFT_TWS_KN`) keeps the point of sail it had. Without any wind there are no
   legs (label -1; a note asks for ``--wind``). Runs shorter than ``min_leg_s`` are merged
   into their neighbours (motoring, pre-start and post-finish runs are kept).

Per leg: time, distance over ground, mean TWS, circular-mean TWD and COG, mean |TWA|, mean
boat speed (logged through the water, else SOG) and SOG, VMG (along the wind axis: towards
the wind upwind, away from it downwind; along the leg's mean course on a reach), the polar
targets and % of target when a polar is given, the manoeuvres in it, and the time lifted and
headed: on each board, the wind direction against the leg's circular-mean TWD; starboard
tack (TWA > 0) is lifted when the wind veers (TWD above the mean), port when it backs, by
more than `SHIFT_MIN_DEG` (the usual sailor's sense at every point of sail: the wind goes
aft, the boat can head up; "tack on the headers, gybe on the lifts").
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from yachtsim.sim.estimation.kalman import KN, EstimatedState
from yachtsim.sim.estimation.manoeuvres import (
    DOWNWIND_MIN_DEG,
    UPWIND_MAX_DEG,
    Manoeuvre,
    _merge_short,
    _runs,
    circ_mean,
    detection_twa,
    heading_turns,
    running_mean,
    smoothed_twd,
)
from yachtsim.sim.estimation.targets import Targets, pct
from yachtsim.sim.estimation.true_wind import wrap_pi

LEG_KINDS = ("upwind", "reach", "downwind", "motoring", "prestart", "postfinish")
ENGINE_ON_RPM = 300.0
MOTOR_MIN_SPEED_KN = 2.5
MOTOR_MAX_TWA_DEG = 28.0
MOTOR_WIND_MIN_S = 120.0
RACE_MIN_S = 240.0
PRESTART_MIN_S = 60.0
POSTFINISH_MIN_S = 120.0
SHIFT_MIN_DEG = 2.0
DRIFT_SPEED_KN = 1.0
DRIFT_TWS_KN = 2.0
_UP, _REACH, _DOWN, _MOTOR, _PRE, _POST = range(6)


@dataclass(frozen=True)
class Leg:
    kind: str  # one of LEG_KINDS
    t_start_s: float
    t_end_s: float
    duration_s: float
    distance_m: float
    mean_cog_deg: float
    tacks: int
    gybes: int
    manoeuvres: int
    tws_kn: float
    twd_deg: float
    twa_deg: float  # mean |TWA|
    speed_kn: float
    sog_kn: float
    vmg_kn: float
    target_speed_kn: float
    target_vmg_kn: float
    speed_pct: float
    vmg_pct: float
    lifted_s: float
    headed_s: float
    starboard_s: float
    port_s: float

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class RaceWindow:
    start_s: float  # -inf: no pre-start
    finish_s: float  # +inf: no post-finish
    how: str
    notes: tuple[str, ...] = field(default_factory=tuple)


def _vote(t: np.ndarray, m: np.ndarray, window_s: float = 60.0, min_run_s: float = 60.0
          ) -> np.ndarray:
    v = running_mean(t, m.astype(float), window_s) >= 0.5
    lab = v.astype(int)
    for lbl, i, j in _runs(lab):
        if lbl == 1 and (t[min(j, t.size - 1)] - t[i]) < min_run_s and j - i < t.size:
            lab[i:j] = 0
    return lab.astype(bool)


def motoring_mask(est: EstimatedState, targets: Targets | None = None,
                  twd_window_s: float = 120.0) -> tuple[np.ndarray, list[str]]:
    """Per-sample "the engine drives the boat" (see the module text) and notes."""
    t = est.t_s
    notes: list[str] = []
    spd = running_mean(t, est.speed_mps(), 20.0)
    rpm = est.engine_rpm if est.engine_rpm is not None else np.full(t.size, np.nan)
    on = np.isfinite(rpm) & (rpm > ENGINE_ON_RPM)
    off = np.isfinite(rpm) & (rpm <= ENGINE_ON_RPM)
    twa = detection_twa(est, twd_window_s)
    tws = running_mean(t, est.tws_mps, 60.0)
    if not np.isfinite(twa).any() and not np.isfinite(rpm).any():
        notes.append("no wind and no engine rpm in the log: motoring cannot be told from "
                     "sailing")
        return np.zeros(t.size, dtype=bool), notes
    a = np.degrees(np.abs(twa))
    fast = spd >= MOTOR_MIN_SPEED_KN * KN
    pointing = fast & np.isfinite(a) & (a < MOTOR_MAX_TWA_DEG)
    if targets is not None:
        tgt = targets.speed(tws / KN, a) * KN
        too_fast = fast & np.isfinite(tgt) & (spd > 1.3 * tgt + 0.5 * KN)
    else:
        lim = np.where(a > 110, 0.9 * tws + 0.5 * KN, 1.1 * tws + 0.5 * KN)
        too_fast = fast & np.isfinite(lim) & (spd > lim)
    # the wind-based rules need two minutes: a tack seen through a wind instrument whose
    # clock is off looks like pointing into the wind at speed for up to a minute
    m_wind = _vote(t, (pointing | too_fast) & ~off, 60.0, MOTOR_WIND_MIN_S)
    return (_vote(t, on & ~off) | m_wind), notes


def race_window(est: EstimatedState, labels_sail: np.ndarray, motoring: np.ndarray,
                gun_s: float | None = None, finish_s: float | None = None,
                start_line: tuple[tuple[float, float], tuple[float, float]] | None = None
                ) -> RaceWindow:
    """Start and finish of the race (see the module text)."""
    t = est.t_s
    notes: list[str] = []
    spd = running_mean(t, est.speed_mps(), 20.0)
    if gun_s is not None:
        start, how_s = float(gun_s), "gun"
    elif start_line is not None:
        start, how_s = _line_start(est, start_line), "start line"
        if not math.isfinite(start):
            start, how_s = -math.inf, "start line (never crossed towards the wind)"
    else:
        start, how_s = _heuristic_start(est, motoring, spd, labels_sail), "heuristic"
    if finish_s is not None:
        finish, how_f = float(finish_s), "finish"
    else:
        finish, how_f = _heuristic_finish(est, motoring, spd, start), "heuristic"
    if how_s == "heuristic" or how_f == "heuristic":
        notes.append("pre-start and post-finish from heuristics (give --gun and --finish, or "
                     "--start-line, to set them)")
    return RaceWindow(start, finish, f"start: {how_s}; finish: {how_f}", tuple(notes))


def _line_start(est: EstimatedState, line) -> float:
    (n1, e1), (n2, e2) = line
    d = np.array([n2 - n1, e2 - e1])
    nrm = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-9)
    twd = circ_mean(est.twd_rad)
    if math.isfinite(twd) and nrm @ np.array([math.cos(twd), math.sin(twd)]) < 0:
        nrm = -nrm
    side = (est.north_m - n1) * nrm[0] + (est.east_m - e1) * nrm[1]
    for i in np.flatnonzero((side[:-1] < 0) & (side[1:] >= 0)):
        later = (est.t_s > est.t_s[i]) & (est.t_s <= est.t_s[i] + 60.0)
        if later.any() and np.all(side[later] >= -5.0):
            return float(est.t_s[i + 1])
    return math.nan


def _sailing_ok(est, motoring, spd) -> tuple[np.ndarray, np.ndarray]:
    t = est.t_s
    sailing = ~motoring & np.isfinite(spd)
    med = float(np.nanmedian(spd[sailing & (spd > 0.5)])) if (sailing & (spd > 0.5)).any() \
        else math.nan
    ok = sailing & (spd >= 0.4 * med) if math.isfinite(med) else np.zeros(t.size, bool)
    turns = np.zeros(t.size)
    for i in heading_turns(t, est.hdg_unwrapped_rad, math.radians(50.0)):
        turns[i] = 1.0
    return ok, turns


def _heuristic_start(est: EstimatedState, motoring: np.ndarray, spd: np.ndarray,
                     pos: np.ndarray) -> float:
    """Start of the race without a gun: the beginning of the first upwind stretch of
    `RACE_MIN_S` of sailing (races start upwind), when what comes before it is at least
    `PRESTART_MIN_S` long and looks like a pre-start: a course reversal (150 deg or more
    within a minute) or sailing at under 60 % of the race's median speed. Else no pre-start."""
    t = est.t_s
    ok, _turns_ = _sailing_ok(est, motoring, spd)
    up = (pos == _UP) & ~motoring
    for lbl, i, j in _runs(up.astype(int)):
        if lbl != 1:
            continue
        tj = t[min(j, t.size - 1)]
        if tj - t[i] < RACE_MIN_S or ok[i:j].mean() < 0.6:
            continue
        if t[i] - t[0] < PRESTART_MIN_S:
            return -math.inf
        before = slice(0, i)
        hu = est.hdg_unwrapped_rad[before]
        tb = t[before]
        reversal = False
        fin = np.isfinite(hu)
        if fin.sum() > 2:
            h = np.interp(tb, tb[fin], hu[fin])
            hi = np.clip(np.searchsorted(tb, tb + 60.0, side="right") - 1, 0, tb.size - 1)
            reversal = bool(np.any(np.abs(h[hi] - h) >= math.radians(150.0)))
        med_race = float(np.nanmedian(spd[i:j]))
        slow = float(np.nanmedian(spd[before])) < 0.6 * med_race
        return float(t[i]) if (reversal or slow) else -math.inf
    return -math.inf


def _heuristic_finish(est: EstimatedState, motoring: np.ndarray, spd: np.ndarray,
                      start: float) -> float:
    t = est.t_s
    ok, turns = _sailing_ok(est, motoring, spd)
    racing = ok & (t >= start)
    if not racing.any():
        return math.inf
    # the last sample of "race-like" sailing that has 60 s of it behind
    idx = np.flatnonzero(racing)
    good = running_mean(t, racing.astype(float), 120.0) >= 0.7
    cand = idx[good[idx]]
    last = int(cand[-1]) if cand.size else int(idx[-1])
    if t[-1] - t[last] >= POSTFINISH_MIN_S:
        return float(t[last])
    return math.inf


def sample_labels(est: EstimatedState, twd_window_s: float = 120.0, min_leg_s: float = 90.0,
                  targets: Targets | None = None, window: RaceWindow | None = None,
                  gun_s: float | None = None, finish_s: float | None = None,
                  start_line=None) -> tuple[np.ndarray, RaceWindow, list[str]]:
    """Per-sample leg label (index into `LEG_KINDS`), the race window and notes."""
    t = est.t_s
    twa = detection_twa(est, twd_window_s)
    a = np.degrees(np.abs(twa))
    pos = np.where(a < UPWIND_MAX_DEG, _UP, np.where(a < DOWNWIND_MIN_DEG, _REACH, _DOWN))
    pos = np.where(np.isfinite(a), pos, -1)
    # a drifting boat (under 1 kn, or in under 2 kn of wind) has no point of sail: it keeps
    # the one it had
    stopped = (running_mean(t, est.speed_mps(), 20.0) < DRIFT_SPEED_KN * KN) | (
        running_mean(t, est.tws_mps, 20.0) < DRIFT_TWS_KN * KN)
    pos = np.where(stopped, -1, pos)
    idx = np.where(pos >= 0, np.arange(pos.size), -1)
    np.maximum.accumulate(idx, out=idx)
    notes: list[str] = []
    if (idx < 0).all():
        pos = np.full(t.size, -1)
        notes.append("no wind: no legs (upwind, reach and downwind need the wind; pass --wind)")
    else:
        first = int(np.flatnonzero(idx >= 0)[0])
        idx[:first] = first
        pos = pos[idx]
    motoring, mnotes = motoring_mask(est, targets, twd_window_s)
    notes += mnotes
    if window is None:
        window = race_window(est, pos, motoring, gun_s, finish_s, start_line)
    lab = pos.copy()
    if (pos < 0).all():
        return np.full(t.size, -1), window, notes + list(window.notes)
    lab[(t < window.start_s)] = _PRE
    lab[(t > window.finish_s)] = _POST
    lab[motoring] = _MOTOR
    lab = _merge_short(t, lab, min_leg_s, keep=(_MOTOR, _PRE, _POST))
    return lab, window, notes + list(window.notes)


def detect_legs(
    est: EstimatedState,
    manoeuvres: list[Manoeuvre] | None = None,
    min_leg_s: float = 90.0,
    twd_window_s: float = 120.0,
    targets: Targets | None = None,
    labels: np.ndarray | None = None,
) -> list[Leg]:
    """The legs (see the module text); ``labels`` from `sample_labels` (computed if None)."""
    from yachtsim.sim.estimation.manoeuvres import detect_manoeuvres

    t = est.t_s
    if t.size < 2:
        return []
    if labels is None:
        labels, _, _ = sample_labels(est, twd_window_s, min_leg_s, targets)
    mans = manoeuvres if manoeuvres is not None else detect_manoeuvres(est)
    twd_s = smoothed_twd(t, est.twd_rad, twd_window_s)
    twa = detection_twa(est, twd_window_s)
    spd = est.speed_mps()
    legs = []
    for lbl, i, j in _runs(labels):
        if lbl < 0:
            continue
        kind = LEG_KINDS[lbl]
        t0, t1 = float(t[i]), float(t[min(j, t.size - 1)] if j < t.size else t[-1])
        sl = slice(i, j)
        dn, de = np.diff(est.north_m[i:min(j + 1, t.size)]), np.diff(
            est.east_m[i:min(j + 1, t.size)])
        dist = float(np.nansum(np.hypot(dn, de)))
        inside = [m for m in mans if t0 <= m.t_s < t1]
        tws = float(np.nanmean(est.tws_mps[sl])) / KN if np.isfinite(est.tws_mps[sl]).any() \
            else math.nan
        twd = circ_mean(est.twd_rad[sl])
        aa = np.abs(twa[sl])
        twa_m = math.degrees(float(np.nanmean(aa))) if np.isfinite(aa).any() else math.nan
        vn, ve = est.vn_mps[sl], est.ve_mps[sl]
        cog = math.atan2(float(np.nanmean(ve)), float(np.nanmean(vn)))
        if kind in ("upwind", "downwind") and math.isfinite(twd):
            ax = twd if kind == "upwind" else twd + math.pi
            vmg = float(np.nanmean(vn * math.cos(ax) + ve * math.sin(ax))) / KN
        else:
            vmg = float(np.nanmean(vn * math.cos(cog) + ve * math.sin(cog))) / KN
        speed = float(np.nanmean(spd[sl])) / KN if np.isfinite(spd[sl]).any() else math.nan
        sog = float(np.nanmean(est.sog_mps[sl])) / KN
        tgt_s = tgt_v = math.nan
        if targets is not None and kind in ("upwind", "reach", "downwind"):
            ts = targets.speed(est.tws_mps[sl] / KN, np.degrees(aa))
            tgt_s = float(np.nanmean(ts)) if np.isfinite(ts).any() else math.nan
            if kind != "reach":
                tv = targets.vmg(est.tws_mps[sl] / KN, kind == "upwind")
                tgt_v = float(np.nanmean(tv)) if np.isfinite(tv).any() else math.nan
        # lifted / headed on each board against the leg's mean wind direction
        dt = np.diff(t[i:min(j + 1, t.size)])
        dt = np.concatenate([dt, [0.0] * (j - i - dt.size)])
        shift = np.degrees(wrap_pi(twd_s[sl] - twd)) if math.isfinite(twd) else np.full(
            j - i, np.nan)
        side = np.sign(twa[sl])
        lift = side * shift
        lifted = float(np.sum(dt[np.isfinite(lift) & (lift > SHIFT_MIN_DEG)]))
        headed = float(np.sum(dt[np.isfinite(lift) & (lift < -SHIFT_MIN_DEG)]))
        legs.append(Leg(
            kind=kind, t_start_s=t0, t_end_s=t1, duration_s=t1 - t0, distance_m=dist,
            mean_cog_deg=math.degrees(cog) % 360.0,
            tacks=sum(m.kind == "tack" for m in inside),
            gybes=sum(m.kind == "gybe" for m in inside), manoeuvres=len(inside),
            tws_kn=tws, twd_deg=math.degrees(twd) % 360.0 if math.isfinite(twd) else math.nan,
            twa_deg=twa_m, speed_kn=speed, sog_kn=sog, vmg_kn=vmg,
            target_speed_kn=tgt_s, target_vmg_kn=tgt_v, speed_pct=pct(speed, tgt_s),
            vmg_pct=pct(vmg, tgt_v), lifted_s=lifted, headed_s=headed,
            starboard_s=float(np.sum(dt[side > 0])), port_s=float(np.sum(dt[side < 0])),
        ))
    return legs
