"""NMEA 2000 captures: SocketCAN ``candump`` logs and Actisense / canboat text dumps.

Line forms read (one CAN frame or one assembled message per line):

* ``candump -l``: ``(1715182717.123456) can0 09F80103#A0B1C2D3E4F5A6B7``
* ``candump -ta``: `` (1715182717.123456)  can0  09F80103   [8]  A0 B1 C2 D3 E4 F5 A6 B7``
* canboat / Actisense ``actisense-serial`` text: ``2024-05-08-15:38:37.388,2,129025,36,255,8,
  ...`` or ``2024-05-08T15:38:37.388Z,2,129025,36,255,8,...`` (time, priority, PGN, source,
  destination, length, data bytes in hex); times without a zone are UTC.

From a 29-bit CAN identifier: PGN = DP << 16 | PF << 8 | (PS when PF >= 240), source = the
low byte. Fast-packet messages (here 129029, GNSS position) are reassembled from their
frames (frame 0: sequence/frame counter, length, 6 bytes; then 7 bytes per frame). Decoded
(little-endian; resolutions of the NMEA 2000 PGN definitions as canboat documents them):

* 129025 position, rapid: lat, lon int32 x 1e-7 deg;
* 129029 GNSS position (fast packet): date (days since 1970), time (1e-4 s), lat, lon int64
  x 1e-16 deg;
* 129026 COG & SOG, rapid: reference (0 true, 1 magnetic), COG uint16 x 1e-4 rad, SOG
  uint16 x 1e-2 m/s;
* 127250 vessel heading: heading uint16 x 1e-4 rad, deviation and variation int16 x 1e-4
  rad, reference;
* 128259 speed, water referenced: STW uint16 x 1e-2 m/s;
* 130306 wind data: speed uint16 x 1e-2 m/s, angle uint16 x 1e-4 rad, reference (0 true
  ground-referenced to north, 1 magnetic, 2 apparent, 3 or 4 true boat- or
  water-referenced);
* 127257 attitude: yaw, pitch, roll int16 x 1e-4 rad (pitch + bow up, roll + starboard down);
* 127245 rudder: position int16 x 1e-4 rad (+ = bow to starboard);
* 127488 engine parameters, rapid: speed uint16 x 0.25 rpm;
* 126992 system time: date, time (anchors a capture whose clock is relative).

"Not available" values (all bits set, 0x7FFF.. for signed fields) are NaN. A capture whose
time stamps are relative (candump ``-td``/``-tz``, or no stamps: below 1e9 s) is placed on the
UTC clock by the first 126992/129029 date and time; without one it needs ``--date`` and is
taken to start at 00:00 UTC that day (a warning). Messages are gathered into samples of
``bin_s`` (angles by circular mean), like the NMEA 0183 import.
"""

from __future__ import annotations

import calendar
import math
import re
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from yachtsim.logs.imports.errors import ImportSetupError
from yachtsim.logs.imports.track import ImportReport, Track, build_track

_CANDUMP_L = re.compile(r"^\s*\((\d+(?:\.\d*)?)\)\s+\S+\s+([0-9A-Fa-f]{1,8})#([0-9A-Fa-f]*)\s*$")
_CANDUMP_T = re.compile(
    r"^\s*(?:\((\d+(?:\.\d*)?)\)\s+)?\S+\s+([0-9A-Fa-f]{3,8})\s+\[(\d)\]\s+((?:[0-9A-Fa-f]{2}\s*)*)$")
_ACTI = re.compile(r"^\s*(\d{4}-\d\d-\d\d[-T ]\d\d:\d\d:\d\d(?:\.\d+)?Z?)\s*,\s*(\d+)\s*,\s*(\d+)"
                   r"\s*,\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*,(.*)$")
FAST_PACKET = {129029, 126996, 129540, 129038, 129039, 129794, 129809, 129810}
_ANGLES = {"cog_rad", "hdg_rad", "awa_rad", "twa_rad", "twd_rad"}


