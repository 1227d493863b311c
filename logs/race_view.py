"""The start line and the start numbers of a live session in a rerun recording (plain numbers
in; the recording is ``logs.rerun_view``'s). Entities:

* ``world/start_line`` (LineStrips3D at the waterline, NED) and ``geo/start_line``
  (GeoLineStrings), static;
* ``plots/race/<boat>/<field>`` Scalars on the ``sim_time`` timeline (time to gun, distance to
  the line, time to burn, line bias, distance to the other boat);
* ``race/events`` TextLog: the gun, OCS, a start, overlaps and collisions as they happen.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

PLOTTED = ("time_to_gun_s", "to_line_m", "time_to_burn_s", "bias_deg", "other_distance_m")


def log_start_line(rec: Any, pin_ne: tuple[float, float], committee_ne: tuple[float, float],
                   origin: tuple[float, float]) -> None:
    import rerun as rr
    from yachtsim.logs.frames import ned_to_geodetic

    rec.log("world/start_line", rr.LineStrips3D([[[pin_ne[0], pin_ne[1], 0.0],
                                                   [committee_ne[0], committee_ne[1], 0.0]]],
                                                 colors=[[255, 200, 0]], radii=[0.4]),
            static=True)
    lat, lon, _ = ned_to_geodetic([pin_ne[0], committee_ne[0]], [pin_ne[1], committee_ne[1]],
                                  [0.0, 0.0], origin[0], origin[1], 0.0)
    rec.log("geo/start_line", rr.GeoLineStrings(lat_lon=[[[float(lat[0]), float(lon[0])],
                                                          [float(lat[1]), float(lon[1])]]],
                                                colors=[[255, 200, 0]], radii=[2.0]),
            static=True)


class RaceLog:
    """Scalars and event texts of the start numbers (see the module docstring)."""

    def __init__(self, rec: Any, boat: str = "boat") -> None:
        self.rec = rec
        self.boat = boat
        self.flags: dict[str, bool] = {}

    def log(self, t_s: float, race: Mapping[str, Any]) -> None:
        import rerun as rr

        rec = self.rec
        rec.set_time("sim_time", duration=float(t_s))
        for k in PLOTTED:
            v = race.get(k)
            if isinstance(v, int | float) and v == v:
                rec.log(f"plots/race/{self.boat}/{k}", rr.Scalars(float(v)))
        for flag, on, off in (("gun_fired", "gun", None), ("ocs", "OCS: over the line at the gun",
                                                             "OCS cleared: back behind the line"),
                              ("overlap", "overlapped", "overlap broken"),
                              ("collision", "COLLISION", "collision cleared")):
            v = bool(race.get(flag, False))
            if v != self.flags.get(flag, False):
                text = on if v else off
                if text:
                    rec.log("race/events", rr.TextLog(f"{self.boat}: {text}"))
            self.flags[flag] = v
        if race.get("started_s") is not None and not self.flags.get("started"):
            self.flags["started"] = True
            rec.log("race/events", rr.TextLog(f"{self.boat}: started at {race['started_s']:.1f} s"))
