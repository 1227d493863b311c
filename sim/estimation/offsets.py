"""Per-channel clock offsets of a recorded log, found by cross-correlation across manoeuvres.

Instrument systems stamp each channel when it reaches the logger; a wind instrument on its
own bus, a compass behind a multiplexer or a second logger can run tens of seconds off the
GPS. Manoeuvres show it: in a tack the course over ground (GPS clock) swings by ~90 deg while
the apparent wind angle swings the other way and the heel flips. With ``r(t)`` the turn rate
of the GPS course and ``s(t)`` the matching signal of a channel (below), the lag L that
maximises the normalised cross-correlation

    C(L) = sum_t r(t) s(t - L) / sqrt(sum r^2 sum s^2)

over windows around the turns is the channel's offset: what it logged at ``t`` happened at
``t + L`` on the GPS clock, so L is ADDED to its time stamps (`logs.imports.apply_time_offsets`;
``--time-offset wind=L``). Signals, on a regular ``step_s`` grid (gaps longer than 30 s left
out), the GPS course rate as the reference:

| channel | s(t) | reference r(t) |
|---|---|---|
| wind (AWA, else TWA) | -d(AWA)/dt (AWA = TWD - heading, so it turns against the bow) | d(COG)/dt |
| heading (compass) | d(HDG)/dt | d(COG)/dt |
| speed (log) | d(STW)/dt | d(SOG)/dt |
| heel | abs(d(heel)/dt) (it flips in a tack and in a gybe) | abs(d(COG)/dt) |

The lag is searched within +-``max_lag_s``, refined between grid points by a parabola through
the peak. Its uncertainty comes from the manoeuvres themselves: the same peak search in
each turn window alone gives one lag per turn; sigma = 1.4826 x the median absolute
deviation of those lags about the global one / sqrt(n) (robust: a turn at walking pace can
give any lag; n >= 3); with two turns the sigma is their spread (at least one grid step); with
one no sigma is claimed and the offset is not called significant. Turns slower than
`MIN_TURN_SPEED_MPS` (median SOG around the turn) are not used: drifting boats turn
without manoeuvring. An offset is *significant* when it is more than
2 sigma and more than `MIN_OFFSET_S` from zero and the peak correlation is above
`MIN_CORRELATION` (`MIN_CORRELATION_TWO_TURNS` with only two turns).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from yachtsim.logs.imports.track import Track
from yachtsim.sim.estimation.manoeuvres import heading_turns

MIN_CORRELATION = 0.3
MIN_CORRELATION_TWO_TURNS = 0.6
MIN_OFFSET_S = 2.0
MAX_GRID_GAP_S = 30.0
MIN_TURN_SPEED_MPS = 1.0


@dataclass(frozen=True)
class TimeOffset:
    channel: str  # an offset name of `logs.imports.offset_channels`
    offset_s: float  # seconds to ADD to the channel's time stamps (NaN: not estimable)
    sigma_s: float  # NaN with fewer than 3 turns
    turns: int
    correlation: float  # normalised peak
    per_turn_s: tuple[float, ...]
    significant: bool
    note: str = ""

    def to_dict(self) -> dict:
        d = asdict(self)
        d["per_turn_s"] = list(self.per_turn_s)
        return d


def _grid_signal(t: np.ndarray, v: np.ndarray, g: np.ndarray, angle: bool) -> np.ndarray:
    fin = np.flatnonzero(np.isfinite(v))
    if fin.size < 2:
        return np.full(g.size, np.nan)
    tt = t[fin]
    vv = np.unwrap(v[fin]) if angle else v[fin]
    out = np.interp(g, tt, vv, left=np.nan, right=np.nan)
    k = np.clip(np.searchsorted(tt, g, side="right"), 1, tt.size - 1)
    out[(tt[k] - tt[k - 1]) > MAX_GRID_GAP_S] = np.nan
    return out


def _rate(x: np.ndarray, step_s: float) -> np.ndarray:
    out = np.full(x.size, np.nan)
    if x.size >= 3:
        out[1:-1] = (x[2:] - x[:-2]) / (2 * step_s)
    return out


def _window_sums(r: np.ndarray, s: np.ndarray, a: int, b: int, max_lag: int
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For L in -max_lag..max_lag over reference samples a..b: sum r(t) s(t - L), sum r^2,
    sum s^2 and the count of samples where both are finite."""
    nl = 2 * max_lag + 1
    num, rr, ss, cnt = np.zeros(nl), np.zeros(nl), np.zeros(nl), np.zeros(nl)
    ra = r[a:b]
    for k, lag in enumerate(range(-max_lag, max_lag + 1)):
        lo, hi = a - lag, b - lag
        if lo < 0 or hi > s.size:
            continue
        sb = s[lo:hi]
        ok = np.isfinite(sb) & np.isfinite(ra) & (ra != 0.0)
        if not ok.any():
            continue
        x, y = ra[ok], sb[ok]
        num[k], rr[k], ss[k], cnt[k] = float(x @ y), float(x @ x), float(y @ y), ok.sum()
    return num, rr, ss, cnt


