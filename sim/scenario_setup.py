"""Scenario setup: boat, dynamics, environment, initial state, controllers and events from a
scenario (:func:`setup_scenario`), and the :class:`~yachtsim.sim.simulation.Simulation`
constructors ``from_scenario`` / ``from_parts`` and its ``steady_state`` method."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat, load_boat
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.forces.errors import UserError
from yachtsim.forces.wind import WindField, wrap_angle
from yachtsim.sim.autopilot import AutopilotGains, rudder_authority
from yachtsim.sim.autotrim import default_table
from yachtsim.sim.dynamics import Dynamics, DynOptions, Env, build_dynamics
from yachtsim.sim.environment import make_env, wind_from_section
from yachtsim.sim.from_vpp import beat_angle, trim_table_for, vpp_forces
from yachtsim.sim.manoeuvres import Event
from yachtsim.sim.rudder_log import rudder_table_from_log
from yachtsim.sim.scenario import Scenario, load_scenario
from yachtsim.sim.simulation import Simulation
from yachtsim.sim.state import BoatState
from yachtsim.sim.steady_start import SteadyInfo, _sea, steady_state

__all__ = ["ScenarioSetup", "log_every", "setup_scenario"]


@dataclass
class ScenarioSetup:
    scenario: Scenario
    boat: Boat
    dyn: Dynamics
    sim: Simulation
    info: SteadyInfo | None
    polar_speed_ms: NDArray
    twa0_rad: NDArray
    manoeuvre_t_s: NDArray  # first event time per member (NaN: none)


def log_every(rate_hz: float, dt_s: float) -> int:
    """Steps between two logged samples at ``rate_hz`` ([outputs] rate_hz)."""
    return max(1, int(round(1.0 / (rate_hz * dt_s)))) if rate_hz * dt_s > 1e-12 else 1 << 62


def setup_scenario(scn: Scenario | str, *, dt_s: float | None = None,
                   controller: str | None = None, n: int | None = None,
                   ensemble: bool = True, boat: Boat | None = None,
                   sea: str | None = None) -> ScenarioSetup:
    """Build boat, dynamics, environment, initial state and controllers from a scenario
    (``boat``: an already built boat instead of the scenario's boat file, as a sweep does;
    ``sea`` ("orc" | "flat") overrides the scenario's ``sea`` key)."""
    if not isinstance(scn, Scenario):
        scn = load_scenario(scn)
    if (controller or scn.controller) == "prescribed":
        pr = scn.section("prescribed")
        if "rudder_deg" not in pr and "log" not in pr:
            raise UserError(f"{scn.path}: prescribed is missing: controller 'prescribed' needs "
                            "[prescribed] rudder_deg = [[t_s, deg], ...] or log = FILE "
                            "(this scenario has none; use --controller autopilot)")
    presc_table = None  # a prescribed log is read (and refused) before any solving
    if (controller or scn.controller) == "prescribed" and not pr.get("rudder_deg"):
        presc_table = rudder_table_from_log(pr["log"], scn)
    boat = load_boat(scn.boat_path) if boat is None else boat
    dsec = scn.section("dynamics")
    opts = DynOptions(munk=bool(dsec.get("munk", False)),
                      heave_pitch=bool(dsec.get("heave_pitch", True)),
                      flog_cd=float(dsec.get("flog_cd", DynOptions.flog_cd)))
    bf = vpp_forces(boat, sea or scn.sea)
    dyn = build_dynamics(boat, opts, aero=bf.aero if bf is not None else "build",
                         hydro=bf.hydro if bf is not None else "build")
    dt = float(dt_s if dt_s is not None else scn.dt_s)
    ens = scn.section("ensemble") if ensemble else {}
    members = int(n if n is not None else ens.get("members", 1)) or 1
    rng = np.random.default_rng(int(ens.get("seed", scn.seed)))
    tws_scale = np.ones(members)
    twd_off = np.zeros(members)
    twa_off = np.zeros(members)
    t_off = np.zeros(members)
    turn_rate = None
    if members > 1:
        if ens.get("tws_sd_pct"):
            tws_scale = 1.0 + rng.standard_normal(members) * float(ens["tws_sd_pct"]) / 100
        if ens.get("twd_sd_deg"):
            twd_off = rng.standard_normal(members) * float(ens["twd_sd_deg"]) * DEG
        if ens.get("twa_sd_deg"):
            twa_off = rng.standard_normal(members) * float(ens["twa_sd_deg"]) * DEG
        if ens.get("time_spread_s"):
            lo, hi = ens["time_spread_s"]
            t_off = rng.uniform(lo, hi, members)
        if ens.get("turn_rate_deg_s"):
            lo, hi = ens["turn_rate_deg_s"]
            turn_rate = rng.uniform(lo, hi, members) * DEG
    member_gains: dict[str, NDArray] = {}  # autopilot gains and rudder rate per member
    if members > 1:
        for key in ("kp", "ki", "kd", "rudder_rate_deg_s"):
            if ens.get(key):
                lo, hi = ens[key]
                member_gains[key] = rng.uniform(lo, hi, members)
    wsec = scn.section("wind")
    wind = wind_from_section(wsec, scn.seed, scn.duration_s)
    csec = scn.section("current")
    env = make_env(wind, members, float(csec.get("speed_kn", 0.0)),
                   float(csec.get("toward_deg", 0.0)), tws_scale, twd_off)
    ini = scn.section("initial")
    mode = ini.get("mode", "steady")
    tsec = scn.section("trim")
    trim_fixed = {k: float(tsec[k]) for k in ("flat", "reef", "crew") if k in tsec}
    if "tab_deg" in tsec:
        trim_fixed["tab"] = float(tsec["tab_deg"]) * DEG
    sail = ini.get("sail_set", 0)
    am = dyn.aero_model
    if isinstance(sail, str):
        if sail == "none":
            sail_idx = -1
        else:
            sets = tuple(getattr(am, "sail_sets", ()))
            if am is not None and sail not in sets:
                raise UserError(f"{scn.path}: initial.sail_set = {sail!r}: allowed: "
                                + ", ".join(repr(s) for s in sets + ("none",)))
            sail_idx = sets.index(sail) if sail in sets else 0
    else:
        sets = tuple(getattr(am, "sail_sets", ()))
        if isinstance(sail, bool) or float(sail) != int(sail) or \
                (am is not None and not 0 <= int(sail) < len(sets)):
            names = ", ".join(f"{i} ({s})" for i, s in enumerate(sets))
            raise UserError(f"{scn.path}: initial.sail_set = {sail!r}: allowed: {names}, or "
                            "a sail-set name, or 'none'")
        sail_idx = int(sail)
    tws0 = float(wind.at(0.0)[0])
    twa_spec = ini.get("twa_deg", "beat")
    if isinstance(twa_spec, str) and (mode != "steady" and "heading_deg" in ini
                                      or tws0 < 0.1):
        twa_spec = 0.0 if "heading_deg" in ini else 45.0
    if isinstance(twa_spec, str):
        sgn = -1.0 if twa_spec.startswith("-") else 1.0
        twa_mag = beat_angle(boat, tws0, downwind=twa_spec.endswith("run"),
                             sail_set=max(sail_idx, 0), sea=_sea(dyn))
        twa0 = sgn * twa_mag
    else:
        twa0 = float(twa_spec) * DEG
    twa0 = twa0 + twa_off
    info = None
    twd0 = env.wind_at(0.0)[1]
    if mode == "steady":
        st, info = steady_state(dyn, env, twa0, sail_set=max(sail_idx, 0),
                                refine=bool(ini.get("refine", True)), trim=trim_fixed or None)
        polar = info.speed_ms
        if sail_idx < 0:
            st.act["sail_set"][:] = -1
        st.eta[:, 0] += float(ini.get("north_m", 0.0))  # where the file puts the boat
        st.eta[:, 1] += float(ini.get("east_m", 0.0))
    else:
        heading = ini.get("heading_deg")
        psi = np.mod(twd0 - twa0, 2 * np.pi) if heading is None else \
            np.full(members, float(heading) * DEG)
        twa0 = np.asarray(np.broadcast_to(wrap_angle(twd0 - psi), (members,)))
        side = np.where(twa0 >= 0, 1.0, -1.0)
        spd = float(ini.get("speed_kn", 0.0)) * KNOT if mode == "explicit" else 0.0
        st = BoatState.from_nav(
            speed_ms=spd, heading_rad=psi, heel_rad=float(ini.get("heel_deg", 0.0)) * DEG,
            drift_rad=float(ini.get("drift_deg", 0.0)) * DEG,
            yaw_rate_rad_s=float(ini.get("yaw_rate_deg_s", 0.0)) * DEG,
            rudder_rad=float(ini.get("rudder_deg", 0.0)) * DEG,
            flat=float(ini.get("flat", trim_fixed.get("flat", 1.0))),
            reef=float(ini.get("reef", trim_fixed.get("reef", 1.0))),
            crew=side * float(ini.get("crew", trim_fixed.get("crew", 0.0))),
            sheet=float(ini.get("sheet", 1.0)), tab_rad=float(ini.get("tab_deg", 0.0)) * DEG,
            north_m=float(ini.get("north_m", 0.0)), east_m=float(ini.get("east_m", 0.0)),
            sail_set=sail_idx, n=members)
        if env.has_current:  # the given speed is through the water: add the current
            from yachtsim.forces.wind import rotation_body_to_ned

            rot = rotation_body_to_ned(st.eta[:, 3:6])
            st.nu[:, 0:3] += np.einsum("nji,nj->ni", rot, env.current_ned_ms)
        polar = np.full(members, spd)
        if (mode == "rest" or spd == 0.0) and tws0 > 0.1:
            try:
                _, pinfo = steady_state(dyn, env, twa0, sail_set=max(sail_idx, 0))
                polar = pinfo.speed_ms
            except (UserError, ValueError, np.linalg.LinAlgError):
                polar = np.full(members, np.nan)
    # controller
    asec = scn.section("autopilot")
    gains = AutopilotGains(kp=member_gains.get("kp", float(asec.get("kp", AutopilotGains.kp))),
                           ki=member_gains.get("ki", float(asec.get("ki", AutopilotGains.ki))),
                           kd=member_gains.get("kd", float(asec.get("kd", AutopilotGains.kd))),
                           turn_rate_deg_s=float(asec.get("turn_rate_deg_s", 10.0)),
                           turn_accel_deg_s2=float(asec.get("turn_accel_deg_s2", 6.0)),
                           u_ref_ms=float(np.nanmean(polar)) if np.any(np.isfinite(polar))
                           and np.nanmean(polar) > 0.5 else 3.0,
                           max_rudder_rad=min(30.0 * DEG, (boat.rudder.max_angle_deg if
                                                           boat.rudder else 35.0) * DEG),
                           yaw_accel_per_v2=rudder_authority(dyn))
    ctl = controller or scn.controller
    acts = scn.section("actuators")
    over: dict[str, dict[str, float]] = {}
    for key, val in acts.items():
        name, _, prop = key.partition("_")
        prop = "rate" if prop == "rate" else "lag_s"
        v = float(val) * (DEG if name in ("rudder", "tab") and prop == "rate" else 1.0)
        over.setdefault(name, {})[prop] = v
    if "rudder_rate_deg_s" in member_gains:
        over.setdefault("rudder", {})["rate"] = member_gains["rudder_rate_deg_s"] * DEG
    auto = bool(tsec.get("auto", True))
    table = trim_table_for(boat, tws0, _sea(dyn), sail_set=max(sail_idx, 0)) \
        if auto and am is not None and tws0 > 0.1 else (default_table() if auto else None)
    if table is not None and mode == "steady" and table.source != "default":
        tmp = Simulation(dyn, st.select(slice(0, 1)), make_env(wind, 1), dt_s=dt,
                         autotrim=False, controller="none")
        awa0 = float(tmp._quick_obs()["awa"][0])
        crew_w = float(st.act["crew"][0]) * (1.0 if awa0 >= 0 else -1.0)
        table = table.with_point(tws0, awa0, float(st.act["flat"][0]),
                                 float(st.act["reef"][0]), crew_w)
    events: list[Event] = []
    for m in scn.manoeuvres:
        params = {k: v for k, v in m.items() if k not in ("type", "t_s")}
        events.append(Event(type=m["type"], t_s=float(m["t_s"]) + t_off, params=params))
    if ctl == "prescribed":
        pr = scn.section("prescribed")
        tab = pr.get("rudder_deg") or presc_table or rudder_table_from_log(pr["log"], scn)
        events = [e for e in events if e.type not in ("tack", "gybe", "bear_away", "luff_up",
                                                      "course", "heading", "head_to_wind",
                                                      "zigzag", "rudder", "rudder_table",
                                                      "autopilot")] + \
            [Event(type="rudder_table", t_s=float(pr.get("start_s", 0.0)) + t_off * 0,
                   params={"table": tab})]
        # head-to-wind sheet release still follows the TWA schedule of the autopilot version
        for m in scn.manoeuvres:
            if m["type"] == "head_to_wind":
                events.append(Event(type="release_sheets", t_s=float(m["t_s"]) + t_off + 4.0))
    rate_hz = float(scn.section("outputs").get("rate_hz", 10.0))
    sim = Simulation(dyn, st, env, dt_s=dt, gains=gains,
                     autopilot_mode=asec.get("mode", "twa"),
                     controller="none" if ctl == "none" else "autopilot",
                     autotrim=table, events=events, trim=trim_fixed or None,
                     actuator_overrides=over,
                     record_every=min(log_every(rate_hz, dt), max(1, int(round(0.1 / dt)))),
                     name=scn.name)
    if turn_rate is not None:
        sim.autopilot.turn_rate = turn_rate
    if "twa_deg" in asec or "heading_deg" in asec:
        sim.events.insert(0, Event(type="autopilot", t_s=np.zeros(members),
                                   params={k: asec[k] for k in ("twa_deg", "heading_deg")
                                           if k in asec}))
    t_m = np.full(members, np.nan)
    if events:
        t_m = np.min(np.stack([e.t_s for e in events]), axis=0)
    return ScenarioSetup(scenario=scn, boat=boat, dyn=dyn, sim=sim, info=info,
                         polar_speed_ms=np.asarray(polar, float),
                         twa0_rad=np.broadcast_to(np.asarray(twa0, float), (members,)).copy(),
                         manoeuvre_t_s=t_m)


def _from_scenario(cls, path, dt_s: float | None = None, controller: str | None = None,
                   n: int | None = None, sea: str | None = None) -> Simulation:
    return setup_scenario(path, dt_s=dt_s, controller=controller, n=n, sea=sea).sim


def _from_parts(cls, boat: Boat | str, state: BoatState, wind: WindField | Env | float,
                controller: str = "autopilot-twa", target_deg: float | None = None,
                autotrim: bool = True, dt_s: float = 0.02, current_kn: float = 0.0,
                current_toward_deg: float = 0.0, gains: AutopilotGains | None = None,
                sea: str = "orc") -> Simulation:
    if not isinstance(boat, Boat):
        boat = load_boat(boat)
    bf = vpp_forces(boat, sea)
    dyn = build_dynamics(boat, aero=bf.aero if bf is not None else "build",
                         hydro=bf.hydro if bf is not None else "build")
    if isinstance(wind, Env):
        env = wind
    else:
        wf = wind if isinstance(wind, WindField) else WindField(tws_ms=float(wind))
        env = make_env(wf, state.n, current_kn, current_toward_deg)
    mode = "heading" if controller == "autopilot-heading" else "twa"
    table = None
    if autotrim:
        tws0 = float(env.wind_at(0.0)[0][0])
        sset = int(state.act["sail_set"][0]) if "sail_set" in state.act else 0
        table = trim_table_for(boat, tws0, _sea(dyn), sail_set=max(sset, 0)) \
            if dyn.aero_model is not None else default_table()
    sim = cls(dyn, state, env, dt_s=dt_s, gains=gains, autopilot_mode=mode,
              controller="none" if controller == "none" else "autopilot", autotrim=table)
    if target_deg is not None:
        key = "heading_deg" if mode == "heading" else "twa_deg"
        sim.events.append(Event(type="autopilot", t_s=np.zeros(state.n),
                                params={key: target_deg}))
    return sim


Simulation.from_scenario = classmethod(_from_scenario)  # type: ignore[attr-defined]
Simulation.from_parts = classmethod(_from_parts)  # type: ignore[attr-defined]


def _steady(self, twa_deg: float, refine: bool = True) -> BoatState:
    st, _ = steady_state(self.dyn, self.env, twa_deg * DEG, refine=refine)
    return st


Simulation.steady_state = _steady  # type: ignore[attr-defined]
