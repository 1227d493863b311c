"""NMEA 0183 import (pynmea2 for framing, checksums and field splitting).

Sentences read: RMC, GGA, GLL, VTG, VHW, HDG, HDM, HDT, MWV (relative and true), MWD, VWR,
VWT, MDA (its true wind direction and speed), VPW, XDR (heel/roll, pitch/trim, rudder, engine
tachometer), RSA, RPM (engine), ZDA. Everything else (AIS, GSV, ...) is counted in
``report.skipped`` by type; bad checksums and malformed lines likewise.

Time: only RMC, GGA, GLL and ZDA carry a time. Each new time opens a sample; the sentences
that follow are attributed to it until the next time. Several readings of one channel within
one sample are averaged (circular mean for angles). The date comes from RMC/ZDA, or from
``date`` (``--date``) when the log has none or it is wrong (a GPS week-number rollover puts
RMC dates 1024 weeks back); a log with neither is refused (`ImportSetupError`): its times
would be on 1970-01-01. Time of day going back by more than 12 h is a day
rollover; smaller steps back are unsorted samples (sorted and reported by `build_track`).

NMEA sign conventions mapped to ours: wind angles 0-360 clockwise from the bow become
(-180, 180] with + = from starboard; VWR/VWT "L" = from port (negative); XDR roll + =
starboard down (= our heel); XDR pitch + = bow up; RSA rudder "-" = turn to port.
Magnetic headings are made true with the HDG variation (or else the RMC variation); when no
variation is known the magnetic value is kept and counted in ``invalid_fields``.
"""

from __future__ import annotations

import calendar
import math
import re
from collections import defaultdict
from pathlib import Path

import numpy as np
from yachtsim.logs.imports.track import KN, ImportReport, Track, build_track

_D2R = math.pi / 180.0
_SPEED_UNIT = {"N": KN, "M": 1.0, "K": 1000.0 / 3600.0, "S": 1609.344 / 3600.0}
_ANGLE_CH = {"cog_rad", "hdg_rad", "awa_rad", "twa_rad", "twd_rad"}
_SENTENCE_RE = re.compile(r"[$!][A-Z0-9]{4,6},")
_TACHO_NAMES = ("ENGINE", "ENG", "RPM", "TACHO", "TACH", "ENGINE#0", "ENGINE0", "ENGINE1",
                "ENGINE#1", "MAINENGINE", "PORTENGINE", "STBDENGINE")
_XDR_NAMES = {
    "HEEL": "heel_rad",
    "ROLL": "heel_rad",
    "PTCH": "pitch_rad",
    "PITCH": "pitch_rad",
    "TRIM": "pitch_rad",
    "RUDDER": "rudder_rad",
    "RUDD": "rudder_rad",
}


def _f(s: str) -> float:
    """Float of an NMEA field; '' -> NaN; garbage raises ValueError."""
    s = s.strip()
    if not s:
        return math.nan
    return float(s)


def _true_or_magnetic(true_field: str, magnetic_field: str, variation_deg: float) -> float:
    """A true bearing (deg) from its field, else from the magnetic one plus the variation."""
    t = _f(true_field)
    if math.isnan(t) and math.isfinite(variation_deg):
        return _f(magnetic_field) + variation_deg  # NaN when the magnetic field is empty too
    return t


def _latlon(v: str, hemi: str, is_lat: bool) -> float:
    if not v.strip():
        return math.nan
    x = float(v)
    deg = math.floor(x / 100.0)
    val = deg + (x - 100.0 * deg) / 60.0
    if hemi in ("S", "W"):
        val = -val
    elif hemi not in ("N", "E"):
        raise ValueError("bad hemisphere")
    if (is_lat and abs(val) > 90) or (not is_lat and abs(val) > 180):
        raise ValueError("out of range")
    return val


def _tod(s: str) -> float:
    """hhmmss(.ss) -> seconds of day."""
    s = s.strip()
    if len(s) < 6:
        raise ValueError("bad time")
    h, m, sec = int(s[0:2]), int(s[2:4]), float(s[4:])
    if h > 23 or m > 59 or sec >= 61:
        raise ValueError("bad time")
    return h * 3600.0 + m * 60.0 + sec


def _rel_angle(deg: float) -> float:
    """0..360 clockwise from the bow -> radians in (-pi, pi]."""
    a = math.radians(deg) % (2 * math.pi)
    return a - 2 * math.pi if a > math.pi else a


def _checksum_ok(body: str, cs: str) -> bool:
    x = 0
    for ch in body:
        x ^= ord(ch)
    try:
        return x == int(cs, 16)
    except ValueError:
        return False


