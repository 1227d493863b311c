"""Lifting hydrofoils of foiling and semifoiling yachts, ORC VPP section 3.5 (eqs. 3.9-3.12).

One working foil (``[hydrofoil]``): the leeward foil, at ``lateral_arm_m`` from the
centreline and ``z_m`` above the waterline (negative: below), carries the vertical force
(ORC 3.5.2: "only the leeward foil is considered, the windward one is not active"; no side
force, as in ORC 3.5.1).

* Vertical force, eq. 3.9: ``Fz = CL 0.5 rho V^2 A_foil`` (A_foil the horizontal projection),
  CL at most 0.9 (``CL_BOUND``).
* Semifoiling vertical equilibrium, eq. 3.10: ``Fz_foil + Fz_hydrostatic - W = 0``: the hull
  floats on the submerged volume ``(W - Fz) / (rho g)``, between the full displacement and
  ``MIN_VOLUME_FRACTION`` (50 %) of it (the range the ORC LPP pre-processes).
* Take-off speed, eq. 3.11: ``V_to = sqrt(W / (0.5 rho CL_max A_foil))``.
* Full foiling, eq. 3.12: ``Fz = W``, so ``CL = W / (0.5 rho V^2 A_foil)``.
* Foil drag: friction as an appendage strip (ORC eqs. 6.3-6.5: ``cf(Re) (1 + k_f)`` on the
  wetted area of the planform, Re on the mean chord ``A / span``) and induced drag of the
  lifting line with an elliptic load, ``Di = Fz^2 / (q pi b^2)`` (``b`` the span).
* Righting moment of the leeward foil: ``Fz y cos(phi)`` with ``y`` the lateral arm of its
  centre of lift. The height of the centre of gravity above the foil is left out: with it a
  single leeward foil is an inverted pendulum (more heel to leeward, less righting moment),
  statically unstable and held in practice by the crew and the flight control (ride height,
  flap, rake). ORC 3.5.2 likewise treats the foils' righting moment as "essentially constant"
  and meets the moment balance by de-powering.

The hull at a reduced submerged volume (:func:`hull_at_volume`): with offsets
(``hull.offsets_file``) the lines processing floats the measured hull at the lighter
displacement (``forces.lines``: flotation from ``mass.mass_kg``); with main dimensions a
main-dimension sinkage model: the volume below a waterplane at draft ``T`` follows
``V(T) = V0 (T/Tc)^k`` with ``k = Awp Tc / V0`` (the exponent that gives the right
waterplane area ``dV/dT = Awp`` at the design waterline), the block coefficient is kept and
length and beam shrink alike (``L, B ~ T^((k-1)/2)``); the wetted area follows
``S ~ sqrt(V L)`` (the form of Larsson & Eliasson eq. 3.4), LCB and LCF stay (no trim
change, as in the ORC VPP), and the appendages rise with the hull.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from yachtsim.forces.constants import NU_WATER, RHO_WATER
from yachtsim.forces.hydro import viscous

CL_BOUND = 0.9
"""ORC 3.5.1: the foil lift coefficient is bounded to a maximum of 0.9."""
MIN_VOLUME_FRACTION = 0.5
"""ORC 3.5.1: LPP output is available from the full displacement down to about 50 %."""


def foil_vertical_force_N(cl, speed_ms, area_m2: float, rho: float = RHO_WATER):
    """ORC eq. 3.9: ``Fz_foil = CL 0.5 rho V^2 A_foil`` (N)."""
    v = np.asarray(speed_ms, float)
    return np.asarray(cl, float) * 0.5 * rho * v * v * area_m2


def hydrostatic_force_N(weight_N, fz_foil_N):
    """ORC eq. 3.10 solved for the buoyancy: ``Fz_hydrostatic = W - Fz_foil`` (N)."""
    return np.asarray(weight_N, float) - np.asarray(fz_foil_N, float)


def takeoff_speed_ms(weight_N: float, area_m2: float, cl_max: float = CL_BOUND,
                     rho: float = RHO_WATER) -> float:
    """ORC eq. 3.11 inverted: ``V_takeoff = sqrt(W / (0.5 rho CL_max A_foil))`` (m/s)."""
    return math.sqrt(weight_N / (0.5 * rho * cl_max * area_m2))


def flying_cl(weight_N: float, speed_ms, area_m2: float, rho: float = RHO_WATER):
    """ORC eq. 3.12 (``Fz_foil = W``) solved for the lift coefficient of the foil planform."""
    v = np.maximum(np.abs(np.asarray(speed_ms, float)), 1e-6)
    return weight_N / (0.5 * rho * v * v * area_m2)


def foil_friction_N(speed_ms, area_m2: float, span_m: float, thickness_ratio: float,
                    rho: float = RHO_WATER, nu: float = NU_WATER):
    """Foil friction (N) as an appendage strip: ORC eqs. 6.3-6.5 on the mean chord, on the
    wetted area of the planform (both sides, ``viscous.wetted_from_planform``)."""
    v = np.abs(np.asarray(speed_ms, float))
    chord = area_m2 / span_m
    cd = viscous.strip_drag_coefficients(v, np.asarray(chord),
                                         viscous.form_factor_fin(thickness_ratio), nu)
    return 0.5 * rho * v * v * cd * float(viscous.wetted_from_planform(area_m2,
                                                                       thickness_ratio))


def foil_induced_N(fz_N, speed_ms, span_m: float, rho: float = RHO_WATER):
    """Induced drag (N) of the lifting line with an elliptic load: ``Fz^2 / (q pi b^2)``."""
    v = np.maximum(np.abs(np.asarray(speed_ms, float)), 1e-3)
    q = 0.5 * rho * v * v
    fz = np.asarray(fz_N, float)
    return fz * fz / (q * math.pi * span_m * span_m)


def foil_righting_moment_Nm(fz_N, heel_rad, lateral_arm_m: float):
    """Righting moment (N m) of the leeward foil's vertical force at heel (+ to leeward):
    ``Fz y cos(phi)``; positive rights the boat (module docstring)."""
    return np.asarray(fz_N, float) * lateral_arm_m * np.cos(np.asarray(heel_rad, float))


def smooth_cap(x, cap: float, n: float = 8.0):
    """``min(x, cap)`` rounded off (C-infinity for x >= 0): ``x / (1 + (x/cap)^n)^(1/n)``,
    within 0.1 % of the minimum away from the corner; the semifoiling lift is capped where
    the hull reaches its smallest pre-processed volume (``MIN_VOLUME_FRACTION``)."""
    x = np.maximum(np.asarray(x, float), 0.0)
    return x / (1.0 + (x / cap) ** n) ** (1.0 / n)


def hull_at_volume(boat, hp, fraction: float):
    """The boat floating on ``fraction`` of its submerged volume (0.5 .. 1; module
    docstring): a Boat to build the hydrodynamic model of the partly lifted hull."""
    fr = float(fraction)
    if not MIN_VOLUME_FRACTION - 1e-9 <= fr <= 1.0 + 1e-9:
        raise ValueError(f"volume fraction {fr} outside {MIN_VOLUME_FRACTION} .. 1")
    m = boat.mass.mass_kg if boat.mass.mass_kg is not None else hp.displacement_kg
    mass = dataclasses.replace(boat.mass, mass_kg=m * fr)
    h = boat.hull
    if h.offsets_file is not None:
        # lines processing floats the hull at the lighter mass (no measured freeboards)
        hull = dataclasses.replace(h, measured_freeboard_fwd_m=None,
                                   measured_freeboard_aft_m=None)
        return dataclasses.replace(boat, hull=hull, mass=mass)
    k = max(hp.awp_m2 * hp.tc_m / hp.volume_m3, 1.0)
    t_ratio = fr ** (1.0 / k)
    lb_ratio = fr ** ((k - 1.0) / (2.0 * k))
    tc = hp.tc_m * t_ratio
    rise = hp.tc_m - tc
    lwl, bwl = hp.lwl_m * lb_ratio, hp.bwl_m * lb_ratio
    hull = dataclasses.replace(
        h, lwl_m=lwl, bwl_m=bwl, tc_m=tc, volume_m3=hp.volume_m3 * fr,
        wetted_area_m2=hp.wetted_area_m2 * math.sqrt(fr * lb_ratio),
        amax_m2=hp.amax_m2 * lb_ratio * t_ratio, awp_m2=hp.awp_m2 * lb_ratio * lb_ratio,
        cp=None, cm=None, cwp=None, lcb_m=hp.lcb_m, lcf_m=hp.lcf_m,
        loa_m=hp.loa_m, beam_max_m=hp.beam_max_m,
        draft_max_m=max(hp.draft_max_m - rise, tc + 1e-3),
        freeboard_fwd_m=h.freeboard_fwd_m + rise, freeboard_aft_m=h.freeboard_aft_m + rise,
        transom_depth_m=max(h.transom_depth_m - rise, 0.0),
        transom_beam_m=h.transom_beam_m if h.transom_depth_m > rise else 0.0,
        lsm0_m=None, lsm1_m=None, lsm4_m=None, lsm6_m=None, b_eff_m=None, t_eff_m=None,
        btr=None, ams1_m2=None, ams2_m2=None, mhsd_m=None)
    return dataclasses.replace(boat, hull=hull, mass=mass)
