"""Second-moment lengths, effective beam and depth (ORC 4.2.3, 4.2.5, 6.3.1, 6.3.2, 6.6).

* ``LSM`` (ORC eq. 4.11): ``3.9232 [int x^l s5 / int s5 - (int x s5 / int s5)^l]^(1/l)`` with
  ``s5 = [int_S exp(-a z / LSM0) dS]^t`` (eq. 4.12), ``z`` the immersion below the plane,
  ``S`` the canoe-body section (appendages stripped). ``l = 2, a = 10`` and ``t`` = 0.25
  (LSM0, measurement trim), 0.3 (LSM1 = RRLSM1, sailing trim), 0.4 (RRLSM4) and 0.45
  (RRLSM6) on the sunk planes of ORC Table 6.1. For ``l != 2`` (the LSM ratios of 6.3.2,
  ``l = 2.5``) the central absolute moment ``int |x - x_mean|^l s5 / int s5`` is used: the
  printed formula is not independent of the origin of x when ``l != 2`` (a stated deviation).
* Sunk planes (ORC Table 6.1): raised above the sailing plane by
  ``LSM1 * 0.736 LVR^-2.15`` (fwd) and ``LSM1 * 1.105 LVR^-2.15`` (aft) for RRLSM4 and
  ``LSM1 * 0.093 LVR^-1.2`` / ``LSM1 * 0.140 LVR^-1.2`` for RRLSM6, the heights taken at the
  forward and aft ends of the sailing waterline (the doc does not say where; linear between).
  ``LVR = LSM1 / VOL^(1/3)``, VOL the canoe-body volume in sailing trim.
* ``LSM5`` (ORC 6.6, eq. 6.57): the sailing plane sunk parallel to the lowest point of the
  transom when that is above the water (else LSM5 = LSM1), exponent t = 0.3.
* Effective beam ``B`` (eq. 4.14) ``= 3.45 sqrt(2/3 int int b^3 e dz dx / int int b e dz dx)``
  with ``e = exp(-10 z / LSM0)`` and ``b`` the HALF-breadth at depth z: the full-breadth
  reading doubles B, halves T and makes BTR four times larger (~25 for a 40-footer), far
  outside the 2.5..9 range of ORC's RR surfaces; the half-breadth reading gives B = 1.41 x
  beam for a box and ~1 BWL for yacht and Wigley hulls. Computed as ``3.45 sqrt(2 I2 / I0)`` with
  ``I_k = int int_S y^k e dA dx`` over the full (two-sided) sections.
* ``AMS1`` = max section area, ``AMS2`` = max attenuated section area (full sections,
  sailing trim upright), ``T = 2.07 AMS2 / B`` (eq. 4.15), ``BTR = B / T`` (eq. 4.13).

Longitudinal integrals: the station values are interpolated by cubic splines between the
waterline ends (inserted as zero-area stations) and integrated on a fine grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from yachtsim.forces.errors import UserError
from yachtsim.forces.lines.hydrostatics import Plane, waterline_ends, with_ends
from yachtsim.forces.lines.sections import attenuated, clip_moments, dense
from yachtsim.forces.lines.stripping import StrippedHull

LSM_K = 3.9232


def _no_hull(what: str) -> UserError:
    """A hull with no immersed section at the plane (a degenerate offsets file that passed
    the reader's checks): one line instead of a division by zero."""
    return UserError(f"lines processing: {what}: no part of the canoe body is below this "
                     "waterline (check the offsets file: half-breadths, units, station order)")


def _simpson(f: np.ndarray, x: np.ndarray) -> float:
    from scipy.integrate import simpson

    return float(simpson(f, x=x))


def _station_values(sh: StrippedHull, plane: Plane, kappa: float, k: int = 0):
    c = plane.c(sh.x)
    return attenuated(sh.canoe, c, kappa, k)


def lsm(sh: StrippedHull, plane: Plane, t: float, lsm0: float, a: float = 10.0,
        l_exp: float = 2.0) -> float:
    """ORC eq. 4.11-4.12 on the canoe body below ``plane``."""
    kappa = a / lsm0 if a else 0.0
    vals = np.maximum(_station_values(sh, plane, kappa), 0.0)
    xf, xa, wet = waterline_ends(sh.canoe, sh.full, plane)
    xs, (v,) = with_ends(sh.x, [vals], xf, xa, wet)
    xd, vd = dense(v, xs, 16)
    s5 = np.maximum(vd, 0.0) ** t
    m0 = _simpson(s5, xd)
    if not (math.isfinite(m0) and m0 > 0.0):
        raise _no_hull("LSM")
    mean = _simpson(xd * s5, xd) / m0
    if l_exp == 2.0:
        var = _simpson((xd - mean) ** 2 * s5, xd) / m0
        return float(LSM_K * np.sqrt(max(var, 0.0)))
    mom = _simpson(np.abs(xd - mean) ** l_exp * s5, xd) / m0
    return float(LSM_K * mom ** (1.0 / l_exp))


@dataclass(frozen=True)
class BeamDepth:
    b_eff_m: float
    t_eff_m: float
    btr: float
    ams1_m2: float
    ams2_m2: float
    x_ams1_m: float


def beam_depth(sh: StrippedHull, plane: Plane, lsm0: float) -> BeamDepth:
    """B (eq. 4.14), T (eq. 4.15), BTR (eq. 4.13), AMS1 and AMS2 at ``plane``."""
    kappa = 10.0 / lsm0
    c = plane.c(sh.x)
    i0 = attenuated(sh.canoe, c, kappa, 0)
    i2 = attenuated(sh.canoe, c, kappa, 2)
    a1 = clip_moments(sh.canoe, 1.0, 0.0, c)[0]
    xf, xa, wet = waterline_ends(sh.canoe, sh.full, plane)
    xs, (v0, v2, va1) = with_ends(sh.x, [i0, i2, a1], xf, xa, wet)
    xd, d0 = dense(v0, xs, 16)
    _, d2 = dense(v2, xs, 16)
    _, da1 = dense(va1, xs, 16)
    m0 = _simpson(d0, xd)
    if not (math.isfinite(m0) and m0 > 0.0):
        raise _no_hull("the effective beam B")
    b = 3.45 * np.sqrt(max(2.0 * _simpson(d2, xd) / m0, 0.0))
    # the maxima: spline peak near the largest station, never below the largest station
    ams1 = float(max(da1.max(), a1.max()))
    ams2 = float(max(d0.max(), i0.max()))
    if not (b > 0.0 and ams2 > 0.0):
        raise _no_hull("the effective depth T")
    t = 2.07 * ams2 / b
    return BeamDepth(b_eff_m=float(b), t_eff_m=float(t), btr=float(b / t), ams1_m2=ams1,
                     ams2_m2=ams2, x_ams1_m=float(xd[int(np.argmax(da1))]))


RRLSM_TABLE = {  # ORC Table 6.1: (t, fwd factor, aft factor, LVR power)
    "lsm4": (0.4, 0.736, 1.105, -2.15),
    "lsm6": (0.45, 0.093, 0.140, -1.2),
}


def sunk_plane(plane: Plane, lsm1: float, lvr: float, which: str, x_fwd: float, x_aft: float
               ) -> Plane:
    """The RRLSM4 / RRLSM6 flotation of ORC Table 6.1."""
    _, kf, ka, pw = RRLSM_TABLE[which]
    return plane.raised(lsm1 * kf * lvr**pw, lsm1 * ka * lvr**pw, x_fwd, x_aft)


@dataclass(frozen=True)
class Transom:
    x_m: float  # file x of the transom (last canoe station)
    z_low_m: float  # lowest point of the transom above the sailing water (ztran, 6.6)
    beam_wl_m: float  # immersed waterline beam at the transom at rest
    depth_m: float  # immersion of the transom at rest (>= 0)
    area_m2: float  # immersed transom area at rest
    h_tprof_m: float  # afterbody-profile regression line at the transom, above the water
    lsm5_m: float
    area_table: tuple[tuple[float, float], ...]  # (height of a plane above the water, area)


def transom(sh: StrippedHull, plane: Plane, lsm0: float, lsm1: float, x_ap: float,
            lwl: float) -> Transom:
    """Transom data used by ORC 6.6 (eqs. 6.55-6.58)."""
    canoe = sh.canoe
    idx = [i for i in range(canoe.n) if np.isfinite(canoe.zmin[i])]
    i_t = idx[-1]
    x_t = float(sh.x[i_t])
    c_t = float(plane.c(x_t))
    z_low = float(canoe.zmin[i_t]) - c_t
    one = canoe.subset(np.arange(canoe.n) == i_t)
    area = float(clip_moments(one, 1.0, 0.0, np.array([c_t]))[0][0])
    from yachtsim.forces.lines.sections import breadth

    beam = float(breadth(one, 1.0, 0.0, np.array([c_t]))[0]) if z_low < 0 else 0.0
    heights = np.linspace(-0.1, 0.4, 11)
    table = []
    for h in heights:
        a = float(clip_moments(one, 1.0, 0.0, np.array([c_t + h]))[0][0])
        table.append((float(h), a))
    sel = [i for i in idx if sh.x[i] >= x_ap - 0.25 * lwl]
    if len(sel) >= 2:
        xx = sh.x[sel]
        zz = canoe.zmin[sel] - plane.c(xx)
        k, b0 = np.polyfit(xx, zz, 1)
        h_tprof = float(k * x_t + b0)
    else:
        h_tprof = z_low
    if z_low > 0:
        sunk = Plane(c0=plane.c0 + z_low, tau=plane.tau, x_ref=plane.x_ref)
        lsm5 = lsm(sh, sunk, 0.3, lsm0)
    else:
        lsm5 = lsm1
    return Transom(x_m=x_t, z_low_m=z_low, beam_wl_m=beam, depth_m=max(-z_low, 0.0),
                   area_m2=area, h_tprof_m=h_tprof, lsm5_m=lsm5, area_table=tuple(table))
