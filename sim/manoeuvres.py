"""Manoeuvre programs: timed events that change the controller's targets, batched.

Each event fires once per ensemble member when the sim time reaches that member's event time
(``t_s`` plus an optional per-member offset). Event types (scenario ``[[manoeuvres]]``):

(table in ``docs/sim.md``)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG
from yachtsim.forces.jit import njit

EVENT_FIELDS: dict[str, set[str]] = {
    "tack": {"twa_deg", "turn_rate_deg_s"},
    "gybe": {"twa_deg", "turn_rate_deg_s"},
    "bear_away": {"twa_deg", "turn_rate_deg_s"},
    "luff_up": {"twa_deg", "turn_rate_deg_s"},
    "course": {"twa_deg", "turn_rate_deg_s"},
    "heading": {"heading_deg", "turn_rate_deg_s"},
    "head_to_wind": {"release_awa_deg", "turn_rate_deg_s"},
    "release_sheets": set(),
    "trim_sheets": set(),
    "rudder": {"rudder_deg"},
    "rudder_table": {"table"},
    "zigzag": {"rudder_deg", "twa_low_deg", "twa_high_deg", "cycles"},
    "autopilot": {"twa_deg", "heading_deg", "turn_rate_deg_s"},
    "tab": {"tab_deg"},
    "cant": {"cant_deg"},
    "trim": {"flat", "reef", "crew", "auto"},
    "sails": {"sail_set"},
}

# controller modes per member
AP, FIXED, TABLE, ZIGZAG = 0, 1, 2, 3


@dataclass
class Event:
    type: str
    t_s: NDArray  # (n,) per-member trigger time
    params: dict[str, Any] = field(default_factory=dict)
    fired: NDArray | None = None


@dataclass
class ControlState:
    """Per-member controller state kept by the simulation (mutable)."""

    n: int
    mode: NDArray  # AP / FIXED / TABLE / ZIGZAG
    rudder_fixed: NDArray
    table_t0: NDArray
    table: NDArray | None  # (k, 2) rad
    zz_sign: NDArray  # +1 rounding up, -1 bearing away
    zz_center: NDArray  # rudder angle at the start of the zig-zag (the steady helm)
    zz_count: NDArray
    zz: dict[str, float]
    release_awa: NDArray  # NaN: no pending head-to-wind release
    auto_trim: NDArray  # bool
    cmd: dict[str, NDArray]


def new_control_state(n: int, cmd: dict[str, NDArray], auto_trim: bool) -> ControlState:
    return ControlState(n=n, mode=np.full(n, AP), rudder_fixed=np.zeros(n),
                        table_t0=np.zeros(n), table=None, zz_sign=np.ones(n),
                        zz_center=np.zeros(n),
                        zz_count=np.zeros(n, dtype=int),
                        zz={"rudder": 5 * DEG, "low": 40 * DEG, "high": 50 * DEG, "cycles": 5},
                        release_awa=np.full(n, np.nan), auto_trim=np.full(n, auto_trim),
                        cmd=cmd)


def apply_events(events: list[Event], t: float, cs: ControlState, ap, twa: NDArray,
                 psi: NDArray, sail_index) -> None:
    """Fire the events due at time ``t`` (mutates ``cs`` and the autopilot ``ap``)."""
    for ev in events:
        if ev.fired is None:
            ev.fired = np.zeros(cs.n, dtype=bool)
        due = (~ev.fired) & (t + 1e-9 >= ev.t_s)
        if not due.any():
            continue
        ev.fired |= due
        p = ev.params
        rate = p.get("turn_rate_deg_s")
        rate = None if rate is None else float(rate) * DEG
        side = np.where(ap.target >= 0.0, 1.0, -1.0)
        typ = ev.type
        if typ in ("tack", "gybe", "bear_away", "luff_up", "course"):
            cur = np.where(ap.mode == 0, ap.target, twa)
            side = np.where(cur >= 0.0, 1.0, -1.0)
            mag = np.abs(cur) if p.get("twa_deg") is None else abs(float(p["twa_deg"])) * DEG
            if typ == "tack":
                tgt = -side * mag
            elif typ == "gybe":
                tgt = side * (2 * np.pi - mag)  # +150 -> +210 (= -150) through 180
            else:
                tgt = side * mag
            # keep the autopilot reference continuous with the present TWA when it was off
            ap.ref = np.where(due & (ap.mode != 0), twa, ap.ref)
            ap.ref = np.where(due & (cs.mode != AP), twa, ap.ref)
            if typ == "gybe":
                ap.ref = np.where(due & (np.abs(ap.ref) > np.pi / 2) & (ap.ref * side < 0),
                                  ap.ref + side * 2 * np.pi, ap.ref)
            ap.set_target(due, tgt, mode=0, turn_rate=rate)
            if typ in ("tack", "gybe"):
                ap.start_turn(due, twa)
            cs.mode = np.where(due, AP, cs.mode)
        elif typ == "heading":
            tgt = float(p["heading_deg"]) * DEG
            # unwrapped next to the reference when it already steers a heading (the heading
            # psi is wrapped, the reference is not), else next to the heading
            held = (ap.mode == 1) & (cs.mode == AP)
            base = np.where(held, ap.ref, psi)
            unwrapped = base + ((tgt - base + np.pi) % (2 * np.pi) - np.pi)
            ap.ref = np.where(due & ~held, psi, ap.ref)
            ap.set_target(due, unwrapped, mode=1, turn_rate=rate)
            cs.mode = np.where(due, AP, cs.mode)
        elif typ == "head_to_wind":
            ap.ref = np.where(due & ((ap.mode != 0) | (cs.mode != AP)), twa, ap.ref)
            ap.set_target(due, np.zeros(cs.n), mode=0, turn_rate=rate)
            cs.mode = np.where(due, AP, cs.mode)
            cs.release_awa = np.where(due, float(p.get("release_awa_deg", 25.0)) * DEG,
                                      cs.release_awa)
        elif typ == "release_sheets":
            cs.cmd["sheet"] = np.where(due, 0.0, cs.cmd["sheet"])
        elif typ == "trim_sheets":
            cs.cmd["sheet"] = np.where(due, 1.0, cs.cmd["sheet"])
        elif typ == "rudder":
            cs.mode = np.where(due, FIXED, cs.mode)
            cs.rudder_fixed = np.where(due, float(p["rudder_deg"]) * DEG, cs.rudder_fixed)
        elif typ == "rudder_table":
            tab = np.asarray(p["table"], dtype=float).reshape(-1, 2)
            cs.table = np.column_stack([tab[:, 0], tab[:, 1] * DEG])
            cs.table_t0 = np.where(due, ev.t_s, cs.table_t0)
            cs.mode = np.where(due, TABLE, cs.mode)
        elif typ == "zigzag":
            cs.zz = {"rudder": float(p.get("rudder_deg", 5.0)) * DEG,
                     "low": float(p.get("twa_low_deg", 40.0)) * DEG,
                     "high": float(p.get("twa_high_deg", 50.0)) * DEG,
                     "cycles": int(p.get("cycles", 5))}
            cs.mode = np.where(due, ZIGZAG, cs.mode)
            cs.zz_sign = np.where(due, 1.0, cs.zz_sign)
            cs.zz_count = np.where(due, 0, cs.zz_count)
            cs.zz_center = np.where(due, cs.cmd["rudder"], cs.zz_center)
        elif typ == "autopilot":
            if p.get("heading_deg") is not None:
                tgt = float(p["heading_deg"]) * DEG
                unwrapped = psi + ((tgt - psi + np.pi) % (2 * np.pi) - np.pi)
                ap.ref = np.where(due, psi, ap.ref)  # engaged now: the reference starts here
                ap.set_target(due, unwrapped, mode=1, turn_rate=rate)
            else:
                s = np.where(twa >= 0, 1.0, -1.0)
                tgt = twa if p.get("twa_deg") is None else s * abs(float(p["twa_deg"])) * DEG
                ap.ref = np.where(due, twa, ap.ref)
                ap.set_target(due, tgt, mode=0, turn_rate=rate)
            cs.mode = np.where(due, AP, cs.mode)
        elif typ == "tab":
            cs.cmd["tab"] = np.where(due, float(p["tab_deg"]) * DEG, cs.cmd["tab"])
        elif typ == "cant":
            cs.cmd["cant_w"] = np.where(due, float(p["cant_deg"]) * DEG, cs.cmd["cant_w"])
        elif typ == "trim":
            for key in ("flat", "reef", "crew"):
                if p.get(key) is not None:
                    cs.cmd[key + "_w"] = np.where(due, float(p[key]), cs.cmd[key + "_w"])
            cs.auto_trim = np.where(due, bool(p.get("auto", False)), cs.auto_trim)
        elif typ == "sails":
            idx = sail_index(p["sail_set"])
            cs.cmd["sail_set"] = np.where(due, idx, cs.cmd["sail_set"])
        del side


ZZ_COLS = ("rudder_rad", "twa_low_rad", "twa_high_rad", "cycles")


@njit
def zigzag1(zz: NDArray, cs: NDArray, ap: NDArray, twa: float) -> float:
    """Paper test 5 (bang-bang on TWA) for one member: the steady helm +- ``rudder_deg``,
    swapping side when |TWA| passes ``twa_low_deg`` / ``twa_high_deg``; after ``cycles``
    the autopilot takes over at the mean TWA with the steady helm. ``zz`` (:data:`ZZ_COLS`),
    ``cs`` the member's control row (``sim.simulation.CS_COLS``: mode 0, zz_sign 3,
    zz_center 4, zz_count 5), ``ap`` its autopilot row (``sim.autopilot.AP_COLS``). Returns the
    rudder command. Compiled."""
    side = 1.0 if twa >= 0 else -1.0
    a = abs(twa)
    if cs[3] > 0 and a <= zz[1]:
        cs[3] = -1.0
        cs[5] += 1.0
    elif cs[3] < 0 and a >= zz[2]:
        cs[3] = 1.0
        cs[5] += 1.0
    if cs[5] >= 2 * zz[3]:
        ap[2] = twa  # the reference starts at the present TWA
        ap[1] = side * 0.5 * (zz[1] + zz[2])
        ap[0] = 0.0
        ap[4] = cs[4]  # the steady helm (near V_ref)
        cs[0] = AP
    return cs[4] + cs[3] * side * zz[0]
