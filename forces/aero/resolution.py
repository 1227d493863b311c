"""Resolution of the aerodynamic forces: the ORC 2-equation view (section 5.5, eqs.
5.50-5.57) and the full 3-D force and moment in body axes for the simulator.

ORC view (:func:`aero_orc`): apparent wind at the sail set's reference height (eqs. 7.1-7.3,
heel included), collective CL/CD (5.47), then CR = CL sin b - CD cos b (5.50),
CH = CL cos b + CD sin b (5.51), FRA/FHA = C q A_ref + windage (5.52-5.55),
HMA = q A_ref CH (HBI + ZCE) + windage moments (5.56-5.57). ZCE already contains the reef
scaling (see :mod:`forces.aero.depowering`), so the ``ZCE x REEF`` of eq. 5.57 is not applied
a second time.

Body view (:func:`aero_forces_body`): the relative air velocity is computed in body axes at
the sail set's reference point and at each windage element, with the wind gradient at the
point's actual height and the boat's rotation (``forces.wind.apparent_wind_body``). The flow is
projected on the body x-y plane (the plane normal to the mast): this is exactly ORC's heel
treatment (the cross-wind component times cos heel) generalised to any attitude, and it
gives the signed AWA = atan2(-v_y, -v_x). Sail lift and drag use the same collective
coefficients as the ORC view (with the simulator's luffing taper of the lift near 0 and 180
deg, see ``forces.aero.model.LUFF_TAPER_180_DEG``); drag acts along the projected flow, lift
normal to it in the x-y plane towards leeward-forward, both at the 3-D centre of effort
(x_ce, 0, HBI + ZCE) of the sail set; each windage element's drag acts along its own
projected flow at its own point. Moments are about the body origin.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from yachtsim.forces.aero.collective import sail_set_coefficients
from yachtsim.forces.aero.fast import body_scalar, orc_scalar
from yachtsim.forces.aero.model import AeroModel
from yachtsim.forces.aero.windage import ELEMENTS, drag_area, element_state
from yachtsim.forces.constants import RHO_AIR
from yachtsim.forces.errors import UserError
from yachtsim.forces.wind import apparent_wind_orc, relative_air_components

_R2D = 180.0 / np.pi


@dataclass(frozen=True)
class AeroResult:
    """ORC 2-equation aerodynamic result (section 5.5); arrays of the broadcast shape."""

    drive_N: np.ndarray
    heeling_force_N: np.ndarray
    heeling_moment_Nm: np.ndarray
    lift_N: np.ndarray
    drag_N: np.ndarray
    ceh_m: np.ndarray
    aws_ms: np.ndarray
    awa_rad: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    area_m2: np.ndarray
    heff_m: np.ndarray
    windage_drive_N: np.ndarray
    windage_heeling_force_N: np.ndarray
    windage_heeling_moment_Nm: np.ndarray
    parts: dict[str, np.ndarray] = field(default_factory=dict)


_RESULT_FIELDS = ("drive_N", "heeling_force_N", "heeling_moment_Nm", "lift_N", "drag_N", "ceh_m",
                  "aws_ms", "awa_rad", "cl", "cd", "area_m2", "heff_m", "windage_drive_N",
                  "windage_heeling_force_N", "windage_heeling_moment_Nm")


def _sets(m: AeroModel, sail_set: np.ndarray) -> np.ndarray:
    k = np.asarray(sail_set)
    if k.dtype.kind not in "iu":
        if not np.all(k == np.round(k)):
            raise UserError(f"sail_set = {sail_set}: must be integer indices of "
                            f"{m.sail_sets}")
        k = k.astype(np.intp)
    if k.size and (k.min() < 0 or k.max() >= len(m.sail_sets)):
        raise UserError(f"sail_set = {sail_set}: out of range 0..{len(m.sail_sets) - 1} "
                        f"({', '.join(m.sail_sets)})")
    return k


def aero_orc(model: AeroModel, sail_set: np.ndarray | int, tws_ms: np.ndarray | float,
             twa_rad: np.ndarray | float, boat_speed_ms: np.ndarray | float,
             heel_rad: np.ndarray | float, flat: np.ndarray | float,
             reef: np.ndarray | float) -> AeroResult:
    """ORC 5.5 drive, heeling force and heeling moment (about the waterplane) of a sail set.

    ``tws_ms`` true wind at 10 m; ``twa_rad`` 0..pi; ``heel_rad`` >= 0; ``flat`` 0..1;
    ``reef``: RED/2 for jib sets, REEF otherwise (see docs/aero.md). Broadcasts.
    """
    m = model
    args = (tws_ms, twa_rad, boat_speed_ms, heel_rad, flat, reef)
    if all(type(x) is float or np.size(x) == 1 for x in (sail_set, *args)):
        # scalar fast path (same formulas in Python floats, forces/aero/fast.py)
        ki = sail_set if type(sail_set) is int else _sets(m, sail_set).reshape(-1)[0]
        if not 0 <= ki < len(m.sail_sets):
            _sets(m, np.asarray(sail_set))
        shape = np.broadcast_shapes(np.shape(sail_set),
                                    *[np.shape(x) for x in args if type(x) is not float])
        fv = [x if type(x) is float else float(np.asarray(x).reshape(-1)[0]) for x in args]
        o = orc_scalar(m, m.fast.sets[int(ki)], *fv)

        def w(x: float) -> np.ndarray:
            return np.float64(x) if not shape else np.full(shape, x)  # type: ignore[return-value]

        fields = {f: w(o.pop(f)) for f in _RESULT_FIELDS}
        return AeroResult(**fields, parts={key: w(val) for key, val in o.items()})
    k0, tws, twa, vs, heel, fl, rf = np.broadcast_arrays(
        _sets(m, sail_set), *(np.asarray(x, dtype=float) for x in
                              (tws_ms, twa_rad, boat_speed_ms, heel_rad, flat, reef)))
    shape = k0.shape
    k, tws, twa, vs, heel, fl, rf = (a.reshape(-1) for a in (k0, tws, twa, vs, heel, fl, rf))
    heel = np.abs(heel)
    twa = np.abs(twa)
    w = m.windage
    # rfm is needed for the windage heights before the sail call: same rule as collective
    isj = m.is_jib_set[k]
    reef_o = np.clip(rf, m.reef_min[k], 1.0)
    rfm = np.where(isj, np.clip(2.0 * np.clip(rf, 0.0, 1.0), 0.0, 1.0), reef_o)
    sin_h = np.sin(heel)
    z_e, af, aside = element_state(w, rfm, sin_h)
    z_all = np.concatenate([m.z_ref_m[k][:, None], z_e], axis=1)
    aws, awa = apparent_wind_orc(tws[:, None], twa[:, None], vs[:, None], heel[:, None], z_all)
    beta = np.abs(awa)
    cb, sb = np.cos(beta), np.sin(beta)
    q = 0.5 * RHO_AIR * aws * aws
    co = sail_set_coefficients(m, k, beta[:, 0] * _R2D, aws[:, 0], fl, rf)
    cl, cd, a_ref = co["cl"], co["cd"], co["area_m2"]
    qa = q[:, 0] * a_ref
    cr = cl * sb[:, 0] - cd * cb[:, 0]
    ch = cl * cb[:, 0] + cd * sb[:, 0]
    fra_s, fha_s = cr * qa, ch * qa
    ceh = m.hbi_m + co["zce_m"]
    hma_s = fha_s * ceh
    d_e = q[:, 1:] * drag_area(w, af, aside, cb[:, 1:], sb[:, 1:])
    fra_e, fha_e = -d_e * cb[:, 1:], d_e * sb[:, 1:]
    hma_e = fha_e * z_e

    def r(a: np.ndarray) -> np.ndarray:
        return a.reshape(shape)

    parts: dict[str, np.ndarray] = {
        "sails_drive_N": r(fra_s), "sails_heeling_force_N": r(fha_s),
        "sails_heeling_moment_Nm": r(hma_s), "clmax": r(co["clmax"]), "cd0max": r(co["cd0max"]),
        "ftj": r(co["ftj"]), "rfm": r(co["rfm"]), "reef": r(co["reef"]),
        "kheff": r(co["kheff"]), "shape": r(co["shape"] * np.ones_like(fl)),
        "power": r(co["power"] * np.ones_like(fl)), "x_ce_m": r(co["x_ce_m"])}
    for i, name in enumerate(ELEMENTS):
        parts[f"{name}_drive_N"] = r(fra_e[:, i])
        parts[f"{name}_heeling_force_N"] = r(fha_e[:, i])
        parts[f"{name}_heeling_moment_Nm"] = r(hma_e[:, i])
        parts[f"{name}_z_m"] = r(z_e[:, i])
        parts[f"{name}_aws_ms"] = r(aws[:, 1 + i])
    return AeroResult(
        drive_N=r(fra_s + fra_e.sum(1)), heeling_force_N=r(fha_s + fha_e.sum(1)),
        heeling_moment_Nm=r(hma_s + hma_e.sum(1)), lift_N=r(cl * qa), drag_N=r(cd * qa),
        ceh_m=r(ceh), aws_ms=r(aws[:, 0]), awa_rad=r(beta[:, 0]), cl=r(cl), cd=r(cd),
        area_m2=r(a_ref), heff_m=r(co["heff_m"]), windage_drive_N=r(fra_e.sum(1)),
        windage_heeling_force_N=r(fha_e.sum(1)), windage_heeling_moment_Nm=r(hma_e.sum(1)),
        parts=parts)


def relative_wind_xy(tws: np.ndarray, twd: np.ndarray, euler: np.ndarray, nu: np.ndarray,
                     pts: np.ndarray, oz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Body x and y of :func:`forces.wind.apparent_wind_body` for points (N, K, 3) of boats
    whose states are (N,) (:func:`forces.wind.relative_air_components`)."""
    vx, vy, _vz, _h = relative_air_components(tws[:, None], twd[:, None], euler[:, None, :],
                                              nu[:, None, :], pts, oz[:, None])
    return vx, vy


