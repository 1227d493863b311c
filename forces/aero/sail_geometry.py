"""Sail geometry from measurements: areas, centres of effort, roach (ORC VPP section 5.2).

Build-time, scalar functions (run once per boat by :func:`forces.aero.model.build_aero`).
Heights of a sail's centre of effort (CE) are measured from the sail's datum: the boom (P
base) for the mainsail, the tack (at the sheerline) for headsails and spinnakers. Longitudinal
positions ``x_*`` are metres aft of the FP (boat-file convention).

Longitudinal CE position (not in the ORC doc; needed by the 6-DOF simulator): the horizontal
centroid of the same trapezoids whose vertical centroid gives the ORC CEH (5.7, 5.10): the
mainsail luff is vertical at the aft face of the mast, each girth a horizontal width aft of it;
the headsail luff lies along the forestay from the stem (``J`` forward of the mast) to the
mast at ``IG``, girths perpendicular to the luff. Spinnakers and flying headsails use the
triangle tack-head-clew: tack at ``TPS`` (or ``SPL``) forward of the mast, head at the mast,
clew one foot length aft of the tack: x_ce = x_mast + (SFL - 2 TPS) / 3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

DEFAULT_ROACH_K = 0.23
"""Default mainsail girths (no girth measured): triangle plus ``k E sin(pi h)`` at the girth
heights h = 1/4, 1/2, 3/4, 7/8 of P. ORC 5.2.1 states that the 2011 defaults give CEH = 0.40 P
but does not list them; k = 0.23 gives CEH = 0.400 P (and ROACH = 0.21) for E/P = 0.34."""


@dataclass(frozen=True)
class MainGeometry:
    """Mainsail (or mizzen) geometry. Heights above the boom."""

    p_m: float
    e_m: float
    girths_m: tuple[float, float, float, float, float]  # MQW, MHW, MTW, MUW, MHB (after MDL)
    heights_m: tuple[float, float, float, float]  # MQWH, MHWH, MTWH, MUWH (ORC eq. 5.1)
    area_trapezoids_m2: float  # ORC eq. 5.2
    boom_penalty_m2: float
    mast_shadow_m2: float
    area_m2: float  # rated: 5.2 + boom-depth rule - mast shadow
    roach: float  # ORC eq. 5.3 (>= 0)
    ceh_m: float  # ORC eq. 5.7 above the boom
    x_ce_from_mast_m: float  # horizontal centroid aft of the mast
    default_girths: bool
    mdl_excess_m: float


def main_girth_heights(p: float, e: float, mqw: float, mhw: float, mtw: float,
                       muw: float) -> tuple[float, float, float, float]:
    """ORC eq. 5.1 (in this order): heights of the girths above the boom."""
    mhwh = p / 2 + (mhw - e / 2) / p * e
    mqwh = mhwh / 2 + (mqw - (e + mhw) / 2) / mhwh * (e - mhw)
    mtwh = (mhwh + p) / 2 + (mtw - mhw / 2) / (p - mhwh) * mhw
    muwh = (mtwh + p) / 2 + (muw - mtw / 2) / (p - mtwh) * mtw
    return mqwh, mhwh, mtwh, muwh


def trapezoids(heights: list[float], widths: list[float]
               ) -> tuple[float, float, float]:
    """Area, vertical centroid and horizontal centroid (from the straight edge) of the stack
    of trapezoids with the given widths at the given heights (piecewise-linear planform)."""
    area = mz = mx = 0.0
    for i in range(len(heights) - 1):
        h0, h1, w0, w1 = heights[i], heights[i + 1], widths[i], widths[i + 1]
        a = 0.5 * (w0 + w1) * (h1 - h0)
        if w0 + w1 <= 0.0:
            continue
        zc = h0 + (h1 - h0) * (w0 + 2.0 * w1) / (3.0 * (w0 + w1))
        xc = (w0 * w0 + w0 * w1 + w1 * w1) / (3.0 * (w0 + w1))
        area += a
        mz += a * zc
        mx += a * xc
    if area <= 0.0:
        return 0.0, 0.0, 0.0
    return area, mz / area, mx / area


def default_main_girths(e: float, mhb: float, k: float = DEFAULT_ROACH_K
                        ) -> tuple[float, float, float, float]:
    """(MQW, MHW, MTW, MUW) defaults: triangle + k E sin(pi h) (see DEFAULT_ROACH_K)."""
    out = []
    for h in (0.25, 0.5, 0.75, 0.875):
        out.append(e * (1 - h) + mhb * h + k * e * math.sin(math.pi * h))
    return out[0], out[1], out[2], out[3]


def roach_of(p: float, mqw: float, mhw: float, mtw: float, muw: float, mhb: float) -> float:
    """ORC eqs. 5.3-5.4: ROACH = (upper-3/4 area / (0.375 P MQW) - 1) / 0.844, >= 0."""
    upper = p / 8.0 * (mqw + 2 * mhw + 1.5 * mtw + muw + 0.5 * mhb)
    return max(0.0, (upper / (0.375 * p * mqw) - 1.0) / 0.844)


def mdl_max_m(ig_m: float, rm25_kgm: float) -> float:
    """ORC eq. 5.30: MDL_max = 0.036 (IG RM@25 / 25)^0.25 (RM@25 in kg m)."""
    return 0.036 * (ig_m * rm25_kgm / 25.0) ** 0.25


def mast_shadow_area(p: float, heights: list[float], widths: list[float], z_from_m: float,
                     d_from_m: float, d_top_m: float, n: int = 64) -> float:
    """Mainsail area inside a strip 1.5 x mean mast diameter wide along the luff above the
    hounds (ORC 5.2.1 "mast shadow", 2016). ``z_from_m``: hounds height above the boom;
    ``d_*``: mean mast diameter 0.5 (MDL + MDT) at the hounds and at the top (linear)."""
    if z_from_m >= p:
        return 0.0
    z0 = max(z_from_m, 0.0)
    total = 0.0
    dz = (p - z0) / n
    for i in range(n):
        z = z0 + (i + 0.5) * dz
        d = d_from_m + (d_top_m - d_from_m) * (z - z0) / max(p - z0, 1e-9)
        w = _width_at(z, heights, widths)
        total += min(1.5 * d, w) * dz
    return total


def _width_at(z: float, heights: list[float], widths: list[float]) -> float:
    for i in range(len(heights) - 1):
        if heights[i] <= z <= heights[i + 1]:
            t = (z - heights[i]) / max(heights[i + 1] - heights[i], 1e-12)
            return widths[i] + t * (widths[i + 1] - widths[i])
    return widths[-1]


def mainsail_geometry(p: float, e: float, mhb: float, girths: tuple[float | None, ...],
                      boom_depth_m: float = 0.0, hounds_above_boom_m: float | None = None,
                      mast_d_m: tuple[float, float] = (0.0, 0.0),
                      mdl_excess_m: float = 0.0) -> MainGeometry:
    """Mainsail rated area (5.2 + boom-depth rule - mast shadow), roach (5.3) and CEH (5.7).

    ``girths`` = (MQW, MHW, MTW, MUW); ``None`` entries get the defaults. ``mdl_excess_m``
    (ORC eq. 5.30) is added to every girth and the headboard.
    """
    default = any(g is None for g in girths)
    dq = default_main_girths(e, mhb)
    mqw, mhw, mtw, muw = (dq[i] if girths[i] is None else float(girths[i])  # type: ignore[arg-type]
                          for i in range(4))
    mqw, mhw, mtw, muw, mhb = (g + mdl_excess_m for g in (mqw, mhw, mtw, muw, mhb))
    hs = main_girth_heights(p, e, mqw, mhw, mtw, muw)
    heights = [0.0, *hs, p]
    widths = [e, mqw, mhw, mtw, muw, mhb]
    area, zc, xc = trapezoids(heights, widths)
    bd_pen = 2.0 * e * (boom_depth_m - 0.06 * e) if boom_depth_m > 0.06 * e else 0.0
    shadow = 0.0
    if hounds_above_boom_m is not None and hounds_above_boom_m < p:
        shadow = mast_shadow_area(p, heights, widths, hounds_above_boom_m, *mast_d_m)
    return MainGeometry(
        p_m=p, e_m=e, girths_m=(mqw, mhw, mtw, muw, mhb), heights_m=hs,
        area_trapezoids_m2=area, boom_penalty_m2=bd_pen, mast_shadow_m2=shadow,
        area_m2=area + bd_pen - shadow, roach=roach_of(p, mqw, mhw, mtw, muw, mhb),
        ceh_m=zc + 0.024 * p, x_ce_from_mast_m=xc, default_girths=default,
        mdl_excess_m=mdl_excess_m,
    )


@dataclass(frozen=True)
class HeadsailGeometry:
    """A jib/genoa or a flying headsail. CE height above the tack, x relative to the tack."""

    name: str
    hlu_m: float
    hlp_m: float
    girths_m: tuple[float, float, float, float, float]  # HQW, HHW, HTW, HUW, HHB
    area_m2: float
    ceh_m: float  # vertical height of the centroid above the tack (ORC eq. 5.10)
    x_ce_from_tack_m: float  # horizontal distance aft of the tack
    ratio_hhw_hlp: float


def headsail_area(hlu: float, hlp: float, hqw: float, hhw: float, htw: float, huw: float,
                  hhb: float, k_lp: float = 1.445) -> float:
    """ORC eq. 5.8 (k_lp = 1.445) and eq. 5.22 (flying headsails, k_lp = 1.4444444)."""
    return 0.1125 * hlu * (k_lp * hlp + 2 * hqw + 2 * hhw + 1.5 * htw + huw + 0.5 * hhb)


def triangular_headsail_girths(hlp: float, hhb: float) -> tuple[float, float, float, float]:
    """(HQW, HHW, HTW, HUW) of a straight-leech headsail: width linear from LPG at 0.1 HLU
    to HHB at the head, girths at 0.1 + 0.9 {1/4, 1/2, 3/4, 7/8} of the luff (the layout
    behind eq. 5.8)."""
    return tuple(hlp * (1 - t) + hhb * t for t in (0.25, 0.5, 0.75, 0.875))  # type: ignore


def headsail_geometry(name: str, hlu: float, hlp: float, hhb: float,
                      girths: tuple[float | None, ...], luff_angle_rad: float,
                      k_lp: float = 1.445) -> HeadsailGeometry:
    """Area (5.8/5.22) and CE (5.10): centroid of the trapezoids above the LPG plus the
    triangle below it (luff portion 0.1 HLU), projected on the vertical with the luff at
    ``luff_angle_rad`` from the vertical (girths perpendicular to the luff)."""
    dflt = triangular_headsail_girths(hlp, hhb)
    hqw, hhw, htw, huw = (dflt[i] if girths[i] is None else float(girths[i])  # type: ignore[arg-type]
                          for i in range(4))
    area = headsail_area(hlu, hlp, hqw, hhw, htw, huw, hhb, k_lp)
    s_pts = [0.1 * hlu + 0.9 * hlu * t for t in (0.0, 0.25, 0.5, 0.75, 0.875, 1.0)]
    widths = [hlp, hqw, hhw, htw, huw, hhb]
    a_up, s_up, d_up = trapezoids(s_pts, widths)
    a_lo = 0.05 * hlu * hlp
    s_lo, d_lo = 0.2 / 3.0 * hlu, hlp / 3.0
    a_tot = a_up + a_lo
    s_c = (a_up * s_up + a_lo * s_lo) / a_tot
    d_c = (a_up * d_up + a_lo * d_lo) / a_tot
    c, s = math.cos(luff_angle_rad), math.sin(luff_angle_rad)
    return HeadsailGeometry(
        name=name, hlu_m=hlu, hlp_m=hlp, girths_m=(hqw, hhw, htw, huw, hhb), area_m2=area,
        ceh_m=s_c * c - d_c * s, x_ce_from_tack_m=s_c * s + d_c * c,
        ratio_hhw_hlp=hhw / hlp,
    )


def flying_virtual_girths(hlp: float, ratio: float) -> tuple[float, float, float, float, float]:
    """Virtual girths of a flying headsail from HHW/HLP (ORC 5.2.5 transition formulas):
    HHB = 0.05 HLP, HHW = MFR HLP, HUW = 0.25 HHW + 0.75 HHB, HTW = 0.5 (HHB + HHW),
    HQW = 0.5 (HLP + HHW). Returns (HQW, HHW, HTW, HUW, HHB)."""
    hhb = 0.05 * hlp
    hhw = ratio * hlp
    return 0.5 * (hlp + hhw), hhw, 0.5 * (hhb + hhw), 0.25 * hhw + 0.75 * hhb, hhb


def flying_hlp_from_area(area: float, hlu: float, ratio: float) -> float:
    """ORC 5.2.5: HLP = Area / [0.1125 HLU (2.544444 + 4 MFR)] (virtual girths)."""
    return area / (0.1125 * hlu * (2.544444 + 4.0 * ratio))


def legacy_code_zero_area(slu: float, sle: float, sfl: float, shw: float) -> float:
    """ORC eq. 5.23 times the 0.94 transition factor: 0.94 * 0.5 (SLU+SLE)(SFL+4SHW)/6."""
    return 0.94 * 0.5 * (slu + sle) * (sfl + 4.0 * shw) / 6.0


def flying_default_area(isp: float, tps: float, ratio: float) -> float:
    """ORC eq. 5.24: ISP/6 (4 TPS SHW/SFL + TPS)."""
    return isp / 6.0 * (4.0 * tps * ratio + tps)


def spinnaker_area(sl: float, sfl: float, shw: float) -> float:
    """ORC eq. 5.11: SL (SFL + 4 SHW) / 6 (SL = (SLU + SLE)/2 for asymmetric sails)."""
    return sl * (sfl + 4.0 * shw) / 6.0


def default_spinnaker(isp: float, j: float, spl: float, tps: float, symmetric: bool
                      ) -> tuple[float, float, float, float]:
    """ORC eqs. 5.12-5.17: (SL, SFL, SHW, area) of the default (minimum) spinnaker."""
    sl = 0.95 * math.hypot(isp, j)
    sfl = 1.8 * max(spl, j) if symmetric else max(1.8 * spl, 1.8 * j, 1.6 * tps)
    shw = 0.75 * sfl
    return sl, sfl, shw, spinnaker_area(sl, sfl, shw)


SPINNAKER_CEH_FRACTION = 0.565
"""Spinnaker CE height 0.565 ISP above the base of I (ORC 5.2.3)."""
