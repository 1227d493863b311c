"""The simulation object: state + dynamics + environment + controllers, stepped with RK4.

See ``docs/sim.md`` for the public API (re-exported by :mod:`sim.api`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.forces.wind import relative_air_components, relative_air_xy1, rotation_body_to_ned
from yachtsim.sim import actuators as act_mod
from yachtsim.sim.autopilot import Autopilot, AutopilotGains
from yachtsim.sim.autotrim import TrimTable, default_table
from yachtsim.sim.dynamics import Dynamics, Env, act_rows, current_rows
from yachtsim.sim.integrator import step_members
from yachtsim.sim.kinematics import wrap_pi
from yachtsim.sim.manoeuvres import (
    AP,
    FIXED,
    TABLE,
    ZIGZAG,
    Event,
    apply_events,
    new_control_state,
    zigzag_rudder,
)
from yachtsim.sim.state import BoatState


def fast_apparent_wind(tws, twd, eta, nu, ce) -> tuple[NDArray, NDArray]:
    """(AWS, AWA) at the body point ``ce`` (3,) including the boat's rotation: the body x-y
    components of ``forces.wind.apparent_wind_body`` (a float path for one boat)."""
    if eta.shape[0] == 1:
        e, n = eta[0], nu[0]
        vx, vy = relative_air_xy1(float(tws[0]), float(twd[0]), float(e[3]), float(e[4]),
                                  float(e[5]), float(n[0]), float(n[1]), float(n[3]),
                                  float(n[4]), float(n[5]), float(ce[0]), float(ce[1]),
                                  float(ce[2]), -float(e[2]))
        return np.array([math.hypot(vx, vy)]), np.array([math.atan2(-vy, -vx)])
    vx, vy, _vz, _h = relative_air_components(tws, twd, eta[:, 3:6], nu, ce, -eta[:, 2])
    return np.hypot(vx, vy), np.arctan2(-vy, -vx)


CROSSING_S = (2.0, 6.0)
"""Shortest and longest time (s) the sails take to cross from one side to the other."""


def crossing_side(side: NDArray, awa: NDArray, aws: NDArray, dt: float, boom_m: float
                  ) -> NDArray:
    """The sails' side after ``dt``: +1 set for starboard tack (wind from starboard, sails to
    port), -1 for port tack, in between while they cross. When the apparent wind changes
    side (a tack through head to wind, a gybe through dead downwind) the sails follow it
    across in ``clip(4 E / AWS, 2 s, 6 s)`` (the wind blows the boom's length E across; the
    crew helps them over in light air): slower in a gybe's weak apparent wind than in a
    tack."""
    target = np.where(awa >= 0.0, 1.0, -1.0)
    t_cross = np.clip(4.0 * boom_m / np.maximum(aws, 1e-3), *CROSSING_S)
    step = 2.0 * dt / t_cross
    return side + np.clip(target - side, -step, step)


def drawing(act: dict[str, NDArray]) -> dict[str, NDArray]:
    """The actuator values the force model sees: while the sails cross (abs(side) < 1) they
    draw only in proportion abs(side) and flog for the rest (the sheet's flogging model)."""
    side = act.get("side")
    if side is None or bool(np.all(np.abs(side) >= 1.0)):
        return act
    out = dict(act)
    out["sheet"] = act["sheet"] * np.abs(side)
    return out


@dataclass
class Controls:
    """Commands for one step; ``None`` = from the controller / auto-trim. Broadcast to (n,).

    Angles in degrees (``rudder_deg``, ``tab_deg``, ``cant_deg``, like the rest of the API) or
    radians (``rudder_rad`` ...); giving both forms of one angle is an error (ValueError).
    ``crew`` is the windward fraction (1 = all crew fully to windward, ``docs/conventions.md``)
    and ``cant`` the canting-keel angle to windward;
    ``sheet`` 1 = trimmed, 0 = released; ``sail_set`` an index of the aero model's sail sets
    (-1: no sails).
    """

    rudder_rad: Any = None
    tab_rad: Any = None
    flat: Any = None
    reef: Any = None
    crew: Any = None
    sheet: Any = None
    sail_set: Any = None
    cant_rad: Any = None
    rudder_deg: Any = None
    tab_deg: Any = None
    cant_deg: Any = None

    def __post_init__(self) -> None:
        for name in ("rudder", "tab", "cant"):
            deg = getattr(self, name + "_deg")
            if deg is None:
                continue
            if getattr(self, name + "_rad") is not None:
                raise ValueError(f"Controls: give {name}_deg or {name}_rad, not both")
            setattr(self, name + "_rad", np.asarray(deg, dtype=float) * DEG)
            setattr(self, name + "_deg", None)


@dataclass
class Recorder:
    every: int = 1
    rows: list[dict[str, NDArray]] = field(default_factory=list)

    def arrays(self) -> dict[str, NDArray]:
        """field -> (n_samples, n_boats) arrays (``t_s`` is (n_samples,))."""
        if not self.rows:
            return {}
        keys = self.rows[0].keys()
        return {k: np.array([r[k] for r in self.rows]) for k in keys}


class Simulation:
    """n boats stepped together (``n = 1`` for one boat)."""

    def __init__(self, dyn: Dynamics, state: BoatState, env: Env, *, dt_s: float = 0.02,
                 gains: AutopilotGains | None = None, autopilot_mode: str = "twa",
                 controller: str = "autopilot", autotrim: TrimTable | None | bool = True,
                 events: list[Event] | None = None, trim: dict[str, float] | None = None,
                 actuator_overrides: dict[str, dict[str, float]] | None = None,
                 record_every: int | None = None, name: str = "boat") -> None:
        self.dyn = dyn
        self.env = env
        self.dt_s = float(dt_s)
        self.name = name
        self.n = state.n
        self.k = 0
        self.t0 = 0.0
        self.specs = act_mod.with_overrides(act_mod.default_specs(dyn.boat),
                                            actuator_overrides or {})
        g = gains or AutopilotGains(max_rudder_rad=self.specs["rudder"].hi)
        self.autopilot = Autopilot(self.n, g, autopilot_mode)
        if autotrim is True:
            autotrim = default_table()
        self.trim_table: TrimTable | None = autotrim or None
        self.events = list(events or [])
        trim = trim or {}
        st = state.copy()
        self._fill_state(st)
        self.state = st
        cmd = {k: v.copy() for k, v in st.act.items()}
        cmd["flat_w"] = np.full(self.n, float(trim.get("flat", 1.0))) if "flat" in trim \
            else st.act["flat"].copy()
        cmd["reef_w"] = np.full(self.n, float(trim.get("reef", 1.0))) if "reef" in trim \
            else st.act["reef"].copy()
        obs = self._quick_obs()
        side = np.where(obs["awa"] >= 0, 1.0, -1.0)
        st.act.setdefault("side", side.copy())
        cmd["crew_w"] = np.full(self.n, float(trim["crew"])) if "crew" in trim \
            else st.act["crew"] * side
        cmd["cant_w"] = st.act["cant"] * side
        self.cs = new_control_state(self.n, cmd, self.trim_table is not None)
        if controller == "none":
            self.cs.mode[:] = FIXED
            self.cs.rudder_fixed = st.act["rudder"].copy()
        self.autopilot.reset(obs["twa"], self.state.eta[:, 5], st.act["rudder"],
                             self.speed_ms())
        self.recorder = Recorder(every=record_every or max(1, int(round(0.1 / self.dt_s))))
        rig = dyn.boat.rig
        self._boom_m = float(rig.e_m) if rig is not None else 4.0

    # ------------------------------------------------------------------ state
    def _fill_state(self, st: BoatState) -> None:
        eta = st.eta
        bad = ~np.isfinite(eta[:, 2])
        eta[bad, 2] = self.dyn.restoring.down0_m
        for k, v in (("rudder", 0.0), ("tab", 0.0), ("flat", 1.0), ("reef", 1.0),
                     ("crew", 0.0), ("sheet", 1.0), ("cant", 0.0)):
            st.act.setdefault(k, np.full(st.n, v))
        st.act.setdefault("sail_set", np.zeros(st.n, dtype=int))

    @property
    def t_s(self) -> float:
        return self.t0 + self.k * self.dt_s

    def set_state(self, state: BoatState, t_s: float | None = None) -> None:
        st = state.copy()
        self._fill_state(st)
        self.state = st
        if t_s is not None:
            self.t0, self.k = float(t_s), 0
        obs = self._quick_obs()
        st.act.setdefault("side", np.where(obs["awa"] >= 0, 1.0, -1.0))
        for key in ("rudder", "tab", "flat", "reef", "sheet", "cant", "sail_set"):
            self.cs.cmd[key] = st.act[key].copy()
        self.cs.cmd["crew_w"] = st.act["crew"] * np.where(obs["awa"] >= 0, 1.0, -1.0)
        self.cs.cmd["cant_w"] = st.act["cant"] * np.where(obs["awa"] >= 0, 1.0, -1.0)
        self.autopilot.reset(obs["twa"], st.eta[:, 5], st.act["rudder"], self.speed_ms())

    # ------------------------------------------------------------------ observation
    def _quick_obs(self) -> dict[str, NDArray]:
        st = self.state
        tws, twd = self.env.wind_at(self.t_s)
        psi = st.eta[:, 5]
        twa = wrap_pi(twd - psi)
        aws, awa = fast_apparent_wind(tws, twd, st.eta, st.nu, self._ce_body())
        return {"tws": tws, "twd": twd, "twa": twa, "awa": awa, "aws": aws}

    def speed_ms(self) -> NDArray:
        """Signed speed through the water (n,), m/s: the horizontal magnitude of the water
        track, negative when the boat moves astern (``docs/conventions.md``)."""
        st = self.state
        eta, nu = st.eta, st.nu
        phi, th = eta[:, 3], eta[:, 4]
        cf, sf, ct, stt = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th)
        u, v, w = nu[:, 0], nu[:, 1], nu[:, 2]
        ur = ct * u + stt * (sf * v + cf * w)  # heading frame (level), over ground
        vr = cf * v - sf * w
        if self.env.has_current:
            cur = np.broadcast_to(self.env.current_ned_ms, (self.n, 3))
            psi = eta[:, 5]
            cp, sp = np.cos(psi), np.sin(psi)
            ur = ur - (cp * cur[:, 0] + sp * cur[:, 1])
            vr = vr - (-sp * cur[:, 0] + cp * cur[:, 1])
        return np.where(ur < 0.0, -1.0, 1.0) * np.hypot(ur, vr)

    def _ce_body(self) -> NDArray:
        x, z = self.dyn.sail_ce_file
        m = self.dyn.mass
        return np.array([m.x_cg_m - x, 0.0, m.z_cg_m - z])

    def observe(self) -> dict[str, Any]:
        """Everything a user wants to read (SI and edge units, ``docs/sim.md``): plain floats
        for one boat, (n,) arrays for an ensemble (:meth:`observe_arrays` always gives
        arrays)."""
        obs = self.observe_arrays()
        if self.n == 1:
            return {k: float(v[0]) for k, v in obs.items()}
        return obs

    def observe_arrays(self) -> dict[str, NDArray]:
        """:meth:`observe` as (n,) arrays for every n (logs and recorders)."""
        st = self.state
        q = self._quick_obs()
        eta, nu = st.eta, st.nu
        rot = rotation_body_to_ned(eta[:, 3:6])
        vel = np.einsum("nij,nj->ni", rot, nu[:, 0:3])
        cur = np.broadcast_to(self.env.current_ned_ms, (self.n, 3))
        wn, we = vel[:, 0] - cur[:, 0], vel[:, 1] - cur[:, 1]  # horizontal water track
        psi = eta[:, 5]
        ur = wn * np.cos(psi) + we * np.sin(psi)
        vr = -wn * np.sin(psi) + we * np.cos(psi)
        # signed speed through the water: horizontal magnitude, negative astern
        # (docs/conventions.md)
        stw = np.where(ur < 0.0, -1.0, 1.0) * np.hypot(ur, vr)
        cog = np.arctan2(vel[:, 1], vel[:, 0])
        sog = np.hypot(vel[:, 0], vel[:, 1])
        # VMG: velocity component towards the wind (positive upwind) along TWD
        up = np.stack([np.cos(q["twd"]), np.sin(q["twd"])], axis=1)
        vmg = vel[:, 0] * up[:, 0] + vel[:, 1] * up[:, 1]
        a = st.act
        return {
            "t_s": np.full(self.n, self.t_s),
            "north_m": eta[:, 0].copy(), "east_m": eta[:, 1].copy(), "down_m": eta[:, 2].copy(),
            "heel_deg": eta[:, 3] / DEG, "pitch_deg": eta[:, 4] / DEG,
            "heading_deg": np.mod(eta[:, 5], 2 * np.pi) / DEG,
            "speed_ms": stw, "speed_kn": stw / KNOT, "sog_kn": sog / KNOT,
            "cog_deg": np.mod(cog, 2 * np.pi) / DEG,
            "leeway_deg": np.arctan2(vr, ur) / DEG,
            "vn_ms": vel[:, 0].copy(), "ve_ms": vel[:, 1].copy(),
            "u_ms": nu[:, 0].copy(), "v_ms": nu[:, 1].copy(), "w_ms": nu[:, 2].copy(),
            "roll_rate_deg_s": nu[:, 3] / DEG, "pitch_rate_deg_s": nu[:, 4] / DEG,
            "yaw_rate_deg_s": nu[:, 5] / DEG,
            "twa_deg": q["twa"] / DEG, "tws_kn": q["tws"] / KNOT, "twd_deg": q["twd"] / DEG,
            "awa_deg": q["awa"] / DEG, "aws_kn": q["aws"] / KNOT, "vmg_kn": vmg / KNOT,
            "rudder_deg": a["rudder"] / DEG, "tab_deg": a["tab"] / DEG, "flat": a["flat"].copy(),
            "reef": a["reef"].copy(), "crew": a["crew"].copy(), "sheet": a["sheet"].copy(),
            "sails_side": a["side"].copy(),
            "sail_set": a["sail_set"].astype(float),
            "rudder_cmd_deg": self.cs.cmd["rudder"] / DEG,
        }

    def forces(self) -> dict[str, NDArray]:
        """Force breakdown at the current state (for logs): body-axis parts, N and N m."""
        st = self.state
        x = np.concatenate([st.eta, st.nu], axis=1)
        tau, parts = self.dyn.tau(self.t_s, x, drawing(st.act), self.env, want_parts=True)
        out: dict[str, NDArray] = {}
        names = ("X_N", "Y_N", "Z_N", "K_Nm", "M_Nm", "N_Nm")
        for key in ("aero", "hydro"):
            if key + "_F" in parts:
                f = np.concatenate([parts[key + "_F"], parts[key + "_M"]], axis=1)
                for i, nm in enumerate(names):
                    out[f"{key}_{nm}"] = f[:, i]
        for key in ("restoring", "damping"):
            if key in parts:
                for i, nm in enumerate(names):
                    out[f"{key}_{nm}"] = parts[key][:, i]
        for i, nm in enumerate(names):
            out[f"total_{nm}"] = tau[:, i]
        for key, val in parts.items():
            if key.startswith("hydro_") and np.ndim(val) == 1:
                out[key] = val
        return out

    # ------------------------------------------------------------------ stepping
    def _commands(self, controls: Controls | None) -> dict[str, NDArray]:
        q = self._quick_obs()
        self._q = q
        st = self.state
        cs = self.cs
        ap = self.autopilot
        apply_events(self.events, self.t_s, cs, ap, q["twa"], st.eta[:, 5], self._sail_index)
        cmd = cs.cmd
        rud = ap.command(self.dt_s, st.eta[:, 5], st.nu[:, 5], q["twd"], self.speed_ms())
        mode = cs.mode
        if np.any(mode != AP):
            if cs.table is not None:
                tt = self.t_s - cs.table_t0
                tab = np.interp(tt, cs.table[:, 0], cs.table[:, 1])
                rud = np.where(mode == TABLE, tab, rud)
            rud = np.where(mode == FIXED, cs.rudder_fixed, rud)
            if np.any(mode == ZIGZAG):
                rud = np.where(mode == ZIGZAG, zigzag_rudder(cs, q["twa"], ap), rud)
        cmd["rudder"] = rud
        pending = np.isfinite(cs.release_awa)
        if pending.any():
            rel = pending & (np.abs(q["awa"]) < cs.release_awa)
            cmd["sheet"] = np.where(rel, 0.0, cmd["sheet"])
            cs.release_awa = np.where(rel, np.nan, cs.release_awa)
        side = np.where(q["awa"] >= 0, 1.0, -1.0)
        if self.trim_table is not None and cs.auto_trim.any():
            f, r, c = self.trim_table.at(q["awa"], q["tws"])
            au = cs.auto_trim
            flat = np.where(au, f, cmd["flat_w"])
            reef = np.where(au, r, cmd["reef_w"])
            crew_w = np.where(au, c, cmd["crew_w"])
        else:
            flat, reef, crew_w = cmd["flat_w"], cmd["reef_w"], cmd["crew_w"]
        # the crew hikes only against a heeling moment: with the sheets eased the sails stop
        # heeling the boat and the crew comes inboard with them; without sails it sits in
        crew_w = crew_w * np.clip(cmd["sheet"], 0.0, 1.0) * (cmd["sail_set"] >= 0)
        out = {"rudder": cmd["rudder"], "tab": cmd["tab"], "flat": flat, "reef": reef,
               "crew": crew_w * side, "sheet": cmd["sheet"], "cant": cmd["cant_w"] * side,
               "sail_set": cmd["sail_set"]}
        if controls is not None:
            n = self.n
            for fld, key in (("rudder_rad", "rudder"), ("tab_rad", "tab"), ("flat", "flat"),
                             ("reef", "reef"), ("sheet", "sheet")):
                val = getattr(controls, fld)
                if val is not None:
                    out[key] = np.broadcast_to(np.asarray(val, dtype=float), (n,)).copy()
            if controls.crew is not None:
                out["crew"] = np.broadcast_to(np.asarray(controls.crew, float), (n,)) * side
            if controls.cant_rad is not None:  # to windward, like the crew
                out["cant"] = np.broadcast_to(np.asarray(controls.cant_rad, float), (n,)) * side
            if controls.sail_set is not None:
                out["sail_set"] = np.broadcast_to(np.asarray(controls.sail_set, int), (n,))
        return out

    def trigger(self, type: str, **params: Any) -> None:
        """Fire a manoeuvre-programme event now, for a live helm: any type of
        ``sim.manoeuvres.EVENT_FIELDS`` with its parameters (``trigger("tack")``,
        ``trigger("rudder", rudder_deg=5)`` takes the helm, ``trigger("autopilot", twa_deg=-42)``
        or ``trigger("heading", heading_deg=40)`` engages the autopilot). It acts on the
        controller at once (``autopilot_engaged`` and the autopilot target change before the
        next step) and is not kept in ``events``."""
        from yachtsim.sim.manoeuvres import EVENT_FIELDS

        if type not in EVENT_FIELDS:
            raise ValueError(f"event type {type!r}: allowed: " + ", ".join(EVENT_FIELDS))
        bad = set(params) - EVENT_FIELDS[type]
        if bad:
            raise ValueError(f"event {type!r}: unknown parameter(s) {sorted(bad)}")
        q = self._quick_obs()
        ev = Event(type=type, t_s=np.full(self.n, self.t_s), params=dict(params))
        apply_events([ev], self.t_s, self.cs, self.autopilot, q["twa"], self.state.eta[:, 5],
                     self._sail_index)

    def _sail_index(self, name: Any) -> int:
        if isinstance(name, int | np.integer):
            return int(name)
        if name in ("none", ""):
            return -1
        am = self.dyn.aero_model
        sets = tuple(getattr(am, "sail_sets", ()))
        return sets.index(name) if name in sets else 0

    def step(self, controls: Controls | None = None) -> BoatState:
        """Advance one step of ``dt_s``; returns the new state."""
        if self.k % self.recorder.every == 0 and self.recorder.every > 0 and self._recording:
            self.recorder.rows.append(self.observe_arrays())
        cmd = self._commands(controls)
        st = self.state
        act0 = st.act
        act1 = act_mod.advance(self.specs, act0, cmd, self.dt_s)
        act1["side"] = crossing_side(act0["side"], self._q["awa"], self._q["aws"], self.dt_s,
                                     self._boom_m)
        x = np.concatenate([st.eta, st.nu], axis=1)
        x1, _ = step_members(self.dyn.kernel, x, self.dt_s, act_rows(drawing(act0), self.n),
                             act_rows(drawing(act1), self.n), self._wind3(), self._cur)
        x1[:, 5] = np.mod(x1[:, 5], 2 * np.pi)
        self.state = BoatState(x1[:, 0:6], x1[:, 6:12], act1)
        self.k += 1
        return self.state

    _recording = False

    def _wind3(self) -> NDArray:
        """(3, n, 2): (TWS, TWD) of every member at t, t + dt/2 and t + dt (the RK4 stages)."""
        t, dt = self.t_s, self.dt_s
        out = np.empty((3, self.n, 2))
        for i, ti in enumerate((t, t + 0.5 * dt, t + dt)):
            tws, twd = self.env.wind_at(ti)
            out[i, :, 0] = tws
            out[i, :, 1] = twd
        return out

    @property
    def _cur(self) -> NDArray:
        return current_rows(self.env, self.n)

    @property
    def autopilot_engaged(self) -> NDArray:
        """(n,) bool: the autopilot steers (False: a fixed or prescribed rudder, a zig-zag)."""
        return self.cs.mode == AP

    def record(self, on: bool = True) -> None:
        """Start (or stop) recording ``observe()`` every ``recorder.every`` steps."""
        self._recording = on

    def run(self, duration_s: float, callback=None) -> BoatState:
        n = int(round(duration_s / self.dt_s))
        for _ in range(n):
            self.step()
            if callback is not None:
                callback(self)
        return self.state