def aero_forces_body(model: AeroModel, sail_set: np.ndarray | int, flat: np.ndarray | float,
                     reef: np.ndarray | float, tws_ref_ms: np.ndarray | float,
                     twd_rad: np.ndarray | float, euler: np.ndarray, nu: np.ndarray,
                     origin_x_m: np.ndarray | float, origin_z_m: np.ndarray | float
                     ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Aerodynamic force F (..., 3) and moment M (..., 3) in body axes about the body origin.

    ``euler`` (..., 3) = (phi, theta, psi); ``nu`` (..., 6) body velocities over ground;
    ``origin_x_m`` body origin aft of FP; ``origin_z_m`` body origin above the waterline.
    """
    m = model
    e = np.asarray(euler, dtype=float)
    n = np.asarray(nu, dtype=float)
    scal = (flat, reef, tws_ref_ms, twd_rad, origin_x_m, origin_z_m)
    if e.size == 3 and n.size == 6 and all(type(x) is float or np.size(x) == 1
                                           for x in (sail_set, *scal)):
        # scalar fast path (same formulas in Python floats, forces/aero/fast.py)
        ki = sail_set if type(sail_set) is int else _sets(m, sail_set).reshape(-1)[0]
        if not 0 <= ki < len(m.sail_sets):
            _sets(m, np.asarray(sail_set))
        shape = np.broadcast_shapes(np.shape(sail_set), e.shape[:-1], n.shape[:-1],
                                    *[np.shape(x) for x in scal if type(x) is not float])
        fv = [x if type(x) is float else float(np.asarray(x).reshape(-1)[0]) for x in scal]
        ev = e.reshape(-1).tolist()
        F1, M1, p1 = body_scalar(m, m.fast.sets[int(ki)], fv[0], fv[1], fv[2], fv[3], ev[0],
                                 ev[1], ev[2], tuple(n.reshape(-1).tolist()), fv[4], fv[5])
        return (np.array(F1).reshape(shape + (3,)), np.array(M1).reshape(shape + (3,)),
                {key: np.array(val).reshape(shape + np.shape(val)) for key, val in p1.items()})
    kk = _sets(m, sail_set)
    shape = np.broadcast_shapes(kk.shape, e.shape[:-1], n.shape[:-1], *map(np.shape, scal))
    N = int(np.prod(shape)) if shape else 1

    def flat1(x: np.ndarray | float) -> np.ndarray:
        return np.broadcast_to(np.asarray(x, dtype=float), shape).reshape(N)

    k = np.broadcast_to(kk, shape).reshape(N)
    fl, rf, tws, twd = flat1(flat), flat1(reef), flat1(tws_ref_ms), flat1(twd_rad)
    ox, oz = flat1(origin_x_m), flat1(origin_z_m)
    e = np.broadcast_to(e, shape + (3,)).reshape(N, 3)
    n = np.broadcast_to(n, shape + (6,)).reshape(N, 6)
    w = m.windage
    isj = m.is_jib_set[k]
    reef_o = np.clip(rf, m.reef_min[k], 1.0)
    rfm = np.where(isj, np.clip(2.0 * np.clip(rf, 0.0, 1.0), 0.0, 1.0), reef_o)
    z_e, af, aside = element_state(w, rfm, np.abs(np.sin(e[:, 0])))
    K = z_e.shape[1]
    pts = np.zeros((N, K + 1, 3))
    pts[:, 0, 0] = ox - m.x_ref_m[k]
    pts[:, 0, 2] = oz - m.z_ref_m[k]
    pts[:, 1:, 0] = ox[:, None] - w.x_m
    pts[:, 1:, 2] = oz[:, None] - z_e
    fx, fy = relative_wind_xy(tws, twd, e, n, pts, oz)
    vv = np.hypot(fx, fy)
    vs = np.maximum(vv, 1e-9)
    # sails
    awa = np.arctan2(-fy[:, 0], -fx[:, 0])
    co = sail_set_coefficients(m, k, np.abs(awa) * _R2D, vv[:, 0], fl, rf, body=True)
    half_rho_a = 0.5 * RHO_AIR * co["area_m2"]
    # L and D per unit velocity squared; forces = q A (cd u + s cl n), u = f/|f|
    sgn = np.sign(awa)
    cdv = half_rho_a * co["cd"] * vv[:, 0]  # times (fx, fy) gives D u
    clv = half_rho_a * co["cl"] * vv[:, 0] * sgn
    F = np.zeros((N, 3))
    F[:, 0] = cdv * fx[:, 0] - clv * fy[:, 0]
    F[:, 1] = cdv * fy[:, 0] + clv * fx[:, 0]
    rce = np.zeros((N, 3))
    rce[:, 0] = ox - co["x_ce_m"]
    rce[:, 2] = oz - (m.hbi_m + co["zce_m"])
    Ms = np.cross(rce, F)
    # windage
    cda = drag_area(w, af, aside, -fx[:, 1:] / vs[:, 1:], np.abs(fy[:, 1:]) / vs[:, 1:])
    dv = 0.5 * RHO_AIR * cda * vv[:, 1:]
    Fw = np.zeros((N, K, 3))
    Fw[..., 0] = dv * fx[:, 1:]
    Fw[..., 1] = dv * fy[:, 1:]
    Mw = np.cross(pts[:, 1:, :], Fw).sum(axis=1)
    Fw = Fw.sum(axis=1)
    Ft = (F + Fw).reshape(shape + (3,))
    Mt = (Ms + Mw).reshape(shape + (3,))

    def r(a: np.ndarray) -> np.ndarray:
        return a.reshape(shape + a.shape[1:])

    parts = {"sails_F": r(F), "sails_M": r(Ms), "windage_F": r(Fw), "windage_M": r(Mw),
             "aws_ms": r(vv[:, 0]), "awa_rad": r(awa), "cl": r(co["cl"]), "cd": r(co["cd"]),
             "area_m2": r(co["area_m2"]), "ce_body_m": r(rce), "zce_m": r(co["zce_m"]),
             "ftj": r(co["ftj"]), "rfm": r(co["rfm"]), "reef": r(co["reef"])}
    return Ft, Mt, parts
