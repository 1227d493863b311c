"""Induced drag, ORC VPP section 6.5 (eqs. 6.33-6.44) and the canting-keel / canard table.

The ORC procedure (2013): lift-area ("Cla" = CL x area) versus leeway lines for the hull and
for the combined appendages; the leeway that carries the applied side force; the hull and
appendage shares at that leeway; induced drag of each share with its effective draft,
``DI_j = F_j^2 / (rho pi V^2 Te_j^2)`` (eq. 6.33, the doc's "r t V^2" read as rho pi V^2:
half the induced drag of the hull-and-image wing of span 2 Te).

Published items used as they are: rudder area 0 upright rising sinusoidally to twice its area
at 30 deg heel; keel-root free-surface factor (6.35-6.43); funsteady (6.44); the table of
6.5 for canting keels, canards and twin daggerboards.

Items the doc does not give numerically, and the substitutes used (stated in docs/hydro.md):
* hull lift slope: slender canoe body ``0.5 pi T^2`` per rad (van Oossanen 1993, as coded in
  SailPy; T = effective hull depth, ORC eq. 4.15);
* appendage lift slope: ``2 pi AR / (2 + cos L sqrt(4 + AR^2 / cos^4 L))`` per rad with the
  mirrored aspect ratio AR = 2 span^2 / area (van Oossanen 1993);
* hull yaw at zero leeway from heeled asymmetry: ``(0.405 BWL/Tc phi)^2`` deg, phi in rad
  (Keuning & Verwerft 2009, as coded in ydeos sideforce.py);
* the heel multiplier of figure 6.9 (curve not tabulated): 1.20 upright, 1.10 at 10 deg,
  1.00 from 20 deg (shape assumed; PCHIP between, C1), faded out between drive/side-force
  0.2 and 0.4;
* ``fact_Fn`` of eq. 6.41 (not defined in the doc): a smoothstep from Fn 0.25 to 0.40;
* TWS in eqs. 6.42-6.44 in knots (as the doc's wind tables).
"""

from __future__ import annotations

import math

import numpy as np
from yachtsim.forces import interp
from yachtsim.forces.constants import KNOT
from yachtsim.forces.jit import njit

ASYM_HEEL_MAX = math.radians(35.0)
HEEL_MULT_DEG = np.array([0.0, 10.0, 20.0, 90.0])
HEEL_MULT = np.array([1.20, 1.10, 1.00, 1.00])
# the multiplier as a C1 curve of heel (PCHIP through the points mirrored about 0 deg, so it
# is even in heel with zero slope upright; flat from 20 deg): built once, forces.interp
HEEL_MULT_CURVE = interp.pchip(np.concatenate([-HEEL_MULT_DEG[:0:-1], HEEL_MULT_DEG]),
                               np.concatenate([HEEL_MULT[:0:-1], HEEL_MULT]), "hold")


def lift_slope(aspect_ratio: float, sweep_rad: float = 0.0) -> float:
    """3-D lift-curve slope per rad (van Oossanen 1993 / Whicker-Fehlner form with nu = 1)."""
    c = np.cos(sweep_rad)
    return float(2 * np.pi * aspect_ratio
                 / (2.0 + c * np.sqrt(4.0 + aspect_ratio**2 / c**4)))


def rudder_area_factor(heel_rad: np.ndarray) -> np.ndarray:
    """ORC 6.5 (2018): rudder lift area 0 upright, rising sinusoidally to 2x at 30 deg."""
    h = np.minimum(np.abs(heel_rad), np.radians(30.0))
    return 2.0 * np.sin(3.0 * h)


def hull_asymmetry_yaw_rad(heel_rad: np.ndarray, bwl_over_tc: float) -> np.ndarray:
    """Zero-lift leeway of the heeled canoe body (rad), Keuning & Verwerft 2009; heel held at
    35 deg beyond the regression's range."""
    h = np.minimum(np.abs(heel_rad), ASYM_HEEL_MAX)
    return np.radians((0.405 * bwl_over_tc * h) ** 2)


@njit
def hull_asymmetry_yaw1(heel_rad: float, bwl_over_tc: float) -> float:
    """:func:`hull_asymmetry_yaw_rad` for a float, signed with the heel (compiled)."""
    if heel_rad == 0.0:
        return 0.0
    h = min(abs(heel_rad), ASYM_HEEL_MAX)
    return math.copysign(math.radians((0.405 * bwl_over_tc * h) ** 2), heel_rad)


