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
from yachtsim.forces.jit import njit, prange
from yachtsim.forces.wind import relative_air_components, relative_air_xy1, rotation_body_to_ned
from yachtsim.sim import actuators as act_mod
from yachtsim.sim.actuators import advance1, spec_rows
from yachtsim.sim.autopilot import Autopilot, AutopilotGains, autopilot1, rudder_authority
from yachtsim.sim.autotrim import TrimTable, default_table, trim1
from yachtsim.sim.dynamics import ACT_ORDER, N_WORK, Dynamics, Env, act_rows, current_rows, unpack
from yachtsim.sim.integrator import PARALLEL_MIN_MEMBERS, rk4_member
from yachtsim.sim.kinematics import wrap_pi
from yachtsim.sim.manoeuvres import (
    AP,
    FIXED,
    Event,
    apply_events,
    new_control_state,
    zigzag1,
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


@njit
def crossing_side1(side: float, awa: float, aws: float, dt: float, boom_m: float) -> float:
    """The sails' side after ``dt``: +1 set for starboard tack (wind from starboard, sails to
    port), -1 for port tack, in between while they cross. When the apparent wind changes
    side (a tack through head to wind, a gybe through dead downwind) the sails follow it
    across in ``clip(4 E / AWS, 2 s, 6 s)`` (the wind blows the boom's length E across; the
    crew helps them over in light air): slower in a gybe's weak apparent wind than in a
    tack. Compiled."""
    target = 1.0 if awa >= 0.0 else -1.0
    t_cross = min(max(4.0 * boom_m / max(aws, 1e-3), CROSSING_S[0]), CROSSING_S[1])
    step = 2.0 * dt / t_cross
    return side + min(max(target - side, -step), step)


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
        g = gains or AutopilotGains(max_rudder_rad=self.specs["rudder"].hi,
                                    yaw_accel_per_v2=rudder_authority(dyn))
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
        self._steps(1, controls)
        return self.state

    def _steps(self, n_steps: int, controls: Controls | None = None) -> None:
        """``n_steps`` steps in one call of the compiled step (:func:`_steps1`): the recorder
        and the manoeuvre events act at the first step only (:meth:`_chunk` makes sure
        nothing else is due inside)."""
        if self.k % self.recorder.every == 0 and self.recorder.every > 0 and self._recording:
            self.recorder.rows.append(self.observe_arrays())
        n = self.n
        st = self.state
        cs, ap = self.cs, self.autopilot
        if self.events:
            q = self._quick_obs()
            apply_events(self.events, self.t_s, cs, ap, q["twa"], st.eta[:, 5],
                         self._sail_index)
        x = np.empty((n, 12))
        x[:, 0:6] = st.eta
        x[:, 6:12] = st.nu
        a = np.empty((n, 9))
        a[:, 0:8] = act_rows(st.act, n)
        a[:, 8] = st.act["side"]
        apr = ap.pack()
        csr = self._cs_rows()
        ovr = self._overrides(controls)
        tab = cs.table if cs.table is not None else np.zeros((1, 2))
        tt = self.trim_table
        tw, off, pts = tt.arrays if tt is not None else (np.zeros(1), np.zeros(2, np.int64),
                                                          np.zeros((1, 4)))
        prm = self._prm(tt is not None)
        wk = np.empty((n, N_WORK))
        buf, ix = self.dyn.kernel
        f = _steps_parallel if n >= PARALLEL_MIN_MEMBERS else _steps_serial
        f(buf, ix, prm, ap.params(), apr, csr, np.ascontiguousarray(tab, dtype=float), tw, off,
          pts, x, a, self._wind_steps(n_steps), self._cur, ovr, self._spec, self.k, n_steps,
          wk)
        ap.unpack(apr)
        self._cs_set(csr)
        act = {key: a[:, j].copy() for j, key in enumerate(ACT_ORDER)}
        act["sail_set"] = a[:, 7].astype(int)
        act["side"] = a[:, 8].copy()
        self.state = BoatState(x[:, 0:6], x[:, 6:12], act)
        self.k += n_steps

    def _prm(self, has_trim: bool) -> NDArray:
        z = self.cs.zz
        ce = self._ce_body()
        return np.array([self.dt_s, self._boom_m, ce[0], ce[1], ce[2], z["rudder"], z["low"],
                         z["high"], z["cycles"], float(has_trim),
                         float(self.cs.table is not None), self.t0, 0.0])

    @property
    def _spec(self) -> NDArray:
        key = (id(self.specs), self.dt_s, self.n)
        memo = self.__dict__.get("_spec_memo")
        if memo is None or memo[0] != key:
            memo = (key, spec_rows(self.specs, self.dt_s, self.n))
            self.__dict__["_spec_memo"] = memo
        return memo[1]

    def _cs_rows(self) -> NDArray:
        cs = self.cs
        c = cs.cmd
        out = np.empty((self.n, len(CS_COLS)))
        for j, v in enumerate((cs.mode, cs.rudder_fixed, cs.table_t0, cs.zz_sign, cs.zz_center,
                               cs.zz_count, cs.release_awa, cs.auto_trim, c["rudder"],
                               c["tab"], c["sheet"], c["sail_set"], c["flat_w"], c["reef_w"],
                               c["crew_w"], c["cant_w"])):
            out[:, j] = v
        return out

    def _cs_set(self, r: NDArray) -> None:
        cs = self.cs
        cs.mode = r[:, 0].astype(int)
        cs.zz_sign = r[:, 3].copy()
        cs.zz_count = r[:, 5].astype(int)
        cs.release_awa = r[:, 6].copy()
        c = cs.cmd
        c["rudder"] = r[:, 8].copy()
        c["sheet"] = r[:, 10].copy()

    def _overrides(self, controls: Controls | None) -> NDArray:
        """(n, 8) live controls in the actuator order (NaN: none; crew and cant to windward,
        turned by the sails' side in the kernel)."""
        out = np.full((self.n, 8), np.nan)
        if controls is None:
            return out
        for fld, j in (("rudder_rad", 0), ("tab_rad", 1), ("flat", 2), ("reef", 3),
                       ("crew", 4), ("sheet", 5), ("cant_rad", 6), ("sail_set", 7)):
            val = getattr(controls, fld)
            if val is not None:
                out[:, j] = np.broadcast_to(np.asarray(val, dtype=float), (self.n,))
        return out

    def _wind_steps(self, n_steps: int) -> NDArray:
        """(3 n_steps, n, 2): (TWS, TWD) of every member at each step's t, t + dt/2, t + dt."""
        out = np.empty((3 * n_steps, self.n, 2))
        dt = self.dt_s
        for s_ in range(n_steps):
            t = self.t0 + (self.k + s_) * dt
            for i, ti in enumerate((t, t + 0.5 * dt, t + dt)):
                tws, twd = self.env.wind_at(ti)
                out[3 * s_ + i, :, 0] = tws
                out[3 * s_ + i, :, 1] = twd
        return out

    def _chunk(self, most: int) -> int:
        """How many steps from here can run in one compiled call: up to the next recorded
        sample and the next manoeuvre event (both act at a call's first step)."""
        L = min(most, CHUNK_MAX)
        if self._recording and self.recorder.every > 0:
            e = self.recorder.every
            L = min(L, e - self.k % e)
        tmin = math.inf
        for ev in self.events:
            t_s = np.asarray(ev.t_s, dtype=float)
            left = t_s if ev.fired is None else t_s[~ev.fired]
            if left.size:
                tmin = min(tmin, float(left.min()))
        if math.isfinite(tmin):
            s_ = 1
            while s_ < L and self.t0 + (self.k + s_) * self.dt_s + 1e-9 < tmin:
                s_ += 1
            L = min(L, s_)
        return max(L, 1)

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
        c = self.env.current_ned_ms
        memo = self.__dict__.get("_cur_memo")
        if memo is None or memo[0] is not c or memo[1].shape[0] != self.n:
            memo = (c, current_rows(self.env, self.n))  # re-made when the array is replaced
            self.__dict__["_cur_memo"] = memo
        return memo[1]

    @property
    def autopilot_engaged(self) -> NDArray:
        """(n,) bool: the autopilot steers (False: a fixed or prescribed rudder, a zig-zag)."""
        return self.cs.mode == AP

    def record(self, on: bool = True) -> None:
        """Start (or stop) recording ``observe()`` every ``recorder.every`` steps."""
        self._recording = on

    def run(self, duration_s: float, callback=None) -> BoatState:
        """Step for ``duration_s``; ``callback(sim)`` after every step (else the steps run in
        compiled chunks, :meth:`advance`)."""
        n = int(round(duration_s / self.dt_s))
        if callback is None:
            return self.advance(n)
        for _ in range(n):
            self.step()
            callback(self)
        return self.state

    def advance(self, n_steps: int) -> BoatState:
        """``n_steps`` steps without live controls: the same as as many :meth:`step` calls,
        run in compiled chunks between the recorded samples and the manoeuvre events."""
        done = 0
        while done < n_steps:
            m = self._chunk(n_steps - done)
            self._steps(m)
            done += m
        return self.state


# ---------------------------------------------------------------------- the compiled step
CHUNK_MAX = 500
"""At most this many steps in one compiled call (the wind of every stage is computed first)."""
CS_COLS = ("mode", "rudder_fixed", "table_t0", "zz_sign", "zz_center", "zz_count",
           "release_awa", "auto_trim", "rudder", "tab", "sheet", "sail_set", "flat_w",
           "reef_w", "crew_w", "cant_w")
"""Columns of the per-member control rows of :func:`steps_kernel` (``ControlState`` and its
commands)."""
PRM_COLS = ("dt", "boom_m", "ce_x", "ce_y", "ce_z", "zz_rudder", "zz_low", "zz_high",
            "zz_cycles", "has_trim", "has_table", "t0", "k0")


@njit
def _control1(prm, ap_prm, ap, cs, tab, tw, off, pts, t, x, a, tws, twd, cur, ovr, spec,
              cmd, a1):
    """The commands of one member at time ``t`` (Simulation._commands without the events)
    and its actuators after the step: returns (awa, aws) at the step's start."""
    dt = prm[0]
    phi, th, psi = x[3], x[4], x[5]
    u, v, w, p, q, r = x[6], x[7], x[8], x[9], x[10], x[11]
    vx, vy = relative_air_xy1(tws, twd, phi, th, psi, u, v, p, q, r, prm[2], prm[3], prm[4],
                              -x[2])
    aws, awa = math.hypot(vx, vy), math.atan2(-vy, -vx)
    twa = math.pi - (math.pi - (twd - psi)) % (2.0 * math.pi)
    # signed speed through the water
    cf, sf, ct, stt = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    ur = ct * u + stt * (sf * v + cf * w)
    vr = cf * v - sf * w
    cp, sp = math.cos(psi), math.sin(psi)
    ur -= cp * cur[0] + sp * cur[1]
    vr -= -sp * cur[0] + cp * cur[1]
    spd = (-1.0 if ur < 0.0 else 1.0) * math.hypot(ur, vr)
    rud = autopilot1(ap, ap_prm, dt, psi, r, twd, spd)
    mode = int(cs[0])
    if mode == 2 and prm[10] > 0.0:  # TABLE
        rud = np.interp(t - cs[2], tab[:, 0], tab[:, 1])
    elif mode == 1:  # FIXED
        rud = cs[1]
    elif mode == 3:  # ZIGZAG (paper test 5)
        rud = zigzag1(prm[5:9], cs, ap, twa)
    cs[8] = rud
    if cs[6] == cs[6] and abs(awa) < cs[6]:  # a pending head-to-wind release
        cs[10] = 0.0
        cs[6] = np.nan
    side = 1.0 if awa >= 0 else -1.0
    flat, reef, crew_w = cs[12], cs[13], cs[14]
    if prm[9] > 0.0 and cs[7] > 0.5:
        flat, reef, crew_w = trim1(tw, off, pts, awa, tws)
    crew_w = crew_w * min(max(cs[10], 0.0), 1.0) * (1.0 if cs[11] >= 0 else 0.0)
    cmd[0], cmd[1], cmd[2], cmd[3] = cs[8], cs[9], flat, reef
    cmd[4], cmd[5], cmd[6], cmd[7] = crew_w * side, cs[10], cs[15] * side, cs[11]
    # live controls (NaN: none)
    for j in (0, 1, 2, 3, 5, 7):
        if ovr[j] == ovr[j]:
            cmd[j] = ovr[j]
    for j in (4, 6):
        if ovr[j] == ovr[j]:
            cmd[j] = ovr[j] * side
    advance1(spec, a, cmd, a1)
    a1[7] = cmd[7]
    a1[8] = crossing_side1(a[8], awa, aws, dt, prm[1])
    return awa, aws


@njit
def _steps1(K, prm, ap_prm, ap, cs, tab, tw, off, pts, x, a, wind, cur, ovr, spec, k0,
            n_steps, wk):
    dt = prm[0]
    cmd = np.empty(8)
    a1 = np.empty(9)
    a0d = np.empty(8)
    a1d = np.empty(8)
    x1 = np.empty(12)
    for s in range(n_steps):
        t = prm[11] + (k0 + s) * dt
        w3 = wind[3 * s:3 * s + 3]
        _control1(prm, ap_prm, ap, cs, tab, tw, off, pts, t, x, a, w3[0, 0], w3[0, 1], cur,
                  ovr, spec, cmd, a1)
        for j in range(8):  # drawing: the sails draw in proportion to abs(side)
            a0d[j] = a[j]
            a1d[j] = a1[j]
        a0d[5] *= abs(a[8])
        a1d[5] *= abs(a1[8])
        rk4_member(K, x, dt, a0d, a1d, w3, cur, x1, wk)
        for j in range(12):
            x[j] = x1[j]
        x[5] = x[5] % (2.0 * math.pi)
        for j in range(9):
            a[j] = a1[j]


@njit
def _steps_serial(buf, ix, prm, ap_prm, ap, cs, tab, tw, off, pts, x, a, wind, cur, ovr,
                  spec, k0, n_steps, wk):
    K = unpack(buf, ix)
    for i in range(x.shape[0]):
        _steps1(K, prm, ap_prm, ap[i], cs[i], tab, tw, off, pts, x[i], a[i], wind[:, i],
                cur[i], ovr[i], spec[i], k0, n_steps, wk[i])


@njit
def _steps_one(buf, ix, prm, ap_prm, ap, cs, tab, tw, off, pts, x, a, wind, cur, ovr, spec,
               k0, n_steps, wk):
    _steps1(unpack(buf, ix), prm, ap_prm, ap, cs, tab, tw, off, pts, x, a, wind, cur, ovr,
            spec, k0, n_steps, wk)


@njit(parallel=True)
def _steps_parallel(buf, ix, prm, ap_prm, ap, cs, tab, tw, off, pts, x, a, wind, cur, ovr,
                    spec, k0, n_steps, wk):
    for i in prange(x.shape[0]):
        _steps_one(buf, ix, prm, ap_prm, ap[i], cs[i], tab, tw, off, pts, x[i], a[i],
                   wind[:, i], cur[i], ovr[i], spec[i], k0, n_steps, wk[i])
