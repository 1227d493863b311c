"""NMEA 0183 instrument sentences from plain records (what a boat's network carries).

Every sentence is built by pynmea2 (``pynmea2.<TYPE>(talker, type, fields).render()``), so the
checksum is pynmea2's. Input is one plain record (a mapping of floats, edge units):

==================  ==================================================================
``utc``             :class:`datetime.datetime` (UTC) of the sample
``lat_deg``,        WGS-84 position (deg, north / east positive)
``lon_deg``
``sog_kn``,         speed and course over ground (kn, deg true)
``cog_deg``
``heading_deg``     true heading (deg)
``speed_kn``        speed through the water (kn; signed, negative when going astern)
``awa_deg``,        apparent wind angle (signed, + = from starboard, ``docs/conventions.md``)
``aws_kn``          and speed (kn)
``twa_deg``,        true wind angle (signed), speed (kn) and direction (deg true, FROM)
``tws_kn``,
``twd_deg``
``vmg_kn``          velocity made good towards the wind (kn, + = upwind)
``heel_deg``        heel (+ = starboard side down), ``pitch_deg`` (+ = bow up)
``rudder_deg``      rudder angle (+ = bow turns to starboard)
``variation_deg``   magnetic variation (+ = east); optional, default 0
==================  ==================================================================

Sign conventions of the sentences (``docs/live.md``, tested): MWV angles are 0-359.9 deg
clockwise from the bow (``awa mod 360``: wind from port reads 180-360); RSA is the rudder
angle with ``-`` = bow to port (our ``rudder_deg`` as it is); XDR ``ROLL`` is the heel with
``+`` = starboard side down and ``PTCH`` the pitch with ``+`` = bow up; VPW is ``-`` when the
boat makes ground downwind; magnetic values are true minus the variation (east positive).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from datetime import datetime
from typing import Any

import pynmea2

KMH_PER_KN = 1.852
MS_PER_KN = 1852.0 / 3600.0

GNSS_TALKER = "GP"
INSTRUMENT_TALKER = "II"

# sentence group -> (period in s, sentence ids). The rates of a typical instrument network:
# attitude / heading / rudder at 10 Hz, wind and log at 2 Hz, the GNSS fix at 1 Hz.
RATES: dict[str, tuple[float, tuple[str, ...]]] = {
    "fast": (0.1, ("HDT", "HDG", "XDR", "RSA")),
    "instruments": (0.5, ("VHW", "MWV_R", "MWV_T", "MWD", "VPW")),
    "gnss": (1.0, ("RMC", "GGA", "VTG", "ZDA")),
}
ALL_SENTENCES = tuple(s for _p, ids in RATES.values() for s in ids)


def _num(v: float, digits: int = 1) -> str:
    """A fixed-point field, empty when the value is missing or not finite."""
    if v is None or not math.isfinite(float(v)):
        return ""
    out = f"{float(v):.{digits}f}"
    return "0." + "0" * digits if out == "-0." + "0" * digits else out


def angle360(deg: float, digits: int = 1) -> str:
    """An angle as 0 <= a < 360 with ``digits`` decimals (359.96 -> ``0.0``, not ``360.0``)."""
    if deg is None or not math.isfinite(float(deg)):
        return ""
    a = round(float(deg) % 360.0, digits)
    return _num(0.0 if a >= 360.0 else a, digits)


def lat_field(lat_deg: float) -> tuple[str, str]:
    """(``ddmm.mmmmm``, N/S)."""
    a = abs(float(lat_deg))
    d = int(a)
    m = round((a - d) * 60.0, 5)
    if m >= 60.0:
        d, m = d + 1, 0.0
    return f"{d:02d}{m:08.5f}", "N" if lat_deg >= 0 else "S"


def lon_field(lon_deg: float) -> tuple[str, str]:
    """(``dddmm.mmmmm``, E/W); longitudes above 180 are taken west."""
    lon = (float(lon_deg) + 180.0) % 360.0 - 180.0
    a = abs(lon)
    d = int(a)
    m = round((a - d) * 60.0, 5)
    if m >= 60.0:
        d, m = d + 1, 0.0
    return f"{d:03d}{m:08.5f}", "E" if lon >= 0 else "W"


def _time(utc: datetime) -> str:
    return utc.strftime("%H%M%S.") + f"{utc.microsecond // 10000:02d}"


def _variation(rec: Mapping[str, Any]) -> tuple[str, str, float]:
    var = float(rec.get("variation_deg", 0.0) or 0.0)
    return _num(abs(var)), "E" if var >= 0 else "W", var


def rmc(rec: Mapping[str, Any]) -> str:
    utc = rec["utc"]
    la, ns = lat_field(rec["lat_deg"])
    lo, ew = lon_field(rec["lon_deg"])
    vmag, vdir, _ = _variation(rec)
    return pynmea2.RMC(GNSS_TALKER, "RMC", (
        _time(utc), "A", la, ns, lo, ew, _num(rec["sog_kn"], 2), angle360(rec["cog_deg"]),
        utc.strftime("%d%m%y"), vmag, vdir, "A")).render()


def gga(rec: Mapping[str, Any]) -> str:
    la, ns = lat_field(rec["lat_deg"])
    lo, ew = lon_field(rec["lon_deg"])
    return pynmea2.GGA(GNSS_TALKER, "GGA", (
        _time(rec["utc"]), la, ns, lo, ew, "1", "12", "0.8", "2.0", "M", "0.0", "M", "",
        "")).render()


def vtg(rec: Mapping[str, Any]) -> str:
    _, _, var = _variation(rec)
    sog = float(rec["sog_kn"])
    return pynmea2.VTG(GNSS_TALKER, "VTG", (
        angle360(rec["cog_deg"]), "T", angle360(rec["cog_deg"] - var), "M", _num(sog, 2), "N",
        _num(sog * KMH_PER_KN, 2), "K", "A")).render()


def zda(rec: Mapping[str, Any]) -> str:
    utc = rec["utc"]
    return pynmea2.ZDA(GNSS_TALKER, "ZDA", (
        _time(utc), f"{utc.day:02d}", f"{utc.month:02d}", f"{utc.year:04d}", "00",
        "00")).render()


def hdt(rec: Mapping[str, Any]) -> str:
    return pynmea2.HDT(INSTRUMENT_TALKER, "HDT", (angle360(rec["heading_deg"]), "T")).render()


def hdg(rec: Mapping[str, Any]) -> str:
    vmag, vdir, var = _variation(rec)
    return pynmea2.HDG(INSTRUMENT_TALKER, "HDG", (
        angle360(rec["heading_deg"] - var), "0.0", "E", vmag, vdir)).render()


def vhw(rec: Mapping[str, Any]) -> str:
    _, _, var = _variation(rec)
    stw = float(rec["speed_kn"])
    return pynmea2.VHW(INSTRUMENT_TALKER, "VHW", (
        angle360(rec["heading_deg"]), "T", angle360(rec["heading_deg"] - var), "M",
        _num(stw, 2), "N", _num(stw * KMH_PER_KN, 2), "K")).render()


def mwv(rec: Mapping[str, Any], reference: str) -> str:
    """``reference`` "R" (relative = apparent) or "T" (true, relative to the bow)."""
    if reference == "R":
        ang, spd = rec["awa_deg"], rec["aws_kn"]
    elif reference == "T":
        ang, spd = rec["twa_deg"], rec["tws_kn"]
    else:
        raise ValueError(f"MWV reference {reference!r}: 'R' or 'T'")
    return pynmea2.MWV(INSTRUMENT_TALKER, "MWV", (
        angle360(ang), reference, _num(spd, 1), "N", "A")).render()


def mwd(rec: Mapping[str, Any]) -> str:
    _, _, var = _variation(rec)
    tws = float(rec["tws_kn"])
    return pynmea2.MWD(INSTRUMENT_TALKER, "MWD", (
        angle360(rec["twd_deg"]), "T", angle360(rec["twd_deg"] - var), "M", _num(tws, 1), "N",
        _num(tws * MS_PER_KN, 1), "M")).render()


def vpw(rec: Mapping[str, Any]) -> str:
    v = float(rec["vmg_kn"])
    return pynmea2.VPW(INSTRUMENT_TALKER, "VPW", (_num(v, 2), "N", _num(v * MS_PER_KN, 2),
                                                   "M")).render()


def xdr(rec: Mapping[str, Any]) -> str:
    """Heel and pitch as angular transducers ``A,<deg>,D,ROLL`` and ``A,<deg>,D,PTCH``."""
    return pynmea2.XDR(INSTRUMENT_TALKER, "XDR", (
        "A", _num(rec["heel_deg"]), "D", "ROLL", "A", _num(rec.get("pitch_deg", 0.0)), "D",
        "PTCH")).render()


def rsa(rec: Mapping[str, Any]) -> str:
    """Single rudder in the starboard field (status A), the port field empty (status V)."""
    return pynmea2.RSA(INSTRUMENT_TALKER, "RSA", (_num(rec["rudder_deg"]), "A", "",
                                                   "V")).render()


def xdr_generic(values: Iterable[tuple[str, float, str]]) -> str:
    """Generic transducers ``G,<value>,<unit>,<name>`` (the start-line display: ``docs/live.md``);
    a missing value is an empty field."""
    fields: list[str] = []
    for name, value, unit in values:
        fields += ["G", _num(value, 1), unit, name]
    return pynmea2.XDR(INSTRUMENT_TALKER, "XDR", tuple(fields)).render()


def txt(text: str, msg_type: int = 1) -> str:
    """A text message (TXT, one sentence; at most 61 printable characters, no ``$*,!\\^~``)."""
    clean = "".join(c if c.isprintable() and c not in "$*,!\\^~" else " " for c in text)[:61]
    return pynmea2.TXT(INSTRUMENT_TALKER, "TXT", ("01", "01", f"{msg_type:02d}", clean)).render()


_BUILDERS = {
    "RMC": rmc, "GGA": gga, "VTG": vtg, "ZDA": zda, "HDT": hdt, "HDG": hdg, "VHW": vhw,
    "MWV_R": lambda r: mwv(r, "R"), "MWV_T": lambda r: mwv(r, "T"), "MWD": mwd, "VPW": vpw,
    "XDR": xdr, "RSA": rsa,
}


def sentences(rec: Mapping[str, Any], ids: Iterable[str] = ALL_SENTENCES) -> list[str]:
    """The sentences ``ids`` (keys of :data:`RATES`' lists) for one record, without CR LF."""
    return [_BUILDERS[i](rec) for i in ids]


class Schedule:
    """Which sentence groups are due at sim time ``t_s`` (each group on its own period, the
    first at t = 0). Due times are multiples of the period, so the rates do not drift when the
    caller's sample times jitter."""

    def __init__(self, rates: Mapping[str, tuple[float, tuple[str, ...]]] = RATES,
                 t0_s: float = 0.0) -> None:
        self.rates = dict(rates)
        self.next = {g: t0_s for g in self.rates}

    def due(self, t_s: float) -> list[str]:
        out: list[str] = []
        for g, (period, ids) in self.rates.items():
            if t_s + 1e-9 >= self.next[g]:
                out.extend(ids)
                n = math.floor((t_s + 1e-9 - self.next[g]) / period) + 1
                self.next[g] += n * period
        return out