def heel_multiplier(heel_rad: np.ndarray, drive_over_side: np.ndarray) -> np.ndarray:
    """ORC figure 6.9 multiplier of induced drag, fully active for drive/side <= 0.2 and
    fading (smoothstep) to 1 at 0.4 (the curve itself is an assumption, see module doc):
    C1 in heel (:data:`HEEL_MULT_CURVE`), so no equilibrium heel sticks at 10 or 20 deg."""
    m = HEEL_MULT_CURVE(np.degrees(np.abs(heel_rad)))
    fade = 1.0 - interp.smoothstep((drive_over_side - 0.2) / 0.2)
    return 1.0 + (m - 1.0) * fade


def wave_energy_ew(tws_kn: np.ndarray) -> np.ndarray:
    """ORC eq. 6.43: ``E_w = TWS [1 - 0.8375 (1.174^(-0.00248 TWS^3.5))]`` (TWS in knots)."""
    t = np.maximum(tws_kn, 0.0)
    return t * (1.0 - 0.8375 * 1.174 ** (-0.00248 * t**3.5))


def keel_root_factor(tws_ms: np.ndarray, fn: np.ndarray, z_root_m: float, lsm1_m: float,
                     lvr: float, rho: float, g: float, trough_weight: float = 1.0
                     ) -> np.ndarray:
    """Keel-root free-surface factor ``beffav_mult`` (ORC eqs. 6.35-6.43).

    ``z_root_m`` is the static depth of the keel root below the surface (> 0).
    ``trough_weight`` from the table of 6.5: 1 conventional/canting, 0.5 single canard
    (credit halved), 0 twin daggerboards (no reduction).
    """
    tws_kn = np.asarray(tws_ms) / KNOT
    fact = interp.smoothstep((fn - 0.25) / 0.15)  # C1 ramp (the doc defines none)
    h_dyn = -0.087641 * lsm1_m * fact * np.exp(-0.417 * lvr)  # 6.41
    h_w = 0.25 * tws_kn * np.sqrt(2.0 * wave_energy_ew(tws_kn) / (rho * g))  # 6.42
    scale = 0.15 * lsm1_m
    t_peak = np.clip(2.0 * (z_root_m + h_dyn + 0.5 * h_w) / scale, 0.0, 0.5)  # 6.37, 6.39
    t_trough = np.clip(2.0 * (z_root_m + h_dyn - 0.5 * h_w) / scale, 0.0, 0.5)  # 6.38, 6.40
    beff = 0.5 * ((0.5 + 0.5 * np.sin(np.pi * t_peak))
                  + (0.5 + 0.5 * np.sin(np.pi * t_trough)))  # 6.35, 6.36
    return 1.0 - trough_weight * (1.0 - beff)


def funsteady(tws_ms: np.ndarray, volume_m3: float) -> np.ndarray:
    """ORC eq. 6.44: ``1 - ((TWS - 10)/(Vol + 3))^2 / 200``, at least 0.9 (TWS in knots)."""
    x = (np.asarray(tws_ms) / KNOT - 10.0) / (volume_m3 + 3.0)
    return np.maximum(1.0 - x * x / 200.0, 0.9)


def induced_drag(force_n: np.ndarray, speed_ms: np.ndarray, eff_draft_m: np.ndarray,
                 rho: float) -> np.ndarray:
    """ORC eq. 6.33: ``DI = F^2 / (rho pi V^2 Te^2)``."""
    v2 = np.maximum(speed_ms * speed_ms, 1e-6)
    return force_n * force_n / (rho * np.pi * v2 * eff_draft_m * eff_draft_m)


def mhsd_reduced_draft(section_area_m2: float, depth_m: float, btr: float) -> float:
    """ORC eqs. 4.16-4.20 (and 4.21-4.26 for boards): ``0.92 xxy1`` of the "reduced draft"
    of a station with sectional area S and centreline immersed depth ``depth_m``, treating hull
    and keel as half a slender axisymmetric body (:func:`forces.lines.draft.reduced_draft`)."""
    from yachtsim.forces.lines.draft import reduced_draft

    xxy1 = reduced_draft(np.array(depth_m, dtype=float), np.array(section_area_m2, dtype=float),
                         btr)
    return 0.92 * float(xxy1)
