"""Expedition log CSV import (the race-navigation program's own instrument log).

Expedition writes a header line that names its channels, ``!Boat,Utc,Bsp,Awa,Aws,Twa,Tws,
Twd,...,Hdg,...,Heel,Trim,Rudder,...,Lat,Lon,Cog,Sog,...``, often a version line (``!v11.2``),
then one line per record in one of two forms, both read here:

* sparse (what Expedition logs live): ``boat,utc,k,value,k,value,...``, where ``k`` is the
  channel's number, counted in the header from ``Utc`` = 0 (``Bsp`` = 1, ``Awa`` = 2, ...), and
  only the channels that changed are written;
* dense (an export): one value per header column.

``Utc`` is an OLE Automation date, days since 1899-12-30 00:00 UTC (fractional). Speeds are
knots, angles degrees; Awa/Twa are -180..180 with + = wind from starboard; Hdg, Twd and Cog
true; Heel + = to starboard (our sign), Trim + = bow up, Rudder + = bow to starboard. Those
sign and unit conventions are Expedition's documented display conventions; a log set up
otherwise is read with a CSV mapping instead (``--mapping``). Channels without a Track
channel (depth, loads, temperatures, Set/Drift, ...) are counted once in the report.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
from yachtsim.logs.imports.errors import ImportSetupError
from yachtsim.logs.imports.track import KN, ImportReport, Track, build_track

_D2R = math.pi / 180.0
OLE_EPOCH_S = -2209161600.0  # 1899-12-30T00:00:00Z in POSIX seconds

#: Expedition channel (lower case) -> (Track channel, factor to SI)
CHANNELS = {
    "bsp": ("stw_mps", KN), "awa": ("awa_rad", _D2R), "aws": ("aws_mps", KN),
    "twa": ("twa_rad", _D2R), "tws": ("tws_mps", KN), "twd": ("twd_rad", _D2R),
    "hdg": ("hdg_rad", _D2R), "heel": ("heel_rad", _D2R), "trim": ("pitch_rad", _D2R),
    "rudder": ("rudder_rad", _D2R), "lat": ("lat_deg", 1.0), "lon": ("lon_deg", 1.0),
    "cog": ("cog_rad", _D2R), "sog": ("sog_mps", KN), "rpm 1": ("engine_rpm", 1.0),
    "rpm1": ("engine_rpm", 1.0), "rpm": ("engine_rpm", 1.0),
}


def is_expedition_header(first_line: str) -> bool:
    cells = [c.strip().lower() for c in first_line.lstrip("\ufeff").split(",")]
    if cells and cells[0] == "!boat":
        return True
    return "utc" in cells and "bsp" in cells and ("awa" in cells or "lat" in cells)


def read_expedition(path: str | Path, name: str = "") -> tuple[Track, ImportReport]:
    """Import an Expedition log (sparse or dense rows; see the module text)."""
    path = Path(path)
    rep = ImportReport(source=str(path), format="expedition")
    try:
        return _read(path, name, rep)
    except csv.Error as exc:
        raise ImportSetupError(f"{path}: line {rep.lines + 1}: {exc} (not an Expedition "
                               "log?)") from None


def _read(path: Path, name: str, rep: ImportReport) -> tuple[Track, ImportReport]:
    with open(path, newline="", encoding="utf-8-sig", errors="replace") as fh:
        reader = csv.reader(fh)
        header: list[str] | None = None
        for row in reader:
            rep.lines += 1
            if row and row[0].strip():
                header = [c.strip() for c in row]
                break
        if header is None:
            rep.warnings.append("empty file")
            return build_track([], {}, rep, name=name or path.stem), rep
        low = [h.lower() for h in header]
        boat_col = low[0] == "!boat"
        if "utc" not in low:
            raise ImportSetupError(f"{path}: line 1: no Utc column: not an Expedition log "
                                   "(pass --format csv --mapping FILE.toml for another CSV)")
        i_utc = low.index("utc")
        # channel number k -> header column: k counts from Utc = 0
        number_to_col = {k: i_utc + k for k in range(len(header) - i_utc)}
        col_to_ch: dict[int, tuple[str, float]] = {}
        for i, h in enumerate(low):
            if h in CHANNELS and CHANNELS[h][0] not in {c for c, _ in col_to_ch.values()}:
                col_to_ch[i] = CHANNELS[h]
        unused = sorted({header[i] for i in range(len(header))
                         if i not in col_to_ch and i != i_utc and not (boat_col and i == 0)})
        times: list[float] = []
        cols: dict[str, list[float]] = {ch: [] for ch, _ in col_to_ch.values()}
        for row in reader:
            rep.lines += 1
            if not row or all(not x.strip() for x in row):
                rep.skipped["empty row"] += 1
                continue
            if row[0].lstrip().startswith("!"):
                rep.skipped["comment/version line (!...)"] += 1
                continue
            vals: dict[int, str] = {}
            if len(row) == len(header):
                vals = dict(enumerate(row))
            else:
                # sparse: boat, utc, then (number, value) pairs
                if len(row) < 2 or (len(row) - 2) % 2:
                    rep.skipped["wrong number of fields"] += 1
                    continue
                vals[i_utc] = row[1]
                bad = False
                for a, b in zip(row[2::2], row[3::2], strict=True):
                    try:
                        k = int(a)
                    except ValueError:
                        bad = True
                        break
                    if k not in number_to_col:
                        rep.invalid_fields[f"channel number {k}: not in the header"] += 1
                        continue
                    vals[number_to_col[k]] = b
                if bad:
                    rep.skipped["sparse row with a channel number that is not an integer"] += 1
                    continue
            try:
                days = float(vals.get(i_utc, ""))
                t = OLE_EPOCH_S + days * 86400.0
                if not math.isfinite(t):
                    raise ValueError
            except (ValueError, OverflowError):
                rep.skipped["unreadable time"] += 1
                continue
            times.append(t)
            for i, (ch, f) in col_to_ch.items():
                raw = vals.get(i, "").strip()
                v = math.nan
                if raw:
                    try:
                        v = float(raw) * f
                    except ValueError:
                        rep.invalid_fields[f"{header[i]}: not a number"] += 1
                    if not math.isfinite(v):
                        v = math.nan
                elif len(row) == len(header):
                    rep.empty_fields[header[i]] += 1
                cols[ch].append(v)
    if unused:
        more = ", ..." if len(unused) > 8 else ""
        rep.warnings.append(f"{len(unused)} Expedition channels have no Track channel and are "
                            f"not read ({', '.join(unused[:8])}{more})")
    arrays = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
    if "engine_rpm" in arrays:
        arrays["engine_rpm"] = np.abs(arrays["engine_rpm"])
    return build_track(np.asarray(times, dtype=float), arrays, rep, name=name or path.stem), rep
