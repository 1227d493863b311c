"""Viscous resistance: canoe body (ORC eq. 6.2) and appendages by strips (ORC eqs. 6.3-6.15).

All functions are pure and vectorised; geometry is precomputed once per boat into
:class:`FoilStrips` by :func:`foil_strips`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from yachtsim.forces.constants import NU_WATER

N_STRIPS = 5


def cf_canoe(speed_ms: np.ndarray, lsm1_m: float, nu: float = NU_WATER) -> np.ndarray:
    """Canoe-body friction line, ORC eq. 6.2: ``Cf = 0.066 / (log10 Re - 2.03)^2``,
    ``Re = 0.85 V LSM1 / nu`` (Hughes-type line, 2013). Re is floored at 1e4 (drag ~ V^2 -> 0)."""
    re = np.maximum(0.85 * np.abs(speed_ms) * lsm1_m / nu, 1.0e4)
    return 0.066 / (np.log10(re) - 2.03) ** 2


def canoe_viscous(speed_ms: np.ndarray, area_m2: np.ndarray, lsm1_m: float, rho: float,
                  nu: float = NU_WATER, form_factor: float = 1.05) -> np.ndarray:
    """ORC eq. 6.2: ``R_VC = 1/2 rho V^2 Area Cf ff`` with ff = 1.05 (2013)."""
    v2 = speed_ms * speed_ms
    return 0.5 * rho * v2 * area_m2 * cf_canoe(speed_ms, lsm1_m, nu) * form_factor


def cf_strip(re: np.ndarray) -> np.ndarray:
    """Appendage strip friction coefficient, ORC eq. 6.3 (log = log10).

    The doc prints the third term as ``(0.0278513 log Rn)^2``; the consistent reading (and the
    one that gives ITTC-like values, 0.0029 at Rn 1e7) is ``0.0278513 (log Rn)^2``.
    Rn is clamped to [1e4, 1e9], the range where the quartic is monotonic.
    """
    x = np.log10(np.clip(re, 1.0e4, 1.0e9))
    return (((0.0000853 * x - 0.0025252) * x + 0.0278513) * x - 0.1363492) * x + 0.2539752


def form_factor_fin(tcr: np.ndarray | float) -> np.ndarray:
    """ORC eq. 6.4: ``k_f = 1.75 tcr + 30 tcr^4`` with tcr capped at 18 %."""
    t = np.minimum(tcr, 0.18)
    return 1.75 * t + 30.0 * t**4


def form_factor_bulb(tcr: np.ndarray | float) -> np.ndarray:
    """ORC eq. 6.6 (bulb strip): ``k_fb = -13.1753 t^3 + 9.3842 t^2 - 0.7581 t + 0.1442``,
    t capped at 0.25."""
    t = np.minimum(tcr, 0.25)
    return ((-13.1753 * t + 9.3842) * t - 0.7581) * t + 0.1442


def lift_drag_increment(cl: np.ndarray) -> np.ndarray:
    """ORC eq. 6.7: ``CD = Cf + 0.0016 CL + 0.0032 CL^2``; the increment with |CL| capped at 0.5."""
    c = np.minimum(np.abs(cl), 0.5)
    return 0.0016 * c + 0.0032 * c * c


def trim_tab_cd_diff(side_force_n: np.ndarray, q: np.ndarray, keel_area_m2: float
                     ) -> np.ndarray:
    """ORC eqs. 6.13-6.15: the drag-coefficient credit of a keel trim tab (subtracted from the
    keel strip friction coefficient). ``CL = 0.75 F/(q A)``,
    ``CD = 0.0097 CL^2 + 0.00029 CL + 0.0034``, ``CD_diff = 0.33 (CD - 0.0034)``."""
    cl = 0.75 * side_force_n / np.maximum(q * keel_area_m2, 1e-9)
    return 0.33 * (0.0097 * cl * cl + 0.00029 * cl)


def wetted_from_planform(area_m2: np.ndarray | float, tcr: np.ndarray | float) -> np.ndarray:
    """Wetted area of a foil from its planform (both sides): ``S = A (1.977 + 0.52 t/c)``
    (Raymer, Aircraft Design, eq. 7.12). ORC measures it from the offsets (4.3.1)."""
    return np.asarray(area_m2) * (1.977 + 0.52 * np.asarray(tcr))


@dataclass(frozen=True)
class FoilStrips:
    """Five horizontal strips of a trapezoidal foil (ORC 6.1.2, figure 6.1), root first.

    ``chord_m`` mean chord of each strip, ``area_m2`` planform, ``wetted_m2`` wetted area,
    ``depth_m`` depth of the strip centre below the root, ``volume_m3`` (0.68 c^2 t/c per unit
    span, the NACA 4/6-digit section area coefficient), ``tcr`` thickness ratio.
    """

    chord_m: np.ndarray
    area_m2: np.ndarray
    wetted_m2: np.ndarray
    depth_m: np.ndarray
    volume_m3: np.ndarray
    tcr: float
    span_m: float

    @property
    def planform_m2(self) -> float:
        return float(self.area_m2.sum())


def foil_strips(root_chord_m: float, tip_chord_m: float, span_m: float, tcr: float
                ) -> FoilStrips:
    """Split a trapezoidal foil into 5 equal-height strips (ORC 4.3.1)."""
    h = span_m / N_STRIPS
    eta = (np.arange(N_STRIPS) + 0.5) / N_STRIPS
    chord = root_chord_m + (tip_chord_m - root_chord_m) * eta
    area = chord * h
    wetted = wetted_from_planform(area, tcr)
    volume = 0.68 * tcr * chord**2 * h
    return FoilStrips(chord_m=chord, area_m2=area, wetted_m2=wetted, depth_m=eta * span_m,
                      volume_m3=volume, tcr=tcr, span_m=span_m)


def strip_drag_coefficients(speed_ms: np.ndarray, chord_m: np.ndarray, kf: np.ndarray,
                            nu: float = NU_WATER) -> np.ndarray:
    """``cf (1 + k_f)`` per strip (ORC eq. 6.5) with the strip Reynolds number V c / nu.

    ``speed_ms`` (..., 1) broadcasts against ``chord_m`` (n,)."""
    re = np.abs(speed_ms) * chord_m / nu
    return cf_strip(re) * (1.0 + kf)