def looks_like_n2k(head: str) -> bool:
    lines = [ln for ln in head.splitlines()[:20] if ln.strip()]
    return bool(lines) and sum(bool(_CANDUMP_L.match(ln) or _CANDUMP_T.match(ln)
                                    or _ACTI.match(ln)) for ln in lines) >= max(1, len(lines) // 2)


def pgn_of(can_id: int) -> tuple[int, int, int]:
    """(pgn, source, priority) of a 29-bit NMEA 2000 CAN identifier."""
    prio = (can_id >> 26) & 0x7
    dp = (can_id >> 24) & 0x1
    pf = (can_id >> 16) & 0xFF
    ps = (can_id >> 8) & 0xFF
    pgn = (dp << 16) | (pf << 8) | (ps if pf >= 240 else 0)
    return pgn, can_id & 0xFF, prio


def _u(b: bytes, i: int, n: int) -> float:
    v = int.from_bytes(b[i:i + n], "little", signed=False)
    return math.nan if v >= (1 << (8 * n)) - 1 - (0 if n == 1 else 2) else float(v)


def _s(b: bytes, i: int, n: int) -> float:
    v = int.from_bytes(b[i:i + n], "little", signed=True)
    return math.nan if v >= (1 << (8 * n - 1)) - 3 else float(v)


def decode(pgn: int, d: bytes) -> dict[str, float] | None:
    """Track channels (SI, radians) of one message; None when the PGN is not read here."""
    out: dict[str, float] = {}
    if pgn == 129025 and len(d) >= 8:
        out["lat_deg"], out["lon_deg"] = _s(d, 0, 4) * 1e-7, _s(d, 4, 4) * 1e-7
    elif pgn == 129029 and len(d) >= 23:
        out["lat_deg"], out["lon_deg"] = _s(d, 7, 8) * 1e-16, _s(d, 15, 8) * 1e-16
        days, tod = _u(d, 1, 2), _u(d, 3, 4)
        if math.isfinite(days) and math.isfinite(tod):
            out["_utc"] = days * 86400.0 + tod * 1e-4
    elif pgn == 126992 and len(d) >= 8:
        days, tod = _u(d, 2, 2), _u(d, 4, 4)
        if math.isfinite(days) and math.isfinite(tod):
            out["_utc"] = days * 86400.0 + tod * 1e-4
    elif pgn == 129026 and len(d) >= 6:
        if (d[1] & 0x3) == 0:  # true COG only
            out["cog_rad"] = _u(d, 2, 2) * 1e-4
        out["sog_mps"] = _u(d, 4, 2) * 1e-2
    elif pgn == 127250 and len(d) >= 8:
        hdg = _u(d, 1, 2) * 1e-4
        dev = _s(d, 3, 2) * 1e-4
        var = _s(d, 5, 2) * 1e-4
        if (d[7] & 0x3) == 1:  # magnetic: true = magnetic + deviation + variation
            if not math.isfinite(var):
                out["_magnetic"] = 1.0
                var = 0.0
            hdg = hdg + (0.0 if math.isnan(dev) else dev) + var
        out["hdg_rad"] = hdg % (2 * math.pi) if math.isfinite(hdg) else math.nan
    elif pgn == 128259 and len(d) >= 3:
        out["stw_mps"] = _u(d, 1, 2) * 1e-2
    elif pgn == 130306 and len(d) >= 6:
        spd, ang, ref = _u(d, 1, 2) * 1e-2, _u(d, 3, 2) * 1e-4, d[5] & 0x7
        rel = ang - 2 * math.pi if ang > math.pi else ang
        if ref == 2:
            out["awa_rad"], out["aws_mps"] = rel, spd
        elif ref in (3, 4):
            out["twa_rad"], out["tws_mps"] = rel, spd
        elif ref == 0:
            out["twd_rad"], out["tws_mps"] = ang, spd
        else:
            out["_magnetic_wind"] = 1.0
    elif pgn == 127257 and len(d) >= 7:
        out["pitch_rad"], out["heel_rad"] = _s(d, 3, 2) * 1e-4, _s(d, 5, 2) * 1e-4
    elif pgn == 127245 and len(d) >= 6:
        out["rudder_rad"] = _s(d, 4, 2) * 1e-4
    elif pgn == 127488 and len(d) >= 3:
        out["engine_rpm"] = _u(d, 1, 2) * 0.25
    else:
        return None
    return out


class _Bins:
    def __init__(self, bin_s: float) -> None:
        self.bin_s = bin_s
        self.rows: dict[int, dict[str, list[float]]] = {}

    def add(self, t: float, vals: dict[str, float]) -> None:
        row = self.rows.setdefault(int(math.floor(t / self.bin_s)), {})
        for ch, v in vals.items():
            if ch.startswith("_") or not math.isfinite(v):
                continue
            acc = row.setdefault(ch, [0.0, 0.0, 0.0])
            if ch in _ANGLES:
                acc[0] += math.sin(v)
                acc[1] += math.cos(v)
            else:
                acc[0] += v
            acc[2] += 1.0

    def arrays(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        keys = sorted(self.rows)
        t = np.array([(k + 0.5) * self.bin_s for k in keys])
        chans = {c for r in self.rows.values() for c in r}
        cols = {}
        for c in chans:
            v = np.full(len(keys), np.nan)
            for i, k in enumerate(keys):
                a = self.rows[k].get(c)
                if a is not None:
                    v[i] = math.atan2(a[0], a[1]) if c in _ANGLES else a[0] / a[2]
            cols[c] = v
        return t, cols


def _acti_time(s: str) -> float:
    s = s.strip().rstrip("Z")
    s = s[:10] + "T" + s[11:]
    dt = datetime.fromisoformat(s)
    return dt.replace(tzinfo=UTC).timestamp()


def read_n2k(path: str | Path, name: str = "", date: tuple[int, int, int] | None = None,
             bin_s: float = 1.0) -> tuple[Track, ImportReport]:
    """Import a candump or Actisense/canboat text capture (see the module text)."""
    path = Path(path)
    rep = ImportReport(source=str(path), format="nmea2000")
    fast: dict[tuple[int, int], tuple[int, int, bytearray]] = {}  # (pgn, src) -> seq, len, data
    msgs: list[tuple[float, dict[str, float]]] = []
    kinds: set[str] = set()
    with open(path, encoding="ascii", errors="replace") as fh:
        for raw in fh:
            rep.lines += 1
            line = raw.strip()
            if not line or line.startswith("#"):
                rep.skipped["empty or comment line"] += 1
                continue
            m = _CANDUMP_L.match(line)
            t: float = math.nan
            assembled = False
            if m:
                kinds.add("candump")
                t, can_id, data = float(m.group(1)), int(m.group(2), 16), bytes.fromhex(m.group(3))
            elif (m := _CANDUMP_T.match(line)) is not None:
                kinds.add("candump")
                t = float(m.group(1)) if m.group(1) else math.nan
                can_id = int(m.group(2), 16)
                data = bytes.fromhex("".join(m.group(4).split()))
            elif (m := _ACTI.match(line)) is not None:
                kinds.add("actisense")
                try:
                    t = _acti_time(m.group(1))
                    pgn = int(m.group(3))
                    data = bytes(int(x, 16) for x in m.group(7).split(",") if x.strip())
                except (ValueError, OverflowError):
                    rep.skipped["malformed Actisense line"] += 1
                    continue
                src = int(m.group(4))
                can_id = -1
                assembled = True  # canboat text holds whole messages
            else:
                rep.skipped["malformed: not a candump/Actisense line"] += 1
                continue
            if not assembled:
                if can_id >= 1 << 29:
                    rep.skipped["CAN identifier longer than 29 bits"] += 1
                    continue
                pgn, src, _prio = pgn_of(can_id)
                if pgn in FAST_PACKET:
                    if not data:
                        continue
                    seq, frame = data[0] >> 5, data[0] & 0x1F
                    key = (pgn, src)
                    if frame == 0:
                        if len(data) < 2:
                            continue
                        fast[key] = (seq, data[1], bytearray(data[2:]))
                        if data[1] > 223:
                            fast.pop(key)
                            rep.skipped[f"PGN {pgn}: fast-packet length over 223"] += 1
                        continue
                    cur = fast.get(key)
                    if cur is None or cur[0] != seq:
                        rep.skipped[f"PGN {pgn}: fast-packet frame without its start"] += 1
                        continue
                    cur[2].extend(data[1:])
                    if len(cur[2]) < cur[1]:
                        continue
                    data = bytes(cur[2][:cur[1]])
                    fast.pop(key)
            vals = decode(pgn, data)
            if vals is None:
                rep.skipped[f"PGN {pgn} not read"] += 1
                continue
            if vals.pop("_magnetic", None):
                rep.invalid_fields["127250: magnetic heading without variation (kept)"] += 1
            if vals.pop("_magnetic_wind", None):
                rep.skipped["130306: magnetic ground wind (not read)"] += 1
            msgs.append((t, vals))
    rep.format = "nmea2000:" + "+".join(sorted(kinds)) if kinds else "nmea2000"
    if not msgs:
        return build_track([], {}, rep, name=name or path.stem), rep
    times = np.array([m[0] for m in msgs])
    utc = [(m[0], m[1]["_utc"]) for m in msgs if "_utc" in m[1]]
    relative = not np.isfinite(times).all() or np.nanmax(np.abs(times)) < 1e9
    if relative:
        if not np.isfinite(times).all():
            times = np.arange(times.size, dtype=float) * 0.1
            rep.warnings.append("candump lines without time stamps: 10 frames a second assumed")
        if utc:
            t0, u0 = utc[0]
            times = times - t0 + u0
            rep.warnings.append("relative capture times placed on UTC by the first system "
                                "time / GNSS message")
        elif date is not None:
            times = times - np.nanmin(times) + calendar.timegm((*date, 0, 0, 0))
            rep.warnings.append("relative capture times: the capture is taken to start at "
                                "00:00 UTC of --date")
        else:
            raise ImportSetupError(f"{path}: the capture's times are relative and it holds no "
                                   "system time (126992) or GNSS (129029) message: pass --date "
                                   "YYYY-MM-DD")
    bins = _Bins(bin_s)
    for tt, (_, vals) in zip(times, msgs, strict=True):
        bins.add(float(tt), vals)
    t, cols = bins.arrays()
    return build_track(t, cols, rep, name=name or path.stem), rep
