"""Derived hull parameters: every ORC hull quantity the force model needs, from any hull form.

:func:`hull_parameters` returns a :class:`HullParameters` from

(a) ORC lines-processing outputs given in the boat file (used as they are);
(b) main dimensions only, by the closed-form approximations below;
(c) an offsets file, through :mod:`forces.lines` (the lines-processing program).

(:class:`HullParameters` itself lives in :mod:`forces.boat.hull_parameters`, which
``forces.lines`` imports without importing this module: no import circle.)

Approximations for form (b), each a model of the hull written down here (and in
``docs/boat.md``):

* **Sectional-area curve** ``A(x) = AMS1 (1 - xi^2)^n`` over the waterline,
  ``xi = 2 x / LWL - 1``; ``n`` is chosen so that its prismatic coefficient
  ``Cp(n) = sqrt(pi) Gamma(n+1) / (2 Gamma(n+1.5))`` equals the hull's Cp.
* **LSM** (ORC eq. 4.11 with l = 2): with ``s5 = A^t`` the weighted variance of ``xi`` is
  ``1/(2 n t + 3)``, so ``LSM = 3.9232 (L/2) / sqrt(2 n t + 3)``, with the section exponents
  of the doc: t = 0.25 for LSM0 (ORC 4.2.1) and 0.3 for LSM1 (ORC Table 6.1). This closed
  form has no transom (A = 0 at both ends); the calibration factors below bring it to the
  lines processing of our parametric yacht hulls (:mod:`forces.lines.parametric`, built from
  the same main dimensions for the YD-41 and the ORC-40; comparison in ``docs/lines.md``):
  LSM1 x 1.055, LSM0 x 1.01.
* **Measurement trim** (LSM0) floats higher by the crew and gear weight (ORC 4.2.2) divided by
  the waterplane area; the waterline shortens along straight overhangs from the waterline
  ends to the sheer ends (bow overhang 60 % of LOA - LWL).
* **Sunk planes** RRLSM4 and RRLSM6 (ORC Table 6.1): LSM4 = 1.05 LSM1 and LSM6 = 1.02 LSM1,
  the ratios lines processing gives on the same parametric hulls (sinking the plane fills
  the ends).
* **Waterplane coefficient** (if neither ``cwp`` nor ``awp_m2`` is given):
  Cwp = 0.30 + 0.85 Cp, a fit to the same parametric hulls (modern hulls with transoms).
* **Effective beam** B (ORC eq. 4.14, b read as the half-breadth) = 1.09 BWL, the ratio
  lines processing gives for yacht sections on the same parametric hulls (1.08-1.10).
* **AMS2** = AMS1 exp(-10 z_c / LSM0), z_c = 0.42 Tc the centroid depth of an elliptic
  section (ORC 4.2.5); **T** = 2.07 AMS2 / B (ORC eq. 4.15); BTR = B / T (eq. 4.13).
* **MHSD** (ORC 4.2.6): 0.92 x ORC eqs. 4.16-4.20 at the deepest station, S = AMS1 and
  depth Tmax (the 0.92 is this code's calibration factor)
  (:func:`forces.lines.draft.reduced_draft`); no bulb/winglet credit DeltaD (4.27): give
  ``mhsd_m`` or an offsets file for a rated value.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from yachtsim.forces.boat.hull_parameters import HullParameters
from yachtsim.forces.boat.model import Boat
from yachtsim.forces.constants import RHO_WATER
from yachtsim.forces.errors import UserError


def _cp_of_n(n: float) -> float:
    return math.sqrt(math.pi) * math.exp(math.lgamma(n + 1.0) - math.lgamma(n + 1.5)) / 2.0


def area_curve_exponent(cp: float) -> float:
    """Exponent n of A = AMS1 (1 - xi^2)^n whose prismatic coefficient is ``cp`` (bisection)."""
    lo, hi = 0.01, 40.0  # Cp(0.01) ~ 0.99, Cp(40) ~ 0.14
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if _cp_of_n(mid) > cp:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def lsm_closed_form(length_m: float, n: float, t: float) -> float:
    """ORC eq. 4.11 (l = 2) for the area curve (1 - xi^2)^n and section exponent t."""
    return 3.9232 * 0.5 * length_m / math.sqrt(2.0 * n * t + 3.0)


def default_crew_weight_kg(lsm0_m: float, light_displacement_kg: float) -> float:
    """ORC eq. 4.1: CW = 25.8 LSM0^1.4262, at most 50 % of the light-ship displacement."""
    return min(25.8 * lsm0_m**1.4262, 0.5 * light_displacement_kg)


def hull_parameters(boat: Boat) -> HullParameters:
    """Hull parameters of ``boat`` from whichever hull form its file gives."""
    h = boat.hull
    if h.offsets_file is not None:
        return _from_offsets(boat)
    return main_dimension_parameters(boat)


def _from_offsets(boat: Boat) -> HullParameters:
    try:
        from yachtsim.forces.lines.to_boat import hull_parameters_from_offsets
    except ImportError:
        raise UserError(f"{boat.source_file}: hull.offsets_file = {boat.hull.offsets_file!r}: "
                        "offsets processing is not available in this build") from None
    path = Path(boat.hull.offsets_file or "")
    if not path.is_absolute() and boat.source_file:
        path = Path(boat.source_file).parent / path
    return hull_parameters_from_offsets(boat, path)


def main_dimension_parameters(boat: Boat) -> HullParameters:
    """Hull parameters from the main dimensions (form b; LPP values given in the file win)."""
    h = boat.hull
    notes: list[str] = []
    lwl = h.lwl_m if h.lwl_m is not None else h.lsm1_m
    assert lwl is not None
    bwl = h.bwl_m if h.bwl_m is not None else (h.b_eff_m or lwl / 3.5)
    tc = h.tc_m if h.tc_m is not None else (h.t_eff_m or bwl / 8.0) * 0.7
    if h.volume_m3 is not None:
        vol = h.volume_m3
    else:
        assert boat.mass.mass_kg is not None
        vol = boat.mass.mass_kg / RHO_WATER * 0.95
        notes.append("canoe-body volume taken as 95 % of mass / rho (no hull.volume_m3)")
    if h.amax_m2 is not None:
        amax = h.amax_m2
    elif h.ams1_m2 is not None:
        amax = h.ams1_m2
    elif h.cm is not None:
        amax = h.cm * bwl * tc
    else:
        amax = 0.80 * bwl * tc if h.cp is None else vol / (h.cp * lwl)
    cp = h.cp if h.cp is not None else vol / (amax * lwl)
    cm = h.cm if h.cm is not None else amax / (bwl * tc)
    if h.awp_m2 is not None:
        awp = h.awp_m2
        cwp = h.cwp if h.cwp is not None else awp / (lwl * bwl)
    else:
        cwp = h.cwp if h.cwp is not None else 0.30 + 0.85 * cp  # fit: see module doc
        awp = cwp * lwl * bwl
    if h.wetted_area_m2 is not None:
        wsa = h.wetted_area_m2
    else:
        # Larsson & Eliasson, Principles of Yacht Design, eq. 3.4 (Gerritsma's fit)
        wsa = (1.97 + 0.171 * bwl / tc) * (0.65 / cm) ** (1.0 / 3.0) * math.sqrt(vol * lwl)
        notes.append("wetted area from Larsson & Eliasson eq. 3.4")
    lcb = h.lcb_m if h.lcb_m is not None else 0.53 * lwl
    lcf = h.lcf_m if h.lcf_m is not None else 0.55 * lwl
    loa = h.loa_m if h.loa_m is not None else lwl * 1.08
    bmax = h.beam_max_m if h.beam_max_m is not None else bwl * 1.2
    keel_depth = boat.keel.span_m if boat.keel is not None else 0.0
    tmax = h.draft_max_m if h.draft_max_m is not None else tc + keel_depth
    mass = boat.mass.mass_kg if boat.mass.mass_kg is not None else vol * RHO_WATER
    n = area_curve_exponent(cp)
    lsm1 = h.lsm1_m if h.lsm1_m is not None else 1.055 * lsm_closed_form(lwl, n, 0.3)
    # overhang slopes (horizontal growth of the waterline per metre of rise)
    over = max(loa - lwl, 0.0)
    k_fwd = 0.6 * over / max(h.freeboard_fwd_m, 0.05)
    k_aft = 0.4 * over / max(h.freeboard_aft_m, 0.05)
    # LSM0 in measurement trim: no crew, gear at 0.16 CW (ORC 4.2.2), boat floats higher
    lsm0_guess = lsm_closed_form(lwl, n, 0.25)
    cw = default_crew_weight_kg(lsm0_guess, mass)
    rise = (cw * 1.16) / (RHO_WATER * awp)
    l_meas = max(lwl - rise * (k_fwd + k_aft), 0.8 * lwl)
    lsm0 = h.lsm0_m if h.lsm0_m is not None else 1.01 * lsm_closed_form(l_meas, n, 0.25)
    lsm4 = h.lsm4_m if h.lsm4_m is not None else 1.05 * lsm1
    lsm6 = h.lsm6_m if h.lsm6_m is not None else 1.02 * lsm1
    ams1 = h.ams1_m2 if h.ams1_m2 is not None else amax
    ams2 = h.ams2_m2 if h.ams2_m2 is not None else ams1 * math.exp(-10.0 * 0.42 * tc / lsm0)
    b_eff = h.b_eff_m if h.b_eff_m is not None else 1.09 * bwl
    t_eff = h.t_eff_m if h.t_eff_m is not None else 2.07 * ams2 / b_eff
    btr = h.btr if h.btr is not None else b_eff / t_eff
    if h.mhsd_m is not None:
        mhsd = h.mhsd_m
    else:
        from yachtsim.forces.lines.draft import reduced_draft

        mhsd = 0.92 * float(reduced_draft(np.array(tmax), np.array(ams1), btr))
    given_lpp = all(getattr(h, k) is not None for k in ("lsm0_m", "lsm1_m", "b_eff_m", "t_eff_m"))
    return HullParameters(
        source="lpp" if given_lpp else "main_dimensions",
        loa_m=loa, lwl_m=lwl, beam_max_m=bmax, bwl_m=bwl, tc_m=tc, draft_max_m=tmax,
        volume_m3=vol, displacement_kg=mass, wetted_area_m2=wsa, amax_m2=amax, cp=cp, cm=cm,
        cwp=cwp, awp_m2=awp, lcb_m=lcb, lcf_m=lcf, lsm0_m=lsm0, lsm1_m=lsm1, lsm4_m=lsm4,
        lsm6_m=lsm6, b_eff_m=b_eff, t_eff_m=t_eff, btr=btr, ams1_m2=ams1, ams2_m2=ams2,
        mhsd_m=mhsd, freeboard_fwd_m=h.freeboard_fwd_m, freeboard_aft_m=h.freeboard_aft_m,
        transom_beam_m=h.transom_beam_m, transom_depth_m=h.transom_depth_m, notes=tuple(notes),
    )


def crew_weight_kg(boat: Boat, hp: HullParameters) -> float:
    """Declared crew weight, or the ORC default (eq. 4.1) capped at half the light displacement."""
    if boat.crew.weight_kg is not None:
        return boat.crew.weight_kg
    light = hp.displacement_kg - default_crew_weight_kg(hp.lsm0_m, hp.displacement_kg)
    return default_crew_weight_kg(hp.lsm0_m, light)
