"""A boat's own leeway model for the estimator, from the simulator's steady states.

The instrument model lambda = K heel / u^2 (one K for every boat) says that the side force
balancing the heeling moment, proportional to the heel, is made by the keel at a leeway
proportional to side force over dynamic pressure (u^2). A real boat's righting moment is
not linear in heel (its GZ curve, and crew weight on the rail already at zero heel), so
K varies with heel: for the YD-41 from about 17 deg kn^2/deg at 22 deg heel to 27 near
upright. The model here keeps the physics and drops the constant: lambda u^2 = g(|heel|),
with g tabulated from the simulator's steady states (`sim.steady.solve_steady`) at TWA
40-100 deg, where a side force makes the heel, over a few wind speeds: the median of g in
each heel band. With the apparent wind further aft than `MAX_AWA_DEG` the model gives no
leeway. A log made by the simulator is then estimated with the
leeway the simulated boat really had, and the current is not asked to absorb the difference
(see docs/replay.md, "round trip").
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from yachtsim.sim.estimation.kalman import KN, LeewayModel

_CACHE: dict[Any, LeewayModel] = {}
MAX_AWA_DEG = 110.0

TWS_GRID_KN = (8.0, 12.0, 16.0)
#: upwind and reaching only: downwind the heel comes from the rig's roll, not from a side
#: force the keel must balance, and the leeway is small (under a degree for the YD-41);
#: the model answers 0 there (`LeewayModel.max_awa_deg`)
TWA_GRID_DEG = (40.0, 52.0, 65.0, 80.0, 100.0)
TWA_FINE_DEG = (38.0, 42.0, 46.0, 52.0, 60.0, 70.0, 85.0, 100.0)
HEEL_BANDS_DEG = (0.0, 2.0, 5.0, 8.0, 11.0, 14.0, 17.0, 20.0, 23.0, 26.0, 30.0)


def steady_points(boat: Any, tws_kn=TWS_GRID_KN, twa_deg=TWA_GRID_DEG, trim: Any = None
                  ) -> list[tuple[float, float, float, float]]:
    """(tws_kn, heel_deg, u_kn, leeway_deg) of the simulator's converged steady states
    (`sim.steady.solve_steady`, all points in one batched Newton solve, crew to windward;
    sails at full power, or trimmed by ``trim`` (a `sim.autotrim.TrimTable`, looked up at
    each point's apparent wind angle after a first full-power solve), as the simulator's
    auto-trim sails them)."""
    from yachtsim.forces.wind import WindField
    from yachtsim.sim.api import make_env, vpp_forces
    from yachtsim.sim.dynamics import build_dynamics
    from yachtsim.sim.steady import solve_steady

    bf = vpp_forces(boat)
    dyn = build_dynamics(boat, aero=bf.aero if bf is not None else "build",
                         hydro=bf.hydro if bf is not None else "build")
    tws = np.repeat(np.asarray(tws_kn, float), len(twa_deg))
    twa = np.radians(np.tile(np.asarray(twa_deg, float), len(tws_kn)))
    n = twa.size
    ref = float(tws.max()) * KN
    env = make_env(WindField(tws_ms=ref, twd_rad=0.0), n=n, tws_scale=tws * KN / ref)
    psi = np.mod(-twa, 2 * np.pi)
    g_u = 0.28 * math.sqrt(9.81 * dyn.hp.lwl_m)
    ones = np.ones(n)
    act = {"rudder": 2 * np.pi / 180 * ones, "tab": 0 * ones, "flat": ones.copy(),
           "reef": ones.copy(), "crew": ones.copy(), "sheet": ones.copy(), "cant": 0 * ones,
           "sail_set": np.zeros(n, int)}
    z0 = np.stack([g_u * ones, -0.05 * g_u * ones, np.full(n, dyn.restoring.down0_m),
                   -np.radians(15.0) * ones, 0 * ones, act["rudder"]], axis=1)
    res = solve_steady(dyn, env, psi, act, z0)
    if trim is not None:
        from yachtsim.forces.wind import apparent_wind_orc

        u0, v0, ph0 = res.x[:, 0], res.x[:, 1], res.x[:, 3]
        _, awa = apparent_wind_orc(tws * KN, twa, np.hypot(u0, v0 / np.cos(ph0)))
        flat, reef, crew = trim.at(np.asarray(awa, float))
        act = dict(act, flat=np.asarray(flat, float), reef=np.asarray(reef, float),
                   crew=np.asarray(crew, float))
        res = solve_steady(dyn, env, psi, act, np.where(res.converged[:, None], res.x, z0))
    z = res.x
    out = []
    for k in range(n):
        u, v, heel = float(z[k, 0]), float(z[k, 1]), float(z[k, 3])
        vh = v / math.cos(heel)  # horizontal sideways speed (body y is heeled)
        if bool(res.converged[k]) and u > 0.3 and abs(heel) < math.radians(60):
            out.append((float(tws[k]), math.degrees(heel), math.hypot(u, vh) / KN,
                        math.degrees(math.atan2(vh, u))))
    return out


def leeway_model_for(boat: Any, tws_kn: float | None = None) -> LeewayModel | None:
    """The boat's leeway model (cached per boat); None when no steady state converges.

    With ``tws_kn`` (the log's wind) the points are at 0.9, 1 and 1.1 x that wind with the
    simulator's auto-trim for it (`sim.api.trim_table_for`, the table a branch in that wind
    sails with), which is what a log made by the simulator had."""
    key = id(boat), getattr(boat, "name", ""), None if tws_kn is None else round(tws_kn, 1)
    if key in _CACHE:
        return _CACHE[key]
    if tws_kn is not None and math.isfinite(tws_kn) and tws_kn > 2.0:
        from yachtsim.sim.api import trim_table_for

        trim = trim_table_for(boat, tws_kn * KN)
        pts = steady_points(boat, (0.9 * tws_kn, tws_kn, 1.1 * tws_kn), TWA_FINE_DEG, trim)
    else:
        pts = steady_points(boat)
    if len(pts) < 4:
        return None
    heel = np.abs(np.array([p[1] for p in pts]))
    g = np.array([abs(p[3]) * p[2] ** 2 for p in pts])
    hs, gs = [0.0], [0.0]
    for lo, hi in zip(HEEL_BANDS_DEG[:-1], HEEL_BANDS_DEG[1:], strict=True):
        m = (heel >= lo) & (heel < hi)
        if m.any():
            hs.append(float(np.median(heel[m])))
            gs.append(float(np.median(g[m])))
    m = heel >= HEEL_BANDS_DEG[-1]
    if m.any():
        hs.append(float(np.median(heel[m])))
        gs.append(float(np.median(g[m])))
    order = np.argsort(hs)
    hs_a, gs_a = np.asarray(hs)[order], np.asarray(gs)[order]
    keep = np.concatenate([[True], np.diff(hs_a) > 1e-6])
    winds = sorted({round(p[0], 1) for p in pts})
    model = LeewayModel(tuple(float(x) for x in hs_a[keep]), tuple(float(x) for x in gs_a[keep]),
                        max_awa_deg=MAX_AWA_DEG,
                        source=f"steady states of {getattr(boat, 'name', 'the boat')} "
                        f"({len(pts)} points, TWS {winds[0]:g}-{winds[-1]:g} kn)")
    _CACHE[key] = model
    return model
