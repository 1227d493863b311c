"""Start-line tactics and the relation between two boats (the paper's purpose: start training).

Plain functions of positions in the local NED frame (metres) and angles in radians.

Start line: the pin and committee-boat ends and a gun time. The *course side* is the side the
true wind blows from. Per boat:

* ``to_line_m``: perpendicular distance to the line (the infinite line through the two ends),
  + = on the pre-start side, - = over the line (on the course side).
* ``time_to_line_s``: ``to_line_m`` over the velocity component towards the course side
  (None when the boat is not closing on the line at 0.1 m/s or more).
* ``time_to_burn_s``: ``time_to_gun_s - time_to_line_s``: the time to spare if the boat sailed
  straight at the line now (> 0: early, bear away or slow down; < 0: late).
* ``bias_deg``: the line's angle to the square of the wind: + = the committee-boat end lies
  upwind (favoured), - = the pin end is favoured; ``bias_m`` is the gain of starting at the
  favoured end, ``length * sin(|bias|)``.
* ``ocs``: over the line at the gun (latched by :class:`StartWatch` until the boat has dipped
  back behind the line), ``started`` once it then crosses.

Two boats (racing rules of sailing, part 2 definitions, simplified to hull rectangles of
length ``loa`` and beam ``beam`` on the headings):

* same tack or opposite tacks from the signs of their TWA (starboard tack: TWA > 0);
* *clear astern*: the boat is behind a line abeam through the other's transom (centre offset
  along the other's heading below ``-loa``); *overlapped*: same tack, neither clear astern;
* *windward* / *leeward* of an overlap: the boat on the side the wind comes from;
* the boat that must keep clear: port tack (RRS 10), else windward (RRS 11) when overlapped,
  else the boat clear astern (RRS 12);
* *collision*: the two hull rectangles intersect (separating-axis test).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class StartLine:
    pin_ne: tuple[float, float]  # (north_m, east_m)
    committee_ne: tuple[float, float]
    gun_s: float

    @property
    def length_m(self) -> float:
        return math.hypot(self.committee_ne[0] - self.pin_ne[0],
                          self.committee_ne[1] - self.pin_ne[1])

    def to_dict(self) -> dict[str, float]:
        return {"pin_north_m": self.pin_ne[0], "pin_east_m": self.pin_ne[1],
                "committee_north_m": self.committee_ne[0],
                "committee_east_m": self.committee_ne[1], "gun_s": self.gun_s}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> StartLine:
        return cls((float(d["pin_north_m"]), float(d["pin_east_m"])),
                   (float(d["committee_north_m"]), float(d["committee_east_m"])),
                   float(d["gun_s"]))


def start_line_from_scenario(scn: Any, origin: tuple[float, float] | None = None
                             ) -> StartLine | None:
    """The scenario's ``[start]`` line in its local frame (None without one): ``pin_m`` /
    ``committee_m`` as [north_m, east_m], or ``pin_deg`` / ``committee_deg`` as [lat, lon]
    about ``origin`` (default: the scenario's ``outputs.origin_lat_deg`` / ``_lon_deg``).
    A line that is not 5 to 5000 m long, or an end more than 50 km away, is a UserError."""
    from yachtsim.forces.errors import UserError

    sec = scn.section("start")
    if not sec:
        return None
    if origin is None:
        from yachtsim.sim.logging import DEFAULT_ORIGIN_DEG

        out = scn.section("outputs")
        origin = (float(out.get("origin_lat_deg", DEFAULT_ORIGIN_DEG[0])),
                  float(out.get("origin_lon_deg", DEFAULT_ORIGIN_DEG[1])))
    ends = []
    for end in ("pin", "committee"):
        if f"{end}_m" in sec:
            n, e = (float(x) for x in sec[f"{end}_m"])
        else:
            from yachtsim.logs.frames import geodetic_to_ned

            lat, lon = (float(x) for x in sec[f"{end}_deg"])
            if not (-90 <= lat <= 90 and -180 <= lon <= 180):  # as outputs.origin_*_deg
                raise UserError(f"{scn.path}: start.{end}_deg = {sec[f'{end}_deg']}: [lat, lon] "
                                "in degrees, latitude between -90 and 90, longitude between "
                                "-180 and 180")
            nn, ee, _ = geodetic_to_ned(lat, lon, 0.0, origin[0], origin[1], 0.0)
            n, e = float(nn), float(ee)
            if math.hypot(n, e) > 50_000:
                raise UserError(f"{scn.path}: start.{end}_deg = {sec[f'{end}_deg']}: "
                                f"{math.hypot(n, e) / 1000:.0f} km from the origin (outputs."
                                "origin_lat_deg/origin_lon_deg); at most 50 km")
        ends.append((n, e))
    length = math.hypot(ends[1][0] - ends[0][0], ends[1][1] - ends[0][1])
    if not 5.0 <= length <= 5000.0:
        raise UserError(f"{scn.path}: start: the line is {length:.1f} m long; allowed 5 to "
                        "5000 m")
    return StartLine(ends[0], ends[1], float(sec.get("gun_s", 0.0)))


def _course_normal(line: StartLine, twd_rad: float) -> np.ndarray:
    """Unit normal of the line pointing to the course side (towards the wind)."""
    d = np.array([line.committee_ne[0] - line.pin_ne[0], line.committee_ne[1] - line.pin_ne[1]])
    nrm = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-9)
    wind = np.array([math.cos(twd_rad), math.sin(twd_rad)])
    return nrm if nrm @ wind >= 0 else -nrm


def line_status(line: StartLine, t_s: float, north_m: float, east_m: float, vn_ms: float,
                ve_ms: float, twd_rad: float) -> dict[str, Any]:
    """The start numbers of one boat at one instant (see the module docstring)."""
    nrm = _course_normal(line, twd_rad)
    to_line = -((north_m - line.pin_ne[0]) * nrm[0] + (east_m - line.pin_ne[1]) * nrm[1])
    closing = vn_ms * nrm[0] + ve_ms * nrm[1]
    to_gun = line.gun_s - t_s
    ttl = to_line / closing if closing >= 0.1 and to_line >= 0 else None
    burn = to_gun - ttl if ttl is not None else None
    # bias: + when the committee end is upwind of the pin end (along the wind)
    wind = np.array([math.cos(twd_rad), math.sin(twd_rad)])
    d = np.array([line.committee_ne[0] - line.pin_ne[0], line.committee_ne[1] - line.pin_ne[1]])
    length = float(np.hypot(*d))
    upwind = float(d @ wind)
    bias = math.asin(max(-1.0, min(1.0, upwind / max(length, 1e-9))))
    return {"time_to_gun_s": to_gun, "to_line_m": float(to_line), "time_to_line_s": ttl,
            "time_to_burn_s": burn, "bias_deg": math.degrees(bias),
            "bias_m": length * math.sin(abs(bias)),
            "favoured_end": "committee" if bias > 0 else ("pin" if bias < 0 else "square")}


class StartWatch:
    """Follows one boat through the gun: OCS at the gun (latched until it has dipped back
    behind the line) and the start (crossing the line after the gun while not OCS)."""

    def __init__(self, line: StartLine) -> None:
        self.line = line
        self.ocs = False
        self.started_s: float | None = None
        self._judged = False
        self._prev: float | None = None

    def update(self, t_s: float, to_line_m: float) -> dict[str, Any]:
        gun = self.line.gun_s
        if not self._judged and t_s >= gun:
            self._judged = True
            self.ocs = to_line_m < 0.0
        elif self._judged:
            if self.ocs and to_line_m > 0.0:
                self.ocs = False  # dipped back: may now start
            elif (self.started_s is None and not self.ocs and self._prev is not None
                  and self._prev >= 0.0 > to_line_m):
                self.started_s = t_s
        self._prev = to_line_m
        return {"ocs": self.ocs, "started_s": self.started_s, "gun_fired": self._judged}


# --------------------------------------------------------------------- two boats
def _corners(n: float, e: float, psi: float, loa: float, beam: float) -> np.ndarray:
    f = np.array([math.cos(psi), math.sin(psi)])
    s = np.array([-math.sin(psi), math.cos(psi)])
    c = np.array([n, e])
    hl, hb = 0.5 * loa, 0.5 * beam
    return np.array([c + hl * f + hb * s, c + hl * f - hb * s, c - hl * f - hb * s,
                     c - hl * f + hb * s])


def hulls_intersect(a: tuple[float, float, float], b: tuple[float, float, float], loa_a: float,
                    beam_a: float, loa_b: float, beam_b: float) -> bool:
    """Separating-axis test of two hull rectangles ``(north, east, heading)``."""
    pa = _corners(*a, loa_a, beam_a)
    pb = _corners(*b, loa_b, beam_b)
    for psi in (a[2], b[2]):
        for ax in (np.array([math.cos(psi), math.sin(psi)]),
                   np.array([-math.sin(psi), math.cos(psi)])):
            ra, rb = pa @ ax, pb @ ax
            if ra.max() < rb.min() or rb.max() < ra.min():
                return False
    return True


def relation(own: dict[str, float], other: dict[str, float], loa_m: float, beam_m: float,
             other_loa_m: float | None = None, other_beam_m: float | None = None
             ) -> dict[str, Any]:
    """The relation of ``own`` to ``other``; each a dict with ``north_m``, ``east_m``,
    ``heading_rad`` and ``twa_rad``. Returns distance, bearing, tacks, overlap, windward,
    who keeps clear and the collision flag."""
    lo = other_loa_m or loa_m
    bo = other_beam_m or beam_m
    dn = other["north_m"] - own["north_m"]
    de = other["east_m"] - own["east_m"]
    dist = math.hypot(dn, de)
    ha, hb = own["heading_rad"], other["heading_rad"]
    tack_a = "starboard" if own["twa_rad"] >= 0 else "port"
    tack_b = "starboard" if other["twa_rad"] >= 0 else "port"
    # offsets along each boat's heading, and own's lateral offset of the other (+ = starboard)
    ahead_of_own = dn * math.cos(ha) + de * math.sin(ha)  # other ahead of own (> 0)
    own_ahead_of_other = -(dn * math.cos(hb) + de * math.sin(hb))
    lateral = -dn * math.sin(ha) + de * math.cos(ha)
    other_clear_astern = ahead_of_own < -0.5 * (loa_m + lo)
    own_clear_astern = own_ahead_of_other < -0.5 * (loa_m + lo)
    same = tack_a == tack_b
    overlap = same and not other_clear_astern and not own_clear_astern
    windward = None
    if overlap:
        # the wind comes from own's starboard side on starboard tack: other to starboard
        # (lateral > 0) is then to windward
        other_to_windward = (lateral > 0) == (tack_a == "starboard")
        windward = "other" if other_to_windward else "own"
    if not same:
        keep_clear = "own" if tack_a == "port" else "other"
        rule = "10 port/starboard"
    elif overlap:
        keep_clear = "own" if windward == "own" else "other"
        rule = "11 windward/leeward"
    else:
        keep_clear = "own" if own_clear_astern else "other"
        rule = "12 clear astern"
    collision = dist < 0.5 * (math.hypot(loa_m, beam_m) + math.hypot(lo, bo)) and \
        hulls_intersect((own["north_m"], own["east_m"], ha),
                        (other["north_m"], other["east_m"], hb), loa_m, beam_m, lo, bo)
    return {"distance_m": dist, "bearing_deg": math.degrees(math.atan2(de, dn)) % 360.0,
            "own_tack": tack_a, "other_tack": tack_b, "same_tack": same, "overlap": overlap,
            "windward": windward, "own_clear_astern": own_clear_astern,
            "other_clear_astern": other_clear_astern, "keep_clear": keep_clear, "rule": rule,
            "collision": collision}
