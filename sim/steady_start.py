"""A steady initial state: the VPP's ``balanced`` solution (:mod:`yachtsim.sim.from_vpp`)
refined to the simulator's own equilibrium (:mod:`yachtsim.sim.steady`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG
from yachtsim.sim.dynamics import Dynamics, Env
from yachtsim.sim.from_vpp import _vpp_steady
from yachtsim.sim.state import BoatState
from yachtsim.sim.steady import level_w, solve_steady

__all__ = ["SteadyInfo", "steady_state"]


@dataclass
class SteadyInfo:
    """Where an initial steady state came from and how it compares with the VPP."""

    source: str  # "vpp+refined", "vpp", "sim"
    twa_rad: NDArray
    speed_ms: NDArray  # the state's speed through the water
    vpp_speed_ms: NDArray  # NaN without VPP
    vpp_heel_rad: NDArray
    heel_rad: NDArray
    rudder_rad: NDArray
    converged: NDArray
    notes: list[str] = field(default_factory=list)


def steady_state(dyn: Dynamics, env: Env, twa_rad, *, sail_set: Any = 0, refine: bool = True,
                 heading_rad=None, trim: dict[str, float] | None = None
                 ) -> tuple[BoatState, SteadyInfo]:
    """Steady sailing at ``twa_rad`` (signed; broadcast to the ensemble): the VPP ``balanced``
    solution, refined (``refine``) to the simulator's own equilibrium (:mod:`sim.steady`)."""
    n = env.n
    twa = np.broadcast_to(np.asarray(twa_rad, float), (n,)).copy()
    tws, twd = env.wind_at(0.0)
    psi = np.mod(twd - twa, 2 * np.pi) if heading_rad is None else \
        np.broadcast_to(np.asarray(heading_rad, float), (n,)).copy()
    side = np.where(twa >= 0, 1.0, -1.0)
    notes: list[str] = []
    vs = _vpp_steady(dyn.boat, float(tws[0]), twa, sail_set, _sea(dyn)) \
        if dyn.aero_model is not None and float(tws[0]) > 0.1 else None
    nan = np.full(n, np.nan)
    if vs is not None:
        conv_v = np.broadcast_to(np.asarray(vs.converged, bool), (n,))
        u = np.broadcast_to(np.asarray(vs.u_ms, float), (n,)).copy()
        phi = np.broadcast_to(np.asarray(vs.phi_rad, float), (n,)).copy()
        # the VPP's v is the horizontal sway velocity: body v = cos(phi) v_h (level trim)
        v = np.cos(phi) * np.broadcast_to(np.asarray(vs.v_ms, float), (n,))
        rud = np.broadcast_to(np.asarray(vs.rudder_rad, float), (n,)).copy()
        flat = np.broadcast_to(np.asarray(vs.flat, float), (n,)).copy()
        reef = np.broadcast_to(np.asarray(vs.reef, float), (n,)).copy()
        crew = np.broadcast_to(np.asarray(vs.crew, float), (n,)).copy()
        sset = np.broadcast_to(np.asarray(vs.sail_set, int), (n,)).copy()
        vpp_speed = np.broadcast_to(np.asarray(vs.speed_ms, float), (n,)).copy()
        vpp_heel = np.broadcast_to(np.asarray(vs.heel_rad, float), (n,)).copy()
        bad = ~conv_v | ~np.isfinite(u)
        if bad.any():
            notes.append(f"VPP did not converge for {int(bad.sum())} member(s); simulator guess")
        source = "vpp"
    else:
        bad = np.ones(n, dtype=bool)
        u = v = phi = rud = flat = reef = crew = None
        sset = np.broadcast_to(np.asarray(sail_set if isinstance(sail_set, int) else 0), (n,))
        vpp_speed, vpp_heel = nan.copy(), nan.copy()
        source = "sim"
        notes.append("no VPP solution available: the simulator's own equilibrium is used")
    # guesses where the VPP gave nothing
    lwl = dyn.hp.lwl_m
    g_u = 0.28 * math.sqrt(9.81 * lwl) * np.ones(n)
    if u is None:
        u, v, phi, rud = g_u, -side * 0.05 * g_u, -side * 15 * DEG, side * 2 * DEG
        flat, reef, crew = np.ones(n), np.ones(n), np.ones(n)
    u = np.where(bad, g_u, u)
    v = np.where(bad, -side * 0.05 * g_u, v)
    phi = np.where(bad, -side * 15 * DEG, phi)
    rud = np.where(bad, side * 2 * DEG, np.nan_to_num(rud))
    trim = trim or {}
    flat = np.where(bad, 1.0, flat) if "flat" not in trim else np.full(n, trim["flat"])
    reef = np.where(bad, 1.0, reef) if "reef" not in trim else np.full(n, trim["reef"])
    crew = np.where(bad, 1.0, crew) if "crew" not in trim else np.full(n, trim["crew"])
    act = {"rudder": rud, "tab": np.full(n, trim.get("tab", 0.0)), "flat": flat, "reef": reef,
           "crew": crew * side, "sheet": np.ones(n), "cant": np.zeros(n),
           "sail_set": np.asarray(sset, int)}
    z0 = np.stack([u, v, np.full(n, dyn.restoring.down0_m), phi, np.zeros(n), rud], axis=1)
    conv = ~bad
    if refine or bad.any():
        res = solve_steady(dyn, env, psi, act, z0)
        z = np.where((refine | bad)[:, None] if np.ndim(refine) else
                     (np.full(n, refine) | bad)[:, None], res.x, z0)
        conv = res.converged | (~bad & ~refine)
        if refine and vs is not None:
            source = "vpp+refined"
        if not res.converged.all():
            notes.append(f"steady state: {int((~res.converged).sum())} member(s) did not "
                         "converge")
    else:
        z = z0
    act["rudder"] = z[:, 5]
    st = BoatState.from_nav(heading_rad=psi, heel_rad=z[:, 3], down_m=z[:, 2],
                            pitch_rad=z[:, 4], n=n)
    st.nu[:, 0] = z[:, 0]
    st.nu[:, 1] = z[:, 1]
    st.nu[:, 2] = level_w(z[:, 0], z[:, 1], z[:, 3], z[:, 4])
    st.act = act
    hspeed = np.hypot(z[:, 0], z[:, 1] / np.cos(z[:, 3]))  # horizontal (small pitch)
    info = SteadyInfo(source=source, twa_rad=twa, speed_ms=hspeed,
                      vpp_speed_ms=vpp_speed, vpp_heel_rad=vpp_heel, heel_rad=z[:, 3],
                      rudder_rad=z[:, 5], converged=conv, notes=notes)
    return st, info


def _sea(dyn: Any) -> str:
    """The sea state of a built simulator: its hydro model's (``build_hydro(sea=...)``)."""
    return str(getattr(getattr(dyn, "hydro_model", None), "sea", "orc"))