def _corr(num, rr, ss, cnt) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        c = num / np.sqrt(rr * ss)
    return np.where((cnt >= 10) & (rr > 0) & (ss > 0), c, np.nan)


def _peak(lags: np.ndarray, c: np.ndarray) -> tuple[float, float]:
    if not np.isfinite(c).any():
        return math.nan, math.nan
    k = int(np.nanargmax(c))
    lag = float(lags[k])
    if 0 < k < c.size - 1 and np.isfinite(c[k - 1]) and np.isfinite(c[k + 1]):
        den = c[k - 1] - 2 * c[k] + c[k + 1]
        if den < 0:
            lag += 0.5 * (c[k - 1] - c[k + 1]) / den
    return lag, float(c[k])


def _course(track: Track) -> np.ndarray:
    """GPS course over ground (rad): logged COG, else from the positions."""
    if track.has("cog_rad"):
        return track.cog_rad
    from yachtsim.sim.estimation.kalman import to_local_ned

    n, e, _ = to_local_ned(track.lat_deg, track.lon_deg)
    fin = np.isfinite(n) & np.isfinite(e)
    out = np.full(track.t_s.size, np.nan)
    if fin.sum() >= 3:
        t = track.t_s[fin]
        vn, ve = np.gradient(n[fin], t), np.gradient(e[fin], t)
        out[fin] = np.where(np.hypot(vn, ve) > 0.5, np.arctan2(ve, vn), np.nan)
    return out


