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

import math
from dataclasses import dataclass, field

import numpy as np
from yachtsim.forces.aero.collective import (
    N_COEF,
    reef_factors,
    sail_set_coefficients,
    set_coefficients1,
)
from yachtsim.forces.aero.model import AeroModel
from yachtsim.forces.aero.windage import (
    ELEMENTS,
    drag_area,
    drag_area1,
    element_state,
    element_state1,
)
from yachtsim.forces.constants import RHO_AIR
from yachtsim.forces.errors import UserError
from yachtsim.forces.jit import njit
from yachtsim.forces.wind import air_frame1, apparent_wind_orc, relative_air_at1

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


# parts of the body view (:func:`body1`), offsets into its ``parts`` row
BODY_PARTS = {"sails_F": (0, 3), "sails_M": (3, 6), "windage_F": (6, 9), "windage_M": (9, 12),
              "aws_ms": 12, "awa_rad": 13, "cl": 14, "cd": 15, "area_m2": 16,
              "ce_body_m": (17, 20), "zce_m": 20, "ftj": 21, "rfm": 22, "reef": 23}
N_BODY_PARTS = 24


@njit
def body1(tabc, slot, sets, glob, kheff_c, fcd_knots, fcd_coef, windage, k: int, flat: float,
          reef: float, tws: float, twd: float, phi: float, theta: float, psi: float, u: float,
          v: float, w: float, p: float, q: float, r: float, ox: float, oz: float,
          F: np.ndarray, M: np.ndarray, parts: np.ndarray) -> None:
    """Aerodynamic force ``F`` (3) and moment ``M`` (3) in body axes about the body origin of
    one boat, and its :data:`BODY_PARTS` (module docstring; the arrays are the model's
    ``AeroArrays``). Compiled (``forces.jit``): the simulator's kernel calls it per stage,
    :func:`aero_forces_body` over a batch."""
    co = np.empty(N_COEF)
    ftj, rfm, reef_o = reef_factors(sets, k, reef)
    frame = air_frame1(twd, phi, theta, psi)
    # sails: relative air at the set's reference point
    px, pz = ox - sets[k, 11], oz - sets[k, 10]
    fx, fy, _fz, _h = relative_air_at1(frame, tws, u, v, w, p, q, r, px, 0.0, pz, oz)
    vv = math.hypot(fx, fy)
    awa = math.atan2(-fy, -fx)
    set_coefficients1(tabc, slot, sets, glob, kheff_c, fcd_knots, fcd_coef, k,
                      abs(awa) * _R2D, vv, flat, reef, True, co)
    cl, cd, a_ref, zc, xc = co[0], co[1], co[4], co[5], co[6]
    half = 0.5 * RHO_AIR * a_ref * vv
    sgn = (awa > 0.0) - (awa < 0.0)
    cdv = half * cd
    clv = half * cl * sgn
    sfx = cdv * fx - clv * fy
    sfy = cdv * fy + clv * fx
    rx, rz = ox - xc, oz - (glob[5] + zc)
    # r x F with F = (Fx, Fy, 0), r = (rx, 0, rz)
    smx, smy, smz = -rz * sfy, rz * sfx, rx * sfy
    # windage: each element's drag along its own relative air, at its own point
    sh = abs(math.sin(phi))
    wfx = wfy = wmx = wmy = wmz = 0.0
    for i in range(windage.shape[0]):
        row = windage[i]
        ze, af, asd = element_state1(row, rfm, sh)
        ex_, ez_ = ox - row[0], oz - ze
        ex, ey, _ez, _he = relative_air_at1(frame, tws, u, v, w, p, q, r, ex_, 0.0, ez_, oz)
        ve = math.hypot(ex, ey)
        vs = max(ve, 1e-9)
        dv = 0.5 * RHO_AIR * drag_area1(row, af, asd, -ex / vs, abs(ey) / vs) * ve
        gx, gy = dv * ex, dv * ey
        wfx += gx
        wfy += gy
        wmx += -ez_ * gy
        wmy += ez_ * gx
        wmz += ex_ * gy
    F[0] = sfx + wfx
    F[1] = sfy + wfy
    F[2] = 0.0
    M[0] = smx + wmx
    M[1] = smy + wmy
    M[2] = smz + wmz
    parts[0], parts[1], parts[2] = sfx, sfy, 0.0
    parts[3], parts[4], parts[5] = smx, smy, smz
    parts[6], parts[7], parts[8] = wfx, wfy, 0.0
    parts[9], parts[10], parts[11] = wmx, wmy, wmz
    parts[12], parts[13], parts[14], parts[15], parts[16] = vv, awa, cl, cd, a_ref
    parts[17], parts[18], parts[19] = rx, 0.0, rz
    parts[20], parts[21], parts[22], parts[23] = zc, ftj, rfm, reef_o