class _Sample:
    __slots__ = ("tod", "day", "lin", "ang")

    def __init__(self, tod: float, day: int) -> None:
        self.tod = tod
        self.day = day
        self.lin: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0])  # sum, n
        self.ang: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0])  # sum sin, sum cos

    def add(self, ch: str, v: float) -> None:
        if not math.isfinite(v):
            return
        if ch in _ANGLE_CH:
            a = self.ang[ch]
            a[0] += math.sin(v)
            a[1] += math.cos(v)
        else:
            a = self.lin[ch]
            a[0] += v
            a[1] += 1.0

    def values(self) -> dict[str, float]:
        out = {ch: s / n for ch, (s, n) in self.lin.items() if n}
        out.update({ch: math.atan2(s, c) for ch, (s, c) in self.ang.items()})
        return out


def parse_date(text: str) -> tuple[int, int, int]:
    """``YYYY-MM-DD`` -> (year, month, day); ValueError with a one-line message."""
    import datetime as _dt

    try:
        d = _dt.date.fromisoformat(str(text).strip())
    except ValueError:
        raise ValueError(f"--date = {text}: expected YYYY-MM-DD such as 2024-05-08") from None
    if not 1980 <= d.year < 2100:
        raise ValueError(f"--date = {text}: allowed 1980-01-06 to 2099-12-31")
    return d.year, d.month, d.day


