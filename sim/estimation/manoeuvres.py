"""Manoeuvres of a recorded (estimated) track: tacks, gybes, mark roundings, turns.

Everything angular is circular: means are the direction of the mean unit vector, TWA near
+-180 deg is never averaged as a plain number, headings are compared through their unwrapped
form. The wind used is slow: the true wind direction's circular running mean over
``twd_window_s`` (gusts, instrument noise and a lagging vane make no false tacks), and the
detection TWA is that direction minus the smoothed heading.

Candidates are (a) changes of tack side (sign of the detection TWA where it is clearly on
one side: more than ``side_min_deg`` from head-to-wind and ``side_min_down_deg`` from dead
downwind, where a deep-running boat gybes through 10-20 deg; runs of one side shorter than
``min_hold_s`` merged away) and (b) turns (the heading changes by more
than ``turn_min_deg`` within 30 s). Candidates closer than ``merge_s`` are one manoeuvre.
Its extent is where the yaw rate stays above ``turn_rate_deg_s`` around it, widened to where
the heading leaves its steady course and settles on the new one (`_extend_to_heading_levels`:
a slow gybe); "before" and
"after" are 15-90 s outside it for the angles (the 15 s next to the turn are its transient),
30 s for the speeds (never reaching into a neighbour). The TWA before and after and the net
(unwrapped) heading change give the path of the bow relative to the wind (the measured TWA
after fixes the side, the heading change the winding), and so how often it crossed
head-to-wind (a tack) and dead downwind (a gybe):

| crossings, points of sail before -> after | kind |
|---|---|
| upwind -> reach/downwind (any crossings) | ``mark_windward`` (bear-away rounding) |
| reach/downwind -> upwind (any crossings) | ``mark_leeward`` (luffing rounding) |
| one head-to-wind crossing | ``tack`` |
| one dead-downwind crossing | ``gybe`` (a "gybe" whose heading did not change is none) |
| two or more crossings, or 300 deg of heading | ``turn`` (a penalty circle) |
| no crossing, heading changed by ``same_side_min_deg`` or more | ``turn`` |

Points of sail: upwind |TWA| < 70 deg, reach 70-125, downwind > 125 (as the legs). A
manoeuvre needs an entry speed (through the water or over the ground) of ``min_speed_kn``:
a drifting or moored boat turning with the tide does not manoeuvre; nothing inside
``exclude`` (motoring) is one, and before the start or after the finish a rounding is a
``turn``.

Per manoeuvre: entry speed (mean over the 30 s before), minimum speed, time to recover (from
the start of the turn until the 5 s mean speed is back to 95 % of the entry speed, or of the
exit speed after a mark rounding), the heading change, the duration, and the distance lost
by the one definition of the project (`sim.losses.distance_lost` along
`sim.losses.reference_direction`, against the entry VMG) from the start of the turn to the
recovery (at least 10 s after the turn). A mark rounding changes the reference direction:
its loss is the sum of the entry half (start of the turn to its middle, against the entry
VMG along the entry axis) and the exit half (middle to recovery, against the exit VMG along
the exit axis, measured over the 30 s after recovery).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from yachtsim.sim.estimation.kalman import KN, EstimatedState
from yachtsim.sim.estimation.true_wind import wrap_pi

_D2R = math.pi / 180.0
KINDS = ("tack", "gybe", "mark_windward", "mark_leeward", "turn")
UPWIND_MAX_DEG = 70.0
DOWNWIND_MIN_DEG = 125.0


@dataclass(frozen=True)
class Manoeuvre:
    kind: str  # one of KINDS
    t_s: float  # the middle of the turn (where the bow crossed the wind, for tacks/gybes)
    t_start_s: float
    t_end_s: float
    duration_s: float
    hdg_before_deg: float
    hdg_after_deg: float
    heading_change_deg: float  # net, signed (+ = turned to starboard), unwrapped
    twa_before_deg: float
    twa_after_deg: float
    tws_kn: float
    twd_deg: float
    entry_speed_kn: float
    min_speed_kn: float
    exit_speed_kn: float
    time_to_recover_s: float  # NaN: not back to 95 % within 120 s (or before the next)
    distance_lost_m: float
    distance_lost_boat_lengths: float
    time_lost_s: float
    reference: str  # "wind axis", "course" or "wind axis in, wind axis out" (marks)
    includes: tuple[str, ...] = ()  # crossings inside: ("tack",), ("gybe",), ...
    notes: tuple[str, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["includes"] = list(self.includes)
        d["notes"] = list(self.notes)
        return d


# --------------------------------------------------------------------- circular helpers
def circ_mean(a: np.ndarray) -> float:
    """Circular mean (rad, (-pi, pi]) of the finite values; NaN if none."""
    a = np.asarray(a, float)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return math.nan
    return math.atan2(float(np.sin(a).mean()), float(np.cos(a).mean()))


def smoothed_twd(t: np.ndarray, twd: np.ndarray, window_s: float) -> np.ndarray:
    """Circular running mean of the wind direction over ``window_s`` (NaN-aware), [0, 2 pi)."""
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


def running_mean(t: np.ndarray, v: np.ndarray, window_s: float) -> np.ndarray:
    """NaN-aware running mean over ``window_s`` on irregular times."""
    fin = np.isfinite(v)
    cs = np.concatenate([[0.0], np.cumsum(np.where(fin, v, 0.0))])
    cn = np.concatenate([[0], np.cumsum(fin)])
    lo = np.searchsorted(t, t - window_s / 2, side="left")
    hi = np.searchsorted(t, t + window_s / 2, side="right")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(cn[hi] > cn[lo], (cs[hi] - cs[lo]) / np.maximum(cn[hi] - cn[lo], 1),
                        np.nan)


def detection_twa(est: EstimatedState, window_s: float = 120.0) -> np.ndarray:
    """TWA (rad) from the slow wind direction and the smoothed heading."""
    twd_s = smoothed_twd(est.t_s, est.twd_rad, window_s)
    if np.isfinite(twd_s).any() and np.isfinite(est.hdg_rad).any():
        return wrap_pi(twd_s - est.hdg_rad)
    return np.asarray(est.twa_rad, float)


def point_of_sail(twa_rad: float) -> str:
    a = abs(math.degrees(twa_rad))
    if not math.isfinite(a):
        return "?"
    return "upwind" if a < UPWIND_MAX_DEG else ("reach" if a < DOWNWIND_MIN_DEG else "downwind")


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


def _merge_short(t: np.ndarray, labels: np.ndarray, min_s: float,
                 keep: tuple[int, ...] = ()) -> np.ndarray:
    """Merge runs shorter than ``min_s`` into a neighbour, shortest first; runs labelled
    one of ``keep`` are never merged away (but short runs may merge into them)."""
    lab = labels.copy()
    for _ in range(labels.size):
        runs = _runs(lab)
        if len(runs) <= 1:
            break
        durs = [(t[j] - t[i]) if j < t.size else (t[-1] - t[i]) for _, i, j in runs]
        changed = False
        for ri in np.argsort(durs, kind="stable"):
            lbl, i, j = runs[ri]
            if durs[ri] >= min_s:
                break
            if lbl in keep:
                continue
            prev = runs[ri - 1] if ri > 0 else None
            nxt = runs[ri + 1] if ri + 1 < len(runs) else None
            cands = [r for r in (prev, nxt) if r is not None]
            if not cands:
                continue
            # into the longer neighbour
            new = max(cands, key=lambda r: t[min(r[2], t.size - 1)] - t[r[1]])[0]
            if new == lbl:
                continue
            lab[i:j] = new
            changed = True
            break
        if not changed:
            break
    return lab


# ------------------------------------------------------------------------- detection
def _side_changes(t: np.ndarray, twa: np.ndarray, side_min: float, min_hold_s: float,
                  side_min_down: float) -> list[int]:
    a = np.abs(twa)
    side = np.where(np.isfinite(twa) & (a > side_min) & (a < math.pi - side_min_down),
                    np.sign(twa), 0).astype(int)
    idx = np.where(side != 0, np.arange(side.size), -1)
    np.maximum.accumulate(idx, out=idx)
    if (idx < 0).all():
        return []
    first = int(np.flatnonzero(idx >= 0)[0])
    idx[:first] = first
    side = _merge_short(t, side[idx], min_hold_s)
    return [j0 for _, j0, _ in _runs(side)[1:]]


def heading_turns(t: np.ndarray, hdg_u: np.ndarray, min_rad: float, span_s: float = 30.0
                  ) -> list[int]:
    """Indices of heading turns of more than ``min_rad`` within ``span_s`` (fastest point)."""
    fin = np.isfinite(hdg_u)
    if fin.sum() < 3:
        return []
    h = np.interp(t, t[fin], hdg_u[fin])
    lo = np.searchsorted(t, t - span_s / 2)
    hi = np.clip(np.searchsorted(t, t + span_s / 2, side="right") - 1, 0, t.size - 1)
    d = np.abs(h[hi] - h[lo])
    big = d > min_rad
    out = []
    i = 0
    while i < t.size:
        if big[i]:
            j = i
            while j < t.size and big[j]:
                j += 1
            seg = slice(i, j)
            rate = np.abs(np.gradient(h[seg], t[seg])) if j - i > 1 else np.zeros(1)
            out.append(int(i + np.argmax(rate)))
            i = j
        else:
            i += 1
    return out


def _extend_to_heading_levels(t: np.ndarray, hdg_u: np.ndarray, s: int, e: int,
                              lo: float, hi: float, reach_s: float = 60.0) -> tuple[int, int]:
    """Widen [s, e] until the heading is within 10 % of the net change (at least 3 deg) of
    its steady level before (median over 120-30 s before) and after (30-120 s after), those
    windows kept between the neighbouring manoeuvres' candidates ``lo`` and ``hi`` (times):
    a slow turn (a gybe run by the sheets, the yaw rate under the threshold, perhaps with a
    wobble back) is then one manoeuvre from where the heading leaves its old course to where
    it settles on the new one."""
    ts, te = t[s], t[e]
    fin = np.isfinite(hdg_u)
    b = (t >= max(ts - 120.0, lo)) & (t <= ts - 30.0) & fin
    a = (t >= te + 30.0) & (t <= min(te + 120.0, hi)) & fin
    if b.sum() < 2 or a.sum() < 2:
        return s, e
    hb, ha = float(np.median(hdg_u[b])), float(np.median(hdg_u[a]))
    if abs(ha - hb) < 10.0 * _D2R:
        return s, e
    tol = max(0.1 * abs(ha - hb), 3.0 * _D2R)
    while s > 0 and abs(hdg_u[s] - hb) > tol and ts - t[s - 1] < reach_s and t[s - 1] > lo:
        s -= 1
    while e < t.size - 1 and abs(hdg_u[e] - ha) > tol and t[e + 1] - te < reach_s \
            and t[e + 1] < hi:
        e += 1
    return s, e


def _window(t: np.ndarray, a: float, b: float) -> np.ndarray:
    return (t >= a) & (t <= b)


def detect_manoeuvres(
    est: EstimatedState,
    side_min_deg: float = 15.0,
    side_min_down_deg: float = 6.0,
    min_hold_s: float = 20.0,
    turn_min_deg: float = 50.0,
    same_side_min_deg: float = 60.0,
    turn_rate_deg_s: float = 2.0,
    twd_window_s: float = 120.0,
    merge_s: float = 30.0,
    min_speed_kn: float = 1.5,
    loa_m: float | None = None,
    exclude: np.ndarray | None = None,
    outside_race: np.ndarray | None = None,
) -> list[Manoeuvre]:
    """The manoeuvres of an estimated track (see the module text). ``exclude``: samples
    where nothing is a manoeuvre (motoring); ``outside_race``: pre-start and post-finish
    samples, where there are no marks to round (a rounding there is a ``turn``)."""
    t = est.t_s
    n = t.size
    if n < 5:
        return []
    twa_d = detection_twa(est, twd_window_s)
    have_wind = np.isfinite(twa_d).any()
    hdg_u = np.asarray(est.hdg_unwrapped_rad, float)
    if not np.isfinite(hdg_u).any():
        return []
    twd_s = smoothed_twd(t, est.twd_rad, twd_window_s)
    spd = est.speed_mps()
    spd5 = running_mean(t, spd, 5.0)
    r = np.abs(np.nan_to_num(est.yaw_rate_rps))
    cands = sorted(set(heading_turns(t, hdg_u, turn_min_deg * _D2R))
                   | (set(_side_changes(t, twa_d, side_min_deg * _D2R, min_hold_s,
                                       side_min_down_deg * _D2R))
                      if have_wind else set()))
    # merge close candidates into clusters
    clusters: list[list[int]] = []
    for c in cands:
        if clusters and t[c] - t[clusters[-1][-1]] <= merge_s:
            clusters[-1].append(c)
        else:
            clusters.append([c])
    thr = turn_rate_deg_s * _D2R
    spans: list[tuple[int, int, list[int]]] = []
    for ci, cl in enumerate(clusters):
        s, e = cl[0], cl[-1]
        while s > 0 and r[s - 1] > thr and t[cl[0]] - t[s - 1] < 60:
            s -= 1
        while e < n - 1 and r[e + 1] > thr and t[e + 1] - t[cl[-1]] < 60:
            e += 1
        if s == e:
            s, e = max(s - 1, 0), min(e + 1, n - 1)
        lo = float(t[clusters[ci - 1][-1]]) + 10.0 if ci > 0 else -math.inf
        hi = float(t[clusters[ci + 1][0]]) - 10.0 if ci + 1 < len(clusters) else math.inf
        s, e = _extend_to_heading_levels(t, hdg_u, s, e, lo, hi)
        spans.append((s, e, cl))
    # overlapping spans are one manoeuvre
    merged: list[tuple[int, int, list[int]]] = []
    for s, e, cl in spans:
        if merged and s <= merged[-1][1]:
            ps, pe, pcl = merged[-1]
            merged[-1] = (ps, max(pe, e), pcl + cl)
        else:
            merged.append((s, e, cl))

    out: list[Manoeuvre] = []
    for k, (s, e, cl) in enumerate(merged):
        t_s, t_e = float(t[s]), float(t[e])
        prev_end = float(t[merged[k - 1][1]]) if k > 0 else -math.inf
        next_start = float(t[merged[k + 1][0]]) if k + 1 < len(merged) else math.inf
        bsel = _window(t, max(t_s - 30.0, prev_end), t_s - 1e-9)
        asel = _window(t, t_e + 1e-9, min(t_e + 30.0, next_start))
        if bsel.sum() < 2:  # a sparse log: up to a minute
            bsel = _window(t, max(t_s - 60.0, prev_end), t_s - 1e-9)
        if asel.sum() < 2:
            asel = _window(t, t_e + 1e-9, min(t_e + 60.0, next_start))
        if bsel.sum() < 1 or asel.sum() < 1:
            continue
        mid = cl[len(cl) // 2]
        if exclude is not None and bool(exclude[mid]):
            continue
        entry = float(np.nanmean(spd[bsel])) if np.isfinite(spd[bsel]).any() else math.nan
        # moving: through the water or over the ground (a stalled paddle wheel reads 0)
        moving = max(entry if math.isfinite(entry) else 0.0,
                     float(np.nanmean(est.sog_mps[bsel])) if np.isfinite(
                         est.sog_mps[bsel]).any() else 0.0)
        if not (moving >= min_speed_kn * KN):
            continue
        # angles over 15-90 s each side (a gybe near dead downwind settles slowly; the
        # 15 s next to the turn are its transient), nearer when a neighbour is close
        bsel_a = _window(t, max(t_s - 90.0, prev_end), t_s - 15.0)
        asel_a = _window(t, t_e + 15.0, min(t_e + 90.0, next_start))
        if bsel_a.sum() < 2:
            bsel_a = _window(t, max(t_s - 60.0, prev_end), t_s - 1e-9)
        if asel_a.sum() < 2:
            asel_a = _window(t, t_e + 1e-9, min(t_e + 60.0, next_start))
        hb, ha = float(np.nanmean(hdg_u[bsel_a])), float(np.nanmean(hdg_u[asel_a]))
        dpsi = ha - hb
        twa_b = circ_mean(twa_d[bsel_a]) if have_wind else math.nan
        twa_a = circ_mean(twa_d[asel_a]) if have_wind else math.nan
        notes: list[str] = []
        if have_wind and math.isfinite(twa_b):
            # the bow's path relative to the wind, unwrapped: TWA = TWD - heading
            dtwd = float(wrap_pi(circ_mean(twd_s[asel_a]) - circ_mean(twd_s[bsel_a])))
            end = twa_b - dpsi + (dtwd if math.isfinite(dtwd) else 0.0)
            if math.isfinite(twa_a):
                # the measured TWA after decides the side; the path only the winding
                end = twa_a + 2 * math.pi * round((end - twa_a) / (2 * math.pi))
            lo, hi = min(twa_b, end), max(twa_b, end)
            n_tack = int(np.floor(hi / (2 * math.pi)) - np.floor(lo / (2 * math.pi)))
            n_gybe = int(np.floor((hi - math.pi) / (2 * math.pi))
                         - np.floor((lo - math.pi) / (2 * math.pi)))
            twa_a = float(wrap_pi(end)) if not math.isfinite(twa_a) else twa_a
            pb, pa = point_of_sail(twa_b), point_of_sail(twa_a)
            includes = tuple(["tack"] * n_tack + ["gybe"] * n_gybe)
            if n_tack + n_gybe >= 2 or abs(dpsi) >= 300 * _D2R:
                kind = "turn"
            elif pb == "upwind" and pa in ("reach", "downwind"):
                kind = "mark_windward"
            elif pb in ("reach", "downwind") and pa == "upwind":
                kind = "mark_leeward"
            elif n_tack == 1:
                kind = "tack"
            elif n_gybe == 1:
                kind = "gybe"
                if abs(dpsi) < 5 * _D2R:
                    continue  # a "gybe" without a course change: wind noise near 180 deg
            elif abs(dpsi) >= same_side_min_deg * _D2R:
                kind = "turn"
            else:
                continue
            if kind.startswith("mark") and outside_race is not None and bool(outside_race[mid]):
                kind = "turn"  # no marks before the start or after the finish
                notes.append("outside the race (pre-start or post-finish): a turn, not a "
                             "mark rounding")
        else:
            includes = ()
            if abs(dpsi) < max(turn_min_deg, same_side_min_deg) * _D2R:
                continue
            kind = "turn"
            notes.append("no wind: tacks, gybes and marks cannot be told apart (pass --wind)")
        # the middle: the crossing nearest the turn's centre, else the fastest turning
        inside = np.arange(s, e + 1)
        if have_wind and kind in ("tack", "gybe"):
            target = 0.0 if kind == "tack" else math.pi
            dist = np.abs(wrap_pi(twa_d[inside] - target))
            im = int(inside[np.nanargmin(dist)]) if np.isfinite(dist).any() else mid
        else:
            im = int(inside[np.argmax(r[inside])])
        # speeds, recovery
        after_all = _window(t, t_e, t_e + 120.0)
        vmin = float(np.nanmin(spd[_window(t, t_s, t_e + 10.0)])) if np.isfinite(
            spd[_window(t, t_s, t_e + 10.0)]).any() else math.nan
        exit_sel = _window(t, t_e + 30.0, min(t_e + 90.0, next_start))
        exit_spd = float(np.nanmedian(spd[exit_sel])) if np.isfinite(
            spd[exit_sel]).any() else (float(np.nanmean(spd[asel])) if np.isfinite(
                spd[asel]).any() else math.nan)
        goal = 0.95 * (exit_spd if kind.startswith("mark") else entry)
        rec_t = math.nan
        cand = np.flatnonzero(after_all & (t < next_start) & (spd5 >= goal))
        if cand.size and math.isfinite(goal):
            rec_t = float(t[cand[0]] - t_s)
        # distance lost: the one definition (sim.losses)
        i0 = s
        t1 = t_s + rec_t if math.isfinite(rec_t) else min(t_e + 60.0, next_start)
        t1 = max(t1, t_e + 10.0)
        i1 = int(min(np.searchsorted(t, t1), n - 1))
        twd_b = float(circ_mean(twd_s[bsel])) if have_wind else math.nan
        lost = {"distance_lost_m": math.nan, "distance_lost_boat_lengths": math.nan,
                "time_lost_s": math.nan}
        ref = "course"
        loa = loa_m if loa_m and loa_m > 0 else math.nan

        if i1 > i0:
            if kind.startswith("mark") and have_wind:
                rec_sel = _window(t, t1, t1 + 30.0) & (t < next_start)
                if rec_sel.sum() < 2:
                    rec_sel = asel
                twd_a = float(circ_mean(twd_s[asel]))
                a = _dl(est, i0, im, twd_b, twa_b, bsel, loa)
                b = _dl(est, im, i1, twd_a, twa_a, rec_sel, loa)
                lost = {"distance_lost_m": a["distance_lost_m"] + b["distance_lost_m"],
                        "time_lost_s": math.nan,
                        "distance_lost_boat_lengths": (a["distance_lost_m"]
                                                       + b["distance_lost_m"]) / loa}
                ref = "wind axis in, wind axis out"
            else:
                res = _dl(est, i0, i1, twd_b, twa_b, bsel, loa)
                lost = {"distance_lost_m": res["distance_lost_m"],
                        "distance_lost_boat_lengths": res["distance_lost_m"] / loa,
                        "time_lost_s": res["time_lost_s"]}
                twa_abs = abs(twa_b) if math.isfinite(twa_b) else math.pi / 2
                from yachtsim.sim.losses import REACH_LIMIT_RAD

                ref = "wind axis" if (twa_abs < REACH_LIMIT_RAD
                                      or twa_abs > math.pi - REACH_LIMIT_RAD) else "course"
        if not math.isfinite(rec_t):
            notes.append("speed not back to 95 % within 120 s (or before the next manoeuvre)")
        wsel = _window(t, t_s - 30.0, t_e + 30.0)
        tws = float(np.nanmedian(est.tws_mps[wsel])) / KN if np.isfinite(
            est.tws_mps[wsel]).any() else math.nan
        out.append(Manoeuvre(
            kind=kind, t_s=float(t[im]), t_start_s=t_s, t_end_s=t_e, duration_s=t_e - t_s,
            hdg_before_deg=math.degrees(hb) % 360.0, hdg_after_deg=math.degrees(ha) % 360.0,
            heading_change_deg=math.degrees(dpsi),
            twa_before_deg=math.degrees(twa_b), twa_after_deg=math.degrees(twa_a),
            tws_kn=tws, twd_deg=math.degrees(twd_b) % 360.0 if math.isfinite(twd_b) else math.nan,
            entry_speed_kn=entry / KN, min_speed_kn=vmin / KN, exit_speed_kn=exit_spd / KN,
            time_to_recover_s=rec_t, reference=ref, includes=includes, notes=tuple(notes),
            distance_lost_m=lost["distance_lost_m"],
            distance_lost_boat_lengths=lost["distance_lost_boat_lengths"],
            time_lost_s=lost["time_lost_s"],
        ))
    return out


def _dl(est: EstimatedState, j0: int, j1: int, twd: float, twa: float, sel: np.ndarray,
        loa: float) -> dict[str, float]:
    """`sim.losses.distance_lost` from sample j0 to j1 against the VMG over ``sel`` along the
    reference direction of (TWD, TWA, the course over ``sel``)."""
    from yachtsim.sim.losses import distance_lost, reference_direction

    vn, ve = est.vn_mps, est.ve_mps
    crs = math.atan2(float(np.nanmean(ve[sel])), float(np.nanmean(vn[sel])))
    twd_ok = twd if math.isfinite(twd) else crs
    twa_ok = twa if math.isfinite(twa) else math.pi / 2
    d = float(reference_direction(twd_ok, twa_ok, crs))
    rate = float(np.nanmean(vn[sel] * math.cos(d) + ve[sel] * math.sin(d)))
    res = distance_lost(est.north_m, est.east_m, est.t_s, j0, j1, d, rate,
                        loa if math.isfinite(loa) else 1.0)
    return {k: float(v) for k, v in res.items()}


def count_kinds(mans: list[Manoeuvre]) -> dict[str, int]:
    return {k: sum(m.kind == k for m in mans) for k in KINDS}
