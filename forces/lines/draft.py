"""Maximum effective draft MHSD (ORC 4.2.6, eqs. 4.16-4.26) and the bulb / winglet
correction DeltaD (ORC 4.2.7, eq. 4.27).

MHSD: at every immersed station, with ``S`` the full section area (canoe body and
appendages) and ``xxy`` the centreline immersed depth (the lowest point of the station)::

    xxb  = sqrt(4 S / (pi BTR))                                         (4.16)
    xxr1 = 0.5 (xxy/xxb + sqrt((xxy/xxb)^2 + 0.25 BTR^2 - 1))           (4.17)
    xxr2 = sqrt(xxr1^2 - 0.5 (1 + 0.5 BTR))                             (4.18)
    xxy1 = xxb (xxr2 - 0.25 (0.25 BTR^2 - 1) / xxr2)                    (4.19, "xxy" misprinted)
    MHSD = 0.92 max(xxy1)                                               (4.20)

(an immersed ellipse of aspect BTR gives xxy1 = 0: the reduced draft is the keel depth
beyond the streamline contraction of the canoe body). Centreboards (4.21-4.26): the same with
``S`` at the board's station and ``DEF`` its total depth; MHSD = max of both.

DeltaD (4.27), printed as a product of the bulb and winglet terms, which would vanish whenever
either flag is 0 although "f2 addresses the bulb effect if there is no winglet": implemented
as the sum (note: a winglet at the very bottom, TMAXW = DHK0, gets DeltaD = 0 from the
leading factor, as printed) ::

    DeltaD / MHSD = (DHK0 - TMAXW) / (0.5 MAXW) * (
        Flagbulb UPBULBF 0.5 f2(WBULB/DHK0) WBULB / (Flagwing WWING + WBULB)
        + Flagwing f3(MAXW/DHK0))

with the limits DeltaD >= -0.025 DHK0 and the depth ramp (0 if TMAXW + 1.5 MAXW < DHK0, full
if TMAXW + 0.5 MAXW > DHK0). The widest point of the keel is found with the 10-degree line
test (figure 4.5; only points at least half as wide as the widest qualify); winglets: a
line from the widest point to the centreplane, less than MAXW/4 above or below (and within the
keel's height), leaves the keel; a bulb: the same within MAXW. With winglets the core
width at MAXW/4 from the widest point is the bulb width WBULB (if that core is itself at
least twice as wide as the fin above, else WBULB = 0) and WWING = MAXW - WBULB. UPBULBF =
f4(Abu/Ar) linear through f4(0.3) = 0.3 and f4(0.825) = 1, clipped to [0.3, 1]. Code-4 points
(wing maximum width, US files) are used as the widest point when present.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from yachtsim.forces.lines.hydrostatics import Plane
from yachtsim.forces.lines.sections import Sections, breadth, clip_moments
from yachtsim.forces.lines.stripping import StrippedHull

K1, K2_0, K2_1, K3_0, K3_1, WBU_T0, WWI_T0 = 0.6, -0.06, 0.19, 0.05, 0.02, 0.15, 0.5


def reduced_draft(xxy: np.ndarray, s: np.ndarray, btr: float) -> np.ndarray:
    """xxy1 of ORC eqs. 4.16-4.19 (0 where the section is not deeper than its ellipse)."""
    xxb = np.sqrt(4.0 * np.maximum(s, 0.0) / (math.pi * btr))
    q = np.where(xxb > 1e-9, xxy / np.where(xxb > 1e-9, xxb, 1.0), 0.0)
    k = 0.25 * btr * btr - 1.0
    xxr1 = 0.5 * (q + np.sqrt(np.maximum(q * q + k, 0.0)))
    xxr2 = np.sqrt(np.maximum(xxr1 * xxr1 - 0.5 * (1.0 + 0.5 * btr), 0.0))
    xxy1 = np.where(xxr2 > 1e-12, xxb * (xxr2 - 0.25 * k / np.where(xxr2 > 1e-12, xxr2, 1.0)),
                    0.0)
    return np.maximum(xxy1, 0.0)


def f2(x: float) -> float:
    return K2_0 + K2_1 * (x - WBU_T0) if x > WBU_T0 else K2_0 * x / WBU_T0


def f3(x: float) -> float:
    return K3_0 * x / WWI_T0 if x < WWI_T0 else K3_0 + K3_1 * (x - WWI_T0)


def f4(x: float) -> float:
    return float(np.clip(0.3 + (x - 0.3) * 0.7 / 0.525, 0.3, 1.0))


@dataclass(frozen=True)
class BulbWing:
    dhk0_m: float
    maxw_m: float
    tmaxw_m: float
    flag_bulb: bool
    flag_wing: bool
    wbulb_m: float
    wwing_m: float
    upbulbf: float
    delta_d_m: float
    x_maxw_m: float
    z_top_bulb_m: float  # file z of the bulb top (where it narrows to the fin), nan if none


@dataclass(frozen=True)
class Mhsd:
    mhsd_m: float  # with DeltaD
    mhsd_nodelta_m: float
    x_station_m: float
    centreboard_m: float | None
    bulb: BulbWing | None


def _halfwidth(one: Sections, z: np.ndarray) -> np.ndarray:
    return 0.5 * breadth(one, 1.0, 0.0, np.broadcast_to(z[:, None], (z.size, 1)))[:, 0]


def _line_leaves(one: Sections, yw: float, zw: float, dz: float) -> bool:
    u = np.linspace(0.03, 0.97, 33)
    y_line = yw * (1.0 - u)
    z_line = zw + dz * u
    hw = _halfwidth(one, z_line)
    # the width is a central difference: ignore points within its step of the ends
    ok = (z_line > one.zmin[0] + 5e-4) & (z_line < one.zmax[0] - 5e-4)
    return bool(np.any(ok & (y_line > hw + 1e-4)))


def bulb_wing(sh: StrippedHull, plane: Plane, mhsd: float) -> BulbWing | None:
    """Bulb / winglet detection and DeltaD on the keel (see the module docstring)."""
    comp = sh.component("keel")
    if comp is None:
        return None
    # the section of maximum width, then the 10-deg line test at its widest point
    best = None
    for i in comp.idx:
        pts = [p for p in sh.appendage.pieces[i] if p.shape[0] >= 2]
        if not pts:
            continue
        p = np.concatenate(pts)
        j = int(np.argmax(p[:, 0]))
        if best is None or p[j, 0] > best[1]:
            best = (i, float(p[j, 0]), float(p[j, 1]), p)
    if best is None:
        return None
    i, ym, zm, p = best
    tan10 = math.tan(math.radians(10.0))
    ext = (p[:, 1] < zm) & (p[:, 0] > ym - tan10 * (zm - p[:, 1])) & (p[:, 0] >= 0.5 * ym)
    if np.any(ext):
        k = int(np.flatnonzero(ext)[np.argmin(p[ext, 1])])
        best = (i, float(p[k, 0]), float(p[k, 1]))
    else:
        best = (i, ym, zm)
    for i, y, z in sh.wing_points:
        if i in comp.idx and (best is None or y >= best[1] * 0.999):
            best = (i, y, z)
    i, yw, zw = best
    c = float(plane.c(sh.x[i]))
    j_bot = min(comp.idx, key=lambda j: float(sh.appendage.zmin[j]))
    dhk0 = max(float(plane.c(sh.x[j_bot])) - float(sh.appendage.zmin[j_bot]), 1e-6)
    maxw = 2.0 * yw
    tmaxw = c - zw
    one = sh.appendage.subset(np.arange(sh.x.size) == i)
    z_lo, z_hi = float(one.zmin[0]), float(one.zmax[0])

    def leaves(dz: float) -> bool:
        # only lines to centreplane points that lie in the keel's own height range
        return z_lo <= zw + dz <= z_hi and _line_leaves(one, yw, zw, dz)

    dz_w = np.linspace(0.02, 0.25, 8) * maxw
    wing = any(leaves(s) or leaves(-s) for s in dz_w)
    if wing:
        core = max(float(_halfwidth(one, np.array([zw + 0.25 * maxw]))[0]),
                   float(_halfwidth(one, np.array([zw - 0.25 * maxw]))[0]))
        fin = float(_halfwidth(one, np.array([zw + maxw]))[0])
        bulb = core >= 2.0 * fin and core > 0
        wbulb = 2.0 * core if bulb else 0.0
        wwing = maxw - wbulb
    else:
        dz_b = np.linspace(0.1, 1.0, 10) * maxw
        bulb = any(leaves(s) for s in dz_b)
        wbulb = maxw if bulb else 0.0
        wwing = 0.0
    upb = 1.0
    z_top = float("nan")
    if bulb:
        y0 = 0.05 * dhk0
        zz = np.linspace(zw, zw + 1.5 * maxw, 121)
        hw = _halfwidth(one, zz)
        above = np.flatnonzero(hw <= y0)
        if above.size and yw > y0:
            z_top = float(zz[above[0]])
            sel = zz <= z_top
            ar = (yw - y0) * (z_top - zw)
            abu = float(np.trapezoid(np.clip(np.minimum(hw[sel], yw) - y0, 0, None), zz[sel]))
            upb = f4(abu / ar) if ar > 0 else 1.0
    term = 0.0
    if bulb and wbulb > 0:
        term += upb * 0.5 * f2(wbulb / dhk0) * wbulb / ((wwing if wing else 0.0) + wbulb)
    if wing:
        term += f3(maxw / dhk0)
    ratio = (dhk0 - tmaxw) / (0.5 * maxw) * term if maxw > 0 else 0.0
    delta = ratio * mhsd
    delta = max(delta, -0.025 * dhk0)
    lo, hi = tmaxw + 1.5 * maxw, tmaxw + 0.5 * maxw
    if lo < dhk0:
        ramp = 0.0
    elif hi > dhk0:
        ramp = 1.0
    else:
        ramp = (lo - dhk0) / max(lo - hi, 1e-12)
    delta *= ramp
    return BulbWing(dhk0_m=dhk0, maxw_m=maxw, tmaxw_m=tmaxw, flag_bulb=bool(bulb),
                    flag_wing=bool(wing), wbulb_m=wbulb, wwing_m=wwing, upbulbf=upb,
                    delta_d_m=float(delta), x_maxw_m=float(sh.x[i]), z_top_bulb_m=z_top)


def mhsd(sh: StrippedHull, plane: Plane, btr: float,
         centreboard: tuple[float, float] | None = None) -> Mhsd:
    """MHSD in sailing trim. ``centreboard``: (file x of the board's deepest point, depth of
    its tip below the water) for eqs. 4.21-4.26."""
    c = plane.c(sh.x)
    s = clip_moments(sh.full, 1.0, 0.0, c)[0]
    xxy = np.where(np.isfinite(sh.full.zmin), c - sh.full.zmin, 0.0)
    xxy1 = reduced_draft(np.maximum(xxy, 0.0), s, btr)
    i = int(np.argmax(xxy1))
    m0 = 0.92 * float(xxy1[i])
    cb = None
    m = m0
    if centreboard is not None:
        x_cb, def_cb = centreboard
        s_cb = float(np.interp(x_cb, sh.x, s))
        cb = 0.92 * float(reduced_draft(np.array([def_cb]), np.array([s_cb]), btr)[0])
        m = max(cb, m0)
    bw = bulb_wing(sh, plane, m)
    if bw is not None:
        m = m + bw.delta_d_m
    return Mhsd(mhsd_m=m, mhsd_nodelta_m=m0 if cb is None else max(cb, m0),
                x_station_m=float(sh.x[i]), centreboard_m=cb, bulb=bw)
