"""Ideal-flow added mass of the canoe body and its steady (Munk) yaw moment.

One place for the canoe body's potential-flow inertia: the simulator's added-mass matrix
(``sim/mass.py``) and the steady hull moment of :func:`forces.hydro.hydro_forces_body` (which
the VPP's balanced mode and the simulator both integrate) use the functions below.

**Sections** (:func:`hull_sections`, the main-dimension hull model of
:mod:`forces.boat.derive`): ``A(x) = AMS1 (1 - xi^2)^n`` with ``xi = 2 x / LWL - 1`` and
``Cp(n) = Cp``; waterline beam ``b(x) = BWL (1 - xi^2)^m`` with ``Cp(m) = Cwp``; section
draft ``t(x) = A(x) / (Cm b(x))``, at most ``Tc``.

**Lewis forms** (Lewis 1929; Journee & Massie, *Offshore Hydromechanics* 2001, sec. 4.2):
:func:`lewis_coefficients` maps ``H = b / 2t`` and the area coefficient to ``a1, a3``; the
2-D coefficients of the double body (the section and its mirror image in the calm free
surface) are ``C22 = ((1 - a1)^2 + 3 a3^2) / (1 - a1 + a3)^2`` (sway) and
``C33 = ((1 + a1)^2 + 3 a3^2) / (1 + a1 + a3)^2`` (heave).

**Surface-piercing hull.** A hull at the free surface is not a deeply submerged body. For
horizontal motion at low Froude number the free surface acts as a rigid wall (the
zero-frequency limit): the hull and its mirror image form a double body, and the lateral
added mass per section is ``rho pi t^2 / 2 C22`` (half the double body's). A heeled hull
moving horizontally is the HEELED immersed body moving horizontally: its sections, taken as
half-ellipses of half-axes ``(b/2, t)`` turned by the heel ``phi`` (the part below the
waterline through the centre keeps its area), present the horizontal flow the depth
``h(phi)^2 = t^2 cos^2(phi) + (b/2)^2 sin^2(phi)``, so
``m_y(phi) = sum rho pi / 2 C22 h(phi)^2 dx k2``: the lateral added mass of a beamy hull
grows fast with heel (YD-41: 1.4 t upright, 3.5 t at 20 deg). The vertical (heave) added mass
belongs to vertical motion against the free surface and never enters a horizontal
translation (Fossen 2021, ch. 6, takes the added mass of a ship as that of the double body in
the manoeuvring plane for the same reason).

**Munk moment** (Newman, *Marine Hydrodynamics* 1977, sec. 4.13; Fossen 2021 eq. 6.50): a
body translating obliquely in ideal flow feels the couple ``N = -(m_y - m_x) u v`` about the
vertical, turning it broadside to its motion: for a yacht making leeway, bow to windward
(weather helm). :func:`munk_yaw_moment` evaluates it with ``m_y(phi)`` and the surge added
mass ``m_x`` (Soding 1982) from the horizontal water-relative velocity in the heading frame.
The keel, rudder and boards are NOT included: their steady ideal-flow moment is part of their
lifting-surface forces (the lift acts at the quarter chord).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat.derive import HullParameters, area_curve_exponent
from yachtsim.forces.constants import RHO_WATER
from yachtsim.forces.jit import njit


@dataclass(frozen=True)
class HullSections:
    x_m: NDArray  # section centres, aft of FP
    dx_m: float
    beam_m: NDArray  # waterline beam b(x)
    draft_m: NDArray  # section draft t(x)
    area_m2: NDArray  # section area A(x)
    sigma: NDArray  # A / (b t)


def hull_sections(hp: HullParameters, n: int = 40) -> HullSections:
    """``n`` sections of the main-dimension hull model (see the module docstring)."""
    lwl = hp.lwl_m
    xi = -1.0 + (np.arange(n) + 0.5) * 2.0 / n
    x = (xi + 1.0) * 0.5 * lwl
    n_a = area_curve_exponent(min(max(hp.cp, 0.35), 0.85))
    n_b = area_curve_exponent(min(max(hp.cwp, 0.4), 0.95))
    s = 1.0 - xi * xi
    area = hp.ams1_m2 * s**n_a
    beam = hp.bwl_m * s**n_b
    cm = min(max(hp.cm, 0.4), 1.0)
    draft = np.minimum(area / (cm * np.maximum(beam, 1e-9)), hp.tc_m)
    sigma = area / np.maximum(beam * draft, 1e-12)
    return HullSections(x_m=x, dx_m=lwl / n, beam_m=beam, draft_m=draft, area_m2=area,
                        sigma=np.clip(sigma, 0.3, 1.0))


def lamb_k(length_m: float, diameter_m: float) -> tuple[float, float]:
    """Lamb's added-mass coefficients (k1 axial, k2 lateral) of a prolate spheroid."""
    a = 0.5 * length_m
    b = 0.5 * diameter_m
    if a <= b * 1.0001:
        return 0.5, 0.5  # sphere
    e = math.sqrt(1.0 - (b / a) ** 2)
    lg = math.log((1.0 + e) / (1.0 - e))
    alpha0 = 2.0 * (1.0 - e * e) / e**3 * (0.5 * lg - e)
    beta0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e**3) * lg
    return alpha0 / (2.0 - alpha0), beta0 / (2.0 - beta0)