def detect_time_offsets(track: Track, max_lag_s: float = 120.0, step_s: float = 1.0,
                        min_turn_deg: float = 50.0) -> list[TimeOffset]:
    """Clock offsets of the wind, compass, log and heel channels against the GPS (see the
    module text). Channels the log lacks are left out; too few turns give NaN offsets."""
    t = np.asarray(track.t_s, float)
    out: list[TimeOffset] = []
    if t.size < 10 or t[-1] - t[0] < 4 * max_lag_s:
        return out
    g = np.arange(t[0], t[-1] + 1e-9, step_s)
    course = _grid_signal(t, _course(track), g, angle=True)
    if np.isfinite(course).sum() < 10:
        return out
    # smooth the course a little (5 s) so that GPS noise does not dominate the rate
    w = max(1, int(round(5.0 / step_s)))
    if w > 1:
        ker = np.ones(w) / w
        fin = np.isfinite(course)
        cs = np.convolve(np.where(fin, course, 0.0), ker, mode="same")
        cn = np.convolve(fin.astype(float), ker, mode="same")
        course = np.where(cn > 0.5, cs / np.maximum(cn, 1e-9), np.nan)
    turns = heading_turns(g, course, math.radians(min_turn_deg), span_s=60.0)
    sog = _grid_signal(t, track.sog_mps, g, False) if track.has("sog_mps") else None
    if sog is not None:
        h = int(round(30.0 / step_s))
        turns = [i for i in turns if np.isfinite(sog[max(0, i - h): i + h + 1]).any()
                 and np.nanmedian(sog[max(0, i - h): i + h + 1]) >= MIN_TURN_SPEED_MPS]
    r_course = _rate(course, step_s)
    max_lag = int(round(max_lag_s / step_s))
    half_w = int(round(60.0 / step_s))
    windows = [(max(0, i - half_w), min(g.size, i + half_w + 1)) for i in turns]

    specs: list[tuple[str, np.ndarray, np.ndarray]] = []
    if track.has("awa_rad") or track.has("twa_rad"):
        a = track.awa_rad if track.has("awa_rad") else track.twa_rad
        specs.append(("wind", r_course, -_rate(_grid_signal(t, a, g, True), step_s)))
    if track.has("hdg_rad"):
        specs.append(("heading", r_course, _rate(_grid_signal(t, track.hdg_rad, g, True),
                                                 step_s)))
    if track.has("stw_mps") and track.has("sog_mps"):
        specs.append(("speed", _rate(_grid_signal(t, track.sog_mps, g, False), step_s),
                      _rate(_grid_signal(t, track.stw_mps, g, False), step_s)))
    if track.has("heel_rad"):
        specs.append(("heel", np.abs(r_course),
                      np.abs(_rate(_grid_signal(t, track.heel_rad, g, False), step_s))))
    for name, ref, sig in specs:
        if not turns:
            out.append(TimeOffset(name, math.nan, math.nan, 0, math.nan, (), False,
                                  "no turns of the GPS course in the log: not estimable"))
            continue
        lags = np.arange(-max_lag, max_lag + 1)
        sums = [_window_sums(ref, sig, a, b, max_lag) for a, b in windows]
        total = [np.sum([w[q] for w in sums], axis=0) for q in range(4)]
        lag, peak = _peak(lags, _corr(*total))
        per: list[float] = []
        for w in sums:
            lg, pk = _peak(lags, _corr(*w))
            if math.isfinite(lg) and pk > MIN_CORRELATION:
                per.append(lg * step_s)
        off = lag * step_s
        n = len(per)
        sigma = math.nan
        if n >= 3 and math.isfinite(off):
            mad = float(np.median(np.abs(np.asarray(per) - off)))
            sigma = max(1.4826 * mad / math.sqrt(n), 0.5 * step_s / math.sqrt(n))
        elif n == 2 and math.isfinite(off):
            # two turns: their spread is the uncertainty (no robust scatter from two values)
            sigma = max(abs(per[0] - per[1]), float(np.max(np.abs(np.asarray(per) - off))),
                        step_s)
        min_c = MIN_CORRELATION if n >= 3 else MIN_CORRELATION_TWO_TURNS
        sig_ok = (math.isfinite(off) and math.isfinite(sigma) and peak > min_c
                  and abs(off) > max(2 * sigma, MIN_OFFSET_S))
        note = ""
        if n < 2:
            note = f"only {n} clear turn: no uncertainty, not applied automatically"
        elif n == 2:
            note = "two clear turns: the uncertainty is their spread"
        elif abs(abs(off) - max_lag_s) < 2 * step_s:
            note = f"the peak is at the edge of the search (+-{max_lag_s:g} s)"
            sig_ok = False
        out.append(TimeOffset(name, off, sigma, n, peak, tuple(round(x, 2) for x in per),
                              bool(sig_ok), note))
    return out


def twd_scatter_deg(t_s: np.ndarray, twd_rad: np.ndarray, window_s: float = 300.0,
                    exclude: np.ndarray | None = None) -> tuple[float, float]:
    """(median, 90th percentile) of |TWD - its circular running mean over ``window_s``| in
    degrees, over the samples not in ``exclude``: how much the estimated wind direction jumps
    (a clock offset between wind and heading makes it jump at every manoeuvre)."""
    from yachtsim.sim.estimation.manoeuvres import smoothed_twd

    t = np.asarray(t_s, float)
    twd = np.asarray(twd_rad, float)
    mean = smoothed_twd(t, twd, window_s)
    d = np.degrees(np.abs(np.angle(np.exp(1j * (twd - mean)))))
    ok = np.isfinite(d)
    if exclude is not None:
        ok &= ~exclude
    if not ok.any():
        return math.nan, math.nan
    return float(np.median(d[ok])), float(np.percentile(d[ok], 90))
