"""Detection of tacks, gybes and legs from an estimated (smoothed) state.

Tack side: sign of the TWA (+ = starboard tack) wherever |TWA| is between `side_min_deg`
and 180 - `side_min_deg` (elsewhere the side is ambiguous and the last one is kept). Runs
of one side shorter than `min_hold_s` are noise (a luff head to wind, a wobble downwind) and
are merged into their neighbours. Each remaining change of side is a manoeuvre: a TACK if
the bow went through the wind (|TWA before| + |TWA after| < 180 deg), else a GYBE. Its start
and end are where the yaw rate around the crossing first/last exceeds `turn_rate_deg_s`.

Legs: runs of one point of sail (upwind |TWA| < 70 deg, reach 70-125, downwind > 125) longer
than `min_leg_s` (shorter runs merge into the neighbours); a race leg keeps its tacks.
The TWA used is the smoothed one recomputed from a slowly varying wind direction (median
filter, `twd_window_s`), so that gusts and wind-instrument noise do not make false tacks.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from yachtsim.sim.estimation.kalman import EstimatedState
from yachtsim.sim.estimation.true_wind import wrap_pi

_D2R = math.pi / 180.0


@dataclass(frozen=True)
class Manoeuvre:
    kind: str  # "tack" or "gybe"
    t_s: float  # crossing time
    t_start_s: float
    t_end_s: float
    hdg_before_deg: float
    hdg_after_deg: float
    twa_before_deg: float
    twa_after_deg: float
    speed_before_kn: float
    speed_min_kn: float

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Leg:
    kind: str  # "upwind", "reach", "downwind"
    t_start_s: float
    t_end_s: float
    distance_m: float
    mean_cog_deg: float
    tacks: int
    gybes: int

    def to_dict(self) -> dict:
        return asdict(self)


def smoothed_twd(t: np.ndarray, twd: np.ndarray, window_s: float) -> np.ndarray:
    """Circular running mean of the wind direction over ``window_s`` (NaN-aware)."""
    fin = np.isfinite(twd)
    out = np.full(t.size, np.nan)
    if not fin.any():
        return out
    s = np.where(fin, np.sin(twd), 0.0)
    c = np.where(fin, np.cos(twd), 0.0)
    cs, cc = np.concatenate([[0.0], np.cumsum(s)]), np.concatenate([[0.0], np.cumsum(c)])
    lo = np.searchsorted(t, t - window_s / 2, side="left")
    hi = np.searchsorted(t, t + window_s / 2, side="right")
    ss, sc = cs[hi] - cs[lo], cc[hi] - cc[lo]
    ok = (ss**2 + sc**2) > 0
    out[ok] = np.mod(np.arctan2(ss[ok], sc[ok]), 2 * np.pi)
    return out


def _runs(labels: np.ndarray) -> list[tuple[int, int, int]]:
    """(label, i_start, i_end_exclusive) runs."""
    out = []
    i = 0
    n = labels.size
    while i < n:
        j = i
        while j < n and labels[j] == labels[i]:
            j += 1
        out.append((int(labels[i]), i, j))
        i = j
    return out


def _merge_short(t: np.ndarray, labels: np.ndarray, min_s: float) -> np.ndarray:
    lab = labels.copy()
    for _ in range(labels.size):
        runs = _runs(lab)
        if len(runs) <= 1:
            break
        changed = False
        # shortest run first
        durs = [(t[j] - t[i]) if j < t.size else (t[-1] - t[i]) for _, i, j in runs]
        order = np.argsort(durs)
        for ri in order:
            if durs[ri] >= min_s:
                break
            lbl, i, j = runs[ri]
            prev_l = runs[ri - 1][0] if ri > 0 else None
            next_l = runs[ri + 1][0] if ri + 1 < len(runs) else None
            new = prev_l if prev_l is not None else next_l
            if new is None or new == lbl:
                continue
            lab[i:j] = new
            changed = True
            break
        if not changed:
            break
    return lab


def detect_manoeuvres(
    est: EstimatedState,
    side_min_deg: float = 15.0,
    min_hold_s: float = 15.0,
    turn_rate_deg_s: float = 2.0,
    twd_window_s: float = 120.0,
) -> list[Manoeuvre]:
    t = est.t_s
    twa = _twa_for_detection(est, twd_window_s)
    if not np.isfinite(twa).any():
        return []
    a = np.abs(twa)
    lim = side_min_deg * _D2R
    side = np.where(np.isfinite(twa) & (a > lim) & (a < math.pi - lim),
                    np.sign(twa), 0).astype(int)
    # forward fill ambiguous samples, back fill the start
    idx = np.where(side != 0, np.arange(side.size), -1)
    np.maximum.accumulate(idx, out=idx)
    if (idx < 0).all():
        return []
    first = int(np.flatnonzero(idx >= 0)[0])
    idx[:first] = first
    side = side[idx]
    side = _merge_short(t, side, min_hold_s)
    runs = _runs(side)
    out: list[Manoeuvre] = []
    r = np.abs(est.yaw_rate_rps) if np.isfinite(est.yaw_rate_rps).any() else np.zeros(t.size)
    spd = np.hypot(est.vn_mps, est.ve_mps) / (1852 / 3600)
    for k in range(1, len(runs)):
        _, i0, i1 = runs[k - 1]
        _, j0, _ = runs[k]
        # extent of the turn by yaw rate
        s = j0
        while s > i0 and r[s - 1] > turn_rate_deg_s * _D2R and t[j0] - t[s - 1] < 60:
            s -= 1
        e = j0
        while e < t.size - 1 and r[e + 1] > turn_rate_deg_s * _D2R and t[e + 1] - t[j0] < 60:
            e += 1
        t_s, t_e = float(t[max(s - 1, 0)]), float(t[min(e + 1, t.size - 1)])
        # TWA before / after: medians over 20 s outside the turn
        bsel = (t >= t_s - 20.0) & (t <= t_s)
        asel = (t >= t_e) & (t <= t_e + 20.0)
        twa_b = (float(np.nanmedian(twa[bsel])) if np.isfinite(twa[bsel]).any()
                 else float(twa[j0 - 1]))
        twa_a = float(np.nanmedian(twa[asel])) if np.isfinite(twa[asel]).any() else float(twa[j0])
        if math.copysign(1.0, twa_b) == math.copysign(1.0, twa_a):
            continue  # the same side before and after: a wobble, not a manoeuvre
        kind = "tack" if abs(twa_b) + abs(twa_a) < math.pi else "gybe"
        hb = est.hdg_rad[(t >= t_s - 15) & (t <= t_s)]
        ha = est.hdg_rad[(t >= t_e) & (t <= t_e + 15)]
        win = (t >= t_s - 15) & (t <= t_e + 15)
        out.append(Manoeuvre(
            kind=kind, t_s=float(t[j0]), t_start_s=t_s, t_end_s=t_e,
            hdg_before_deg=_circ_deg(hb), hdg_after_deg=_circ_deg(ha),
            twa_before_deg=math.degrees(twa_b), twa_after_deg=math.degrees(twa_a),
            speed_before_kn=float(np.nanmedian(spd[(t >= t_s - 15) & (t <= t_s)]))
            if ((t >= t_s - 15) & (t <= t_s)).any() else math.nan,
            speed_min_kn=float(np.nanmin(spd[win])) if win.any() else math.nan,
        ))
    return out


def _circ_deg(a: np.ndarray) -> float:
    a = a[np.isfinite(a)]
    if a.size == 0:
        return math.nan
    return math.degrees(math.atan2(np.sin(a).mean(), np.cos(a).mean())) % 360.0


def _twa_for_detection(est: EstimatedState, window_s: float) -> np.ndarray:
    twd_s = smoothed_twd(est.t_s, est.twd_rad, window_s)
    if np.isfinite(twd_s).any() and np.isfinite(est.hdg_rad).any():
        return wrap_pi(twd_s - est.hdg_rad)
    return est.twa_rad


def detect_legs(
    est: EstimatedState,
    manoeuvres: list[Manoeuvre] | None = None,
    min_leg_s: float = 90.0,
    twd_window_s: float = 120.0,
) -> list[Leg]:
    t = est.t_s
    twa = _twa_for_detection(est, twd_window_s)
    if not np.isfinite(twa).any():
        return []
    a = np.degrees(np.abs(twa))
    lab = np.where(a < 70, 0, np.where(a < 125, 1, 2))
    lab = np.where(np.isfinite(a), lab, -1)
    idx = np.where(lab >= 0, np.arange(lab.size), -1)
    np.maximum.accumulate(idx, out=idx)
    first = int(np.flatnonzero(idx >= 0)[0])
    idx[:first] = first
    lab = _merge_short(t, lab[idx], min_leg_s)
    mans = manoeuvres if manoeuvres is not None else detect_manoeuvres(est)
    names = {0: "upwind", 1: "reach", 2: "downwind"}
    legs = []
    for lbl, i, j in _runs(lab):
        t0, t1 = float(t[i]), float(t[j - 1])
        dn, de = np.diff(est.north_m[i:j]), np.diff(est.east_m[i:j])
        dist = float(np.nansum(np.hypot(dn, de)))
        inside = [m for m in mans if t0 <= m.t_s <= t1]
        legs.append(Leg(
            kind=names[lbl], t_start_s=t0, t_end_s=t1, distance_m=dist,
            mean_cog_deg=_circ_deg(est.cog_rad[i:j]),
            tacks=sum(m.kind == "tack" for m in inside),
            gybes=sum(m.kind == "gybe" for m in inside),
        ))
    return legs
