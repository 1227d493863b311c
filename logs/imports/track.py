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
}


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
    t = t[ok]
    cols = {c: v[ok] for c, v in cols.items()}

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
