"""Import our own MCAP run logs (and foreign ones with foxglove LocationFix/FrameTransform)
through the logs reader (`logs.mcap_reader.read_run`, see docs/logs.md).

State fields used (first found wins): position `fix.lat_deg/lon_deg`, else `pose.north_m/east_m`
(or state `north_m/east_m`) converted with the file origin (pymap3d); `sog_kn`/`cog_deg`, else
differentiated from the position; heading `heading_deg`, else `pose.yaw_rad`; boat speed
`stw_kn`, else `speed_kn`; `awa_deg`, `aws_kn`, `twa_deg`, `tws_kn`, `twd_deg` (also `wind.*`);
heel `heel_deg`, else `pose.roll_rad`; `pitch_deg`, else `pose.pitch_rad`; `rudder_deg`, else
`controls.rudder_deg`. Groups with their own time (`<group>.t_s`) are interpolated onto the
state time.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from yachtsim.logs.imports.errors import ImportSetupError
from yachtsim.logs.imports.track import KN, ImportReport, Track, build_track

_D2R = math.pi / 180.0


def _series(d: dict[str, np.ndarray], key: str, t: np.ndarray) -> np.ndarray | None:
    if key not in d:
        return None
    v = np.asarray(d[key], dtype=float)
    group = key.split(".", 1)[0] if "." in key else None
    tk = d.get(f"{group}.t_s") if group else None
    if tk is None or len(tk) != len(v):
        if v.size == t.size:
            return v
        return None
    tk = np.asarray(tk, dtype=float)
    if tk.size == t.size and np.array_equal(tk, t):
        return v
    fin = np.isfinite(v)
    if fin.sum() < 2:
        return None
    out = np.interp(t, tk[fin], v[fin], left=np.nan, right=np.nan)
    return out


def _first(d: dict[str, np.ndarray], keys: list[tuple[str, float]], t: np.ndarray):
    for k, f in keys:
        v = _series(d, k, t)
        if v is not None:
            return v * f
    return None


def track_from_run_dict(
    d: dict[str, np.ndarray], epoch_s: float, origin: tuple[float, float], rep: ImportReport,
    name: str,
) -> Track:
    t = np.asarray(d.get("t_s", d.get("pose.t_s", d.get("fix.t_s", []))), dtype=float)
    cols: dict[str, np.ndarray] = {}
    lat = _first(d, [("fix.lat_deg", 1.0)], t)
    lon = _first(d, [("fix.lon_deg", 1.0)], t)
    north = _first(d, [("pose.north_m", 1.0), ("north_m", 1.0)], t)
    east = _first(d, [("pose.east_m", 1.0), ("east_m", 1.0)], t)
    if (lat is None or lon is None) and north is not None and east is not None:
        import pymap3d

        lat, lon, _ = pymap3d.ned2geodetic(north, east, 0.0 * north, origin[0], origin[1], 0.0)
    if lat is not None and lon is not None:
        cols["lat_deg"], cols["lon_deg"] = lat, lon
    sog = _first(d, [("sog_kn", KN), ("sog_mps", 1.0)], t)
    cog = _first(d, [("cog_deg", _D2R), ("cog_rad", 1.0)], t)
    if (sog is None or cog is None) and north is not None and east is not None and t.size > 2:
        vn, ve = np.gradient(north, t), np.gradient(east, t)
        sog, cog = np.hypot(vn, ve), np.arctan2(ve, vn)
        rep.warnings.append(f"{name}: SOG/COG derived from the logged positions")
    if sog is not None:
        cols["sog_mps"] = sog
    if cog is not None:
        cols["cog_rad"] = cog
    spec = {
        "hdg_rad": [("heading_deg", _D2R), ("pose.yaw_rad", 1.0)],
        "stw_mps": [("stw_kn", KN), ("speed_kn", KN)],
        "awa_rad": [("awa_deg", _D2R)],
        "aws_mps": [("aws_kn", KN)],
        "twa_rad": [("twa_deg", _D2R), ("wind.twa_deg", _D2R)],
        "tws_mps": [("tws_kn", KN), ("wind.tws_kn", KN)],
        "twd_rad": [("twd_deg", _D2R), ("wind.twd_deg", _D2R)],
        "heel_rad": [("heel_deg", _D2R), ("pose.roll_rad", 1.0)],
        "pitch_rad": [("pitch_deg", _D2R), ("pose.pitch_rad", 1.0)],
        "rudder_rad": [("rudder_deg", _D2R), ("controls.rudder_deg", _D2R)],
    }
    for ch, keys in spec.items():
        v = _first(d, keys, t)
        if v is not None:
            cols[ch] = v
    return build_track(epoch_s + t, cols, rep, name=name)


def read_mcap_all(path: str | Path) -> tuple[dict[str, Track], ImportReport]:
    """Every boat in the file as a Track (one shared report)."""
    path = Path(path)
    rep = ImportReport(source=str(path), format="mcap")
    try:
        from yachtsim.logs.mcap_reader import read_run
    except ImportError:
        raise ImportSetupError(
            f"{path}: MCAP import needs logs.mcap_reader, not installed") from None
    try:
        run = read_run(path)
    except ValueError as exc:  # LogFormatError is a ValueError
        msg = str(exc).splitlines()[0] if str(exc) else "not a readable MCAP"
        raise ImportSetupError(msg if msg.startswith(f"{path}:") else f"{path}: {msg}") from None
    except (MemoryError, RecursionError):
        raise ImportSetupError(f"{path}: not a readable MCAP run log (too large or deeply "
                               "nested records)") from None
    except Exception as exc:  # noqa: BLE001 - the mcap library's errors on a damaged file
        raise ImportSetupError(f"{path}: not a readable MCAP run log "
                               f"({type(exc).__name__})") from None
    if not getattr(run, "complete", True):
        rep.warnings.append("truncated MCAP: only its complete chunks were read")
    epoch = float(getattr(run, "start_epoch_ns", 0)) / 1e9
    origin = (float(getattr(run, "origin_lat_deg", 0.0)),
              float(getattr(run, "origin_lon_deg", 0.0)))
    out: dict[str, Track] = {}
    samples = 0
    for boat, d in run.tracks.items():
        r = ImportReport(source=str(path), format="mcap")
        out[boat] = track_from_run_dict(d, epoch, origin, r, boat)
        samples += r.samples
        rep.skipped.update({f"{boat}: {k}": v for k, v in r.skipped.items()})
        rep.invalid_fields.update({f"{boat}: {k}": v for k, v in r.invalid_fields.items()})
        rep.warnings.extend(r.warnings)
        if not rep.rates_hz:
            rep.rates_hz, rep.gaps, rep.gap_threshold_s = r.rates_hz, r.gaps, r.gap_threshold_s
            rep.duplicates, rep.unsorted = r.duplicates, r.unsorted
    rep.samples = samples
    return out, rep


def read_mcap(path: str | Path, boat: str | None = None) -> tuple[Track, ImportReport]:
    tracks, rep = read_mcap_all(path)
    if not tracks:
        raise ImportSetupError(f"{path}: no boat track in the MCAP")
    if boat is None:
        boat = "boat" if "boat" in tracks else next(iter(tracks))
    if boat not in tracks:
        raise ImportSetupError(f"{path}: boat {boat!r} not in the log ({', '.join(tracks)})")
    if len(tracks) > 1:
        rep.warnings.append(f"log has boats {', '.join(tracks)}; imported {boat!r}")
    rep.samples = len(tracks[boat])
    return tracks[boat], rep