@njit
def _body_batch(tabc, slot, sets, glob, kheff_c, fcd_knots, fcd_coef, windage, k, flat, reef,
                tws, twd, euler, nu, ox, oz, F, M, parts):
    for i in range(k.shape[0]):
        body1(tabc, slot, sets, glob, kheff_c, fcd_knots, fcd_coef, windage, k[i], flat[i],
              reef[i], tws[i], twd[i], euler[i, 0], euler[i, 1], euler[i, 2], nu[i, 0],
              nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5], ox[i], oz[i], F[i], M[i],
              parts[i])


def aero_forces_body(model: AeroModel, sail_set: np.ndarray | int, flat: np.ndarray | float,
                     reef: np.ndarray | float, tws_ref_ms: np.ndarray | float,
                     twd_rad: np.ndarray | float, euler: np.ndarray, nu: np.ndarray,
                     origin_x_m: np.ndarray | float, origin_z_m: np.ndarray | float
                     ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Aerodynamic force F (..., 3) and moment M (..., 3) in body axes about the body origin.

    ``euler`` (..., 3) = (phi, theta, psi); ``nu`` (..., 6) body velocities over ground;
    ``origin_x_m`` body origin aft of FP; ``origin_z_m`` body origin above the waterline.
    :func:`body1` (compiled) over the broadcast batch.
    """
    m = model
    e = np.asarray(euler, dtype=float)
    n = np.asarray(nu, dtype=float)
    scal = (flat, reef, tws_ref_ms, twd_rad, origin_x_m, origin_z_m)
    kk = _sets(m, sail_set)
    shape = np.broadcast_shapes(kk.shape, e.shape[:-1], n.shape[:-1], *map(np.shape, scal))
    N = int(np.prod(shape)) if shape else 1

    def flat1(x: np.ndarray | float) -> np.ndarray:
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float),
                                                    shape).reshape(N))

    k = np.ascontiguousarray(np.broadcast_to(kk, shape).reshape(N), dtype=np.int64)
    e = np.ascontiguousarray(np.broadcast_to(e, shape + (3,)).reshape(N, 3))
    n = np.ascontiguousarray(np.broadcast_to(n, shape + (6,)).reshape(N, 6))
    F = np.empty((N, 3))
    M = np.empty((N, 3))
    P = np.empty((N, N_BODY_PARTS))
    a = m.arrays
    _body_batch(a.tabc, a.slot, a.sets, a.glob, a.kheff_c, a.fcd_knots, a.fcd_coef, a.windage,
                k, flat1(flat), flat1(reef), flat1(tws_ref_ms), flat1(twd_rad), e, n,
                flat1(origin_x_m), flat1(origin_z_m), F, M, P)
    parts = {}
    for key, ix in BODY_PARTS.items():
        if isinstance(ix, tuple):
            parts[key] = P[:, ix[0]:ix[1]].reshape(shape + (3,))
        else:
            parts[key] = P[:, ix].reshape(shape)
    return F.reshape(shape + (3,)), M.reshape(shape + (3,)), parts
