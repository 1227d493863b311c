"""Plain-array record of an imported log (`Track`) and what the import met (`ImportReport`).

Every importer (NMEA 0183, CSV with a column mapping, GPX, our own MCAP) produces rows of
(UTC time, channel values) and hands them to `build_track`, which sorts, merges duplicate
timestamps, finds gaps and measures per-channel rates. Nothing here raises on bad data:
every problem is counted in the report.

Units inside the `Track` are SI and radians (the project convention); latitude and
longitude stay in degrees (geographic coordinates, WGS-84). Missing values are NaN.
Angles follow docs/conventions.md: AWA/TWA positive = wind from starboard, heel positive =
starboard side down, pitch positive = bow up, rudder positive = bow turns to starboard.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

KN = 1852.0 / 3600.0  # m/s per knot

#: channel name -> (unit in the Track, meaning). The order is the order of `Track` fields.
CHANNELS: dict[str, tuple[str, str]] = {
    "lat_deg": ("deg", "latitude, WGS-84, north positive"),
    "lon_deg": ("deg", "longitude, WGS-84, east positive"),
    "sog_mps": ("m/s", "speed over ground"),
    "cog_rad": ("rad", "course over ground, true, clockwise from north, [0, 2 pi)"),
    "hdg_rad": ("rad", "heading, true, clockwise from north, [0, 2 pi)"),
    "stw_mps": ("m/s", "boat speed through the water (log)"),
    "awa_rad": ("rad", "apparent wind angle, (-pi, pi], + = wind from starboard"),
    "aws_mps": ("m/s", "apparent wind speed"),
    "twa_rad": ("rad", "true wind angle as logged, (-pi, pi], + = wind from starboard"),
    "tws_mps": ("m/s", "true wind speed as logged"),
    "twd_rad": ("rad", "true wind direction as logged (from), clockwise from north"),
    "heel_rad": ("rad", "heel (roll), + = starboard side down"),
    "pitch_rad": ("rad", "pitch (trim), + = bow up"),
    "rudder_rad": ("rad", "rudder angle, + = bow turns to starboard"),
    "engine_rpm": ("1/min", "engine (or shaft) speed; > 0 means the engine is running"),
}
ANGLE_CHANNELS_2PI = ("cog_rad", "hdg_rad", "twd_rad")
ANGLE_CHANNELS_PI = ("awa_rad", "twa_rad", "heel_rad", "pitch_rad", "rudder_rad")


def wrap_pi(a: np.ndarray | float) -> np.ndarray:
    """Wrap angles into (-pi, pi]."""
    a = np.asarray(a, dtype=float)
    w = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def wrap_2pi(a: np.ndarray | float) -> np.ndarray:
    """Wrap angles into [0, 2 pi)."""
    return np.mod(np.asarray(a, dtype=float), 2.0 * np.pi)


@dataclass(frozen=True)
class Track:
    """One boat's recorded log as plain numpy arrays, all of length ``len(t_s)``.

    ``t_s`` is seconds from ``epoch_s`` (POSIX seconds, UTC, of the first sample), strictly
    increasing after import. See `CHANNELS` for the units and signs of the other arrays.
    """

    t_s: np.ndarray
    epoch_s: float
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    sog_mps: np.ndarray
    cog_rad: np.ndarray
    hdg_rad: np.ndarray
    stw_mps: np.ndarray
    awa_rad: np.ndarray
    aws_mps: np.ndarray
    twa_rad: np.ndarray
    tws_mps: np.ndarray
    twd_rad: np.ndarray
    heel_rad: np.ndarray
    pitch_rad: np.ndarray
    rudder_rad: np.ndarray
    name: str = ""
    engine_rpm: np.ndarray | None = None  # optional: NaN-filled when not given

    def __post_init__(self) -> None:
        if self.engine_rpm is None:
            object.__setattr__(self, "engine_rpm", np.full(np.shape(self.t_s), np.nan))

    def __len__(self) -> int:
        return int(self.t_s.size)

    def has(self, channel: str) -> bool:
        """True if the channel has at least one finite value."""
        return bool(np.isfinite(getattr(self, channel)).any())

    def channels_present(self) -> list[str]:
        return [c for c in CHANNELS if self.has(c)]

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1] - self.t_s[0]) if len(self) else 0.0

    def slice(self, mask: np.ndarray) -> Track:
        """A new Track with the rows where ``mask`` is true (``t_s`` re-based to its first row)."""
        idx = np.flatnonzero(mask)
        if idx.size == 0:
            return empty_track(self.name)
        t0 = float(self.t_s[idx[0]])
        kw: dict[str, Any] = {c: getattr(self, c)[idx] for c in CHANNELS}
        return Track(t_s=self.t_s[idx] - t0, epoch_s=self.epoch_s + t0, name=self.name, **kw)

    def as_dict(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def empty_track(name: str = "") -> Track:
    z = np.zeros(0)
    return Track(t_s=z, epoch_s=0.0, name=name, **{c: z.copy() for c in CHANNELS})


@dataclass
class ImportReport:
    """What an import met. ``skipped`` counts lines/rows/sentences dropped, by reason."""

    source: str
    format: str
    samples: int = 0
    lines: int = 0
    skipped: Counter = field(default_factory=Counter)
    empty_fields: Counter = field(default_factory=Counter)
    invalid_fields: Counter = field(default_factory=Counter)
    duplicates: int = 0
    unsorted: int = 0
    gaps: list[tuple[float, float]] = field(default_factory=list)  # (t_s at gap start, length s)
    gap_threshold_s: float = 0.0
    rates_hz: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "source": self.source,
            "format": self.format,
            "samples": self.samples,
            "lines": self.lines,
            "skipped": dict(sorted(self.skipped.items())),
            "empty_fields": dict(sorted(self.empty_fields.items())),
            "invalid_fields": dict(sorted(self.invalid_fields.items())),
            "duplicates": self.duplicates,
            "unsorted": self.unsorted,
            "gaps": {
                "threshold_s": self.gap_threshold_s,
                "count": len(self.gaps),
                "total_s": float(sum(g[1] for g in self.gaps)),
                "longest_s": float(max((g[1] for g in self.gaps), default=0.0)),
                "first": [{"t_s": a, "length_s": b} for a, b in self.gaps[:10]],
            },
            "rates_hz": dict(self.rates_hz),
            "warnings": list(self.warnings),
        }


# Plausible ranges of each channel (SI). Values outside are set to NaN and counted.
_LIMITS: dict[str, tuple[float, float]] = {
    "lat_deg": (-90.0, 90.0),
    "lon_deg": (-180.0, 180.0),
    "sog_mps": (0.0, 40.0),
    "stw_mps": (0.0, 40.0),
    "aws_mps": (0.0, 80.0),
    "tws_mps": (0.0, 80.0),
    "heel_rad": (-np.pi / 2, np.pi / 2),
    "pitch_rad": (-np.pi / 4, np.pi / 4),
    "rudder_rad": (-np.pi / 2, np.pi / 2),
    "engine_rpm": (0.0, 20000.0),
}

#: UTC times outside these (POSIX s: 1980-01-06, the GPS epoch, to 2100-01-01) are not
#: instrument times (a year 1 or 9999 is a broken clock or a mutated file): the row is skipped
TIME_RANGE_S = (315964800.0, 4102444800.0)
TIME_RANGE_TEXT = "1980-01-06 to 2100-01-01 UTC"


def _iso(epoch_s: float) -> str:
    from datetime import UTC, datetime

    return datetime.fromtimestamp(float(epoch_s), tz=UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def clock_step_tolerance_s(t_file_order: np.ndarray) -> float:
    """How far back a time may go (file order) and still be jitter, not a clock step:
    max(5 s, 3 x the median interval)."""
    d = np.diff(t_file_order)
    d = d[np.isfinite(d) & (d > 0)]
    return max(5.0, 3.0 * float(np.median(d))) if d.size else 5.0


def _clock_steps(t: np.ndarray, cols: dict[str, np.ndarray], report: ImportReport
                 ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    tol = clock_step_tolerance_s(t)
    d = np.diff(t)
    med = float(np.median(d[d > 0])) if (d > 0).any() else 1.0
    t = t.copy()
    drop = np.zeros(t.size, dtype=bool)
    n_warn = 0
    spd = cols["sog_mps"]
    v = float(np.nanmedian(spd)) if np.isfinite(spd).any() else 5.0
    latest, prev = float(t[0]), 0  # latest kept time and its row
    i = 1
    while i < t.size:
        if t[i] >= latest - tol:
            if t[i] > latest:
                latest = float(t[i])
            prev = i
            i += 1
            continue
        step = latest - t[i]
        # did the boat jump? distance from the last kept fix to this one against a speed
        jump_m = _fix_distance_m(cols, prev, i)
        continuous = np.isfinite(jump_m) and jump_m < max(50.0, 3.0 * max(v, 1.0) * med)
        if continuous:
            t[i:] += step + med
            what = f"the {t.size - i} rows from it on moved {step + med:.0f} s later (the " \
                   "positions run on without a jump)"
            nxt = i
        else:
            j = i
            while j < t.size and t[j] <= latest:
                drop[j] = True
                j += 1
            what = f"{j - i} rows overlapping earlier times dropped"
            report.skipped["clock step back (rows overlapping earlier times)"] += j - i
            nxt = j
        if n_warn < 5:
            report.warnings.append(
                f"after {_iso(latest)} the time steps back {step:.0f} s (a clock step, not "
                f"jitter of up to {tol:.0f} s): {what}")
        n_warn += 1
        i = nxt
    if n_warn > 5:
        report.warnings.append(f"{n_warn - 5} more clock steps back")
    if drop.any():
        t = t[~drop]
        cols = {c: v[~drop] for c, v in cols.items()}
    return t, cols


def _fix_distance_m(cols: dict[str, np.ndarray], a: int, b: int) -> float:
    """Great-circle distance between rows a and b (equirectangular; NaN without fixes)."""
    la, lo = cols["lat_deg"], cols["lon_deg"]
    if not all(np.isfinite(x) for x in (la[a], la[b], lo[a], lo[b])):
        return float("nan")
    dn = (la[b] - la[a]) * 111_195.0
    de = (lo[b] - lo[a]) * 111_195.0 * np.cos(np.radians(0.5 * (la[a] + la[b])))
    return float(np.hypot(dn, de))


def build_track(
    epoch_times_s: np.ndarray | list[float],
    columns: dict[str, np.ndarray | list[float]],
    report: ImportReport,
    name: str = "",
) -> Track:
    """Sort, merge duplicate timestamps, check ranges, find gaps and rates; fill ``report``.

    ``epoch_times_s`` are POSIX seconds (UTC) per row; ``columns`` maps channel names of
    `CHANNELS` to per-row values (NaN = missing). Rows with a non-finite time are dropped
    (counted as ``skipped["no valid time"]``). Duplicate timestamps are merged: for each
    channel the first finite value wins.
    """
    t = np.asarray(epoch_times_s, dtype=float)
    n = t.size
    cols = {c: np.full(n, np.nan) for c in CHANNELS}
    for c, v in columns.items():
        if c not in CHANNELS:
            raise KeyError(f"unknown channel {c!r}")
        arr = np.asarray(v, dtype=float)
        if arr.size != n:
            raise ValueError(f"channel {c}: {arr.size} values for {n} times")
        cols[c] = arr.copy()

    ok = np.isfinite(t)
    if (~ok).any():
        report.skipped["no valid time"] += int((~ok).sum())
    inr = ok & (t >= TIME_RANGE_S[0]) & (t < TIME_RANGE_S[1])
    if (ok & ~inr).any():
        report.skipped[f"time outside {TIME_RANGE_TEXT}"] += int((ok & ~inr).sum())
    t = t[inr]
    cols = {c: v[inr] for c, v in cols.items()}

    # clock steps: in file order, a time more than the jitter tolerance before the latest
    # time seen is a clock that stepped back (a GPS re-sync, a logger's clock set, two logs
    # joined). Sorting would interleave two stretches of the track (hundreds of knots between
    # neighbours). When the positions run on across the step without a jump, the clock
    # stepped and the boat did not: the rows from the step on are moved later by the step
    # (plus one sampling interval). Otherwise the rows up to where the time passes the latest
    # one again overlap earlier data and are dropped. Either way with a warning.
    if t.size > 1:
        t, cols = _clock_steps(t, cols, report)

    # range checks
    for c, (lo, hi) in _LIMITS.items():
        v = cols[c]
        bad = np.isfinite(v) & ((v < lo) | (v > hi))
        if bad.any():
            report.invalid_fields[f"{c} out of range [{lo:g}, {hi:g}]"] += int(bad.sum())
            v[bad] = np.nan
    for c in ANGLE_CHANNELS_2PI:
        cols[c] = wrap_2pi(cols[c])
    for c in ANGLE_CHANNELS_PI:
        cols[c] = wrap_pi(cols[c])
    # lat/lon must come in pairs
    pair_bad = np.isfinite(cols["lat_deg"]) != np.isfinite(cols["lon_deg"])
    cols["lat_deg"][pair_bad] = np.nan
    cols["lon_deg"][pair_bad] = np.nan

    # unsorted: rows whose time is earlier than the row before them
    if t.size > 1:
        report.unsorted = int((np.diff(t) < 0).sum())
    order = np.argsort(t, kind="stable")
    t = t[order]
    cols = {c: v[order] for c, v in cols.items()}

    # merge duplicates (first finite value per channel wins)
    if t.size:
        new_group = np.concatenate([[True], np.diff(t) > 0])
        gid = np.cumsum(new_group) - 1
        ng = int(gid[-1]) + 1
        report.duplicates = int(t.size - ng)
        if report.duplicates:
            merged = {}
            for c, v in cols.items():
                out = np.full(ng, np.nan)
                fin = np.isfinite(v)
                # reversed assignment so that the first finite value per group is kept
                idx = np.flatnonzero(fin)[::-1]
                out[gid[idx]] = v[idx]
                merged[c] = out
            cols = merged
            t = t[new_group]

    # rows with nothing in them at all are not samples
    if t.size:
        anyv = np.zeros(t.size, dtype=bool)
        for v in cols.values():
            anyv |= np.isfinite(v)
        if (~anyv).any():
            report.skipped["row without any usable value"] += int((~anyv).sum())
            t = t[anyv]
            cols = {c: v[anyv] for c, v in cols.items()}

    if t.size == 0:
        report.samples = 0
        report.warnings.append("no usable samples")
        return empty_track(name)

    epoch = float(t[0])
    ts = t - epoch
    report.samples = int(ts.size)
    if ts.size > 1:
        dt = np.diff(ts)
        med = float(np.median(dt))
        thr = max(5.0 * med, 10.0)
        report.gap_threshold_s = thr
        gi = np.flatnonzero(dt > thr)
        report.gaps = [(float(ts[i]), float(dt[i])) for i in gi]
    for c, v in cols.items():
        fin = np.flatnonzero(np.isfinite(v))
        if fin.size > 1:
            d = np.diff(ts[fin])
            md = float(np.median(d))
            report.rates_hz[c] = 1.0 / md if md > 0 else float("inf")
        elif fin.size == 1:
            report.rates_hz[c] = 0.0
    return Track(t_s=ts, epoch_s=epoch, name=name, **cols)


# ------------------------------------------------------------------ per-channel clock offsets
#: channel groups that share one instrument clock (``--time-offset GROUP=S``); single channels
#: are named by their mapping keys (``awa``, ``hdg``, ...)
OFFSET_GROUPS: dict[str, tuple[str, ...]] = {
    "wind": ("awa_rad", "aws_mps", "twa_rad", "tws_mps", "twd_rad"),
    "heading": ("hdg_rad",),
    "speed": ("stw_mps",),
    "heel": ("heel_rad", "pitch_rad"),
    "rudder": ("rudder_rad",),
    "gps": ("lat_deg", "lon_deg", "sog_mps", "cog_rad"),
    "engine": ("engine_rpm",),
}
_SHORT = {c.rsplit("_", 1)[0]: c for c in CHANNELS}


def offset_channels(name: str) -> tuple[str, ...]:
    """The Track channels of an offset name: a group of `OFFSET_GROUPS`, a mapping key
    (``awa``, ``stw``, ...) or a channel name (``awa_rad``). KeyError when unknown."""
    n = name.strip().lower()
    if n in OFFSET_GROUPS:
        return OFFSET_GROUPS[n]
    if n in _SHORT:
        return (_SHORT[n],)
    if n in CHANNELS:
        return (n,)
    raise KeyError(n)


def offset_names() -> list[str]:
    return [*OFFSET_GROUPS, *_SHORT]


def apply_time_offsets(track: Track, offsets: dict[str, float],
                       max_gap_s: float = 60.0) -> Track:
    """The track with channels moved in time: ``offsets`` maps an offset name (see
    `offset_channels`) to seconds ADDED to that channel's logged times (+37 = the channel's
    clock runs 37 s early: what it logged at t happened at t + 37 on the track's clock).

    Each moved channel is re-sampled onto the track's own times by linear interpolation
    (angles through their unwrapped form) between its logged values no more than
    ``max_gap_s`` apart; outside that, NaN.
    """
    if not offsets:
        return track
    cols = {c: getattr(track, c).copy() for c in CHANNELS}
    t = track.t_s
    for name, off in offsets.items():
        if not np.isfinite(off):
            raise ValueError(f"time offset of {name}: {off} is not a number of seconds")
        if off == 0.0:
            continue
        for ch in offset_channels(name):
            v = getattr(track, ch)
            fin = np.flatnonzero(np.isfinite(v))
            if fin.size < 2:
                cols[ch] = np.full(t.size, np.nan) if fin.size == 0 else cols[ch]
                continue
            ts = t[fin] + off
            angle = ch in ANGLE_CHANNELS_2PI or ch in ANGLE_CHANNELS_PI
            vv = np.unwrap(v[fin]) if angle else v[fin]
            out = np.interp(t, ts, vv, left=np.nan, right=np.nan)
            # no interpolation across a gap of the channel itself
            k = np.clip(np.searchsorted(ts, t, side="right"), 1, ts.size - 1)
            gap = (ts[k] - ts[k - 1]) > max_gap_s
            exact = np.isclose(ts[np.clip(k - 1, 0, ts.size - 1)], t, atol=1e-9) | np.isclose(
                ts[k], t, atol=1e-9)
            out[gap & ~exact] = np.nan
            if ch in ANGLE_CHANNELS_2PI:
                out = wrap_2pi(out)
            elif angle:
                out = wrap_pi(out)
            cols[ch] = out
    return Track(t_s=t, epoch_s=track.epoch_s, name=track.name, **cols)
