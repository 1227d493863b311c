"""The live session loop: one boat stepped at real time, steered by its inputs, seen by race
software (``docs/live.md``).

Each loop turn: poll the inputs (control port, keyboard, peer), apply the commands to the helm,
step the simulation once (fixed RK4 step ``dt``), send what is due (log sample, peer state,
NMEA / AIS, status), then wait for the next absolute deadline (:class:`sim.realtime.Pacer`:
step ``k`` is due at ``t0 + k dt / realtime``; an overrun is counted and the steps after it run
at once until the schedule is met again, a stall of more than 1 s re-anchors it). The clock is
injected (:mod:`sim.live.clock`), so timing behaviour is tested on simulated time.

What a step costs (``step_s``, the turn without the wait) is recorded per step; the session
report gives its median, 99th percentile and maximum against the budget ``dt / realtime``.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

import numpy as np
from yachtsim.forces.constants import DEG
from yachtsim.forces.errors import UserError
from yachtsim.sim.live.clock import WallClock
from yachtsim.sim.live.helm import Helm
from yachtsim.sim.live.inputs import keys_to_commands
from yachtsim.sim.live.livelog import numbers
from yachtsim.sim.live.peer import OtherBoat
from yachtsim.sim.live.start import StartLine, StartWatch, line_status, relation
from yachtsim.sim.realtime import Pacer

KN = 1852.0 / 3600.0


def _f(v: Any) -> float:
    return float(np.asarray(v, dtype=float).reshape(-1)[0])


@dataclass
class SessionConfig:
    realtime: float = 1.0
    epoch_s: float = 0.0  # UTC (POSIX s) of sim time 0
    origin_deg: tuple[float, float] = (59.47, 24.80)
    name: str = "yachtsim"
    mmsi: int = 123456701
    variation_deg: float = 0.0
    status_every_s: float = 0.25
    loa_m: float = 12.0
    beam_m: float = 3.8
    other_name: str = "peer"


class PolarTable:
    """Boat speed (kn) of the VPP polar at (|TWA|, TWS), bilinear (the '% polar' readout)."""

    def __init__(self, twa_deg: np.ndarray, tws_kn: np.ndarray, speed_kn: np.ndarray) -> None:
        self.twa = np.asarray(twa_deg, float)
        self.tws = np.asarray(tws_kn, float)
        self.v = np.asarray(speed_kn, float)  # (n_tws, n_twa)

    def speed_kn(self, twa_deg: float, tws_kn: float) -> float:
        a = abs(float(twa_deg))
        rows = [np.interp(a, self.twa[np.isfinite(r)], r[np.isfinite(r)])
                if np.isfinite(r).sum() >= 2 else math.nan for r in self.v]
        if len(rows) == 1:
            return float(rows[0])
        return float(np.interp(tws_kn, self.tws, np.asarray(rows)))


def polar_table(boat: Any, tws_kn: float) -> PolarTable | None:
    """The VPP polar around the scenario's wind (0.8, 1 and 1.2 x TWS; TWA 30-180 deg every
    6 deg), or None without a VPP."""
    try:
        from yachtsim.sim.api import vpp_forces
        from yachtsim.vpp.grids import solve_polar

        bf = vpp_forces(boat)
        if bf is None or tws_kn < 1.0:
            return None
        tws = (0.8 * tws_kn, tws_kn, 1.2 * tws_kn)
        twa = tuple(range(30, 181, 6))
        p = solve_polar(bf, tws_kn=tws, twa_deg=twa, mode="orc")
        v = np.asarray(p.speed_kn, float).reshape(len(tws), len(twa))
        return PolarTable(np.array(twa, float), np.array(tws), v)
    except (ImportError, ValueError, UserError, AttributeError):
        return None


class LiveSession:
    def __init__(self, setup: Any, config: SessionConfig, *, clock: Any = None,
                 control: Any = None, keyboard: Any = None, peer: Any = None,
                 opponent: Any = None, nmea: Any = None, log: Any = None,
                 start_line: StartLine | None = None, polar: PolarTable | None = None,
                 on_status: Any = None, session_info: dict[str, Any] | None = None) -> None:
        self.setup = setup
        self.sim = setup.sim
        self.cfg = config
        self.clock = clock or WallClock()
        self.control = control
        self.keyboard = keyboard
        self.peer = peer
        self.opponent = opponent
        self.nmea = nmea
        self.log = log
        self.line = start_line
        self.watch = StartWatch(start_line) if start_line is not None else None
        self.polar = polar
        self.on_status = on_status
        self.session_info = session_info or {}
        max_r = float(self.sim.autopilot.g.max_rudder_rad) / DEG
        self.helm = Helm(self.sim, max_rudder_deg=max_r)
        self.stop_requested = False
        self.stop_reason = ""
        self.step_s = array("d")
        self.commands = 0
        self.command_errors = 0
        self.pacer: Pacer | None = None
        self._next_status = -math.inf
        self._last_sync_s = -math.inf
        self.sync_shifts = 0
        self.race: dict[str, Any] = {}
        self.rel: dict[str, Any] | None = None
        self.t_start_s = float(self.sim.t_s)
        self.first_command_t_s: float | None = None

    # ------------------------------------------------------------------ inputs
    def request_stop(self, reason: str = "stopped") -> None:
        self.stop_requested = True
        self.stop_reason = self.stop_reason or reason

    def apply(self, commands: list[Any]) -> None:
        for c in commands:
            if c.kind == "quit":
                self.request_stop("quit (q)")
                continue
            try:
                self.helm.apply(c)
                self.commands += 1
                if self.first_command_t_s is None:
                    self.first_command_t_s = float(self.sim.t_s)
            except ValueError:
                self.command_errors += 1

    def poll_inputs(self) -> None:
        cmds: list[Any] = []
        if self.control is not None:
            cmds += self.control.poll()
        if self.keyboard is not None and self.keyboard.available:
            cmds += keys_to_commands(self.keyboard.poll(), self.helm.nudge_deg)
        if cmds:
            self.apply(cmds)
        if self.peer is not None and self.peer.poll(float(self.sim.t_s)):
            self._follow_master()

    def _follow_master(self) -> None:
        """Follower: keep the sim time within two steps of the master's (pacing shifted)."""
        p = self.peer
        if p.role != "follower" or p.master_t_s is None or self.pacer is None:
            return
        t = float(self.sim.t_s)
        offset = p.master_t_s - t  # > 0: we are behind
        if abs(offset) > 2.0 * self.sim.dt_s and t - self._last_sync_s >= 1.0:
            self.pacer.shift(-offset / self.cfg.realtime)
            self._last_sync_s = t
            self.sync_shifts += 1

    # ------------------------------------------------------------------ outputs
    def own_record(self, obs: dict[str, Any]) -> dict[str, Any]:
        """The own boat as a plain record (``logs.nmea_out`` / ``logs.ais`` fields)."""
        from yachtsim.logs.frames import ned_to_geodetic

        o = {k: _f(v) for k, v in obs.items()}
        lat, lon, _ = ned_to_geodetic(o["north_m"], o["east_m"], 0.0, *self.cfg.origin_deg, 0.0)
        t = float(self.sim.t_s)
        utc = datetime.fromtimestamp(self.cfg.epoch_s + t, tz=UTC)
        o.update(utc=utc, utc_second=utc.second, lat_deg=float(lat), lon_deg=float(lon),
                 variation_deg=self.cfg.variation_deg, mmsi=self.cfg.mmsi, name=self.cfg.name,
                 loa_m=self.cfg.loa_m, beam_m=self.cfg.beam_m)
        return o

    def other_boat(self) -> OtherBoat | None:
        t = float(self.sim.t_s)
        if self.peer is not None and self.peer.alive(t) and self.peer.other is not None:
            return self.peer.other
        if self.opponent is not None:
            return self.opponent.at(t)
        return None

    def _other_state(self, other: OtherBoat, twd_deg: float) -> dict[str, float]:
        from yachtsim.logs.frames import geodetic_to_ned

        n, e, _ = geodetic_to_ned(other.lat_deg, other.lon_deg, 0.0, *self.cfg.origin_deg, 0.0)
        twa = (twd_deg - other.heading_deg + 180.0) % 360.0 - 180.0  # in our wind
        return {"north_m": float(n), "east_m": float(e), "heading_deg": other.heading_deg,
                "cog_deg": other.cog_deg, "sog_kn": other.sog_kn, "speed_kn": other.speed_kn,
                "heel_deg": other.heel_deg, "twa_deg": twa, "rudder_deg": other.rudder_deg}

    def _race(self, o: dict[str, float], other: dict[str, float] | None) -> dict[str, Any]:
        t = float(self.sim.t_s)
        out: dict[str, Any] = {}
        if self.line is not None:
            ls = line_status(self.line, t, o["north_m"], o["east_m"], o["vn_ms"], o["ve_ms"],
                             o["twd_deg"] * DEG)
            w = self.watch.update(t, ls["to_line_m"])
            out.update({k: v for k, v in ls.items() if k != "favoured_end"})
            out["favoured"] = ls["favoured_end"]
            out.update(w)
        self.rel = None
        if other is not None:
            own = {"north_m": o["north_m"], "east_m": o["east_m"],
                   "heading_rad": o["heading_deg"] * DEG, "twa_rad": o["twa_deg"] * DEG}
            oth = {"north_m": other["north_m"], "east_m": other["east_m"],
                   "heading_rad": other["heading_deg"] * DEG, "twa_rad": other["twa_deg"] * DEG}
            rel = relation(own, oth, self.cfg.loa_m, self.cfg.beam_m)
            self.rel = rel
            out.update({"other_distance_m": rel["distance_m"],
                        "other_bearing_deg": rel["bearing_deg"], "overlap": rel["overlap"],
                        "windward": rel["windward"] == "own" if rel["windward"] else None,
                        "keep_clear": rel["keep_clear"] == "own",
                        "opposite_tacks": not rel["same_tack"], "collision": rel["collision"]})
        return out

    def _status(self, o: dict[str, float]) -> dict[str, Any]:
        polar = self.polar.speed_kn(o["twa_deg"], o["tws_kn"]) if self.polar else math.nan
        st = {k: o[k] for k in ("t_s", "speed_kn", "heel_deg", "twa_deg", "awa_deg", "tws_kn",
                                "aws_kn", "rudder_deg", "vmg_kn", "heading_deg", "sog_kn")}
        st["polar_kn"] = polar
        st["polar_pct"] = 100.0 * o["speed_kn"] / polar if polar and polar > 0 else math.nan
        st["helm"] = self.helm.describe()
        st["loa_m"] = self.cfg.loa_m
        st["sheet"] = o.get("sheet", 1.0)
        p = self.pacer
        st["overruns"] = p.overruns if p else 0
        st["control_rx"] = self.control.received if self.control else None
        st["control_invalid"] = self.control.invalid if self.control else None
        st["keyboard"] = bool(self.keyboard is not None and self.keyboard.available)
        st["race"] = dict(self.race)
        st["relation"] = dict(self.rel) if self.rel else None
        if self.peer is not None:
            st["peer"] = "ok" if self.peer.alive(float(self.sim.t_s)) else "waiting"
        return st

    def after_step(self) -> None:
        sim = self.sim
        t = float(sim.t_s)
        sample = sim.k % sim.recorder.every == 0
        nmea_due = self.nmea is not None and self.nmea.due(t)
        status_due = self.on_status is not None and t + 1e-9 >= self._next_status
        if not (sample or nmea_due or status_due):
            return
        obs = sim.observe()
        o = {k: _f(v) for k, v in obs.items()}
        if not all(math.isfinite(o[k]) for k in ("north_m", "east_m", "speed_kn", "heel_deg")):
            raise UserError(f"the simulation diverged at t = {t:.2f} s (dt {sim.dt_s:g} s)")
        other = self.other_boat()
        other_st = self._other_state(other, o["twd_deg"]) if other is not None else None
        rec = self.own_record(obs) if (self.peer is not None and sample) or nmea_due else None
        if sample:
            self.race = self._race(o, other_st)
            if self.log is not None:
                others = {self.cfg.other_name: other_st} if other_st is not None else {}
                self.log.sample(sim, numbers(self.race) if self.race else None, others)
            if self.peer is not None:
                self.peer.send(t, {k: rec[k] for k in (
                    "name", "mmsi", "loa_m", "beam_m", "lat_deg", "lon_deg", "heading_deg",
                    "cog_deg", "sog_kn", "speed_kn", "heel_deg", "twa_deg", "rudder_deg")},
                    self.session_info)
        if nmea_due:
            ais_recs = []
            if other is not None:
                ais_recs.append({"mmsi": other.mmsi, "name": other.name, "lat_deg": other.lat_deg,
                                 "lon_deg": other.lon_deg, "sog_kn": other.sog_kn,
                                 "cog_deg": other.cog_deg, "heading_deg": other.heading_deg,
                                 "utc_second": rec["utc_second"], "loa_m": other.loa_m,
                                 "beam_m": other.beam_m})
            self.nmea.send(t, rec, ais_recs, self.race if self.line is not None or other
                           else None)
        if status_due:
            self._next_status = t + self.cfg.status_every_s
            self.on_status(self._status(o))

    # ------------------------------------------------------------------ the loop
    def turn(self) -> None:
        """One loop turn without the wait: inputs, one step, outputs."""
        self.poll_inputs()
        self.sim.step(self.helm.controls())
        self.after_step()

    def run(self, duration_s: float | None = None) -> dict[str, Any]:
        """Run until ``duration_s`` more of sim time has passed or a stop is requested."""
        sim = self.sim
        clock = self.clock
        self.pacer = pacer = Pacer(sim.dt_s, self.cfg.realtime, clock=clock.now,
                                   sleep=clock.sleep)
        t_end = None if duration_s is None else float(sim.t_s) + float(duration_s)
        k = 0
        self.after_step()  # the first sample / sentences at the start time
        while not self.stop_requested:
            c0 = clock.now()
            self.turn()
            k += 1
            self.step_s.append(clock.now() - c0)
            if t_end is not None and sim.t_s >= t_end - 1e-9:
                self.stop_reason = "duration reached"
                break
            pacer.wait(k)
        return self.report()

    def report(self) -> dict[str, Any]:
        st = np.frombuffer(self.step_s, dtype=float) if len(self.step_s) else np.zeros(0)
        budget = self.sim.dt_s / self.cfg.realtime
        pacing = self.pacer.report() if self.pacer else {}
        pacing.update({
            "steps": int(st.size), "dt_s": self.sim.dt_s, "budget_ms": budget * 1e3,
            "step_median_ms": float(np.median(st) * 1e3) if st.size else None,
            "step_p99_ms": float(np.percentile(st, 99) * 1e3) if st.size else None,
            "step_max_ms": float(st.max() * 1e3) if st.size else None,
            "sync_shifts": self.sync_shifts})
        out: dict[str, Any] = {
            "t_start_s": self.t_start_s, "t_end_s": float(self.sim.t_s),
            "duration_s": float(self.sim.t_s) - self.t_start_s, "stop": self.stop_reason,
            "pacing": pacing, "commands": self.commands, "command_errors": self.command_errors}
        if self.control is not None:
            out["control"] = {"address": f"udp://{self.control.address[0]}:"
                              f"{self.control.address[1]}", "received": self.control.received,
                              "invalid": self.control.invalid,
                              "last_error": self.control.last_error}
        if self.nmea is not None:
            out["nmea"] = {"datagrams": self.nmea.datagrams, "send_errors": self.nmea.errors,
                           "sentences": dict(self.nmea.sent)}
        if self.peer is not None:
            out["peer"] = {"role": self.peer.role, "sent": self.peer.sent,
                           "received": self.peer.received, "invalid": self.peer.invalid,
                           "other": self.peer.other.name if self.peer.other else None}
        if self.watch is not None:
            out["start"] = {"gun_s": self.line.gun_s, "ocs": self.watch.ocs,
                            "started_s": self.watch.started_s,
                            "gun_fired": bool(self.race.get("gun_fired", False))}
        return out
