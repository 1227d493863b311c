"""Helm commands of a live session, from any input, and how they act on the simulation.

One :class:`Command` per user action. Parsers turn a control datagram into commands:

* JSON, one object per datagram (:func:`parse_json`): ``{"rudder_deg": 5}`` (takes the helm:
  the autopilot disengages), ``{"heading_deg": 40}`` / ``{"twa_deg": -42}`` (engage the
  autopilot on a heading / a signed true wind angle; a TWA on the other tack tacks or gybes
  there), ``{"manoeuvre": "tack"}`` (``tack``, ``gybe``, ``bear_away``, ``luff_up``,
  ``head_to_wind``; ``bear_away`` / ``luff_up`` take an optional ``"twa_deg"``, default 20 deg
  further off / closer), ``{"sheet": 0.8}`` (0 released .. 1 trimmed), ``{"autopilot": true}``
  (engage on the present TWA; false: hold the present rudder).
* NMEA 0183 autopilot sentences (:func:`parse_nmea`): APB (heading to steer to the
  destination), HTC / HTD (heading/track control: steering mode R = direct rudder with the
  commanded rudder angle and direction, H or S = heading to steer, T = commanded track,
  M = manual: the autopilot hands over, the rudder is held).

Anything else raises :class:`CommandError` (the session counts it and answers nothing).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

MANOEUVRES = ("tack", "gybe", "bear_away", "luff_up", "head_to_wind")
TURN_STEP_DEG = 20.0  # default change of TWA of bear_away / luff_up without twa_deg
MIN_LUFF_TWA_DEG = 25.0
JSON_KEYS = {"rudder_deg", "heading_deg", "twa_deg", "manoeuvre", "sheet", "autopilot"}


class CommandError(ValueError):
    """A control message that is not a valid command."""


@dataclass(frozen=True)
class Command:
    """``kind``: rudder (value deg), heading (deg true), twa (signed deg), manoeuvre (name in
    ``params["name"]``), sheet (0..1), autopilot (1 on / 0 off), nudge (deg: + turns to
    starboard; the rudder at the helm, the target with the autopilot), centre, quit."""

    kind: str
    value: float = 0.0
    params: dict[str, Any] = field(default_factory=dict)
    source: str = ""


def _finite(v: Any, name: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(float(v)):
        raise CommandError(f"{name} = {v!r}: must be a finite number")
    return float(v)


def parse_json(data: bytes | str, max_rudder_deg: float = 35.0, source: str = "udp"
               ) -> list[Command]:
    """One JSON object -> one command (see the module docstring)."""
    try:
        obj = json.loads(data)
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise CommandError(f"not JSON ({exc.__class__.__name__})") from None
    if not isinstance(obj, dict):
        raise CommandError("not a JSON object")
    unknown = set(obj) - JSON_KEYS
    if unknown:
        raise CommandError(f"unknown key(s) {sorted(unknown)}; allowed {sorted(JSON_KEYS)}")
    main = [k for k in ("rudder_deg", "heading_deg", "manoeuvre", "sheet", "autopilot")
            if k in obj]
    if "twa_deg" in obj and "manoeuvre" not in obj:
        main.append("twa_deg")
    if len(main) != 1:
        raise CommandError("give exactly one of rudder_deg, heading_deg, twa_deg, manoeuvre, "
                           "sheet, autopilot")
    key = main[0]
    if key == "rudder_deg":
        v = _finite(obj[key], key)
        if abs(v) > max_rudder_deg:
            raise CommandError(f"rudder_deg = {v:g}: at most {max_rudder_deg:g} deg either way")
        return [Command("rudder", v, source=source)]
    if key == "heading_deg":
        v = _finite(obj[key], key)
        if not 0.0 <= v <= 360.0:
            raise CommandError(f"heading_deg = {v:g}: must lie in 0..360")
        return [Command("heading", v % 360.0, source=source)]
    if key == "twa_deg":
        v = _finite(obj[key], key)
        if not -180.0 <= v <= 180.0 or v == 0.0:
            raise CommandError(f"twa_deg = {v:g}: must lie in -180..180 (not 0; + = starboard "
                               "tack)")
        return [Command("twa", v, source=source)]
    if key == "sheet":
        v = _finite(obj[key], key)
        if not 0.0 <= v <= 1.0:
            raise CommandError(f"sheet = {v:g}: must lie in 0 (released) .. 1 (trimmed)")
        return [Command("sheet", v, source=source)]
    if key == "autopilot":
        if not isinstance(obj[key], bool):
            raise CommandError("autopilot: must be true or false")
        return [Command("autopilot", 1.0 if obj[key] else 0.0, source=source)]
    name = obj["manoeuvre"]
    if name not in MANOEUVRES:
        raise CommandError(f"manoeuvre = {name!r}: allowed {', '.join(MANOEUVRES)}")
    params: dict[str, Any] = {"name": name}
    if "twa_deg" in obj:
        if name not in ("bear_away", "luff_up", "tack", "gybe"):
            raise CommandError(f"manoeuvre {name}: takes no twa_deg")
        v = _finite(obj["twa_deg"], "twa_deg")
        if not 0.0 < abs(v) <= 180.0:
            raise CommandError(f"twa_deg = {v:g}: |twa_deg| must lie in 0..180")
        params["twa_deg"] = abs(v)
    return [Command("manoeuvre", params=params, source=source)]


def _field(data: list[str], i: int) -> str:
    return data[i].strip() if i < len(data) else ""


def _float_field(data: list[str], i: int, what: str) -> float | None:
    s = _field(data, i)
    if not s:
        return None
    try:
        v = float(s)
    except ValueError:
        raise CommandError(f"{what} = {s!r}: not a number") from None
    if not math.isfinite(v):
        raise CommandError(f"{what} = {s!r}: not finite")
    return v


def _to_true(heading: float, ref: str, variation_deg: float) -> float:
    return (heading + variation_deg) % 360.0 if ref == "M" else heading % 360.0


def parse_nmea(text: str, variation_deg: float = 0.0, max_rudder_deg: float = 35.0,
               source: str = "nmea") -> list[Command]:
    """NMEA 0183 lines (one or more, CR LF separated) -> commands. Checksums are required;
    sentences that are not APB / HTC / HTD raise :class:`CommandError` (so they are counted)."""
    import pynmea2

    out: list[Command] = []
    for line in text.replace("\r", "\n").split("\n"):
        line = line.strip()
        if not line:
            continue
        if "*" not in line:
            raise CommandError(f"{line[:20]!r}: no checksum")
        m = pynmea2.NMEASentence.sentence_re.match(line)
        if not m or not m.group("checksum"):
            raise CommandError(f"{line[:20]!r}: not an NMEA sentence")
        if int(m.group("checksum"), 16) != pynmea2.NMEASentence.checksum(m.group("nmea_str")):
            raise CommandError(f"{line[:20]!r}: bad checksum")
        st = m.group("sentence_type").upper()
        if st.startswith("P") or not st.endswith(","):
            raise CommandError(f"{line[:20]!r}: not an autopilot command (APB, HTC, HTD)")
        typ = st[2:5]
        data = m.group("data").split(",")
        if typ == "APB":  # through pynmea2's class, to be sure of its field order
            try:
                data = [str(x) for x in pynmea2.parse(line, check=True).data]
            except (pynmea2.ParseError, ValueError, AttributeError, TypeError) as exc:
                raise CommandError(f"{line[:20]!r}: {exc.__class__.__name__}") from None
        if typ == "APB":
            # pynmea2 APB fields: ..., 12 heading to steer to destination, 13 its reference
            if _field(data, 0) == "V":
                raise CommandError("APB: status V (data not valid)")
            hts = _float_field(data, 12, "APB heading to steer")
            if hts is None:
                raise CommandError("APB: no heading to steer")
            out.append(Command("heading", _to_true(hts, _field(data, 13) or "M", variation_deg),
                               source=source))
        elif typ in ("HTC", "HTD"):
            out.append(_htc(data, typ, variation_deg, max_rudder_deg, source))
        else:
            raise CommandError(f"{typ or line[:8]!r}: not an autopilot command (APB, HTC, HTD)")
    if not out:
        raise CommandError("empty datagram")
    return out


def _htc(data: list[str], typ: str, variation_deg: float, max_rudder_deg: float,
         source: str) -> Command:
    """HTC / HTD fields: 0 override A/V, 1 commanded rudder angle, 2 its direction L/R,
    3 steering mode (M manual, S stand-alone heading, H heading from an external source,
    T track, R direct rudder), 4 turn mode, 5 rudder limit, 6 off-heading limit, 7 turn radius,
    8 rate of turn (deg/min), 9 heading to steer, 10 off-track limit, 11 commanded track,
    12 heading reference T/M (HTD adds status fields after these)."""
    mode = _field(data, 3)
    limit = _float_field(data, 5, f"{typ} rudder limit")
    rate = _float_field(data, 8, f"{typ} rate of turn")
    ref = _field(data, 12) or "T"
    params: dict[str, Any] = {}
    if rate is not None and rate > 0:
        params["turn_rate_deg_s"] = rate / 60.0
    if mode == "R":
        ang = _float_field(data, 1, f"{typ} commanded rudder angle")
        if ang is None:
            raise CommandError(f"{typ}: mode R without a commanded rudder angle")
        d = _field(data, 2)
        if d not in ("L", "R", ""):
            raise CommandError(f"{typ}: rudder direction {d!r}: L or R")
        val = -abs(ang) if d == "L" else (abs(ang) if d == "R" else ang)
        lim = min(max_rudder_deg, abs(limit)) if limit is not None else max_rudder_deg
        return Command("rudder", max(-lim, min(lim, val)), source=source)
    if mode in ("H", "S"):
        hts = _float_field(data, 9, f"{typ} heading to steer")
        if hts is None:
            raise CommandError(f"{typ}: mode {mode} without a heading to steer")
        return Command("heading", _to_true(hts, ref, variation_deg), params, source=source)
    if mode == "T":
        trk = _float_field(data, 11, f"{typ} commanded track")
        if trk is None:
            raise CommandError(f"{typ}: mode T without a commanded track")
        return Command("heading", _to_true(trk, ref, variation_deg), params, source=source)
    if mode == "M":
        return Command("autopilot", 0.0, source=source)
    raise CommandError(f"{typ}: steering mode {mode!r}: M, S, H, T or R")


def parse_datagram(data: bytes, variation_deg: float = 0.0, max_rudder_deg: float = 35.0
                   ) -> list[Command]:
    """A control-port datagram: NMEA when it starts with ``$`` or ``!``, else JSON."""
    if len(data) > 8192:
        raise CommandError("datagram too long")
    try:
        text = data.decode("ascii" if data[:1] in (b"$", b"!") else "utf-8")
    except UnicodeDecodeError:
        raise CommandError("not text") from None
    if text[:1] in ("$", "!"):
        return parse_nmea(text, variation_deg, max_rudder_deg)
    return parse_json(text, max_rudder_deg)