def read_nmea(path: str | Path, name: str = "",
              date: tuple[int, int, int] | None = None) -> tuple[Track, ImportReport]:
    """Import an NMEA 0183 text log. Never raises on bad content; raises `ImportSetupError`
    only when no date is known (none in the log and no ``date`` (year, month, day))."""
    import pynmea2
    from yachtsim.logs.imports.errors import ImportSetupError

    path = Path(path)
    rep = ImportReport(source=str(path), format="nmea0183")
    samples: list[_Sample] = []
    cur: _Sample | None = None
    day = 0
    last_tod: float | None = None
    date_epoch_at_day0: float | None = None  # POSIX seconds of 00:00 UTC of day index 0
    variation = math.nan  # degrees, east positive (from RMC)
    no_checksum = 0
    pending_before_time = 0

    def new_time(tod: float) -> None:
        nonlocal cur, day, last_tod
        if last_tod is not None and tod < last_tod - 43200.0:
            day += 1
        if cur is not None and cur.tod == tod and cur.day == day:
            return
        last_tod = tod
        cur = _Sample(tod, day)
        samples.append(cur)

    log_date: list[tuple[int, int, int]] = []

    def set_date(dd: int, mm: int, yy: int) -> None:
        nonlocal date_epoch_at_day0
        if date_epoch_at_day0 is not None:
            return
        if yy < 100:
            yy += 2000 if yy < 80 else 1900
        if not (1 <= mm <= 12 and 1 <= dd <= 31 and 1980 <= yy < 2100):
            raise ValueError("date out of range")
        e = float(calendar.timegm((yy, mm, dd, 0, 0, 0)))
        date_epoch_at_day0 = e - 86400.0 * day
        log_date.append((yy, mm, dd))

    with open(path, encoding="ascii", errors="replace") as fh:
        for raw in fh:
            rep.lines += 1
            line = raw.strip()
            if not line:
                rep.skipped["empty line"] += 1
                continue
            m0 = _SENTENCE_RE.search(line)
            if m0 is None:
                rep.skipped["malformed: not an NMEA sentence"] += 1
                continue
            line = line[m0.start() :]
            if line.startswith("!"):
                rep.skipped["AIS/encapsulated (not own-boat data)"] += 1
                continue
            star = line.rfind("*")
            if star >= 0:
                body, cs = line[1:star], line[star + 1 : star + 3]
                if not _checksum_ok(body, cs):
                    rep.skipped["bad checksum"] += 1
                    continue
            else:
                no_checksum += 1
            try:
                msg = pynmea2.parse(line, check=False)
                stype = str(msg.sentence_type).upper()
                d = [str(x) for x in msg.data]
            except Exception:
                rep.skipped["malformed: pynmea2 could not parse"] += 1
                continue
            try:
                vals: dict[str, float] = {}
                if stype == "RMC":
                    new_time(_tod(d[0]))
                    if len(d) > 8 and len(d[8].strip()) == 6:
                        ds = d[8]
                        set_date(int(ds[0:2]), int(ds[2:4]), int(ds[4:6]))
                    if len(d) > 10 and d[9].strip():
                        variation = _f(d[9]) * (-1.0 if d[10].strip() == "W" else 1.0)
                    if d[1].strip() != "A":
                        rep.skipped["RMC: fix not valid (status V)"] += 1
                        continue
                    vals["lat_deg"] = _latlon(d[2], d[3], True)
                    vals["lon_deg"] = _latlon(d[4], d[5], False)
                    vals["sog_mps"] = _f(d[6]) * KN
                    vals["cog_rad"] = _f(d[7]) * _D2R
                elif stype == "GGA":
                    new_time(_tod(d[0]))
                    if not d[5].strip() or int(d[5]) == 0:
                        rep.skipped["GGA: no fix (quality 0)"] += 1
                        continue
                    vals["lat_deg"] = _latlon(d[1], d[2], True)
                    vals["lon_deg"] = _latlon(d[3], d[4], False)
                elif stype == "GLL":
                    if len(d) > 4 and d[4].strip():
                        new_time(_tod(d[4]))
                    if len(d) > 5 and d[5].strip() and d[5].strip() != "A":
                        rep.skipped["GLL: data not valid"] += 1
                        continue
                    vals["lat_deg"] = _latlon(d[0], d[1], True)
                    vals["lon_deg"] = _latlon(d[2], d[3], False)
                elif stype == "ZDA":
                    new_time(_tod(d[0]))
                    if len(d) > 3 and all(x.strip() for x in d[1:4]):
                        try:
                            set_date(int(d[1]), int(d[2]), int(d[3]))
                        except ValueError:
                            rep.invalid_fields["ZDA: unreadable date (its time used)"] += 1
                    continue  # used for the clock: neither skipped nor malformed
                elif stype == "VTG":
                    if len(d) >= 8 and d[1].strip() == "T":
                        vals["cog_rad"] = _f(d[0]) * _D2R
                        vals["sog_mps"] = _f(d[4]) * KN
                    else:  # old form: cog true, cog mag, sog kn, sog km/h
                        vals["cog_rad"] = _f(d[0]) * _D2R
                        vals["sog_mps"] = _f(d[2]) * KN
                elif stype == "VHW":
                    vals["hdg_rad"] = _true_or_magnetic(d[0], d[2], variation) * _D2R
                    stw = _f(d[4]) * KN
                    if math.isnan(stw) and len(d) > 6:
                        stw = _f(d[6]) * 1000.0 / 3600.0
                    vals["stw_mps"] = stw
                elif stype in ("HDG", "HDM"):
                    mag = _f(d[0])
                    dev = _f(d[1]) if stype == "HDG" and len(d) > 2 else math.nan
                    if stype == "HDG" and d[2].strip() == "W":
                        dev = -dev
                    var = _f(d[3]) if stype == "HDG" and len(d) > 4 else math.nan
                    if stype == "HDG" and d[4].strip() == "W":
                        var = -var
                    if math.isnan(var):
                        var = variation
                    if math.isnan(var):
                        rep.invalid_fields["magnetic heading without variation (kept)"] += 1
                        var = 0.0
                    vals["hdg_rad"] = (mag + (0.0 if math.isnan(dev) else dev) + var) * _D2R
                elif stype == "HDT":
                    vals["hdg_rad"] = _f(d[0]) * _D2R
                elif stype == "MWV":
                    if len(d) > 4 and d[4].strip() == "V":
                        rep.skipped["MWV: data not valid (status V)"] += 1
                        continue
                    unit = _SPEED_UNIT.get(d[3].strip())
                    if unit is None:
                        raise ValueError("unit")
                    ang, spd = _rel_angle(_f(d[0])), _f(d[2]) * unit
                    if d[1].strip() == "R":
                        vals["awa_rad"], vals["aws_mps"] = ang, spd
                    elif d[1].strip() == "T":
                        vals["twa_rad"], vals["tws_mps"] = ang, spd
                    else:
                        raise ValueError("reference")
                elif stype in ("VWR", "VWT"):
                    side = d[1].strip()
                    if side not in ("L", "R"):
                        raise ValueError("side")
                    ang = _f(d[0]) * _D2R * (-1.0 if side == "L" else 1.0)
                    spd = _f(d[2]) * KN
                    if math.isnan(spd) and len(d) > 4:
                        spd = _f(d[4])
                    key = ("awa_rad", "aws_mps") if stype == "VWR" else ("twa_rad", "tws_mps")
                    vals[key[0]], vals[key[1]] = ang, spd
                elif stype == "MWD":
                    vals["twd_rad"] = _true_or_magnetic(d[0], d[2], variation) * _D2R
                    spd = _f(d[4]) * KN
                    if math.isnan(spd) and len(d) > 6:
                        spd = _f(d[6])
                    vals["tws_mps"] = spd
                elif stype == "XDR":
                    # (type, value, unit, name) quadruples; found by the name so that a
                    # misaligned sentence (extra or missing fields, seen in real logs) still reads
                    for i in range(3, len(d)):
                        nm_u = d[i].strip().upper()
                        if d[i - 3].strip() == "T" and (nm_u in _TACHO_NAMES
                                                         or nm_u.startswith("ENGINE")):
                            try:
                                vals["engine_rpm"] = abs(float(d[i - 2]))
                            except ValueError:
                                rep.invalid_fields[f"XDR {d[i].strip()}: bad value"] += 1
                            continue
                        ch = _XDR_NAMES.get(nm_u)
                        if ch is None:
                            continue
                        kind, val, unit, nm = d[i - 3 : i + 1]
                        if kind.strip() != "A":
                            rep.invalid_fields[f"XDR {nm.strip()}: not an angle (type {kind})"] += 1
                            continue
                        try:
                            v = float(val)
                        except ValueError:
                            rep.invalid_fields[f"XDR {nm.strip()}: bad value"] += 1
                            continue
                        vals[ch] = v * (_D2R if unit.strip() in ("D", "") else 1.0)
                    if not vals:
                        rep.skipped["XDR: no heel/pitch/rudder/engine transducer"] += 1
                        continue
                elif stype == "RSA":
                    if len(d) > 1 and d[1].strip() == "A":
                        vals["rudder_rad"] = _f(d[0]) * _D2R
                    else:
                        rep.skipped["RSA: data not valid"] += 1
                        continue
                elif stype == "MDA":
                    # meteorological composite: 12/13 TWD true, 14/15 magnetic, 16 kn, 18 m/s
                    if len(d) < 19:
                        raise ValueError("short MDA")
                    twd = _true_or_magnetic(d[12], d[14], variation)
                    spd = _f(d[16]) * KN
                    if math.isnan(spd):
                        spd = _f(d[18])
                    if math.isnan(twd) and math.isnan(spd):
                        rep.skipped["MDA: no wind in it"] += 1
                        continue
                    vals["twd_rad"] = twd * _D2R
                    vals["tws_mps"] = spd
                elif stype == "RPM":
                    # source (S shaft / E engine), number, rpm, pitch %, status
                    if len(d) > 4 and d[4].strip() == "V":
                        rep.skipped["RPM: data not valid (status V)"] += 1
                        continue
                    vals["engine_rpm"] = abs(_f(d[2]))
                elif stype == "VPW":
                    rep.skipped["VPW: speed parallel to wind (not a Track channel)"] += 1
                    continue
                else:
                    rep.skipped[f"unsupported sentence {stype}"] += 1
                    continue
            except (ValueError, IndexError, TypeError, OverflowError):
                rep.skipped[f"malformed {stype}"] += 1
                continue
            if cur is None:
                pending_before_time += 1
                continue
            for ch, v in vals.items():
                if math.isnan(v):
                    rep.empty_fields[f"{stype} {ch}"] += 1
                cur.add(ch, v)

    if pending_before_time:
        rep.skipped["data before the first time stamp"] += pending_before_time
    if no_checksum:
        rep.warnings.append(f"{no_checksum} sentences had no checksum (accepted)")
    if date is not None:
        given = float(calendar.timegm((date[0], date[1], date[2], 0, 0, 0)))
        if log_date and tuple(log_date[0]) != tuple(date):
            y, m, dd = log_date[0]
            rep.warnings.append(f"--date {date[0]:04d}-{date[1]:02d}-{date[2]:02d} replaces the "
                                f"log's own date {y:04d}-{m:02d}-{dd:02d}")
        date_epoch_at_day0 = given
    if date_epoch_at_day0 is None:
        if samples:
            raise ImportSetupError(f"{path}: no date in the log (no RMC or ZDA date): pass "
                                   "--date YYYY-MM-DD (the UTC day the log starts)")
        date_epoch_at_day0 = 0.0
    times = np.array([date_epoch_at_day0 + 86400.0 * s.day + s.tod for s in samples])
    cols: dict[str, np.ndarray] = {}
    vals_list = [s.values() for s in samples]
    for ch in {k for v in vals_list for k in v}:
        cols[ch] = np.array([v.get(ch, math.nan) for v in vals_list])
    return build_track(times, cols, rep, name=name or path.stem), rep