def lewis_coefficients(h: NDArray, sigma: NDArray) -> tuple[NDArray, NDArray]:
    """Lewis parameters (a1, a3) from H = b/(2t) and the area coefficient (Journee & Massie 4.2).

    Outside the Lewis range (re-entrant or non-unique forms) sigma is moved to the nearest
    valid value.
    """
    h = np.clip(np.asarray(h, dtype=float), 0.05, 50.0)
    s = np.asarray(sigma, dtype=float)
    k = (h - 1.0) / (h + 1.0)
    # validity: 9 - 2 C1 >= 0 and a3 within (-1/3, 1)
    c1 = (3.0 + 4.0 * s / np.pi) + (1.0 - 4.0 * s / np.pi) * k * k
    c1 = np.clip(c1, 1e-6, 4.5)
    a3 = (-c1 + 3.0 + np.sqrt(9.0 - 2.0 * c1)) / c1
    a3 = np.clip(a3, -0.3, 0.9)
    a1 = (1.0 + a3) * k
    return a1, a3


def lewis_c22_c33(sec: HullSections) -> tuple[NDArray, NDArray]:
    """Sway and heave coefficients C22, C33 of the double-body Lewis sections."""
    h = sec.beam_m / (2.0 * np.maximum(sec.draft_m, 1e-6))
    a1, a3 = lewis_coefficients(h, sec.sigma)
    c33 = ((1 + a1) ** 2 + 3 * a3**2) / (1 + a1 + a3) ** 2
    c22 = ((1 - a1) ** 2 + 3 * a3**2) / (1 - a1 + a3) ** 2
    return c22, c33


def surge_added_mass_kg(hp: HullParameters, rho: float = RHO_WATER) -> float:
    """Soding (1982) ``A11 = 2.7 rho V^(5/3) / L^2`` (MSS addedMassSurge)."""
    return 2.7 * rho * hp.volume_m3 ** (5.0 / 3.0) / hp.lwl_m**2


def sway_strips_kg(hp: HullParameters, sec: HullSections | None = None,
                   rho: float = RHO_WATER) -> NDArray:
    """Upright double-body lateral added mass per section (kg, summing to ``m_y(0)``), with
    the 3-D end correction ``k2`` of Lamb's spheroid of L/D = LWL / (2 Tc)."""
    sec = hull_sections(hp) if sec is None else sec
    c22, _ = lewis_c22_c33(sec)
    j = lamb_k(hp.lwl_m, 2.0 * hp.tc_m)[1]
    return rho * np.pi * sec.draft_m**2 / 2.0 * c22 * sec.dx_m * j


@dataclass(frozen=True)
class CanoeAddedMass:
    """``m_y(phi) = my_upright_kg cos^2(phi) + my_heeled_kg sin^2(phi)``; ``m_x`` surge."""

    mx_kg: float
    my_upright_kg: float
    my_heeled_kg: float  # the (b/2)^2 part: the limit at 90 deg of the half-ellipse model


def canoe_added_mass(hp: HullParameters, rho: float = RHO_WATER) -> CanoeAddedMass:
    """Surge and heel-dependent lateral added mass of the canoe body (module docstring)."""
    sec = hull_sections(hp)
    c22, _ = lewis_c22_c33(sec)
    j = lamb_k(hp.lwl_m, 2.0 * hp.tc_m)[1]
    k = rho * np.pi / 2.0 * c22 * sec.dx_m * j
    return CanoeAddedMass(mx_kg=surge_added_mass_kg(hp, rho),
                          my_upright_kg=float(np.sum(k * sec.draft_m**2)),
                          my_heeled_kg=float(np.sum(k * (0.5 * sec.beam_m) ** 2)))


def lateral_added_mass_kg(am: CanoeAddedMass, heel_rad):
    """``m_y(phi)`` (kg) of the heeled canoe body moving horizontally."""
    s2 = np.sin(heel_rad) ** 2
    return am.my_upright_kg * (1.0 - s2) + am.my_heeled_kg * s2


def munk_yaw_moment(am: CanoeAddedMass, u_h, v_h, heel_rad):
    """Munk couple about the vertical (N m, + turns the bow to starboard) of the canoe body
    moving horizontally at ``u_h`` (along the heading) and ``v_h`` (to starboard) through the
    water, heeled ``heel_rad``: ``N = -(m_y(phi) - m_x) u_h v_h``."""
    return -(lateral_added_mass_kg(am, heel_rad) - am.mx_kg) * u_h * v_h


@njit
def munk_yaw_moment1(mx_kg: float, my_upright_kg: float, my_heeled_kg: float, u_h: float,
                     v_h: float, heel_rad: float) -> float:
    """:func:`munk_yaw_moment` for floats, compiled (``forces.jit``): the body forces'
    kernel calls it with the :class:`CanoeAddedMass` fields."""
    s2 = math.sin(heel_rad) ** 2
    return -(my_upright_kg * (1.0 - s2) + my_heeled_kg * s2 - mx_kg) * u_h * v_h
