"""Propeller drag, ORC VPP section 6.2 (eqs. 6.16-6.30).

The boat-dependent projected area PIPA is computed once (:func:`pipa_m2`); the drag is
``D = 1/2 rho V^2 0.81 PIPA`` (ORC eq. 6.16).
"""

from __future__ import annotations

import math

from yachtsim.forces.boat.model import Propeller


def st4_limit_m(length_m: float) -> float:
    """ORC eq. 6.26: upper limit of ST4 for strut drives, the lesser of the cubic in L and
    0.2 m, but never less than 0.1 m (L in metres: the cubic gives 0.14 m for L = 12 m)."""
    cubic = 4e-5 * length_m**3 - 0.0011 * length_m**2 + 0.015 * length_m + 0.05
    return max(min(cubic, 0.2), 0.1)


def pipa_m2(prop: Propeller | None, length_m: float) -> float:
    """Projected propeller installation area PIPA (m^2), ORC eqs. 6.17-6.30 and 6.2.5.

    ``length_m`` is the yacht length for the ST4 cap (eq. 6.26; LSM1 is used).
    Blade types: ``folding`` and ``feathering`` share eqs. 6.18/6.19 (PHD capped at 3.5 PSD
    folding, 4.0 PSD feathering); ``solid`` uses 6.20/6.21.
    """
    if prop is None:
        return 0.0
    kind = prop.installation
    three = prop.blades >= 3
    if kind == "tractor":
        pipa = 0.0  # ORC 6.2.4
    elif kind == "aperture":
        # ORC 6.27-6.30: the least of the formulae whose dimensions were measured
        cands = [0.07 * prop.prd_m**2]
        if prop.apt_m > 0:
            cands.append(0.07 * (prop.apt_m / 0.4) ** 2)
        if prop.aph_m > 0:
            cands.append(0.07 * (prop.aph_m / 1.125) ** 2)
        if prop.apb_m > 0:
            cands.append(0.07 * (prop.apb_m / 0.4) ** 2)
        pipa = min(cands)
    elif kind == "strut":
        st4 = min(prop.st4_m, st4_limit_m(length_m))
        base = 0.06 * prop.st1_m * (prop.st5_m - 0.5 * st4)
        if prop.blade_type == "solid":
            pipa = base + (0.12 if three else 0.10) * prop.prd_m**2  # 6.24, 6.25
        else:
            pipa = base + (0.42 if three else 0.40) * (0.8 * st4) ** 2  # 6.22, 6.23
    else:  # shaft, ORC 6.2.1
        psa = math.radians(prop.psa_deg)
        ipa = ((0.04 + math.sin(psa) ** 3)
               * (prop.psd_m * (prop.esl_m - prop.st2_m - prop.phl_m)
                  + prop.st4_m * (prop.st2_m + prop.phl_m))
               + 0.03 * prop.st1_m * (prop.st5_m - prop.st4_m / 2.0))  # 6.17
        if prop.blade_type == "solid":
            pipa = ipa + (0.12 if three else 0.10) * prop.prd_m**2  # 6.20, 6.21
        else:
            cap = (3.5 if prop.blade_type == "folding" else 4.0) * prop.psd_m
            phd = min(prop.phd_m, cap)
            pipa = ipa + (0.70 if three else 0.65) * (0.9 * phd) ** 2  # 6.18, 6.19
        if prop.esl_m < prop.prd_m:
            pipa *= 0.5
    if prop.twin:
        pipa *= 2.0  # ORC 6.2.5
    return max(pipa, 0.0)
