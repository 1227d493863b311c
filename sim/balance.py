"""Helm balance: where the yaw moment of a sailing state comes from, and the sail-plan lead.

:func:`yaw_balance` splits the moment about the VERTICAL through the CG (what turns the boat)
at one state into its sources, each evaluated by the force model the simulator integrates
(no second copy of any physics: the hydro model is evaluated with all but one of its parts
switched off, and the parts are checked to add up to the whole):

* ``sails_side``: the aerodynamic side force (and windage) times its arm along the body x
  axis (``cos(theta) cos(phi) M_z`` of the aero moment);
* ``sails_heel``: the rest of the aero moment's vertical component: heeled, the drive acting
  high up is offset to leeward of the hull and luffs the boat (``M_y sin(phi)``);
* ``hull_lift``, ``keel``, ``rudder`` (all rudders), ``boards``: the lifting surfaces;
* ``resistance``: the canoe body's resistance at its point of action;
* ``munk``: the canoe body's steady Munk couple (:mod:`forces.hydro.added_mass`);
* ``total``: all of them (zero in a steady state).

Signs: positive turns the bow to starboard (``r > 0``); on starboard tack (wind from
starboard) that is luffing. ``rudder_zero_load_deg`` is the rudder angle at which the
rudder(s) would carry no lift in that flow (the local flow angle at the blade: leeway less the
keel's downwash); ``rudder_load_deg`` = rudder angle - that angle, the blade's angle of attack.
A boat whose rudder sits at the zero-load angle is balanced by its sails and hull alone; an
angle to leeward of the centreline is then read as "lee helm" although the blade is unloaded.

:func:`geometric_lead` gives the sail-plan lead of the conventional design rule (Larsson &
Eliasson, *Principles of Yacht Design*, ch. 12 "Balance"): the horizontal distance from the
geometric centre of effort of the sails (area centroid of the set) forward of the geometric
centre of lateral resistance (area centroid of the keel's and rudders' lateral planes, canoe
body excluded), in % LWL; and the lead against the keel's centre of pressure (its quarter
chord at 45 % span, where the model's keel lift acts).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

__all__ = ["COMPONENTS", "yaw_balance", "geometric_lead", "helm_table"]

COMPONENTS = ("sails_side", "sails_heel", "hull_lift", "keel", "boards", "rudder",
              "resistance", "munk")

_MASKED: dict[int, tuple[Any, dict[str, Any]]] = {}


def _masked_models(hm: Any) -> dict[str, Any]:
    """Copies of the hydro model with one part left on (cached per model)."""
    hit = _MASKED.get(id(hm))
    if hit is not None and hit[0] is hm:
        return hit[1]
    nf = len(hm.foil_names)
    groups: dict[str, list[int]] = {"hull_lift": [0], "keel": [], "boards": [], "rudder": []}
    for k in range(1, nf):
        if k == hm.keel_index:
            groups["keel"].append(k)
        elif hm.foil_rudder[k] > 0:
            groups["rudder"].append(k)
        else:
            groups["boards"].append(k)
    zero_res = 0.0 * hm.hull_resistance_n
    out = {}
    for name, idx in groups.items():
        q = np.zeros_like(hm.foil_qcoef)
        q[idx] = hm.foil_qcoef[idx]
        out[name] = dataclasses.replace(hm, foil_qcoef=q, canoe_added_mass=None,
                                        hull_resistance_n=zero_res)
    q0 = 0.0 * hm.foil_qcoef
    out["resistance"] = dataclasses.replace(hm, foil_qcoef=q0, canoe_added_mass=None)
    out["munk"] = dataclasses.replace(hm, foil_qcoef=q0, hull_resistance_n=zero_res)
    _MASKED[id(hm)] = (hm, out)
    return out


def yaw_balance(dyn: Any, state: Any, env: Any, t: float = 0.0) -> list[dict[str, float]]:
    """Yaw moment about the vertical through the CG by source (N m), one dict per boat of
    ``state`` (a :class:`sim.state.BoatState`), plus ``total``, ``rudder_deg``,
    ``rudder_zero_load_deg``, ``rudder_load_deg``, ``leeway_deg``, ``heel_deg`` and
    ``sails_side_force_N`` / ``sails_arm_m`` (the side force's arm forward of the CG)."""
    from yachtsim.forces.hydro.body import hydro_forces_body

    x = np.concatenate([np.asarray(state.eta, float), np.asarray(state.nu, float)], axis=1)
    act = {k: np.asarray(v) for k, v in state.act.items()}
    n = x.shape[0]
    tau, parts = dyn.tau(t, x, act, env, want_parts=True)
    phi, th = x[:, 3], x[:, 4]
    ev = np.stack([-np.sin(th), np.cos(th) * np.sin(phi), np.cos(th) * np.cos(phi)], axis=1)
    aero_m = parts.get("aero_M", np.zeros((n, 3)))
    aero_f = parts.get("aero_F", np.zeros((n, 3)))
    res: dict[str, np.ndarray] = {
        "sails_side": ev[:, 2] * aero_m[:, 2],
        "sails_heel": ev[:, 0] * aero_m[:, 0] + ev[:, 1] * aero_m[:, 1],
    }
    hm = dyn.hydro_model
    from yachtsim.forces.wind import rotation_body_to_ned
    from yachtsim.sim.dynamics import current_rows

    nu_r = x[:, 6:12].copy()  # water-relative: the current in body axes taken out
    rot = rotation_body_to_ned(x[:, 3:6])
    nu_r[:, 0:3] -= np.einsum("nji,nj->ni", rot, current_rows(env, n))
    rep = 1
    nu2 = np.repeat(nu_r, rep, 0)
    eu2 = np.repeat(x[:, 3:6], rep, 0)
    oz2 = np.repeat(-x[:, 2], rep, 0)
    rud2 = np.repeat(np.asarray(act["rudder"], float).reshape(n), rep, 0)
    tab2 = np.repeat(np.asarray(act["tab"], float).reshape(n), rep, 0)
    ox2 = np.full(n * rep, dyn.mass.x_cg_m)
    masked = _masked_models(hm) if hm is not None else {}
    for name in COMPONENTS[2:]:
        if name not in masked:
            res[name] = np.zeros(n)
            continue
        _, m2, _ = hydro_forces_body(masked[name], nu2, eu2, rud2, tab2, ox2, oz2)
        m2 = np.asarray(m2).reshape(n, rep, 3)[:, 0, :]
        res[name] = np.einsum("ni,ni->n", ev, m2)
    total = np.einsum("ni,ni->n", ev, tau[:, 3:6])
    s = sum(res[k] for k in COMPONENTS)
    rest = np.einsum("ni,ni->n", ev, parts.get("restoring", np.zeros((n, 6)))[:, 3:6]
                     + parts.get("damping", np.zeros((n, 6)))[:, 3:6])
    scale = np.maximum.reduce([np.abs(res[k]) for k in COMPONENTS]) + 1.0
    if np.any(np.abs(s + rest - total) > 1e-6 * scale):  # the parts must add up
        raise RuntimeError("yaw_balance: the parts do not add up to the total yaw moment "
                           f"({(s + rest)[0]:.6g} against {total[0]:.6g} N m)")
    rud = np.asarray(act["rudder"], float).reshape(n)
    alpha_r = np.asarray(parts.get("hydro_rudder_alpha_rad", np.full(n, np.nan)),
                         float).reshape(n)
    u, v = nu_r[:, 0], nu_r[:, 1]
    out = []
    for i in range(n):
        d = {k: float(res[k][i]) for k in COMPONENTS}
        fy = float(aero_f[i, 1])
        d.update(total=float(total[i]), rudder_deg=math.degrees(rud[i]),
                 rudder_zero_load_deg=math.degrees(rud[i] - alpha_r[i]),
                 rudder_load_deg=math.degrees(alpha_r[i]),
                 leeway_deg=math.degrees(math.atan2(-v[i], u[i])),
                 heel_deg=math.degrees(phi[i]), sails_side_force_N=fy,
                 sails_arm_m=float(aero_m[i, 2] / fy) if abs(fy) > 1e-9 else float("nan"))
        out.append(d)
    return out


def _foil_centroid(x_le_root: float, root: float, tip: float, span: float,
                   sweep_deg: float, n: int = 400) -> tuple[float, float]:
    """(x of the area centroid, area) of a trapezoidal foil with its quarter-chord line swept
    by ``sweep_deg`` (strips of ``n``)."""
    eta = (np.arange(n) + 0.5) / n
    c = root + (tip - root) * eta
    x_le = x_le_root + 0.25 * root + eta * span * math.tan(math.radians(sweep_deg)) - 0.25 * c
    return float((c * (x_le + 0.5 * c)).sum() / c.sum()), float(c.mean() * span)


def geometric_lead(dyn: Any, sail_set: int = 0) -> dict[str, float]:
    """Sail-plan lead of ``dyn``'s boat (see the module docstring): ``ce_x_m`` (area
    centroid of the sails of ``sail_set``, aft of FP), ``clr_x_m`` (area centroid of keel and
    rudders), ``keel_cp_x_m``, ``lead_pct_lwl`` and ``lead_keel_cp_pct_lwl``."""
    hm, am, boat = dyn.hydro_model, dyn.aero_model, dyn.boat
    lwl = dyn.hp.lwl_m
    ce = float(am.x_ref_m[sail_set])
    xs: list[float] = []
    areas: list[float] = []
    kcp = float("nan")
    if boat.keel is not None and hm.keel_index >= 0:
        k = boat.keel
        ik = hm.keel_index
        c, a = _foil_centroid(float(hm.foil_root_m[ik, 0]), k.root_chord_m, k.tip_chord_m,
                              k.span_m, k.sweep_deg)
        xs.append(c)
        areas.append(a)
        kcp = float(hm.foil_root_m[ik, 0] + hm.foil_cp_x_m[ik])
    ri = list(hm.foil_rudder_idx)
    j = 0
    for r in boat.rudders:
        for _ in (1.0, -1.0) if r.twin else (0.0,):
            i = ri[j]
            j += 1
            c, a = _foil_centroid(float(hm.foil_root_m[i, 0]), r.root_chord_m, r.tip_chord_m,
                                  r.span_m, r.sweep_deg)
            xs.append(c)
            areas.append(a)
    clr = float(np.dot(xs, areas) / np.sum(areas)) if areas else float("nan")
    return {"ce_x_m": ce, "clr_x_m": clr, "keel_cp_x_m": kcp,
            "lead_pct_lwl": 100.0 * (clr - ce) / lwl,
            "lead_keel_cp_pct_lwl": 100.0 * (kcp - ce) / lwl}


def helm_table(boat: Any, tws_kn: Any = (6.0, 8.0, 10.0, 12.0, 16.0, 20.0),
               sail_set: int = 0) -> list[dict[str, Any]]:
    """The steady helm of ``boat`` (a ``Boat`` or a boat-file path) on the beat of the
    simulated model at each TWS: one plain record per wind speed with ``tws_kn``,
    ``twa_deg`` (heading), ``speed_kn``, the :func:`yaw_balance` figures of the simulator's
    steady state (helm = ``rudder_deg``, + = lee helm on starboard tack) and the boat's
    :func:`geometric_lead` (``benchmarks/manoeuvres.py --helm`` prints it)."""
    from yachtsim.forces.boat import Boat, load_boat
    from yachtsim.forces.constants import KNOT
    from yachtsim.forces.wind import WindField
    from yachtsim.sim.api import beat_angle, make_env, steady_state, vpp_forces
    from yachtsim.sim.dynamics import build_dynamics

    b = boat if isinstance(boat, Boat) else load_boat(boat)
    bf = vpp_forces(b)
    dyn = build_dynamics(b, aero=None if bf is None else bf.aero,
                         hydro=None if bf is None else bf.hydro)
    lead = geometric_lead(dyn, sail_set)
    out: list[dict[str, Any]] = []
    for tws in tws_kn:
        env = make_env(WindField(tws_ms=float(tws) * KNOT), 1)
        twa = beat_angle(b, float(tws) * KNOT, False, sail_set)
        st, info = steady_state(dyn, env, twa, sail_set=sail_set)
        rec: dict[str, Any] = {"boat": b.name, "tws_kn": float(tws),
                               "twa_deg": math.degrees(twa),
                               "speed_kn": float(info.speed_ms[0]) / KNOT,
                               "converged": bool(info.converged[0])}
        rec.update(yaw_balance(dyn, st, env)[0])
        rec.update(lead)
        out.append(rec)
    return out
