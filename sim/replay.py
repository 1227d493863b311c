"""Replay of a recorded log and "what if" branches from any instant (issue 8).

    from yachtsim.logs.imports import import_log
    from yachtsim.sim.estimation import estimate_state
    from yachtsim.sim.replay import recorded_run_track, branch, compare_tracks

    track, report = import_log("race.nmea")
    est = estimate_state(track)
    rec = recorded_run_track(track, est)                       # logs track dict (docs/logs.md)
    res = branch(track, est, boat, t0_s=120.0, whatif="tack", duration_s=60.0)
    res.track                                                  # simulated track dict
    res.comparison                                             # gained/lost vs the recording

Branch = the paper's "stop the playback, start a simulation with the actual state as
initial conditions, try a different manoeuvre" (Binns 2008, section 6). The initial state is
the smoothed estimate at the instant (speed through the water, heading, heel, drift angle,
yaw rate, position); the wind is the recorded true wind from that instant on (its smoothed
direction and speed, as a `forces.wind.WindField` whose persistent shifts follow the log);
the estimated current is added to the simulated positions (the simulator's water is still).

WHAT: ``keep-heading`` (a PD helm follows the recorded heading), ``keep-rudder`` (the
recorded rudder angle, when logged), ``tack`` / ``gybe`` (now, then hold the mirrored TWA),
``twa:DEG`` (bear away or luff to |DEG| on the current tack and hold it; ``twa:+DEG`` /
``twa:-DEG`` name the side, + = starboard), or a scenario file (its controller and schedule
run from the estimated state).

Comparisons (simulated minus recorded, at equal times): distance gained along the wind
(towards the wind when the recorded boat was sailing upwind at the branch, |TWA| < 90 deg,
away from it downwind), along a given course, in metres and boat lengths (LOA), and, with a
start line and a gun time, each boat's distance to the line at the gun (positive = behind
the line, on the side away from the wind; negative = over it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any

import numpy as np
from yachtsim.logs.imports.track import KN, Track
from yachtsim.sim.estimation.kalman import EstimatedState
from yachtsim.sim.estimation.manoeuvres import smoothed_twd
from yachtsim.sim.estimation.true_wind import wrap_pi
from yachtsim.sim.live.start import StartLine, line_status

_D2R = math.pi / 180.0
WHATIFS = ("keep-heading", "keep-rudder", "tack", "gybe", "twa:DEG", "SCENARIO.toml")


class ReplayError(ValueError):
    """A replay/branch request that cannot be met (one line; the CLI makes it a UserError)."""


# ---------------------------------------------------------------------------------- time
def parse_time(text: str, track: Track, opt: str = "--branch-at") -> float:
    """TIME as seconds from the start of the log, or an ISO-8601 time (UTC if no offset)."""
    s = str(text).strip()
    try:
        t = float(s)
        if not math.isfinite(t):
            raise ReplayError(f"{opt} = {text}: not a time")
    except ValueError:
        try:
            iso = s[:-1] + "+00:00" if s.endswith("Z") else s
            dt = datetime.fromisoformat(iso)
            if dt.tzinfo is None:
                dt = dt.replace(tzinfo=UTC)
            t = dt.timestamp() - track.epoch_s
        except (ValueError, OverflowError):
            raise ReplayError(
                f"{opt} = {text}: expected seconds from the log start or an ISO-8601 "
                "UTC time such as 2024-05-08T15:40:00Z") from None
    if not (track.t_s[0] <= t <= track.t_s[-1]):
        raise ReplayError(
            f"{opt} = {text}: outside the log (0 to {track.t_s[-1]:.0f} s, "
            f"{_iso(track.epoch_s)} to {_iso(track.epoch_s + track.t_s[-1])})")
    return float(t)


def _iso(epoch_s: float) -> str:
    return datetime.fromtimestamp(epoch_s, tz=UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


# ------------------------------------------------------------------- recorded log -> file
def _deg(a: np.ndarray) -> np.ndarray:
    return np.degrees(np.asarray(a, dtype=float))


def recorded_run_track(track: Track, est: EstimatedState) -> dict[str, np.ndarray]:
    """The recorded track as a logs "track dict" (docs/logs.md): state, wind, pose arrays.

    Values shown: the smoothed estimate (position, heading, heel, speeds, drift angle,
    current, true wind) plus the raw logged values under ``raw_*`` names, and the one-sigma
    uncertainties under ``*_sigma_*``. Pose yaw = heading, roll = heel (0 when not logged).
    """
    stw = np.where(np.isfinite(track.stw_mps), track.stw_mps, est.u_mps)
    heel = np.nan_to_num(est.heel_rad)
    d: dict[str, np.ndarray] = {
        "t_s": est.t_s.copy(),
        "north_m": est.north_m, "east_m": est.east_m,
        "speed_kn": stw / KN, "sog_kn": est.sog_mps / KN, "cog_deg": _deg(est.cog_rad),
        "heading_deg": _deg(est.hdg_rad), "heel_deg": _deg(heel),
        "yaw_rate_deg_s": _deg(est.yaw_rate_rps),
        "leeway_deg": _deg(est.beta_rad),
        "twa_deg": _deg(est.twa_rad), "tws_kn": est.tws_mps / KN, "twd_deg": _deg(est.twd_rad),
        "awa_deg": _deg(track.awa_rad), "aws_kn": track.aws_mps / KN,
        "rudder_deg": _deg(track.rudder_rad),
        "current_n_kn": est.current_n_mps / KN, "current_e_kn": est.current_e_mps / KN,
        "pos_sigma_m": est.pos_sigma_m, "heading_sigma_deg": _deg(est.hdg_sigma_rad),
        "leeway_sigma_deg": _deg(est.beta_sigma_rad),
        "tws_sigma_kn": est.tws_sigma_mps / KN, "twa_sigma_deg": _deg(est.twa_sigma_rad),
        "raw_lat_deg": track.lat_deg, "raw_lon_deg": track.lon_deg,
        "raw_sog_kn": track.sog_mps / KN, "raw_cog_deg": _deg(track.cog_rad),
        "raw_heading_deg": _deg(track.hdg_rad),
        "wind.tws_kn": est.tws_mps / KN, "wind.twd_deg": _deg(est.twd_rad),
        "pose.north_m": est.north_m, "pose.east_m": est.east_m,
        "pose.down_m": np.zeros(est.t_s.size),
        "pose.roll_rad": heel, "pose.pitch_rad": np.nan_to_num(track.pitch_rad),
        "pose.yaw_rad": np.nan_to_num(est.hdg_rad),
    }
    return {k: np.asarray(v, dtype=float) for k, v in d.items()}


# --------------------------------------------------------------------------- the wind
def recorded_wind(est: EstimatedState, t0_s: float, duration_s: float,
                  window_s: float = 60.0, step_s: float = 10.0) -> tuple[float, float, list]:
    """(tws_ms, twd_rad at t0, [(t_rel_s, dtws_ms, dtwd_rad)]) from the smoothed record.

    The recorded true wind is smoothed (circular running mean over ``window_s``) and sampled
    every ``step_s`` from t0; the steps become persistent WindShifts of a WindField.
    """
    t = est.t_s
    twd = smoothed_twd(t, est.twd_rad, window_s)
    tws = est.tws_mps
    fin = np.isfinite(tws)
    if not np.isfinite(twd).any() or not fin.any():
        raise ReplayError("the log has no wind (no apparent or true wind): cannot branch a "
                          "simulation from it")
    cs = np.concatenate([[0.0], np.cumsum(np.where(fin, tws, 0.0))])
    cn = np.concatenate([[0], np.cumsum(fin)])
    lo = np.searchsorted(t, t - window_s / 2)
    hi = np.searchsorted(t, t + window_s / 2, side="right")
    with np.errstate(invalid="ignore", divide="ignore"):
        tws_s = (cs[hi] - cs[lo]) / (cn[hi] - cn[lo])
    ok_d, ok_s = np.isfinite(twd), np.isfinite(tws_s)
    twd_u = np.unwrap(twd[ok_d])

    def at(tt: float) -> tuple[float, float]:
        return (float(np.interp(tt, t[ok_s], tws_s[ok_s])),
                float(np.interp(tt, t[ok_d], twd_u)))

    s0, d0 = at(t0_s)
    shifts = []
    prev_s, prev_d = s0, d0
    k = 1
    while k * step_s <= duration_s + 1e-9 and t0_s + k * step_s <= t[-1]:
        s1, d1 = at(t0_s + k * step_s)
        shifts.append(((k - 1) * step_s, s1 - prev_s, d1 - prev_d))
        prev_s, prev_d = s1, d1
        k += 1
    return s0, d0 % (2 * math.pi), shifts


def make_wind_field(tws_ms: float, twd_rad: float, shifts: list, horizon_s: float,
                    step_s: float = 10.0) -> Any:
    from yachtsim.forces.wind import WindField, WindShift

    return WindField(
        tws_ms=tws_ms, twd_rad=twd_rad, horizon_s=max(horizon_s, 1.0) + 10.0,
        shifts=tuple(WindShift(t_s=a, dtws_ms=b, dtwd_rad=c, rise_s=step_s) for a, b, c in shifts),
    )


# -------------------------------------------------------------------------- the helm
@dataclass
class Helm:
    """A PD helmsman giving the rudder command (rad, + = bow to starboard) each step.

    mode "heading": follow ``heading_of_t(t)``; mode "twa": follow TWA ``target_rad`` reached
    along ``path`` ("tack" through 0, "gybe" through 180 deg) at ``turn_rate_rad_s``; mode
    "rudder": the recorded rudder ``rudder_of_t(t)``.
    """

    mode: str
    kp: float = 1.2  # rad rudder per rad error
    kd: float = 4.0  # rad rudder per rad/s yaw rate
    ki: float = 0.15  # rad rudder per rad s (weather helm); clamped to +-max_integral_rad
    max_integral_rad: float = 12 * _D2R
    dt_s: float = 0.05
    integral: float = 0.0
    max_rudder_rad: float = 30 * _D2R
    turn_rate_rad_s: float = 8 * _D2R
    target_rad: float = 0.0
    start_twa_rad: float = 0.0
    path: str = "direct"
    heading_of_t: Any = None
    rate_of_t: Any = None  # recorded yaw rate (feed-forward of the heading mode)
    use_cog: bool = False  # heading mode steers the course over ground (log without compass)
    rudder_of_t: Any = None

    def command(self, t_s: float, heading: float, yaw_rate: float, twa: float,
                cog: float | None = None) -> float:
        if self.mode == "rudder":
            return float(self.rudder_of_t(t_s))
        if self.mode == "heading":
            steer = cog if (self.use_cog and cog is not None and math.isfinite(cog)) else heading
            err = float(wrap_pi(steer - self.heading_of_t(t_s)))
            r_ref = float(self.rate_of_t(t_s)) if self.rate_of_t is not None else 0.0
            cmd = -self.kp * err - self.kd * (yaw_rate - r_ref) + self._integrate(-err)
        else:
            # ramp the TWA target along the chosen path, so the turn has a rate (and a side)
            if self.path == "gybe":
                cur = twa % (2 * math.pi)
                a0, a1 = self.start_twa_rad % (2 * math.pi), self.target_rad % (2 * math.pi)
            else:
                cur, a0, a1 = twa, self.start_twa_rad, self.target_rad
            span = a1 - a0
            dur = abs(span) / self.turn_rate_rad_s if self.turn_rate_rad_s > 0 else 0.0
            frac = 1.0 if dur <= 0 else min(t_s / dur, 1.0)
            goal = a0 + span * frac
            err = cur - goal
            cmd = self.kp * err - self.kd * yaw_rate + self._integrate(err)
        return float(np.clip(cmd, -self.max_rudder_rad, self.max_rudder_rad))

    def _integrate(self, e: float) -> float:
        """Integral action (only when the error is small: no wind-up during a turn)."""
        if abs(e) < 10 * _D2R:
            self.integral = float(np.clip(self.integral + self.ki * e * self.dt_s,
                                          -self.max_integral_rad, self.max_integral_rad))
        return self.integral


def helm_for(whatif: str, track: Track, est: EstimatedState, t0_s: float) -> Helm | None:
    """The helm of a WHAT (None for a scenario file: its own controller steers)."""
    st = est.at(t0_s)
    twa0 = st["twa_rad"]
    w = whatif.strip().lower()
    if w == "keep-heading":
        t, hu, rr = est.t_s, est.hdg_unwrapped_rad, est.yaw_rate_rps
        fin = np.isfinite(hu) & np.isfinite(rr)
        if not fin.any():
            raise ReplayError("keep-heading: the log has no heading")
        return Helm("heading",
                    heading_of_t=lambda ts: float(np.interp(t0_s + ts, t[fin], hu[fin])),
                    rate_of_t=lambda ts: float(np.interp(t0_s + ts, t[fin], rr[fin])),
                    use_cog=est.heading_source != "compass")
    if w == "keep-rudder":
        r = track.rudder_rad
        fin = np.isfinite(r)
        if fin.sum() < 2:
            raise ReplayError("keep-rudder: the log has no rudder angle (XDR RUDDER / RSA or a "
                              "rudder column)")
        t = track.t_s
        return Helm("rudder", rudder_of_t=lambda ts: float(np.interp(t0_s + ts, t[fin], r[fin])))
    if not math.isfinite(twa0):
        raise ReplayError(f"{whatif}: no true wind angle at {t0_s:.1f} s")
    if w in ("tack", "gybe"):
        if w == "tack" and abs(twa0) > math.pi / 2:
            raise ReplayError(f"tack at TWA {math.degrees(twa0):.0f} deg: the boat is sailing "
                              "downwind; use gybe (or twa:DEG)")
        if w == "gybe" and abs(twa0) < math.pi / 2:
            raise ReplayError(f"gybe at TWA {math.degrees(twa0):.0f} deg: the boat is sailing "
                              "upwind; use tack (or twa:DEG)")
        return Helm("twa", target_rad=-twa0, start_twa_rad=twa0, path=w)
    if w.startswith("twa:"):
        txt = whatif.strip()[4:].strip()
        try:
            val = float(txt) * _D2R
        except ValueError:
            raise ReplayError(f"--whatif {whatif}: expected twa:DEG such as twa:140") from None
        if not 0.0 <= abs(val) <= math.pi:
            raise ReplayError(f"--whatif {whatif}: |DEG| must be at most 180")
        side = math.copysign(1.0, twa0)
        if txt[0] not in "+-":
            target = side * abs(val)
        else:
            target = val
        path = "direct"
        if math.copysign(1.0, target) != side:  # changing side: through the nearer of 0 / 180
            through0 = abs(twa0) + abs(target)
            path = "tack" if through0 <= 2 * math.pi - through0 else "gybe"
        return Helm("twa", target_rad=target, start_twa_rad=twa0, path=path)
    return None


# -------------------------------------------------------------------------- comparison
def compare_tracks(
    rec: dict[str, np.ndarray], sim: dict[str, np.ndarray], twd_rad: float, upwind: bool,
    boat_length_m: float, course_deg: float | None = None,
    start_line: tuple[tuple[float, float], tuple[float, float]] | None = None,
    gun_s: float | None = None, every_s: float = 5.0,
    mark: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """Simulated minus recorded, over the simulated times (both dicts: t_s, north_m, east_m
    on the same timeline). ``start_line`` as two (north, east) points; ``mark`` a (north,
    east) point: the gain towards it is how much closer the simulated boat is."""
    t = sim["t_s"]
    rn = np.interp(t, rec["t_s"], rec["north_m"])
    re_ = np.interp(t, rec["t_s"], rec["east_m"])
    dn, de = sim["north_m"] - rn, sim["east_m"] - re_
    windward = np.array([math.cos(twd_rad), math.sin(twd_rad)])
    along = windward if upwind else -windward
    gained = dn * along[0] + de * along[1]
    out: dict[str, Any] = {
        "along": "upwind (towards the wind)" if upwind else "downwind (away from the wind)",
        "twd_deg": math.degrees(twd_rad) % 360.0,
        "boat_length_m": boat_length_m,
        "distance_gained_m": float(gained[-1]),
        "distance_gained_boat_lengths": float(gained[-1] / boat_length_m),
        "separation_m": float(math.hypot(dn[-1], de[-1])),
        "duration_s": float(t[-1] - t[0]),
    }
    sel = np.unique(np.concatenate([np.flatnonzero(np.isclose(np.mod(t - t[0], every_s), 0.0,
                                                               atol=1e-6)), [t.size - 1]]))
    series = [{"t_s": float(t[i]), "gained_m": float(gained[i]),
               "gained_boat_lengths": float(gained[i] / boat_length_m),
               "separation_m": float(math.hypot(dn[i], de[i]))} for i in sel]
    if course_deg is not None:
        c = course_deg * _D2R
        g_c = dn * math.cos(c) + de * math.sin(c)
        out["course_deg"] = course_deg
        out["course_gained_m"] = float(g_c[-1])
        out["course_gained_boat_lengths"] = float(g_c[-1] / boat_length_m)
        for row, i in zip(series, sel, strict=True):
            row["course_gained_m"] = float(g_c[i])
    if mark is not None:
        d_rec = np.hypot(rn - mark[0], re_ - mark[1])
        d_sim = np.hypot(sim["north_m"] - mark[0], sim["east_m"] - mark[1])
        g_m = d_rec - d_sim
        out["mark_gained_m"] = float(g_m[-1])
        out["mark_gained_boat_lengths"] = float(g_m[-1] / boat_length_m)
        out["mark_distance_m"] = float(d_sim[-1])
        for row, i in zip(series, sel, strict=True):
            row["mark_gained_m"] = float(g_m[i])
    out["series"] = series
    if start_line is not None and gun_s is not None:
        line = StartLine(start_line[0], start_line[1], gun_s)
        res: dict[str, Any] = {"gun_t_s": gun_s}
        for name, tr in (("recorded", rec), ("simulated", sim)):
            tt = tr["t_s"]
            if tt[0] <= gun_s <= tt[-1]:
                n_g = float(np.interp(gun_s, tt, tr["north_m"]))
                e_g = float(np.interp(gun_s, tt, tr["east_m"]))
                res[f"{name}_to_line_m"] = line_status(line, gun_s, n_g, e_g, 0.0, 0.0,
                                                       twd_rad)["to_line_m"]
            else:
                res[f"{name}_to_line_m"] = None
        if res["recorded_to_line_m"] is not None and res["simulated_to_line_m"] is not None:
            res["simulated_closer_m"] = res["recorded_to_line_m"] - res["simulated_to_line_m"]
        out["start"] = res
    return out


# -------------------------------------------------------------------------- the branch
@dataclass
class BranchResult:
    t0_s: float
    whatif: str
    track: dict[str, np.ndarray]  # simulated, on the log's timeline (t_s from log start)
    comparison: dict[str, Any]
    initial: dict[str, float]
    notes: list[str] = field(default_factory=list)
    baseline: BranchResult | None = None  # the same boat from the same instant, BASELINE
    vs_baseline: dict[str, Any] | None = None  # this branch minus the baseline


def _rudder_at(track: Track | None, t0_s: float) -> float:
    if track is None:
        return math.nan
    fin = np.isfinite(track.rudder_rad)
    if fin.sum() < 1:
        return math.nan
    return float(np.interp(t0_s, track.t_s[fin], track.rudder_rad[fin]))


def initial_nav(est: EstimatedState, t0_s: float, track: Track | None = None) -> dict[str, float]:
    """Navigation quantities of the estimated state at ``t0_s`` (SI, radians)."""
    s = est.at(t0_s)
    beta = s["beta_rad"] if math.isfinite(s["beta_rad"]) else 0.0
    u = s["u_mps"] if math.isfinite(s["u_mps"]) else s["sog_mps"]
    return {
        "t_s": t0_s,
        "speed_ms": float(math.hypot(u, u * math.tan(beta))),
        "u_mps": float(u),
        "heading_rad": float(s["hdg_rad"]),
        "heel_rad": float(s["heel_rad"]) if math.isfinite(s["heel_rad"]) else math.nan,
        "beta_rad": float(beta),
        "yaw_rate_rad_s": float(s["yaw_rate_rps"]) if math.isfinite(s["yaw_rate_rps"]) else 0.0,
        "roll_rate_rad_s": float(s["roll_rate_rps"]) if math.isfinite(s["roll_rate_rps"]) else 0.0,
        "rudder_rad": _rudder_at(track, t0_s),
        "north_m": float(s["north_m"]),
        "east_m": float(s["east_m"]),
        "current_n_mps": float(s["current_n_mps"]),
        "current_e_mps": float(s["current_e_mps"]),
        "twa_rad": float(s["twa_rad"]),
        "tws_mps": float(s["tws_mps"]),
    }


def initial_state(nav: dict[str, float], notes: list[str], what: str = "the branch") -> Any:
    """The simulator's ``BoatState`` of :func:`initial_nav` quantities: upright when the heel
    was not logged (a note for ``notes``), the crew on the windward rail upwind and reaching
    (|TWA| < 120 deg), centred downwind, the recorded rudder or amidships."""
    from yachtsim.sim.api import BoatState

    heel0 = nav["heel_rad"]
    if not math.isfinite(heel0):
        heel0 = 0.0
        notes.append(f"heel not logged: {what} starts upright (it settles in a few s)")
    twa0 = nav["twa_rad"]
    crew = math.copysign(1.0, twa0) if math.isfinite(twa0) and abs(twa0) < 2.1 else 0.0
    rud0 = nav["rudder_rad"] if math.isfinite(nav["rudder_rad"]) else 0.0
    return BoatState.from_nav(
        speed_ms=nav["speed_ms"], heading_rad=nav["heading_rad"], heel_rad=heel0,
        drift_rad=nav["beta_rad"], yaw_rate_rad_s=nav["yaw_rate_rad_s"],
        roll_rate_rad_s=nav["roll_rate_rad_s"], north_m=nav["north_m"], east_m=nav["east_m"],
        rudder_rad=rud0, crew=crew,
    )


def branch(
    track: Track, est: EstimatedState, boat: Any, t0_s: float, whatif: str,
    duration_s: float = 60.0, dt_s: float = 0.05, log_every_s: float = 0.5,
    course_deg: float | None = None,
    start_line_latlon: tuple[float, float, float, float] | None = None,
    gun_s: float | None = None, boat_length_m: float | None = None,
    mark_latlon: tuple[float, float] | None = None, sea: str = "orc",
) -> BranchResult:
    """Simulate from the estimated state at ``t0_s`` (see the module docstring); ``sea``
    ("orc" | "flat") is the sea state of the VPP trim tables the branch uses."""
    try:
        from yachtsim.sim.api import Controls, Simulation
    except ImportError as exc:
        raise ReplayError(f"the simulator (sim.api) is not available yet: {exc}") from None
    from pathlib import Path

    from yachtsim.forces.errors import UserError

    remaining = float(track.t_s[-1] - t0_s)
    if remaining <= 0:
        raise ReplayError(f"--branch-at {t0_s:.1f} s: at the end of the log, nothing to compare")
    duration_s = float(min(duration_s, remaining))
    nav = initial_nav(est, t0_s, track)
    notes: list[str] = []
    tws0, twd0, shifts = recorded_wind(est, t0_s, duration_s)
    wind = make_wind_field(tws0, twd0, shifts, duration_s)
    helm = helm_for(whatif, track, est, t0_s)
    if helm is not None and helm.use_cog:
        notes.append("no usable compass in the log: keep-heading steers the recorded course "
                     "over ground (the heading estimate is the COG)")
    if helm is not None:
        helm.dt_s = dt_s
        if math.isfinite(nav["rudder_rad"]) and helm.mode != "rudder":
            helm.integral = float(np.clip(nav["rudder_rad"], -helm.max_integral_rad,
                                          helm.max_integral_rad))
    init = initial_state(nav, notes, "the branch")
    if helm is None:
        p = Path(whatif)
        if not p.is_file():
            raise ReplayError(f"--whatif {whatif}: not one of {', '.join(WHATIFS)} and no such "
                              "scenario file")
        try:
            sim = Simulation.from_scenario(str(p), dt_s=dt_s, sea=sea)
        except UserError as exc:
            raise ReplayError("; ".join(exc.problems)) from None
        sim.env.wind = wind  # the recorded wind, not the scenario's
        sim.set_state(init, t_s=0.0)
        notes.append(f"scenario {p}: its boat, controller and manoeuvres (times from the "
                     "branch instant) run from the estimated state in the recorded wind")
    else:
        sim = Simulation.from_parts(boat, init, wind, controller="none", autotrim=True, dt_s=dt_s,
                                    sea=sea)
    n_steps = int(round(duration_s / dt_s))
    every = max(1, int(round(log_every_s / dt_s)))
    rows: list[dict[str, float]] = []
    cn, ce = nav["current_n_mps"], nav["current_e_mps"]
    if not (math.isfinite(cn) and math.isfinite(ce)):
        cn = ce = 0.0

    def record(ts: float) -> None:
        o = sim.observe()
        row = {k: float(np.asarray(v).reshape(-1)[0]) for k, v in o.items()
               if np.asarray(v).size >= 1 and np.issubdtype(np.asarray(v).dtype, np.number)}
        row["t_s"] = t0_s + ts
        row["north_m"] = row.get("north_m", 0.0) + cn * ts
        row["east_m"] = row.get("east_m", 0.0) + ce * ts
        rows.append(row)

    record(0.0)
    for k in range(1, n_steps + 1):
        if helm is not None:
            o = sim.observe()
            hd = math.radians(float(np.asarray(o["heading_deg"]).reshape(-1)[0]))
            r = math.radians(float(np.asarray(o.get("yaw_rate_deg_s", 0.0)).reshape(-1)[0]))
            twa = math.radians(float(np.asarray(o["twa_deg"]).reshape(-1)[0]))
            cog = (math.radians(float(np.asarray(o["cog_deg"]).reshape(-1)[0]))
                   if "cog_deg" in o else None)
            cmd = helm.command((k - 1) * dt_s, hd, r, twa, cog)
            sim.step(Controls(rudder_rad=cmd))
        else:
            sim.step()
        if k % every == 0 or k == n_steps:
            record(k * dt_s)
    keys = sorted(set().union(*[r.keys() for r in rows]))
    simd = {k: np.array([r.get(k, math.nan) for r in rows]) for k in keys}
    simd["pose.north_m"] = simd["north_m"]
    simd["pose.east_m"] = simd["east_m"]
    simd["pose.down_m"] = np.zeros(len(rows))
    simd["pose.roll_rad"] = np.radians(simd.get("heel_deg", np.zeros(len(rows))))
    simd["pose.pitch_rad"] = np.radians(simd.get("pitch_deg", np.zeros(len(rows))))
    simd["pose.yaw_rad"] = np.radians(simd.get("heading_deg", np.zeros(len(rows))))
    rec = recorded_run_track(track, est)
    from yachtsim.sim.branch_boat import boat_length

    loa = boat_length_m or boat_length(boat)
    line = None
    if start_line_latlon is not None:
        from yachtsim.sim.estimation.kalman import to_local_ned

        la = np.array([start_line_latlon[0], start_line_latlon[2]])
        lo = np.array([start_line_latlon[1], start_line_latlon[3]])
        n_, e_, _ = to_local_ned(la, lo, (est.origin_lat_deg, est.origin_lon_deg))
        line = ((float(n_[0]), float(e_[0])), (float(n_[1]), float(e_[1])))
    mk = _local(est, mark_latlon)
    comp = compare_tracks(rec, simd, twd0, abs(nav["twa_rad"]) < math.pi / 2, loa, course_deg,
                          line, gun_s, mark=mk)
    return BranchResult(t0_s, whatif, simd, comp, nav, notes)


def _local(est: EstimatedState, latlon: tuple[float, float] | None
           ) -> tuple[float, float] | None:
    if latlon is None:
        return None
    from yachtsim.sim.estimation.kalman import to_local_ned

    n_, e_, _ = to_local_ned(np.array([latlon[0]]), np.array([latlon[1]]),
                             (est.origin_lat_deg, est.origin_lon_deg))
    return float(n_[0]), float(e_[0])


BASELINES = ("keep-heading", "keep-twa")


def branch_with_baseline(
    track: Track, est: EstimatedState, boat: Any, t0_s: float, whatif: str,
    baseline: str = "keep-heading", **kw: Any,
) -> BranchResult:
    """`branch` and, from the same instant with the same boat, a baseline: ``keep-heading``
    (the recorded heading, turns and all: the simulated boat doing what the recorded one
    did) or ``keep-twa`` (holding the TWA of the instant). ``vs_baseline`` is the what-if
    minus the baseline along the wind (and the course / mark when given): the boat model's
    own error against the recording cancels there, since both runs share it."""
    res = branch(track, est, boat, t0_s, whatif, **kw)
    b = baseline.strip().lower()
    if b not in BASELINES:
        raise ReplayError(f"--baseline {baseline}: allowed {', '.join(BASELINES)}")
    bw = "keep-heading" if b == "keep-heading" else "twa:" + (
        f"{math.degrees(res.initial['twa_rad']):+.3f}")
    if whatif.strip().lower() == bw:
        res.baseline = None
        res.vs_baseline = None
        res.notes.append(f"the what-if is the baseline ({baseline}): nothing to compare")
        return res
    base = branch(track, est, boat, t0_s, bw, **kw)
    res.baseline = base
    rec = {"t_s": base.track["t_s"], "north_m": base.track["north_m"],
           "east_m": base.track["east_m"]}
    mk = _local(est, kw.get("mark_latlon"))
    res.vs_baseline = compare_tracks(
        rec, res.track, float(np.radians(res.comparison["twd_deg"])),
        res.comparison["along"].startswith("upwind"), res.comparison["boat_length_m"],
        kw.get("course_deg"), mark=mk)
    res.vs_baseline["baseline"] = baseline
    return res
