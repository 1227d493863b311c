"""Hydrodynamic force and moment on the moving hull in body axes (the simulator's view; the
VPP's balanced mode uses it too): :func:`hydro_forces_body`, compiled per state in
:func:`body1`.

The hull, the keel, boards and rudders are stacked lifting surfaces (``forces.hydro.lift``,
full angle-of-attack range), each at its centre of pressure with the local inflow of the
moving boat (rotation included) and its immersed span at heel (:func:`wet_span1`); the keel's
downwash turns the rudder's inflow (van Oossanen 1993); the heeled hull's zero-lift leeway
(Keuning & Verwerft 2009, ``forces.hydro.induced``); the canoe body's resistance is a bilinear
table in (Fn on LSM1, |heel|) built by :func:`forces.hydro.model.build_hydro`, acting along the
hull point's horizontal flow; the Munk couple of the canoe body
(``forces.hydro.added_mass``). Every formula and deviation: ``docs/hydro.md``.

The model is flattened into :class:`HydroArrays` when it is built; :func:`body1` is compiled
(``forces.jit``) and serves one boat (the simulator's kernel calls it every RK4 stage) and any
batch (:func:`hydro_forces_body` loops it).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from yachtsim.forces.hydro.added_mass import munk_yaw_moment1
from yachtsim.forces.hydro.induced import hull_asymmetry_yaw1
from yachtsim.forces.hydro.lift import foil_coefficients1
from yachtsim.forces.jit import njit

if TYPE_CHECKING:  # pragma: no cover
    from yachtsim.forces.hydro.model import HydroModel

IMMERSION_BAND_M = 0.05  # depth band over which a foil section goes from dry to wet (m)

FOIL_COLS = ("x_root", "y_root", "z_root", "span_dir_y", "span_dir_z", "span", "cp_x",
             "normal_y", "normal_z", "slope", "cd0", "stall", "width", "cd90", "induced_k",
             "qcoef", "rudder", "tab_gain", "wet_mask")
GLOB_COLS = ("hull_point_x", "hull_point_z", "inv_sqrt_gl", "keel_index", "has_rudder",
             "n_hull_keel", "hull_asym", "bwl_over_tc", "downwash_k", "has_munk", "mx_kg",
             "my_upright_kg", "my_heeled_kg", "fn_step", "heel_step_rad")
PART_NAMES = ("leeway_rad", "clr_x_m", "lift_hull_keel_N", "rudder_alpha_rad",
              "rudder_lift_N", "rudder_drag_N", "resistance_N", "induced_N")
N_PARTS = len(PART_NAMES)


class HydroArrays(NamedTuple):
    """The body model flattened for the compiled kernel: ``foils`` (nf, :data:`FOIL_COLS`),
    ``glob`` (:data:`GLOB_COLS`), ``table`` the resistance table (n_fn, n_heel), N."""

    foils: np.ndarray
    glob: np.ndarray
    table: np.ndarray


def hydro_arrays(m: HydroModel, fn_step: float, heel_step_deg: float) -> HydroArrays:
    """:class:`HydroArrays` of a model (``HydroModel.arrays`` builds it once)."""
    r, sd, nm = m.foil_root_m, m.foil_span_dir, m.foil_normal
    foils = np.column_stack([r[:, 0], r[:, 1], r[:, 2], sd[:, 1], sd[:, 2], m.foil_span_m,
                             m.foil_cp_x_m, nm[:, 1], nm[:, 2], m.foil_slope, m.foil_cd0,
                             m.foil_stall, m.foil_width, m.foil_cd90, m.foil_induced_k,
                             m.foil_qcoef, m.foil_rudder, m.foil_tab_gain, m.foil_wet_mask])
    ca = m.canoe_added_mass
    glob = np.array([m.hull_point_m[0], m.hull_point_m[2], m.inv_sqrt_gl, m.keel_index,
                     float(m.has_rudder), m.n_hull_keel, float(m.hull_asym_foil),
                     m.bwl_over_tc, m.downwash_k, float(ca is not None),
                     ca.mx_kg if ca is not None else 0.0,
                     ca.my_upright_kg if ca is not None else 0.0,
                     ca.my_heeled_kg if ca is not None else 0.0, fn_step,
                     math.radians(heel_step_deg)], dtype=float)
    return HydroArrays(np.ascontiguousarray(foils, dtype=float), glob,
                       np.ascontiguousarray(m.hull_resistance_n, dtype=float))


@njit
def _p_wet(x: float) -> float:
    """Antiderivative of a section's wet fraction vs x = its depth + IMMERSION_BAND_M / 2 (m):
    0 higher than the band above the static waterline, a linear ramp across it, 1 below the
    waterline (a section at or below the waterline is fully wet, as in the ORC view)."""
    hw = 0.5 * IMMERSION_BAND_M
    xc = min(max(x, -hw), hw)
    return (xc + hw) ** 2 / (2.0 * IMMERSION_BAND_M) + max(x - hw, 0.0)


@njit
def wet_span1(root_depth: float, grad: float, span: float) -> tuple[float, float]:
    """Immersed length of a straight foil (root depth, depth gradient along the span, span)
    and the span position of its centre of pressure (45 % of the wet length from its
    root-side end). Continuous in heel, also when the foil lies along the surface (heel
    through 90 deg) or points up out of the water."""
    rd = root_depth + 0.5 * IMMERSION_BAND_M
    gs = grad * span
    if abs(gs) < 1e-6:
        wet = min(max((rd + 0.5 * gs) / IMMERSION_BAND_M + 0.5, 0.0), 1.0) * span
    else:
        wet = (_p_wet(rd + gs) - _p_wet(rd)) / grad
    wet = min(max(wet, 0.0), span)
    t = min(max(0.5 + gs / IMMERSION_BAND_M, 0.0), 1.0)
    return wet, t * (span - 0.55 * wet) + (1.0 - t) * 0.45 * wet


@njit
def body1(foils: np.ndarray, glob: np.ndarray, table: np.ndarray, u: float, v: float,
          w: float, p: float, q: float, r: float, phi: float, theta: float, rud: float,
          tab: float, ox: float, oz: float, F: np.ndarray, M: np.ndarray,
          parts: np.ndarray) -> None:
    """Force ``F`` (3) and moment ``M`` (3) about the body origin (``ox`` aft of FP, ``oz``
    above the waterline) at the water-relative body velocity (u, v, w, p, q, r), heel ``phi``,
    trim ``theta``, rudder and trim-tab angles; ``parts`` (:data:`PART_NAMES`)."""
    sh, ch = math.sin(phi), math.cos(phi)
    b0 = hull_asymmetry_yaw1(phi, glob[7]) if glob[6] > 0.0 else 0.0
    keel = int(glob[3])
    has_rudder = glob[4] > 0.0
    n_hk = int(glob[5])
    fxs = fys = fzs = mxs = mys = mzs = 0.0
    ysum = yx = 0.0
    rl = rd = ind = 0.0
    r_alpha = 0.0
    eps = 0.0
    first_rudder = True
    for k in range(foils.shape[0]):
        f = foils[k]
        x0, y0, z0, sdy, sdz, span, cpx = f[0], f[1], f[2], f[3], f[4], f[5], f[6]
        ny, nz, slope = f[7], f[8], f[9]
        wet, s_cp = span, 0.45 * span
        if f[18] > 0.0:  # the hull never emerges
            wet, s_cp = wet_span1(y0 * sh - z0 * ch, sdy * sh + sdz * ch, span)
        rx = ox - (x0 + cpx)
        ry = y0 + sdy * s_cp
        rz = (oz - z0) + sdz * s_cp
        upx = u + q * rz - r * ry
        upy = v + r * rx - p * rz
        upz = w + p * ry - q * rx
        a = upx
        b = upy * ny + upz * nz
        spd2 = a * a + b * b
        sp = math.sqrt(spd2) + 1e-9
        alpha = math.atan2(b, a)
        if k == 0:
            alpha -= b0
        alpha += f[17] * tab
        if k == keel and has_rudder:  # keel downwash at the rudder (attached-flow lift)
            eps = glob[8] * slope * math.sin(alpha) * math.cos(alpha)
        is_r = f[16] > 0.0
        if is_r:
            alpha += rud - eps
        cl, cd, wg = foil_coefficients1(alpha, slope, f[10], f[11], f[12], f[13], f[14])
        qf = f[15] * spd2 * (wet / span)
        # lift along (b x - a n)/|U|, drag along -(a x + b n)/|U|
        fx = qf * (cl * b - cd * a) / sp
        fnn = -qf * (cl * a + cd * b) / sp
        fy = fnn * ny
        fz = fnn * nz
        fxs += fx
        fys += fy
        fzs += fz
        mxs += ry * fz - rz * fy
        mys += rz * fx - rx * fz
        mzs += rx * fy - ry * fx
        if k < n_hk:
            ysum += fy
            yx += fy * (ox - rx)
        if is_r:
            rl += qf * cl
            rd += qf * cd
            if first_rudder:
                r_alpha = alpha
                first_rudder = False
        ind += qf * wg * f[14] * cl * cl
    # canoe-body resistance: bilinear table in (Fn on LSM1, |heel|), along the hull point's
    # flow, fading with cos^2 of the hull drift (the crossflow is the hull surface's drag)
    hx = ox - glob[0]
    hz = oz - glob[1]
    uhx = u + q * hz
    uhy = v + r * hx - p * hz
    vh = math.sqrt(uhx * uhx + uhy * uhy)
    nfn, nhe = table.shape[0], table.shape[1]
    tf = vh * glob[2] / glob[13]
    i = int(tf) if tf < nfn - 2.0 else nfn - 2  # (NaN: the last interval, NaN out)
    tf -= i
    th = abs(phi) / glob[14]
    j = int(th) if th < nhe - 2.0 else nhe - 2
    th = min(th - j, 1.0)
    r0 = table[i, j] + (table[i, j + 1] - table[i, j]) * th
    r1 = table[i + 1, j] + (table[i + 1, j + 1] - table[i + 1, j]) * th
    res = r0 + (r1 - r0) * tf
    kk = res * uhx * uhx / (vh * vh * vh + 1e-12)
    frx, fry = -kk * uhx, -kk * uhy
    mxs, mys, mzs = mxs - hz * fry, mys + hz * frx, mzs + hx * fry
    if glob[9] > 0.0:
        # Munk couple of the canoe body about the vertical, from the horizontal water-relative
        # velocity of the hull point in the heading frame; into body axes along the vertical
        # (-s_theta, c_theta s_phi, c_theta c_phi)
        sth, cth = math.sin(theta), math.cos(theta)
        wh = w - q * hx
        nz_ = munk_yaw_moment1(glob[10], glob[11], glob[12],
                               cth * uhx + sth * (sh * uhy + ch * wh), ch * uhy - sh * wh, phi)
        mxs += -sth * nz_
        mys += cth * sh * nz_
        mzs += cth * ch * nz_
    F[0] = fxs + frx
    F[1] = fys + fry
    F[2] = fzs
    M[0] = mxs
    M[1] = mys
    M[2] = mzs
    parts[0] = math.atan2(v, u)
    parts[1] = yx / ysum if abs(ysum) > 1e-6 else np.nan
    parts[2] = ysum
    parts[3] = r_alpha
    parts[4] = rl
    parts[5] = rd
    parts[6] = res
    parts[7] = ind


@njit
def _body_batch(foils, glob, table, nu, euler, rud, tab, ox, oz, F, M, parts):
    for i in range(nu.shape[0]):
        body1(foils, glob, table, nu[i, 0], nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5],
              euler[i, 0], euler[i, 1], rud[i], tab[i], ox[i], oz[i], F[i], M[i], parts[i])


def hydro_forces_body(model: HydroModel, nu_r, euler, rudder_rad, tab_rad=0.0,
                      origin_x_m=None, origin_z_m=0.0):
    """Hydrodynamic force and moment in body axes about the body origin (see docs/hydro.md).

    ``nu_r`` (..., 6) water-relative (u, v, w, p, q, r); ``euler`` (..., 3) (phi, theta, psi);
    ``rudder_rad`` (...) rudder angle (+: bow turns to starboard); ``tab_rad`` keel trim-tab
    angle (same sign convention as the rudder); the origin lies ``origin_x_m`` aft of FP
    (default LCB) and ``origin_z_m`` above the waterline. Returns (F (...,3), M (...,3), parts).
    :func:`body1` (compiled) over the broadcast batch.
    """
    m = model
    nu_r = np.asarray(nu_r, float)
    e = np.asarray(euler, float)
    ox = m.origin_x_default_m if origin_x_m is None else origin_x_m
    scal = (rudder_rad, tab_rad, ox, origin_z_m)
    shape = np.broadcast_shapes(nu_r.shape[:-1], e.shape[:-1], *map(np.shape, scal))
    n = int(np.prod(shape)) if shape else 1

    def f(x):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float),
                                                    shape).reshape(n))

    nu2 = np.ascontiguousarray(np.broadcast_to(nu_r, shape + (6,)).reshape(n, 6))
    e2 = np.ascontiguousarray(np.broadcast_to(e, shape + (3,)).reshape(n, 3))
    F = np.empty((n, 3))
    M = np.empty((n, 3))
    P = np.empty((n, N_PARTS))
    a = m.arrays
    _body_batch(a.foils, a.glob, a.table, nu2, e2, f(rudder_rad), f(tab_rad), f(ox),
                f(origin_z_m), F, M, P)
    parts = {name: P[:, i].reshape(shape) for i, name in enumerate(PART_NAMES)}
    return F.reshape(shape + (3,)), M.reshape(shape + (3,)), parts


def hull_keel_lift(model: HydroModel, speed_ms, leeway_rad, heel_rad):
    """Hull-plus-keel (and board) side force and its centre of lateral resistance as functions
    of leeway, heel and speed, in the ORC view (leeway > 0 to leeward, heel > 0 to leeward;
    lift > 0 to windward). Returns (lift_N, clr_x_m aft of FP). Rudder excluded (rudder 0,
    its own surface in :func:`hydro_forces_body`)."""
    v = np.asarray(speed_ms, float)
    lee = np.asarray(leeway_rad, float)
    heel = np.asarray(heel_rad, float)
    v, lee, heel = np.broadcast_arrays(v, lee, heel)
    nu = np.zeros(v.shape + (6,))
    nu[..., 0] = v * np.cos(lee)
    nu[..., 1] = -v * np.sin(lee)  # starboard tack: sliding to port
    eu = np.zeros(v.shape + (3,))
    eu[..., 0] = -heel
    _, _, parts = hydro_forces_body(model, nu, eu, np.zeros(v.shape))
    return parts["lift_hull_keel_N"], parts["clr_x_m"]


__all__ = ["HydroArrays", "body1", "hull_keel_lift", "hydro_arrays", "hydro_forces_body",
           "wet_span1"]
