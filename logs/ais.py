"""AIS sentences (``!AIVDM``) for the other boats of a live session, encoded by pyais.

A simulated boat is an AIS class B transponder: message 18 (class B position report) for its
position, speed and course, message 24 part A (name) and part B (ship type 36 = sailing,
call sign, dimensions) for its static data. The six-bit armouring, fill bits and checksums are
pyais's (``pyais.encode_dict``); nothing is hand-packed here.

MMSI: the user's to set. The defaults of ``yachtsim live`` (:data:`DEFAULT_MMSI`) start with the
digits 123, which are not an ITU maritime identification digit (those run from 201 to 775), so
they cannot belong to a real vessel; they avoid the special prefixes (00 coast stations, 111 SAR
aircraft, 8 handhelds, 98 craft of a mother ship, 99 aids to navigation, 970-974 SART / MOB /
EPIRB).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

DEFAULT_MMSI = {"master": 123456701, "follower": 123456702, "opponent": 123456799}
SHIP_TYPE_SAILING = 36
NOT_AVAILABLE_HEADING = 511


def check_mmsi(mmsi: int) -> int:
    """The MMSI as an int; ValueError unless it has nine digits (100000000..999999999)."""
    m = int(mmsi)
    if not 100_000_000 <= m <= 999_999_999:
        raise ValueError(f"MMSI {mmsi}: must have nine digits")
    return m


def _encode(data: Mapping[str, Any], channel: str) -> list[str]:
    import pyais

    return pyais.encode_dict(dict(data), talker_id="AI", sentence_type="VDM",
                             radio_channel=channel)


def position_report(rec: Mapping[str, Any], channel: str = "B") -> list[str]:
    """Message 18 from a plain record: ``mmsi``, ``lat_deg``, ``lon_deg``, ``sog_kn``,
    ``cog_deg``, ``heading_deg`` (true; missing = not available) and ``utc_second``."""
    hdg = rec.get("heading_deg")
    heading = NOT_AVAILABLE_HEADING if hdg is None or not math.isfinite(float(hdg)) else \
        int(round(float(hdg))) % 360
    sog = float(rec["sog_kn"])
    data = {
        "type": 18, "mmsi": check_mmsi(rec["mmsi"]),
        "speed": min(max(round(sog, 1), 0.0), 102.2),
        "accuracy": 1,
        "lon": round(float(rec["lon_deg"]), 6), "lat": round(float(rec["lat_deg"]), 6),
        "course": round(float(rec["cog_deg"]) % 360.0, 1) % 360.0,
        "heading": heading,
        "second": int(rec.get("utc_second", 60)) % 61,
        "cs": 1,  # carrier-sense (SOTDMA-less) class B unit
        "display": 0, "dsc": 0, "band": 1, "msg22": 0, "assigned": 0, "raim": 0,
    }
    return _encode(data, channel)


def static_reports(rec: Mapping[str, Any], channel: str = "B") -> list[str]:
    """Message 24 parts A and B: ``mmsi``, ``name`` (20 characters at most), optional
    ``callsign`` (7), ``loa_m`` and ``beam_m`` (the GNSS antenna is taken at mid-length on the
    centreline)."""
    mmsi = check_mmsi(rec["mmsi"])
    name = _six_bit_text(str(rec.get("name", "")), 20)
    loa = float(rec.get("loa_m", 12.0))
    beam = float(rec.get("beam_m", 3.8))
    half_l = min(max(int(round(loa / 2.0)), 0), 511)
    half_b = min(max(int(round(beam / 2.0)), 0), 63)
    a = _encode({"type": 24, "mmsi": mmsi, "partno": 0, "shipname": name}, channel)
    b = _encode({"type": 24, "mmsi": mmsi, "partno": 1, "ship_type": SHIP_TYPE_SAILING,
                 "vendorid": "YSM", "callsign": _six_bit_text(str(rec.get("callsign", "")), 7),
                 "to_bow": half_l, "to_stern": half_l, "to_port": half_b,
                 "to_starboard": half_b}, channel)
    return a + b


def _six_bit_text(text: str, n: int) -> str:
    """Upper case, characters of the AIS six-bit alphabet only, at most ``n`` long."""
    allowed = set("@ABCDEFGHIJKLMNOPQRSTUVWXYZ[\\]^_ !\"#$%&'()*+,-./0123456789:;<=>?")
    return "".join(c if c in allowed else " " for c in text.upper())[:n].rstrip()
