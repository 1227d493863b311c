"""GPX 1.0/1.1 track import with the standard library (xml.etree).

Reads every ``trkpt`` (and ``rtept``/``wpt`` with a time, if there is no track) with its time.
Points without a time or with bad coordinates are skipped and counted. Speed and course are
not in GPX 1.1 core; a GPX 1.0 ``<speed>``/``<course>`` or a Garmin-style extension named
``speed``/``course`` is read when present (m/s, degrees true).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from yachtsim.logs.imports.track import ImportReport, Track, build_track


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _time(text: str) -> float:
    s = text.strip()
    if s.endswith("Z"):
        s = s[:-1] + "+00:00"
    dt = datetime.fromisoformat(s)
    if dt.tzinfo is None:  # GPX times are UTC by the standard

        dt = dt.replace(tzinfo=UTC)
    return dt.timestamp()


def read_gpx(path: str | Path, name: str = "") -> tuple[Track, ImportReport]:
    path = Path(path)
    rep = ImportReport(source=str(path), format="gpx")
    pts: list[ET.Element] = []
    others: list[ET.Element] = []
    try:  # incremental: a file cut short (a watch that died) keeps its complete points
        for _ev, el in ET.iterparse(path, events=("end",)):
            tag = _local(el.tag)
            if tag == "trkpt":
                pts.append(el)
            elif tag in ("rtept", "wpt"):
                others.append(el)
    except ET.ParseError as exc:
        if not pts and not others:
            rep.skipped["file is not well-formed XML"] += 1
            rep.warnings.append(f"XML error: {exc}")
            return build_track([], {}, rep, name=name or path.stem), rep
        rep.warnings.append(f"XML error: {exc}: the file is cut short or damaged there; the "
                            f"{len(pts) or len(others)} points before it were read")
    if not pts:
        pts = others
    times: list[float] = []
    lat: list[float] = []
    lon: list[float] = []
    sog: list[float] = []
    cog: list[float] = []
    for p in pts:
        rep.lines += 1
        try:
            la, lo = float(p.get("lat", "nan")), float(p.get("lon", "nan"))
        except ValueError:
            rep.skipped["bad lat/lon"] += 1
            continue
        if not (math.isfinite(la) and math.isfinite(lo)) or abs(la) > 90 or abs(lo) > 180:
            rep.skipped["bad lat/lon"] += 1
            continue
        t = math.nan
        sp = math.nan
        co = math.nan
        for c in p.iter():
            tag = _local(c.tag).lower()
            if tag == "time" and c.text:
                try:
                    t = _time(c.text)
                except (ValueError, OverflowError, OSError):
                    t = math.nan
            elif tag == "speed" and c.text:
                try:
                    sp = float(c.text)
                except ValueError:
                    rep.invalid_fields["speed: not a number"] += 1
            elif tag == "course" and c.text:
                try:
                    co = math.radians(float(c.text))
                except ValueError:
                    rep.invalid_fields["course: not a number"] += 1
        if not math.isfinite(t):
            rep.skipped["point without a readable time"] += 1
            continue
        times.append(t)
        lat.append(la)
        lon.append(lo)
        sog.append(sp)
        cog.append(co)
    cols = {"lat_deg": np.array(lat), "lon_deg": np.array(lon)}
    if np.isfinite(sog).any():
        cols["sog_mps"] = np.array(sog)
    if np.isfinite(cog).any():
        cols["cog_rad"] = np.array(cog)
    return build_track(np.array(times), cols, rep, name=name or path.stem), rep
